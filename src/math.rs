//! The elementary functions every model computes with, in plain IEEE arithmetic: the same bits
//! whatever CPU the program runs on and whatever variant its C library would pick.
//!
//! `f64::sin` and its kin call the C library, and glibc picks a variant of sin, cos, tan, exp,
//! log, pow, atan and asin by the CPU it finds (one with fused multiply-adds where the CPU has
//! them). Their last bits differ, and a model built from them carries the difference into every
//! result: the default run's σ moved by 3·10⁻¹² between two machines. These functions are the
//! `libm` crate's (a port of musl's), compiled into this program, so they give one answer for
//! one input everywhere. `tests/machine_independence.rs` runs three scenarios with glibc's
//! CPU-specific variants switched off and checks that not one bit moves.
//!
//! The pantograph's per-step bar directions have their own cheaper [`crate::pantograph::trig`].

/// sin x.
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// cos x.
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// (sin x, cos x).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// tan x.
#[inline]
pub fn tan(x: f64) -> f64 {
    libm::tan(x)
}

/// asin x, in [−π/2, π/2].
#[inline]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}

/// The angle of (x, y) from the x axis, in (−π, π].
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// eˣ.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// The natural logarithm.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// log₂ x.
#[inline]
pub fn log2(x: f64) -> f64 {
    libm::log2(x)
}

/// xʸ.
#[inline]
pub fn powf(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// √(x² + y²) without overflow or underflow on the way.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Within an ulp of the C library's, which is correctly rounded or nearly so: the functions
    /// are the functions, not just deterministic.
    #[test]
    fn agree_with_the_c_library_to_an_ulp() {
        let ulps = |a: f64, b: f64| (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs();
        for i in 0..20_000 {
            let x = -30.0 + 60.0 * i as f64 / 20_000.0 + 1e-7;
            let p = x.abs() + 1e-3;
            for (ours, theirs) in [
                (sin(x), x.sin()),
                (cos(x), x.cos()),
                (sin_cos(x).0, x.sin()),
                (sin_cos(x).1, x.cos()),
                (tan(x / 20.0), (x / 20.0).tan()),
                (asin(x / 30.0), (x / 30.0).asin()),
                (atan2(x, 1.5), x.atan2(1.5)),
                (exp(x), x.exp()),
                (ln(p), p.ln()),
                (log2(p), p.log2()),
                (powf(p, 0.37 * x), p.powf(0.37 * x)),
                (hypot(x, 0.3), x.hypot(0.3)),
            ] {
                assert!(ulps(ours, theirs) <= 1, "{x}: {ours} against {theirs}");
            }
        }
    }
}
