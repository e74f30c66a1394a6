//! The human-readable equations file of a model: coordinates, parameters, every body's u_k, C_k and f_k,
//! and the collected entries of M, h, g and B, one per line in a fixed order, so that `git diff` after a
//! design change shows exactly which terms changed.

use std::fmt::Write;

use crate::closure::Closure;
use crate::emit::Function;
use crate::expr::{Expr, Sym};
use crate::model::{Model, Motion};
use crate::render::header;
use crate::simplify::{collect, pretty};
use crate::Derivation;

fn name_of<'a>(model: &'a Model, closure: &'a Closure) -> impl Fn(Sym) -> String + 'a {
    move |s| match s {
        Sym::Vel(i) => format!("dot({})", model.velocity_coordinate(i).name),
        Sym::Acc(i) => format!("ddot({})", model.velocity_coordinate(i).name),
        other => closure.sym_name(model, other),
    }
}

fn show(model: &Model, closure: &Closure, e: &Expr) -> String {
    pretty(&collect(e), &name_of(model, closure))
}

/// A body's inertia tensor: `diag(…)` when its products are zero, else its rows (the products signed, as
/// declared).
fn inertia_text(model: &Model, closure: &Closure, inertia: &[[Expr; 3]; 3]) -> String {
    let products_zero = (0..3).all(|r| (0..3).all(|c| r == c || inertia[r][c].is_zero()));
    if products_zero {
        let diagonal: Vec<String> = (0..3).map(|i| show(model, closure, &inertia[i][i])).collect();
        return format!("diag({})", diagonal.join(", "));
    }
    let rows: Vec<String> = inertia
        .iter()
        .map(|row| format!("[{}]", row.iter().map(|e| show(model, closure, e)).collect::<Vec<_>>().join(", ")))
        .collect();
    format!("[{}]", rows.join(", "))
}

