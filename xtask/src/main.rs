//! Project commands. `cargo xtask gen` regenerates `generated/` from `models/`; `cargo xtask gen --check`
//! only compares and fails on any stale, missing or orphaned file; `diff` shows what a design change did to the
//! equations; `simulate` reproduces the paper's Sec. 5. This is the only crate that writes generated files.
//!
//! The tree a command works on is found at run time (`root.rs`), and a binary built from another tree's
//! generator sources refuses to work on it. A panic in the generator becomes an error that names the model
//! (`guard.rs`), and nothing is written.

use std::collections::BTreeMap;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context, Result};

mod bench;
mod chains;
mod diff;
mod fingerprint;
mod guard;
mod import;
mod root;

pub(crate) const USAGE: &str = "usage: cargo xtask [--root DIR] gen [--check] | diff OLD NEW | diff FILE --rev REV | simulate [..]\n\n  gen           regenerate generated/ from models/*.toml\n  gen --check   write nothing; fail if generated/ is not what gen would write\n  diff OLD NEW [--format plain|markdown]   what changed from model file OLD to NEW: the bodies whose
                declaration changed, the entries of M, h, g and B (with how much each moves) and the torque impact
                along a reference motion; exit code 0 when M, h, g and B did not change, 1 when they did, 2 on error
  diff FILE --rev REV [--format ..]   the same, from FILE at git revision REV to FILE now
  simulate [--model NAME]... [--out DIR]   reproduce the paper's Sec. 5 (default: every paper model)
  bench [--portable] [--batches K]   generation time, peak memory, operation counts and ns per call, per model
  chains        write the benchmark chains models/chain_<N>.toml (N = 2, 4, 6, 8, 12)
  import FILE.urdf [--name NAME] [--force]   write models/NAME.toml from a URDF
  --root DIR    work on DIR/models and DIR/generated (default: the workspace that `cargo run` names, else the one
                around the current folder)";

/// The environment variable that makes `gen` and `bench-model` panic right before generating the model of that
/// name, so that the tests can check how a generator bug is reported. It is a test hook and nothing else.
const TEST_PANIC: &str = "MMM_XTASK_TEST_PANIC";

fn main() -> ExitCode {
    guard::install_hook();
    match std::panic::catch_unwind(run) {
        Ok(code) => code,
        Err(payload) => {
            let (message, backtrace) = guard::describe(payload.as_ref());
            eprintln!("error: internal error in xtask: {message} — this is a bug, please report it");
            if let Some(b) = backtrace {
                eprintln!("{b}");
            }
            ExitCode::FAILURE
        }
    }
}

fn run() -> ExitCode {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut explicit_root = None;
    if args.first().map(String::as_str) == Some("--root") {
        if args.len() < 2 {
            eprintln!("{USAGE}");
            return ExitCode::from(2);
        }
        explicit_root = Some(PathBuf::from(args.remove(1)));
        args.remove(0);
    }
    match args.first().map(String::as_str) {
        // The reproduction of the paper's Sec. 5 uses the generated crate compiled into this binary only; it
        // never touches the CAS or a tree's generated files.
        Some("simulate") => {
            return match simulate::run(&args[1..]) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        // The child of `bench`, which checked the tree already; it is given the model file itself.
        Some("bench-model") if args.len() == 2 => return exit(bench::generate_one(Path::new(&args[1]))),
        Some("gen" | "chains" | "bench" | "diff" | "import") => {}
        _ => {
            eprintln!("{USAGE}");
            return ExitCode::from(2);
        }
    }
    let root = match root::resolve(explicit_root).and_then(|r| root::check_same_generator(&r).map(|()| r)) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e:#}");
            // `diff` keeps 1 for "changed", so its errors are 2, as `git diff --exit-code` has them.
            return if args[0] == "diff" { ExitCode::from(2) } else { ExitCode::FAILURE };
        }
    };
    if args[0] == "diff" {
        let rest: Vec<&str> = args[1..].iter().map(String::as_str).collect();
        return diff::run(&root, &rest);
    }
    let result = match args.iter().map(String::as_str).collect::<Vec<_>>().as_slice() {
        ["gen"] => gen(&root, false),
        ["gen", "--check"] => gen(&root, true),
        ["chains"] => write_chains(&root),
        ["import", rest @ ..] => import::import(&root, &rest.iter().map(|s| s.to_string()).collect::<Vec<_>>()),
        ["bench", rest @ ..] => {
            let rest: Vec<String> = rest.iter().map(|s| s.to_string()).collect();
            bench::bench(&root, &rest)
        }
        _ => {
            eprintln!("{USAGE}");
            return ExitCode::from(2);
        }
    };
    exit(result)
}

