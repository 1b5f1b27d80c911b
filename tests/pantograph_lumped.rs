//! Lumped pantographs: free response against analytic natural frequencies; presets and JSON specs.
use contactline::pantograph::{LumpedSpec, PantographSpec, RoofMotion};
use nalgebra::{DMatrix, SymmetricEigen};
use std::f64::consts::PI;

fn undamped(name: &str) -> LumpedSpec {
    let PantographSpec::Lumped(mut l) = PantographSpec::preset(name).unwrap() else { panic!("{name} not lumped") };
    for s in &mut l.stages {
        s.damping_n_s_per_m = 0.0;
    }
    l
}

/// Analytic undamped natural frequencies (Hz) of a chain: roots of det(K − ω²M) = 0 by the
/// quadratic formula (two masses) or the trigonometric solution of the cubic (three masses).
fn analytic_hz(l: &LumpedSpec) -> Vec<f64> {
    let m: Vec<f64> = l.stages.iter().map(|s| s.mass_kg).collect();
    let k: Vec<f64> = l.stages.iter().map(|s| s.stiffness_n_per_m).collect();
    let mut w2 = match m.len() {
        2 => {
            // K = [[k0, −k0], [−k0, k0 + k1]]
            let a = m[0] * m[1];
            let b = -(k[0] * m[1] + (k[0] + k[1]) * m[0]);
            let c = k[0] * k[1];
            let d = (b * b - 4.0 * a * c).sqrt();
            vec![(-b - d) / (2.0 * a), (-b + d) / (2.0 * a)]
        }
        3 => {
            // K = [[k0, −k0, 0], [−k0, k0 + k1, −k1], [0, −k1, k1 + k2]]; det(K − λM) = −(a λ³ + b λ² + c λ + d)
            let (k0, k1, k2) = (k[0], k[1], k[2]);
            let (m0, m1, m2) = (m[0], m[1], m[2]);
            let a = m0 * m1 * m2;
            let b = -(k0 * m1 * m2 + (k0 + k1) * m0 * m2 + (k1 + k2) * m0 * m1);
            let c = k0 * (k1 + k2) * m1 + k0 * (k0 + k1) * m2 - k0 * k0 * m2
                + ((k0 + k1) * (k1 + k2) - k1 * k1) * m0;
            let d = -(k0 * k1 * k2);
            // depressed cubic t³ + p t + q, λ = t − b/3a
            let (bb, cc, dd) = (b / a, c / a, d / a);
            let p = cc - bb * bb / 3.0;
            let q = 2.0 * bb.powi(3) / 27.0 - bb * cc / 3.0 + dd;
            let r = 2.0 * (-p / 3.0).sqrt();
            let phi = (3.0 * q / (p * r)).clamp(-1.0, 1.0).acos() / 3.0;
            (0..3).map(|j| r * (phi - 2.0 * PI * j as f64 / 3.0).cos() - bb / 3.0).collect()
        }
        _ => unreachable!(),
    };
    w2.sort_by(f64::total_cmp);
    w2.iter().map(|x| x.sqrt() / (2.0 * PI)).collect()
}

fn matrices(l: &LumpedSpec) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = l.stages.len();
    let mut m = DMatrix::zeros(n, n);
    let mut k = DMatrix::zeros(n, n);
    for (i, s) in l.stages.iter().enumerate() {
        m[(i, i)] = s.mass_kg;
        k[(i, i)] += s.stiffness_n_per_m;
        if i + 1 < n {
            k[(i + 1, i + 1)] += s.stiffness_n_per_m;
            k[(i, i + 1)] -= s.stiffness_n_per_m;
            k[(i + 1, i)] -= s.stiffness_n_per_m;
        }
    }
    (m, k)
}

#[test]
fn free_response_matches_analytic_natural_frequencies() {
    for name in ["en50318-2002", "benchmark-3mass", "dsa380"] {
        let l = undamped(name);
        let f_an = analytic_hz(&l);
        let n = l.stages.len();
        let (m, k) = matrices(&l);
        let mis = DMatrix::from_fn(n, n, |i, j| if i == j { 1.0 / m[(i, i)].sqrt() } else { 0.0 });
        let eig = SymmetricEigen::new(&mis * &k * &mis);
        for j in 0..n {
            let shape = &mis * eig.eigenvectors.column(j);
            let f_mode = eig.eigenvalues[j].sqrt() / (2.0 * PI);
            let fa = f_an.iter().copied().min_by(|a, b| (a - f_mode).abs().total_cmp(&(b - f_mode).abs())).unwrap();
            let spec = PantographSpec::Lumped(l.clone());
            let mut p = spec.build(70.0).unwrap();
            let mut st = p.state(); // at rest: modal displacement below
            let scale = 1e-2 / shape[0].abs().max(1e-12);
            for i in 0..n {
                st[i] = scale * shape[i];
            }
            p.restore(&st).unwrap();
            let dt = (1.0 / fa) / 400.0;
            let steps = (6.0 / (fa * dt)) as usize;
            let mut xs = Vec::with_capacity(steps);
            for _ in 0..steps {
                p.step(dt, RoofMotion::default(), &[70.0]);
                xs.push(p.strip_displacement_m(0));
            }
            let mut cr = Vec::new();
            for i in 1..xs.len() {
                if xs[i - 1] < 0.0 && xs[i] >= 0.0 {
                    cr.push((i - 1) as f64 * dt + dt * xs[i - 1] / (xs[i - 1] - xs[i]));
                }
            }
            let f_sim = (cr.len() - 1) as f64 / (cr.last().unwrap() - cr[0]);
            assert!(((f_sim - fa) / fa).abs() < 1e-6, "{name} mode {j}: simulated {f_sim} Hz, analytic {fa} Hz");
        }
        let built = contactline::pantograph::LumpedPantograph::new(name, l.stages.clone(), 70.0);
        for (a, b) in built.natural_frequencies_hz().iter().zip(&f_an) {
            assert!(((a - b) / b).abs() < 1e-9, "{name}: {a} vs {b}");
        }
    }
}

