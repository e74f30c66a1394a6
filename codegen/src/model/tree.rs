//! The tree form of a body (`parent`, `joint`, `coordinate`, `axis`, `origin`, `origin_rpy`, ...): its joint, and
//! the orientation and position of its joint frame that follow from it; the rotation of inertia tensors into the
//! body frame; the physical checks of inertia tensors; and inputs given at a joint (`[[torques]] joint = ..`).
//!
//! The kinematics are those of docs/model-format.md: with R_p, o_p the parent's joint-frame rotation and origin,
//! a revolute joint has R = R_p R_origin Rot(axis, q) and o = o_p + R_p origin, a prismatic one R = R_p R_origin
//! and o = o_p + R_p origin + R axis q, a fixed one R = R_p R_origin and o = o_p + R_p origin; the centre of mass
//! is o + R centre_of_mass. The old short form `joint = "Rz(q2)"` with `joint_position` keeps its own formula,
//! so that models written in it give the same expressions as before.

// `Rational` is about to become an arbitrary-precision type without `Copy`, so its values are cloned explicitly.

use std::ops::Range;

use toml::Spanned;

use super::{
    Allow, AxisFrame, Body, Ctx, Joint, JointForce, JointKind, Motion, ParameterSet, RawBody, RawTorque, SValue, Torque,
};
use crate::diagnostics::{nearest, ModelError};
use crate::expr::{Expr, Rational, Sym};
use crate::syntax::{self, Value};

type Mat = [[Expr; 3]; 3];

/// A tree-form body's joint and the pose of its frame.
pub(super) struct Pose {
    pub joint: Joint,
    pub rotation: Mat,
    pub position: Vec<Expr>,
}

fn identity() -> Mat {
    std::array::from_fn(|i| std::array::from_fn(|j| if i == j { Expr::one() } else { Expr::zero() }))
}

fn is_identity(m: &Mat) -> bool {
    (0..3).all(|i| (0..3).all(|j| if i == j { m[i][j].is_one() } else { m[i][j].is_zero() }))
}

fn arr(v: &[Expr]) -> [Expr; 3] {
    std::array::from_fn(|i| v[i].clone())
}

fn add(a: &[Expr], b: &[Expr]) -> Vec<Expr> {
    a.iter().zip(b).map(|(x, y)| x.clone().add(y.clone())).collect()
}

fn transpose(m: &Mat) -> Mat {
    std::array::from_fn(|i| std::array::from_fn(|j| m[j][i].clone()))
}

