//! Catenary models for the FMUs, built once per catenary description, formulation and process
//! and shared by the instances that use them (a benchmark modal model is ~230 MB and seconds of
//! work; the finite-element model is cheap to build but the same rule keeps it simple).

use std::sync::{Arc, Mutex, OnceLock};

use crate::catenary::{CatenaryModel, CatenarySpec, Formulation};

/// Catenary models kept built per process.
pub const MODEL_CACHE: usize = 4;

/// The model of `formulation` for the catenary description `spec_json` (canonical JSON).
///
/// The cache keeps the [`MODEL_CACHE`] most recently built models (instances hold their own
/// reference, so an evicted model lives on while it is used): a master that loads many
/// catenaries one after the other does not accumulate their models. With `disk_cache` a modal
/// model not built yet in this process comes from the user's model cache
/// ([`crate::sim::ModelCache`]) when a valid file is there, and is stored there otherwise.
pub fn catenary_model(spec_json: &str, formulation: Formulation, disk_cache: bool) -> Result<Arc<dyn CatenaryModel>, String> {
    type Cache = Vec<(String, Formulation, Arc<dyn CatenaryModel>)>;
    static CACHE: OnceLock<Mutex<Cache>> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(Vec::new()));
    // The lock is held while a model is built: instances initialized at once in several threads
    // build it once, not once each.
    let mut c = cache.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, _, m)) = c.iter().find(|(k, f, _)| k == spec_json && *f == formulation) {
        return Ok(m.clone());
    }
    let spec = CatenarySpec::from_json_str(spec_json).map_err(|e| e.to_string())?;
    let m = if disk_cache {
        let (m, outcome) = crate::sim::ModelCache::from_options(None, false).build_model(&spec, formulation).map_err(|e| e.to_string())?;
        // what the CLI prints as a note (a corrupt cache file rebuilt), through the FMU's logger
        if let Some(n) = outcome.note() {
            crate::fmi2::note(n);
        }
        m
    } else {
        crate::sim::run::build_model(&spec, formulation).map_err(|e| e.to_string())?
    };
    if c.len() >= MODEL_CACHE {
        c.remove(0);
    }
    c.push((spec_json.to_string(), formulation, m.clone()));
    Ok(m)
}
