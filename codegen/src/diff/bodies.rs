//! What changed in each body's own declaration: mass, inertia, its joint (tree form: parent, joint, axis,
//! `origin` or `joint_position`, `origin_rotation`, `centre_of_mass`) or its pose (world form: position,
//! orientation), and the forces and inputs that act on it. These are the local quantities of the MMM, short in
//! a model of any size; nothing here needs the CAS.

use crate::expr::{Expr, Sym};
use crate::model::{AxisFrame, Body, JointKind, Model, Motion};
use crate::simplify::pretty;

/// The most characters of an expression printed in a body's line.
const WIDTH: usize = 100;

/// Whether a body is in both models.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    Added,
    Removed,
    Both,
}

/// One field of a body's declaration that differs.
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    pub what: String,
    pub was: String,
    pub is: String,
}

/// A body of either model and what changed in its declaration (empty for a body whose declaration is the
/// same up to the renaming of symbols and the rewriting of expressions).
#[derive(Clone, Debug)]
pub struct BodyChange {
    pub name: String,
    pub status: Status,
    pub fields: Vec<Field>,
}

/// Cuts a printed expression to [`WIDTH`] characters.
pub fn cut(text: String, width: usize) -> String {
    let count = text.chars().count();
    if count <= width {
        return text;
    }
    let head: String = text.chars().take(width).collect();
    format!("{head}… ({count} characters)")
}

fn name_of(model: &Model) -> impl Fn(Sym) -> String + '_ {
    move |s| match s {
        Sym::Vel(i) => format!("dot({})", model.velocity_coordinate(i).name),
        Sym::Acc(i) => format!("ddot({})", model.velocity_coordinate(i).name),
        Sym::Aux(i) => format!("aux{}", i + 1),
        other => model.sym_name(other),
    }
}

/// A number whose denominator divides a power of ten as a decimal (`0.027518`, as URDF files write them).
fn decimal(r: &crate::expr::Rational) -> Option<String> {
    let (num, mut den) = (r.numerator_text().parse::<i128>().ok()?, r.denominator_text().parse::<i128>().ok()?);
    let mut digits = 0u32;
    let mut scaled = num.checked_abs()?;
    // Multiply the numerator by what makes the denominator a power of ten, one digit at a time.
    while den != 1 {
        let factor = if den % 10 == 0 {
            den /= 10;
            1
        } else if den % 2 == 0 {
            den /= 2;
            5
        } else if den % 5 == 0 {
            den /= 5;
            2
        } else {
            return None;
        };
        scaled = scaled.checked_mul(factor)?;
        digits += 1;
    }
    let text = scaled.to_string();
    let digits = digits as usize;
    let padded = format!("{text:0>width$}", width = digits + 1);
    let (int, frac) = padded.split_at(padded.len() - digits);
    let sign = if r.is_negative() { "-" } else { "" };
    Some(if digits == 0 { format!("{sign}{int}") } else { format!("{sign}{int}.{frac}") })
}

fn show(model: &Model, e: &Expr) -> String {
    match e {
        Expr::Num(r) => decimal(r).unwrap_or_else(|| pretty(e, &name_of(model))),
        _ => pretty(e, &name_of(model)),
    }
}

fn show_vec(model: &Model, v: &[Expr]) -> String {
    format!("[{}]", v.iter().map(|e| show(model, e)).collect::<Vec<_>>().join(", "))
}

fn show_mat(model: &Model, m: &[[Expr; 3]; 3]) -> String {
    let diagonal = (0..3).all(|i| (0..3).all(|j| i == j || m[i][j].is_zero()));
    if diagonal {
        return format!("diag{}", show_vec(model, &[m[0][0].clone(), m[1][1].clone(), m[2][2].clone()]));
    }
    format!("[{}]", m.iter().map(|r| show_vec(model, r)).collect::<Vec<_>>().join(", "))
}