/// The tree-form keys of a body, with their names, for the checks that they appear only where they belong.
fn tree_keys(b: &RawBody) -> [(&'static str, Option<Range<usize>>); 8] {
    [
        ("joint", b.joint.as_ref().map(|v| v.span())),
        ("joint_position", b.joint_position.as_ref().map(|v| v.span())),
        ("centre_of_mass", b.centre_of_mass.as_ref().map(|v| v.span())),
        ("coordinate", b.coordinate.as_ref().map(|v| v.span())),
        ("axis", b.axis.as_ref().map(|v| v.span())),
        ("origin", b.origin.as_ref().map(|v| v.span())),
        ("origin_rpy", b.origin_rpy.as_ref().map(|v| v.span())),
        ("origin_rotation", b.origin_rotation.as_ref().map(|v| v.span())),
    ]
}

/// Whether the body uses any tree-form key.
pub(super) fn declares_tree(b: &RawBody) -> bool {
    b.parent.is_some() || tree_keys(b).iter().any(|k| k.1.is_some())
}

/// The tree form of a body: its joint, and the orientation and position that follow from it. `None` when the
/// body is not declared in tree form, or when the form is wrong (the errors are recorded).
pub(super) fn tree_joint(
    cx: &mut Ctx,
    b: &RawBody,
    name: &str,
    motion: Motion,
    bodies: &[Body],
    sets: &[ParameterSet],
) -> Option<Pose> {
    let Some(parent) = &b.parent else {
        if let Some((key, Some(span))) = tree_keys(b).into_iter().find(|k| k.1.is_some()) {
            cx.error(
                ModelError::new(format!("body `{name}` has a joint field but no `parent`: `{key}`"), Some(span))
                    .hint("add parent = \"ground\" or the name of an earlier body, or remove the joint fields"),
            );
        }
        return None;
    };
    let mut ok = world_keys_absent(cx, b, name);
    if motion != Motion::Spatial {
        cx.error(
            ModelError::new(format!("planar body `{name}` cannot be declared in tree form"), Some(parent.span()))
                .hint("declare it with `angle` and `position`, or make it a spatial body"),
        );
        ok = false;
    }
    let parent_index = parent_of(cx, parent, name, bodies)?;
    let Some(joint) = &b.joint else {
        cx.error(
            ModelError::new(format!("body `{name}` has a `parent` but no `joint`"), Some(parent.span()))
                .hint("add joint = \"revolute\" with a `coordinate` and an `axis`, or the short form \"Rz(q1)\""),
        );
        return None;
    };
    let (kind, coordinate, axis) = joint_kind(cx, b, joint, name)?;
    let depth = usize::from(coordinate.is_some()) + moving_joints_above(bodies, parent_index);
    if depth > DEPTH_LIMIT {
        cx.error(
            ModelError::new(
                format!("body `{name}` hangs {depth} moving joints below the ground, more than the {DEPTH_LIMIT} this generator handles"),
                Some(parent.span()),
            )
            .hint(format!("the pose of every body in frame 0 is composed symbolically when the model is read, and its size doubles with about every joint of a chain (24 joints took 12 s and 2.4 GB to read); a tree whose paths from the ground have at most {DEPTH_LIMIT} moving joints each is generated")),
        );
        return None;
    }
    if let Some(c) = coordinate {
        if let Some(other) = bodies.iter().find(|x| x.joint.as_ref().is_some_and(|j| j.coordinate == Some(c))) {
            let span = b.coordinate.as_ref().map(|c| c.span()).unwrap_or(joint.span());
            cx.error(
                ModelError::new(
                    format!(
                        "coordinate `{}` of body `{name}` already drives the joint of body `{}`",
                        cx.coordinates[c].name, other.name
                    ),
                    Some(span),
                )
                .hint("every joint needs a coordinate of its own; declare another one under [[coordinates]]"),
            );
            return None;
        }
    }
    let what = |field: &str| format!("the {field} of body `{name}`");
    let zero3 = || vec![Expr::zero(), Expr::zero(), Expr::zero()];
    if let (Some(o), Some(_)) = (&b.origin, &b.joint_position) {
        cx.error(
            ModelError::new(format!("body `{name}` has both `origin` and `joint_position`"), Some(o.span())).hint(
                "keep one: `origin` is measured from the parent's joint (URDF), `joint_position` from its centre of mass",
            ),
        );
        return None;
    }
    let origin = match &b.origin {
        Some(v) => Some(cx.vector(v, 3, Allow::Constant, &what("origin"))?),
        None => None,
    };
    let position = match &b.joint_position {
        Some(v) => Some(cx.vector(v, 3, Allow::Constant, &what("joint position"))?),
        None => None,
    };
    let com = match &b.centre_of_mass {
        Some(v) => cx.vector(v, 3, Allow::Constant, &what("centre of mass"))?,
        None => zero3(),
    };
    let origin_rotation = origin_rotation(cx, b, name, sets)?;
    if !ok {
        return None;
    }
    // The parent's joint frame: its rotation, its origin in frame 0 and its centre of mass in that frame.
    let (parent_rotation, parent_origin, parent_com) = match parent_index {
        None => (None, zero3(), zero3()),
        Some(i) => {
            let p = &bodies[i];
            match &p.joint {
                Some(j) => (Some(&p.rotation), j.frame_origin.clone(), j.centre_of_mass.to_vec()),
                None => (Some(&p.rotation), p.position.clone(), zero3()),
            }
        }
    };
    let from_parent = |v: &[Expr]| match parent_rotation {
        Some(r) => syntax::mat_vec(r, v),
        None => v.to_vec(),
    };
    // The joint's origin from the parent's joint origin, and in frame 0.
    let (local_origin, frame_origin) = match (&origin, &position) {
        (_, Some(jp)) => {
            let world = match parent_index {
                None => jp.clone(),
                Some(i) => add(&bodies[i].position, &from_parent(jp)),
            };
            (add(&parent_com, jp), world)
        }
        (Some(o), None) => (o.clone(), add(&parent_origin, &from_parent(o))),
        (None, None) => (zero3(), parent_origin.clone()),
    };
    let fixed_part = match (parent_rotation, is_identity(&origin_rotation)) {
        (None, _) => origin_rotation.clone(),
        (Some(r), true) => r.clone(),
        (Some(r), false) => syntax::mat_mul(r, &origin_rotation),
    };
    let (rotation, frame_origin) = match (kind, coordinate) {
        (JointKind::Revolute, Some(c)) => {
            let turn = rodrigues(&axis, &Expr::sym(Sym::Coord(c)));
            let chain = if is_identity(&origin_rotation) { turn } else { syntax::mat_mul(&origin_rotation, &turn) };
            let rotation = match parent_rotation {
                None => chain,
                Some(r) => syntax::mat_mul(r, &chain),
            };
            (rotation, frame_origin)
        }
        (JointKind::Prismatic, Some(c)) => {
            let q = Expr::sym(Sym::Coord(c));
            let slide: Vec<Expr> = axis.iter().map(|a| a.clone().mul(q.clone())).collect();
            let moved = add(&frame_origin, &syntax::mat_vec(&fixed_part, &slide));
            (fixed_part, moved)
        }
        _ => (fixed_part, frame_origin),
    };
    let to_com = syntax::mat_vec(&rotation, &com);
    let centre: Vec<Expr> = frame_origin.iter().cloned().zip(to_com).map(|(a, b)| a.add(b)).collect();
    Some(Pose {
        joint: Joint {
            parent: parent_index,
            kind,
            coordinate,
            axis,
            origin_rotation,
            origin: arr(&local_origin),
            centre_of_mass: arr(&com),
            frame_origin,
            joint_position: position.as_deref().map(arr),
        },
        rotation,
        position: centre,
    })
}

/// The most moving (revolute or prismatic) joints on a body's path from the ground. Each body's pose in frame 0
/// is composed symbolically as the model is read, and the expressions of a serial chain grow about twofold with
/// every joint: 20 joints took 2.0 s and 0.4 GB to read, 24 joints 12 s and 2.4 GB, and about 27 would fill this
/// machine's 24 GB. Past the limit the model gets a located error instead.
pub const DEPTH_LIMIT: usize = 24;

/// The moving joints from the ground down to the body `parent` (none for the ground), counted through the
/// tree-form ancestors (a body declared in world form ends the count).
fn moving_joints_above(bodies: &[Body], parent: Option<usize>) -> usize {
    let mut count = 0;
    let mut at = parent;
    while let Some(i) = at {
        let Some(j) = bodies.get(i).and_then(|b| b.joint.as_ref()) else { break };
        count += usize::from(j.coordinate.is_some());
        at = j.parent;
    }
    count
}

/// Records an error for every world-form key of a tree-form body; whether there was none.
fn world_keys_absent(cx: &mut Ctx, b: &RawBody, name: &str) -> bool {
    let mut ok = true;
    for (field, v) in [
        ("orientation", &b.orientation),
        ("position", &b.position),
        ("velocity", &b.velocity),
        ("angular_velocity", &b.angular_velocity),
    ] {
        if let Some(v) = v {
            cx.error(
                ModelError::new(
                    format!("body `{name}` has a `parent`, so its {field} follows from its joint"),
                    Some(v.span()),
                )
                .hint(format!("remove `{field}`: the tree form gives it from `joint`, `origin` and `centre_of_mass`")),
            );
            ok = false;
        }
    }
    ok
}

/// The parent's index (`None` for the ground), or `None` after an error.
fn parent_of(cx: &mut Ctx, parent: &Spanned<String>, name: &str, bodies: &[Body]) -> Option<Option<usize>> {
    match parent.get_ref().as_str() {
        "ground" => Some(None),
        // A parent left out after an error has its message; its descendants are left out with it (the caller
        // records them as left out too), silently.
        p if cx.rejected.iter().any(|r| r == p) => None,
        p => match bodies.iter().position(|x| x.name == p) {
            Some(i) if bodies[i].motion == Motion::Spatial => Some(Some(i)),
            Some(_) => {
                cx.error(
                    ModelError::new(format!("the parent `{p}` of body `{name}` is planar"), Some(parent.span()))
                        .hint("a tree-form body hangs from the ground or from a spatial body"),
                );
                None
            }
            None => {
                let names: Vec<String> = bodies.iter().map(|x| x.name.clone()).chain(["ground".to_string()]).collect();
                let mut e = ModelError::new(
                    format!("the parent `{p}` of body `{name}` is not a body declared before it"),
                    Some(parent.span()),
                );
                e = match nearest(p, names.iter().map(String::as_str)) {
                    Some(n) => {
                        e.hint(format!("did you mean `{n}`? A parent must come earlier in the file, or be \"ground\""))
                    }
                    None => e.hint("a parent must be declared earlier in the file, or be \"ground\""),
                };
                cx.error(e);
                None
            }
        },
    }
}

/// The joint's kind, coordinate and unit axis (zero for a fixed joint), from `joint`, `coordinate` and `axis`.
fn joint_kind(cx: &mut Ctx, b: &RawBody, joint: &SValue, name: &str) -> Option<(JointKind, Option<usize>, [Expr; 3])> {
    let text = joint.get_ref().as_str().unwrap_or_default();
    let kind = match text {
        "revolute" => JointKind::Revolute,
        "prismatic" => JointKind::Prismatic,
        "fixed" => JointKind::Fixed,
        _ => return short_form(cx, b, joint, name),
    };
    let zero = || [Expr::zero(), Expr::zero(), Expr::zero()];
    if kind == JointKind::Fixed {
        if let Some((key, Some(span))) =
            [("coordinate", b.coordinate.as_ref().map(|c| c.span())), ("axis", b.axis.as_ref().map(|a| a.span()))]
                .into_iter()
                .find(|k| k.1.is_some())
        {
            cx.error(
                ModelError::new(format!("the fixed joint of body `{name}` has `{key}`"), Some(span)).hint(
                    "a fixed joint does not move: remove `coordinate` and `axis`, or make it revolute or prismatic",
                ),
            );
            return None;
        }
        return Some((kind, None, zero()));
    }
    let (Some(c), Some(a)) = (&b.coordinate, &b.axis) else {
        let missing = if b.coordinate.is_none() { "coordinate" } else { "axis" };
        cx.error(
            ModelError::new(format!("the {text} joint of body `{name}` has no `{missing}`"), Some(joint.span()))
                .hint("a revolute or prismatic joint needs coordinate = \"q1\" and axis = [\"0\", \"0\", \"1\"]"),
        );
        return None;
    };
    let coordinate = joint_coordinate(cx, c, name)?;
    let axis = unit_axis(cx, a, name)?;
    Some((kind, Some(coordinate), axis))
}

/// The old short form `Rx(q2)`, `Ry(q2)` or `Rz(q2)`: a revolute joint about a coordinate axis.
fn short_form(cx: &mut Ctx, b: &RawBody, joint: &SValue, name: &str) -> Option<(JointKind, Option<usize>, [Expr; 3])> {
    let text = joint.get_ref().as_str().unwrap_or_default();
    let parsed = syntax::parse(text);
    let looks_elementary =
        matches!(&parsed, Ok(syntax::Ast::Call(f, _, _)) if ["Rx", "Ry", "Rz"].contains(&f.as_str()));
    if !looks_elementary {
        cx.error(
            ModelError::new(format!("the joint kind `{text}` of body `{name}` is unknown"), Some(joint.span())).hint(
                "joint is \"revolute\", \"prismatic\" or \"fixed\" (with `coordinate` and `axis`), or the short form \"Rz(q1)\"",
            ),
        );
        return None;
    }
    let elementary = match parsed {
        Ok(syntax::Ast::Call(f, _, args)) if args.len() == 1 => {
            let axis = ["Rx", "Ry", "Rz"].iter().position(|x| *x == f);
            match (&args[0], axis) {
                (syntax::Ast::Name(n, _), Some(axis)) => {
                    cx.coordinates.iter().position(|c| &c.name == n && c.independent).map(|c| (axis, c))
                }
                _ => None,
            }
        }
        _ => None,
    };
    let Some((axis, coordinate)) = elementary else {
        cx.error(ModelError::new(format!("the joint of body `{name}` is not one elementary rotation by an independent coordinate"), Some(joint.span()))
            .hint("write joint = \"Rx(q2)\", \"Ry(q2)\" or \"Rz(q2)\" with a coordinate that is neither `equals` nor `dependent`"));
        return None;
    };
    if let Some(span) = b.coordinate.as_ref().map(|c| c.span()).or(b.axis.as_ref().map(|a| a.span())) {
        cx.error(
            ModelError::new(
                format!("the short joint form `{text}` of body `{name}` already names its coordinate and axis"),
                Some(span),
            )
            .hint("remove `coordinate` and `axis`, or write joint = \"revolute\" with them"),
        );
        return None;
    }
    let unit = std::array::from_fn(|i| if i == axis { Expr::one() } else { Expr::zero() });
    Some((JointKind::Revolute, Some(coordinate), unit))
}

/// The index of the independent coordinate a joint names.
fn joint_coordinate(cx: &mut Ctx, c: &Spanned<String>, name: &str) -> Option<usize> {
    let n = c.get_ref();
    match cx.coordinates.iter().position(|x| &x.name == n) {
        Some(i) if cx.coordinates[i].independent => Some(i),
        found => {
            let names: Vec<&str> = cx.coordinates.iter().filter(|x| x.independent).map(|x| x.name.as_str()).collect();
            let hint = match (found, nearest(n, names.iter().copied())) {
                (Some(_), _) => "a joint moves by an independent coordinate: not `dependent = true`".to_string(),
                (None, Some(m)) => format!("did you mean `{m}`?"),
                (None, None) => "declare it under [[coordinates]]".to_string(),
            };
            cx.error(
                ModelError::new(
                    format!("the coordinate `{n}` of body `{name}`'s joint is not an independent coordinate"),
                    Some(c.span()),
                )
                .hint(hint),
            );
            None
        }
    }
}

/// A joint axis: three numbers, not all zero, divided by their length. The division is exact when the squared
/// length is the square of a rational (as for [0, 0.6, 0.8] or [0, 0, -2]); otherwise the length is rounded to
/// the nearest f64 and that decimal is taken as exact, so the axis is a unit vector to about 1e-16.
fn unit_axis(cx: &mut Ctx, v: &SValue, name: &str) -> Option<[Expr; 3]> {
    let what = format!("the joint axis of body `{name}`");
    let a = cx.vector(v, 3, Allow::Constant, &what)?;
    let numbers: Option<Vec<Rational>> =
        a.iter().map(|e| if let Expr::Num(r) = e { Some(r.clone()) } else { None }).collect();
    let Some(numbers) = numbers else {
        cx.error(
            ModelError::new(format!("{what} must be three numbers"), Some(v.span()))
                .hint("write the axis with numbers, e.g. [\"0\", \"0\", \"1\"]; parameters cannot be normalised"),
        );
        return None;
    };
    let squared = numbers.iter().fold(Rational::ZERO, |acc, x| acc.add(&x.mul(x)));
    if squared.is_zero() {
        cx.error(
            ModelError::new(format!("{what} is zero"), Some(v.span()))
                .hint("give the direction of the joint, e.g. [\"0\", \"0\", \"1\"]"),
        );
        return None;
    }
    let length = squared.sqrt_exact().unwrap_or_else(|| {
        let f = squared.to_f64().sqrt();
        Rational::parse_decimal(&format!("{f:e}")).unwrap_or(Rational::ONE)
    });
    let inverse = length.recip();
    Some(std::array::from_fn(|i| Expr::Num(numbers[i].mul(&inverse))))
}

/// Rot(a, q) = cos q 1 + sin q [a]× + (1 − cos q) a aᵀ for a unit axis a; for a coordinate axis exactly the
/// elementary rotation `Rx`, `Ry` or `Rz`.
fn rodrigues(axis: &[Expr; 3], q: &Expr) -> Mat {
    if let Some(k) = (0..3).find(|&k| axis[k].is_one() && (0..3).all(|i| i == k || axis[i].is_zero())) {
        return syntax::rotation(k, q);
    }
    let (s, c) = (q.clone().sin(), q.clone().cos());
    let versine = Expr::one().sub(c.clone());
    // [a]× as a matrix: the entry (i, j) is −ε_ijk a_k.
    let skew = |i: usize, j: usize| -> Expr {
        match (i, j) {
            (0, 1) => axis[2].clone().neg(),
            (1, 0) => axis[2].clone(),
            (0, 2) => axis[1].clone(),
            (2, 0) => axis[1].clone().neg(),
            (1, 2) => axis[0].clone().neg(),
            (2, 1) => axis[0].clone(),
            _ => Expr::zero(),
        }
    };
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let outer = axis[i].clone().mul(axis[j].clone()).mul(versine.clone());
            let turn = skew(i, j).mul(s.clone());
            let diagonal = if i == j { c.clone() } else { Expr::zero() };
            Expr::sum([diagonal, turn, outer])
        })
    })
}

