//! The force a pantograph puts on the roof: its static value, and under a harmonic roof
//! motion the frame's frequency response (lumped heads: the chain's analytic response;
//! the multibody frame: its linearization at the working height).
use contactline::pantograph::{FrameAngles, LumpedPantograph, MultibodySpec, Pantograph, PantographSpec, RoofMotion};
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

type C = Complex<f64>;

/// Steady-state complex amplitude of `signal` at ω (e^{iωt} convention), from samples at
/// t = (i+1)·dt over the last `keep` samples (whole periods).
fn phasor(signal: &[f64], dt: f64, w: f64, keep: usize) -> C {
    let n = signal.len();
    let mut acc = C::new(0.0, 0.0);
    let mean: f64 = signal[n - keep..].iter().sum::<f64>() / keep as f64;
    for (i, &s) in signal.iter().enumerate().skip(n - keep) {
        let t = (i + 1) as f64 * dt;
        acc += (s - mean) * C::new(0.0, -w * t).exp();
    }
    acc * (2.0 / keep as f64)
}

#[test]
fn static_roof_force_is_weight_plus_static_uplift() {
    for name in ["multibody", "en50318-2002", "benchmark-3mass", "dsa380"] {
        let mut p = PantographSpec::preset(name).unwrap().build(120.0).unwrap();
        let w = p.weight_n();
        assert!((p.roof_force_n() - (w + 120.0)).abs() < 1e-6 * w, "{name}: {} vs {}", p.roof_force_n(), w + 120.0);
        // The aerodynamic part is carried by the air: 50 of the 120 N leave the roof.
        p.set_uplift_n(70.0, 50.0);
        assert_eq!(p.uplift_n(), (70.0, 50.0));
        let n = p.strip_count();
        p.step(1e-3, RoofMotion::default(), &vec![120.0 / n as f64; n]);
        assert!((p.roof_force_n() - (w + 70.0)).abs() < 1e-6 * w, "{name}: {} vs {}", p.roof_force_n(), w + 70.0);
    }
    let mb = PantographSpec::preset("multibody").unwrap().build(70.0).unwrap();
    assert!((mb.weight_n() - 50.099 * 9.81).abs() < 1e-9, "{}", mb.weight_n());
}

#[test]
fn a_larger_uplift_raises_the_contact_force_the_head_settles_under() {
    // Built for 100 N, the drive raised to 130 N: against a fixed wire the strips press with 130 N,
    // and the roof carries that and the weight.
    for name in ["multibody", "en50318-2002"] {
        let mut p = PantographSpec::preset(name).unwrap().build(100.0).unwrap();
        p.set_uplift_n(130.0, 0.0);
        let n = p.strip_count();
        let kw = 20_000.0;
        let mut f = vec![100.0 / n as f64; n];
        for _ in 0..40_000 {
            let damp: Vec<f64> = (0..n).map(|i| f[i] + 300.0 * p.strip_velocity_m_s(i)).collect();
            p.step(5e-4, RoofMotion::default(), &damp);
            f = (0..n).map(|i| 100.0 / n as f64 + kw * p.strip_displacement_m(i)).collect();
        }
        let total: f64 = f.iter().sum();
        // Not exactly 130 N: the multibody frame is not linear (the rack rises by ~5 mm, its lever
        // changes: 0.06 N), and the two-mass frame's 50 N/m roof spring takes 0.4 N of the drive.
        assert!((total - 130.0).abs() < 0.5, "{name}: {total} N");
        assert!((p.roof_force_n() - p.weight_n() - total).abs() < 1e-6, "{name}: roof {}", p.roof_force_n());
    }
}

#[test]
fn lumped_roof_force_follows_the_chains_frequency_response() {
    let spec = PantographSpec::preset("en50318-2002").unwrap();
    let mut p = spec.build(120.0).unwrap();
    let PantographSpec::Lumped(l) = &spec else { unreachable!() };
    let chain = LumpedPantograph::new("check", l.stages.clone(), 120.0);
    let (mm, cc, kk) = chain.matrices();
    let last = l.stages[l.stages.len() - 1];
    let n = l.stages.len();
    let z0 = 1e-3;
    let dt = 2.5e-5;
    for f_hz in [0.7, 3.0, 9.0] {
        let w = 2.0 * PI * f_hz;
        // analytic: (K − ω²M + iωC) ŷ = e_n (k_n + iωc_n) Ẑ, R̂ = (k_n + iωc_n)(Ẑ − ŷ_n)
        let a = DMatrix::from_fn(n, n, |i, j| C::new(kk[(i, j)] - w * w * mm[(i, j)], w * cc[(i, j)]));
        let kn = C::new(last.stiffness_n_per_m, w * last.damping_n_s_per_m);
        let mut rhs = DVector::from_element(n, C::new(0.0, 0.0));
        rhs[n - 1] = kn * z0;
        let y = a.lu().solve(&rhs).unwrap();
        let expected = kn * (C::new(z0, 0.0) - y[n - 1]);
        // simulated: roof z0·sin ωt (the phasor of sin is −i z0), taken at mid-step
        let mut q = p.clone();
        let periods = (40.0 * f_hz).ceil();
        let steps = (periods / f_hz / dt).round() as usize;
        let mut r = Vec::with_capacity(steps);
        for i in 0..steps {
            let tm = (i as f64 + 0.5) * dt;
            q.step(dt, RoofMotion { displacement_m: z0 * (w * tm).sin(), velocity_m_s: z0 * w * (w * tm).cos() }, &[120.0]);
            r.push(q.roof_force_n());
        }
        let keep = ((periods / 2.0).floor() / f_hz / dt).round() as usize;
        let got = phasor(&r, dt, w, keep) * C::new(0.0, 1.0); // per unit z0·e^{iωt}
        let err = (got - expected).norm() / expected.norm();
        assert!(err < 2e-3, "{f_hz} Hz: {got} vs {expected} ({err:.1e})");
        eprintln!("lumped {f_hz} Hz: |R|/Z = {:.1} N/m, error {err:.1e}", expected.norm() / z0);
    }
    p.step(dt, RoofMotion::default(), &[120.0]);
}

