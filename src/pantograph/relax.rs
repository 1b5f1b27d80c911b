//! The pantograph at rest against a contact wire held still: the pantograph's half of the joint
//! static equilibrium that a run (or a pair of FMUs) starts from.

use super::{Pantograph, RoofMotion};

/// Time step of the relaxation, s.
pub const RELAX_DT_S: f64 = 1.0e-4;
/// Steps of the relaxation (4 s of the pantograph's own dynamics).
pub const RELAX_STEPS: usize = 40_000;
/// Mass of one collector strip the relaxation's damper is tuned to, kg.
const STRIP_MASS_KG: f64 = 3.5;

/// Relaxes `p`, starting from its state `start`, against a wire at `wire_m[i]` above strip i,
/// with a penalty spring `k_c` (N/m) per strip: the force on strip i is
/// `k_c·(working_height_m + z_i − wire_m[i])` while positive (`z_i` its displacement from the
/// working position, every height on the same footing). A critical damper on each strip,
/// `2·√(k_c·m)` with m = 3.5 kg, takes the motion out; it does nothing at rest, so the state
/// reached is the pantograph's static equilibrium against that wire, with the roof at rest.
/// Returns the strips' penalty forces there, N.
pub fn relax_against_wire(p: &mut dyn Pantograph, start: &[f64], working_height_m: f64, wire_m: &[f64], k_c: f64) -> Result<Vec<f64>, String> {
    let n = p.strip_count();
    if wire_m.len() != n {
        return Err(format!("{} wire heights for {n} strips", wire_m.len()));
    }
    p.restore(start)?;
    let damper = 2.0 * (k_c * STRIP_MASS_KG).sqrt();
    let penalty = |p: &dyn Pantograph| -> Vec<f64> { (0..n).map(|i| k_c * (working_height_m + p.strip_displacement_m(i) - wire_m[i]).max(0.0)).collect() };
    let mut f = penalty(p);
    for _ in 0..RELAX_STEPS {
        let push: Vec<f64> = (0..n).map(|i| f[i] + damper * p.strip_velocity_m_s(i)).collect();
        p.step(RELAX_DT_S, RoofMotion::default(), &push);
        f = penalty(p);
    }
    Ok(f)
}

/// The static stiffness of the relaxed pantograph against the wire: `K[i][j]` =
/// ∂(force of strip i)/∂(height of the wire over strip j), N/m (negative on the diagonal: a
/// higher wire presses less), by relaxing again against the wire raised by `RAISE_M` over each
/// strip in turn. Row-major n×n. Leaves `p` in the state [`relax_against_wire`] reaches against
/// `wire_m` (returned with its forces), so that it is that call's result plus the stiffness.
pub fn relax_with_stiffness(p: &mut dyn Pantograph, start: &[f64], working_height_m: f64, wire_m: &[f64], k_c: f64) -> Result<(Vec<f64>, Vec<f64>), String> {
    /// The raise, m: its force change (k_c·1e-4 m, about 5 N) is far above the relaxation's
    /// residual and far inside the range where the pantograph answers linearly.
    const RAISE_M: f64 = 1.0e-4;
    let n = p.strip_count();
    let mut k = vec![0.0; n * n];
    for j in 0..n {
        let mut w = wire_m.to_vec();
        w[j] += RAISE_M;
        let f = relax_against_wire(p, start, working_height_m, &w, k_c)?;
        for i in 0..n {
            k[i * n + j] = f[i];
        }
    }
    let f = relax_against_wire(p, start, working_height_m, wire_m, k_c)?;
    for i in 0..n {
        for j in 0..n {
            k[i * n + j] = (k[i * n + j] - f[i]) / RAISE_M;
        }
    }
    Ok((f, k))
}
