//! The finite elements reduced to their modes (`fe-modal`, `catenary::fe_modal`):
//! - its statics are the FE's own, for any force anywhere, droppers taut or slack (the residual
//!   flexibility completes the kept modes), on the stitched line the sine series cannot carry;
//! - the kept modes never carry more static flexibility than the line has (a Ritz basis of the
//!   FE's K and M: the residual is non-negative everywhere);
//! - its full static flexibility, from the FE's K⁻¹, is the sine series' spring network's on the
//!   benchmark (two independent statics);
//! - with the sine series' own modes on the benchmark, the same run within 0.5 %.
//! - a step longer than its residual modes allow is taken in sub-steps: σ at 4 ms within 3 % of
//!   σ at 1 ms (without them the run goes non-finite).
use contactline::catenary::fe_modal;
use contactline::catenary::modal::model::Grid;
use contactline::catenary::modal::residual::Flexibility;
use contactline::catenary::{solve_static, CatenaryModel, CatenarySpec, FeModel, Layout, ModalModel, PointForce, WireId};
use std::sync::{Arc, OnceLock};

mod reduced;
use reduced::stitched;

fn reduced_stitched() -> Arc<ModalModel> {
    static M: OnceLock<Arc<ModalModel>> = OnceLock::new();
    M.get_or_init(|| Arc::new(fe_modal::build(&stitched()).unwrap())).clone()
}

#[test]
fn stitched_statics_are_the_fe_statics() {
    // at a support, inside a stitch wire, near a stitch clamp, mid-span
    reduced::assert_statics_are_the_fe_statics(reduced_stitched(), &stitched(), 5, &[2.0, 7.0, 9.3, 32.0]);
}

#[test]
fn kept_modes_carry_no_more_than_the_static_flexibility() {
    let reduced = reduced_stitched();
    let fe = FeModel::new(&stitched()).unwrap();
    let mut phi = vec![0.0; reduced.modes()];
    let mut x = 0.35;
    while x < reduced.layout.length_m {
        reduced.contact_modes_into(x, &mut phi);
        let kept: f64 = phi.iter().zip(&reduced.omega).map(|(p, w)| p * p / (w * w)).sum();
        let full = fe.mesh.eval(&fe.static_response(&[PointForce { x_m: x, force_n: 1.0 }], false).q, WireId::Contact, x);
        assert!(kept <= full * (1.0 + 1e-9), "x = {x} m: the kept modes carry {kept} m/N, the line {full} m/N");
        x += 3.7;
    }
}

#[test]
fn fe_flexibility_is_the_sine_network_flexibility() {
    let mut spec = CatenarySpec::benchmark();
    spec.discretization.fe_element_length_m = fe_modal::ELEMENT_LENGTH_M;
    let layout = Layout::new(&spec);
    let grid = Grid::along(&layout);
    let sine = Flexibility::of_network(&layout, &solve_static(&layout), &grid);
    let fe = FeModel::new(&spec).unwrap();
    let elements = fe_modal::flexibility::of_elements(&fe, &grid, &fe_modal::flexibility::dropper_columns(&fe));
    let nd = layout.droppers.len();
    let worst = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / b.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let pair = worst(&elements.dropper_pair, &sine.dropper_pair);
    assert_eq!(elements.dropper_pair.len(), nd * nd);
    assert_eq!(elements.offsets, sine.offsets);
    let contact = worst(&elements.contact_pair, &sine.contact_pair);
    let dropper = (0..nd).map(|d| worst(&elements.contact_dropper[d].1, &sine.contact_dropper[d].1)).fold(0.0, f64::max);
    eprintln!("largest differences, relative to the largest entry: dropper pairs {pair:.2e}, contact pairs {contact:.2e}, contact to dropper {dropper:.2e}");
    assert!(pair < 1e-2 && contact < 1e-2 && dropper < 1e-2, "dropper pairs {pair}, contact pairs {contact}, contact to dropper {dropper}");
}

#[test]
fn a_step_longer_than_the_residual_modes_allow_is_sub_stepped_and_stays_converged() {
    // The droppers' residual modes (130–150 Hz) made steps of 3.5 ms and more unstable in the
    // implicit contact solve (24 kN under fmpy's 4 ms default); sub-steps of at most 2/ω_max keep
    // the run: σ at 4 ms within 3 % of σ at 1 ms, on the stitched line with the two-mass head.
    let reduced = reduced_stitched();
    assert!(reduced.max_substep_s() < 3.5e-3, "the residual modes no longer set the sub-step: {} s", reduced.max_substep_s());
    let sigma = |dt_s: f64| {
        let s = contactline::sim::Scenario {
            pantograph: "en50318-2002".into(),
            catenary: Some(contactline::sim::scenario::CatenarySource::Inline(Box::new(stitched()))),
            dt_s,
            ..contactline::sim::Scenario::default()
        };
        let m: Arc<dyn CatenaryModel> = reduced.clone();
        let r = contactline::sim::run(&s, contactline::sim::RunOptions { model: Some(m), ..Default::default() }).unwrap();
        assert!(r.stats.max_n.is_finite() && r.stats.max_n < 1000.0, "dt {dt_s} s: max {} N", r.stats.max_n);
        r.stats.std_n
    };
    let (fine, coarse) = (sigma(1e-3), sigma(4e-3));
    assert!((coarse / fine - 1.0).abs() < 0.03, "σ {coarse} N at 4 ms against {fine} N at 1 ms");
}
