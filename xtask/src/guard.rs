//! Panics in the generator become errors that name the model: a panic hook that keeps the panic's message and
//! location (and a backtrace only when `RUST_BACKTRACE` asks for one) instead of printing them, and
//! [`catching`], which runs one step of the generator under `catch_unwind` and turns a panic into an error.

use std::backtrace::{Backtrace, BacktraceStatus};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Mutex;

use anyhow::{anyhow, Result};

/// The location and backtrace of the last panic, recorded by the hook for the report.
static LAST_PANIC: Mutex<Option<(String, Backtrace)>> = Mutex::new(None);

/// Replaces the default panic hook, which prints to stderr, by one that records the location and the backtrace
/// (captured only if `RUST_BACKTRACE` is set) for [`catching`] or `main` to report.
pub fn install_hook() {
    std::panic::set_hook(Box::new(|info| {
        let location = info.location().map(|l| format!("{}:{}:{}", l.file(), l.line(), l.column())).unwrap_or_default();
        if let Ok(mut last) = LAST_PANIC.lock() {
            *last = Some((location, Backtrace::capture()));
        }
    }));
}

/// The message of a panic payload with the location that the hook recorded, and the backtrace if one was captured.
pub fn describe(payload: &(dyn std::any::Any + Send)) -> (String, Option<String>) {
    let message = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_string());
    let recorded = LAST_PANIC.lock().ok().and_then(|mut l| l.take());
    match recorded {
        Some((location, backtrace)) => {
            let at = if location.is_empty() { message } else { format!("{message} (at {location})") };
            (at, (backtrace.status() == BacktraceStatus::Captured).then(|| backtrace.to_string()))
        }
        None => (message, None),
    }
}

/// Runs `f`, turning a panic into the error "internal error in the generator while `doing`: …".
pub fn catching<T>(doing: &str, f: impl FnOnce() -> T) -> Result<T> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|payload| {
        let (message, backtrace) = describe(payload.as_ref());
        let backtrace = backtrace.map(|b| format!("\n{b}")).unwrap_or_default();
        anyhow!("{}{backtrace}", internal_error(doing, &message))
    })
}

/// The message of a bug in the generator met while `doing`: a panic ([`catching`]) or an error that the
/// generator itself returns as internal (an emitter that built invalid Rust).
pub fn internal_error(doing: &str, message: &str) -> String {
    format!(
        "internal error in the generator while {doing}: {message} — this is a bug in the generator, please report \
         it with the model file; nothing was written"
    )
}
