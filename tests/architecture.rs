//! ARCHITECTURE.md stays true: every crate of `crates/`, every module file or folder of each
//! crate's `src/` (and of the umbrella's `src/`), and every `hfic` command is named in it (as
//! `` `name` ``). A new one that the map does not mention fails here.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The module names below `src` (files `x.rs` and folders `x/`, recursively), without the
/// crate roots and `mod.rs`.
fn modules(src: &Path, out: &mut Vec<String>) {
    let mut entries: Vec<_> = std::fs::read_dir(src).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for p in entries {
        let name = p.file_stem().unwrap().to_string_lossy().into_owned();
        if p.is_dir() {
            out.push(name);
            modules(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") && !["lib", "main", "mod"].contains(&name.as_str())
        {
            out.push(name);
        }
    }
}

/// The `hfic` commands: the variants of `enum Command` in `src/main.rs`, in kebab case.
fn commands() -> Vec<String> {
    let main = std::fs::read_to_string(root().join("src/main.rs")).unwrap();
    let body = &main[main.find("enum Command").expect("enum Command in src/main.rs")..];
    let body = &body[..body.find("\n}").unwrap()];
    body.lines()
        .map(str::trim)
        .filter(|l| l.chars().next().is_some_and(|c| c.is_ascii_uppercase()))
        .map(|l| {
            let ident: String = l.chars().take_while(|c| c.is_alphanumeric()).collect();
            let mut kebab = String::new();
            for (i, c) in ident.chars().enumerate() {
                if c.is_ascii_uppercase() && i > 0 {
                    kebab.push('-');
                }
                kebab.push(c.to_ascii_lowercase());
            }
            kebab
        })
        .collect()
}

#[test]
fn architecture_names_every_crate_module_and_command() {
    let arch = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    // `name`, `name/`, or a path ending in it (`src/cmd.rs`, `mesh/file.rs`)
    let named = |n: &str| {
        arch.contains(&format!("`{n}`"))
            || arch.contains(&format!("`{n}/`"))
            || arch.contains(&format!("/{n}.rs`"))
    };
    let mut missing = Vec::new();
    let mut crates: Vec<_> =
        std::fs::read_dir(root().join("crates")).unwrap().map(|e| e.unwrap().path()).collect();
    crates.sort();
    for c in &crates {
        let dir = c.file_name().unwrap().to_string_lossy().into_owned();
        if !named(&format!("crates/{dir}")) && !named(&dir) {
            missing.push(format!("crate crates/{dir}"));
        }
        let mut mods = Vec::new();
        modules(&c.join("src"), &mut mods);
        missing.extend(mods.into_iter().filter(|m| !named(m)).map(|m| format!("module {m} of crates/{dir}")));
    }
    let mut mods = Vec::new();
    modules(&root().join("src"), &mut mods);
    missing.extend(mods.into_iter().filter(|m| !named(m)).map(|m| format!("module {m} of src/")));
    let cmds = commands();
    assert!(cmds.len() >= 8, "commands parsed: {cmds:?}");
    missing.extend(cmds.into_iter().filter(|c| !named(c)).map(|c| format!("command {c}")));
    assert!(missing.is_empty(), "ARCHITECTURE.md does not mention: {}", missing.join(", "));
}
