//! Residual flexibility: the static flexibility of the modes above the cut-off, between every
//! pair of loads the time stepping solves for (a contact force anywhere on the contact wire, the
//! cancelling load of a slack dropper).
//!
//! The exact static flexibility of the linear line (all droppers taut, the full n₀-term series)
//! follows from the spring network of [`crate::catenary::statics::network`]: with G the bare wires' pattern
//! flexibility, D = diag(1/k) the springs' and H = (D + G)⁻¹,
//! - force at x to force at y on the contact wire:   F(x, y) = C(x, y) − g(x)ᵀ H g(y),
//! - force at x to the elongation pattern of dropper d: F(x, d) = (H g(x))_d / k_d,
//! - dropper pattern d to dropper pattern e:          F(d, e) = δ_de/k_d − H_de/(k_d k_e),
//!
//! where C is the bare contact wire's flexibility and g(x) the vector of C(x, x_p) over the loaded
//! points p. The kept modes carry Σ_k χ_a,k χ_b,k/ω_k² of each; the residual R = F − that is what
//! the dropped modes carry, quasi-statically. With R the modal model at rest reproduces the
//! network statics exactly, for any force at any position, droppers taut or slack.
//!
//! The droppers are stiff (EA/l₀ ≈ 2·10⁵ N/m): the modes that stretch them lie at 100–200 Hz, far
//! above any cut-off, so almost all of a contact force's effect on a dropper's tension — and the
//! give that lets a slack dropper's contact wire rise apart from the messenger — is residual.
use crate::catenary::line::layout::{Layout, WireId};
use crate::catenary::statics::series::SineSeries;
use crate::catenary::modal::model::{catmull_rom_weights, Grid};
use crate::catenary::statics::network::Network;
use crate::catenary::statics::{flexibility, StaticState};
use rayon::prelude::*;

/// Largest distance between two contact-wire points whose residual cross flexibility is kept, m.
/// The dropped modes' static kernel is concentrated within a few of their wavelengths (about
/// 2 m at 60 Hz on the benchmark wire); two strips of one pantograph (0.6 m) lie well within.
pub const PAIR_REACH_M: f64 = 5.0;
/// Largest distance between a contact-wire point and a dropper whose residual cross flexibility
/// is kept, m (two benchmark spans: beyond it the kept modes carry the response).
pub const DROPPER_REACH_M: f64 = 120.0;

/// The residual flexibility tables of one modal model.
pub struct Residual {
    pub droppers: usize,
    /// R(d, e), row-major, droppers × droppers.
    pub dropper_pair: Vec<f64>,
    /// Per dropper: the first grid index of its table and R(x, d) on the grid from there.
    pub(crate) contact_dropper: Vec<(usize, Vec<f64>)>,
    /// R(x_g, x_g + j·dx) for j = 0 … offsets − 1, row g.
    pub(crate) contact_pair: Vec<f64>,
    pub(crate) offsets: usize,
}

/// The full static flexibility of the linear line (all droppers taut) between the loads the
/// time stepping solves for, on the tables [`Residual`] keeps: what a formulation's statics give,
/// before the kept modes' share is taken off. Two sources fill it: the sine series' spring network
/// ([`Flexibility::of_network`]) and the finite elements' K⁻¹ ([`crate::catenary::fe_modal`]).
pub struct Flexibility {
    /// F(d, e), row-major, droppers × droppers.
    pub dropper_pair: Vec<f64>,
    /// Per dropper: the first grid index of its table and F(x, d) on the grid from there (the
    /// grid points within [`DROPPER_REACH_M`]).
    pub contact_dropper: Vec<(usize, Vec<f64>)>,
    /// F(x_g, x_g + j·dx) for j = 0 … offsets − 1, row g (zero beyond the line's end).
    pub contact_pair: Vec<f64>,
    pub offsets: usize,
}

/// Grid offsets of the contact-pair tables: the pairs within [`PAIR_REACH_M`].
pub fn pair_offsets(grid: &Grid) -> usize {
    (PAIR_REACH_M / grid.dx).ceil() as usize + 1
}

