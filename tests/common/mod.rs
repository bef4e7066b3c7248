//! What the command-line tests share: the `hfic` binary run in a folder, and a user's folder
//! outside the repository with a short Simulation #1 and the LWR model beside it.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub(crate) fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

pub(crate) fn hfic(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hfic")).current_dir(dir).args(args).output().expect("run hfic")
}

pub(crate) fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// A fresh folder outside the repository with Simulation #1 shortened to 0.3 s and the LWR
/// model beside it (`urdf = "lwr4plus.urdf"`), as `scenario.toml`.
pub(crate) fn user_folder(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hfic-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(repo().join("models/lwr4plus.urdf"), dir.join("lwr4plus.urdf")).unwrap();
    let s = std::fs::read_to_string(repo().join("scenarios/sim1_circle.toml"))
        .unwrap()
        .replace("urdf = \"../models/lwr4plus.urdf\"", "urdf = \"lwr4plus.urdf\"")
        .replace("duration = 4.0", "duration = 0.3")
        .replace("from = 0.2", "from = 0.1");
    std::fs::write(dir.join("scenario.toml"), s).unwrap();
    dir
}
