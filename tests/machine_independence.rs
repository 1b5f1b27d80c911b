//! The same inputs give the same bits on every machine: no result may depend on which variant of
//! an elementary function the C library picks for the CPU (glibc picks FMA variants of sin, cos,
//! exp, log, pow… where the CPU has fused multiply-adds, and their last bits differ from the
//! plain ones). Each run here is made twice, once as usual and once with glibc's CPU-specific
//! variants switched off (`GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA`), and the two must agree to
//! the last bit: the time series byte for byte, every statistic bit for bit.
//!
//! Not covered here: which SIMD kernels this program and the matrix products pick (AVX-512,
//! AVX2 or none). Those are tested bit-equal to their portable twins in the unit tests
//! (`catenary::kernels`, `catenary::screen`); under valgrind, which hides AVX-512, the default
//! run gives the same bits too.
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_contactline");
const PLAIN_LIBM: &str = "glibc.cpu.hwcaps=-AVX2,-FMA";

/// `c` with glibc's tunables set to `tunables`, or with none.
fn with_tunables<'a>(c: &'a mut Command, tunables: Option<&str>) -> &'a mut Command {
    match tunables {
        Some(t) => c.env("GLIBC_TUNABLES", t),
        None => c.env_remove("GLIBC_TUNABLES"),
    }
}

/// `contactline run --json --out dir` with the model built anew (the cache would hide the build),
/// its JSON without the wall-clock figures, and the time-series CSV.
fn run(args: &[&str], tunables: Option<&str>, dir: &Path) -> (serde_json::Value, String) {
    let _ = std::fs::remove_dir_all(dir);
    let mut c = Command::new(BIN);
    c.args(["run", "--json", "--no-cache", "--out"]).arg(dir).args(args);
    let out = with_tunables(&mut c, tunables).output().expect("contactline runs");
    assert!(out.status.success(), "contactline run {args:?} fails: {}", String::from_utf8_lossy(&out.stderr));
    let mut json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    for k in ["wall_s", "real_time_factor"] {
        json.as_object_mut().expect("one object").remove(k);
    }
    let csv = std::fs::read_to_string(dir.join("run.csv")).expect("run.csv");
    let _ = std::fs::remove_dir_all(dir);
    (json, csv)
}

fn same_bits_with_the_plain_c_library(what: &str, args: &[&str]) {
    let tmp = std::env::temp_dir().join(format!("contactline-machine-{}-{what}", std::process::id()));
    // `--out` creates only the last level of its directory
    std::fs::create_dir_all(&tmp).expect("a temporary directory");
    let (j0, c0) = run(args, None, &tmp.join("usual"));
    let (j1, c1) = run(args, Some(PLAIN_LIBM), &tmp.join("plain"));
    // serde_json prints each f64 by its shortest round trip: equal text is equal bits
    assert_eq!(j0.to_string(), j1.to_string(), "{what}: the statistics depend on the C library's variants");
    assert!(c0.lines().count() > 1000, "{what}: a short series");
    let first = c0.lines().zip(c1.lines()).position(|(a, b)| a != b);
    assert!(first.is_none() && c0.len() == c1.len(), "{what}: the series differ from line {first:?}");
    let _ = std::fs::remove_dir(&tmp);
}

/// The C library's own sines with the given tunables, as bits (printed by the ignored test below
/// in a child process: tunables are read at start-up).
fn sines_of_the_c_library(tunables: Option<&str>) -> String {
    let mut c = Command::new(std::env::current_exe().expect("this test binary"));
    c.args(["c_library_sines", "--exact", "--ignored", "--nocapture", "--test-threads=1"]);
    let out = with_tunables(&mut c, tunables).output().expect("the test binary runs");
    let text = String::from_utf8_lossy(&out.stdout);
    // the harness may print its own words before the first line
    text.lines().filter_map(|l| l.find("sin ").map(|k| &l[k..])).collect::<Vec<_>>().join("\n")
}

#[test]
#[ignore = "run by switching_off_the_c_librarys_variants_changes_its_results in a child process"]
fn c_library_sines() {
    for i in 0..2000 {
        let x = 0.001 + i as f64 * 0.0137;
        println!("sin {:x} {:x} {:x}", x.sin().to_bits(), x.exp().to_bits(), (x + 1.0).ln().to_bits());
    }
}

/// glibc picks FMA variants where the CPU has FMA and AVX2.
#[cfg(target_arch = "x86_64")]
fn glibc_has_fma_variants() -> bool {
    cfg!(target_env = "gnu") && std::arch::is_x86_feature_detected!("fma") && std::arch::is_x86_feature_detected!("avx2")
}

#[cfg(not(target_arch = "x86_64"))]
fn glibc_has_fma_variants() -> bool {
    false
}

/// The check below is not empty: on a glibc machine with FMA, the tunables do change what the C
/// library computes (so a result that used it would move).
#[test]
fn switching_off_the_c_librarys_variants_changes_its_results() {
    let (usual, plain) = (sines_of_the_c_library(None), sines_of_the_c_library(Some(PLAIN_LIBM)));
    assert_eq!(usual.lines().count(), 2000);
    if glibc_has_fma_variants() {
        assert_ne!(usual, plain, "GLIBC_TUNABLES={PLAIN_LIBM} changed nothing: the checks below would prove nothing");
    } else {
        eprintln!("no glibc with FMA variants here: the checks below compare a run with itself");
    }
}

#[test]
fn the_default_run_is_the_same_with_the_plain_c_library() {
    same_bits_with_the_plain_c_library("default", &[]);
}

#[test]
fn the_finite_element_run_is_the_same_with_the_plain_c_library() {
    same_bits_with_the_plain_c_library("fe", &["--catenary-model", "fe"]);
}

#[test]
fn a_car_body_on_a_rough_track_under_a_deviated_wire_is_the_same_with_the_plain_c_library() {
    same_bits_with_the_plain_c_library(
        "rough",
        &["--pantograph", "en50318-2002", "--speed-kmh", "350", "--train-body", "--deviation-rms-mm", "5", "--deviation-seed", "3"],
    );
}
