//! One wire element: an Euler–Bernoulli beam of length h under the constant tension T, moving
//! transversely only (EA-free, as in the sine series).
//!
//! The transverse displacement inside the element is the Hermite cubic
//!   w(ξ) = N₁(ξ) w₁ + N₂(ξ) θ₁ + N₃(ξ) w₂ + N₄(ξ) θ₂,   ξ = s/h ∈ [0, 1],
//!   N₁ = 1 − 3ξ² + 2ξ³,  N₂ = h (ξ − 2ξ² + ξ³),  N₃ = 3ξ² − 2ξ³,  N₄ = h (ξ³ − ξ²),
//! with w and θ = ∂w/∂x at the two nodes. From the energies
//!   T_kin = ½ ∫ ρ ẇ² dx,   U = ½ ∫ (EI w''² + T w'²) dx
//! follow the consistent mass (ρh/420)[…], the bending stiffness (EI/h³)[…] and the geometric
//! (tension) stiffness (T/30h)[…] below — the same bare-wire physics as eqs. (20)–(25) of the
//! paper, in a local polynomial basis instead of global sines.

/// A 4 × 4 element matrix on (w₁, θ₁, w₂, θ₂).
pub type Mat4 = [[f64; 4]; 4];

/// Hermite shape functions N₁ … N₄ at ξ = s/h.
#[inline]
pub fn shape(xi: f64, h: f64) -> [f64; 4] {
    let (x2, x3) = (xi * xi, xi * xi * xi);
    [1.0 - 3.0 * x2 + 2.0 * x3, h * (xi - 2.0 * x2 + x3), 3.0 * x2 - 2.0 * x3, h * (x3 - x2)]
}

/// Consistent mass ∫ ρ NᵢNⱼ dx, kg (or kg·m, kg·m² on the rotations).
pub fn mass(rho: f64, h: f64) -> Mat4 {
    let c = rho * h / 420.0;
    let h2 = h * h;
    scale(
        c,
        [
            [156.0, 22.0 * h, 54.0, -13.0 * h],
            [22.0 * h, 4.0 * h2, 13.0 * h, -3.0 * h2],
            [54.0, 13.0 * h, 156.0, -22.0 * h],
            [-13.0 * h, -3.0 * h2, -22.0 * h, 4.0 * h2],
        ],
    )
}

/// Bending stiffness ∫ EI Nᵢ'' Nⱼ'' dx, N/m.
pub fn bending(ei: f64, h: f64) -> Mat4 {
    let c = ei / (h * h * h);
    let h2 = h * h;
    scale(
        c,
        [
            [12.0, 6.0 * h, -12.0, 6.0 * h],
            [6.0 * h, 4.0 * h2, -6.0 * h, 2.0 * h2],
            [-12.0, -6.0 * h, 12.0, -6.0 * h],
            [6.0 * h, 2.0 * h2, -6.0 * h, 4.0 * h2],
        ],
    )
}

/// Geometric stiffness of the tension, ∫ T Nᵢ' Nⱼ' dx, N/m.
pub fn geometric(tension: f64, h: f64) -> Mat4 {
    let c = tension / (30.0 * h);
    let h2 = h * h;
    scale(
        c,
        [
            [36.0, 3.0 * h, -36.0, 3.0 * h],
            [3.0 * h, 4.0 * h2, -3.0 * h, -h2],
            [-36.0, -3.0 * h, 36.0, -3.0 * h],
            [3.0 * h, -h2, -3.0 * h, 4.0 * h2],
        ],
    )
}

/// Consistent nodal load of a uniform line load q (up positive), ∫ q Nᵢ dx, N (N·m on the
/// rotations).
pub fn uniform_load(q: f64, h: f64) -> [f64; 4] {
    [0.5 * q * h, q * h * h / 12.0, 0.5 * q * h, -q * h * h / 12.0]
}

fn scale(c: f64, mut m: Mat4) -> Mat4 {
    for row in m.iter_mut() {
        for v in row.iter_mut() {
            *v *= c;
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Gauss–Legendre, 5 points on [0, 1]: exact for the degree-6 products of cubics.
    fn gauss5() -> [(f64, f64); 5] {
        let p = [(0.0, 128.0 / 225.0), (0.538_469_310_105_683_1, 0.478_628_670_499_366_5), (0.906_179_845_938_664, 0.236_926_885_056_189_1)];
        let q = |x: f64, w: f64| (0.5 * (1.0 + x), 0.5 * w);
        [q(-p[2].0, p[2].1), q(-p[1].0, p[1].1), q(p[0].0, p[0].1), q(p[1].0, p[1].1), q(p[2].0, p[2].1)]
    }

    fn d_shape(xi: f64, h: f64) -> [f64; 4] {
        let x2 = xi * xi;
        [(-6.0 * xi + 6.0 * x2) / h, 1.0 - 4.0 * xi + 3.0 * x2, (6.0 * xi - 6.0 * x2) / h, 3.0 * x2 - 2.0 * xi]
    }

    fn dd_shape(xi: f64, h: f64) -> [f64; 4] {
        [(-6.0 + 12.0 * xi) / (h * h), (-4.0 + 6.0 * xi) / h, (6.0 - 12.0 * xi) / (h * h), (6.0 * xi - 2.0) / h]
    }

    #[test]
    fn element_matrices_are_the_integrals_of_the_shape_functions() {
        let (h, rho, ei, t) = (0.3, 1.35, 195.0, 22_000.0);
        let (m, kb, kg) = (mass(rho, h), bending(ei, h), geometric(t, h));
        let mut qm = [[0.0; 4]; 4];
        let mut qb = [[0.0; 4]; 4];
        let mut qg = [[0.0; 4]; 4];
        for (xi, w) in gauss5() {
            let (n, d, dd) = (shape(xi, h), d_shape(xi, h), dd_shape(xi, h));
            for i in 0..4 {
                for j in 0..4 {
                    qm[i][j] += w * h * rho * n[i] * n[j];
                    qb[i][j] += w * h * ei * dd[i] * dd[j];
                    qg[i][j] += w * h * t * d[i] * d[j];
                }
            }
        }
        for i in 0..4 {
            for j in 0..4 {
                assert!((m[i][j] - qm[i][j]).abs() < 1e-12 * (1.0 + qm[i][j].abs()), "mass {i}{j}");
                assert!((kb[i][j] - qb[i][j]).abs() < 1e-9 * (1.0 + qb[i][j].abs()), "bending {i}{j}");
                assert!((kg[i][j] - qg[i][j]).abs() < 1e-9 * (1.0 + qg[i][j].abs()), "geometric {i}{j}");
            }
        }
        let l = uniform_load(-2.0, h);
        for (i, li) in l.iter().enumerate() {
            let q: f64 = gauss5().iter().map(|&(xi, w)| w * h * -2.0 * shape(xi, h)[i]).sum();
            assert!((li - q).abs() < 1e-12, "load {i}");
        }
    }
}
