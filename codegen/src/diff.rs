//! Design-change diffs: what a change of a model did, body first. The report opens with the bodies whose
//! declaration changed (in their own terms, with how far their pose, u_k, C_k, f_k and share moved) and the
//! bodies whose share C_kᵀ f_k changed only through them, then lists every entry of M, h, g and B that changed,
//! with the bodies it comes from and its numeric size, and ends with the torque impact along a reference motion.
//!
//! Two models are compared symbolically only where the generator expands their closed forms (no body past
//! [`crate::EXPANSION_LIMIT`] coordinates; loop models): their symbols are matched by name (parameters,
//! coordinates, inputs, the closure's named intermediates, and a parameter that was only renamed), the new
//! model's expressions are rewritten into the old one's symbols and each difference is brought to canonical
//! form. A larger model is never expanded: its entries, shares and body quantities are compared numerically
//! (`numeric`, `sizes`), which takes well under a second at the sizes of the shipped models. The numbers are
//! computed for every model, so that each changed entry says how much it moves.

use crate::closure::Closure;
use crate::diagnostics::ModelError;
use crate::equations::split;
use crate::expr::{Expr, Sym};
use crate::model::Model;
use crate::simplify::{collect, pretty, simplify};
use crate::{derive, not_expanded, Derivation};

mod bodies;
mod numeric;
mod render;
mod sizes;

pub use render::Format;

use bodies::{cut, BodyChange, Status};
use numeric::Numeric;
use render::{code, text, Block};
use sizes::{BodySizes, Sizes};

/// The longest collected difference printed for an entry; a longer one is given as the changed bodies' shares.
pub const SHORT: usize = 200;
/// The most changed entries listed one by one when they are compared numerically; the rest are summarised.
pub const LISTED: usize = 24;

/// Why two models could not be compared.
#[derive(Clone, Debug, PartialEq)]
pub enum DiffError {
    /// The old model's derivation failed.
    Old(ModelError),
    /// The new model's derivation failed.
    New(ModelError),
    /// The models cannot be compared entry by entry.
    Incompatible(String),
}

/// The report and whether the equations changed (for the exit code).
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub report: String,
    /// Whether some entry of M, h, g or B, or the definition of a closure intermediate, changed.
    pub changed: bool,
}

/// The names of a symbol space: the old model's, extended with what only the new one has.
#[derive(Clone)]
struct Space {
    params: Vec<String>,
    coords: Vec<String>,
    vels: Vec<String>,
    inputs: Vec<String>,
    aux: Vec<String>,
    /// (new name, old name) of the parameters that were only renamed.
    renamed: Vec<(String, String)>,
}

fn index_of(names: &mut Vec<String>, name: &str) -> usize {
    match names.iter().position(|n| n == name) {
        Some(i) => i,
        None => {
            names.push(name.to_string());
            names.len() - 1
        }
    }
}

impl Space {
    fn of(model: &Model, aux: &[String], renamed: Vec<(String, String)>) -> Space {
        Space {
            params: model.parameters.iter().map(|p| p.name.clone()).collect(),
            coords: model.coordinates.iter().map(|c| c.name.clone()).collect(),
            vels: model.independent().iter().map(|&i| model.coordinates[i].name.clone()).collect(),
            inputs: model.torques.iter().map(|t| t.name.clone()).collect(),
            aux: aux.to_vec(),
            renamed,
        }
    }

    /// Rewrites an expression of `model` (whose intermediates are named `aux`) into this space, adding the
    /// names it lacks.
    fn translate(&mut self, e: &Expr, model: &Model, aux: &[String]) -> Expr {
        let mut map = |s: Sym| -> Sym {
            match s {
                Sym::Param(i) => {
                    let name = &model.parameters[i].name;
                    let name = self.renamed.iter().find(|(n, _)| n == name).map_or(name.as_str(), |(_, o)| o.as_str());
                    let name = name.to_string();
                    Sym::Param(index_of(&mut self.params, &name))
                }
                Sym::Coord(i) => Sym::Coord(index_of(&mut self.coords, &model.coordinates[i].name)),
                Sym::Vel(k) => Sym::Vel(index_of(&mut self.vels, &model.velocity_coordinate(k).name)),
                Sym::Acc(k) => Sym::Acc(index_of(&mut self.vels, &model.velocity_coordinate(k).name)),
                Sym::Input(i) => Sym::Input(index_of(&mut self.inputs, &model.torques[i].name)),
                Sym::Aux(i) => Sym::Aux(index_of(&mut self.aux, &aux[i])),
            }
        };
        let mut syms = Vec::new();
        e.visit_syms(&mut |s| syms.push(s));
        let pairs: Vec<(Sym, Sym)> = syms.into_iter().map(|s| (s, map(s))).collect();
        e.subst(&|s| pairs.iter().find(|(a, _)| *a == s).map(|(_, b)| Expr::sym(*b)))
    }