/// The rotation of the joint frame at q = 0 in the parent's, from `origin_rpy` or `origin_rotation`.
fn origin_rotation(cx: &mut Ctx, b: &RawBody, name: &str, sets: &[ParameterSet]) -> Option<Mat> {
    rotation_keys(cx, b.origin_rpy.as_ref(), b.origin_rotation.as_ref(), ("origin_rpy", "origin_rotation"), name, sets)
}

/// A rotation given either as roll-pitch-yaw angles or as a rotation expression (not both), identity by default.
fn rotation_keys(
    cx: &mut Ctx,
    rpy: Option<&SValue>,
    matrix: Option<&SValue>,
    keys: (&str, &str),
    name: &str,
    sets: &[ParameterSet],
) -> Option<Mat> {
    match (rpy, matrix) {
        (Some(_), Some(m)) => {
            cx.error(
                ModelError::new(format!("body `{name}` has both `{}` and `{}`", keys.0, keys.1), Some(m.span())).hint(
                    format!("keep one: `{}` as three angles or `{}` as a product of Rx, Ry and Rz", keys.0, keys.1),
                ),
            );
            None
        }
        (Some(v), None) => roll_pitch_yaw(cx, v, &format!("`{}` of body `{name}`", keys.0)),
        (None, Some(v)) => {
            let what = format!("`{}` of body `{name}`", keys.1);
            let m = cx.matrix(v, Allow::Constant, &what)?;
            if let Some(set) = not_a_rotation(&m, sets) {
                cx.error(
                    ModelError::new(
                        format!("{what} is not a rotation (RᵀR ≠ 1) at the parameter set `{set}`"),
                        Some(v.span()),
                    )
                    .hint("write it as a product of Rx, Ry and Rz, or give an orthonormal matrix with determinant 1"),
                );
                return None;
            }
            Some(m)
        }
        (None, None) => Some(identity()),
    }
}

