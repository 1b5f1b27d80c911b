//! Probe for issue 24 (a formulation whose step grows linearly with the line): the finite
//! elements' Craig–Bampton components (`fe_modal::components`: per span, fixed-interface modes
//! up to a cut-off and the constraint modes of the supports) stepped directly, with no global
//! eigenproblem, by the FE's own Newmark rule on the reduced pair (K_eff's interior blocks are
//! diagonal, so a step is one pass per span and a Schur solve over the support unknowns).
//!
//! It measures, on the benchmark line with N spans (droppers as linear springs, one constant
//! force of 150 N moving at 300 km/h, dt 1 ms):
//! - the build time and the reduced size against the FE's unknowns,
//! - the wire's deflection under the force against the FE's at every step (RMS and largest
//!   difference, relative to the FE's RMS deflection),
//! - µs per step of the bare linear step, for the reduced pair and for the FE.
//!
//!     cargo run --release --example cb_probe -- SPANS COMPONENT_CUTOFF_HZ [STEPS]
use contactline::catenary::fe::{FeCatenary, FeModel};
use contactline::catenary::fe_modal::components::Components;
use contactline::catenary::line::layout::WireId;
use contactline::catenary::{CatenarySpec, PointForce};
use contactline::catenary::modal::kernels::dot;
use nalgebra::DMatrix;
use std::time::Instant;

/// Where an FE unknown lives in the reduced coordinates.
#[derive(Clone, Copy)]
enum Place {
    Interface(usize),
    Interior { span: usize, row: usize },
}

struct Span {
    /// Interface positions this span couples to.
    iface: Vec<usize>,
    /// Constraint modes, interior × iface, row-major.
    psi: Vec<f64>,
    /// Fixed-interface modes, interior × kept, row-major.
    phi: Vec<f64>,
    k: usize,
    omega2: Vec<f64>,
    /// Mass coupling Φᵀ(M_IB + M_II Ψ), kept × iface, row-major.
    mc: Vec<f64>,
    /// The same, column-major (iface × kept): the step's passes run along the modes.
    mcc: Vec<f64>,
    /// 1 / (c_M + c_K ω²) per mode.
    dinv: Vec<f64>,
}

struct Reduced {
    nb: usize,
    spans: Vec<Span>,
    place: Vec<Place>,
    /// Nonzeros of M_BB and K_BB: (row, column, m, k).
    bb: Vec<(usize, usize, f64, f64)>,
    schur: Band,
    cm: f64,
    alpha: f64,
    beta: f64,
    h: f64,
}

/// The reduced state: interface unknowns, then each span's modal coordinates.
#[derive(Clone)]
struct State {
    qb: [Vec<f64>; 3],
    qe: Vec<[Vec<f64>; 3]>,
}

impl Reduced {
    fn new(fe: &FeModel, comps: &Components, h: f64) -> Self {
        let (alpha, beta) = (fe.alpha_per_s, fe.beta_s);
        let cm = 4.0 / (h * h) + 2.0 * alpha / h;
        let ck = 1.0 + 2.0 * beta / h;
        let nb = comps.interface.len();
        let mut place = vec![Place::Interface(0); fe.mesh.dofs];
        for (p, &d) in comps.interface.iter().enumerate() {
            place[d] = Place::Interface(p);
        }
        let mut spans = Vec::new();
        for (j, c) in comps.spans.iter().enumerate() {
            for (row, &d) in c.interior.iter().enumerate() {
                place[d] = Place::Interior { span: j, row };
            }
            let k = c.omega.len();
            let ni = c.interface.len();
            let omega2: Vec<f64> = c.omega.iter().map(|w| w * w).collect();
            let dinv = omega2.iter().map(|w2| 1.0 / (cm + ck * w2)).collect();
            let rm = |m: &DMatrix<f64>| (0..m.nrows()).flat_map(|r| (0..m.ncols()).map(move |col| m[(r, col)])).collect::<Vec<f64>>();
            let mcc = (0..ni).flat_map(|x| (0..k).map(move |i| c.mass_coupling[(i, x)])).collect();
            spans.push(Span { iface: c.interface.clone(), psi: rm(&c.psi), phi: rm(&c.phi), k, omega2, mc: rm(&c.mass_coupling), mcc, dinv });
            debug_assert_eq!(c.mass_coupling.ncols(), ni);
        }
        let mut s = comps.interface_mass.clone() * cm + comps.interface_stiffness.clone() * ck;
        for sp in &spans {
            let ni = sp.iface.len();
            for i in 0..sp.k {
                let w = cm * cm * sp.dinv[i];
                for a in 0..ni {
                    for b in 0..ni {
                        s[(sp.iface[a], sp.iface[b])] -= w * sp.mc[i * ni + a] * sp.mc[i * ni + b];
                    }
                }
            }
        }
        let schur = Band::new(&s);
        let mut bb = Vec::new();
        for i in 0..nb {
            for j in 0..nb {
                let (m, k) = (comps.interface_mass[(i, j)], comps.interface_stiffness[(i, j)]);
                if m != 0.0 || k != 0.0 {
                    bb.push((i, j, m, k));
                }
            }
        }
        Reduced { nb, spans, place, bb, schur, cm, alpha, beta, h }
    }