    fn name(&self, s: Sym) -> String {
        match s {
            Sym::Param(i) => self.params[i].clone(),
            Sym::Coord(i) => self.coords[i].clone(),
            Sym::Vel(i) => format!("dot({})", self.vels[i]),
            Sym::Acc(i) => format!("ddot({})", self.vels[i]),
            Sym::Input(i) => self.inputs[i].clone(),
            Sym::Aux(i) => self.aux[i].clone(),
        }
    }
}

/// Every entry of M, h, g and B, with its label, in a fixed order.
fn entries(model: &Model, m: &[Vec<Expr>], h: &[Expr], g: &[Expr], b: &[Vec<Expr>]) -> Vec<(String, Expr)> {
    let n = model.dof();
    let values = (0..n)
        .flat_map(|i| (i..n).map(move |j| m[i][j].clone()))
        .chain(h.iter().take(n).cloned())
        .chain(g.iter().take(n).cloned())
        .chain(b.iter().take(n).flat_map(|row| row.iter().cloned()));
    labels(model).into_iter().zip(values).collect()
}

/// The labels of every entry of M (upper triangle), h, g and B, in the order of [`entries`].
fn labels(model: &Model) -> Vec<String> {
    let n = model.dof();
    let c = |i: usize| model.velocity_coordinate(i).name.clone();
    let mut out = Vec::new();
    for i in 0..n {
        for j in i..n {
            out.push(format!("M[{}, {}]", c(i), c(j)));
        }
    }
    out.extend((0..n).map(|i| format!("h[{}]", c(i))));
    out.extend((0..n).map(|i| format!("g[{}]", c(i))));
    for i in 0..n {
        out.extend(model.torques.iter().map(|t| format!("B[{}, {}]", c(i), t.name)));
    }
    out
}

/// The report of what changed from `old` to `new`, in plain text.
pub fn diff(old: &Model, new: &Model) -> Result<String, DiffError> {
    diff_labelled(old, &old.file, new, &new.file)
}

/// The same, with the labels to print for the two versions (e.g. `models/x.toml at HEAD~1`).
pub fn diff_labelled(old: &Model, old_label: &str, new: &Model, new_label: &str) -> Result<String, DiffError> {
    compare(old, old_label, new, new_label, Format::Plain).map(|o| o.report)
}

/// The parameter sets of the two models, paired by name (by position when no name is shared), with each
/// model's values.
fn paired_sets(old: &Model, new: &Model) -> Vec<(String, Vec<f64>, Vec<f64>)> {
    let by_name: Vec<(String, Vec<f64>, Vec<f64>)> = old
        .parameter_sets
        .iter()
        .filter_map(|a| {
            let b = new.parameter_sets.iter().find(|b| b.name == a.name)?;
            Some((a.name.clone(), a.values.clone(), b.values.clone()))
        })
        .collect();
    if !by_name.is_empty() {
        return by_name;
    }
    old.parameter_sets
        .iter()
        .zip(&new.parameter_sets)
        .map(|(a, b)| (format!("{} / {}", a.name, b.name), a.values.clone(), b.values.clone()))
        .collect()
}

/// One line per parameter whose value changed in some shared parameter set (a design change made in the numbers
/// rather than in the declarations), with the sets and the old and new values.
fn value_changes(
    old: &Model,
    new: &Model,
    renamed: &[(String, String)],
    sets: &[(String, Vec<f64>, Vec<f64>)],
) -> Vec<Block> {
    let mut out = Vec::new();
    for (j, p) in new.parameters.iter().enumerate() {
        let old_name = renamed.iter().find(|(n, _)| n == &p.name).map_or(p.name.as_str(), |(_, o)| o.as_str());
        let Some(i) = old.parameters.iter().position(|q| q.name == old_name) else { continue };
        let changes: Vec<String> = sets
            .iter()
            .filter(|(_, a, b)| a.get(i) != b.get(j))
            .filter_map(|(set, a, b)| {
                let (x, y) = (*a.get(i)?, *b.get(j)?);
                let rel = if x != 0.0 { format!(" ({:+.3} %)", 100.0 * (y - x) / x.abs()) } else { String::new() };
                Some(format!("{set} {x} -> {y}{rel}"))
            })
            .collect();
        if !changes.is_empty() {
            out.push(Block::Line(
                0,
                vec![text("parameter values: "), code(p.name.clone()), text(format!(" in {}", changes.join(", ")))],
            ));
        }
    }
    out
}

