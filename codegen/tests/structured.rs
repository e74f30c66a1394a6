//! The structured (unexpanded) MMM programs against the expanded closed forms, entry by entry, on every open
//! model small enough to expand; and, for the long chains that cannot be expanded, against the identities any
//! correct M, h, g must satisfy: T = ½ q̇ᵀ M q̇, q̇ᵀ h = ½ q̇ᵀ Ṁ q̇ and g = ∂V/∂q (by central differences).
//!
//! The recursive (composite-body) form of the chains, declared in tree form, is checked against the
//! body-by-body sums, and the tree form itself against the same chain declared in world coordinates.
//!
//! One test function runs everything, because the expanded derivations use the CAS, which allows one thread.

use std::fs;
use std::path::Path;
use std::time::Instant;

use codegen::expr::Expr;
use codegen::program::Program;
use codegen::structured::structured;

fn model(name: &str) -> codegen::Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../models/{name}.toml"));
    let text = fs::read_to_string(&path).expect("model file");
    codegen::parse_model(&format!("models/{name}.toml"), &text).expect("valid model")
}

#[path = "common/state.rs"]
mod state;
use state::{paired, run, State};

fn close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() <= 1e-10 * (1.0 + a.abs().max(b.abs())), "{what}: structured {a} vs expanded {b}");
}

fn compare_with_expanded(name: &str) {
    let m = model(name);
    let s = structured(&m).expect("an open model has a structured form");
    let d = codegen::derive(&m).expect("derivation");
    let e = &d.equations;
    let n = m.dof();
    for seed in [0.1, 0.9, 2.3] {
        let st = State::new(&m, seed);
        let ev = |x: &Expr| x.eval(&|y| st.value(y));
        let pairs: Vec<(&str, Vec<f64>, Vec<f64>)> = vec![
            ("M", run(&s, &s.sums.mass_matrix, &st), e.mass_matrix.iter().flatten().map(ev).collect()),
            ("h", run(&s, &s.sums.bias, &st), e.bias.iter().map(ev).collect()),
            ("g", run(&s, &s.sums.gravity, &st), e.gravity.iter().map(ev).collect()),
            ("B", run(&s, &s.sums.input_matrix, &st), e.input_matrix.iter().flatten().map(ev).collect()),
            ("M qdd + h + g", run(&s, &s.sums.generalized_forces, &st), e.generalized_forces.iter().map(ev).collect()),
            (
                "C",
                run(&s, &s.coupling, &st),
                d.kinematics.iter().flat_map(|k| k.coupling.iter().flatten()).map(ev).collect(),
            ),
            ("T", run(&s, &[s.kinetic_energy], &st), vec![ev(&e.kinetic_energy)]),
            ("V", run(&s, &[s.potential_energy], &st), vec![ev(&e.potential_energy)]),
        ];
        for (what, a, b) in pairs {
            assert_eq!(a.len(), b.len(), "{name} {what}: sizes");
            for (i, (x, y)) in a.iter().zip(&b).enumerate() {
                close(*x, *y, &format!("{name} {what}[{i}]"));
            }
        }
        // B τ − h − g, and every body's C_kᵀ f_k.
        let rhs = run(&s, &s.sums.rhs, &st);
        let gf: Vec<f64> = e.generalized_forces.iter().map(ev).collect();
        let mq: Vec<f64> = (0..n).map(|i| (0..n).map(|j| ev(&e.mass_matrix[i][j]) * st.qdd[j]).sum()).collect();
        let bt: Vec<f64> =
            (0..n).map(|i| (0..m.inputs()).map(|j| ev(&e.input_matrix[i][j]) * st.tau[j]).sum()).collect();
        for i in 0..n {
            close(rhs[i], bt[i] - (gf[i] - mq[i]), &format!("{name} rhs[{i}]"));
        }
        for (k, c) in s.contributions.iter().enumerate() {
            for (i, x) in run(&s, c, &st).iter().enumerate() {
                close(*x, ev(&e.contributions[k][i]), &format!("{name} contribution {k}[{i}]"));
            }
        }
    }
}

