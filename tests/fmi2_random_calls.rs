//! Random FMI 2.0 call sequences (proptest) through the C ABI of every FMU, checked against an
//! independent model of the FMI 2.0 Co-Simulation state machine: every status is one the
//! standard allows in the instance's state, illegal calls are refused with fmi2Error and a
//! logged message, nothing crashes (see `contactline::fuzzing::fmi_calls`).
use contactline::fmu::oscillator::Oscillator;
use contactline::fmi2::Fmi2Model;
use contactline::fmu::{catenary::Catenary, pantograph::Pantograph, train_body::TrainBody};
use contactline::fuzzing::fmi_calls::{decode, install_log_capture, run, Stats};
use proptest::prelude::*;
use std::sync::Mutex;

static TOTAL: Mutex<(usize, usize, usize)> = Mutex::new((0, 0, 0)); // sequences, calls, illegal

fn check<M: Fmi2Model>(bytes: &[u8]) -> Result<Stats, TestCaseError> {
    let calls = decode(bytes);
    let s = run::<M>(&calls).map_err(TestCaseError::fail)?;
    let mut t = TOTAL.lock().unwrap();
    t.0 += 1;
    t.1 += s.calls;
    t.2 += s.illegal;
    Ok(s)
}

fn cases(default: u32) -> u32 {
    std::env::var("CONTACTLINE_FMI_SEQUENCES").ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn report(model: &str) {
    let t = TOTAL.lock().unwrap();
    eprintln!("{model}: so far {} sequences, {} calls ({} illegal in their state) in this process", t.0, t.1, t.2);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(600), failure_persistence: None, ..ProptestConfig::default() })]
    #[test]
    fn oscillator_random_sequences(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        prop_assert!(install_log_capture());
        check::<Oscillator>(&bytes)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(300), failure_persistence: None, ..ProptestConfig::default() })]
    #[test]
    fn pantograph_random_sequences(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        prop_assert!(install_log_capture());
        check::<Pantograph>(&bytes)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(150), failure_persistence: None, ..ProptestConfig::default() })]
    #[test]
    fn catenary_random_sequences(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        prop_assert!(install_log_capture());
        check::<Catenary>(&bytes)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(300), failure_persistence: None, ..ProptestConfig::default() })]
    #[test]
    fn train_body_random_sequences(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        prop_assert!(install_log_capture());
        check::<TrainBody>(&bytes)?;
    }
}

/// A sequence that reaches stepping: the checker's own sanity (it must see fmi2OK steps).
#[test]
fn a_plain_co_simulation_passes_the_checker() {
    assert!(install_log_capture());
    // Setup, EnterInit, ExitInit, 5 steps of 1 ms, GetState, Step, SetState, round trip, Terminate
    let mut b = vec![1u8, 0, 0, 0, 1, 0, 0, 3, 0, 0];
    for _ in 0..5 {
        b.extend([7, 0, 1]);
    }
    b.extend([19, 0, 0, 7, 0, 1, 20, 0, 0, 21, 0, 1, 5, 0, 0]);
    for run_it in [check::<Oscillator>, check::<Pantograph>, check::<Catenary>, check::<TrainBody>] {
        let s = run_it(&b).unwrap();
        assert_eq!(s.errors, 0, "{s:?}");
        assert!(s.ok >= 12, "{s:?}");
    }
    report("after the plain sequences");
}

/// A fixed, seeded batch per FMU whose totals are printed (`--nocapture`): how far the random
/// sequences get (fmi2OK steps, refusals).
#[test]
fn seeded_batch_statistics() {
    assert!(install_log_capture());
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut bytes = || {
        let n = 40 + (seed % 160) as usize;
        (0..n)
            .map(|_| {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                seed as u8
            })
            .collect::<Vec<u8>>()
    };
    for (name, f, n) in [("Oscillator", check::<Oscillator> as fn(&[u8]) -> _, 200), ("Pantograph", check::<Pantograph>, 100), ("Catenary", check::<Catenary>, 50), ("TrainBody", check::<TrainBody>, 100)] {
        let mut sum = Stats::default();
        let mut stepped = 0;
        for _ in 0..n {
            let s = f(&bytes()).unwrap();
            sum.calls += s.calls;
            sum.ok += s.ok;
            sum.errors += s.errors;
            sum.discards += s.discards;
            sum.illegal += s.illegal;
            stepped += (s.ok > 5) as usize;
        }
        eprintln!("{name}: {n} sequences, {} calls: {} fmi2OK, {} fmi2Error ({} illegal in their state), {} fmi2Discard; {stepped} sequences with > 5 fmi2OK", sum.calls, sum.ok, sum.errors, sum.illegal, sum.discards);
    }
}