/// Parameter values for models that share no parameter set: each parameter a value in [0.5, 1.5] drawn from its
/// name (its old name, if it was renamed), so that both models get the same value for the same parameter.
fn random_set(old: &Model, new: &Model, renamed: &[(String, String)]) -> (String, Vec<f64>, Vec<f64>) {
    let value = |name: &str| {
        let mut h =
            name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3));
        0.5 + crate::closure::next(&mut h)
    };
    let of_new = |name: &str| renamed.iter().find(|(n, _)| n == name).map_or(value(name), |(_, o)| value(o));
    (
        "random parameter values (no parameter set in common)".to_string(),
        old.parameters.iter().map(|p| value(&p.name)).collect(),
        new.parameters.iter().map(|p| of_new(&p.name)).collect(),
    )
}

/// The parameters that were only renamed: one removed and one added with the same unit and the same value in
/// every paired parameter set, where that pairing is unique. (new name, old name).
fn renamings(old: &Model, new: &Model, sets: &[(String, Vec<f64>, Vec<f64>)]) -> Vec<(String, String)> {
    if sets.is_empty() {
        return Vec::new();
    }
    let removed: Vec<usize> = (0..old.parameters.len())
        .filter(|&i| !new.parameters.iter().any(|p| p.name == old.parameters[i].name))
        .collect();
    let added: Vec<usize> = (0..new.parameters.len())
        .filter(|&j| !old.parameters.iter().any(|p| p.name == new.parameters[j].name))
        .collect();
    let matches = |i: usize, j: usize| {
        old.parameters[i].unit == new.parameters[j].unit && sets.iter().all(|(_, a, b)| a[i] == b[j])
    };
    let mut out = Vec::new();
    for &j in &added {
        let candidates: Vec<usize> = removed.iter().copied().filter(|&i| matches(i, j)).collect();
        if let [i] = candidates[..] {
            if added.iter().filter(|&&k| matches(i, k)).count() == 1 {
                out.push((new.parameters[j].name.clone(), old.parameters[i].name.clone()));
            }
        }
    }
    out
}

/// Whether two expressions of the common space are equal: the same in canonical order, or the same value at
/// three random points (an expression rewritten without changing it).
fn equal(a: &Expr, b: &Expr) -> bool {
    if a.clone().canonical_order() == b.clone().canonical_order() {
        return true;
    }
    crate::structured::sample_points(0x5eed_d1ff, 3).iter().all(|point| {
        let value = crate::structured::value_at(point);
        let (x, y) = (a.eval(&value), b.eval(&value));
        (x - y).abs() <= 1e-12 * (1.0 + x.abs().max(y.abs()))
    })
}