/// Compares the declarations. `same(old, new)` says whether an old and a new expression are equal once the
/// new one's symbols are matched to the old one's.
pub fn declarations(old: &Model, new: &Model, same: &impl Fn(&Expr, &Expr) -> bool) -> Vec<BodyChange> {
    let mut names: Vec<String> = old.bodies.iter().map(|b| b.name.clone()).collect();
    names.extend(new.bodies.iter().filter(|b| !names.contains(&b.name)).map(|b| b.name.clone()).collect::<Vec<_>>());
    names
        .into_iter()
        .map(|name| {
            let a = old.bodies.iter().position(|b| b.name == name);
            let b = new.bodies.iter().position(|b| b.name == name);
            let (status, fields) = match (a, b) {
                (Some(i), Some(j)) => (Status::Both, fields(old, i, new, j, same)),
                (None, _) => (Status::Added, Vec::new()),
                (_, None) => (Status::Removed, Vec::new()),
            };
            BodyChange { name, status, fields }
        })
        .collect()
}

struct Compare<'a, F> {
    old: &'a Model,
    new: &'a Model,
    same: &'a F,
    out: Vec<Field>,
}

impl<F: Fn(&Expr, &Expr) -> bool> Compare<'_, F> {
    fn text(&mut self, what: &str, was: String, is: String) {
        if was != is {
            self.out.push(Field { what: what.to_string(), was, is });
        }
    }

    fn exprs(&mut self, what: &str, a: &[Expr], b: &[Expr], shown: impl Fn(&Model, &[Expr]) -> String) {
        if a.len() != b.len() || a.iter().zip(b).any(|(x, y)| !(self.same)(x, y)) {
            let (was, is) = (cut(shown(self.old, a), WIDTH), cut(shown(self.new, b), WIDTH));
            self.out.push(Field { what: what.to_string(), was, is });
        }
    }

    fn vector(&mut self, what: &str, a: &[Expr], b: &[Expr]) {
        self.exprs(what, a, b, show_vec);
    }

    fn matrix(&mut self, what: &str, a: &[[Expr; 3]; 3], b: &[[Expr; 3]; 3]) {
        let (fa, fb): (Vec<Expr>, Vec<Expr>) =
            (a.iter().flatten().cloned().collect(), b.iter().flatten().cloned().collect());
        if fa.iter().zip(&fb).any(|(x, y)| !(self.same)(x, y)) {
            let (was, is) = (cut(show_mat(self.old, a), WIDTH), cut(show_mat(self.new, b), WIDTH));
            self.out.push(Field { what: what.to_string(), was, is });
        }
    }
}

fn joint_text(model: &Model, body: &Body) -> String {
    let Some(j) = &body.joint else { return "none".to_string() };
    let coordinate = j.coordinate.map(|c| model.coordinates[c].name.clone()).unwrap_or_default();
    match j.kind {
        JointKind::Revolute => format!("revolute by {coordinate} about {}", show_vec(model, &j.axis)),
        JointKind::Prismatic => format!("prismatic by {coordinate} along {}", show_vec(model, &j.axis)),
        JointKind::Fixed => "fixed".to_string(),
    }
}

fn parent_text(model: &Model, body: &Body) -> String {
    match body.joint.as_ref().and_then(|j| j.parent) {
        Some(p) => model.bodies[p].name.clone(),
        None => "ground".to_string(),
    }
}

fn motion_text(m: Motion) -> String {
    match m {
        Motion::Planar => "planar".to_string(),
        Motion::Spatial => "spatial".to_string(),
    }
}