/// The identities of a correct Lagrangian model, checked with central differences at one state.
fn check_identities(name: &str) {
    let m = model(name);
    let started = Instant::now();
    let s = structured(&m).expect("open model");
    let built = started.elapsed();
    let n = m.dof();
    let st = State::new(&m, 0.4);
    let mm = run(&s, &s.sums.mass_matrix, &st);
    let t = run(&s, &[s.kinetic_energy], &st)[0];
    let quad: f64 = (0..n).map(|i| (0..n).map(|j| st.qd[i] * mm[i * n + j] * st.qd[j]).sum::<f64>()).sum();
    close(t, 0.5 * quad, &format!("{name} T = ½ q̇ᵀ M q̇"));
    for i in 0..n {
        for j in 0..n {
            assert_eq!(mm[i * n + j], mm[j * n + i], "{name}: M symmetric");
        }
    }
    // Ṁ q̇ by a central difference along q̇.
    let hstep = 1e-5;
    let shifted = |sign: f64| {
        let mut s2 =
            State { p: st.p.clone(), q: st.q.clone(), qd: st.qd.clone(), qdd: st.qdd.clone(), tau: st.tau.clone() };
        for (q, v) in s2.q.iter_mut().zip(&st.qd) {
            *q += sign * hstep * v;
        }
        s2
    };
    let (mp, mn) = (run(&s, &s.sums.mass_matrix, &shifted(1.0)), run(&s, &s.sums.mass_matrix, &shifted(-1.0)));
    let mdot: Vec<f64> = mp.iter().zip(&mn).map(|(a, b)| (a - b) / (2.0 * hstep)).collect();
    let h = run(&s, &s.sums.bias, &st);
    let power: f64 = (0..n).map(|i| st.qd[i] * h[i]).sum();
    let half_mdot: f64 =
        0.5 * (0..n).map(|i| (0..n).map(|j| st.qd[i] * mdot[i * n + j] * st.qd[j]).sum::<f64>()).sum::<f64>();
    assert!((power - half_mdot).abs() <= 1e-6 * (1.0 + power.abs()), "{name}: q̇ᵀh = {power} vs ½q̇ᵀṀq̇ = {half_mdot}");
    // g = ∂V/∂q.
    let g = run(&s, &s.sums.gravity, &st);
    for (i, &gi) in g.iter().enumerate().take(n) {
        let v = |sign: f64| {
            let mut s2 =
                State { p: st.p.clone(), q: st.q.clone(), qd: st.qd.clone(), qdd: st.qdd.clone(), tau: st.tau.clone() };
            s2.q[i] += sign * hstep;
            run(&s, &[s.potential_energy], &s2)[0]
        };
        let dv = (v(1.0) - v(-1.0)) / (2.0 * hstep);
        assert!((gi - dv).abs() <= 1e-6 * (1.0 + dv.abs()), "{name}: g[{i}] = {gi} vs ∂V/∂q = {dv}");
    }
    // M q̈ + h + g from the direct sum equals its pieces.
    let gf = run(&s, &s.sums.generalized_forces, &st);
    for i in 0..n {
        let mq: f64 = (0..n).map(|j| mm[i * n + j] * st.qdd[j]).sum();
        close(gf[i], mq + h[i] + g[i], &format!("{name} Q[{i}]"));
    }
    let cost = Program::with_outputs(
        &s.graph,
        s.sums.mass_matrix.iter().chain(&s.sums.bias).chain(&s.sums.gravity).copied().collect(),
    )
    .cost();
    eprintln!(
        "{name}: structured programs built in {:.0} ms; M + h + g cost {} operations",
        built.as_secs_f64() * 1e3,
        cost.total()
    );
}