/// Rz(yaw) Ry(pitch) Rx(roll) from three constant angle strings (URDF `rpy`), exact at multiples of π/2.
pub(super) fn roll_pitch_yaw(cx: &mut Ctx, v: &SValue, what: &str) -> Option<Mat> {
    let items = match v.get_ref() {
        toml::Value::Array(items) if items.len() == 3 && items.iter().all(|i| i.is_str()) => items,
        _ => {
            cx.error(
                ModelError::new(format!("{what} must be an array of three angle strings"), Some(v.span()))
                    .hint("write [\"roll\", \"pitch\", \"yaw\"] in radians, e.g. [\"pi/2\", \"0\", \"0.3\"]"),
            );
            return None;
        }
    };
    let spans = cx.string_spans(v.span());
    if spans.len() != 3 {
        return None;
    }
    let mut factors = Vec::new();
    for ((item, span), f) in items.iter().zip(spans).zip(["Rx", "Ry", "Rz"]) {
        // The angle is read as the argument of its elementary rotation, so that multiples of π/2 are exact; the
        // span is shifted so that errors still point into the angle's own string.
        let text = format!("{f}({})", item.as_str().unwrap_or_default());
        let shifted = span.start.saturating_sub(3)..span.end;
        match cx.expression(&text, shifted, Allow::Constant, what)? {
            Value::Matrix(m) => factors.push(m),
            _ => return None,
        }
    }
    Some(syntax::mat_mul(&syntax::mat_mul(&factors[2], &factors[1]), &factors[0]))
}

