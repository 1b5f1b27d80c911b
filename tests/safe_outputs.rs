//! The CLI's outputs (`--out`): atomic writes (temporary file, then rename), no overwriting of
//! files contactline did not write unless `--force`, a full disk or an unwritable folder reported
//! clearly, and earlier results left intact.
use contactline::csv_out::OutDir;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_contactline");

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("contactline-safe-out-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// `contactline run` on the small test catenary (a second of work), output into `out`.
fn run(out: &Path, extra: &[&str]) -> Output {
    Command::new(BIN)
        .current_dir(root())
        .args(["run", "--scenario", "tests/data/small-scenario.json", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn partials(d: &Path) -> Vec<String> {
    fs::read_dir(d).unwrap().filter_map(|e| e.ok()).map(|e| e.file_name().to_string_lossy().into_owned()).filter(|n| n.contains(".partial-")).collect()
}

#[test]
fn a_failed_write_leaves_the_earlier_file_and_no_temporary() {
    let d = tmp("atomic");
    let mut out = OutDir::create(&d).unwrap();
    out.write("a.csv", b"first\n").unwrap();
    let e = out
        .write_with("a.csv", |tmp: &Path| -> Result<(), std::io::Error> {
            fs::write(tmp, b"half a fi").unwrap();
            Err(std::io::Error::from_raw_os_error(28))
        })
        .unwrap_err();
    assert!(e.to_string().contains("No space left"), "{e}");
    assert_eq!(fs::read(d.join("a.csv")).unwrap(), b"first\n");
    assert!(partials(&d).is_empty(), "{:?}", partials(&d));
    // a successful write replaces the file in one rename
    out.write("a.csv", b"second\n").unwrap();
    assert_eq!(fs::read(d.join("a.csv")).unwrap(), b"second\n");
    assert!(partials(&d).is_empty());
    fs::remove_dir_all(&d).unwrap();
}

#[test]
fn foreign_files_are_kept_unless_force() {
    let d = tmp("force");
    fs::write(d.join("run.csv"), "my own notes\n").unwrap();
    let o = run(&d, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("refusing to overwrite") && stderr(&o).contains("run.csv"), "{}", stderr(&o));
    assert_eq!(fs::read_to_string(d.join("run.csv")).unwrap(), "my own notes\n");
    assert!(!d.join("contact_force.png").exists(), "nothing is written when a file is in the way");
    let o = run(&d, &["--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(fs::read_to_string(d.join("run.csv")).unwrap().starts_with("time_s,"));
    // contactline's own files may be rewritten by the next run without --force
    let o = run(&d, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(partials(&d).is_empty());
    fs::remove_dir_all(&d).unwrap();
}

#[test]
fn an_unwritable_folder_is_reported_before_the_run() {
    let d = tmp("unwritable");
    let out = d.join("ro");
    fs::create_dir_all(&out).unwrap();
    // as root, permissions do not stop writes: the immutable attribute does (ext4, tmpfs)
    let immutable = Command::new("chattr").arg("+i").arg(&out).status().map(|s| s.success()).unwrap_or(false);
    if !immutable {
        use std::os::unix::fs::PermissionsExt;
        fs::set_permissions(&out, fs::Permissions::from_mode(0o555)).unwrap();
        if fs::write(out.join("probe"), b"x").is_ok() {
            eprintln!("SKIPPED: cannot make a folder unwritable here");
            return;
        }
    }
    let o = run(&out, &[]);
    if immutable {
        let _ = Command::new("chattr").arg("-i").arg(&out).status();
    }
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("output directory is not writable"), "{}", stderr(&o));
    // below a regular file: cannot even be created
    fs::write(d.join("file"), b"x").unwrap();
    let o = run(&d.join("file/sub"), &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("creating output directory"), "{}", stderr(&o));
    let _ = fs::remove_dir_all(&d);
}

/// A disk that fills up: a small tmpfs where we may mount one (root), else a file-size limit
/// (RLIMIT_FSIZE, with SIGXFSZ ignored so that the write fails with EFBIG instead).
#[test]
fn a_full_disk_is_reported_and_earlier_results_stay() {
    let d = tmp("full");
    let mnt = d.join("disk");
    fs::create_dir_all(&mnt).unwrap();
    let mounted = Command::new("mount").args(["-t", "tmpfs", "-o", "size=4m", "tmpfs"]).arg(&mnt).output().map(|o| o.status.success()).unwrap_or(false);
    let o = run(&mnt, &[]);
    assert!(o.status.success(), "first run: {}", stderr(&o));
    let before: Vec<(String, Vec<u8>)> = ["run.csv", "contact_force.png", "uplift.png"].iter().map(|n| (n.to_string(), fs::read(mnt.join(n)).unwrap())).collect();
    let o = if mounted {
        // leave less room than one run.csv needs
        let free = 4 * 1024 * 1024 - before.iter().map(|b| b.1.len()).sum::<usize>() - 64 * 1024;
        let _ = fs::write(mnt.join("filler"), vec![0u8; free.saturating_sub(100 * 1024)]);
        run(&mnt, &[])
    } else {
        let cmd = format!(
            "trap '' XFSZ; ulimit -f 256; exec {BIN} run --scenario tests/data/small-scenario.json --out {}",
            mnt.display()
        );
        Command::new("bash").current_dir(root()).args(["-c", &cmd]).output().unwrap()
    };
    let msg = stderr(&o);
    if mounted {
        let _ = fs::remove_file(mnt.join("filler"));
    }
    let after: Vec<(String, Vec<u8>)> = before.iter().map(|(n, _)| (n.clone(), fs::read(mnt.join(n)).unwrap())).collect();
    let left = partials(&mnt);
    if mounted {
        let _ = Command::new("umount").arg(&mnt).status();
    }
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(msg.contains("disk is full") || msg.contains("file-size limit"), "{msg}");
    assert!(msg.contains("earlier file, if any, is left as it was"), "{msg}");
    assert!(before == after, "earlier results changed");
    assert!(left.is_empty(), "temporary files left: {left:?}");
    let _ = fs::remove_dir_all(&d);
}

/// PNG signature and IHDR size of `path`; its length in bytes.
fn png_size(path: &Path) -> ((u32, u32), usize) {
    let b = fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(b.len() > 24 && &b[..8] == b"\x89PNG\r\n\x1a\n" && &b[12..16] == b"IHDR", "{} is not a PNG", path.display());
    ((u32::from_be_bytes(b[16..20].try_into().unwrap()), u32::from_be_bytes(b[20..24].try_into().unwrap())), b.len())
}

#[test]
fn run_out_writes_the_force_and_uplift_plots() {
    // one pantograph: one force panel; two: a panel each (taller); the uplift figure has two panels
    for (tag, extra, force_px) in [("plots-one", &[][..], (1400, 620)), ("plots-two", &["--pantographs", "2", "--spacing-m", "30"][..], (1400, 940))] {
        let d = tmp(tag);
        let out = d.join("out");
        let o = run(&out, extra);
        assert!(o.status.success(), "{tag}: {}", stderr(&o));
        for (name, px) in [("contact_force.png", force_px), ("uplift.png", (1400, 900))] {
            let (size, bytes) = png_size(&out.join(name));
            assert_eq!(size, px, "{tag} {name}");
            // curves, shading, text: far more than a blank or text-only image (a few kB)
            assert!(bytes > 80_000, "{tag} {name}: only {bytes} bytes");
        }
        fs::remove_dir_all(&d).unwrap();
    }
}