/// The recursive form against the body-by-body sums of the same model.
fn compare_tree(name: &str) {
    let m = model(name);
    let s = structured(&m).expect("open model");
    let t = s.tree.as_ref().expect("a tree-form model has the recursive form");
    for seed in [0.2, 1.7] {
        let st = State::new(&m, seed);
        for (what, a, b) in paired(t, &s.sums) {
            let (x, y) = (run(&s, a, &st), run(&s, b, &st));
            for (i, (x, y)) in x.iter().zip(&y).enumerate() {
                close(*x, *y, &format!("{name} recursive {what}[{i}]"));
            }
        }
    }
    let cost = |o: Vec<usize>| s.program(&o).cost().total();
    eprintln!(
        "{name}: M + h + g cost {} operations recursively, {} body by body",
        cost(t.mass_matrix.iter().chain(&t.bias).chain(&t.gravity).copied().collect()),
        cost(s.sums.mass_matrix.iter().chain(&s.sums.bias).chain(&s.sums.gravity).copied().collect())
    );
}

/// A chain declared with world-frame orientations and positions, as the paper declares its bodies.
fn world_chain(n: usize) -> String {
    let tree = fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../models/chain_{n}.toml")))
        .expect("chain");
    let head = &tree[..tree.find("[[bodies]]").expect("bodies")];
    let torques = &tree[tree.find("[[torques]]").expect("torques")..];
    let axis = |i: usize| if i % 2 == 1 { "z" } else { "x" };
    let rot = |i: usize| (1..=i).map(|j| format!("R{}(q{j})", axis(j))).collect::<Vec<_>>().join("*");
    let mut bodies = String::new();
    for i in 1..=n {
        let mut pos: Vec<String> = (1..i).map(|j| format!("{}*[0, -2*l{j}, 0]", rot(j))).collect();
        pos.push(format!("{}*[0, -l{i}, 0]", rot(i)));
        bodies += &format!(
            "[[bodies]]\nname = \"link{i}\"\nmotion = \"spatial\"\nmass = \"m{i}\"\ninertia = [\"ixx{i}\", \"iyy{i}\", \"izz{i}\"]\norientation = \"{}\"\nposition = \"{}\"\n\n",
            rot(i),
            pos.join(" + ")
        );
    }
    format!("{head}{bodies}{torques}")
}

fn compare_world_and_tree_forms(n: usize) {
    let tree = model(&format!("chain_{n}"));
    let world = codegen::parse_model(&format!("models/chain_{n}.toml"), &world_chain(n)).expect("world-form chain");
    assert!(world.bodies.iter().all(|b| b.joint.is_none()));
    let (a, b) = (structured(&tree).expect("open"), structured(&world).expect("open"));
    assert!(b.tree.is_none(), "world-declared bodies have no recursive form");
    for seed in [0.3, 1.1] {
        let st = State::new(&tree, seed);
        for (x, y) in [
            (&a.sums.mass_matrix, &b.sums.mass_matrix),
            (&a.sums.bias, &b.sums.bias),
            (&a.sums.gravity, &b.sums.gravity),
            (&a.coupling, &b.coupling),
        ] {
            for (i, (x, y)) in run(&a, x, &st).iter().zip(&run(&b, y, &st)).enumerate() {
                close(*x, *y, &format!("chain_{n} tree vs world form [{i}]"));
            }
        }
    }
}

#[test]
fn structured_programs_agree_with_the_expanded_forms_and_the_lagrangian_identities() {
    for name in ["exo_parallel", "exo_parallel_coupler", "chain_2"] {
        compare_with_expanded(name);
    }
    // Loop models get the structured form too; `structured_loops.rs` checks it against the expanded one.
    assert!(structured(&model("exo_four_bar")).is_some_and(|s| s.dependent_rates.len() == 2), "a loop model's form");
    for name in ["chain_2", "chain_4", "chain_6", "chain_12"] {
        check_identities(name);
        compare_tree(name);
    }
    compare_world_and_tree_forms(4);
    assert!(structured(&model("exo_parallel")).is_some_and(|s| s.tree.is_none()));
}