/// The parameter values of every set, or one empty set when the model has none (numbers only then).
fn set_values(sets: &[ParameterSet]) -> Vec<(String, Vec<f64>)> {
    if sets.is_empty() {
        return vec![("(no parameter set)".to_string(), Vec::new())];
    }
    sets.iter().map(|s| (s.name.clone(), s.values.clone())).collect()
}

fn numeric(m: &Mat, values: &[f64]) -> [[f64; 3]; 3] {
    let at = |s: Sym| match s {
        Sym::Param(i) => values.get(i).copied().unwrap_or(f64::NAN),
        _ => f64::NAN,
    };
    m.clone().map(|row| row.map(|e| e.eval(&at)))
}

/// The first parameter set at which `m` is not a rotation (RᵀR ≠ 1 or det R ≠ 1, to 1e-9).
fn not_a_rotation(m: &Mat, sets: &[ParameterSet]) -> Option<String> {
    set_values(sets).into_iter().find_map(|(name, values)| {
        let r = numeric(m, &values);
        if r.iter().flatten().any(|x| !x.is_finite()) {
            return None;
        }
        let orthonormal = (0..3).all(|i| {
            (0..3).all(|j| {
                let d: f64 = (0..3).map(|k| r[k][i] * r[k][j]).sum();
                (d - if i == j { 1.0 } else { 0.0 }).abs() <= 1e-9
            })
        });
        let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
            + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
        (!orthonormal || (det - 1.0).abs() > 1e-9).then_some(name)
    })
}

