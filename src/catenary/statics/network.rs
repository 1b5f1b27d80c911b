//! Static deviations from the static state, solved over the loaded points: the support springs
//! and droppers as point springs on the bare wires' flexibility, droppers in tension only.
//!
//! Unknowns are the spring forces: the change of each dropper's tension (acting +u on the contact
//! wire, −u on the messenger), then each steady arm's and each messenger support's force. A spring
//! obeys u = −k m with m its own displacement pattern (y_C − y_M for a dropper, the wire height
//! for a support), so (diag(1/k) + G) u = −m_ext with G the pattern flexibility. A slack dropper
//! carries nothing: its tension change is −T₀.
use crate::catenary::line::layout::{Layout, WireId};
use crate::catenary::statics::{flexibility, StaticState};
use nalgebra::{DMatrix, DVector};

/// What one unknown acts on: (contact point, weight)s, (messenger point, weight)s, and
/// (stitch wire, position, sign).
type Action = (Vec<(usize, f64)>, Vec<(usize, f64)>, Option<(usize, f64, f64)>);

pub struct Network {
    /// Loaded points (droppers, then interior supports), the same x on both wires.
    pub points_m: Vec<f64>,
    pub droppers: usize,
    pub supports: usize,
    /// Spring stiffness of each unknown, N/m.
    pub stiffness: Vec<f64>,
    /// Static dropper tensions, N.
    pub tension0: Vec<f64>,
    /// Pattern flexibility G, m/N.
    pub g: DMatrix<f64>,
}

impl Network {
    pub fn new(layout: &Layout, statics: &StaticState) -> Self {
        let mut pts: Vec<f64> = layout.droppers.iter().map(|d| d.x_m).collect();
        let nd = pts.len();
        pts.extend(layout.interior_supports().map(|s| s.x_m));
        let ns = pts.len() - nd;
        // The messenger is also loaded at the stitch wires' clamps (after the other points).
        let stitches = layout.stitch_wires();
        let mut mpts = pts.clone();
        for s in &stitches {
            mpts.push(s.x0_m);
            mpts.push(s.x1_m);
        }
        let cm = flexibility(layout, WireId::Messenger, &mpts, &mpts);
        let cc = flexibility(layout, WireId::Contact, &pts, &pts);
        let nu = nd + 2 * ns;
        // Unknown a acts on contact points and messenger points with weights (a dropper hung
        // from a stitch wire acts on its two clamps with their lever shares), and on its stitch
        // wire (index, position, sign).
        let stitch_of = |a: usize| -> Option<usize> { layout.droppers[a].stitch_support.and_then(|i| stitches.iter().position(|s| s.support == i)) };
        let on = |a: usize| -> Action {
            if a < nd {
                match stitch_of(a) {
                    None => (vec![(a, 1.0)], vec![(a, -1.0)], None),
                    Some(k) => {
                        let xi = stitches[k].xi(pts[a]);
                        (vec![(a, 1.0)], vec![(nd + ns + 2 * k, -(1.0 - xi)), (nd + ns + 2 * k + 1, -xi)], Some((k, pts[a], -1.0)))
                    }
                }
            } else if a < nd + ns {
                (vec![(a, 1.0)], Vec::new(), None)
            } else {
                (Vec::new(), vec![(a - ns, 1.0)], None)
            }
        };
        let acts: Vec<_> = (0..nu).map(on).collect();
        let mut g = DMatrix::zeros(nu, nu);
        for a in 0..nu {
            let (ca, ma, sa) = &acts[a];
            for b in 0..nu {
                let (cb, mb, sb) = &acts[b];
                let mut v = 0.0;
                for &(i, si) in ca {
                    for &(j, sj) in cb {
                        v += si * sj * cc[(i, j)];
                    }
                }
                for &(i, si) in ma {
                    for &(j, sj) in mb {
                        v += si * sj * cm[(i, j)];
                    }
                }
                if let (Some((k, xa, s1)), Some((l, xb, s2))) = (sa, sb) {
                    if k == l {
                        v += s1 * s2 * stitches[*k].flexibility(*xa, *xb);
                    }
                }
                g[(a, b)] = v;
            }
        }
        let mut stiffness = statics.dropper_stiffness_n_per_m.clone();
        stiffness.extend(layout.interior_supports().map(|s| layout.support_stiffness_at(WireId::Contact, s)));
        stiffness.extend(layout.interior_supports().map(|s| layout.support_stiffness_at(WireId::Messenger, s)));
        Network { points_m: pts, droppers: nd, supports: ns, stiffness, tension0: statics.dropper_tension_n.clone(), g }
    }

