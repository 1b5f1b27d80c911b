//! The car body alone: bounce and pitch frequencies against the closed form, free motion
//! against the analytic solution, the response to a sine track against its frequency response,
//! the static sag under a roof force.
use contactline::vehicle::{CarBody, CarBodySpec, TrackProfile};
use std::f64::consts::PI;
use std::sync::Arc;

fn body(spec: CarBodySpec, track: TrackProfile, mounts: &[f64]) -> CarBody {
    let forces = vec![600.0; mounts.len()];
    CarBody::new(spec, Arc::new(track), 100.0, mounts, &forces).unwrap()
}

#[test]
fn bounce_and_pitch_frequencies_match_the_closed_form() {
    let spec = CarBodySpec::default();
    let (fb, fp) = spec.natural_frequencies_hz();
    // the documented defaults: bounce 0.97 Hz, pitch 1.18 Hz
    assert!((fb - 0.975).abs() < 0.01 && (fp - 1.176).abs() < 0.01, "{fb} {fp}");
    let (zb, zp) = spec.damping_ratios();
    let m = spec.mass_kg;
    let a = 0.5 * spec.bogie_spacing_m;
    let (k, c) = (spec.secondary_stiffness_n_per_m, spec.secondary_damping_n_s_per_m);
    // closed form, written out independently of the spec's helpers
    let wb = (2.0 * k / m).sqrt();
    let wp = (2.0 * k * a * a / spec.pitch_inertia_kg_m2).sqrt();
    assert!((2.0 * PI * fb - wb).abs() < 1e-12 * wb && (2.0 * PI * fp - wp).abs() < 1e-12 * wp);
    assert!((zb - 2.0 * c / (2.0 * (2.0 * k * m).sqrt())).abs() < 1e-15);
    let ev = body(spec.clone(), TrackProfile::Flat, &[-8.0]).continuous_eigenvalues();
    assert_eq!(ev.len(), 2);
    for ((sigma, wd), (w, z)) in ev.iter().zip([(wb, zb), (wp, zp)]) {
        assert!((wd - w * (1.0 - z * z).sqrt()).abs() < 1e-9 * w, "damped ω {wd} vs {}", w * (1.0 - z * z).sqrt());
        assert!((sigma + z * w).abs() < 1e-9 * w, "decay {sigma} vs {}", -z * w);
    }
    // undamped: exactly the closed-form frequencies
    let undamped = CarBodySpec { secondary_damping_n_s_per_m: 0.0, ..spec };
    let ev = body(undamped, TrackProfile::Flat, &[0.0]).continuous_eigenvalues();
    assert!((ev[0].1 - wb).abs() < 1e-9 * wb && (ev[1].1 - wp).abs() < 1e-9 * wp, "{ev:?}");
}

/// z(t) of a damped oscillator released from z0 at rest.
fn free(z0: f64, w: f64, zeta: f64, t: f64) -> f64 {
    let wd = w * (1.0 - zeta * zeta).sqrt();
    z0 * (-zeta * w * t).exp() * ((wd * t).cos() + zeta * w / wd * (wd * t).sin())
}

#[test]
fn free_bounce_and_pitch_follow_the_analytic_motion() {
    let spec = CarBodySpec::default();
    let (fb, fp) = spec.natural_frequencies_hz();
    let (zb, zp) = spec.damping_ratios();
    for (mode, z0, th0) in [("bounce", 0.01, 0.0), ("pitch", 0.0, 0.001)] {
        let mut b = body(spec.clone(), TrackProfile::Flat, &[-8.0, 5.0]);
        let mut s = b.state();
        s[1] = z0;
        s[2] = th0;
        b.restore(&s).unwrap();
        let dt = 1e-3;
        let mut worst: f64 = 0.0;
        for i in 1..=8000 {
            b.step(dt, 83.0, &[600.0, 600.0]);
            let t = i as f64 * dt;
            let (z, th) = b.bounce_pitch();
            let (ez, eth) = (free(z0, 2.0 * PI * fb, zb, t), free(th0, 2.0 * PI * fp, zp, t));
            worst = worst.max(((z - ez) / 0.01).abs()).max(((th - eth) / 0.001).abs());
            // the roof at a mount moves with bounce and pitch
            let r = b.roof(1);
            assert!((r.displacement_m - (z + 5.0 * th)).abs() < 1e-15);
        }
        assert!(worst < 1e-9, "{mode}: worst deviation {worst:e} of the amplitude");
    }
}