    fn size(&self) -> usize {
        self.nb + self.spans.iter().map(|s| s.k).sum::<usize>()
    }

    fn zero(&self) -> State {
        let z = |n: usize| [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        State { qb: z(self.nb), qe: self.spans.iter().map(|s| z(s.k)).collect() }
    }

    /// Reduced load Tᵀ b of an FE load pattern b: (interface part, per-span modal part).
    fn load(&self, b: &[(usize, f64)], fb: &mut [f64], fe: &mut [Vec<f64>]) {
        for &(d, w) in b {
            match self.place[d] {
                Place::Interface(p) => fb[p] += w,
                Place::Interior { span, row } => {
                    let s = &self.spans[span];
                    let ni = s.iface.len();
                    for a in 0..ni {
                        fb[s.iface[a]] += w * s.psi[row * ni + a];
                    }
                    for (o, v) in fe[span].iter_mut().zip(&s.phi[row * s.k..(row + 1) * s.k]) {
                        *o += w * v;
                    }
                }
            }
        }
    }

    /// bᵀ T q.
    fn eval(&self, b: &[(usize, f64)], st: &State) -> f64 {
        let mut out = 0.0;
        for &(d, w) in b {
            out += w * match self.place[d] {
                Place::Interface(p) => st.qb[0][p],
                Place::Interior { span, row } => {
                    let s = &self.spans[span];
                    let ni = s.iface.len();
                    let u: f64 = (0..ni).map(|a| s.psi[row * ni + a] * st.qb[0][s.iface[a]]).sum();
                    u + dot(&s.phi[row * s.k..(row + 1) * s.k], &st.qe[span][0])
                }
            };
        }
        out
    }

    /// One Newmark step under the reduced load (fb, fe), as the FE's: K_eff q₁ = f + M y₁ + K y₂.
    fn step(&self, st: &mut State, fb: &[f64], fe: &[Vec<f64>], sc: &mut Scratch) {
        let (h, cm, alpha, beta) = (self.h, self.cm, self.alpha, self.beta);
        let (c4, c2) = (4.0 / (h * h), 2.0 / h);
        let nb = self.nb;
        sc.y1b.resize(nb, 0.0);
        sc.y2b.resize(nb, 0.0);
        for i in 0..nb {
            let c = c2 * st.qb[0][i] + st.qb[1][i];
            sc.y1b[i] = c4 * st.qb[0][i] + 2.0 * c2 * st.qb[1][i] + st.qb[2][i] + alpha * c;
            sc.y2b[i] = beta * c;
        }
        sc.rb.clear();
        sc.rb.extend_from_slice(fb);
        for &(i, j, m, k) in &self.bb {
            sc.rb[i] += m * sc.y1b[j] + k * sc.y2b[j];
        }
        for (j, s) in self.spans.iter().enumerate() {
            let k = s.k;
            let (z, t) = (&mut sc.z[j], &mut sc.t[j]);
            let [q, v, a] = &st.qe[j];
            // r = f + y₁ + ω² y₂ + Σ_x mc_x y₁B,x ; z = D⁻¹ r ; t = y₁ − c_M z
            let (q, v, a, f, w2) = (&q[..k], &v[..k], &a[..k], &fe[j][..k], &s.omega2[..k]);
            let (t, z) = (&mut t[..k], &mut z[..k]);
            for i in 0..k {
                let c = c2 * q[i] + v[i];
                let y1 = c4 * q[i] + 2.0 * c2 * v[i] + a[i] + alpha * c;
                t[i] = y1;
                z[i] = f[i] + y1 + w2[i] * beta * c;
            }
            for (x, &p) in s.iface.iter().enumerate() {
                let yb = sc.y1b[p];
                for (zi, m) in z.iter_mut().zip(&s.mcc[x * k..(x + 1) * k]) {
                    *zi += m * yb;
                }
            }
            for ((zi, ti), d) in z.iter_mut().zip(t.iter_mut()).zip(&s.dinv) {
                *zi *= d;
                *ti -= cm * *zi;
            }
            for (x, &p) in s.iface.iter().enumerate() {
                let d = dot(&s.mcc[x * k..(x + 1) * k], t);
                sc.rb[p] += d;
            }
        }
        self.schur.solve(&mut sc.rb);
        let xb = &sc.rb;
        for i in 0..nb {
            let q1 = xb[i];
            let a1 = c4 * (q1 - st.qb[0][i]) - 2.0 * c2 * st.qb[1][i] - st.qb[2][i];
            st.qb[1][i] += 0.5 * h * (st.qb[2][i] + a1);
            st.qb[2][i] = a1;
            st.qb[0][i] = q1;
        }
        for (j, s) in self.spans.iter().enumerate() {
            let k = s.k;
            let z = &mut sc.z[j];
            for (x, &p) in s.iface.iter().enumerate() {
                let xs = cm * xb[p];
                for ((zi, m), d) in z.iter_mut().zip(&s.mcc[x * k..(x + 1) * k]).zip(&s.dinv) {
                    *zi -= d * m * xs;
                }
            }
            let [q, v, a] = &mut st.qe[j];
            let (q, v, a, z) = (&mut q[..k], &mut v[..k], &mut a[..k], &z[..k]);
            for i in 0..k {
                let q1 = z[i];
                let a1 = c4 * (q1 - q[i]) - 2.0 * c2 * v[i] - a[i];
                v[i] += 0.5 * h * (a[i] + a1);
                a[i] = a1;
                q[i] = q1;
            }
        }
    }
}

/// A symmetric positive definite band matrix, Cholesky-factored in its band.
struct Band {
    n: usize,
    bw: usize,
    /// Row i's band: l[i * (bw + 1) + (j − i + bw)] = L[i][j] for i − bw ≤ j ≤ i.
    l: Vec<f64>,
}

impl Band {
    fn new(a: &DMatrix<f64>) -> Self {
        let n = a.nrows();
        let bw = (0..n).flat_map(|i| (0..i).filter(move |&j| a[(i, j)] != 0.0).map(move |j| i - j)).max().unwrap_or(0);
        let w = bw + 1;
        let mut l = vec![0.0; n * w];
        for i in 0..n {
            for j in i.saturating_sub(bw)..=i {
                let mut s = a[(i, j)];
                for p in i.saturating_sub(bw).max(j.saturating_sub(bw))..j {
                    s -= l[i * w + p + bw - i] * l[j * w + p + bw - j];
                }
                if i == j {
                    assert!(s > 0.0, "the interface Schur complement is positive definite");
                    l[i * w + bw] = s.sqrt();
                } else {
                    l[i * w + j + bw - i] = s / l[j * w + bw];
                }
            }
        }
        Band { n, bw, l }
    }

