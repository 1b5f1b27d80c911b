//! CSV output with SI-unit column names, and an output directory that never overwrites files it
//! did not write.
//!
//! CSV format: a header row of column names, then one row per sample; fields separated by `,`,
//! rows by `\n`; numbers in Rust's shortest round-trip form (parsing the text gives the same bits
//! back): plain decimal (`{}`) for 0 and 10⁻⁴ ≤ |v| < 10¹⁵, exponent form (`{:e}`, e.g. `-3e-7`)
//! otherwise; non-finite values as `NaN`, `inf`, `-inf`. Column names carry their SI
//! unit as a suffix, e.g. `time_s,position_m,force_strip1_raw_n`; they must be non-empty and
//! made of `a–z`, `0–9` and `_` only, so no quoting is ever needed.
use std::collections::BTreeSet;
use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Name of the manifest file [`OutDir`] keeps in each output directory.
pub const MANIFEST: &str = ".contactline-out";

#[derive(Debug, thiserror::Error)]
pub enum OutError {
    #[error("CSV column name {0:?} must be non-empty and use only a-z, 0-9 and _ (e.g. \"time_s\")")]
    BadColumnName(String),
    #[error("CSV column {name:?} has {len} values, but column {first:?} has {expected}")]
    ColumnLength { name: String, len: usize, first: String, expected: usize },
    #[error("CSV needs at least one column")]
    NoColumns,
    #[error("output file name {0:?} must be a plain file name (no directories, not {MANIFEST})")]
    BadFileName(String),
    #[error("refusing to overwrite {0}: it exists and was not written by contactline (not listed in {MANIFEST}); move it away or choose another --out")]
    WouldOverwrite(PathBuf),
    // The io::Error is printed in the message and deliberately not a `#[source]`: the CLI
    // prints the chain of sources too, which said the cause twice.
    #[error("writing CSV: {0}")]
    Write(io::Error),
    #[error("{what} {path}: {cause}")]
    Io { what: &'static str, path: PathBuf, cause: io::Error },
    #[error("output directory {0}: its parent {1} does not exist (--out creates at most the last directory level)")]
    NoParent(PathBuf, PathBuf),
    #[error("output directory {0} (--out) exists and is not a directory")]
    NotADirectory(PathBuf),
    #[error("writing {path}: {message}{}; the earlier file, if any, is left as it was", if message.contains("os error 28") { " (the disk is full)" } else { "" })]
    Writer { path: PathBuf, message: String },
}

fn io_err<'a>(what: &'static str, path: &'a Path) -> impl FnOnce(io::Error) -> OutError + 'a {
    move |cause| OutError::Io { what, path: path.to_path_buf(), cause }
}

/// Shortest round-trip text of `v`: plain decimal for 0 and 10⁻⁴ ≤ |v| < 10¹⁵, else exponent form.
fn number(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Writes `columns` (name, values; all the same length) as CSV to `w`. See the module doc for
/// the format. Errors before writing anything if a name is invalid or lengths differ.
pub fn write_csv<W: Write>(mut w: W, columns: &[(&str, &[f64])]) -> Result<(), OutError> {
    let Some(&(first, first_vals)) = columns.first() else { return Err(OutError::NoColumns) };
    for &(name, vals) in columns {
        let ok = !name.is_empty() && name.bytes().all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_');
        if !ok {
            return Err(OutError::BadColumnName(name.to_string()));
        }
        if vals.len() != first_vals.len() {
            return Err(OutError::ColumnLength {
                name: name.to_string(),
                len: vals.len(),
                first: first.to_string(),
                expected: first_vals.len(),
            });
        }
    }
    let mut text = String::new();
    let names: Vec<&str> = columns.iter().map(|c| c.0).collect();
    text.push_str(&names.join(","));
    text.push('\n');
    for i in 0..first_vals.len() {
        for (j, (_, vals)) in columns.iter().enumerate() {
            if j > 0 {
                text.push(',');
            }
            text.push_str(&number(vals[i]));
        }
        text.push('\n');
    }
    w.write_all(text.as_bytes()).map_err(OutError::Write)
}

/// An output directory (the CLI's `--out`). It is created if missing, and checked to be
/// writable at once (so an unwritable folder is reported before a long run, not after it). A file
/// may be written in it only if it does not exist yet, or if it is listed in the directory's
/// manifest [`MANIFEST`] — i.e. contactline wrote it before (in this or an earlier run) — or if
/// the directory was opened with `force` (`--force`: foreign files may be replaced, and are then
/// listed). Names are added to the manifest *before* the file is written, so an interrupted run
/// can still be redone. Nothing is ever deleted.
///
/// Every file is written atomically: into a temporary file beside it (`.NAME.partial-PID.EXT`),
/// flushed to the disk, then renamed over the old one. A failure (full disk, I/O error, a writer
/// that fails) removes the temporary file and leaves the earlier result as it was.
#[derive(Debug)]
pub struct OutDir {
    dir: PathBuf,
    /// file names listed in the manifest (earlier runs and this one)
    owned: BTreeSet<String>,
    force: bool,
}

/// The message of a failed write: a full disk or a file-size limit is said so plainly.
fn write_error(path: &Path, e: io::Error) -> OutError {
    let what = match e.raw_os_error() {
        Some(28) => "writing (the disk is full; the earlier file, if any, is left as it was)",
        Some(27) => "writing (the file-size limit was reached; the earlier file, if any, is left as it was)",
        Some(122) => "writing (the disk quota is exhausted; the earlier file, if any, is left as it was)",
        _ => "writing (the earlier file, if any, is left as it was)",
    };
    OutError::Io { what, path: path.to_path_buf(), cause: e }
}

impl OutDir {
    /// Creates `dir` (and parents) if needed and reads its manifest, if any; never replaces a
    /// foreign file.
    pub fn create(dir: impl AsRef<Path>) -> Result<Self, OutError> {
        Self::create_with(dir, false)
    }

    /// [`OutDir::create`]; with `force`, files not written by contactline may be replaced.
    pub fn create_with(dir: impl AsRef<Path>, force: bool) -> Result<Self, OutError> {
        let dir = dir.as_ref().to_path_buf();
        // Only the last level is created: a mistyped `--out /nonexistent/deep/dir` is refused
        // rather than creating a whole tree.
        if !dir.is_dir() {
            if fs::metadata(&dir).is_ok() {
                return Err(OutError::NotADirectory(dir.clone()));
            }
            let parent = dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
            if fs::symlink_metadata(&dir).is_err() && fs::metadata(parent).is_err() {
                return Err(OutError::NoParent(dir.clone(), parent.to_path_buf()));
            }
            match fs::create_dir(&dir) {
                Err(e) if !(e.kind() == io::ErrorKind::AlreadyExists && dir.is_dir()) => return Err(io_err("creating output directory", &dir)(e)),
                _ => {}
            }
        }
        // A probe file: an unwritable folder (permissions, read-only file system, full disk) is
        // reported now, before anything runs.
        let probe = dir.join(format!(".contactline-probe-{}", std::process::id()));
        let written = fs::File::create(&probe).and_then(|mut f| f.write_all(b"probe").and_then(|_| f.sync_all()));
        let _ = fs::remove_file(&probe);
        written.map_err(|e| OutError::Io { what: "output directory is not writable (--out):", path: dir.clone(), cause: e })?;
        let manifest = dir.join(MANIFEST);
        let owned = match fs::read_to_string(&manifest) {
            Ok(text) => text.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with('#')).map(String::from).collect(),
            Err(e) if e.kind() == io::ErrorKind::NotFound => BTreeSet::new(),
            Err(e) => return Err(OutError::Io { what: "reading", path: manifest, cause: e }),
        };
        Ok(OutDir { dir, owned, force })
    }

    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Claims file `name` for writing and returns its full path. Errors if `name` is not a
    /// plain file name, or if the file exists, is not in the manifest and `force` is off.
    pub fn claim(&mut self, name: &str) -> Result<PathBuf, OutError> {
        let plain = !name.is_empty()
            && name != MANIFEST
            && name != "."
            && name != ".."
            && !name.contains(['/', '\\', '\n', '\r'])
            && Path::new(name).file_name().map_or(false, |f| f == name);
        if !plain {
            return Err(OutError::BadFileName(name.to_string()));
        }
        let path = self.dir.join(name);
        if !self.owned.contains(name) {
            // symlink_metadata: a dangling symlink also counts as "exists"
            if !self.force && fs::symlink_metadata(&path).is_ok() {
                return Err(OutError::WouldOverwrite(path));
            }
            self.owned.insert(name.to_string());
            let manifest = self.dir.join(MANIFEST);
            let mut text = String::from("# files written by contactline; it may overwrite exactly these\n");
            for n in &self.owned {
                text.push_str(n);
                text.push('\n');
            }
            atomic_write(&manifest, |tmp| fs::write(tmp, text.as_bytes()).map_err(|e| write_error(&manifest, e)))?;
        }
        Ok(path)
    }

    /// Claims `name` and writes it atomically with `write`, which gets a temporary path (with the
    /// same extension) to create; on success that file is renamed to `name`.
    pub fn write_with<E: std::fmt::Display>(&mut self, name: &str, write: impl FnOnce(&Path) -> Result<(), E>) -> Result<PathBuf, OutError> {
        let path = self.claim(name)?;
        let p = path.clone();
        atomic_write(&path, |tmp| write(tmp).map_err(|e| OutError::Writer { path: p, message: e.to_string() }))?;
        Ok(path)
    }

    /// Claims `name` and writes `bytes` to it (atomically).
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<PathBuf, OutError> {
        let path = self.claim(name)?;
        atomic_write(&path, |tmp| {
            let mut f = fs::File::create(tmp).map_err(|e| write_error(&path, e))?;
            f.write_all(bytes).map_err(|e| write_error(&path, e))
        })?;
        Ok(path)
    }

    /// Claims `name` and writes `columns` to it as CSV ([`write_csv`]).
    pub fn write_csv(&mut self, name: &str, columns: &[(&str, &[f64])]) -> Result<PathBuf, OutError> {
        let mut buf = Vec::new();
        write_csv(&mut buf, columns)?; // validate before claiming anything
        self.write(name, &buf)
    }
}

/// Writes `path` through a temporary file beside it: `write` creates the temporary file, which
/// is then flushed to the disk and renamed over `path`. On any failure the temporary file is
/// removed and `path` is untouched.
pub fn atomic_write<E: From<OutError>>(path: &Path, write: impl FnOnce(&Path) -> Result<(), E>) -> Result<(), E> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let (stem, ext) = match name.rsplit_once('.') {
        Some((s, e)) if !s.is_empty() => (s.to_string(), format!(".{e}")),
        _ => (name.clone(), String::new()),
    };
    let tmp = dir.join(format!(".{stem}.partial-{}{ext}", std::process::id()));
    let result = write(&tmp).and_then(|()| {
        let f = fs::File::open(&tmp).map_err(|e| E::from(write_error(path, e)))?;
        f.sync_all().map_err(|e| E::from(write_error(path, e)))?;
        fs::rename(&tmp, path).map_err(|e| E::from(OutError::Io { what: "renaming the finished file to", path: path.to_path_buf(), cause: e }))
    });
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("contactline-csv-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn csv_header_and_round_trip_numbers() {
        let t = [0.0, 0.0005, 0.001];
        let f = [110.25, 0.1 + 0.2, -3.0e-7];
        let mut buf = Vec::new();
        write_csv(&mut buf, &[("time_s", &t), ("force_strip1_raw_n", &f)]).unwrap();
        let text = String::from_utf8(buf).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "time_s,force_strip1_raw_n");
        assert_eq!(lines.len(), 4);
        assert_eq!(lines[1], "0,110.25");
        let back: f64 = lines[2].split(',').nth(1).unwrap().parse().unwrap();
        assert_eq!(back.to_bits(), (0.1f64 + 0.2).to_bits());
        assert_eq!(lines[3], "0.001,-3e-7");
        assert_eq!((number(1e300), number(-0.0), number(f64::NAN)), ("1e300".into(), "-0".into(), "NaN".into()));
    }

    #[test]
    fn csv_rejects_bad_input() {
        let a = [1.0, 2.0];
        let b = [1.0];
        assert!(matches!(write_csv(Vec::new(), &[]), Err(OutError::NoColumns)));
        assert!(matches!(write_csv(Vec::new(), &[("a_m", &a), ("b_m", &b)]), Err(OutError::ColumnLength { .. })));
        for bad in ["", "Force N", "x,m", "t\"s"] {
            assert!(matches!(write_csv(Vec::new(), &[(bad, &a)]), Err(OutError::BadColumnName(_))), "{bad}");
        }
    }

    #[test]
    fn out_dir_never_overwrites_foreign_files() {
        let d = tmp("outdir");
        fs::create_dir_all(&d).unwrap();
        fs::write(d.join("notes.txt"), "mine").unwrap();

        let mut out = OutDir::create(&d).unwrap();
        let e = out.write("notes.txt", b"x").unwrap_err();
        assert!(e.to_string().contains("notes.txt"), "{e}");
        assert_eq!(fs::read_to_string(d.join("notes.txt")).unwrap(), "mine");

        let cols: [(&str, &[f64]); 1] = [("time_s", &[0.0, 1.0])];
        out.write_csv("run.csv", &cols).unwrap();
        out.write_csv("run.csv", &cols).unwrap(); // own file, same run
        assert!(matches!(out.claim("../escape.csv"), Err(OutError::BadFileName(_))));
        assert!(matches!(out.claim(MANIFEST), Err(OutError::BadFileName(_))));
        drop(out);

        // a later run may overwrite run.csv (in the manifest) but still not notes.txt
        let mut again = OutDir::create(&d).unwrap();
        again.write("run.csv", b"new\n").unwrap();
        assert_eq!(fs::read_to_string(d.join("run.csv")).unwrap(), "new\n");
        assert!(matches!(again.write("notes.txt", b"x"), Err(OutError::WouldOverwrite(_))));
        let manifest = fs::read_to_string(d.join(MANIFEST)).unwrap();
        assert!(manifest.lines().any(|l| l == "run.csv") && !manifest.contains("notes.txt"), "{manifest}");
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn out_dir_creates_only_the_last_level() {
        let d = tmp("nested").join("a/b");
        // two missing levels: refused, nothing created
        assert!(matches!(OutDir::create(&d), Err(OutError::NoParent(..))));
        assert!(!d.parent().unwrap().exists());
        fs::create_dir_all(d.parent().unwrap()).unwrap();
        let mut out = OutDir::create(&d).unwrap();
        let p = out.claim("fig.png").unwrap();
        assert_eq!(p, d.join("fig.png"));
        assert!(d.is_dir());
        fs::remove_dir_all(d.parent().unwrap().parent().unwrap()).unwrap();
    }
}