/// The inertia tensor in the body frame, R_I I R_Iᵀ with R_I from `inertia_rpy` or `inertia_rotation`, checked
/// at every parameter set against the physics of a rigid body.
pub(super) fn body_inertia(
    cx: &mut Ctx,
    b: &RawBody,
    name: &str,
    motion: Motion,
    inertia: Mat,
    sets: &[ParameterSet],
) -> Option<Mat> {
    if motion == Motion::Planar {
        if let Some(v) = b.inertia_rpy.as_ref().or(b.inertia_rotation.as_ref()) {
            cx.error(
                ModelError::new(format!("planar body `{name}` cannot rotate its inertia"), Some(v.span()))
                    .hint("a planar body has one moment of inertia, about k0: remove `inertia_rpy`/`inertia_rotation`"),
            );
            return None;
        }
    }
    let r = rotation_keys(
        cx,
        b.inertia_rpy.as_ref(),
        b.inertia_rotation.as_ref(),
        ("inertia_rpy", "inertia_rotation"),
        name,
        sets,
    )?;
    let inertia = if is_identity(&r) {
        inertia
    } else {
        let turned = syntax::mat_mul(&syntax::mat_mul(&r, &inertia), &transpose(&r));
        // The product is symmetric in value; keep it symmetric in form by mirroring the upper triangle.
        std::array::from_fn(|i| std::array::from_fn(|j| turned[i.min(j)][i.max(j)].clone()))
    };
    if let Some(v) = &b.inertia {
        check_inertia(cx, name, motion, &inertia, v.span(), sets);
    }
    Some(inertia)
}

