//! include/hfic.h is what cbindgen generates from src/ with cbindgen.toml. The header is
//! committed (C++ users and reviewers read it without building, and no build script writes into
//! the source tree); this test fails when it is stale, and `HFIC_UPDATE_HEADER=1` rewrites it.

use std::path::{Path, PathBuf};

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The header cbindgen generates now.
fn generate() -> String {
    let dir = crate_dir();
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    // the crate root: cbindgen follows its `mod` declarations (no `cargo metadata` from a
    // test); giving it the module files as well would declare every function twice
    let b = cbindgen::Builder::new().with_config(config).with_src(dir.join("src/lib.rs"));
    let mut out = Vec::new();
    b.generate().expect("cbindgen").write(&mut out);
    String::from_utf8(out).expect("UTF-8 header")
}

#[test]
fn header_is_what_cbindgen_generates() {
    let path: &Path = &crate_dir().join("include/hfic.h");
    let fresh = generate();
    if std::env::var_os("HFIC_UPDATE_HEADER").is_some() {
        std::fs::write(path, &fresh).expect("write include/hfic.h");
        return;
    }
    let committed = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        committed == fresh,
        "include/hfic.h is stale: run `HFIC_UPDATE_HEADER=1 cargo test -p hfic-capi header` and commit it"
    );
}

#[test]
fn header_declares_every_entry_point_once() {
    // every `pub ... extern "C" fn hfic_*` of the sources is in the header
    let header = std::fs::read_to_string(crate_dir().join("include/hfic.h")).expect("include/hfic.h");
    for e in std::fs::read_dir(crate_dir().join("src")).expect("src/") {
        let p = e.expect("entry").path();
        if p.extension().is_none_or(|x| x != "rs") {
            continue;
        }
        let text = std::fs::read_to_string(&p).expect("source");
        for line in text.lines().filter(|l| l.contains("extern \"C\" fn hfic_")) {
            let name = line.split("fn ").nth(1).and_then(|s| s.split('(').next()).expect("fn name");
            let call = format!("{name}(");
            let declared = header
                .lines()
                .filter(|l| !l.trim_start().starts_with('*') && !l.trim_start().starts_with("/*"))
                .filter(|l| l.contains(&call))
                .count();
            assert!(declared == 1, "{name} (in {}) is declared {declared} times in hfic.h", p.display());
        }
    }
}
