//! 8 instances of each FMU stepped in 8 threads of one process give bit-identical results to
//! the same 8 runs one after the other (no global mutable state; the Catenary FMU's shared model
//! cache is read-only once built).
mod common_driver;
use common_driver::*;
use contactline::fmu::oscillator::{vr as o, Oscillator};
use contactline::fmu::catenary::{vr as c, Catenary};
use contactline::fmu::pantograph::{vr as p, Pantograph};
use contactline::fmu::train_body::{vr as t, TrainBody};

const N: usize = 8;

fn serial_and_parallel(run: fn(usize) -> Vec<u64>) -> (Vec<Vec<u64>>, Vec<Vec<u64>>) {
    let serial: Vec<Vec<u64>> = (0..N).map(run).collect();
    let parallel: Vec<Vec<u64>> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..N).map(|i| s.spawn(move || run(i))).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    (serial, parallel)
}

fn oscillator(i: usize) -> Vec<u64> {
    let mut f = Fmu::<Oscillator>::new();
    f.set_real(o::STIFFNESS_N_PER_M, 100.0 + i as f64);
    f.init();
    (0..2000)
        .map(|k| {
            f.set_real(o::FORCE_N, (k as f64 * 1e-3 * (3.0 + i as f64)).sin());
            f.step(1e-3);
            f.real(o::POSITION_M).to_bits()
        })
        .collect()
}

fn pantograph(i: usize) -> Vec<u64> {
    let mut f = Fmu::<Pantograph>::new();
    f.set_string(p::PRESET, contactline::pantograph::PRESETS[i % 4]);
    f.set_real(p::UPLIFT_N, 100.0 + 10.0 * i as f64);
    f.init();
    (0..1000)
        .flat_map(|k| {
            let force = 90.0 + 10.0 * i as f64 + 20.0 * (k as f64 * 0.05).sin();
            f.set_real(p::STRIP1_CONTACT_FORCE_N, force);
            f.set_real(p::STRIP2_CONTACT_FORCE_N, force);
            f.step(1e-3);
            [f.real(p::STRIP1_HEIGHT_M).to_bits(), f.real(p::STRIP2_VELOCITY_M_PER_S).to_bits()]
        })
        .collect()
}

fn train_body(i: usize) -> Vec<u64> {
    let mut f = Fmu::<TrainBody>::new();
    f.set_real(t::IRREGULARITY_STD_M, 1e-3 * (1.0 + i as f64));
    f.set_real(t::START_POSITION_M, 10.0 * i as f64);
    f.init();
    (0..2000)
        .flat_map(|k| {
            f.set_real(t::SPEED_KMH, 250.0 + 5.0 * i as f64);
            f.set_real(t::ROOF_FORCE_N, 600.0 + 50.0 * (k as f64 * 0.01 * (1.0 + i as f64)).sin());
            f.step(1e-3);
            [f.real(t::ROOF_DISPLACEMENT_M).to_bits(), f.real(t::PITCH_RAD).to_bits()]
        })
        .collect()
}

/// A Pantograph–Catenary pair on the built-in benchmark catenary (one shared modal model).
fn coupled(i: usize) -> Vec<u64> {
    let mut pan = Fmu::<Pantograph>::new();
    let mut cat = Fmu::<Catenary>::new();
    let speed = 250.0 + 10.0 * i as f64;
    let uplift = contactline::sim::en50367_mean_force_n(speed);
    pan.set_real(p::UPLIFT_N, uplift);
    cat.set_real(c::PANTOGRAPH_UPLIFT_N, uplift);
    cat.set_real(c::SPEED_KMH, speed);
    cat.set_real(c::START_POSITION_M, 5.0 + i as f64);
    pan.init();
    cat.init();
    cosim(&mut pan, &mut cat, 400, 1e-3, |_, _| {}).into_iter().map(f64::to_bits).collect()
}

#[test]
fn eight_oscillators_in_threads_match_serial_runs_bit_for_bit() {
    let (s, p) = serial_and_parallel(oscillator);
    assert_eq!(s, p);
    assert_ne!(s[0], s[1], "the instances differ from each other");
}

#[test]
fn eight_pantographs_in_threads_match_serial_runs_bit_for_bit() {
    let (s, p) = serial_and_parallel(pantograph);
    assert_eq!(s, p);
}

#[test]
fn eight_coupled_catenaries_in_threads_match_serial_runs_bit_for_bit() {
    // the first initialization builds the benchmark's modal model (once, even when 8 threads ask)
    let (s, p) = serial_and_parallel(coupled);
    assert_eq!(s, p);
    assert!(s.iter().all(|r| r.iter().all(|b| f64::from_bits(*b).is_finite())));
    assert_ne!(s[0], s[1]);
}

#[test]
fn eight_train_bodies_in_threads_match_serial_runs_bit_for_bit() {
    let (s, p) = serial_and_parallel(train_body);
    assert_eq!(s, p);
    assert_ne!(s[0], s[1]);
}
