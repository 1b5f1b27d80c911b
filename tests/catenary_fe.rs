//! The finite-element catenary: its own statics against the sine series', convergence in the
//! element size, agreement with the modal model, exact tension-only statics, rollback.
use contactline::catenary::{solve_static, CatenarySpec, FeModel, Layout};
use std::sync::{Arc, OnceLock};

fn fe() -> Arc<FeModel> {
    static M: OnceLock<Arc<FeModel>> = OnceLock::new();
    M.get_or_init(|| Arc::new(FeModel::new(&CatenarySpec::benchmark()).unwrap())).clone()
}

#[test]
fn fe_statics_match_the_sine_series_statics() {
    let spec = CatenarySpec::benchmark();
    let sine = solve_static(&Layout::new(&spec));
    let m = fe();
    let mut worst = 0.0f64;
    for (d, (a, b)) in m.statics.dropper_tension_n.iter().zip(&sine.dropper_tension_n).enumerate() {
        let r = (a - b).abs() / b;
        if d < 9 { eprintln!("dropper {d}: FE {a:.3} N, sine {b:.3} N, {:.3} %", r * 100.0); }
        worst = worst.max(r);
    }
    eprintln!("worst {:.4} %", worst * 100.0);
    for (a, b) in m.statics.dropper_length_m.iter().zip(&sine.dropper_length_m).take(9) {
        eprintln!("length FE {a:.6} sine {b:.6}");
    }
    assert!(worst < 2e-3, "worst dropper force difference {:.3} %", worst * 100.0);
}