/// The report of what changed from `old` to `new`, in `format`, and whether the equations changed.
pub fn compare(
    old: &Model,
    old_label: &str,
    new: &Model,
    new_label: &str,
    format: Format,
) -> Result<Outcome, DiffError> {
    let va: Vec<&str> = old.independent().iter().map(|&i| old.coordinates[i].name.as_str()).collect();
    let vb: Vec<&str> = new.independent().iter().map(|&i| new.coordinates[i].name.as_str()).collect();
    if va != vb {
        return Err(DiffError::Incompatible(format!(
            "the models have different independent coordinates ({} and {}); their equations cannot be compared entry by entry",
            va.join(", "),
            vb.join(", ")
        )));
    }
    let ia: Vec<&str> = old.torques.iter().map(|t| t.name.as_str()).collect();
    let ib: Vec<&str> = new.torques.iter().map(|t| t.name.as_str()).collect();
    if ia != ib {
        return Err(DiffError::Incompatible(format!(
            "the models have different inputs ({} and {}); their input matrices B cannot be compared entry by entry",
            ia.join(", "),
            ib.join(", ")
        )));
    }
    let mut sets = paired_sets(old, new);
    let renamed = renamings(old, new, &sets);
    if sets.is_empty() {
        sets.push(random_set(old, new, &renamed));
    }
    let symbolic = not_expanded(old).is_none() && not_expanded(new).is_none();
    let (da, db) = if symbolic {
        (Some(derive(old).map_err(DiffError::Old)?), Some(derive(new).map_err(DiffError::New)?))
    } else {
        (None, None)
    };
    let aux_a: Vec<String> =
        da.as_ref().map(|d| d.closure.aux.iter().map(|a| a.name.clone()).collect()).unwrap_or_default();
    let aux_b: Vec<String> =
        db.as_ref().map(|d| d.closure.aux.iter().map(|a| a.name.clone()).collect()).unwrap_or_default();
    let space = Space::of(old, &aux_a, renamed.clone());

    // The numbers, from the structured programs where the model has them.
    let sa = crate::structured::structured(old);
    let sb = crate::structured::structured(new);
    let na = numeric_of(old, sa.as_ref(), da.as_ref(), DiffError::Old)?;
    let nb = numeric_of(new, sb.as_ref(), db.as_ref(), DiffError::New)?;

    let same = |a: &Expr, b: &Expr| {
        let mut s = space.clone();
        let b = s.translate(b, new, &aux_b);
        equal(a, &b)
    };
    let declared = bodies::declarations(old, new, &same);
    let names: Vec<String> = declared.iter().map(|b| b.name.clone()).collect();
    let set_values: Vec<(Vec<f64>, Vec<f64>)> = sets.iter().map(|(_, a, b)| (a.clone(), b.clone())).collect();
    let sizes = sizes::sizes(&na, &nb, &set_values, &names);
    if sizes.states == 0 {
        return Err(DiffError::Incompatible(format!(
            "the loops of `{}` or `{}` close at none of the {} fixed states, so the models cannot be compared numerically",
            old.name,
            new.name,
            numeric::STATES
        )));
    }

    let mut report = Report { blocks: Vec::new(), changed: false };
    let params = |m: &Model| -> Vec<String> { m.parameters.iter().map(|p| p.name.clone()).collect() };
    let bodies_of = |m: &Model| -> Vec<String> { m.bodies.iter().map(|b| b.name.clone()).collect() };
    let mut head = Vec::new();
    for (n, o) in &renamed {
        head.push(Block::Line(0, vec![text("parameters: renamed "), code(o.clone()), text(" to "), code(n.clone())]));
    }
    let renamed_new: Vec<String> = renamed.iter().map(|(n, _)| n.clone()).collect();
    let renamed_old: Vec<String> = renamed.iter().map(|(_, o)| o.clone()).collect();
    let pa: Vec<String> = params(old).into_iter().filter(|p| !renamed_old.contains(p)).collect();
    let pb: Vec<String> = params(new).into_iter().filter(|p| !renamed_new.contains(p)).collect();
    change_line(&mut head, "parameters", &pa, &pb);
    change_line(&mut head, "bodies", &bodies_of(old), &bodies_of(new));
    head.extend(value_changes(old, new, &renamed, &sets));
    report.blocks.extend(head);

    let body_blocks = body_section(old, new, &declared, &sizes, da.as_ref().zip(db.as_ref()), &space, &aux_b);
    report.blocks.extend(body_blocks);

    match (&da, &db) {
        (Some(da), Some(db)) => symbolic_entries(&mut report, old, new, da, db, space, &aux_b, &declared, &sizes),
        _ => numeric_entries(&mut report, old, &declared, &sizes),
    }
    torque_impact(&mut report, old, &na, &nb, &sets);

    let title = vec![text(format!("diff {} ({old_label}) -> {} ({new_label})", old.name, new.name))];
    Ok(Outcome { report: render::render(&title, &report.blocks, format), changed: report.changed })
}

/// The numeric side of one model: its structured programs where it has them, else its closed forms.
fn numeric_of<'a>(
    m: &'a Model,
    s: Option<&crate::structured::Structured>,
    d: Option<&Derivation>,
    wrap: fn(ModelError) -> DiffError,
) -> Result<Numeric<'a>, DiffError> {
    match (s, d) {
        (Some(s), Some(d)) => Ok(Numeric::structured(m, s, d.closure.clone())),
        (Some(s), None) => {
            // A loop model past the symbolic closure's limit has its loops closed at run time, as `generate` does.
            let c = match (m.constraints.is_empty(), not_expanded(m).is_some()) {
                (true, _) => Closure::default(),
                (false, true) => crate::closure::checked(m).map_err(wrap)?,
                (false, false) => crate::closure::closure(m).map_err(wrap)?,
            };
            Ok(Numeric::structured(m, s, c))
        }
        (None, Some(d)) => Ok(Numeric::expanded(m, d)),
        (None, None) => {
            // A model without structured programs whose closed forms are not expanded by the generator: derive
            // them here (slow, but the only way to compare it).
            let d = derive(m).map_err(wrap)?;
            Ok(Numeric::expanded(m, &d))
        }
    }
}

struct Report {
    blocks: Vec<Block>,
    changed: bool,
}

/// A relative change as a percentage with three significant digits.
fn percent(r: f64) -> String {
    if r.is_infinite() {
        return "from zero".to_string();
    }
    format!("{} %", significant(100.0 * r, 3))
}

/// `x` with `digits` significant digits, in plain decimal notation between 1e-3 and 1e6.
fn significant(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let magnitude = x.abs().log10().floor() as i32;
    if !(-3..6).contains(&magnitude) {
        return format!("{:.*e}", digits.saturating_sub(1), x);
    }
    let decimals = (digits as i32 - 1 - magnitude).max(0) as usize;
    format!("{x:.decimals$}")
}

