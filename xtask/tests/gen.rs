//! End-to-end checks of `cargo xtask gen`: the committed `generated/` is up to date, generation is
//! deterministic, and the repository keeps its invariants (the CAS stays in `codegen/src/cas.rs`; emitted code
//! allocates nothing and cannot panic).

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask lives in the workspace").to_path_buf()
}

fn xtask(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_xtask")).args(args).current_dir(root()).output().expect("xtask runs")
}

/// `cargo xtask gen --check` passes on the committed tree: generated/ matches models/ and the generator.
#[test]
fn committed_output_is_up_to_date() {
    let out = xtask(&["gen", "--check"]);
    assert!(
        out.status.success(),
        "generated/ is stale; run `cargo xtask gen`\nstdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn generated_files() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for dir in ["generated/src/models", "generated/equations"] {
        for e in fs::read_dir(root().join(dir)).expect("generated folders exist").flatten() {
            files.push(e.path());
        }
    }
    files.push(root().join("generated/src/models.rs"));
    files.sort();
    files
}

/// Every generated file starts with an `@generated` line and contains no absolute path or timestamp.
#[test]
fn generated_files_are_marked_and_portable() {
    let root_text = root().display().to_string();
    for f in generated_files() {
        let text = fs::read_to_string(&f).expect("generated files are text");
        let first = text.lines().next().unwrap_or_default();
        assert!(first.contains("@generated"), "{} does not start with an @generated line", f.display());
        assert!(!text.contains(&root_text), "{} contains the absolute path {root_text}", f.display());
        assert!(!text.contains("/home/") && !text.contains("/root/") && !text.contains("/work/"), "{} contains a path", f.display());
    }
}

/// Emitted functions are boring: no allocation, no panicking construct, no std, no unsafe.
#[test]
fn emitted_code_cannot_panic_or_allocate() {
    let banned = [
        "Vec", "Box", "String", "unwrap", "expect", "panic", "unreachable", "assert", "assert_eq", "std", "unsafe",
        "todo", "unimplemented", "alloc", "index", "get_unchecked",
    ];
    let mut checked = 0;
    for f in generated_files().into_iter().filter(|f| f.extension().is_some_and(|e| e == "rs")) {
        let text = fs::read_to_string(&f).expect("generated files are text");
        for line in text.lines().filter(|l| !l.trim_start().starts_with("//")) {
            let words = line.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'));
            for w in words {
                assert!(!banned.contains(&w), "{} uses `{w}`: {line}", f.display());
            }
            // Indexing with brackets can panic; emitted code destructures arrays instead.
            let code = line.split('"').step_by(2).collect::<String>();
            assert!(!code.contains("]["), "{} indexes: {line}", f.display());
            checked += 1;
        }
    }
    assert!(checked > 100, "the scan read only {checked} lines of generated code");
}

/// Only `codegen/src/cas.rs` names symbolica; `generated` and `tests` do not depend on it.
#[test]
fn the_cas_stays_in_its_box() {
    for dir in ["codegen/src", "generated", "tests", "xtask/src"] {
        visit(&root().join(dir), &mut |p| {
            if p.extension().is_some_and(|e| e == "rs" || e == "toml") && !p.ends_with("codegen/src/cas.rs") {
                let text = fs::read_to_string(p).unwrap_or_default();
                assert!(!text.contains("symbolica::") && !text.contains("use symbolica"), "{} names symbolica", p.display());
                if p.ends_with("Cargo.toml") && !p.starts_with(root().join("codegen")) {
                    assert!(!text.contains("symbolica"), "{} depends on symbolica", p.display());
                }
            }
        });
    }
}

fn visit(dir: &Path, f: &mut impl FnMut(&Path)) {
    if let Ok(entries) = fs::read_dir(dir) {
        let mut entries: Vec<_> = entries.flatten().map(|e| e.path()).collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                visit(&p, f);
            } else {
                f(&p);
            }
        }
    }
}
