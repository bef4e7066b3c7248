//! Atomic writes: a temporary beside the target, renamed over it once complete.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Why an output was not written. The message names the file the user asked for (never the
/// temporary) and the cause, on one line.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {source}")]
pub struct WriteError {
    /// The output the user asked for.
    pub path: String,
    /// The cause (a full disk is `No space left on device`).
    #[source]
    pub source: std::io::Error,
}

/// The temporary that stands for `target` while it is written: `.<name>.tmp-<pid>` in the
/// same folder (so the final rename never crosses file systems).
pub fn temp_name(target: &Path) -> PathBuf {
    let name = target.file_name().map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    let parent = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    parent.join(format!(".{name}.tmp-{}", std::process::id()))
}

/// Write `bytes` to `path` atomically: into [`temp_name`], synced, then renamed over `path`.
/// On any error the temporary is removed and `path` keeps its previous contents (or stays
/// absent); stale temporaries of dead processes beside `path` are removed first.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// [`write_atomic`] for output produced piecewise: `fill` writes into a buffered writer on the
/// temporary (a large CSV log needs no copy in memory); the file appears at `path` only when
/// `fill` succeeded and the data is synced. A `path` that is a device or FIFO (`/dev/stdout`)
/// is written in place; through a symbolic link the linked file is replaced and the link kept;
/// a folder is an error.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    let err = |source| WriteError { path: path.display().to_string(), source };
    // a device or FIFO (`/dev/stdout`, `/dev/null`) is written in place: there is nothing to
    // swap, and a rename would replace the device node by a regular file
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => {
            return Err(err(std::io::Error::new(std::io::ErrorKind::IsADirectory, "it is a folder")));
        }
        Ok(m) if !m.is_file() => {
            let mut w =
                std::io::BufWriter::new(std::fs::OpenOptions::new().write(true).open(path).map_err(err)?);
            return fill(&mut w).and_then(|()| w.flush()).map_err(err);
        }
        _ => {}
    }
    // through a symbolic link: the file it names is replaced, the link kept
    let resolved = match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => std::fs::canonicalize(path).map_err(err)?,
        _ => path.to_path_buf(),
    };
    let tmp = temp_name(&resolved);
    if let (Some(dir), Some(name)) = (tmp.parent(), resolved.file_name()) {
        remove_stale(dir, &format!(".{}.tmp-", name.to_string_lossy()));
    }
    let written = (|| {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        fill(&mut w)?;
        let f = w.into_inner().map_err(std::io::IntoInnerError::into_error)?;
        f.sync_all()?;
        std::fs::rename(&tmp, &resolved)
    })();
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(err(e));
    }
    Ok(())
}

/// Whether process `pid` may still be running (Linux: `/proc/<pid>` exists; elsewhere a
/// temporary is only taken as stale after a day).
fn alive(pid: u32, modified: Option<std::time::SystemTime>) -> bool {
    if pid == std::process::id() {
        return true;
    }
    let proc = Path::new("/proc");
    if proc.join("self").exists() {
        return proc.join(pid.to_string()).exists();
    }
    let day = std::time::Duration::from_secs(24 * 3600);
    modified.and_then(|m| m.elapsed().ok()).is_none_or(|age| age < day)
}

/// Remove the entries of `dir` named `<prefix><pid>` (optionally followed by `.old`) whose
/// process no longer runs: what a killed run left behind. Returns how many were removed;
/// entries that cannot be removed are left (this is a clean-up, never an error).
pub fn remove_stale(dir: &Path, prefix: &str) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else { return 0 };
    let mut removed = 0;
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix(prefix) else { continue };
        let digits = rest.strip_suffix(".old").unwrap_or(rest);
        let Ok(pid) = digits.parse::<u32>() else { continue };
        let Ok(meta) = entry.metadata() else { continue };
        if alive(pid, meta.modified().ok()) {
            continue;
        }
        let path = entry.path();
        let gone = if meta.is_dir() { std::fs::remove_dir_all(&path) } else { std::fs::remove_file(&path) };
        removed += usize::from(gone.is_ok());
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("hfic-io-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn write_replaces_whole_and_leaves_no_temporary() {
        let d = scratch("write");
        let f = d.join("out.json");
        write_atomic(&f, b"{\"a\": 1}").unwrap();
        write_atomic(&f, b"{}").unwrap();
        assert_eq!(std::fs::read(&f).unwrap(), b"{}");
        let names: Vec<_> = std::fs::read_dir(&d).unwrap().flatten().map(|e| e.file_name()).collect();
        assert_eq!(names, vec![std::ffi::OsString::from("out.json")]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_failed_write_keeps_the_old_file_and_names_the_target() {
        let d = scratch("fail");
        let f = d.join("out.json");
        std::fs::write(&f, "old").unwrap();
        // a folder where the temporary goes makes creating it fail
        std::fs::create_dir(temp_name(&f)).unwrap();
        let e = write_atomic(&f, b"new").unwrap_err();
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "old");
        let msg = e.to_string();
        assert!(
            msg.starts_with(&format!("cannot write {}: ", f.display())) && !msg.contains(".tmp-"),
            "{msg}"
        );
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_failing_writer_leaves_the_old_file() {
        let d = scratch("with");
        let f = d.join("log.csv");
        write_atomic_with(&f, |w| writeln!(w, "t,q")).unwrap();
        let e = write_atomic_with(&f, |w| {
            writeln!(w, "half")?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "t,q\n");
        assert!(e.to_string().ends_with("log.csv: disk full"), "{e}");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn devices_are_written_in_place_and_links_kept() {
        // `--out /dev/null` (or /dev/stdout) writes to the device; the node stays a device
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt;
            write_atomic(Path::new("/dev/null"), b"x").unwrap();
            assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
            let d = scratch("link");
            std::fs::write(d.join("real.json"), "old").unwrap();
            std::os::unix::fs::symlink(d.join("real.json"), d.join("link.json")).unwrap();
            write_atomic(&d.join("link.json"), b"new").unwrap();
            assert!(std::fs::symlink_metadata(d.join("link.json")).unwrap().file_type().is_symlink());
            assert_eq!(std::fs::read_to_string(d.join("real.json")).unwrap(), "new");
            let e = write_atomic(&d, b"x").unwrap_err();
            assert!(e.to_string().contains("it is a folder"), "{e}");
            std::fs::remove_dir_all(&d).unwrap();
        }
    }

    #[test]
    fn stale_temporaries_of_dead_processes_are_removed() {
        let d = scratch("stale");
        // a pid above the kernel's pid_max (2^22) never runs
        let dead = d.join(".case.tmp-4194305");
        std::fs::create_dir_all(dead.join("sub")).unwrap();
        std::fs::write(d.join(".case.tmp-4194306.old"), "x").unwrap();
        let mine = d.join(format!(".case.tmp-{}", std::process::id()));
        std::fs::create_dir(&mine).unwrap();
        std::fs::write(d.join(".case.tmp-notapid"), "x").unwrap();
        if Path::new("/proc/self").exists() {
            assert_eq!(remove_stale(&d, ".case.tmp-"), 2);
            assert!(!dead.exists());
        }
        assert!(mine.exists() && d.join(".case.tmp-notapid").exists());
        std::fs::remove_dir_all(&d).unwrap();
    }
}