/// How a body's own quantities moved, as a list (empty when nothing moved).
fn movement(s: &BodySizes) -> Vec<String> {
    let mut v = Vec::new();
    if s.position > 0.0 {
        v.push(format!("centre of mass by up to {}", significant(s.position, 3)));
    }
    if s.rotation > 0.0 {
        v.push(format!("rotation by up to {}", significant(s.rotation, 3)));
    }
    for (what, r) in [("u_k", s.u), ("C_k", s.c), ("f_k", s.f), ("share C_kᵀ f_k", s.share)] {
        if r > 0.0 {
            v.push(format!("{what} {}", percent(r)));
        }
    }
    v
}

/// The bodies section: declarations first, then the bodies that changed only through them.
fn body_section(
    old: &Model,
    new: &Model,
    declared: &[BodyChange],
    sizes: &Sizes,
    derivations: Option<(&Derivation, &Derivation)>,
    space: &Space,
    aux_b: &[String],
) -> Vec<Block> {
    let mut out = vec![Block::Gap, Block::Heading("bodies whose declaration changed:".to_string())];
    let mut any = false;
    for (k, b) in declared.iter().enumerate() {
        let status = match b.status {
            Status::Added => "added",
            Status::Removed => "removed",
            Status::Both if b.fields.is_empty() => continue,
            Status::Both => "changed",
        };
        any = true;
        out.push(Block::Line(1, vec![text(format!("{} ({status})", b.name))]));
        for f in &b.fields {
            out.push(Block::Line(
                2,
                vec![text(format!("{}: was ", f.what)), code(f.was.clone()), text(", is "), code(f.is.clone())],
            ));
        }
        let moved = movement(&sizes.bodies[k]);
        if !moved.is_empty() {
            out.push(Block::Line(2, vec![text(format!("moves: {}", moved.join(", ")))]));
        }
        if let (Some((da, db)), Status::Both) = (derivations, b.status) {
            out.extend(local_differences(old, new, da, db, &b.name, space, aux_b));
        }
    }
    if !any {
        out.push(Block::Line(1, vec![text("none")]));
    }
    out.push(Block::Heading("bodies whose share C_kᵀ f_k changed only through them:".to_string()));
    let mut through = false;
    for (k, b) in declared.iter().enumerate() {
        if b.status != Status::Both || !b.fields.is_empty() {
            continue;
        }
        let moved = movement(&sizes.bodies[k]);
        if sizes.bodies[k].share > 0.0 {
            through = true;
            out.push(Block::Line(1, vec![text(format!("{}: {}", b.name, moved.join(", ")))]));
        }
    }
    if !through {
        out.push(Block::Line(1, vec![text("none")]));
    }
    out.push(Block::Gap);
    out
}

/// The symbolic differences of one body's u_k, C_k and f_k, where the closed forms exist and they are short.
fn local_differences(
    old: &Model,
    new: &Model,
    da: &Derivation,
    db: &Derivation,
    name: &str,
    space: &Space,
    aux_b: &[String],
) -> Vec<Block> {
    let (Some(i), Some(j)) =
        (old.bodies.iter().position(|b| b.name == name), new.bodies.iter().position(|b| b.name == name))
    else {
        return Vec::new();
    };
    let mut space = space.clone();
    let (ka, kb) = (&da.kinematics[i], &db.kinematics[j]);
    if ka.velocities.len() != kb.velocities.len() {
        return Vec::new();
    }
    let flat = |k: &crate::kinematics::BodyKinematics, f: &[Expr]| -> Vec<Expr> {
        k.velocities.iter().chain(k.coupling.iter().flatten()).chain(f).cloned().collect()
    };
    let a = flat(ka, &da.efforts[i]);
    let b: Vec<Expr> = flat(kb, &db.efforts[j]).iter().map(|e| space.translate(e, new, aux_b)).collect();
    let delta = simplify(b.into_iter().zip(a).map(|(b, a)| b.sub(a)).collect());
    let lambda = ka.velocities.len();
    let n = old.dof();
    let show = |v: &[Expr]| -> String {
        format!("[{}]", v.iter().map(|e| pretty(&collect(e), &|s| space.name(s))).collect::<Vec<_>>().join(", "))
    };
    let mut out = Vec::new();
    let parts = [
        ("u_k", &delta[..lambda]),
        ("C_k", &delta[lambda..lambda + lambda * n]),
        ("f_k", &delta[lambda + lambda * n..]),
    ];
    for (what, d) in parts {
        if d.iter().all(Expr::is_zero) {
            continue;
        }
        let shown = if what == "C_k" {
            format!("[{}]", d.chunks(n.max(1)).map(show).collect::<Vec<_>>().join(", "))
        } else {
            show(d)
        };
        out.push(Block::Line(2, vec![text(format!("{what}: + ")), code(cut(shown, SHORT))]));
    }
    out
}