/// The equations file of a model, as Markdown. Without a derivation (`expanded` is `None`, and `why` says
/// why the closed forms were not expanded), it lists the model and the cost of each generated function.
///
/// `checked` is the closure without symbolic intermediates (`closure::checked`) of a loop model that is not
/// expanded; its dependent rates are solved at run time, loop by loop, and listed so.
pub fn equations_file(
    model: &Model,
    expanded: Option<&Derivation>,
    structured: Option<&crate::structured::Structured>,
    checked: Option<&Closure>,
    why: &str,
    functions: &[Function],
) -> String {
    let empty = Closure::default();
    let closure = expanded.map(|d| &d.closure).or(checked).unwrap_or(&empty);
    let mut o = String::new();
    let n = model.dof();
    let _ = writeln!(o, "<!-- {} -->\n", header(&model.file));
    let _ = writeln!(o, "# `{}`\n\n{}\n", model.name, model.description);
    let _ = writeln!(o, "![{} at its reference pose](../figures/{}.svg)\n", model.name, model.name);
    let _ = writeln!(
        o,
        "Equations of motion: M(q) q̈ + h(q, q̇) + g(q) = B(q) τ, with Q = Cᵀ f = B τ − M q̈ − h − g (Eq. 7)."
    );
    let _ = writeln!(o, "`dot(x)` and `ddot(x)` are the first and second time derivatives of coordinate `x`.\n");

    let _ = writeln!(o, "## Coordinates\n\n| coordinate | kind | meaning |\n|---|---|---|");
    for c in &model.coordinates {
        let kind = if c.independent { "independent" } else { "dependent: closed by the constraints" };
        let _ = writeln!(o, "| `{}` | {kind} | {} |", c.name, c.meaning);
    }
    for d in &model.dependent {
        let _ = writeln!(
            o,
            "| `{}` | dependent: `{} = {}` | {} |",
            d.name,
            d.name,
            show(model, closure, &d.definition),
            d.meaning
        );
    }
    let inputs: Vec<String> =
        model.torques.iter().map(|t| format!("`{}` on `{}`", t.name, model.bodies[t.body].name)).collect();
    let _ = writeln!(
        o,
        "\nDegrees of freedom: {n}; mobility from the constraints (Sec. 3.2): {} = {} coordinates − rank Φ_q. Inputs: {}.\n",
        expanded.map(|d| d.closure.mobility).or(checked.map(|c| c.mobility)).unwrap_or(n),
        model.nq(),
        if inputs.is_empty() { "none".to_string() } else { inputs.join(", ") }
    );
    if !model.constraints.is_empty() {
        let _ = writeln!(o, "## Loop closure\n\n```text");
        let mut row = 0;
        for c in &model.constraints {
            for _ in &c.residual {
                let _ =
                    writeln!(o, "Phi{} ({}) = {} = 0", row + 1, c.name, show(model, closure, &closure.residual[row]));
                row += 1;
            }
        }
        if expanded.is_some() {
            for (j, c) in model.coordinates.iter().enumerate().filter(|(_, c)| !c.independent) {
                let _ = writeln!(o, "dot({}) = {}", c.name, show(model, closure, &closure.rates[j]));
            }
        } else {
            let loops = crate::closure::loops(model).unwrap_or_default();
            for (k, (eqs, deps)) in loops.iter().enumerate() {
                let rows: Vec<String> = eqs.iter().map(|r| format!("Phi{}", r + 1)).collect();
                let names: Vec<&str> = deps.iter().map(|&d| model.coordinates[d].name.as_str()).collect();
                let _ = writeln!(
                    o,
                    "loop {}: ({}) from {}, solved at run time: dot = G dot(q_i) with G = -Phi_D^-1 Phi_i, ddot = G ddot(q_i) + gamma with gamma = -Phi_D^-1 (dPhi_q/dt) dot(q)",
                    k + 1,
                    names.join(", "),
                    rows.join(", ")
                );
            }
        }
        for a in &closure.aux {
            let _ = writeln!(o, "{} = {}", a.name, show(model, closure, &a.definition));
        }
        let _ = writeln!(o, "```\n");
        if expanded.is_some() {
            let _ = writeln!(o, "G[d,i] = ∂dot(d)/∂dot(i) are the dependent velocity ratios (q̇_d = −Φ_d⁻¹ Φ_i q̇_i) and S[d,i,k] = ∂(dG[d,i]/dt)/∂dot(k). In the paper's notation, G[q3,q1] = (L1/L3) Δ3 and G[q2,q1] = (L1/L2) Δ2.\n");
        } else {
            let _ = writeln!(o, "Each loop's Φ_D is a block of Φ_d; the generated code solves it by an unrolled cofactor inverse at the current q.\n");
        }
    }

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
    let g: Vec<String> = model.gravity.iter().map(|e| show(model, closure, e)).collect();
    let _ = writeln!(o, "\nGravity (frame 0): [{}].\n", g.join(", "));
    match expanded {
        Some(d) => derived_sections(&mut o, model, d),
        None => {
            let _ = writeln!(o, "## Bodies\n\n| body | motion | mass | inertia (body frame, at the centre of mass) |\n|---|---|---|---|");
            for b in &model.bodies {
                let motion = if b.motion == Motion::Planar { "planar" } else { "spatial" };
                let _ = writeln!(
                    o,
                    "| `{}` | {motion} | `{}` | {} |",
                    b.name,
                    show(model, closure, &b.mass),
                    inertia_text(model, closure, &b.inertia)
                );
            }
            let _ = writeln!(o, "\nThe bodies' orientations and positions are as declared in `{}`.\n", model.file);
            if let Some(st) = structured {
                structured_bodies(&mut o, model, closure, st);
            }
            let _ = writeln!(o, "## Closed forms\n\nThe equations are not expanded into closed forms for this model: {why}. Every function is generated from the structured MMM form, which keeps each body's u_k, C_k and f_k as intermediates and sums Cᵀ f body by body (see docs/performance.md).\n");
            if let Some(d) = structured.and_then(|s| s.derived.as_ref()) {
                let _ = writeln!(o, "The linearisation (`linearisation_terms`, `forward_dynamics_jacobians`) and the regressor are derivatives of the structured and recursive programs.\n");
                if !model.constraints.is_empty() {
                    let _ = writeln!(o, "The derivatives with respect to q follow the constraints: each independent coordinate's direction moves the dependent coordinates by the velocity ratios G = ∂q̇_d/∂q̇_i of the run-time closure, so ∂Q/∂q is the derivative along the constraint manifold. The regressor is that of the projected equations, which stay linear in θ.\n");
                }
                if let Some(method) = &d.method {
                    let _ = writeln!(o, "{method}.\n");
                }
                if let Some(why) = &d.runtime {
                    let _ = writeln!(o, "{why}.\n");
                }
                numeric_regressor_section(&mut o, model, &d.regressor);
            }
        }
    }
    let _ = writeln!(o, "## Cost of the generated functions\n\nEach function is built from every form that applies (expanded closed forms, structured body-by-body sums, recursive composite-body sums) and emitted from the one with the fewest operations; the last column gives the counts of the forms not chosen. A form in backquotes is a call of the functions it names: `mass_matrix_and_rhs` where that is cheaper, `bias` and `base_regressor` where it costs at most a fifth more (the module then holds one program instead of two), and `linearisation_terms` by dual numbers where its own program would pass {} operations (counted lane by lane).\n\n| function | form | additions | multiplications | divisions | sin_cos | total | other forms |\n|---|---|---|---|---|---|---|---|", crate::derivative::OPERATION_LIMIT);
    for f in functions {
        let c = f.cost;
        let others: Vec<String> =
            f.alternatives.iter().map(|(form, c)| format!("{} {}", form.label(), c.total())).collect();
        let other = if others.is_empty() { "–".to_string() } else { others.join(", ") };
        let _ = writeln!(
            o,
            "| `{}` | {} | {} | {} | {} | {} | {} | {other} |",
            f.name,
            f.form.label(),
            c.adds,
            c.muls,
            c.divs,
            c.trig,
            c.total()
        );
    }
    o
}