#[test]
fn a_sine_track_excites_bounce_by_its_frequency_response() {
    // One wavelength, bogies in phase (λ = 2a/integer would excite bounce only): λ = 19 m.
    let spec = CarBodySpec::default();
    let lambda = 19.0 * 3.0;
    let om = 2.0 * PI / lambda;
    let amp = 1e-3;
    let v = 250.0 / 3.6;
    let w = om * v;
    let mut b = body(spec.clone(), TrackProfile::Sines(vec![(om, amp, 0.0)]), &[0.0]);
    let dt = 1e-3;
    let period = 2.0 * PI / w;
    let steps = (30.0 / dt) as usize;
    let keep = ((10.0 * period) / dt).round() as usize; // whole periods at the end
    let (mut re, mut im) = (0.0, 0.0);
    for i in 1..=steps {
        b.step(dt, v, &[600.0]);
        if i > steps - keep {
            let t = i as f64 * dt;
            let z = b.bounce_pitch().0;
            re += z * (w * t).cos();
            im += z * (w * t).sin();
        }
    }
    let got = 2.0 * (re * re + im * im).sqrt() / keep as f64;
    // bogies: both see amp·cos(Ω wb/2) (wheelset mean); both in phase since 2a = λ/3.
    let (k, c, m) = (spec.secondary_stiffness_n_per_m, spec.secondary_damping_n_s_per_m, spec.mass_kg);
    let wheel = (om * spec.wheelbase_m / 2.0).cos();
    let bogie_phase = (om * 9.5).cos(); // w1 + w2 = 2 amp·wheel·cos(Ω a)·sin(Ωx)
    let num = (k * k + (w * c) * (w * c)).sqrt() * 2.0 * amp * wheel * bogie_phase.abs();
    let den = ((2.0 * k - m * w * w).powi(2) + (2.0 * w * c).powi(2)).sqrt();
    let expected = num / den;
    assert!((got - expected).abs() < 2e-3 * expected, "bounce amplitude {got} vs {expected}");
}

#[test]
fn a_roof_force_sags_the_body_statically() {
    let spec = CarBodySpec::default();
    let mut b = body(spec.clone(), TrackProfile::Flat, &[-8.0]);
    for _ in 0..60_000 {
        b.step(1e-3, 80.0, &[600.0 + 1000.0]);
    }
    let (z, th) = b.bounce_pitch();
    let a = 0.5 * spec.bogie_spacing_m;
    let k = spec.secondary_stiffness_n_per_m;
    assert!((z + 1000.0 / (2.0 * k)).abs() < 1e-9, "sag {z}");
    assert!((th - 8.0 * 1000.0 / (2.0 * k * a * a)).abs() < 1e-10, "pitch {th}");
    assert!((b.roof(0).displacement_m - (z - 8.0 * th)).abs() < 1e-15);
}

#[test]
fn the_body_starts_at_rest_on_the_track_and_restores_bit_for_bit() {
    let mut b = body(CarBodySpec::default(), TrackProfile::builtin(1e-3).unwrap(), &[-8.0]);
    let r = b.roof(0);
    assert_eq!((r.displacement_m, r.velocity_m_s), (0.0, 0.0), "roof reported from the start state");
    let s = b.state();
    let mut copy = b.clone();
    for _ in 0..100 {
        b.step(1e-3, 80.0, &[650.0]);
    }
    copy.restore(&s).unwrap();
    for _ in 0..100 {
        copy.step(1e-3, 80.0, &[650.0]);
    }
    assert_eq!(b.state(), copy.state());
    assert!(b.roof(0).displacement_m.abs() > 1e-6, "the track moves the body");
    assert!(b.restore(&s[..3]).is_err());
    assert!(CarBody::new(CarBodySpec { mass_kg: -1.0, ..CarBodySpec::default() }, Arc::new(TrackProfile::Flat), 0.0, &[0.0], &[1.0]).unwrap_err().contains("mass_kg"));
}
