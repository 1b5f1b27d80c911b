//! The FMUs rely on unwinding: every `fmi2*` entry point catches panics (`catch_unwind` in
//! src/fmi2/abi.rs) and turns them into fmi2Error. With `panic = "abort"` a panic would kill the
//! master's process instead. This test fails if any profile of the workspace, or a cargo config,
//! switches to aborting. It also checks that the FMU libraries are built stripped while the
//! `contactline` binary keeps the debug info profiling needs.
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
    let mut manifests = vec!["Cargo.toml".to_string(), "fmu-build/Cargo.toml".to_string()];
    manifests.extend(contactline::fmu::all().iter().map(|f| format!("fmu-build/{}/Cargo.toml", f.package)));
    for f in &manifests {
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

/// The settings of `[section]` in a Cargo.toml, as (key, value) with spaces removed.
fn section(toml: &str, name: &str) -> Option<Vec<(String, String)>> {
    let mut inside = false;
    let mut found = None::<Vec<(String, String)>>;
    for line in toml.lines() {
        let l = line.trim();
        if l.starts_with('[') {
            inside = l == format!("[{name}]");
            if inside {
                found.get_or_insert_with(Vec::new);
            }
            continue;
        }
        if let (true, Some((k, v))) = (inside, l.split_once('=')) {
            let v = v.split('#').next().unwrap_or("");
            found.get_or_insert_with(Vec::new).push((k.trim().to_string(), v.chars().filter(|c| !c.is_whitespace()).collect()));
        }
    }
    found
}

#[test]
fn fmu_libraries_are_stripped_and_the_binary_keeps_its_debug_info() {
    // Every FMU's shared library ships without debug info (<= 15 MB, fmu-build refuses more):
    // the debug info of the linked crates is stripped when the cdylib is linked.
    let toml = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml")).unwrap();
    for f in contactline::fmu::all() {
        let name = format!("profile.release.package.{}", f.package);
        let s = section(&toml, &name).unwrap_or_else(|| panic!("Cargo.toml has no [{name}] (strip = \"debuginfo\", debug = 0) for {}.fmu", f.model_name));
        let get = |k: &str| s.iter().find(|(key, _)| key == k).map(|(_, v)| v.as_str());
        assert!(matches!(get("strip"), Some("\"debuginfo\"" | "\"symbols\"" | "true")), "[{name}] must strip the debug info: {s:?}");
        assert!(matches!(get("debug"), Some("0" | "false" | "\"none\"")), "[{name}] needs debug = 0: {s:?}");
    }
    // `perf record target/release/contactline run` keeps line tables.
    let release = section(&toml, "profile.release").expect("[profile.release]");
    assert!(release.iter().any(|(k, v)| k == "debug" && v != "0" && v != "false"), "[profile.release] keeps debug info for profiling: {release:?}");
    assert!(!release.iter().any(|(k, _)| k == "strip"), "[profile.release] must not strip the contactline binary: {release:?}");
}

#[test]
fn built_fmu_libraries_fit_in_15_mb() {
    // Built by `cargo build --release --workspace` or `cargo run --release -p fmu-build`; skipped when absent.
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target"));
    for f in contactline::fmu::all() {
        let so = target.join("release").join(format!("lib{}.so", f.package.replace('-', "_")));
        let Ok(m) = std::fs::metadata(&so) else {
            eprintln!("SKIPPED: {} missing", so.display());
            continue;
        };
        assert!(m.len() <= 15 * 1024 * 1024, "{} is {} bytes (> 15 MB): not stripped?", so.display(), m.len());
    }
}