/// The grid rows within [`DROPPER_REACH_M`] of a dropper at x: first and last index.
pub fn dropper_reach(grid: &Grid, x_m: f64) -> (usize, usize) {
    let lo = ((x_m - DROPPER_REACH_M) / grid.dx).floor().max(0.0) as usize;
    let hi = (((x_m + DROPPER_REACH_M) / grid.dx).ceil() as usize).min(grid.n - 1);
    (lo, hi)
}

impl Flexibility {
    /// The sine series' flexibility through the spring network (the formulas at the top).
    pub fn of_network(layout: &Layout, statics: &StaticState, grid: &Grid) -> Self {
        let net = Network::new(layout, statics);
        let h = net.taut_inverse();
        let (nu, nd, nq) = (net.unknowns(), net.droppers, net.droppers + net.supports);
        let kd = &net.stiffness;

        // Dropper to dropper.
        let mut dropper_pair = vec![0.0; nd * nd];
        for d in 0..nd {
            for e in 0..nd {
                dropper_pair[d * nd + e] = if d == e { 1.0 / kd[d] } else { 0.0 } - h[(d, e)] / (kd[d] * kd[e]);
            }
        }

        // g(x) and H g(x) at every grid point.
        let xs = grid.points();
        let n = xs.len();
        const CHUNK: usize = 256;
        let gw: Vec<(Vec<f64>, Vec<f64>)> = xs
            .par_chunks(CHUNK)
            .map(|c| {
                let cq = flexibility(layout, WireId::Contact, c, &net.points_m);
                let mut g = vec![0.0; c.len() * nq];
                let mut w = vec![0.0; c.len() * nu];
                for i in 0..c.len() {
                    for q in 0..nq {
                        g[i * nq + q] = cq[(i, q)];
                    }
                    for a in 0..nu {
                        w[i * nu + a] = (0..nq).map(|q| h[(a, q)] * cq[(i, q)]).sum();
                    }
                }
                (g, w)
            })
            .collect();
        let g_tab: Vec<f64> = gw.iter().flat_map(|p| p.0.iter().copied()).collect();
        let w_tab: Vec<f64> = gw.iter().flat_map(|p| p.1.iter().copied()).collect();
        drop(gw);

        // Contact point to dropper, within the reach.
        let contact_dropper: Vec<(usize, Vec<f64>)> = (0..nd)
            .into_par_iter()
            .map(|d| {
                let (lo, hi) = dropper_reach(grid, layout.droppers[d].x_m);
                (lo, (lo..=hi).map(|g| w_tab[g * nu + d] / kd[d]).collect())
            })
            .collect();

        // Contact point to contact point, for offsets up to the reach.
        let offsets = pair_offsets(grid);
        let series = SineSeries::of(layout, WireId::Contact);
        let inv_sqrt_k: Vec<f64> = series.stiffnesses().iter().map(|k| 1.0 / k.sqrt()).collect();
        let rows: Vec<Vec<f64>> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|ci| {
                let (g0, g1) = (ci * CHUNK, ((ci + 1) * CHUNK).min(n));
                let last = (g1 + offsets - 1).min(n);
                // Bare flexibility C(x, y) = Σ (sₙ(x)/√Kₙ)(sₙ(y)/√Kₙ).
                let scaled: Vec<Vec<f64>> = (g0..last)
                    .map(|g| {
                        let mut s = series.sines(xs[g]);
                        s.iter_mut().zip(&inv_sqrt_k).for_each(|(s, f)| *s *= f);
                        s
                    })
                    .collect();
                let mut out = vec![0.0; (g1 - g0) * offsets];
                for g in g0..g1 {
                    for j in 0..offsets {
                        let hgrid = g + j;
                        if hgrid >= n {
                            break;
                        }
                        let c: f64 = scaled[g - g0].iter().zip(&scaled[hgrid - g0]).map(|(a, b)| a * b).sum();
                        let gw: f64 = (0..nq).map(|q| g_tab[g * nq + q] * w_tab[hgrid * nu + q]).sum();
                        out[(g - g0) * offsets + j] = c - gw;
                    }
                }
                out
            })
            .collect();
        Flexibility { dropper_pair, contact_dropper, contact_pair: rows.concat(), offsets }
    }
}

