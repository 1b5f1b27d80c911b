//! The model cache: a built model of a formulation that is costly to build (the sine series'
//! [`ModalModel`], fe-modal's, fe-components' [`ComponentModel`]) kept on disk, so that a process
//! (a run, a study, a Dask worker, an FMU instance) loads it in tens of milliseconds instead of
//! building it in seconds.
//!
//! One file per model, `<formulation>-<32 hex digits>.bin` in the cache directory (by default
//! `$XDG_CACHE_HOME/contactline`, else `~/.cache/contactline`). The name is the XXH3-128 hash of
//! the key: the crate's version, [`MODEL_FORMAT_VERSION`], the constants of the discretization
//! that the description does not carry, and the description itself as canonical JSON (serde's
//! field order, shortest round-trip floats), which includes its discretization (sine terms,
//! modal cut-off). The file:
//!
//! | bytes | content |
//! | --- | --- |
//! | 8 | magic `CLMODAL\0` |
//! | 4 | format version (u32 LE) |
//! | 8 + n | key length (u64 LE) and the key text itself |
//! | 8 | payload length (u64 LE) |
//! | 8 | XXH3-64 of key text and payload (u64 LE) |
//! | … | payload: [`ModalModel::to_bytes`], [`ComponentModel::to_bytes`] |
//!
//! A file is used only if every field matches — magic, version, the whole key text, the length
//! against the file's size, the checksum — and the payload decodes into tables that fit the
//! description's layout; anything else (truncated, bit-flipped, another version, another
//! catenary under a colliding name) is rebuilt and replaced. Files are written to a temporary
//! name in the same directory and renamed into place, so a reader never sees a partial file and
//! concurrent writers leave one complete file.
use crate::catenary::components::ComponentModel;
use crate::catenary::model::{CatenaryModel, Formulation};
use crate::catenary::modal::model::{ModalModel, GRID_SPACING_M, LOW_TERMS_PER_CUTOFF_TERM, MODEL_FORMAT_VERSION};
use crate::catenary::modal::residual::{DROPPER_REACH_M, PAIR_REACH_M};
use crate::catenary::CatenarySpec;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use xxhash_rust::xxh3::{xxh3_128, xxh3_64_with_seed};

const MAGIC: &[u8; 8] = b"CLMODAL\0";

/// Where models are cached, or nowhere.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelCache {
    dir: Option<PathBuf>,
}

/// What [`ModelCache::modal`] did.
#[derive(Clone, Debug, PartialEq)]
pub enum CacheOutcome {
    /// The cache is off: built.
    Disabled,
    /// Read from the cache file.
    Loaded { path: PathBuf },
    /// Built, there was no file; `stored` says whether writing the file worked.
    Built { path: PathBuf, stored: Result<(), String> },
    /// Built because the file could not be used (the reason), then replaced.
    Rebuilt { path: PathBuf, reason: String, stored: Result<(), String> },
}

impl CacheOutcome {
    pub fn loaded(&self) -> bool {
        matches!(self, CacheOutcome::Loaded { .. })
    }
    /// A one-line note for a terminal, or None when there is nothing worth saying.
    pub fn note(&self) -> Option<String> {
        match self {
            CacheOutcome::Rebuilt { path, reason, stored } => Some(format!(
                "model cache {}: {reason}; rebuilt{}",
                path.display(),
                stored.as_ref().err().map(|e| format!(" (not stored: {e})")).unwrap_or_default()
            )),
            CacheOutcome::Built { path, stored: Err(e) } => Some(format!("model cache {}: not stored: {e}", path.display())),
            _ => None,
        }
    }
}

impl ModelCache {
    /// The default directory: `$XDG_CACHE_HOME/contactline`, else `$HOME/.cache/contactline`
    /// (None if neither variable is set to an absolute path).
    pub fn default_dir() -> Option<PathBuf> {
        let abs = |v: Option<std::ffi::OsString>| v.map(PathBuf::from).filter(|p| p.is_absolute());
        abs(std::env::var_os("XDG_CACHE_HOME"))
            .or_else(|| abs(std::env::var_os("HOME")).map(|h| h.join(".cache")))
            .map(|d| d.join("contactline"))
    }