/// The sections that show the derivation: every body's u_k, C_k and f_k, M, h, g, B, the energies, the
/// contributions and the regressor.
fn derived_sections(o: &mut String, model: &Model, d: &Derivation) {
    let (closure, kin, efforts, eqs, reg) = (&d.closure, &d.kinematics, &d.efforts, &d.equations, &d.regressor);
    let n = model.dof();
    let coord = |i: usize| model.velocity_coordinate(i).name.clone();

    let _ = writeln!(o, "## Bodies\n");
    let mut row = 1;
    for ((b, k), f) in model.bodies.iter().zip(kin).zip(efforts) {
        let lambda = b.motion.lambda();
        let kind = match b.motion {
            Motion::Planar => "planar",
            Motion::Spatial => "spatial",
        };
        let _ = writeln!(o, "### `{}` ({kind}, λ = {lambda}, rows u{}..u{})\n", b.name, row, row + lambda - 1);
        let _ = writeln!(
            o,
            "Mass `{}`; centre of mass (frame 0) [{}].\n",
            show(model, closure, &b.mass),
            b.position.iter().map(|e| show(model, closure, e)).collect::<Vec<_>>().join(", ")
        );
        let _ = writeln!(o, "```text");
        for (i, u) in k.velocities.iter().enumerate() {
            let _ = writeln!(o, "u{} = {}", row + i, show(model, closure, u));
        }
        for (i, c) in k.coupling.iter().enumerate() {
            for (j, e) in c.iter().enumerate() {
                let _ = writeln!(o, "C[u{}, {}] = {}", row + i, coord(j), show(model, closure, e));
            }
        }
        for (i, e) in f.iter().enumerate() {
            let _ = writeln!(o, "f[u{}] = {}", row + i, show(model, closure, e));
        }
        let _ = writeln!(o, "```\n");
        row += lambda;
    }

    let _ = writeln!(o, "## Equations of motion\n\n```text");
    for i in 0..n {
        for j in 0..n {
            let _ = writeln!(o, "M[{}, {}] = {}", coord(i), coord(j), show(model, closure, &eqs.mass_matrix[i][j]));
        }
    }
    for i in 0..n {
        let _ = writeln!(o, "h[{}] = {}", coord(i), show(model, closure, &eqs.bias[i]));
    }
    for i in 0..n {
        let _ = writeln!(o, "g[{}] = {}", coord(i), show(model, closure, &eqs.gravity[i]));
    }
    for i in 0..n {
        for (j, t) in model.torques.iter().enumerate() {
            let _ = writeln!(o, "B[{}, {}] = {}", coord(i), t.name, show(model, closure, &eqs.input_matrix[i][j]));
        }
    }
    let _ = writeln!(o, "```\n\n## Energies\n\n```text");
    let _ = writeln!(o, "T = {}", show(model, closure, &eqs.kinetic_energy));
    let _ = writeln!(o, "V = {}", show(model, closure, &eqs.potential_energy));
    let _ = writeln!(o, "```\n\n## Contribution of each body to Q = Cᵀ f\n\n```text");
    for (b, c) in model.bodies.iter().zip(&eqs.contributions) {
        for (i, e) in c.iter().enumerate() {
            let _ = writeln!(o, "{}[{}] = {}", b.name, coord(i), show(model, closure, e));
        }
    }
    let _ = writeln!(o, "```\n\n## Inertial parameters and base parameters\n");
    match reg {
        Err(why) => {
            let _ = writeln!(o, "No regressor is generated: {why}.\n");
            let _ = writeln!(o, "```text");
        }
        Ok(reg) => {
            let theta: Vec<String> = reg.theta.iter().map(|&i| format!("`{}`", model.parameters[i].name)).collect();
            let _ = writeln!(o, "M q̈ + h + g = Y(q, q̇, q̈) θ with θ = [{}]. Regrouped base parameters (columns of Y that are proportional merge; zero columns drop):\n", theta.join(", "));
            let _ = writeln!(o, "```text");
            for (k, b) in reg.base.iter().enumerate() {
                let _ = writeln!(o, "theta_b{} = {}", k + 1, crate::emit::base_name(model, reg, b));
            }
            for &j in &reg.unidentifiable {
                let _ = writeln!(
                    o,
                    "{} does not affect the equations (unidentifiable)",
                    model.parameters[reg.theta[j]].name
                );
            }
        }
    }
    let _ = writeln!(o, "```\n");
}

