//! The output folder, replaced as a whole, and the names of the files in it.

use std::path::{Path, PathBuf};

use super::ReproduceError;

/// A readable, file-name-safe version of a label: ASCII letters and digits in lower case, every
/// run of other characters one `_`, none at either end (`"proposed + PI (eq. 20)"` →
/// `proposed_pi_eq_20`); `law` when nothing is left.
pub fn slug(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.is_empty() && !out.ends_with('_') {
            out.push('_');
        }
    }
    while out.ends_with('_') {
        out.pop();
    }
    if out.is_empty() { "law".into() } else { out }
}

/// The CSV log of law `k` of a case: `<case stem>_<k>_<law slug>.csv`, `…_failed.csv` for the
/// log of a run that stopped early.
pub fn law_csv_name(case_stem: &str, k: usize, law: &str, failed: bool) -> String {
    format!("{case_stem}_{k}_{}{}.csv", slug(law), if failed { "_failed" } else { "" })
}

/// The file-name stem of a case: its name with every character other than ASCII letters,
/// digits, `_` and `-` replaced by `_` (so `../x` cannot leave the output folder), at most 64
/// characters, `case` when empty.
pub fn file_stem(name: &str) -> String {
    let s: String = name
        .chars()
        .take(64)
        .map(|c| if c.is_ascii_alphanumeric() || c == '_' || c == '-' { c } else { '_' })
        .collect();
    if s.is_empty() { "case".into() } else { s }
}

/// The marker file that identifies a folder written by [`OutputDir`].
pub const OUTPUT_MARKER: &str = ".reproduce-output";

/// An output folder written as a whole: files go into a fresh temporary folder next to the
/// target, and [`OutputDir::commit`] replaces the target by it (rename), so that the target
/// holds either the previous run's complete outputs or this run's, never a mix or a partial
/// set. An existing target is replaced only when it is empty or carries [`OUTPUT_MARKER`]
/// (a folder this tool wrote); dropping an uncommitted `OutputDir` removes the temporary folder,
/// and the temporaries of killed runs for the same target are removed when the next one starts
/// ([`hfic_io::remove_stale`]).
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    tmp: PathBuf,
    committed: bool,
}

impl OutputDir {
    /// Prepare a temporary folder for `target`.
    pub fn new(target: &Path) -> Result<Self, ReproduceError> {
        let io = |p: &Path, e: std::io::Error| ReproduceError::Output {
            path: p.display().to_string(),
            message: e.to_string(),
        };
        if target.exists() {
            let empty = std::fs::read_dir(target).map_err(|e| io(target, e))?.next().is_none();
            if !empty && !target.join(OUTPUT_MARKER).exists() {
                return Err(ReproduceError::Output {
                    path: target.display().to_string(),
                    message: format!(
                        "refusing to replace a folder this tool did not write (no {OUTPUT_MARKER}); \
                         choose another --out or empty it"
                    ),
                });
            }
        }
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(|e| io(&parent, e))?;
        let base =
            target.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
        // what killed runs for this target left behind
        hfic_io::remove_stale(&parent, &format!(".{base}.tmp-"));
        let tmp = parent.join(format!(".{base}.tmp-{}", std::process::id()));
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp).map_err(|e| io(target, e))?;
        }
        std::fs::create_dir_all(&tmp).map_err(|e| io(target, e))?;
        std::fs::write(tmp.join(OUTPUT_MARKER), "written by hfic reproduce\n").map_err(|e| io(target, e))?;
        Ok(Self { target: target.to_path_buf(), tmp, committed: false })
    }

    /// The folder to write into.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// The folder the outputs will be in once committed.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// An error's message in the user's terms: the temporary folder (which is gone once the
    /// run ends) named as the target folder.
    pub fn message(&self, e: impl std::fmt::Display) -> String {
        e.to_string().replace(&self.tmp.display().to_string(), &self.target.display().to_string())
    }

    /// Replace the target by the written folder (the previous outputs, stale files included,
    /// are removed).
    pub fn commit(mut self) -> Result<(), ReproduceError> {
        let io = |p: &Path, e: std::io::Error| ReproduceError::Output {
            path: p.display().to_string(),
            message: e.to_string(),
        };
        let mut old = self.tmp.clone().into_os_string();
        old.push(".old");
        let old = PathBuf::from(old);
        if self.target.exists() {
            if old.exists() {
                std::fs::remove_dir_all(&old).map_err(|e| io(&old, e))?;
            }
            std::fs::rename(&self.target, &old).map_err(|e| io(&self.target, e))?;
        }
        if let Err(e) = std::fs::rename(&self.tmp, &self.target) {
            // put the previous outputs back
            let _ = std::fs::rename(&old, &self.target);
            return Err(io(&self.target, e));
        }
        self.committed = true;
        if old.exists() {
            std::fs::remove_dir_all(&old).map_err(|e| io(&old, e))?;
        }
        Ok(())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.tmp);
        }
    }
}