    pub fn unknowns(&self) -> usize {
        self.stiffness.len()
    }

    /// Pattern displacements per unit upward force on the contact wire at x: the bare contact
    /// wire's flexibility from x to each loaded point, on the contact-wire patterns.
    pub fn load_vector(&self, layout: &Layout, x_m: f64) -> DVector<f64> {
        let c = flexibility(layout, WireId::Contact, &self.points_m, &[x_m]);
        let mut v = DVector::zeros(self.unknowns());
        for i in 0..self.droppers + self.supports {
            v[i] = c[(i, 0)];
        }
        v
    }

    /// (diag(1/k) + G)⁻¹, all droppers taut.
    pub fn taut_inverse(&self) -> DMatrix<f64> {
        let mut a = self.g.clone();
        for (i, k) in self.stiffness.iter().enumerate() {
            a[(i, i)] += 1.0 / k;
        }
        a.cholesky().expect("spring network is positive definite").inverse()
    }

    /// Spring forces under the external pattern displacements `m_ext`, droppers in tension only
    /// (active-set iteration). Returns the forces and which droppers went slack. For a line that
    /// passed [`super::CatenarySpec::validate`] (which checks, [`Network::try_solve_tension_only`],
    /// that its static state settles).
    pub fn solve_tension_only(&self, m_ext: &DVector<f64>) -> (DVector<f64>, Vec<bool>) {
        self.try_solve_tension_only(m_ext).unwrap_or_else(|e| panic!("{e}"))
    }

    /// [`Network::solve_tension_only`], with an error instead of a panic when the active set
    /// does not settle or the network is not positive definite.
    pub fn try_solve_tension_only(&self, m_ext: &DVector<f64>) -> Result<(DVector<f64>, Vec<bool>), String> {
        let nu = self.unknowns();
        let mut slack = vec![false; self.droppers];
        for _ in 0..200 {
            let free: Vec<usize> = (0..nu).filter(|&a| a >= self.droppers || !slack[a]).collect();
            let mut fixed = DVector::zeros(nu);
            for d in 0..self.droppers {
                if slack[d] {
                    fixed[d] = -self.tension0[d];
                }
            }
            let m_all = m_ext + &self.g * &fixed;
            let mut a = DMatrix::zeros(free.len(), free.len());
            let mut rhs = DVector::zeros(free.len());
            for (i, &fa) in free.iter().enumerate() {
                for (j, &fb) in free.iter().enumerate() {
                    a[(i, j)] = self.g[(fa, fb)];
                }
                a[(i, i)] += 1.0 / self.stiffness[fa];
                rhs[i] = -m_all[fa];
            }
            let sol = a.cholesky().ok_or("the spring network of droppers and supports is not positive definite")?.solve(&rhs);
            let mut u = fixed;
            for (i, &fa) in free.iter().enumerate() {
                u[fa] = sol[i];
            }
            // Check: taut droppers in tension, slack droppers not stretched back into tension.
            let m = m_ext + &self.g * &u;
            let mut changed = false;
            for d in 0..self.droppers {
                let t0 = self.tension0[d];
                if !slack[d] && t0 + u[d] < 0.0 {
                    slack[d] = true;
                    changed = true;
                } else if slack[d] && t0 - self.stiffness[d] * m[d] > 0.0 {
                    slack[d] = false;
                    changed = true;
                }
            }
            if !changed {
                return Ok((u, slack));
            }
        }
        Err("the tension-only droppers' active set did not settle in 200 iterations".into())
    }

    /// Static uplift of the contact wire at x under an upward force F there, tension-only
    /// droppers, m.
    pub fn uplift_m(&self, layout: &Layout, x_m: f64, force_n: f64) -> f64 {
        let gx = self.load_vector(layout, x_m);
        let c_xx = flexibility(layout, WireId::Contact, &[x_m], &[x_m])[(0, 0)];
        let (u, _) = self.solve_tension_only(&(&gx * force_n));
        c_xx * force_n + gx.dot(&u)
    }
}