fn fields(old: &Model, i: usize, new: &Model, j: usize, same: &impl Fn(&Expr, &Expr) -> bool) -> Vec<Field> {
    let (a, b) = (&old.bodies[i], &new.bodies[j]);
    let mut c = Compare { old, new, same, out: Vec::new() };
    c.text("motion", motion_text(a.motion), motion_text(b.motion));
    if a.motion != b.motion {
        return c.out;
    }
    let one = |m: &Model, v: &[Expr]| show(m, &v[0]);
    c.exprs("mass", std::slice::from_ref(&a.mass), std::slice::from_ref(&b.mass), one);
    match a.motion {
        Motion::Planar => c.exprs("inertia", &a.inertia[2][2..], &b.inertia[2][2..], one),
        Motion::Spatial => c.matrix("inertia", &a.inertia, &b.inertia),
    }
    match (&a.joint, &b.joint) {
        (Some(ja), Some(jb)) => {
            c.text("parent", parent_text(old, a), parent_text(new, b));
            c.text("joint", joint_text(old, a), joint_text(new, b));
            c.matrix("origin_rotation", &ja.origin_rotation, &jb.origin_rotation);
            match (&ja.joint_position, &jb.joint_position) {
                (Some(pa), Some(pb)) => c.vector("joint_position", pa, pb),
                (None, None) => c.vector("origin", &ja.origin, &jb.origin),
                _ => {
                    let text = |j: &crate::model::Joint, m: &Model| match &j.joint_position {
                        Some(p) => format!("joint_position = {}", show_vec(m, p)),
                        None => format!("origin = {}", show_vec(m, &j.origin)),
                    };
                    c.text("joint placement", text(ja, old), text(jb, new));
                }
            }
            c.vector("centre_of_mass", &ja.centre_of_mass, &jb.centre_of_mass);
        }
        (None, None) => {
            c.vector("position", &a.position, &b.position);
            match a.motion {
                Motion::Planar => {
                    let angle = |x: &Body| vec![x.angle.clone().unwrap_or_else(Expr::zero)];
                    c.exprs("angle", &angle(a), &angle(b), |m, v| show(m, &v[0]));
                }
                Motion::Spatial => c.matrix("orientation", &a.rotation, &b.rotation),
            }
        }
        _ => {
            let form = |x: &Body| if x.joint.is_some() { "tree form" } else { "world form" }.to_string();
            c.text("declared in", form(a), form(b));
            c.vector("position", &a.position, &b.position);
        }
    }
    // Constant forces and inputs acting on the body, by name.
    let forces =
        |m: &Model, k: usize| -> Vec<usize> { (0..m.forces.len()).filter(|&f| m.forces[f].body == k).collect() };
    let (fa, fb) = (forces(old, i), forces(new, j));
    for &f in &fa {
        let name = &old.forces[f].name;
        match fb.iter().find(|&&g| new.forces[g].name == *name) {
            Some(&g) => {
                c.vector(&format!("force {name}"), &old.forces[f].force, &new.forces[g].force);
                c.vector(&format!("force {name} point"), &old.forces[f].point, &new.forces[g].point);
            }
            None => c.text(&format!("force {name}"), "declared".to_string(), "removed".to_string()),
        }
    }
    for &g in &fb {
        if !fa.iter().any(|&f| old.forces[f].name == new.forces[g].name) {
            c.text(&format!("force {}", new.forces[g].name), "none".to_string(), show_vec(new, &new.forces[g].force));
        }
    }
    let torques = |m: &Model, k: usize| -> Vec<usize> {
        (0..m.torques.len()).filter(|&t| m.torques[t].body == k || m.torques[t].reaction == Some(k)).collect()
    };
    let (ta, tb) = (torques(old, i), torques(new, j));
    let describe = |m: &Model, t: usize| {
        let x = &m.torques[t];
        let frame = match x.frame {
            AxisFrame::Body => "body",
            AxisFrame::World => "world",
        };
        let reaction = x.reaction.map(|r| m.bodies[r].name.clone()).unwrap_or_else(|| "ground".to_string());
        format!("on {} about {} ({frame} frame), reaction on {reaction}", m.bodies[x.body].name, show_vec(m, &x.axis))
    };
    for &t in &ta {
        let name = &old.torques[t].name;
        match tb.iter().find(|&&u| new.torques[u].name == *name) {
            Some(&u) => c.text(&format!("input {name}"), describe(old, t), describe(new, u)),
            None => c.text(&format!("input {name}"), describe(old, t), "not on this body".to_string()),
        }
    }
    for &u in &tb {
        if !ta.iter().any(|&t| old.torques[t].name == new.torques[u].name) {
            c.text(&format!("input {}", new.torques[u].name), "not on this body".to_string(), describe(new, u));
        }
    }
    c.out
}