    /// The cache in `dir`.
    pub fn at(dir: impl Into<PathBuf>) -> Self {
        ModelCache { dir: Some(dir.into()) }
    }

    /// No cache: every model is built.
    pub fn disabled() -> Self {
        ModelCache { dir: None }
    }

    /// The command-line choice: `--no-cache`, else `--cache-dir DIR`, else the default directory.
    pub fn from_options(cache_dir: Option<PathBuf>, no_cache: bool) -> Self {
        if no_cache {
            return Self::disabled();
        }
        ModelCache { dir: cache_dir.or_else(Self::default_dir) }
    }

    pub fn dir(&self) -> Option<&Path> {
        self.dir.as_deref()
    }

    /// The key text of a description's modal model.
    pub fn key(spec: &CatenarySpec) -> String {
        Self::key_of(spec, Formulation::Modal)
    }

    /// The key text of a description's model in a cached formulation (`modal`, `fe-modal`,
    /// `fe-components`): the crate's version, the format and every constant of the
    /// discretization that shapes it.
    pub fn key_of(spec: &CatenarySpec, formulation: Formulation) -> String {
        let json = serde_json::to_string(spec).expect("a catenary description serializes");
        let elements = || {
            format!(
                "elements {:?} m, component modes to {:?} x the cut-off",
                crate::catenary::fe_modal::ELEMENT_LENGTH_M,
                crate::catenary::fe_modal::COMPONENT_CUTOFF_FACTOR
            )
        };
        let constants = match formulation {
            Formulation::FeComponents => elements(),
            Formulation::FeModal => format!("grid {GRID_SPACING_M:?} m, {}, residual reach {PAIR_REACH_M:?} m / {DROPPER_REACH_M:?} m", elements()),
            _ => format!("grid {GRID_SPACING_M:?} m, low terms {LOW_TERMS_PER_CUTOFF_TERM:?} per cut-off term, residual reach {PAIR_REACH_M:?} m / {DROPPER_REACH_M:?} m"),
        };
        format!("contactline {} {} model, format {MODEL_FORMAT_VERSION}; {constants}\n{json}", env!("CARGO_PKG_VERSION"), formulation.name())
    }

    /// The file a description's model is kept in.
    pub fn path_for(&self, spec: &CatenarySpec) -> Option<PathBuf> {
        self.path_of(spec, Formulation::Modal)
    }

    /// The file a description's model in `formulation` is kept in.
    pub fn path_of(&self, spec: &CatenarySpec, formulation: Formulation) -> Option<PathBuf> {
        let key = Self::key_of(spec, formulation);
        self.dir.as_ref().map(|d| d.join(format!("{}-{:032x}.bin", formulation.name(), xxh3_128(key.as_bytes()))))
    }

    /// The modal model of `spec`: loaded from the cache if a valid file is there, else built
    /// (and stored).
    pub fn modal(&self, spec: &CatenarySpec) -> Result<(Arc<ModalModel>, CacheOutcome), String> {
        self.modes_of(spec, Formulation::Modal)
    }

    /// The model of `spec` in a formulation stepped by modes (`modal`: the sine series',
    /// `fe-modal`: the finite elements'): loaded from the cache if a valid file is there, else
    /// built (and stored).
    pub fn modes_of(&self, spec: &CatenarySpec, formulation: Formulation) -> Result<(Arc<ModalModel>, CacheOutcome), String> {
        let fe_modal = formulation == Formulation::FeModal;
        self.cached(
            spec,
            formulation,
            || if fe_modal { crate::catenary::fe_modal::build(spec) } else { ModalModel::new(spec) }.map_err(|e| e.to_string()),
            |payload| if fe_modal { crate::catenary::fe_modal::load(spec, payload) } else { ModalModel::from_bytes(spec, payload) },
            ModalModel::to_bytes,
        )
    }