/// The entries of M, h, g and B by their canonical symbolic differences (closed forms).
#[allow(clippy::too_many_arguments)]
fn symbolic_entries(
    report: &mut Report,
    old: &Model,
    new: &Model,
    da: &Derivation,
    db: &Derivation,
    mut space: Space,
    aux_b: &[String],
    declared: &[BodyChange],
    sizes: &Sizes,
) {
    let ea = &da.equations;
    let eb = &db.equations;
    let a_entries = entries(old, &ea.mass_matrix, &ea.bias, &ea.gravity, &ea.input_matrix);
    let b_entries = entries(new, &eb.mass_matrix, &eb.bias, &eb.gravity, &eb.input_matrix);
    let share = |model: &Model, d: &Derivation, name: &str| -> Option<Vec<Expr>> {
        let k = model.bodies.iter().position(|b| b.name == name)?;
        let s = split(model, &d.equations.contributions[k]);
        Some(entries(model, &s.mass_matrix, &s.bias, &s.gravity, &s.input_matrix).into_iter().map(|(_, e)| e).collect())
    };
    let count = a_entries.len();
    let mut body_deltas: Vec<(String, &'static str, Vec<Expr>)> = Vec::new();
    for b in declared {
        let sa = share(old, da, &b.name);
        let sb = share(new, db, &b.name);
        let status = match b.status {
            Status::Added => "added",
            Status::Removed => "removed",
            Status::Both if b.fields.is_empty() => "moved",
            Status::Both => "changed",
        };
        let sa: Vec<Expr> = sa.unwrap_or_else(|| vec![Expr::zero(); count]);
        let sb: Vec<Expr> = sb
            .map(|v| v.iter().map(|e| space.translate(e, new, aux_b)).collect())
            .unwrap_or_else(|| vec![Expr::zero(); count]);
        let delta = simplify(sb.into_iter().zip(sa).map(|(b, a)| b.sub(a)).collect());
        body_deltas.push((b.name.clone(), status, delta));
    }
    let translated: Vec<Expr> = b_entries.iter().map(|(_, e)| space.translate(e, new, aux_b)).collect();
    let deltas = simplify(translated.into_iter().zip(&a_entries).map(|(b, (_, a))| b.sub(a.clone())).collect());

    let mut blocks = vec![entries_heading(sizes)];
    let mut changed = 0;
    let mut used_aux = Vec::new();
    for (k, ((label, _), d)) in a_entries.iter().zip(&deltas).enumerate() {
        if d.is_zero() {
            continue;
        }
        changed += 1;
        d.visit_syms(&mut |s| {
            if let Sym::Aux(i) = s {
                if !used_aux.contains(&i) {
                    used_aux.push(i);
                }
            }
        });
        let from: Vec<&(String, &str, Vec<Expr>)> = body_deltas.iter().filter(|(_, _, v)| !v[k].is_zero()).collect();
        let from_text = format!(
            "[from {}]",
            from.iter().map(|(b, status, _)| format!("{b} ({status})")).collect::<Vec<_>>().join(", ")
        );
        let name = |s: Sym| space.name(s);
        let shown = sign_prefixed(&pretty(&collect(d), &name));
        let size = percent(sizes.entries[k]);
        if shown.chars().count() <= SHORT {
            blocks.push(Block::Line(0, vec![code(format!("{label}: {shown}")), text(format!(" {from_text}"))]));
            blocks.push(Block::Line(1, vec![text(format!("moves by up to {size}"))]));
        } else {
            blocks.push(Block::Line(
                0,
                vec![
                    code(label.clone()),
                    text(format!(": moves by up to {size}, the sum of {} {from_text}", plural(from.len(), "share"))),
                ],
            ));
            for (b, _, v) in from {
                let part = sign_prefixed(&pretty(&collect(&v[k]), &name));
                blocks.push(Block::Line(1, vec![text(format!("{b}: ")), code(cut(part, SHORT))]));
            }
        }
    }
    if changed == 0 {
        blocks.push(Block::Line(0, vec![text("no change in M, h, g or B")]));
    }
    // Definitions refer to earlier intermediates (G to D1, S to G): list those too.
    let mut k = 0;
    while k < used_aux.len() {
        let i = used_aux[k];
        if let Some(a) = db.closure.aux.iter().find(|a| a.name == space.aux[i]) {
            let def = space.translate(&a.definition, new, aux_b);
            def.visit_syms(&mut |s| {
                if let Sym::Aux(j) = s {
                    if !used_aux.contains(&j) {
                        used_aux.push(j);
                    }
                }
            });
        }
        k += 1;
    }
    used_aux.sort_unstable();
    let old_aux = da.closure.aux.len();
    let mut aux_changed = false;
    // Intermediates both models have, but with other definitions (the loop geometry changed).
    for (i, a) in da.closure.aux.iter().enumerate() {
        if let Some(b) = db.closure.aux.iter().find(|b| b.name == a.name) {
            let new_def = space.translate(&b.definition, new, aux_b);
            let delta = simplify(vec![new_def.clone().sub(a.definition.clone())]).remove(0);
            if !delta.is_zero() {
                aux_changed = true;
                let show = |e: &Expr| pretty(&collect(e), &|s| space.name(s));
                blocks.push(Block::Line(
                    0,
                    vec![
                        code(space.aux[i].clone()),
                        text(" changed: was "),
                        code(show(&a.definition)),
                        text(", is "),
                        code(show(&new_def)),
                    ],
                ));
            }
        }
    }
    for i in used_aux {
        if i >= old_aux {
            if let Some(a) = db.closure.aux.iter().find(|a| a.name == space.aux[i]) {
                let def = space.translate(&a.definition, new, aux_b);
                let shown = pretty(&collect(&def), &|s| space.name(s));
                blocks.push(Block::Line(0, vec![text("where "), code(format!("{} = {shown}", space.aux[i]))]));
            }
        }
    }
    report.changed = changed > 0 || aux_changed;
    report.blocks.extend(blocks);
}

/// Bodies (index, name, status), with three or more consecutive bodies of the same status as one run
/// (`link5 … link12 (8 moved)`), so that a long chain's lists stay short.
fn runs(bodies: &[(usize, &str, &str)]) -> Vec<String> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < bodies.len() {
        let (first, status) = (bodies[k].0, bodies[k].2);
        let end = (k..bodies.len())
            .take_while(|&j| bodies[j].2 == status && bodies[j].0 == first + j - k)
            .last()
            .unwrap_or(k);
        if end >= k + 2 {
            out.push(format!("{} … {} ({} {status})", bodies[k].1, bodies[end].1, end - k + 1));
        } else {
            out.extend((k..=end).map(|j| format!("{} ({status})", bodies[j].1)));
        }
        k = end + 1;
    }
    out
}