/// The exit code of a command: success, a failure it has reported itself, or an error to print.
fn exit(result: Result<bool>) -> ExitCode {
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// Parses one model file's text. Located model errors are printed and give `Ok(None)`; a panic in the parser is
/// an `Err` that names the file.
fn load(label: &str, text: &str) -> Result<Option<codegen::Model>> {
    match guard::catching(&format!("reading {label}"), || codegen::parse_model(label, text))? {
        Ok(m) => Ok(Some(m)),
        Err(e) => {
            eprint!("{e}");
            Ok(None)
        }
    }
}

/// Generates one parsed model (`text` is its file, for locating errors). A model error is printed and gives
/// `Ok(None)`; a panic in the generator is an `Err` that names the file. With the environment variable
/// [`TEST_PANIC`] set to the model's name, it panics right before generating, for the tests.
fn generate(model: &codegen::Model, text: &str) -> Result<Option<codegen::Generated>> {
    let generated = guard::catching(&format!("generating {}", model.file), || {
        if std::env::var(TEST_PANIC).is_ok_and(|v| v == model.name) {
            panic!("{TEST_PANIC} asked for a panic before generating `{}`", model.name);
        }
        codegen::generate(model)
    })?;
    outcome(model, text, generated)
}

/// What [`generate`] makes of the generator's answer: the files; a model error printed, as `Ok(None)`; or, for
/// an error the generator marks as its own bug, the internal-error message that names the model, as an `Err`.
fn outcome(
    model: &codegen::Model,
    text: &str,
    generated: std::result::Result<codegen::Generated, codegen::ModelError>,
) -> Result<Option<codegen::Generated>> {
    match generated {
        Ok(g) => Ok(Some(g)),
        Err(e) if e.internal => bail!(guard::internal_error(&format!("generating {}", model.file), &e.message)),
        Err(e) => {
            eprint!("{}", codegen::ModelErrors { file: model.file.clone(), source: text.to_string(), errors: vec![e] });
            Ok(None)
        }
    }
}

/// [`load`], then [`generate`]: one model file's text to its generated files, with every error reported the one
/// way that `gen` and `bench-model` share. `Ok(None)` means that a model error was printed.
pub(crate) fn load_and_generate(label: &str, text: &str) -> Result<Option<(codegen::Model, codegen::Generated)>> {
    let Some(model) = load(label, text)? else { return Ok(None) };
    Ok(generate(&model, text)?.map(|g| (model, g)))
}

/// `cargo xtask chains`: writes the benchmark chains `models/chain_<N>.toml` from [`chains::chain_model`].
fn write_chains(root: &Path) -> Result<bool> {
    for n in chains::SHIPPED {
        let path = root.join(format!("models/chain_{n}.toml"));
        let text = chains::chain_model(n);
        if fs::read(&path).ok().as_deref() != Some(text.as_bytes()) {
            write_atomic(&path, text.as_bytes())?;
            println!("wrote {}", rel(root, &path));
        }
    }
    Ok(true)
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().context("a generated file has no parent folder")?;
    fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let tmp = dir.join(format!(".{}.tmp", path.file_name().and_then(|n| n.to_str()).unwrap_or("out")));
    {
        let mut f = fs::File::create(&tmp).with_context(|| format!("cannot write {}", tmp.display()))?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    fs::rename(&tmp, path).with_context(|| format!("cannot replace {}", path.display()))
}

fn rel(root: &Path, p: &Path) -> String {
    p.strip_prefix(root).unwrap_or(p).display().to_string()
}

/// Runs the generator over every model; returns whether everything is (now) up to date.
fn gen(root: &Path, check: bool) -> Result<bool> {
    let started = Instant::now();
    let models_dir = root.join("models");
    let mut files: Vec<PathBuf> = fs::read_dir(&models_dir)
        .with_context(|| format!("cannot read {}", models_dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    if files.is_empty() {
        bail!("no model files in {}: add a `<name>.toml` there (see docs/model-format.md)", rel(root, &models_dir));
    }

    // Parse and derive every model before writing anything: one bad model leaves every file as it was. Every
    // file is parsed first, so that all model errors are reported together before the slow part.
    let mut parsed = Vec::new();
    let mut failed = false;
    for path in &files {
        let name = format!("models/{}", path.file_name().and_then(|n| n.to_str()).unwrap_or_default());
        let text = fs::read_to_string(path).with_context(|| format!("cannot read {name}"))?;
        match load(&name, &text)? {
            Some(m) => parsed.push((m, text)),
            None => failed = true,
        }
    }
    if failed {
        eprintln!("error: nothing was written; fix the model files above and run `cargo xtask gen` again");
        return Ok(false);
    }
    let mut outputs: BTreeMap<PathBuf, String> = BTreeMap::new();
    for (model, text) in &parsed {
        let Some(generated) = generate(model, text)? else {
            eprintln!("error: nothing was written; fix the model file above and run `cargo xtask gen` again");
            return Ok(false);
        };
        let stages: Vec<String> =
            generated.timings.iter().map(|(s, d)| format!("{s} {:.1} ms", d.as_secs_f64() * 1e3)).collect();
        let ops: usize = generated.costs.iter().map(|(_, c)| c.total()).sum();
        println!("{:<24} {} ({} operations in all functions)", generated.name, stages.join(", "), ops);
        outputs.insert(root.join("generated/src/models").join(format!("{}.rs", generated.name)), generated.rust);
        outputs.insert(root.join("generated/equations").join(format!("{}.md", generated.name)), generated.equations);
        outputs.insert(root.join("generated/figures").join(format!("{}.svg", generated.name)), generated.figure);
    }
    // The index of modules (and the `for_each_model!` list) is written last, so that an interrupted run never
    // names a module file that is not there yet.
    let index_path = root.join("generated/src/models.rs");
    let models: Vec<&codegen::Model> = parsed.iter().map(|(m, _)| m).collect();
    let index = guard::catching("writing the module index", || codegen::models_index(&models))?
        .map_err(|e| anyhow::anyhow!(guard::internal_error("writing the module index", &e)))?;

    // Orphans: generated files that no model produces any more.
    let mut orphans = Vec::new();
    for (dir, ext) in [("generated/src/models", "rs"), ("generated/equations", "md"), ("generated/figures", "svg")] {
        if let Ok(entries) = fs::read_dir(root.join(dir)) {
            for e in entries.flatten() {
                let p = e.path();
                let leftover =
                    p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with('.') && n.ends_with(".tmp"));
                if leftover || (p.extension().is_some_and(|x| x == ext) && !outputs.contains_key(&p)) {
                    orphans.push(p);
                }
            }
        }
    }
    orphans.sort();

    let mut stale = Vec::new();
    for (path, text) in &outputs {
        if fs::read(path).ok().as_deref() != Some(text.as_bytes()) {
            stale.push(path.clone());
        }
    }
    let index_stale = fs::read(&index_path).ok().as_deref() != Some(index.as_bytes());
    if check {
        if index_stale {
            stale.push(index_path.clone());
        }
        for p in &stale {
            eprintln!("stale: {} (run `cargo xtask gen`)", rel(root, p));
        }
        for p in &orphans {
            eprintln!("orphaned: {} (no model produces it; run `cargo xtask gen` to remove it)", rel(root, p));
        }
        let ok = stale.is_empty() && orphans.is_empty();
        println!(
            "{}: {} files checked in {:.2} s",
            if ok { "up to date" } else { "out of date" },
            outputs.len() + 1,
            started.elapsed().as_secs_f64()
        );
        return Ok(ok);
    }
    // A killed run's temporaries go first: a write below reuses the same temporary name and renames it away,
    // so removing them afterwards would fail on a file that is no longer there.
    let is_temporary = |p: &PathBuf| p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.ends_with(".tmp"));
    let (temporaries, orphans): (Vec<PathBuf>, Vec<PathBuf>) = orphans.into_iter().partition(is_temporary);
    let remove = |p: &PathBuf| -> Result<()> {
        fs::remove_file(p).with_context(|| format!("cannot remove {}", p.display()))?;
        println!("removed {}", rel(root, p));
        Ok(())
    };
    temporaries.iter().try_for_each(remove)?;
    for p in &stale {
        write_atomic(p, outputs[p].as_bytes())?;
        println!("wrote {}", rel(root, p));
    }
    if index_stale {
        write_atomic(&index_path, index.as_bytes())?;
        println!("wrote {}", rel(root, &index_path));
    }
    orphans.iter().try_for_each(remove)?;
    let written = stale.len() + usize::from(index_stale);
    println!(
        "{} models, {written} files written, {} unchanged, in {:.2} s",
        models.len(),
        outputs.len() + 1 - written,
        started.elapsed().as_secs_f64()
    );
    Ok(true)
}

#[cfg(test)]
mod tests {
    /// An error that the generator marks as its own bug becomes the internal-error message that names the model
    /// (not "fix the model file"); any other model error is printed and gives `Ok(None)`.
    #[test]
    fn an_internal_error_names_the_model_and_is_not_a_model_error() {
        let text = include_str!("../../models/exo_parallel.toml");
        let model = codegen::parse_model("models/exo_parallel.toml", text).expect("a shipped model parses");
        let bug = codegen::ModelError::internal("the emitter built invalid Rust for models/exo_parallel.toml: oops");
        let message = super::outcome(&model, text, Err(bug)).expect_err("a generator bug is an error").to_string();
        let want = "internal error in the generator while generating models/exo_parallel.toml: the emitter built \
                    invalid Rust for models/exo_parallel.toml: oops — this is a bug in the generator";
        assert!(message.starts_with(want), "{message}");
        assert!(message.ends_with("nothing was written"), "{message}");
        let mistake = codegen::ModelError::new("a mistake in the model", None);
        assert!(super::outcome(&model, text, Err(mistake)).expect("a model error is printed").is_none());
    }
}
