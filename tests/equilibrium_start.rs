//! The pantograph's half of the equilibrium start ([`relax_against_wire`],
//! [`relax_with_stiffness`]): what the Pantograph FMU reports to the Catenary FMU for its Newton
//! step, checked against laws.

use contactline::pantograph::{relax_against_wire, relax_with_stiffness, PantographSpec};

const KC: f64 = 50_000.0;

/// EN 50318:2002 two-mass head: head k1 = 4200 N/m on the frame, frame k2 = 50 N/m on the roof.
/// At rest the wire holds the strip against the two springs in series, so the force's change per
/// metre the wire rises is that series stiffness in series with the penalty spring, negative.
#[test]
fn the_two_mass_heads_static_stiffness_is_its_springs_in_series() {
    let spec = PantographSpec::preset("en50318-2002").unwrap();
    let mut p = spec.build(120.0).unwrap();
    let start = p.state();
    // the wire where the strip at its working position presses the uplift
    let wire = [-120.0 / KC];
    let (f, k) = relax_with_stiffness(p.as_mut(), &start, 0.0, &wire, KC).unwrap();
    assert!((f[0] - 120.0).abs() < 1e-3, "force {} N", f[0]);
    let kp = 1.0 / (1.0 / 4200.0 + 1.0 / 50.0);
    let law = -KC * kp / (KC + kp);
    assert!(((k[0] - law) / law).abs() < 1e-3, "stiffness {} N/m against {law} N/m", k[0]);
}

/// The multibody frame: its static stiffness matrix against the wire is symmetric (Maxwell–Betti
/// reciprocity of a conservative elastic system); against a wire that rises under one strip and
/// falls under the other the frame stays put, so that mode's stiffness is each strip's own
/// suspension (3500 N/m) in series with the penalty spring; the common mode is the frame's slight
/// change of static force with height. The state left is the plain relaxation's.
#[test]
fn the_frames_static_stiffness_is_symmetric_and_leaves_the_relaxed_state() {
    let spec = PantographSpec::preset("multibody").unwrap();
    let mut p = spec.build(157.3).unwrap();
    let start = p.state();
    let wire = [-1.5e-3, -1.7e-3];
    let (f, k) = relax_with_stiffness(p.as_mut(), &start, 0.0, &wire, KC).unwrap();
    let after = p.state();
    let f0 = relax_against_wire(p.as_mut(), &start, 0.0, &wire, KC).unwrap();
    assert_eq!(f, f0, "the same forces as the plain relaxation");
    assert_eq!(after, p.state(), "the same state as the plain relaxation");
    let (k11, k12, k21, k22) = (k[0], k[1], k[2], k[3]);
    assert!((k12 - k21).abs() < 2e-3 * k11.abs(), "symmetric: {k12} against {k21} N/m");
    let strip = 3500.0;
    let law = -KC * strip / (KC + strip);
    let differential = 0.5 * (k11 - k12 + k22 - k21);
    assert!(((differential - law) / law).abs() < 1e-2, "differential mode {differential} N/m against {law} N/m: {k:?}");
    let common = 0.5 * (k11 + k12 + k21 + k22);
    assert!(common.abs() < 0.05 * law.abs(), "common mode {common} N/m: {k:?}");
    // and the strips take the uplift between them (less what the frame's own springs hold)
    assert!(((f[0] + f[1]) - 157.3).abs() < 0.02 * 157.3, "{f:?}");
}
