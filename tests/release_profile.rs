//! The FMUs rely on unwinding: every `fmi2*` entry point catches panics (`catch_unwind` in
//! src/fmi2/abi.rs) and turns them into fmi2Error. With `panic = "abort"` a panic would kill the
//! master's process instead. This test fails if any profile of the workspace, or a cargo config,
//! switches to aborting.
use std::path::Path;

fn profiles_abort(toml: &str) -> Vec<String> {
    let mut section = String::new();
    let mut bad = Vec::new();
    for line in toml.lines() {
        let l = line.trim();
        if l.starts_with('[') {
            section = l.to_string();
            continue;
        }
        let compact: String = l.chars().filter(|c| !c.is_whitespace()).collect();
        if section.starts_with("[profile") && compact.starts_with("panic=") && !compact.starts_with("panic=\"unwind\"") {
            bad.push(format!("{section} {l}"));
        }
    }
    bad
}

#[test]
fn release_profile_keeps_unwinding() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut bad = Vec::new();
    for f in ["Cargo.toml", "fmu-build/Cargo.toml", "fmu-build/catenary-fmu/Cargo.toml", "fmu-build/pantograph-fmu/Cargo.toml", "fmu-build/oscillator-fmu/Cargo.toml"] {
        if let Ok(text) = std::fs::read_to_string(root.join(f)) {
            bad.extend(profiles_abort(&text).into_iter().map(|b| format!("{f}: {b}")));
        }
    }
    for f in [".cargo/config.toml", ".cargo/config"] {
        if let Ok(text) = std::fs::read_to_string(root.join(f)) {
            if text.contains("panic=abort") || text.contains("panic = \"abort\"") {
                bad.push(format!("{f} sets panic=abort"));
            }
        }
    }
    assert!(bad.is_empty(), "the FMUs need panic = \"unwind\" (catch_unwind in every fmi2* function): {bad:?}");
    // and the detector itself works
    assert_eq!(profiles_abort("[profile.release]\npanic = \"abort\"\n").len(), 1);
    assert!(profiles_abort("[profile.release]\npanic = \"unwind\"\n").is_empty());
    // this very build unwinds
    assert!(std::panic::catch_unwind(|| panic!("unwinds")).is_err());
}