#[test]
fn multibody_roof_force_follows_the_linearized_frames_frequency_response() {
    // The head held by a fixed wire through a spring per strip; a damper in hinge O4 lets the
    // frame's transient die out. Linear model in (s, z_left, z_right), strip displacements
    // relative to the roof.
    let spec = PantographSpec::Multibody(MultibodySpec { lower_hinge_damping_n_m_s_per_rad: 300.0, ..MultibodySpec::default() });
    let uplift = 120.0;
    let p0 = spec.build_multibody(uplift).unwrap();
    let lin = p0.linearize();
    let lever = lin.head_lever_m_per_rad;
    let ms = p0.masses().left_strip_mass_kg;
    let (c, ch, kw) = (10.0, 300.0, 5000.0);
    // B_s = ∂(Σ bars+rack m·y)/∂s: the gravity potential at g = 1 without the strips' share at O3.
    let g = p0.geometry();
    let v1 = |s: f64| {
        let q = p0.configuration_at(s).unwrap();
        let a = FrameAngles { theta1_rad: g.theta10_rad + q[0], theta2_rad: g.theta20_rad + q[0] + q[1], theta4_rad: g.theta40_rad + q[2] };
        g.potential_energy_j(&a, p0.masses(), 1.0, 0.0)
    };
    let d1 = |h: f64| (v1(h) - v1(-h)) / (2.0 * h);
    let bs = (4.0 * d1(1e-3) - d1(2e-3)) / 3.0 - 2.0 * ms * lever;
    let mtot = p0.weight_n() / 9.81;
    let cm = [[2.0 * c * lever * lever + ch, -c * lever, -c * lever], [-c * lever, c, 0.0], [-c * lever, 0.0, c]];
    let b = [bs, ms, ms];
    let z0 = 1e-3;
    let dt = 1e-4;
    for f_hz in [1.5, 4.0, 12.0] {
        let w = 2.0 * PI * f_hz;
        let a = DMatrix::from_fn(3, 3, |i, j| {
            let kwij = if i == j && i > 0 { kw } else { 0.0 };
            C::new(lin.stiffness[(i, j)] + kwij - w * w * lin.mass[(i, j)], w * cm[i][j])
        });
        let rhs = DVector::from_fn(3, |i, _| C::new(w * w * z0 * b[i] - if i > 0 { kw * z0 } else { 0.0 }, 0.0));
        let q = a.lu().solve(&rhs).unwrap();
        let expected = C::new(-w * w * mtot * z0 + kw * 2.0 * z0, 0.0) - (q[0] * bs + (q[1] + q[2]) * ms) * (w * w) + (q[1] + q[2]) * kw;
        // simulated: roof z0·cos ωt (phasor z0); each strip on its spring to the fixed wire
        let mut p = p0.clone();
        let periods = (30.0 * f_hz).ceil().max(45.0);
        let steps = (periods / f_hz / dt).round() as usize;
        let mut r = Vec::with_capacity(steps);
        let mut f = [0.5 * uplift, 0.5 * uplift];
        for i in 0..steps {
            let t = (i + 1) as f64 * dt;
            p.step(dt, RoofMotion { displacement_m: z0 * (w * t).cos(), velocity_m_s: -z0 * w * (w * t).sin() }, &f);
            r.push(p.roof_force_n());
            f = [0.5 * uplift + kw * p.strip_displacement_m(0), 0.5 * uplift + kw * p.strip_displacement_m(1)];
        }
        let keep = ((periods / 3.0).floor() / f_hz / dt).round() as usize;
        let got = phasor(&r, dt, w, keep);
        let err = (got - expected).norm() / expected.norm();
        eprintln!("multibody {f_hz} Hz: |R|/Z = {:.1} N/m ({got} vs {expected}), error {err:.1e}", expected.norm() / z0);
        assert!(err < 1e-2, "{f_hz} Hz: {got} vs {expected} ({err:.1e})");
    }
}
