//! What the FMUs accept from a master beyond the layer's own checks (finite, min/max): the range
//! of each Real parameter and input the physics is built for, the length of strings, and which
//! files a `catenary_file` (Catenary) or `irregularity_file` (TrainBody) parameter may name.
//!
//! File policy (`catenary_file`, `irregularity_file`), see SECURITY.md:
//! - empty: the built-in benchmark catenary;
//! - a relative path: looked up in the FMU's resources folder, and it must stay inside it — no
//!   `..` component, and after resolving symbolic links the file must still lie in the
//!   resources folder;
//! - an absolute path: allowed (a user's own catenary), but like any file it must be a regular
//!   file (not a directory, FIFO, device or socket: a FIFO is never opened, so the master never
//!   blocks) of at most [`crate::limits::MAX_INPUT_FILE_BYTES`] bytes of UTF-8 text.
use std::path::{Component, Path, PathBuf};

use crate::fmi2::{Value, Variable};
use crate::limits::{read_text_file, FileKind, MAX_INPUT_FILE_BYTES};

/// Longest string parameter an FMU keeps (the FMI layer refuses longer ones), bytes.
pub const MAX_PATH_BYTES: usize = 4096;

/// (value reference, lowest, highest) for a Real variable of one FMU.
pub type Range = (u32, f64, f64);

/// Checks `value` of `var` against `ranges`; the message says the range.
pub fn check_range(ranges: &[Range], var: &Variable, value: &Value) -> Result<(), String> {
    if let Value::Real(x) = value {
        if let Some(&(_, lo, hi)) = ranges.iter().find(|r| r.0 == var.vr) {
            if !(*x >= lo && *x <= hi) {
                return Err(format!("outside the range the model is built for, [{lo}, {hi}]"));
            }
        }
    }
    Ok(())
}

/// Resolves a file parameter by the policy of the module doc: `None` (empty name) for the built-in data.
pub fn resolve_resource_file(name: &str, resource_dir: Option<&Path>, what: &str) -> Result<Option<PathBuf>, String> {
    if name.is_empty() {
        return Ok(None);
    }
    if name.len() > MAX_PATH_BYTES {
        return Err(format!("{what} is {} bytes long, longer than the limit of {MAX_PATH_BYTES}", name.len()));
    }
    let p = Path::new(name);
    if p.is_absolute() {
        return Ok(Some(p.to_path_buf()));
    }
    if p.components().any(|c| !matches!(c, Component::Normal(_) | Component::CurDir)) {
        return Err(format!("{what} {name:?}: a relative path must stay inside the FMU's resources folder (no `..`); give an absolute path for a file elsewhere"));
    }
    let Some(r) = resource_dir else {
        return Err(format!("{what} {name:?} is relative but the master gave no fmuResourceLocation; give an absolute path"));
    };
    if !r.is_dir() {
        return Err(format!("{what} {name:?} is relative but the resources folder {:?} does not exist (fmuResourceLocation)", r.display().to_string()));
    }
    let full = r.join(p);
    // Symbolic links inside resources must not lead out of it.
    if let (Ok(root), Ok(real)) = (r.canonicalize(), full.canonicalize()) {
        if !real.starts_with(&root) {
            return Err(format!("{what} {name:?} leads out of the FMU's resources folder (to {:?}); give an absolute path for a file elsewhere", real.display().to_string()));
        }
    }
    Ok(Some(full))
}

/// Reads a resolved file parameter: a regular UTF-8 file of bounded size, never a FIFO.
pub fn read_resource_text(path: &Path, what: &str) -> Result<String, String> {
    read_text_file(path, what, FileKind::RegularOnly, MAX_INPUT_FILE_BYTES)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn relative_paths_stay_in_resources() {
        let d = std::env::temp_dir().join(format!("contactline-res-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(d.join("res/sub")).unwrap();
        std::fs::write(d.join("res/sub/a.json"), "{}").unwrap();
        std::fs::write(d.join("outside.json"), "{}").unwrap();
        let r = d.join("res");
        assert_eq!(resolve_resource_file("", Some(&r), "f").unwrap(), None);
        assert_eq!(resolve_resource_file("sub/a.json", Some(&r), "f").unwrap(), Some(r.join("sub/a.json")));
        assert!(resolve_resource_file("../outside.json", Some(&r), "f").unwrap_err().contains("stay inside"));
        assert!(resolve_resource_file("sub/../../outside.json", Some(&r), "f").unwrap_err().contains("stay inside"));
        std::os::unix::fs::symlink(d.join("outside.json"), r.join("link.json")).unwrap();
        assert!(resolve_resource_file("link.json", Some(&r), "f").unwrap_err().contains("leads out"));
        assert!(resolve_resource_file("a.json", None, "f").unwrap_err().contains("no fmuResourceLocation"));
        assert!(resolve_resource_file("a.json", Some(&d.join("nope")), "f").unwrap_err().contains("does not exist"));
        let abs = d.join("outside.json");
        assert_eq!(resolve_resource_file(abs.to_str().unwrap(), Some(&r), "f").unwrap(), Some(abs));
        assert!(resolve_resource_file(&"a".repeat(5000), Some(&r), "f").unwrap_err().contains("limit"));
        std::fs::remove_dir_all(&d).unwrap();
    }
}

/// Largest contact force (per strip) or roof force an FMU step may take or return, N: some ten
/// times the largest forces of a regular run (EN 50367 permits at most 350 N mean + 3σ on the
/// contact); beyond it the coupling has failed, and the step says so instead of going on.
pub const MAX_CONTACT_FORCE_N: f64 = 1.0e4;