    fn solve(&self, x: &mut [f64]) {
        let (n, bw, w) = (self.n, self.bw, self.bw + 1);
        for i in 0..n {
            let mut s = x[i];
            for p in i.saturating_sub(bw)..i {
                s -= self.l[i * w + p + bw - i] * x[p];
            }
            x[i] = s / self.l[i * w + bw];
        }
        for i in (0..n).rev() {
            let s = x[i] / self.l[i * w + bw];
            x[i] = s;
            for p in i.saturating_sub(bw)..i {
                x[p] -= self.l[i * w + p + bw - i] * s;
            }
        }
    }
}

#[derive(Default)]
struct Scratch {
    y1b: Vec<f64>,
    y2b: Vec<f64>,
    rb: Vec<f64>,
    z: Vec<Vec<f64>>,
    t: Vec<Vec<f64>>,
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let spans: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(10);
    let cutoff: f64 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(135.0);
    let steps: usize = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(6000);
    let mut spec = CatenarySpec::benchmark();
    spec.spans = contactline::catenary::line::spec::Spans::uniform(spans, 55.0);
    spec.discretization.sine_terms_per_wire = (2400.0 * spans as f64 / 10.0).round() as usize;
    let t = Instant::now();
    let fe = FeModel::new(&spec).expect("the benchmark's finite elements");
    let fe_build = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let comps = Components::new(&fe, cutoff).expect("the components");
    let h = 1e-3;
    let red = Reduced::new(&fe, &comps, h);
    let cb_build = t.elapsed().as_secs_f64();
    println!("{spans} spans, {} FE unknowns (built in {fe_build:.2} s); components to {cutoff} Hz: {} reduced unknowns ({} at the supports), built in {cb_build:.2} s", fe.mesh.dofs, red.size(), red.nb);

