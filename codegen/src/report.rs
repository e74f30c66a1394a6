//! The human-readable equations file of a model: coordinates, parameters, every body's u_k, C_k and f_k,
//! and the collected entries of M, h, g and B, one per line in a fixed order, so that `git diff` after a
//! design change shows exactly which terms changed.

use std::fmt::Write;

use crate::emit::Function;
use crate::equations::Equations;
use crate::expr::{Expr, Sym};
use crate::kinematics::BodyKinematics;
use crate::model::{Model, Motion};
use crate::render::header;
use crate::simplify::{collect, pretty};

fn name_of(model: &Model) -> impl Fn(Sym) -> String + '_ {
    move |s| match s {
        Sym::Vel(i) => format!("dot({})", model.coordinates[i].name),
        Sym::Acc(i) => format!("ddot({})", model.coordinates[i].name),
        other => model.sym_name(other),
    }
}

fn show(model: &Model, e: &Expr) -> String {
    pretty(&collect(e), &name_of(model))
}

/// The equations file of a model, as Markdown.
pub fn equations_file(model: &Model, kin: &[BodyKinematics], efforts: &[Vec<Expr>], eqs: &Equations, functions: &[Function]) -> String {
    let mut o = String::new();
    let n = model.dof();
    let coord = |i: usize| model.coordinates[i].name.clone();
    let _ = writeln!(o, "<!-- {} -->\n", header(&model.file));
    let _ = writeln!(o, "# `{}`\n\n{}\n", model.name, model.description);
    let _ = writeln!(o, "Equations of motion: M(q) q̈ + h(q, q̇) + g(q) = B(q) τ, with Q = Cᵀ f = B τ − M q̈ − h − g (Eq. 7).");
    let _ = writeln!(o, "`dot(x)` and `ddot(x)` are the first and second time derivatives of coordinate `x`.\n");

    let _ = writeln!(o, "## Coordinates\n\n| coordinate | kind | meaning |\n|---|---|---|");
    for c in &model.coordinates {
        let _ = writeln!(o, "| `{}` | independent | {} |", c.name, c.meaning);
    }
    for d in &model.dependent {
        let _ = writeln!(o, "| `{}` | dependent: `{} = {}` | {} |", d.name, d.name, show(model, &d.definition), d.meaning);
    }
    let inputs: Vec<String> = model.torques.iter().map(|t| format!("`{}` on `{}`", t.name, model.bodies[t.body].name)).collect();
    let _ = writeln!(o, "\nDegrees of freedom: {n}. Inputs: {}.\n", if inputs.is_empty() { "none".to_string() } else { inputs.join(", ") });

    let _ = writeln!(o, "## Parameters\n\n| parameter | unit | meaning |\n|---|---|---|");
    for p in &model.parameters {
        let _ = writeln!(o, "| `{}` | {} | {} |", p.name, p.unit, p.meaning);
    }
    if !model.parameter_sets.is_empty() {
        let _ = write!(o, "\n### Parameter sets\n\n| set |");
        for p in &model.parameters {
            let _ = write!(o, " `{}` |", p.name);
        }
        let _ = write!(o, "\n|---|");
        for _ in &model.parameters {
            let _ = write!(o, "---|");
        }
        let _ = writeln!(o);
        for s in &model.parameter_sets {
            let _ = write!(o, "| `{}` |", s.name);
            for v in &s.values {
                let _ = write!(o, " {v} |");
            }
            let _ = writeln!(o);
        }
    }
    let g: Vec<String> = model.gravity.iter().map(|e| show(model, e)).collect();
    let _ = writeln!(o, "\nGravity (frame 0): [{}].\n", g.join(", "));

    let _ = writeln!(o, "## Bodies\n");
    let mut row = 1;
    for ((b, k), f) in model.bodies.iter().zip(kin).zip(efforts) {
        let lambda = b.motion.lambda();
        let kind = match b.motion {
            Motion::Planar => "planar",
            Motion::Spatial => "spatial",
        };
        let _ = writeln!(o, "### `{}` ({kind}, λ = {lambda}, rows u{}..u{})\n", b.name, row, row + lambda - 1);
        let _ = writeln!(o, "Mass `{}`; centre of mass (frame 0) [{}].\n", show(model, &b.mass), b.position.iter().map(|e| show(model, e)).collect::<Vec<_>>().join(", "));
        let _ = writeln!(o, "```text");
        for (i, u) in k.velocities.iter().enumerate() {
            let _ = writeln!(o, "u{} = {}", row + i, show(model, u));
        }
        for (i, c) in k.coupling.iter().enumerate() {
            for (j, e) in c.iter().enumerate() {
                let _ = writeln!(o, "C[u{}, {}] = {}", row + i, coord(j), show(model, e));
            }
        }
        for (i, e) in f.iter().enumerate() {
            let _ = writeln!(o, "f[u{}] = {}", row + i, show(model, e));
        }
        let _ = writeln!(o, "```\n");
        row += lambda;
    }

    let _ = writeln!(o, "## Equations of motion\n\n```text");
    for i in 0..n {
        for j in 0..n {
            let _ = writeln!(o, "M[{}, {}] = {}", coord(i), coord(j), show(model, &eqs.mass_matrix[i][j]));
        }
    }
    for i in 0..n {
        let _ = writeln!(o, "h[{}] = {}", coord(i), show(model, &eqs.bias[i]));
    }
    for i in 0..n {
        let _ = writeln!(o, "g[{}] = {}", coord(i), show(model, &eqs.gravity[i]));
    }
    for i in 0..n {
        for (j, t) in model.torques.iter().enumerate() {
            let _ = writeln!(o, "B[{}, {}] = {}", coord(i), t.name, show(model, &eqs.input_matrix[i][j]));
        }
    }
    let _ = writeln!(o, "```\n\n## Energies\n\n```text");
    let _ = writeln!(o, "T = {}", show(model, &eqs.kinetic_energy));
    let _ = writeln!(o, "V = {}", show(model, &eqs.potential_energy));
    let _ = writeln!(o, "```\n\n## Contribution of each body to Q = Cᵀ f\n\n```text");
    for (b, c) in model.bodies.iter().zip(&eqs.contributions) {
        for (i, e) in c.iter().enumerate() {
            let _ = writeln!(o, "{}[{}] = {}", b.name, coord(i), show(model, e));
        }
    }
    let _ = writeln!(o, "```\n\n## Cost of the generated functions\n\n| function | additions | multiplications | divisions | sin_cos | total |\n|---|---|---|---|---|---|");
    for f in functions {
        let c = f.cost;
        let _ = writeln!(o, "| `{}` | {} | {} | {} | {} | {} |", f.name, c.adds, c.muls, c.divs, c.trig, c.total());
    }
    o
}
