//! The layering the architecture promises, checked on the source: `clap` (the command line)
//! is named only inside `src/cli/` and `src/main.rs`, and `src/sim/`'s rooms import only
//! downward.

use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for entry in entries.flatten() {
        let p = entry.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The folder `rel` of the crate and its Rust files, at least `at_least` of them (so that a
/// moved folder fails the test instead of passing it empty).
fn rust_files_in(rel: &str, at_least: usize) -> (PathBuf, Vec<PathBuf>) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
    let mut files = Vec::new();
    rust_files(&dir, &mut files);
    assert!(
        files.len() >= at_least,
        "found only {} Rust files in {rel}",
        files.len()
    );
    (dir, files)
}

#[test]
fn clap_stays_in_the_cli() {
    let (src, files) = rust_files_in("src", 51);
    let outside: Vec<String> = files
        .iter()
        .filter(|p| !p.starts_with(src.join("cli")) && *p != &src.join("main.rs"))
        .filter(|p| {
            std::fs::read_to_string(p)
                .unwrap_or_default()
                .contains("clap")
        })
        .map(|p| p.display().to_string())
        .collect();
    assert!(outside.is_empty(), "clap outside src/cli: {outside:?}");
}

/// `src/sim/`'s rooms, bottom to top: a room imports only rooms below it (and itself), so no
/// import runs up and no circle can form. A room is a file or a folder directly under
/// `src/sim/`; `mod.rs` (which lists and re-exports), test modules and comments are free.
const SIM_ROOMS: [&str; 11] = [
    "units",
    "error",
    "contact",
    "shapes",
    "config",
    "patch",
    "actuation",
    "pads",
    "world",
    "pinch",
    "hand",
];

/// The room of a file under `src/sim/` (`None` for `src/sim/mod.rs`).
fn sim_room(sim: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(sim).expect("a file under src/sim");
    let first = rel
        .components()
        .next()?
        .as_os_str()
        .to_string_lossy()
        .into_owned();
    match first.strip_suffix(".rs") {
        Some("mod") => None,
        Some(stem) => Some(stem.to_owned()),
        None => Some(first),
    }
}

/// The leading identifiers of the paths after each `crate::sim::` and `super::` (any depth) in
/// `code`: `super::{a, b::c}` gives `a` and `b`.
fn sim_path_heads(code: &str) -> Vec<String> {
    let ident = |s: &str| -> String {
        s.trim_start()
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let mut heads = Vec::new();
    for prefix in ["crate::sim::", "super::"] {
        for (at, _) in code.match_indices(prefix) {
            let mut rest = &code[at + prefix.len()..];
            while let Some(r) = rest.strip_prefix("super::") {
                rest = r;
            }
            if let Some(group) = rest.strip_prefix('{') {
                let group = &group[..group.find('}').unwrap_or(group.len())];
                heads.extend(group.split(',').map(ident));
            } else {
                heads.push(ident(rest));
            }
        }
    }
    heads.retain(|h| !h.is_empty() && h != "super");
    heads
}

#[test]
fn sim_rooms_import_only_downward() {
    let (sim, files) = rust_files_in("src/sim", 30);
    // Every module name under src/sim/ belongs to exactly one room.
    let mut room_of = std::collections::BTreeMap::<String, String>::new();
    for f in &files {
        let Some(room) = sim_room(&sim, f) else {
            continue;
        };
        assert!(
            SIM_ROOMS.contains(&room.as_str()),
            "{}: room `{room}` is not in SIM_ROOMS (place it in the order)",
            f.display()
        );
        let stem = f.file_stem().map(|s| s.to_string_lossy().into_owned());
        for name in [Some(room.clone()), stem].into_iter().flatten() {
            if name == "mod" {
                continue;
            }
            let previous = room_of.insert(name.clone(), room.clone());
            assert!(
                previous.is_none_or(|p| p == room),
                "module name `{name}` is in two rooms"
            );
        }
    }
    let rank = |room: &str| SIM_ROOMS.iter().position(|r| *r == room);
    let mut up = Vec::new();
    for f in &files {
        let Some(room) = sim_room(&sim, f) else {
            continue;
        };
        let text = std::fs::read_to_string(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        // Code only: no test module, no comments (a doc link is not an import).
        let code: String = text
            .split("#[cfg(test)]\nmod tests")
            .next()
            .unwrap_or_default()
            .lines()
            .map(|l| l.split("//").next().unwrap_or_default())
            .collect::<Vec<_>>()
            .join("\n");
        for head in sim_path_heads(&code) {
            if let Some(target) = room_of.get(&head)
                && rank(target) > rank(&room)
            {
                up.push(format!("{} ({room}) imports {target}", f.display()));
            }
        }
    }
    up.sort();
    up.dedup();
    assert!(up.is_empty(), "imports up between sim's rooms: {up:#?}");
}

#[test]
fn the_room_check_sees_an_import_up() {
    let heads = sim_path_heads("use super::{world::World, units};\nuse crate::sim::hand::SimHand;");
    assert_eq!(heads, ["hand", "world", "units"]);
    assert!(sim_path_heads("use super::super::shapes::hulls;").contains(&"shapes".to_owned()));
}

/// The hardware driver names its options, not the command line's flags: no string in
/// `src/hw/`'s code starts with `--` (`cli` words its errors by flag).
#[test]
fn hw_names_no_command_line_flag() {
    let (_, files) = rust_files_in("src/hw", 11);
    let flags: Vec<String> = files
        .iter()
        .flat_map(|f| {
            let text = std::fs::read_to_string(f).unwrap_or_default();
            text.lines()
                .map(|l| l.split("//").next().unwrap_or_default().to_owned())
                .filter(|code| code.contains("\"--"))
                .map(|code| format!("{}: {}", f.display(), code.trim()))
                .collect::<Vec<_>>()
        })
        .collect();
    assert!(flags.is_empty(), "flags named in src/hw: {flags:#?}");
}
