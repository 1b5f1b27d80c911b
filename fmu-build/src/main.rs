//! `fmu-build`: builds the FMUs' shared libraries and packs `target/fmu/<Name>.fmu`.
//!
//! ```text
//! cargo run --release -p fmu-build                               # build + package all FMUs and target/fmu/vehicle.ssp
//! cargo run --release -p fmu-build -- --write-model-descriptions # regenerate modelDescription/*.xml, docs/fmu-variables.md and systems/vehicle.ssd
//! ```
//!
//! `target/fmu/vehicle.ssp` (SSP 1.0) holds `SystemStructure.ssd` (the vehicle system of
//! [`contactline::fmu::system`]) and the FMUs it uses under `resources/`, packed the same
//! deterministic way.
//!
//! One source of truth: the modelDescription.xml packed into an FMU comes from the generator in
//! the `contactline` library (`fmi2::model_description_xml`), the very code whose GUID the
//! shared library checks; the committed `modelDescription/<Name>.xml` files are a copy, kept
//! equal by the test `tests/fmi2_model_description.rs`.
//!
//! An FMU (FMI 2.0 §2.3) is a zip with:
//! `modelDescription.xml`, `binaries/linux64/<modelIdentifier>.so`, `documentation/index.html`
//! and `resources/` (files from `fmu-build/resources/<Name>/`, if that folder exists; for
//! Catenary and ContactLine also every catenary line `data/*.json`, copied from `data/` at packaging rather
//! than committed twice, see [`data_resources`]).
//! The zips are deterministic: sorted entries, fixed timestamps (1980-01-01) and permissions.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};
use contactline::fmu::{self, FmuSpec};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("fmu-build lives in the workspace").to_path_buf()
}

fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| root.join("target"))
}

/// FMI 2.0 §2.3 platform folder of the running build.
fn platform() -> Result<&'static str> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => Ok("linux64"),
        (os, arch) => bail!("no FMI 2.0 platform folder for {os}/{arch} (only linux64 is packaged)"),
    }
}

fn write_model_descriptions(root: &Path) -> Result<()> {
    let dir = root.join("modelDescription");
    std::fs::create_dir_all(&dir)?;
    for f in fmu::all() {
        let p = dir.join(format!("{}.xml", f.model_name));
        std::fs::write(&p, (f.model_description)()).with_context(|| format!("writing {}", p.display()))?;
        println!("wrote {}", p.display());
    }
    let p = root.join("docs/fmu-variables.md");
    std::fs::write(&p, fmu::variables_reference()).with_context(|| format!("writing {}", p.display()))?;
    println!("wrote {}", p.display());
    let p = root.join("systems/vehicle.ssd");
    std::fs::create_dir_all(p.parent().unwrap())?;
    std::fs::write(&p, fmu::system::committed_vehicle_ssd()).with_context(|| format!("writing {}", p.display()))?;
    println!("wrote {}", p.display());
    Ok(())
}

fn build_libraries(root: &Path, specs: &[FmuSpec]) -> Result<()> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root).args(["build", "--release", "--quiet"]);
    for s in specs {
        cmd.args(["-p", s.package]);
    }
    let status = cmd.status().context("running cargo build for the FMU libraries")?;
    if !status.success() {
        bail!("cargo build of the FMU libraries failed ({status})");
    }
    Ok(())
}

/// Files below `dir`, as (path inside the folder with '/' separators, full path), sorted.
fn files_below(dir: &Path) -> Result<Vec<(String, PathBuf)>> {
    let mut out = Vec::new();
    if !dir.is_dir() {
        return Ok(out);
    }
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d)? {
            let p = e?.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir)?.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/");
                out.push((rel, p));
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Largest shared library an FMU may carry (bytes). The release profile keeps debug info for
/// profiling the `contactline` binary (~40 MB when linked into a cdylib); the FMU packages strip
/// it (`[profile.release.package.<name>-fmu]` in the root Cargo.toml: ~1–4 MB).
const MAX_LIBRARY_BYTES: usize = 15 * 1024 * 1024;

/// What `package` wrote: the FMU and its shared library's size, unzipped and zipped.
struct Packaged {
    path: PathBuf,
    library_bytes: u64,
    library_zipped_bytes: u64,
}