/// The inertial and base parameters of a model without closed forms: θ, and the base parameters found by the
/// numeric rank-revealing QR of `crate::identification`, or why there are none.
fn numeric_regressor_section(
    o: &mut String,
    model: &Model,
    reg: &Result<crate::identification::ProgramRegressor, String>,
) {
    let _ = writeln!(o, "## Inertial parameters and base parameters\n");
    let reg = match reg {
        Err(why) => {
            let _ = writeln!(o, "No regressor is generated: {why}.\n");
            return;
        }
        Ok(reg) => reg,
    };
    let theta: Vec<String> = reg.theta.iter().map(|&i| format!("`{}`", model.parameters[i].name)).collect();
    let _ = writeln!(o, "M q̈ + h + g = Y(q, q̇, q̈) θ with θ = [{}]. Y's columns are the derivatives of the program for M q̈ + h + g with respect to θ.\n", theta.join(", "));
    match &reg.base {
        Err(why) => {
            let _ = writeln!(o, "No base parameters are generated: {why}.\n");
        }
        Ok(b) => {
            let exact = match &b.exact {
                Ok(k) => format!(" The groups are exact: at {k} random rational states (each revolute coordinate's sine and cosine a rational point (2t, 1 − t²)/(1 + t²) of the unit circle, the other parameters random rationals near their values), every column of Y equals its combination of the base columns, and every unidentifiable column is zero, in exact rational arithmetic."),
                Err(why) => format!(" The groups are not checked in exact arithmetic: {why}."),
            };
            let _ = writeln!(
                o,
                "Base parameters by the numeric method: Y stacked over {} random states for each of {} draw(s) of the other parameters, a column-pivoted Householder QR for the rank (tolerance {:e} of the largest pivot, columns scaled to unit length), base columns chosen in θ order, and every other column written as a combination of them that is exact to 1e-9 at every sample (the symbolic regrouping needs the closed forms, which this model does not have).{exact} {} base parameters:\n",
                b.states,
                b.draws,
                crate::identification::RANK_TOLERANCE,
                b.groups.len()
            );
            let _ = writeln!(o, "```text");
            for k in 0..b.groups.len() {
                let v = b.value(&reg.theta, k);
                let _ = writeln!(o, "theta_b{} = {}", k + 1, pretty(&collect(&v), &|s| model.sym_name(s)));
            }
            for &j in &b.unidentifiable {
                let _ = writeln!(
                    o,
                    "{} does not affect the equations (unidentifiable)",
                    model.parameters[reg.theta[j]].name
                );
            }
            let _ = writeln!(o, "```\n");
        }
    }
}

