//! The structured form of the loop models (dependent rates and accelerations solved at run time, loop by loop)
//! against their expanded closed forms, entry by entry, at assembled states of every parameter set: M, h, g, B,
//! M q̈ + h + g, B τ − h − g, the coupling matrix, the energies and the dependent rates.
//!
//! The expanded forms take the closure's symbolic ratios G and S (`closure::closure`); the structured ones solve
//! Φ_d numerically in the emitted program, so the two share only the model file. The states are assembled by
//! Newton's method (`Closure::assemble`); off the constraint manifold the two forms need not agree.
//!
//! One test function runs everything, because the expanded derivations use the CAS, which allows one thread.

use std::fs;
use std::path::Path;

use codegen::emit::expanded_program;
use codegen::expr::{Expr, Sym};
use codegen::structured::structured;

fn model(name: &str) -> codegen::Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../models/{name}.toml"));
    let text = fs::read_to_string(&path).expect("model file");
    codegen::parse_model(&format!("models/{name}.toml"), &text).expect("valid model")
}

fn compare_with_expanded(name: &str) {
    let m = model(name);
    let s = structured(&m).expect("a four-bar has a structured form");
    assert_eq!(s.dependent_rates.len(), m.dependent_coordinates().len());
    let d = codegen::derive(&m).expect("derivation");
    let (e, closure) = (&d.equations, &d.closure);
    let expanded = |outputs: Vec<Expr>| expanded_program(closure, &outputs);
    let dependent = m.dependent_coordinates();
    let forms: Vec<(&str, Vec<usize>, codegen::program::Program)> = vec![
        ("M", s.sums.mass_matrix.clone(), expanded(e.mass_matrix.iter().flatten().cloned().collect())),
        ("h", s.sums.bias.clone(), expanded(e.bias.clone())),
        ("g", s.sums.gravity.clone(), expanded(e.gravity.clone())),
        ("B", s.sums.input_matrix.clone(), expanded(e.input_matrix.iter().flatten().cloned().collect())),
        ("M qdd + h + g", s.sums.generalized_forces.clone(), expanded(e.generalized_forces.clone())),
        (
            "B tau - h - g",
            s.sums.rhs.clone(),
            expanded(e.generalized.iter().map(|q| q.subst(&|x| matches!(x, Sym::Acc(_)).then(Expr::zero))).collect()),
        ),
        (
            "C",
            s.coupling.clone(),
            expanded(d.kinematics.iter().flat_map(|k| k.coupling.iter().flatten().cloned()).collect()),
        ),
        ("T", vec![s.kinetic_energy], expanded(vec![e.kinetic_energy.clone()])),
        ("V", vec![s.potential_energy], expanded(vec![e.potential_energy.clone()])),
        ("qd_d", s.dependent_rates.clone(), expanded(dependent.iter().map(|&j| closure.rates[j].clone()).collect())),
    ];
    let mut compared = 0;
    for (set, ps) in m.parameter_sets.iter().enumerate() {
        let home: Vec<f64> = m.assembly.as_ref().expect("assembly").values.iter().map(|v| v.unwrap_or(0.0)).collect();
        for k in 0..6 {
            let wave = |i: usize, a: f64| (a * (i as f64 + 1.0) + 0.37 * k as f64 + set as f64).sin();
            let mut q = home.clone();
            for (j, &i) in m.independent().iter().enumerate() {
                q[i] += 0.8 * wave(j, 0.7);
            }
            let q = closure.assemble(&m, &ps.values, q).expect("an assembled pose near home");
            let qd: Vec<f64> = (0..m.dof()).map(|i| 2.0 * wave(i, 1.1)).collect();
            let qdd: Vec<f64> = (0..m.dof()).map(|i| 5.0 * wave(i, 1.9)).collect();
            let tau: Vec<f64> = (0..m.inputs()).map(|i| wave(i, 2.3)).collect();
            let value = |x: Sym| match x {
                Sym::Param(i) => ps.values[i],
                Sym::Coord(i) => q[i],
                Sym::Vel(i) => qd[i],
                Sym::Acc(i) => qdd[i],
                Sym::Input(i) => tau[i],
                Sym::Aux(_) => f64::NAN,
            };
            for (what, nodes, closed) in &forms {
                let a = s.program(nodes).eval(&value);
                let b = closed.eval(&value);
                assert_eq!(a.len(), b.len(), "{name} {what}: sizes");
                let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
                for (i, (x, y)) in a.iter().zip(&b).enumerate() {
                    assert!(
                        (x - y).abs() <= 1e-11 * scale,
                        "{name} {what}[{i}] at set {}, q = {q:?}: structured {x} vs expanded {y}",
                        ps.name
                    );
                    compared += 1;
                }
            }
        }
    }
    assert!(compared > 100, "{name}: {compared} entries compared");
}

#[test]
fn loop_models_structured_form_matches_the_expanded_one() {
    for name in ["exo_four_bar", "exo_four_bar_full"] {
        compare_with_expanded(name);
    }
}

#[test]
fn loops_are_separated_into_blocks() {
    let m = model("etmicae");
    let loops = codegen::closure::loops(&m).expect("two separable loops");
    let names = |v: &[usize]| v.iter().map(|&i| m.coordinates[i].name.clone()).collect::<Vec<_>>();
    assert_eq!(loops.len(), 2, "two hip four-bars");
    assert_eq!(loops[0].0, vec![0, 1]);
    assert_eq!(names(&loops[0].1), ["qr2", "qr3"]);
    assert_eq!(loops[1].0, vec![2, 3]);
    assert_eq!(names(&loops[1].1), ["ql2", "ql3"]);
}