fn package(root: &Path, spec: &FmuSpec, platform: &str) -> Result<Packaged> {
    let target = target_dir(root);
    let lib = target.join("release").join(format!("lib{}.so", spec.package.replace('-', "_")));
    let so = std::fs::read(&lib).with_context(|| format!("reading {}", lib.display()))?;
    if so.len() > MAX_LIBRARY_BYTES {
        bail!(
            "{} is {} bytes, more than the {MAX_LIBRARY_BYTES} an FMU may ship: is its debug info stripped? \
             (the root Cargo.toml needs `[profile.release.package.{}]` with `debug = 0`, `strip = \"debuginfo\"`)",
            lib.display(),
            so.len(),
            spec.package
        );
    }
    let resources = root.join("fmu-build/resources").join(spec.model_name);
    let bytes = fmu_zip(spec, so, &resources, &data_resources(root, spec.model_name)?, platform)?;
    let (library_bytes, library_zipped_bytes) = {
        let mut z = zip::ZipArchive::new(std::io::Cursor::new(&bytes))?;
        let e = z.by_name(&format!("binaries/{platform}/{}.so", spec.model_identifier))?;
        (e.size(), e.compressed_size())
    };
    let out_dir = target.join("fmu");
    std::fs::create_dir_all(&out_dir)?;
    let out = out_dir.join(format!("{}.fmu", spec.model_name));
    let tmp = out.with_extension("fmu.tmp");
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, &out)?;
    Ok(Packaged { path: out, library_bytes, library_zipped_bytes })
}

/// Files of the project's `data/` an FMU carries in its resources besides
/// `fmu-build/resources/<Name>/`, as (path inside resources, file): Catenary and ContactLine get
/// every catenary line, `data/*.json`, and ContactLine every pantograph, `data/pantographs/*.json`
/// (each must read as what it is: a file that does not fails the build rather than going
/// missing from the FMU).
fn data_resources(root: &Path, model_name: &str) -> Result<Vec<(String, PathBuf)>> {
    if !matches!(model_name, "ContactLine" | "Catenary") {
        return Ok(Vec::new());
    }
    let mut out = Vec::new();
    for (rel, p) in files_below(&root.join("data"))? {
        if !rel.ends_with(".json") {
            continue;
        }
        let text = std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?;
        match rel.split_once('/') {
            None => {
                if let Err(e) = contactline::catenary::CatenarySpec::from_json_str(&text) {
                    bail!("data/{rel} does not read as a catenary line ({e}); the Catenary and ContactLine FMUs carry every data/*.json");
                }
            }
            Some(("pantographs", name)) if model_name == "ContactLine" && !name.contains('/') => {
                if let Err(e) = contactline::pantograph::PantographSpec::from_json_str(&text) {
                    bail!("data/{rel} does not read as a pantograph ({e}); the ContactLine FMU carries every data/pantographs/*.json");
                }
            }
            Some(_) => continue,
        }
        out.push((rel, p));
    }
    Ok(out)
}

/// The FMU archive: every entry (with its parent directories) in sorted order, deflated, with
/// the fixed timestamp 1980-01-01 00:00 and fixed permissions, so equal inputs give equal bytes.
/// `extra` are further resources (path inside resources, file); `resources/` wins on a clash.
fn fmu_zip(spec: &FmuSpec, so: Vec<u8>, resources: &Path, extra: &[(String, PathBuf)], platform: &str) -> Result<Vec<u8>> {
    let mut entries: Vec<(String, Vec<u8>, u32)> = vec![
        ("modelDescription.xml".into(), (spec.model_description)().into_bytes(), 0o644),
        (format!("binaries/{platform}/{}.so", spec.model_identifier), so, 0o755),
        ("documentation/index.html".into(), (spec.documentation)().into_bytes(), 0o644),
    ];
    let own = files_below(resources)?;
    for (rel, p) in extra.iter().filter(|(r, _)| !own.iter().any(|(o, _)| o == r)).chain(&own) {
        entries.push((format!("resources/{rel}"), std::fs::read(p)?, 0o644));
    }
    deterministic_zip(entries)
}

/// `target/fmu/vehicle.ssp`: SystemStructure.ssd and the packaged FMUs under resources/.
fn package_ssp(root: &Path) -> Result<PathBuf> {
    let dir = target_dir(root).join("fmu");
    let mut entries: Vec<(String, Vec<u8>, u32)> = vec![("SystemStructure.ssd".into(), fmu::system::packaged_vehicle_ssd().into_bytes(), 0o644)];
    for name in fmu::system::VEHICLE_FMUS {
        let p = dir.join(format!("{name}.fmu"));
        entries.push((format!("resources/{name}.fmu"), std::fs::read(&p).with_context(|| format!("reading {}", p.display()))?, 0o644));
    }
    let out = dir.join("vehicle.ssp");
    let tmp = out.with_extension("ssp.tmp");
    std::fs::write(&tmp, deterministic_zip(entries)?)?;
    std::fs::rename(&tmp, &out)?;
    Ok(out)
}

