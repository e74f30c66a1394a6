//! `cargo xtask diff`: what a design change did to a model's equations, as `codegen::diff` reports it. Two model
//! files, or one file against its version at a git revision (`git show REV:FILE`); `--format markdown` for a
//! review. The exit code is that of `git diff --exit-code`: 0 when M, h, g and B did not change, 1 when they did,
//! 2 on any error (a bad model file, models that cannot be compared, a bug).

use std::fs;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};

use crate::{guard, load};

/// The exit code for "compared, and something changed".
const CHANGED: u8 = 1;
/// The exit code for an error.
const ERROR: u8 = 2;

/// Runs `diff` with the arguments after the word `diff`.
pub fn run(root: &Path, args: &[&str]) -> ExitCode {
    let mut format = codegen::diff::Format::Plain;
    let mut rest = Vec::new();
    let mut k = 0;
    while k < args.len() {
        match args[k] {
            "--format" if k + 1 < args.len() => {
                format = match args[k + 1] {
                    "plain" => codegen::diff::Format::Plain,
                    "markdown" => codegen::diff::Format::Markdown,
                    other => {
                        eprintln!("error: unknown format `{other}`: use `plain` (the default) or `markdown`");
                        return ExitCode::from(ERROR);
                    }
                };
                k += 2;
            }
            a => {
                rest.push(a);
                k += 1;
            }
        }
    }
    let result = match rest.as_slice() {
        [old, new] if *new != "--rev" && !old.starts_with("--") => diff(root, old, None, Some(new), format),
        [file, "--rev", rev] => diff(root, file, Some(rev), None, format),
        _ => {
            eprintln!("{}", crate::USAGE);
            return ExitCode::from(ERROR);
        }
    };
    match result {
        Ok(Some(false)) => ExitCode::SUCCESS,
        Ok(Some(true)) => ExitCode::from(CHANGED),
        Ok(None) => ExitCode::from(ERROR),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(ERROR)
        }
    }
}

/// Reads and validates one model file; `text` replaces the file's contents when given.
fn read_model(root: &Path, file: &str, text: Option<String>) -> Result<Option<codegen::Model>> {
    let label =
        Path::new(file).strip_prefix(root).map(|p| p.display().to_string()).unwrap_or_else(|_| file.to_string());
    let text = match text {
        Some(t) => t,
        None => fs::read_to_string(root.join(file))
            .or_else(|_| fs::read_to_string(file))
            .with_context(|| format!("cannot read {file}"))?,
    };
    load(&label, &text)
}

/// Prints the report; `Some(changed)` when the models were compared, `None` when an error was printed.
fn diff(
    root: &Path,
    old: &str,
    rev: Option<&str>,
    new: Option<&str>,
    format: codegen::diff::Format,
) -> Result<Option<bool>> {
    let old_text = match rev {
        Some(rev) => {
            let rel = Path::new(old).strip_prefix(root).map(Path::to_path_buf).unwrap_or_else(|_| PathBuf::from(old));
            let out = std::process::Command::new("git")
                .arg("-C")
                .arg(root)
                .arg("show")
                .arg(format!("{rev}:{}", rel.display()))
                .output()
                .context("cannot run git")?;
            if !out.status.success() {
                bail!("git cannot show {} at {rev}: {}", rel.display(), String::from_utf8_lossy(&out.stderr).trim());
            }
            Some(String::from_utf8(out.stdout).context("the old model file is not UTF-8")?)
        }
        None => None,
    };
    let (Some(a), Some(b)) = (read_model(root, old, old_text)?, read_model(root, new.unwrap_or(old), None)?) else {
        return Ok(None);
    };
    let old_label = match rev {
        Some(rev) => format!("{} at {rev}", a.file),
        None => a.file.clone(),
    };
    let compared = guard::catching(&format!("comparing {old_label} with {}", b.file), || {
        codegen::diff::compare(&a, &old_label, &b, &b.file, format)
    })?;
    match compared {
        Ok(outcome) => {
            print!("{}", outcome.report);
            Ok(Some(outcome.changed))
        }
        Err(codegen::diff::DiffError::Old(e)) => {
            eprintln!("error in the old model {}: {}", a.file, e.message);
            Ok(None)
        }
        Err(codegen::diff::DiffError::New(e)) => {
            eprintln!("error in the new model {}: {}", b.file, e.message);
            Ok(None)
        }
        Err(codegen::diff::DiffError::Incompatible(why)) => bail!("{why}"),
    }
}
