//! Exact time stepping of one damped mode under a load that varies linearly over the step
//! (first-order hold):  η̈ + 2ζω η̇ + ω² η = p(t),  p(t) = p₀ + (p₁ − p₀) t/h.
//!
//! The augmented system z = (η, η̇, p, ṗ) is linear with constant coefficients, so one step is
//! z(h) = exp(A h) z(0) exactly; the propagator is computed once per mode and step size.
//! Being exact for the linear part, the scheme is unconditionally stable, conserves the energy
//! of an undamped mode, and adds no numerical damping.
use nalgebra::Matrix4;

/// One step's coefficients: η₁ = a η₀ + b v₀ + p0 p₀ + p1 p₁, and the same for v₁.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ModeStep {
    pub eta: [f64; 4],
    pub vel: [f64; 4],
}

impl ModeStep {
    pub fn new(omega: f64, zeta: f64, h: f64) -> Self {
        #[rustfmt::skip]
        let a = Matrix4::new(
            0.0, 1.0, 0.0, 0.0,
            -omega * omega, -2.0 * zeta * omega, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
            0.0, 0.0, 0.0, 0.0,
        );
        let e = (a * h).exp();
        // z(0) = (η₀, v₀, p₀, (p₁ − p₀)/h)
        let row = |r: usize| [e[(r, 0)], e[(r, 1)], e[(r, 2)] - e[(r, 3)] / h, e[(r, 3)] / h];
        ModeStep { eta: row(0), vel: row(1) }
    }

    /// Advance (η, v) with the load going from p0 to p1.
    #[inline]
    pub fn apply(&self, eta: f64, vel: f64, p0: f64, p1: f64) -> (f64, f64) {
        let c = &self.eta;
        let d = &self.vel;
        (c[0] * eta + c[1] * vel + c[2] * p0 + c[3] * p1, d[0] * eta + d[1] * vel + d[2] * p0 + d[3] * p1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn undamped_free_oscillation_is_exact() {
        let (w, h) = (7.3, 0.01);
        let s = ModeStep::new(w, 0.0, h);
        let (mut x, mut v) = (1.0, 0.0);
        for _ in 0..1000 {
            (x, v) = s.apply(x, v, 0.0, 0.0);
        }
        let t = 1000.0 * h;
        assert!((x - (w * t).cos()).abs() < 1e-9, "{x}");
        assert!((v + w * (w * t).sin()).abs() < 1e-8);
    }
    #[test]
    fn constant_load_settles_at_static_deflection() {
        let (w, z, h) = (10.0, 0.5, 0.01);
        let s = ModeStep::new(w, z, h);
        let (mut x, mut v) = (0.0, 0.0);
        for _ in 0..5000 {
            (x, v) = s.apply(x, v, 3.0, 3.0);
        }
        assert!((x - 3.0 / (w * w)).abs() < 1e-12 && v.abs() < 1e-12);
    }
    #[test]
    fn ramp_load_matches_particular_solution() {
        // Undamped: p = c t has the particular solution η = c t/ω²; start on it.
        let (w, h, c) = (5.0, 0.02, 2.0);
        let s = ModeStep::new(w, 0.0, h);
        let (x, v) = s.apply(0.0, c / (w * w), 0.0, c * h);
        assert!((x - c * h / (w * w)).abs() < 1e-14 && (v - c / (w * w)).abs() < 1e-13);
    }
}
