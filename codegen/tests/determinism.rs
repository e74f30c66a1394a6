//! Generation is a pure function of the model text: the same model, generated twice in one process and after
//! another model has created its own CAS symbols, gives byte-identical files.

use std::fs;
use std::path::Path;

fn model(name: &str) -> codegen::Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models").join(format!("{name}.toml"));
    let text = fs::read_to_string(&path).expect("shipped model exists");
    codegen::parse_model(&format!("models/{name}.toml"), &text).expect("shipped model is valid")
}

#[test]
fn generating_twice_gives_identical_bytes() {
    let a = codegen::generate(&model("exo_parallel")).expect("generates");
    let _other = codegen::generate(&model("exo_parallel_coupler")).expect("generates");
    let b = codegen::generate(&model("exo_parallel")).expect("generates");
    assert_eq!(a.rust, b.rust);
    assert_eq!(a.equations, b.equations);
}