/// The eigenvalues of a symmetric 3 × 3 matrix by cyclic Jacobi rotations, in ascending order.
fn eigenvalues(mut a: [[f64; 3]; 3]) -> [f64; 3] {
    for _ in 0..64 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        if off <= 1e-300 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let (c, s) = (1.0 / (t * t + 1.0).sqrt(), t / (t * t + 1.0).sqrt());
            let mut b = a;
            for k in 0..3 {
                b[k][p] = c * a[k][p] - s * a[k][q];
                b[k][q] = s * a[k][p] + c * a[k][q];
            }
            let mut d = b;
            for k in 0..3 {
                d[p][k] = c * b[p][k] - s * b[q][k];
                d[q][k] = s * b[p][k] + c * b[q][k];
            }
            a = d;
        }
    }
    let mut e = [a[0][0], a[1][1], a[2][2]];
    e.sort_by(f64::total_cmp);
    e
}

/// Checks the body-frame inertia at every parameter set: positive semi-definite with principal moments that
/// satisfy the triangle inequalities (spatial), or a non-negative moment (planar), to 1e-9 of the largest.
fn check_inertia(cx: &mut Ctx, name: &str, motion: Motion, inertia: &Mat, span: Range<usize>, sets: &[ParameterSet]) {
    for (set, values) in set_values(sets) {
        let i = numeric(inertia, &values);
        if i.iter().flatten().any(|x| !x.is_finite()) {
            continue;
        }
        let [a, b, c] = match motion {
            Motion::Planar => [i[2][2], i[2][2], i[2][2]],
            Motion::Spatial => eigenvalues(i),
        };
        let tol = 1e-9 * a.abs().max(b.abs()).max(c.abs());
        let moments = format!("principal moments {a:.6e}, {b:.6e}, {c:.6e}");
        let failure = if a < -tol {
            Some(match motion {
                Motion::Planar => format!("is negative ({a:.6e})"),
                Motion::Spatial => format!("is not positive semi-definite ({moments})"),
            })
        } else if motion == Motion::Spatial && a + b < c - tol {
            Some(format!("violates the triangle inequality I1 + I2 ≥ I3 of its {moments}"))
        } else {
            None
        };
        if let Some(failure) = failure {
            cx.error(
                ModelError::new(
                    format!("the inertia tensor of body `{name}` at the parameter set `{set}` {failure}"),
                    Some(span),
                )
                .hint("a rigid body's inertia about its centre of mass has principal moments I1, I2, I3 ≥ 0 with I1 + I2 ≥ I3; check the values and the signs of the products"),
            );
            return;
        }
    }
}