fn plural(n: usize, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}

fn entries_heading(sizes: &Sizes) -> Block {
    Block::Heading(format!(
        "entries of M, h, g and B that changed (largest change over {} states × {}, relative to the entry's largest magnitude):",
        sizes.states,
        plural(sizes.sets, "parameter set")
    ))
}

/// The entries of M, h, g and B by their numeric changes (models whose closed forms are not expanded).
fn numeric_entries(report: &mut Report, old: &Model, declared: &[BodyChange], sizes: &Sizes) {
    let labels = labels(old);
    let changed: Vec<usize> = (0..labels.len()).filter(|&e| sizes.entries[e] > 0.0).collect();
    report.blocks.push(entries_heading(sizes));
    if changed.is_empty() {
        report.blocks.push(Block::Line(0, vec![text("no change in M, h, g or B")]));
        return;
    }
    report.changed = true;
    // The largest changes, listed in entry order; the rest summarised.
    let mut by_size = changed.clone();
    by_size.sort_by(|&a, &b| sizes.entries[b].total_cmp(&sizes.entries[a]).then(a.cmp(&b)));
    let mut listed: Vec<usize> = by_size.iter().copied().take(LISTED).collect();
    listed.sort_unstable();
    for &e in &listed {
        let from: Vec<(usize, &str, &str)> = declared
            .iter()
            .enumerate()
            .filter(|(k, _)| sizes.shares[*k][e])
            .map(|(k, b)| {
                let status = match b.status {
                    Status::Added => "added",
                    Status::Removed => "removed",
                    Status::Both if b.fields.is_empty() => "moved",
                    Status::Both => "changed",
                };
                (k, b.name.as_str(), status)
            })
            .collect();
        let from = runs(&from);
        report.blocks.push(Block::Line(
            0,
            vec![
                code(labels[e].clone()),
                text(format!(": moves by up to {} [from {}]", percent(sizes.entries[e]), from.join(", "))),
            ],
        ));
    }
    if changed.len() > listed.len() {
        let rest = &by_size[listed.len()..];
        let largest = rest.first().map_or(0.0, |&e| sizes.entries[e]);
        report.blocks.push(Block::Line(
            0,
            vec![text(format!(
                "… and {} more, each by at most {}",
                if rest.len() == 1 { "1 entry".to_string() } else { format!("{} entries", rest.len()) },
                percent(largest)
            ))],
        ));
    }
    report.blocks.push(Block::Line(
        0,
        vec![text(
            "(the closed forms of this model are not expanded, so the entries are compared numerically; each body's share is in the bodies section)",
        )],
    ));
}

