//! One wire as a Fourier sine series over the whole length (eq. 8):
//! y(x, t) = Σₙ Aₙ(t) sin(nπx/L), n = 1 … n₀.
//!
//! In these coordinates the bare wire is diagonal: mass ρL/2 (eqs. 20, 24) and stiffness
//! F π² n²/(2L) + EI π⁴ n⁴/(2L³) (eqs. 21, 25); point masses and springs add low-rank terms
//! sin(iπxⱼ/L) sin(kπxⱼ/L) (eqs. 19, 23) and point forces load the terms by F sin(nπxⱼ/L) (eq. 27).
use crate::math;
use crate::catenary::line::layout::{Layout, WireId};
use crate::catenary::line::spec::{Wire, GRAVITY_M_PER_S2};

/// The sine series of one wire.
#[derive(Clone, Debug)]
pub struct SineSeries {
    /// Total length L, m.
    pub length_m: f64,
    /// Tension F_W, N.
    pub tension_n: f64,
    /// Line density ρ, kg/m.
    pub rho_kg_per_m: f64,
    /// Bending stiffness EI, N·m².
    pub ei_n_m2: f64,
    /// Number of terms n₀.
    pub terms: usize,
}

impl SineSeries {
    /// The series of wire `w` of a line: its own data (that of its first section), the line's
    /// length and the description's `discretization.sine_terms_per_wire`.
    pub fn of(layout: &Layout, w: WireId) -> Self {
        SineSeries::new(layout.wire_data(w), layout.length_m, layout.spec.discretization.sine_terms_per_wire)
    }

    pub fn new(wire: &Wire, length_m: f64, terms: usize) -> Self {
        SineSeries {
            length_m,
            tension_n: wire.tension_n,
            rho_kg_per_m: wire.mass_per_length_kg_per_m,
            ei_n_m2: wire.bending_stiffness_n_m2,
            terms,
        }
    }

    /// Wave number kₙ = nπ/L of term n (1-based), 1/m.
    pub fn wavenumber(&self, n: usize) -> f64 {
        n as f64 * std::f64::consts::PI / self.length_m
    }

    /// Eqs. (20)/(24): diagonal mass of the bare wire, ρL/2, kg.
    pub fn modal_mass(&self) -> f64 {
        0.5 * self.rho_kg_per_m * self.length_m
    }

    /// Eqs. (21)/(25): diagonal stiffness of term n, F π² n²/(2L) + EI π⁴ n⁴/(2L³), N/m.
    pub fn stiffness(&self, n: usize) -> f64 {
        let k = self.wavenumber(n);
        0.5 * self.length_m * (self.tension_n * k * k + self.ei_n_m2 * k * k * k * k)
    }

    /// All diagonal stiffnesses, term 1 first.
    pub fn stiffnesses(&self) -> Vec<f64> {
        (1..=self.terms).map(|n| self.stiffness(n)).collect()
    }

    /// sin(nπx/L) for n = 1 … count, by the Chebyshev recurrence
    /// sin((n+1)θ) = 2cos θ sin(nθ) − sin((n−1)θ), refreshed exactly every 16 terms (the recurrence drifts fastest near θ = 0 and π).
    pub fn sines_into(&self, x_m: f64, out: &mut [f64]) {
        let theta = std::f64::consts::PI * x_m / self.length_m;
        let two_cos = 2.0 * math::cos(theta);
        let (mut prev, mut cur) = (0.0, math::sin(theta));
        for (i, o) in out.iter_mut().enumerate() {
            let n = i + 1;
            if n % 16 == 0 {
                cur = math::sin(n as f64 * theta);
                prev = math::sin((n - 1) as f64 * theta);
            }
            *o = cur;
            let next = two_cos * cur - prev;
            prev = cur;
            cur = next;
        }
    }

    /// The sine values of all n₀ terms at x.
    pub fn sines(&self, x_m: f64) -> Vec<f64> {
        let mut v = vec![0.0; self.terms];
        self.sines_into(x_m, &mut v);
        v
    }

    /// Eq. (28)/(29), distributed part: the generalized load of the wire's own weight,
    /// ∂/∂Aₙ ∫ −ρ g y dx = −ρ g (1 − cos nπ)/kₙ, N.
    pub fn weight_load(&self, g: f64) -> Vec<f64> {
        (1..=self.terms)
            .map(|n| {
                let odd = if n % 2 == 1 { 2.0 } else { 0.0 };
                -self.rho_kg_per_m * g * odd / self.wavenumber(n)
            })
            .collect()
    }

    /// Wire displacement at x for the coefficients `a`: Σ aₙ sin(nπx/L) (eq. 8).
    pub fn eval(&self, a: &[f64], x_m: f64) -> f64 {
        let s = self.sines(x_m);
        a.iter().zip(&s).map(|(a, s)| a * s).sum()
    }

}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn recurrence_matches_direct_sines() {
        let w = Wire { tension_n: 1.0, mass_per_length_kg_per_m: 1.0, bending_stiffness_n_m2: 0.0 };
        let s = SineSeries::new(&w, 550.0, 3000);
        for &x in &[0.0, 3.3, 275.0, 549.9] {
            let v = s.sines(x);
            for (i, &vi) in v.iter().enumerate() {
                let exact = ((i + 1) as f64 * std::f64::consts::PI * x / 550.0).sin();
                assert!((vi - exact).abs() < 1e-11, "n={} x={x}: {vi} vs {exact}", i + 1);
            }
        }
    }
}

/// Eq. (28)/(29) gravity part: generalized load of the wire's weight and of the point masses
/// on it (droppers and interior supports), N. The messenger-side masses of droppers that hang
/// from a stitch wire are not on the messenger (the statics carry them through the stitch
/// wire's clamps).
pub fn weight_load(layout: &Layout, w: WireId) -> Vec<f64> {
    let series = SineSeries::of(layout, w);
    let g = GRAVITY_M_PER_S2;
    let mut q = series.weight_load(g);
    // A section of density ρ + Δρ on [a, b] adds −gΔρ ∫ₐᵇ sin(kₙx) dx = −gΔρ (cos kₙa − cos kₙb)/kₙ.
    for (a, b, d) in layout.density_steps(w) {
        for (i, qn) in q.iter_mut().enumerate() {
            let k = series.wavenumber(i + 1);
            *qn -= g * d * (math::cos(k * a) - math::cos(k * b)) / k;
        }
    }
    let mut s = vec![0.0; series.terms];
    let mut add_point = |x: f64, m: f64, q: &mut Vec<f64>| {
        if m == 0.0 {
            return;
        }
        series.sines_into(x, &mut s);
        for (qn, sn) in q.iter_mut().zip(&s) {
            *qn -= m * g * sn;
        }
    };
    for d in &layout.droppers {
        if w == WireId::Messenger && d.stitch_support.is_some() {
            continue;
        }
        add_point(d.x_m, layout.dropper_point_mass_kg(w, d), &mut q);
    }
    for sup in layout.interior_supports() {
        add_point(sup.x_m, layout.support_point_mass_at(w, sup), &mut q);
    }
    q
}
