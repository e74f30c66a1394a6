//! Fuzzes model-file parsing and validation: any text must give a model or located errors, and rendering
//! those errors must work too; nothing may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        match codegen::parse_model("models/fuzz.toml", text) {
            Ok(model) => {
                // A valid model's names and sizes are consistent.
                assert!(model.dof() <= model.nq());
                assert_eq!(model.parameter_sets.iter().all(|s| s.values.len() == model.parameters.len()), true);
            }
            Err(errors) => {
                assert!(!errors.errors.is_empty());
                let _ = errors.to_string();
            }
        }
    }
});