/// The longest closed form printed for a body's declared pose; longer ones are named, not written out.
const SHORT: usize = 120;

/// Each body's u_k, C_k and f_k as the structured form builds them: as intermediates of the body's pose (its
/// parent's pose and its own joint, or its declared world-frame pose), with the velocities that C_k couples and
/// the efforts in f_k, so that a reader sees the terms without page-long closed forms.
fn structured_bodies(o: &mut String, model: &Model, closure: &Closure, st: &crate::structured::Structured) {
    let n = model.dof();
    let dependent = model.dependent_coordinates();
    let loops = crate::closure::loops(model).unwrap_or_default();
    let vel = |k: usize| format!("dot({})", model.velocity_coordinate(k).name);
    let vector = |v: &[Expr]| format!("[{}]", v.iter().map(|e| show(model, closure, e)).collect::<Vec<_>>().join(", "));
    let _ = writeln!(
        o,
        "## Bodies in the structured form
"
    );
    let _ = writeln!(o, "The structured form keeps every body's u_k = [v_G (frame 0); ω (body frame)], C_k = ∂u_k/∂q̇ and f_k as intermediates: v_G = dp_G/dt and ω from Rᵀ dR/dt are forward-mode time derivatives of the pose, along the dependent rates of the loops where the body moves with them; C_k differentiates u_k with respect to each independent rate; f_k = [F_a − m dv_G/dt; M_a − (I dω/dt + ω × I ω)]. Each body's C_kᵀ f_k is the function `contribution_<body>`, whose cost is in the last table.\n");
    let mut row = 0;
    for (k, b) in model.bodies.iter().enumerate() {
        let lambda = b.motion.lambda();
        let kind = if b.motion == Motion::Planar { "planar" } else { "spatial" };
        let _ = writeln!(o, "### `{}` ({kind}, λ = {lambda}, rows u{}..u{})\n\n```text", b.name, row + 1, row + lambda);
        match &b.joint {
            Some(j) => {
                let parent = j.parent.map(|p| model.bodies[p].name.clone()).unwrap_or_else(|| "frame 0".to_string());
                // The joint's constant origin rotation, written only where it is not the identity.
                let identity = (0..3).all(|r| {
                    (0..3).all(|c| show(model, closure, &j.origin_rotation[r][c]) == if r == c { "1" } else { "0" })
                });
                let r0 = if identity {
                    String::new()
                } else {
                    let rows: Vec<String> = j.origin_rotation.iter().map(|r| vector(r)).collect();
                    format!(" [{}]", rows.join(", "))
                };
                let motion = match (j.kind, j.coordinate) {
                    (crate::model::JointKind::Revolute, Some(c)) => {
                        format!("R = R({parent}){r0} Rot({}, {})", vector(&j.axis), model.coordinates[c].name)
                    }
                    (crate::model::JointKind::Prismatic, Some(c)) => {
                        format!("R = R({parent}){r0}, sliding {} along {}", model.coordinates[c].name, vector(&j.axis))
                    }
                    _ => format!("R = R({parent}){r0} (fixed joint)"),
                };
                let from = match j.parent {
                    Some(p) if model.bodies[p].joint.is_none() => format!("{parent}'s centre of mass, in its frame"),
                    Some(_) => format!("{parent}'s joint origin, in its joint frame"),
                    None => "the origin of frame 0".to_string(),
                };
                let _ = writeln!(o, "pose: {motion}; joint origin {} from {from}", vector(&j.origin));
                let _ = writeln!(o, "      p_G = joint origin + R {}", vector(&j.centre_of_mass));
            }
            None => {
                let position = vector(&b.position);
                let position = if position.len() <= SHORT { position } else { "as declared".to_string() };
                let orientation = match &b.angle {
                    Some(a) => format!("angle {}", show(model, closure, a)),
                    None => "R as declared".to_string(),
                };
                let _ = writeln!(o, "pose (world form): p_G = {position}, {orientation}");
            }
        }
        let _ = writeln!(o, "u = [v_G; ω] ({lambda} entries)");
        // The independent rates that C_k couples: the columns with a non-zero node in the body's rows.
        let columns: Vec<String> = (0..n)
            .filter(|&c| {
                (row..row + lambda).any(|r| {
                    st.coupling.get(r * n + c).is_some_and(|&x| !st.graph.as_num(x).is_some_and(|v| v.is_zero()))
                })
            })
            .map(vel)
            .collect();
        let moves_with: Vec<String> = loops
            .iter()
            .enumerate()
            .filter(|(_, (_, deps))| {
                deps.iter().any(|&d| {
                    b.position
                        .iter()
                        .chain(b.rotation.iter().flatten())
                        .chain(b.angle.iter())
                        .any(|e| e.any_sym(|s| s == Sym::Coord(d)))
                })
            })
            .map(|(i, (_, deps))| {
                let names: Vec<&str> = deps.iter().map(|&d| model.coordinates[d].name.as_str()).collect();
                format!("loop {} ({})", i + 1, names.join(", "))
            })
            .collect();
        let through = if moves_with.is_empty() || dependent.is_empty() {
            String::new()
        } else {
            format!(", through the rates G dot(q_i) of {}", moves_with.join(" and "))
        };
        let columns = if columns.is_empty() { "none".to_string() } else { columns.join(", ") };
        let _ = writeln!(o, "C = ∂u/∂dot(q): non-zero columns {columns}{through}");
        let _ = writeln!(
            o,
            "f = [F_a − m dv_G/dt; M_a − (I dω/dt + ω × I ω)], m = {}, I = {}",
            show(model, closure, &b.mass),
            inertia_text(model, closure, &b.inertia)
        );
        let mut applied = Vec::new();
        if !b.mass.is_zero() {
            applied.push("gravity".to_string());
        }
        for f in model.forces.iter().filter(|f| f.body == k) {
            applied.push(format!("force `{}`", f.name));
        }
        for t in &model.torques {
            if t.body == k {
                applied.push(format!("input `{}`", t.name));
            }
            if t.reaction == Some(k) {
                applied.push(format!("reaction of `{}`", t.name));
            }
        }
        let _ = writeln!(o, "applied: {}", if applied.is_empty() { "none".to_string() } else { applied.join(", ") });
        let _ = writeln!(o, "```\n");
        row += lambda;
    }
}

#[cfg(test)]
mod tests {
    /// A body with products of inertia lists its whole tensor, with the products, in the equations file; a body
    /// without them keeps the short `diag(…)`.
    #[test]
    fn products_of_inertia_are_listed() {
        let model = crate::parse_model("ur5.toml", include_str!("../../models/ur5.toml")).expect("a shipped model");
        let equations = crate::generate(&model).expect("generates").equations;
        let shoulder = equations
            .lines()
            .find(|l| l.starts_with("| `shoulder_link` |"))
            .expect("the shoulder link's row of the bodies table");
        assert!(shoulder.contains("ixy_shoulder_link") && shoulder.contains("[["), "{shoulder}");
        let chain = crate::parse_model("chain_6.toml", include_str!("../../models/chain_6.toml")).expect("shipped");
        let text = crate::generate(&chain).expect("generates").equations;
        assert!(text.contains("I = diag(ixx1, iyy1, izz1)"), "chain_6 keeps the diagonal form");
    }
}