/// Entries (name, bytes, mode) and their parent directories in sorted order, deflated, with the
/// fixed timestamp 1980-01-01 00:00 and fixed permissions.
fn deterministic_zip(entries: Vec<(String, Vec<u8>, u32)>) -> Result<Vec<u8>> {
    // Directory entries: every parent, and resources/ always (models may look for it).
    let mut dirs: Vec<String> = vec!["resources/".into()];
    for (name, _, _) in &entries {
        let parts: Vec<&str> = name.split('/').collect();
        for k in 1..parts.len() {
            dirs.push(format!("{}/", parts[..k].join("/")));
        }
    }
    dirs.sort();
    dirs.dedup();
    type Entry<'a> = (String, Option<(&'a [u8], u32)>);
    let mut all: Vec<Entry> = dirs.into_iter().map(|d| (d, None)).collect();
    all.extend(entries.iter().map(|(n, b, m)| (n.clone(), Some((b.as_slice(), *m)))));
    all.sort_by(|a, b| a.0.cmp(&b.0));

    let opts = |mode| {
        SimpleFileOptions::default()
            .compression_method(CompressionMethod::Deflated)
            .compression_level(Some(6))
            .last_modified_time(DateTime::DEFAULT)
            .unix_permissions(mode)
    };
    let mut zip = ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for (name, data) in all {
        match data {
            None => zip.add_directory(name.trim_end_matches('/'), opts(0o755))?,
            Some((bytes, mode)) => {
                zip.start_file(name.as_str(), opts(mode))?;
                zip.write_all(bytes)?;
            }
        }
    }
    Ok(zip.finish()?.into_inner())
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = workspace_root();
    match args.iter().map(String::as_str).collect::<Vec<_>>()[..] {
        ["--write-model-descriptions"] => return write_model_descriptions(&root),
        [] => {}
        ["--help"] | ["-h"] => {
            println!("usage: fmu-build [--write-model-descriptions]\n  builds target/fmu/<Name>.fmu for every FMU");
            return Ok(());
        }
        _ => bail!("unknown arguments {args:?} (try --help)"),
    }
    let platform = platform()?;
    let specs = fmu::all();
    build_libraries(&root, &specs)?;
    for s in &specs {
        let p = package(&root, s, platform)?;
        let size = std::fs::metadata(&p.path)?.len();
        println!(
            "{} ({} bytes; {}.so: {} bytes, {} zipped)",
            p.path.strip_prefix(&root).unwrap_or(&p.path).display(),
            size,
            s.model_identifier,
            p.library_bytes,
            p.library_zipped_bytes
        );
    }
    let p = package_ssp(&root)?;
    println!("{} ({} bytes)", p.strip_prefix(&root).unwrap_or(&p).display(), std::fs::metadata(&p)?.len());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fmu_zips_are_deterministic_and_sorted() {
        let spec = fmu::all().into_iter().find(|s| s.model_name == "Oscillator").unwrap();
        let dir = std::env::temp_dir().join(format!("fmu-build-test-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        std::fs::write(dir.join("sub/b.json"), "{}").unwrap();
        std::fs::write(dir.join("a.txt"), "a").unwrap();
        let a = fmu_zip(&spec, vec![1, 2, 3], &dir, &[], "linux64").unwrap();
        let b = fmu_zip(&spec, vec![1, 2, 3], &dir, &[], "linux64").unwrap();
        assert_eq!(a, b);
        let mut z = zip::ZipArchive::new(std::io::Cursor::new(a)).unwrap();
        let names: Vec<String> =
            (0..z.len()).map(|i| z.by_index(i).unwrap().name().unwrap().into_owned()).collect();
        let mut sorted = names.clone();
        sorted.sort();
        assert_eq!(names, sorted, "entries in sorted order");
        for need in [
            "binaries/",
            "binaries/linux64/",
            "binaries/linux64/Oscillator.so",
            "documentation/index.html",
            "modelDescription.xml",
            "resources/",
            "resources/a.txt",
            "resources/sub/",
            "resources/sub/b.json",
        ] {
            assert!(names.iter().any(|n| n == need), "{need} missing in {names:?}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn contact_line_carries_every_line_of_data() {
        let root = workspace_root();
        let names: Vec<String> = data_resources(&root, "ContactLine").unwrap().into_iter().map(|(r, _)| r).collect();
        for need in ["benchmark-catenary.json", "benchmark-20-spans.json", "highspeed-stitched-c350-like.json"] {
            assert!(names.iter().any(|n| n == need), "{need} missing in {names:?}");
        }
        assert!(names.iter().all(|n| n.ends_with(".json")), "{names:?}");
        assert!(data_resources(&root, "TrainBody").unwrap().is_empty());
    }
}