/// Peak and RMS of every input along the reference motion, before and after, per parameter set.
fn torque_impact(report: &mut Report, old: &Model, na: &Numeric, nb: &Numeric, sets: &[(String, Vec<f64>, Vec<f64>)]) {
    let motion = numeric::motion(old);
    let (n, nu) = (old.dof(), old.inputs());
    let how = if nu == n {
        "τ solves B τ = M q̈ + h + g at every sample".to_string()
    } else {
        format!(
            "B is {n} × {nu}, not square, so the table gives the generalised forces M q̈ + h + g per coordinate instead of the inputs"
        )
    };
    report.blocks.push(Block::Gap);
    report.blocks.push(Block::Heading("torque impact:".to_string()));
    report.blocks.push(Block::Line(1, vec![text(format!("along {}", motion.description))]));
    report.blocks.push(Block::Line(1, vec![text(how)]));
    let names: Vec<String> = if nu == n {
        old.torques.iter().map(|t| t.name.clone()).collect()
    } else {
        (0..n).map(|i| old.velocity_coordinate(i).name.clone()).collect()
    };
    let mut rows = Vec::new();
    // For each row: its input and the relative change of its peak, to shorten a long table.
    let mut keys: Vec<(usize, f64)> = Vec::new();
    for (set, pa, pb) in sets {
        let (a, b) = match (numeric::inputs_along(na, pa, &motion), numeric::inputs_along(nb, pb, &motion)) {
            (Ok(a), Ok(b)) => (a, b),
            (Err(e), _) | (_, Err(e)) => {
                report.blocks.push(Block::Line(1, vec![text(format!("{set}: not computed: {e}"))]));
                continue;
            }
        };
        for (i, name) in names.iter().enumerate() {
            let stats = |v: &[Vec<f64>]| {
                let peak = v.iter().map(|x| x[i].abs()).fold(0.0, f64::max);
                let rms = (v.iter().map(|x| x[i] * x[i]).sum::<f64>() / v.len().max(1) as f64).sqrt();
                (peak, rms)
            };
            let ((pa, ra), (pb, rb)) = (stats(&a), stats(&b));
            let change = |x: f64, y: f64| {
                if x == y {
                    "0 %".to_string()
                } else if x == 0.0 {
                    "from zero".to_string()
                } else {
                    let r = (y - x) / x;
                    let s = percent(r.abs());
                    if r < 0.0 {
                        format!("-{s}")
                    } else {
                        format!("+{s}")
                    }
                }
            };
            let moved = if pa == pb { 0.0 } else { (pb - pa).abs() / pa.abs().max(f64::MIN_POSITIVE) };
            keys.push((i, moved));
            rows.push(vec![
                set.clone(),
                name.clone(),
                significant(pa, 4),
                significant(pb, 4),
                change(pa, pb),
                significant(ra, 4),
                significant(rb, 4),
                change(ra, rb),
            ]);
        }
    }
    if rows.is_empty() {
        if sets.is_empty() {
            report.blocks.push(Block::Line(1, vec![text("not computed: the models share no parameter set")]));
        }
        return;
    }
    if rows.len() > TORQUE_ROWS {
        // One row per input: the parameter set in which its peak changes most, so that the report stays short.
        let mut best: Vec<Option<usize>> = vec![None; names.len()];
        for (r, &(i, moved)) in keys.iter().enumerate() {
            if best[i].is_none_or(|b| moved > keys[b].1) {
                best[i] = Some(r);
            }
        }
        let total = rows.len();
        let what = if nu == n { "input" } else { "coordinate" };
        rows = best.into_iter().flatten().map(|r| rows[r].clone()).collect();
        report.blocks.push(Block::Line(
            1,
            vec![text(format!(
                "{} {what}s × {} parameter sets: for each {what}, the set in which its peak changes most ({total} rows in all)",
                names.len(),
                sets.len()
            ))],
        ));
    }
    let header = ["parameter set", "input", "peak before", "peak after", "change", "RMS before", "RMS after", "change"];
    let header: Vec<String> = header.iter().map(|h| h.to_string()).collect();
    let header = if nu == n {
        header
    } else {
        header.into_iter().map(|h| if h == "input" { "coordinate".to_string() } else { h }).collect()
    };
    report.blocks.push(Block::Table { header, rows, left: 2 });
}

/// A torque table longer than this shows one row per input.
const TORQUE_ROWS: usize = 24;

/// Writes `what: added …; removed …` when the two name lists differ.
fn change_line(o: &mut Vec<Block>, what: &str, old: &[String], new: &[String]) {
    let added: Vec<&str> = new.iter().filter(|n| !old.contains(n)).map(String::as_str).collect();
    let removed: Vec<&str> = old.iter().filter(|n| !new.contains(n)).map(String::as_str).collect();
    if !added.is_empty() || !removed.is_empty() {
        o.push(Block::Line(0, vec![text(format!("{what}: added {}; removed {}", list(&added), list(&removed)))]));
    }
}

fn list(v: &[&str]) -> String {
    if v.is_empty() {
        "none".to_string()
    } else {
        v.join(", ")
    }
}

fn sign_prefixed(text: &str) -> String {
    match text.strip_prefix('-') {
        Some(rest) => format!("- {rest}"),
        None => format!("+ {text}"),
    }
}
