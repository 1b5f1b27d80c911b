//! The laws of the unknown loads at the end of a step, and their joint solve: one piece shared by
//! both formulations (the modal [`super::modal::stepping`] and the finite-element
//! [`crate::catenary::fe::active_set`]), which differ only in how they get each unknown's free
//! displacement and the flexibilities between unknowns.
//!
//! Each unknown load u acts on a load pattern whose displacement at the end of the step is
//! m = m_free + Σ_b G_ab u_b (G the flexibility between the patterns over the step):
//! - penalty contact: u = k_c (gap₀ − m) while ≥ 0, i.e. m + u/k_c = gap₀ (gap₀ the strip height
//!   minus the static wire height);
//! - slack dropper: u = k m − T₀, the load that cancels its spring and its static tension, i.e.
//!   m − u/k = T₀/k (k = EA/l₀).
//!
//! The active ones satisfy their laws together: (G + D) u = r with D = diag(±1/k), a small dense
//! system solved by LU. Every sum runs in a fixed order: the same inputs give the same bits.
use nalgebra::{DMatrix, DVector};

/// Which unknown load, with the data of its law: a strip's penalty contact or a slack dropper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// Penalty contact `index` at `x_m`: stiffness k_c, N/m; strip height minus static wire
    /// height, m.
    Contact { k: f64, gap0: f64, index: usize, x_m: f64 },
    /// Dropper d: stiffness EA/l₀, N/m; static tension T₀, N.
    Dropper { k: f64, t0: f64, d: usize },
}

impl Kind {
    /// Its law.
    pub fn law(&self) -> LoadLaw {
        match *self {
            Kind::Contact { k, gap0, .. } => LoadLaw::Contact { k, gap0 },
            Kind::Dropper { k, t0, .. } => LoadLaw::Dropper { k, t0 },
        }
    }
}

/// The law of one unknown load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LoadLaw {
    /// Penalty contact: stiffness k_c, N/m; strip height minus static wire height, m.
    Contact { k: f64, gap0: f64 },
    /// Tension-only dropper: stiffness EA/l₀, N/m; static tension T₀, N.
    Dropper { k: f64, t0: f64 },
}

impl LoadLaw {
    /// Whether, at displacement m of its pattern, the law wants a load where there is none: the
    /// strip presses on the wire (gap₀ − m > 0), the dropper would be in compression
    /// (T₀ − k m < 0).
    pub fn unloaded(self, m: f64) -> bool {
        match self {
            LoadLaw::Contact { gap0, .. } => gap0 - m > 0.0,
            LoadLaw::Dropper { k, t0 } => t0 - k * m < 0.0,
        }
    }
}

/// Solve the active unknowns `act` together: Σ_b G_ab u_b ± u_a/k = rhs_a (module docs), with
/// `flex(a, b)` = G_ab and `law(a)` = (the law, m_free of a). Writes u of every active unknown
/// and zero elsewhere; a singular system gives zero loads.
pub fn solve_active(act: &[usize], flex: impl Fn(usize, usize) -> f64, law: impl Fn(usize) -> (LoadLaw, f64), u: &mut [f64]) {
    let n = act.len();
    let mut a_mat = DMatrix::zeros(n, n);
    let mut rhs = DVector::zeros(n);
    for (i, &ai) in act.iter().enumerate() {
        for (j, &aj) in act.iter().enumerate().skip(i) {
            let g = flex(ai, aj);
            a_mat[(i, j)] = g;
            a_mat[(j, i)] = g;
        }
        match law(ai) {
            (LoadLaw::Contact { k, gap0 }, free) => {
                a_mat[(i, i)] += 1.0 / k;
                rhs[i] = gap0 - free;
            }
            (LoadLaw::Dropper { k, t0 }, free) => {
                a_mat[(i, i)] -= 1.0 / k;
                rhs[i] = t0 / k - free;
            }
        }
    }
    let sol = a_mat.lu().solve(&rhs).unwrap_or_else(|| DVector::zeros(n));
    u.iter_mut().for_each(|v| *v = 0.0);
    for (i, &ai) in act.iter().enumerate() {
        u[ai] = sol[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_contact_on_a_spring_is_the_series_of_two_springs() {
        // wire flexibility 1/k_w, penalty k_c, strip 10 mm above the static wire, nothing free:
        // u = gap₀ / (1/k_w + 1/k_c)
        let (kw, kc, gap0) = (5000.0, 50_000.0, 0.01);
        let mut u = [0.0];
        solve_active(&[0], |_, _| 1.0 / kw, |_| (LoadLaw::Contact { k: kc, gap0 }, 0.0), &mut u);
        assert!((u[0] - gap0 / (1.0 / kw + 1.0 / kc)).abs() < 1e-12);
    }

    #[test]
    fn a_slack_dropper_load_cancels_its_spring() {
        // the pattern rises by m_free with no flexibility of its own: the cancelling load is
        // k m_free − T₀ (its spring's force beyond the static tension)
        let (k, t0, m_free) = (2.0e5, 150.0, 1.2e-3);
        let mut u = [7.0, 0.0];
        solve_active(&[1], |_, _| 0.0, |_| (LoadLaw::Dropper { k, t0 }, m_free), &mut u);
        assert_eq!(u[0], 0.0, "an inactive unknown carries no load");
        assert!((u[1] - (k * m_free - t0)).abs() < 1e-9, "{}", u[1]);
        assert!(LoadLaw::Dropper { k, t0 }.unloaded(m_free) && !LoadLaw::Dropper { k, t0 }.unloaded(0.0));
        assert!(LoadLaw::Contact { k, gap0: 1e-3 }.unloaded(0.0) && !LoadLaw::Contact { k, gap0: 1e-3 }.unloaded(2e-3));
    }
}