    /// The finite elements' component model of `spec` (`fe-components`): loaded from the cache
    /// if a valid file is there, else built (and stored).
    pub fn components(&self, spec: &CatenarySpec) -> Result<(Arc<ComponentModel>, CacheOutcome), String> {
        self.cached(
            spec,
            Formulation::FeComponents,
            || crate::catenary::components::build(spec).map_err(|e| e.to_string()),
            |payload| crate::catenary::components::load(spec, payload),
            ComponentModel::to_bytes,
        )
    }

    /// The model of `spec` in `formulation`: `load` of the cache file's payload if the file is
    /// there and valid, else `build` (and the file written from `to_bytes`).
    fn cached<T>(
        &self,
        spec: &CatenarySpec,
        formulation: Formulation,
        build: impl FnOnce() -> Result<T, String>,
        load: impl FnOnce(&[u8]) -> Result<T, String>,
        to_bytes: impl FnOnce(&T) -> Vec<u8>,
    ) -> Result<(Arc<T>, CacheOutcome), String> {
        let Some(path) = self.path_of(spec, formulation) else {
            return Ok((Arc::new(build()?), CacheOutcome::Disabled));
        };
        let key = Self::key_of(spec, formulation);
        let reason = match std::fs::read(&path) {
            Ok(bytes) => match decode(&bytes, &key).and_then(load) {
                Ok(m) => return Ok((Arc::new(m), CacheOutcome::Loaded { path })),
                Err(e) => Some(e),
            },
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => Some(format!("cannot read it: {e}")),
        };
        let model = build()?;
        let stored = store(&path, &key, &to_bytes(&model));
        let outcome = match reason {
            None => CacheOutcome::Built { path, stored },
            Some(reason) => CacheOutcome::Rebuilt { path, reason, stored },
        };
        Ok((Arc::new(model), outcome))
    }

    /// The cached formulations' models behind the formulation-neutral interface (the sine
    /// series' and the finite elements', which are cheap, are built).
    pub fn build_model(&self, spec: &CatenarySpec, formulation: Formulation) -> Result<(Arc<dyn CatenaryModel>, CacheOutcome), super::RunError> {
        if spec.is_sectioned() {
            if formulation == Formulation::Modal {
                spec.check_modal().map_err(|e| super::RunError::Invalid(e.to_string()))?;
            }
            // each tension section cached on its own; the outcome reported: a section built
            // (or rebuilt) if any, else a loaded one (by file name, whatever the build order)
            let outcome = std::sync::Mutex::new(Vec::new());
            let m = crate::catenary::sections::SectionedModel::new(
                spec,
                |s| {
                    let (m, o) = self.build_model(s, formulation)?;
                    outcome.lock().unwrap_or_else(|e| e.into_inner()).push(o);
                    Ok(m)
                },
                |e| super::RunError::Invalid(e.to_string()),
            )?;
            let mut all = outcome.into_inner().unwrap_or_else(|e| e.into_inner());
            all.sort_by_key(|o| (o.loaded(), format!("{o:?}")));
            return Ok((Arc::new(m), all.into_iter().next().unwrap_or(CacheOutcome::Disabled)));
        }
        match formulation {
            Formulation::Modal | Formulation::FeModal => {
                let (m, o) = self.modes_of(spec, formulation).map_err(super::RunError::Invalid)?;
                Ok((m, o))
            }
            Formulation::FeComponents => {
                let (m, o) = self.components(spec).map_err(super::RunError::Invalid)?;
                Ok((m, o))
            }
            f => Ok((super::run::build_model(spec, f)?, CacheOutcome::Disabled)),
        }
    }
}

fn checksum(key: &[u8], payload: &[u8]) -> u64 {
    // seed with the key's own hash so that key and payload are both covered, in one pass each
    xxh3_64_with_seed(payload, xxh3_64_with_seed(key, 0x636f_6e74_6163_746c))
}

