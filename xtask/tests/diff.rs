//! `cargo xtask diff` as a user runs it: the exit code tells "no change" (0) from "changed" (1) from an error
//! (2), as `git diff --exit-code` does, and `--format markdown` gives a Markdown report. The models compared here
//! are past the expansion limit, so no CAS is involved.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask lives in the workspace").to_path_buf()
}

fn xtask(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_xtask")).args(args).current_dir(root()).output().expect("xtask runs")
}

/// A copy of `models/chain_6.toml` with link 4's centre of mass moved by 1 cm along x, in a scratch folder.
fn edited_chain() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mmm-xtask-diff-{}", std::process::id()));
    fs::create_dir_all(&dir).expect("scratch folder");
    let text = fs::read_to_string(root().join("models/chain_6.toml")).expect("shipped chain");
    let edited =
        text.replace("centre_of_mass = [\"0\", \"-l4\", \"0\"]", "centre_of_mass = [\"0.01\", \"-l4\", \"0\"]");
    assert_ne!(edited, text);
    let path = dir.join("chain_6.toml");
    fs::write(&path, edited).expect("scratch model written");
    path
}

#[test]
fn the_exit_code_tells_no_change_from_changed_from_error() {
    let same = xtask(&["diff", "models/chain_6.toml", "models/chain_6.toml"]);
    let stdout = String::from_utf8_lossy(&same.stdout);
    assert_eq!(same.status.code(), Some(0), "{stdout}{}", String::from_utf8_lossy(&same.stderr));
    assert!(stdout.contains("no change in M, h, g or B"), "{stdout}");

    let edited = edited_chain();
    let changed = xtask(&["diff", "models/chain_6.toml", edited.to_str().expect("UTF-8 path")]);
    let stdout = String::from_utf8_lossy(&changed.stdout);
    assert_eq!(changed.status.code(), Some(1), "{stdout}{}", String::from_utf8_lossy(&changed.stderr));
    assert!(stdout.contains("link4 (changed)") && stdout.contains("torque impact"), "{stdout}");

    let markdown =
        xtask(&["diff", "models/chain_6.toml", edited.to_str().expect("UTF-8 path"), "--format", "markdown"]);
    let stdout = String::from_utf8_lossy(&markdown.stdout);
    assert_eq!(markdown.status.code(), Some(1));
    assert!(stdout.starts_with("## diff chain_6") && stdout.contains("| parameter set | input |"), "{stdout}");
    let _ = fs::remove_dir_all(edited.parent().expect("scratch folder"));

    let missing = xtask(&["diff", "models/chain_6.toml", "models/no_such_model.toml"]);
    assert_eq!(missing.status.code(), Some(2), "{}", String::from_utf8_lossy(&missing.stderr));
    let bad_format = xtask(&["diff", "models/chain_6.toml", "models/chain_6.toml", "--format", "html"]);
    assert_eq!(bad_format.status.code(), Some(2));
}