impl Residual {
    /// R = F − Σ_k χ_a,k χ_b,k/ω_k² on every table of `full`. `grid_modes`: contact-wire mode
    /// shapes on the grid (row-major), `dropper_modes`: the elongation pattern of each dropper
    /// per mode (row-major), `omega`: kept circular frequencies.
    pub fn from_full(full: Flexibility, grid: &Grid, grid_modes: &[f64], dropper_modes: &[f64], omega: &[f64]) -> Self {
        let k = omega.len();
        let nd = full.contact_dropper.len();
        let n = grid.n;
        let inv_w2: Vec<f64> = omega.iter().map(|w| 1.0 / (w * w)).collect();
        let chi = |d: usize| &dropper_modes[d * k..(d + 1) * k];
        let phi = |g: usize| &grid_modes[g * k..(g + 1) * k];
        let kept = |a: &[f64], b: &[f64]| -> f64 { a.iter().zip(b).zip(&inv_w2).map(|((a, b), w)| a * b * w).sum() };
        let Flexibility { mut dropper_pair, mut contact_dropper, mut contact_pair, offsets } = full;
        dropper_pair.par_chunks_mut(nd.max(1)).enumerate().for_each(|(d, row)| {
            for (e, v) in row.iter_mut().enumerate() {
                *v -= kept(chi(d), chi(e));
            }
        });
        contact_dropper.par_iter_mut().enumerate().for_each(|(d, (lo, vals))| {
            for (i, v) in vals.iter_mut().enumerate() {
                *v -= kept(phi(*lo + i), chi(d));
            }
        });
        contact_pair.par_chunks_mut(offsets).enumerate().for_each(|(g, row)| {
            for (j, v) in row.iter_mut().enumerate() {
                if g + j >= n {
                    break;
                }
                let r = *v - kept(phi(g), phi(g + j));
                *v = if j == 0 { r.max(0.0) } else { r };
            }
        });
        Residual { droppers: nd, dropper_pair, contact_dropper, contact_pair, offsets }
    }

    /// R(x, y) between two contact-wire points, interpolated (Catmull–Rom along x and along the
    /// offset y − x), m/N.
    pub fn contact_pair(&self, grid: &Grid, x_m: f64, y_m: f64) -> f64 {
        let (a, b) = if x_m <= y_m { (x_m, y_m) } else { (y_m, x_m) };
        let s = (b - a) / grid.dx;
        let top = (self.offsets - 1) as f64;
        if s > top {
            return 0.0;
        }
        let j = (s.floor() as usize).min(self.offsets - 2);
        let wj = catmull_rom_weights(s - j as f64);
        let jdx = [j.saturating_sub(1), j, (j + 1).min(self.offsets - 1), (j + 2).min(self.offsets - 1)];
        let (gi, wg) = grid.stencil(a);
        let mut v = 0.0;
        for r in 0..4 {
            let row = &self.contact_pair[gi[r] * self.offsets..(gi[r] + 1) * self.offsets];
            let along: f64 = (0..4).map(|c| wj[c] * row[jdx[c]]).sum();
            v += wg[r] * along;
        }
        if a == b {
            v.max(0.0)
        } else {
            v
        }
    }

    /// R(x, d) between a contact-wire point and dropper d's elongation pattern, m/N.
    pub fn contact_dropper(&self, grid: &Grid, x_m: f64, d: usize) -> f64 {
        let (lo, vals) = &self.contact_dropper[d];
        let s = x_m / grid.dx - *lo as f64;
        if s < 0.0 || s > (vals.len() - 1) as f64 {
            return 0.0;
        }
        let local = Grid { dx: 1.0, n: vals.len() };
        local.interpolate(vals, s)
    }
}
