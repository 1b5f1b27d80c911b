//! The importing side (`contactline::master::import`) against the packaged FMUs: failing calls are
//! errors naming the function and carrying the FMU's logged message, never crashes.
//!
//! Needs `cargo run --release -p fmu-build` first (scripts/test-all runs it); without the
//! files each test says so and passes.
use contactline::master::import::{Fmu, ImportError};
use std::path::PathBuf;

fn fmu(name: &str) -> Option<PathBuf> {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"));
    let p = target.join("fmu").join(format!("{name}.fmu"));
    if p.exists() {
        Some(p)
    } else {
        eprintln!("SKIPPED: {} missing (run `cargo run --release -p fmu-build` first)", p.display());
        None
    }
}

#[test]
fn catenary_fmu_loads_steps_and_reports_failures() {
    let Some(path) = fmu("Catenary") else { return };
    let f = Fmu::open(&path).unwrap();
    assert_eq!(f.model_identifier, "Catenary");
    assert!(f.unzipped_dir().join("modelDescription.xml").is_file());
    assert!(matches!(f.vr("no_such_variable"), Err(ImportError::NoVariable { .. })));
    let k = f.vr("contact_stiffness_n_per_m").unwrap();
    let [force, position] = f.vrs(["strip1_contact_force_n", "position_m"]).unwrap();
    {
        let mut c = f.instantiate("import-test", false).unwrap();
        c.setup_experiment(0.0, None).unwrap();
        // A refused value: fmi2SetReal's status becomes an error naming the function, the
        // instance and what the FMU logged.
        let e = c.set_real(&[k], &[-1.0]).unwrap_err().to_string();
        assert!(e.contains("fmi2SetReal") && e.contains("fmi2Error") && e.contains("import-test"), "{e}");
        assert!(e.contains("contact_stiffness_n_per_m"), "the FMU's message is attached: {e}");
        // Illegal call order: stepping before initialization.
        let e = c.do_step(0.0, 1e-3).unwrap_err().to_string();
        assert!(e.contains("fmi2DoStep"), "{e}");
    }
    // The instance above ended in the error state; a fresh one runs.
    let mut c = f.instantiate("import-test-2", false).unwrap();
    c.setup_experiment(0.0, None).unwrap();
    c.enter_initialization_mode().unwrap();
    c.exit_initialization_mode().unwrap();
    let [f0, x0] = c.get_reals(&[force, position]).unwrap();
    assert!(f0 > 0.0 && x0 == 5.0, "{f0} {x0}");
    for i in 0..10 {
        c.do_step(i as f64 * 1e-3, 1e-3).unwrap();
    }
    let [_, x] = c.get_reals(&[force, position]).unwrap();
    assert!(x > x0);
    assert!(matches!(c.set_real(&[k, k], &[1.0]), Err(ImportError::Argument { .. })));
    let dir = f.unzipped_dir().to_path_buf();
    drop(c);
    drop(f);
    assert!(!dir.exists(), "the temporary directory is removed");
}

#[test]
fn wrong_guid_is_an_instantiate_error() {
    let Some(path) = fmu("Pantograph") else { return };
    let mut f = Fmu::open(&path).unwrap();
    f.guid = "{00000000-0000-0000-0000-000000000000}".into();
    let e = f.instantiate("wrong-guid", false).err().expect("refused").to_string();
    assert!(e.contains("fmi2Instantiate") && e.contains("NULL"), "{e}");
    assert!(e.to_lowercase().contains("guid"), "the FMU's message is attached: {e}");
}

#[test]
fn cosim_command_fails_cleanly_on_a_bad_fmu_directory() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_contactline"))
        .args(["cosim", "--fmus", "/nonexistent-dir"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("Pantograph.fmu") && err.contains("No such file"), "{err}");
}
