//! `flextraj::io` is the only module of the library crates that touches files: no source file of
//! `src/` outside `src/io/`, nor of the dynamics, profile, testbed and plot crates, names
//! `std::fs` (unit tests at the end of a file, after `#[cfg(test)]`, are not the library).

use std::path::{Path, PathBuf};

/// Every `.rs` file below `dir`, sorted.
fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The 1-based lines of `text` before its first `#[cfg(test)]` that use the file system: a
/// path `fs::…` (as `std::fs::read`, or `fs::write` after `use std::fs`) or `use std::fs`.
fn fs_lines(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let code = line.trim_start();
        if code.starts_with("#[cfg(test)]") {
            break;
        }
        if code.starts_with("//") {
            continue;
        }
        let uses_fs = code.match_indices("fs::").any(|(at, _)| {
            // `fs::` as a whole path segment, not the end of another name (`refs::`)
            !code[..at]
                .chars()
                .next_back()
                .is_some_and(|c| c.is_alphanumeric() || c == '_')
        }) || code.contains("std::fs;")
            || code.contains("std::fs as");
        if uses_fs {
            found.push((i + 1, line.trim().to_owned()));
        }
    }
    found
}

#[test]
fn the_scanner_sees_file_system_calls_and_ignores_unit_tests() {
    let text = "use std::fs;\nlet x = refs::y;\n// std::fs::read in a comment\nlet t = std::fs::read(p);\n#[cfg(test)]\nmod tests { fn f() { std::fs::write(p, b); } }\n";
    let lines: Vec<usize> = fs_lines(text).into_iter().map(|(l, _)| l).collect();
    assert_eq!(lines, [1, 4]);
}

#[test]
fn only_io_touches_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in [
        "src",
        "crates/dynamics/src",
        "crates/profile/src",
        "crates/testbed/src",
        "crates/plot/src",
    ] {
        sources(&root.join(dir), &mut files);
    }
    assert!(files.len() > 50, "only {} source files found", files.len());
    let io = root.join("src/io");
    let mut offenders = Vec::new();
    for f in files.iter().filter(|f| !f.starts_with(&io)) {
        let text = std::fs::read_to_string(f).unwrap();
        for (line, code) in fs_lines(&text) {
            let name = f.strip_prefix(root).unwrap_or(f).display().to_string();
            offenders.push(format!("{name}:{line}: {code}"));
        }
    }
    assert!(
        offenders.is_empty(),
        "std::fs outside src/io (read and write files through flextraj::io):\n{}",
        offenders.join("\n")
    );
}