#[test]
fn lumped_static_equilibrium_and_response_to_extra_force() {
    let mut p = PantographSpec::preset("en50318-2002").unwrap().build(120.0).unwrap();
    assert_eq!(p.strip_count(), 1);
    assert_eq!(p.static_uplift_n(), 120.0);
    for _ in 0..1000 {
        p.step(1e-3, RoofMotion::default(), &[120.0]);
    }
    assert_eq!(p.strip_displacement_m(0), 0.0);
    // 10 N more than the uplift pushes the head down by 10/k1 + 10/k2 at rest
    for _ in 0..200_000 {
        p.step(1e-3, RoofMotion::default(), &[130.0]);
    }
    let expect = -10.0 / 4200.0 - 10.0 / 50.0;
    assert!((p.strip_displacement_m(0) - expect).abs() < 1e-6, "{} vs {expect}", p.strip_displacement_m(0));
}

#[test]
fn specs_parse_validate_and_name_bad_fields() {
    for name in contactline::pantograph::PRESETS {
        let s = PantographSpec::preset(name).unwrap();
        let json = serde_json::to_string(&s).unwrap();
        assert_eq!(PantographSpec::from_json_str(&json).unwrap(), s, "{name}");
        assert_eq!(PantographSpec::from_arg(name).unwrap(), s);
    }
    assert!(PantographSpec::preset("sss400").unwrap_err().to_string().contains("sss400"));
    let e = PantographSpec::from_json_str(r#"{"model":"multibody","masses":{"link_mass_kg":-2}}"#).unwrap_err();
    assert!(e.to_string().contains("masses.link_mass_kg") && e.to_string().contains("-2"), "{e}");
    let e = PantographSpec::from_json_str(r#"{"model":"multibody","frame":{"l2_m":0}}"#).unwrap_err();
    assert!(e.to_string().contains("frame.l2_m"), "{e}");
    let e = PantographSpec::from_json_str(r#"{"model":"multibody","frame":{"l9_m":1}}"#).unwrap_err();
    assert!(e.to_string().contains("l9_m"), "{e}");
    let e = PantographSpec::from_json_str(r#"{"model":"lumped","stages":[{"mass_kg":7,"stiffness_n_per_m":-1}]}"#)
        .unwrap_err();
    assert!(e.to_string().contains("stages[0].stiffness_n_per_m"), "{e}");
    let e = PantographSpec::from_json_str(r#"{"model":"lumped","stages":[],"extra":1}"#).unwrap_err();
    assert!(e.to_string().contains("extra"), "{e}");
    let e = PantographSpec::from_json_str(r#"{"model":"multibody","frame":{"l1_m":"x"}}"#).unwrap_err();
    assert!(e.to_string().contains("frame.l1_m") && e.to_string().contains("\"x\""), "{e}");
    let e = PantographSpec::from_json_str(r#"{"model":"lumped","stages":[{"mass_kg":true,"stiffness_n_per_m":1}]}"#)
        .unwrap_err();
    assert!(e.to_string().contains("stages[0].mass_kg"), "{e}");
    // an infeasible frame is reported at build
    let mut p = contactline::pantograph::FrameParameters::reference();
    p.l4_m *= 1.1;
    let e = PantographSpec::multibody_with(p).build(70.0).err().unwrap();
    assert!(e.to_string().contains("infeasible"), "{e}");
}

#[test]
fn lumped_heads_follow_a_static_roof_displacement() {
    for name in ["en50318-2002", "benchmark-3mass"] {
        let mut p = PantographSpec::preset(name).unwrap().build(70.0).unwrap();
        let roof = RoofMotion { displacement_m: 0.01, velocity_m_s: 0.0 };
        for _ in 0..300_000 {
            p.step(1e-3, roof, &[70.0]);
        }
        assert!((p.strip_displacement_m(0) - 0.01).abs() < 1e-7, "{name}: {}", p.strip_displacement_m(0));
        assert!(p.strip_velocity_m_s(0).abs() < 1e-7);
    }
}