    let speed = 300.0 / 3.6;
    let x0 = fe.layout.spec.extra_length_m + 55.0;
    let force = 150.0;
    let mut cat = FeCatenary::new(std::sync::Arc::new(fe));
    cat.tension_only = false;
    let fe = cat.model().clone();
    let mut st = red.zero();
    let mut sc = Scratch { z: red.spans.iter().map(|s| vec![0.0; s.k]).collect(), t: red.spans.iter().map(|s| vec![0.0; s.k]).collect(), ..Default::default() };
    let (mut fb, mut fm) = (vec![0.0; red.nb], red.spans.iter().map(|s| vec![0.0; s.k]).collect::<Vec<_>>());
    let (mut d2, mut r2, mut dmax) = (0.0f64, 0.0f64, 0.0f64);
    let n = steps.min(((fe.layout.length_m - x0 - 60.0) / (speed * h)) as usize);
    for i in 1..=n {
        let x = x0 + speed * h * i as f64;
        cat.step(h, &[PointForce { x_m: x, force_n: force }]);
        let b = fe.mesh.point(WireId::Contact, x);
        fb.iter_mut().for_each(|v| *v = 0.0);
        fm.iter_mut().for_each(|v| v.iter_mut().for_each(|x| *x = 0.0));
        let pattern: Vec<(usize, f64)> = b.terms().iter().map(|&(d, w)| (d, w * force)).collect();
        red.load(&pattern, &mut fb, &mut fm);
        red.step(&mut st, &fb, &fm, &mut sc);
        let u_fe = fe.mesh.eval(cat.displacement(), WireId::Contact, x);
        let u_cb = red.eval(b.terms(), &st);
        d2 += (u_cb - u_fe).powi(2);
        r2 += u_fe * u_fe;
        dmax = dmax.max((u_cb - u_fe).abs());
    }
    let rms = (r2 / n as f64).sqrt();
    println!(
        "{n} steps: deflection under the force, FE RMS {:.3} mm; reduced − FE: RMS {:.3} %, largest {:.3} % of the FE's RMS",
        1e3 * rms,
        100.0 * (d2 / n as f64).sqrt() / rms,
        100.0 * dmax / rms
    );
    // each alone, best of three runs over the same steps
    let time = |f: &mut dyn FnMut(f64)| {
        (0..3)
            .map(|_| {
                let t = Instant::now();
                for i in 1..=n {
                    f(x0 + speed * h * i as f64);
                }
                t.elapsed().as_secs_f64() / n as f64 * 1e6
            })
            .fold(f64::INFINITY, f64::min)
    };
    let mut fe_alone = FeCatenary::new(fe.clone());
    fe_alone.tension_only = false;
    let us_fe = time(&mut |x| fe_alone.step(h, &[PointForce { x_m: x, force_n: force }]));
    let mut st = red.zero();
    let us_cb = time(&mut |x| {
        let b = fe.mesh.point(WireId::Contact, x);
        fb.iter_mut().for_each(|v| *v = 0.0);
        fm.iter_mut().for_each(|v| v.iter_mut().for_each(|x| *x = 0.0));
        let pattern: Vec<(usize, f64)> = b.terms().iter().map(|&(d, w)| (d, w * force)).collect();
        red.load(&pattern, &mut fb, &mut fm);
        red.step(&mut st, &fb, &fm, &mut sc);
    });
    println!("µs per linear step (best of 3 × {n}): FE {us_fe:.1}, reduced {us_cb:.1} ({:.2} × the FE's)", us_cb / us_fe);
}
