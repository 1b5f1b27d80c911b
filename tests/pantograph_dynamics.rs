//! Multibody frame dynamics (eqs. 1–7): equilibrium, cut-joint constraint, energy, small
//! oscillations, mass matrix; state copy/restore for every model.
use contactline::pantograph::{MultibodyPantograph, MultibodySpec, Pantograph, PantographSpec, RoofMotion};
use nalgebra::{Matrix3, SymmetricEigen};

fn frame(damping: f64) -> MultibodyPantograph {
    let spec = PantographSpec::Multibody(MultibodySpec { strip_damping_n_s_per_m: damping, ..MultibodySpec::default() });
    spec.build_multibody(70.0).unwrap()
}

/// Puts the frame at lower-frame angle s (loop closed) with strip displacements z, at rest.
fn set(p: &mut MultibodyPantograph, s: f64, z: [f64; 2]) {
    let q = p.configuration_at(s).unwrap();
    let mut st = p.state();
    st[..12].copy_from_slice(&[q[0], q[1], q[2], 0.0, 0.0, 0.0, z[0], z[1], 0.0, 0.0, 0.0, 0.0]);
    p.restore(&st).unwrap();
}

#[test]
fn equilibrium_holds_for_ten_seconds() {
    let mut p = frame(10.0);
    assert!((p.raising_torque_nm() - 1078.1).abs() < 0.1);
    let mut worst: f64 = 0.0;
    for _ in 0..10_000 {
        p.step(1e-3, RoofMotion::default(), &[35.0, 35.0]);
        for i in 0..2 {
            worst = worst.max(p.strip_displacement_m(i).abs());
        }
        assert!(p.constraint_residual_m() < 1e-9);
    }
    assert!(worst < 1e-6, "drift {worst:e} m");
}

#[test]
fn constraint_residual_stays_below_1e_9_under_excitation() {
    let mut p = frame(10.0);
    for dt in [0.5e-3, 1e-3, 2e-3] {
        let mut t: f64 = 0.0;
        let mut worst: f64 = 0.0;
        let mut q = p.clone();
        for _ in 0..(4.0 / dt) as usize {
            t += dt;
            let w = 2.0 * std::f64::consts::PI * 1.5;
            let roof = RoofMotion { displacement_m: 0.01 * (w * t).sin(), velocity_m_s: 0.01 * w * (w * t).cos() };
            let f = [35.0 + 30.0 * (7.0 * t).sin(), 35.0 + 25.0 * (11.0 * t).cos()];
            q.step(dt, roof, &f);
            worst = worst.max(q.constraint_residual_m());
        }
        assert!(worst < 1e-9, "dt {dt}: residual {worst:e}");
        eprintln!("dt {dt}: residual {worst:e}, strip {}", q.strip_displacement_m(0));
    }
    p.step(1e-3, RoofMotion::default(), &[35.0, 35.0]);
}

#[test]
fn energy_is_conserved_without_damping() {
    let mut p = frame(0.0);
    set(&mut p, 0.002, [0.003, -0.002]);
    let f = [35.0, 35.0];
    let e0 = p.energy_j(&f);
    let mut worst: f64 = 0.0;
    let mut max_disp: f64 = 0.0;
    for _ in 0..3000 {
        p.step(1e-3, RoofMotion::default(), &f);
        worst = worst.max((p.energy_j(&f) - e0).abs());
        max_disp = max_disp.max(p.strip_displacement_m(0).abs());
    }
    // the oscillation energy is ½·3500·(3 mm)² ≈ 0.016 J; the frame also drifts (constant-torque frames are unstable)
    assert!(max_disp > 0.003, "the test should move the frame ({max_disp})");
    eprintln!("energy error {worst:e} J, max disp {max_disp}");
    assert!(worst < 1e-7, "energy error {worst:e} J");
}

#[test]
fn energy_is_dissipated_with_damping() {
    let mut p = frame(10.0);
    set(&mut p, 0.0, [0.003, -0.002]);
    let f = [35.0, 35.0];
    let e0 = p.energy_j(&f);
    for _ in 0..500 {
        p.step(1e-3, RoofMotion::default(), &f);
    }
    assert!(p.energy_j(&f) < e0 - 1e-3);
}