/// An input given at a joint (`[[torques]] joint = "<body>"`): the torque `tau * axis` of a revolute joint or
/// the force `tau * axis` at the origin of a prismatic one, with the reaction on the parent.
pub(super) fn joint_input(cx: &mut Ctx, t: &RawTorque, joint: &Spanned<String>, bodies: &[Body]) -> Option<Torque> {
    let name = t.name.get_ref();
    let extra = [
        ("on", t.on.as_ref().map(|x| x.span())),
        ("axis", t.axis.as_ref().map(|x| x.span())),
        ("frame", t.frame.as_ref().map(|x| x.span())),
        ("reaction", t.reaction.as_ref().map(|x| x.span())),
    ];
    if let Some((key, Some(span))) = extra.into_iter().find(|k| k.1.is_some()) {
        cx.error(
            ModelError::new(format!("input `{name}` at a joint cannot also have `{key}`"), Some(span))
                .hint("`joint` gives the body, the axis and the reaction; remove `on`, `axis`, `frame` and `reaction`"),
        );
        return None;
    }
    let Some(k) = bodies.iter().position(|b| &b.name == joint.get_ref()) else {
        if cx.errors.is_empty() {
            let hint = nearest(joint.get_ref(), bodies.iter().map(|b| b.name.as_str()))
                .map(|b| format!("did you mean `{b}`?"))
                .unwrap_or_else(|| "name a body declared in tree form".to_string());
            cx.error(
                ModelError::new(
                    format!("input `{name}` names `{}`, which is not a declared body", joint.get_ref()),
                    Some(joint.span()),
                )
                .hint(hint),
            );
        }
        return None;
    };
    let body = &bodies[k];
    let j = match &body.joint {
        Some(j) if j.kind != JointKind::Fixed => j,
        other => {
            let why = if other.is_some() { "its joint is fixed" } else { "it is not declared in tree form" };
            cx.error(
                ModelError::new(
                    format!("input `{name}` acts at the joint of body `{}`, but {why}", body.name),
                    Some(joint.span()),
                )
                .hint("give the input at a revolute or prismatic joint, or use `on` and `axis`"),
            );
            return None;
        }
    };
    let force = (j.kind == JointKind::Prismatic).then(|| {
        // The joint origin from the body's centre of mass (body frame), and from the parent's (parent's frame).
        let point = j.centre_of_mass.clone().map(Expr::neg);
        let reaction_axis = arr(&syntax::mat_vec(&j.origin_rotation, &j.axis));
        let q = Expr::sym(Sym::Coord(j.coordinate.unwrap_or_default()));
        let parent_com = match j.parent.and_then(|p| bodies[p].joint.as_ref()) {
            Some(pj) => pj.centre_of_mass.to_vec(),
            None => vec![Expr::zero(); 3],
        };
        let slide: Vec<Expr> = reaction_axis.iter().map(|a| a.clone().mul(q.clone())).collect();
        let from_com: Vec<Expr> = j.origin.iter().zip(&parent_com).map(|(o, c)| o.clone().sub(c.clone())).collect();
        JointForce { point, reaction_point: arr(&add(&from_com, &slide)), reaction_axis }
    });
    Some(Torque {
        name: name.clone(),
        body: k,
        axis: j.axis.clone(),
        frame: AxisFrame::Body,
        reaction: j.parent,
        force,
        at_joint: true,
    })
}

impl Joint {
    /// The rotation from the joint frame to the parent's joint frame: R_origin Rot(axis, q) for a revolute joint,
    /// R_origin otherwise (the identity factor left out).
    pub fn turn(&self) -> Mat {
        match (self.kind, self.coordinate) {
            (JointKind::Revolute, Some(c)) => {
                let turn = rodrigues(&self.axis, &Expr::sym(Sym::Coord(c)));
                if is_identity(&self.origin_rotation) {
                    turn
                } else {
                    syntax::mat_mul(&self.origin_rotation, &turn)
                }
            }
            _ => self.origin_rotation.clone(),
        }
    }

    /// A prismatic joint's travel in the parent's joint frame, R_origin axis q; `None` for other joints.
    pub fn travel(&self) -> Option<[Expr; 3]> {
        match (self.kind, self.coordinate) {
            (JointKind::Prismatic, Some(c)) => {
                let q = Expr::sym(Sym::Coord(c));
                let slide: Vec<Expr> = self.axis.iter().map(|a| a.clone().mul(q.clone())).collect();
                Some(arr(&syntax::mat_vec(&self.origin_rotation, &slide)))
            }
            _ => None,
        }
    }
}