/// The file's bytes for `key` and `payload`.
pub fn encode(key: &str, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(payload.len() + key.len() + 48);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&MODEL_FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(key.len() as u64).to_le_bytes());
    out.extend_from_slice(key.as_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&checksum(key.as_bytes(), payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// The payload of a cache file, if every check passes; else why not.
pub fn decode<'a>(bytes: &'a [u8], key: &str) -> Result<&'a [u8], String> {
    let mut pos = 0usize;
    let mut take = |n: usize| -> Result<&'a [u8], String> {
        let end = pos.checked_add(n).filter(|&e| e <= bytes.len()).ok_or("the file is truncated")?;
        let s = &bytes[pos..end];
        pos = end;
        Ok(s)
    };
    if take(8)? != MAGIC {
        return Err("not a contactline model file (bad magic)".into());
    }
    let version = u32::from_le_bytes(take(4)?.try_into().expect("4 bytes"));
    if version != MODEL_FORMAT_VERSION {
        return Err(format!("format version {version}, this build reads {MODEL_FORMAT_VERSION}"));
    }
    let klen = u64::from_le_bytes(take(8)?.try_into().expect("8 bytes"));
    let klen = usize::try_from(klen).map_err(|_| "the file is truncated")?;
    if take(klen)? != key.as_bytes() {
        return Err("it holds another model (key differs)".into());
    }
    let plen = u64::from_le_bytes(take(8)?.try_into().expect("8 bytes"));
    let sum = u64::from_le_bytes(take(8)?.try_into().expect("8 bytes"));
    let rest = &bytes[pos..];
    if rest.len() as u64 != plen {
        return Err(format!("payload of {} bytes, the header says {plen}", rest.len()));
    }
    if checksum(key.as_bytes(), rest) != sum {
        return Err("checksum mismatch (corrupt file)".into());
    }
    Ok(rest)
}

/// Write the file atomically: a temporary file in the same directory, flushed, renamed into place.
fn store(path: &Path, key: &str, payload: &[u8]) -> Result<(), String> {
    let dir = path.parent().ok_or("no directory")?;
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.subsec_nanos()).unwrap_or(0);
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("model");
    let tmp = dir.join(format!(".{name}.{}-{nanos}.tmp", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(&encode(key, payload))?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(format!("cannot write {}: {e}", path.display()));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encode_then_decode_gives_the_payload_and_every_damage_is_refused() {
        let key = "k1";
        let payload: Vec<u8> = (0..1000u32).flat_map(|i| i.to_le_bytes()).collect();
        let file = encode(key, &payload);
        assert_eq!(decode(&file, key).unwrap(), &payload[..]);
        assert!(decode(&file, "k2").unwrap_err().contains("key"));
        assert!(decode(&file[..file.len() - 1], key).is_err());
        assert!(decode(&file[..20], key).unwrap_err().contains("truncated"));
        for i in [0, 9, 13, 30, file.len() / 2, file.len() - 1] {
            let mut bad = file.clone();
            bad[i] ^= 0x10;
            assert!(decode(&bad, key).is_err(), "flipped bit in byte {i} not detected");
        }
        let mut other = file.clone();
        other[8..12].copy_from_slice(&(MODEL_FORMAT_VERSION + 1).to_le_bytes());
        assert!(decode(&other, key).unwrap_err().contains("version"));
    }

    #[test]
    fn the_key_covers_the_discretization() {
        let a = CatenarySpec::benchmark();
        let mut b = a.clone();
        b.discretization.modal_cutoff_hz += 1.0;
        let c = ModelCache::at("/tmp");
        assert_ne!(c.path_for(&a), c.path_for(&b));
        assert_eq!(c.path_for(&a), c.path_for(&a.clone()));
        assert!(ModelCache::key(&a).contains(env!("CARGO_PKG_VERSION")));
        assert_eq!(ModelCache::disabled().path_for(&a), None);
    }
}