fn zero_crossing_frequency_hz(x: &[f64], dt: f64) -> f64 {
    let mut crossings = Vec::new();
    for i in 1..x.len() {
        if x[i - 1] < 0.0 && x[i] >= 0.0 {
            crossings.push((i - 1) as f64 * dt + dt * x[i - 1] / (x[i - 1] - x[i]));
        }
    }
    assert!(crossings.len() >= 3);
    (crossings.len() - 1) as f64 / (crossings.last().unwrap() - crossings[0])
}

#[test]
fn small_oscillation_frequency_matches_the_linearized_eigenvalues() {
    let p0 = frame(0.0);
    let lin = p0.linearize();
    let mut mis = Matrix3::zeros();
    for i in 0..3 {
        mis[(i, i)] = 1.0 / lin.mass[(i, i)].sqrt();
    }
    let eig = SymmetricEigen::new(mis * lin.stiffness * mis);
    let mut checked = 0;
    for j in 0..3 {
        let w2 = eig.eigenvalues[j];
        if w2 <= 0.0 {
            continue; // the frame's unstable drift mode
        }
        let shape = mis * eig.eigenvectors.column(j);
        let amp = 1e-4 / shape[1].abs().max(shape[2].abs());
        let mut p = p0.clone();
        set(&mut p, amp * shape[0], [amp * shape[1], amp * shape[2]]);
        let dt = 1e-3;
        let mut xs = Vec::new();
        for _ in 0..3000 {
            p.step(dt, RoofMotion::default(), &[35.0, 35.0]);
            xs.push(p.strip_displacement_m(0));
        }
        let f_sim = zero_crossing_frequency_hz(&xs, dt);
        let f_lin = w2.sqrt() / (2.0 * std::f64::consts::PI);
        assert!(((f_sim - f_lin) / f_lin).abs() < 1e-4, "mode {j}: simulated {f_sim} Hz vs linearized {f_lin} Hz");
        checked += 1;
    }
    assert_eq!(checked, 2, "two oscillating modes expected (symmetric and antisymmetric strips)");
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_everywhere() {
    let p = frame(10.0);
    let n = 9;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let f = |m: usize| -1.5 + 3.0 * m as f64 / (n - 1) as f64;
                let a = p.mass_matrix_at([f(i), f(j), f(k)]);
                assert!((a - a.transpose()).amax() <= 1e-12 * a.amax());
                let ev = SymmetricEigen::new(a).eigenvalues;
                assert!(ev.min() > 1e-6, "not positive definite at {:?}: {ev}", [f(i), f(j), f(k)]);
            }
        }
    }
}

#[test]
fn strips_follow_a_static_roof_displacement() {
    let mut p = frame(10.0);
    let roof = RoofMotion { displacement_m: 0.02, velocity_m_s: 0.0 };
    for _ in 0..100 {
        p.step(1e-3, roof, &[35.0, 35.0]);
    }
    assert!((p.strip_displacement_m(0) - 0.02).abs() < 1e-9);
}

#[test]
fn restore_reproduces_the_next_step_bit_for_bit_for_every_model() {
    for name in contactline::pantograph::PRESETS {
        let mut p = PantographSpec::preset(name).unwrap().build(70.0).unwrap();
        let n = p.strip_count();
        let f: Vec<f64> = (0..n).map(|i| 30.0 + 5.0 * i as f64).collect();
        for k in 0..50 {
            let roof = RoofMotion { displacement_m: 1e-3 * k as f64, velocity_m_s: 0.01 };
            p.step(1e-3, roof, &f);
        }
        let s = p.state();
        let mut copy = p.clone_box();
        let roof = RoofMotion { displacement_m: 0.05, velocity_m_s: -0.02 };
        p.step(1e-3, roof, &f);
        for k in 0..10 {
            copy.step(1e-3, RoofMotion::default(), &[k as f64]);
        }
        copy.restore(&s).unwrap();
        copy.step(1e-3, roof, &f);
        assert_eq!(p.state(), copy.state(), "{name}");
        for i in 0..n {
            assert_eq!(p.strip_displacement_m(i).to_bits(), copy.strip_displacement_m(i).to_bits());
        }
        assert!(copy.restore(&s[1..]).is_err());
    }
}
