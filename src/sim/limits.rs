//! Limits of a coupled run, checked before its series are allocated: the number of steps
//! (run length / (speed · dt)) against a hard cap and the memory the recorded series take
//! against the memory budget ([`crate::limits::memory_budget_bytes`]).

/// Most steps one coupled run may take (≈ 28 h simulated at dt = 1 ms).
pub const MAX_STEPS: f64 = 1.0e8;

/// Short text of a number: plain for 10⁻⁴ ≤ |v| < 10⁹, else exponent form.
fn num(v: f64) -> String {
    if v == 0.0 || (1e-4..1e9).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Checks the step count of a run over `length_m` at `speed_m_per_s` with step `dt_s`, keeping
/// per step `strips` strip forces and, if `all`, `supports` support uplifts. Returns the step
/// count; the error names `dt_s` and `speed_kmh`.
pub fn check_steps(length_m: f64, speed_m_per_s: f64, dt_s: f64, strips: usize, supports: usize, all: bool) -> Result<usize, String> {
    let steps = (length_m / (speed_m_per_s * dt_s)).floor();
    let what = || format!("a run over {length_m:.1} m at speed_kmh = {} with dt_s = {}", num(speed_m_per_s * 3.6), num(dt_s));
    if !steps.is_finite() || steps > MAX_STEPS {
        return Err(format!("{} would take {steps:e} steps, more than the limit of {MAX_STEPS:e}: raise dt_s or speed_kmh, or shorten the run (end_m)", what()));
    }
    // time, position, total and filtered force, wire height and the strip forces are kept, and
    // the filter and the CSV writer make a copy of each: 2 × 8 bytes per value.
    let per_step = (4 + 2 * strips + if all { 1 + supports } else { 0 }) as f64 * 16.0;
    let bytes = steps.max(0.0) * per_step;
    let budget = crate::limits::memory_budget_bytes() as f64;
    if bytes > budget {
        return Err(format!(
            "{} would record {steps} steps, about {:.1} GiB of series, over the memory budget of {:.1} GiB ({} to change it): raise dt_s or shorten the run (end_m)",
            what(),
            bytes / (1u64 << 30) as f64,
            budget / (1u64 << 30) as f64,
            crate::limits::MEMORY_BUDGET_ENV
        ));
    }
    Ok(steps.max(0.0) as usize)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn step_count_is_bounded() {
        assert_eq!(check_steps(330.0, 83.33333333333333, 1e-3, 2, 11, true).unwrap(), 3960);
        let e = check_steps(330.0, 83.3, 1e-300, 2, 11, true).unwrap_err();
        assert!(e.contains("dt_s = 1e-300") && e.contains("limit"), "{e}");
        let e = check_steps(330.0, 1e-300, 1e-3, 2, 11, true).unwrap_err();
        assert!(e.contains("speed_kmh"), "{e}");
        assert!(check_steps(1e5, 0.01, 1e-3, 2, 11, true).unwrap_err().contains("steps"));
    }
}
