//! The parsed and validated model: coordinates, parameters, parameter sets, bodies and applied efforts.
//!
//! [`parse_model`] is the only place that reads model text. Everything after it takes `&Model` and relies on
//! its invariants: every expression names declared symbols only; dependent coordinates are substituted away;
//! masses, inertias, gravity, forces and axes are constant (parameters and numbers only); positions depend on
//! coordinates and parameters only; parameter sets give a finite value to every parameter.

use std::collections::BTreeMap;
use std::ops::Range;

use serde::Deserialize;
use toml::Spanned;

use crate::diagnostics::{nearest, ModelError, ModelErrors};
use crate::expr::{Expr, Sym};
use crate::syntax::{self, Resolved, Value};

mod tree;

/// A generalised coordinate of `q`: independent (its rate is one of the velocities `qd`) or dependent,
/// fixed by the model's loop-closure constraints.
#[derive(Clone, Debug, PartialEq)]
pub struct Coordinate {
    pub name: String,
    pub meaning: String,
    pub independent: bool,
    /// Where the coordinate is declared, for errors found by later stages.
    pub span: Range<usize>,
}

/// Position-level loop-closure equations Φ(q) = lhs − rhs = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Constraint {
    pub name: String,
    pub residual: Vec<Expr>,
    pub span: Range<usize>,
}

/// A declared assembled pose: a value for every coordinate the constraints use.
#[derive(Clone, Debug, PartialEq)]
pub struct Assembly {
    /// One value per coordinate of `q` (None where the pose does not give one).
    pub values: Vec<Option<f64>>,
    pub span: Range<usize>,
}

/// A coordinate given by an explicit relation in the independent ones, e.g. `q3 = q1`.
#[derive(Clone, Debug, PartialEq)]
pub struct DependentCoordinate {
    pub name: String,
    pub meaning: String,
    pub definition: Expr,
    /// The relation as the model file writes it.
    pub text: String,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub unit: String,
    pub meaning: String,
}

/// Named values for every parameter, in parameter order.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterSet {
    pub name: String,
    pub description: String,
    pub values: Vec<f64>,
}

/// Planar bodies have λ = 3 redundant velocities (v_Gx, v_Gy in frame 0, ω_z); spatial bodies λ = 6.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    Planar,
    Spatial,
}

impl Motion {
    /// The number of redundant velocities λ_k of a body with this motion.
    pub fn lambda(self) -> usize {
        match self {
            Motion::Planar => 3,
            Motion::Spatial => 6,
        }
    }

    /// The number of components of a position or linear velocity.
    pub fn dim(self) -> usize {
        match self {
            Motion::Planar => 2,
            Motion::Spatial => 3,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    pub name: String,
    pub motion: Motion,
    /// The mass; zero for a body that carries only applied efforts.
    pub mass: Expr,
    /// The inertia tensor about the centre of mass in the body frame (planar: only `[2][2]` is used).
    pub inertia: [[Expr; 3]; 3],
    /// The rotation from the body frame to frame 0.
    pub rotation: [[Expr; 3]; 3],
    /// The planar angle, for planar bodies.
    pub angle: Option<Expr>,
    /// The centre of mass in frame 0 (2 components for planar bodies, 3 for spatial ones).
    pub position: Vec<Expr>,
    /// Redundant velocities the model states directly (linear, then angular), to be checked against the
    /// derivatives of the position and orientation.
    pub stated_velocity: Option<Vec<Expr>>,
    pub stated_angular_velocity: Option<Vec<Expr>>,
    /// The revolute joint to its parent, when the body is declared in tree form.
    pub joint: Option<Joint>,
    /// Where the body is declared, for errors found by later stages.
    pub span: Range<usize>,
}

/// The kind of a tree-form joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// A rotation by the coordinate about the axis.
    Revolute,
    /// A translation by the coordinate along the axis.
    Prismatic,
    /// No motion: the body moves rigidly with its parent.
    Fixed,
}

/// The joint of a body declared in tree form (`parent`, `joint`, `coordinate`, `axis`, `origin`, `origin_rpy`,
/// `centre_of_mass`, or the short form with `joint_position`). The body frame is its joint frame: the parent's
/// joint frame turned by `origin_rotation`, then by the joint's own motion.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The parent body, or `None` for the ground (frame 0).
    pub parent: Option<usize>,
    pub kind: JointKind,
    /// The index of the joint's coordinate in `Model::coordinates`, an independent one; `None` for a fixed joint.
    pub coordinate: Option<usize>,
    /// The unit axis in the joint frame (the same in the parent's joint frame turned by `origin_rotation`); zero
    /// for a fixed joint.
    pub axis: [Expr; 3],
    /// The joint frame's orientation at q = 0 in the parent's joint frame (constant; the identity by default).
    pub origin_rotation: [[Expr; 3]; 3],
    /// The joint's origin in the parent's joint frame, from the parent's joint origin (from the origin of frame 0
    /// for the ground; from its centre of mass for a parent not in tree form). Constant; a prismatic joint's
    /// travel is not included.
    pub origin: [Expr; 3],
    /// The body's centre of mass in its joint frame, from the joint origin.
    pub centre_of_mass: [Expr; 3],
    /// The joint origin in frame 0, travel included (in coordinates and parameters).
    pub frame_origin: Vec<Expr>,
    /// For a joint declared with `joint_position`, that vector (from the parent's centre of mass), so that the
    /// recursive form can build `origin` as the parent's centre of mass plus it, node for node as before.
    pub joint_position: Option<[Expr; 3]>,
}

/// Where a prismatic joint's input force acts: at the joint origin, on the body and (reversed) on its parent.
#[derive(Clone, Debug, PartialEq)]
pub struct JointForce {
    /// The joint origin in the body frame, from the body's centre of mass.
    pub point: [Expr; 3],
    /// The same point in the parent's body frame, from the parent's centre of mass.
    pub reaction_point: [Expr; 3],
    /// The force's direction in the parent's body frame.
    pub reaction_axis: [Expr; 3],
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AxisFrame {
    Body,
    World,
}

/// An input: an actuator torque `tau * axis` on a body, with its reaction on another body or on the ground; or,
/// at a prismatic joint, the force `tau * axis` (body frame) at the joint origin with its reaction on the parent.
#[derive(Clone, Debug, PartialEq)]
pub struct Torque {
    pub name: String,
    pub body: usize,
    pub axis: [Expr; 3],
    pub frame: AxisFrame,
    pub reaction: Option<usize>,
    /// For a prismatic joint's input, where its force acts; `None` for a torque.
    pub force: Option<JointForce>,
    /// Whether the input was declared at the body's joint (`joint = "<body>"`).
    pub at_joint: bool,
}

/// A constant force (frame 0 components) at a point of a body given in the body frame from its centre of mass.
#[derive(Clone, Debug, PartialEq)]
pub struct Force {
    pub name: String,
    pub body: usize,
    pub force: Vec<Expr>,
    pub point: Vec<Expr>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub name: String,
    pub description: String,
    /// The model file's name as given to [`parse_model`], for headers and messages.
    pub file: String,
    pub coordinates: Vec<Coordinate>,
    pub dependent: Vec<DependentCoordinate>,
    pub parameters: Vec<Parameter>,
    pub parameter_sets: Vec<ParameterSet>,
    pub gravity: [Expr; 3],
    pub bodies: Vec<Body>,
    pub torques: Vec<Torque>,
    pub forces: Vec<Force>,
    pub constraints: Vec<Constraint>,
    pub assembly: Option<Assembly>,
}

impl Model {
    /// The number of degrees of freedom (independent velocities).
    pub fn dof(&self) -> usize {
        self.coordinates.iter().filter(|c| c.independent).count()
    }

    /// The number of coordinates in `q`.
    pub fn nq(&self) -> usize {
        self.coordinates.len()
    }

    /// The coordinate index of every independent velocity, in order.
    pub fn independent(&self) -> Vec<usize> {
        (0..self.coordinates.len()).filter(|&i| self.coordinates[i].independent).collect()
    }

    /// Coordinate `i`'s value in the `[assembly]` pose, or 0 where the model gives none.
    pub fn assembly_value(&self, i: usize) -> f64 {
        self.assembly.as_ref().and_then(|a| a.values[i]).unwrap_or(0.0)
    }

    /// The coordinate indices of the dependent coordinates, in order.
    pub fn dependent_coordinates(&self) -> Vec<usize> {
        (0..self.coordinates.len()).filter(|&i| !self.coordinates[i].independent).collect()
    }

    /// The coordinate whose rate is independent velocity `k`.
    pub fn velocity_coordinate(&self, k: usize) -> &Coordinate {
        &self.coordinates[self.independent()[k]]
    }

    /// The number of inputs (actuator torques).
    pub fn inputs(&self) -> usize {
        self.torques.len()
    }

    /// The user's name of a symbol. The closure's intermediates are named by the closure (`Closure::sym_name`
    /// gives `D1`, `G[q3,q1]` and `S[q3,q1,q1]`); without it, this gives them a placeholder, `aux<k>`.
    pub fn sym_name(&self, s: Sym) -> String {
        match s {
            Sym::Param(i) => self.parameters[i].name.clone(),
            Sym::Coord(i) => self.coordinates[i].name.clone(),
            Sym::Vel(i) => format!("qd_{}", self.velocity_coordinate(i).name),
            Sym::Acc(i) => format!("qdd_{}", self.velocity_coordinate(i).name),
            Sym::Input(i) => self.torques[i].name.clone(),
            Sym::Aux(i) => format!("aux{}", i + 1),
        }
    }
}

// ---------------------------------------------------------------------------------------------------------
// The file's raw shape, as serde reads it. Expression fields are kept as spanned TOML values so that every
// component can be located.

type SValue = Spanned<toml::Value>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    model: RawHeader,
    #[serde(default)]
    coordinates: Vec<Spanned<RawCoordinate>>,
    #[serde(default)]
    parameters: Vec<Spanned<RawParameter>>,
    #[serde(default)]
    parameter_sets: Vec<Spanned<RawSet>>,
    gravity: Option<Spanned<RawGravity>>,
    #[serde(default)]
    bodies: Vec<Spanned<RawBody>>,
    #[serde(default)]
    torques: Vec<Spanned<RawTorque>>,
    #[serde(default)]
    forces: Vec<Spanned<RawForce>>,
    #[serde(default)]
    constraints: Vec<Spanned<RawConstraint>>,
    assembly: Option<Spanned<BTreeMap<String, Spanned<f64>>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConstraint {
    name: Spanned<String>,
    lhs: SValue,
    rhs: SValue,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHeader {
    name: Spanned<String>,
    #[serde(default)]
    description: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCoordinate {
    name: Spanned<String>,
    #[serde(default)]
    meaning: String,
    equals: Option<Spanned<String>>,
    #[serde(default)]
    dependent: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParameter {
    name: Spanned<String>,
    unit: String,
    #[serde(default)]
    meaning: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSet {
    name: Spanned<String>,
    #[serde(default)]
    description: String,
    values: Spanned<BTreeMap<String, Spanned<f64>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGravity {
    vector: SValue,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBody {
    name: Spanned<String>,
    motion: Spanned<String>,
    mass: Option<SValue>,
    inertia: Option<SValue>,
    angle: Option<SValue>,
    orientation: Option<SValue>,
    position: Option<SValue>,
    velocity: Option<SValue>,
    angular_velocity: Option<SValue>,
    parent: Option<Spanned<String>>,
    joint: Option<SValue>,
    joint_position: Option<SValue>,
    centre_of_mass: Option<SValue>,
    coordinate: Option<Spanned<String>>,
    axis: Option<SValue>,
    origin: Option<SValue>,
    origin_rpy: Option<SValue>,
    origin_rotation: Option<SValue>,
    inertia_rpy: Option<SValue>,
    inertia_rotation: Option<SValue>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTorque {
    name: Spanned<String>,
    joint: Option<Spanned<String>>,
    on: Option<Spanned<String>>,
    axis: Option<SValue>,
    frame: Option<Spanned<String>>,
    reaction: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawForce {
    name: Spanned<String>,
    on: Spanned<String>,
    force: SValue,
    point: Option<SValue>,
}

// ---------------------------------------------------------------------------------------------------------

/// Which symbols an expression may use.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Allow {
    /// Numbers and parameters: masses, inertias, gravity, forces, axes.
    Constant,
    /// Also coordinates: positions, angles, orientations, dependent-coordinate relations.
    Configuration,
    /// Also rates `dot(q)`: stated velocities.
    Velocity,
}

struct Ctx<'a> {
    source: &'a str,
    errors: Vec<ModelError>,
    coordinates: Vec<Coordinate>,
    dependent: Vec<(String, Option<Expr>)>,
    parameters: Vec<Parameter>,
    /// Tree-form bodies left out after an error, which the bodies hanging from them need not repeat.
    rejected: Vec<String>,
}

fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic()) && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The names of the expression language's functions and constants, which no declared name may take.
pub(crate) const RESERVED: [&str; 8] = ["sin", "cos", "Rx", "Ry", "Rz", "dot", "pi", "e"];

impl Ctx<'_> {
    fn error(&mut self, e: ModelError) {
        self.errors.push(e);
    }

    fn names(&self) -> Vec<String> {
        let mut v: Vec<String> = self.coordinates.iter().map(|c| c.name.clone()).collect();
        v.extend(self.dependent.iter().map(|d| d.0.clone()));
        v.extend(self.parameters.iter().map(|p| p.name.clone()));
        v
    }

    /// The spans of the string literals inside the TOML text `span`, in order.
    fn string_spans(&self, span: Range<usize>) -> Vec<Range<usize>> {
        let text = &self.source[span.clone()];
        let bytes = text.as_bytes();
        let mut out = Vec::new();
        let mut i = 0;
        while i < bytes.len() {
            let q = bytes[i];
            if q == b'"' || q == b'\'' {
                let start = i;
                i += 1;
                while i < bytes.len() && bytes[i] != q {
                    if q == b'"' && bytes[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
                out.push(span.start + start..span.start + (i + 1).min(bytes.len()));
            } else if q == b'#' {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
            }
            i += 1;
        }
        out
    }

    /// Parses one expression string found at `span` (the quoted literal) of the file.
    fn expression(&mut self, text: &str, span: Range<usize>, allow: Allow, what: &str) -> Option<Value> {
        let offset = span.start + 1;
        let located = |s: syntax::Span| offset + s.start..offset + s.end.max(s.start + 1);
        let ast = match syntax::parse(text) {
            Ok(a) => a,
            Err(e) => {
                let hint = e.hint.unwrap_or_else(|| {
                    "check the brackets and operators here; docs/model-format.md describes the expression language"
                        .to_string()
                });
                self.error(ModelError::new(format!("in {what}: {}", e.message), Some(located(e.span))).hint(hint));
                return None;
            }
        };
        let names = self.names();
        let resolve = |name: &str| -> Resolved {
            if let Some(i) = self.parameters.iter().position(|p| p.name == name) {
                return Resolved::Symbol(Expr::sym(Sym::Param(i)));
            }
            if allow != Allow::Constant {
                if let Some(i) = self.coordinates.iter().position(|c| c.name == name) {
                    return Resolved::Symbol(Expr::sym(Sym::Coord(i)));
                }
                if let Some((_, Some(def))) = self.dependent.iter().find(|d| d.0 == name) {
                    return Resolved::Symbol(def.clone());
                }
            }
            let is_coordinate =
                self.coordinates.iter().any(|c| c.name == name) || self.dependent.iter().any(|d| d.0 == name);
            let hint = if is_coordinate {
                Some(format!("{what} must be constant: use parameters and numbers only, not the coordinate `{name}`"))
            } else if self.dependent.iter().any(|d| d.0 == name) {
                Some(format!("`{name}` is defined later or in a cycle; define it from independent coordinates"))
            } else {
                nearest(name, names.iter().map(String::as_str)).map(|n| format!("did you mean `{n}`?")).or_else(|| {
                    Some(format!("declare it under [[parameters]] or [[coordinates]]; declared: {}", names.join(", ")))
                })
            };
            Resolved::Unknown(hint)
        };
        let rate = |e: &Expr| -> Option<Expr> {
            match (allow, e) {
                (Allow::Velocity, Expr::Sym(Sym::Coord(i))) if self.coordinates[*i].independent => {
                    Some(Expr::sym(Sym::Vel(self.coordinates[..*i].iter().filter(|c| c.independent).count())))
                }
                _ => None,
            }
        };
        match syntax::eval(&ast, &resolve, &rate) {
            Ok(v) => Some(v),
            Err(e) => {
                let hint = e.hint.clone().or_else(|| {
                    (allow != Allow::Velocity && e.message.contains("dot("))
                        .then(|| format!("{what} cannot use rates; `dot(..)` belongs in stated velocities"))
                });
                self.error(
                    ModelError::new(format!("in {what}: {}", e.message), Some(located(e.span))).maybe_hint(hint),
                );
                None
            }
        }
    }

    /// A field that must be one scalar expression string.
    fn scalar(&mut self, v: &SValue, allow: Allow, what: &str) -> Option<Expr> {
        let span = v.span();
        match v.get_ref() {
            toml::Value::String(s) => match self.expression(s, span.clone(), allow, what)? {
                Value::Scalar(e) => Some(e),
                other => {
                    self.error(ModelError::new(format!("{what} must be a scalar, found {}", other.kind()), Some(span)));
                    None
                }
            },
            toml::Value::Integer(_) | toml::Value::Float(_) => {
                let text = self.source[span.clone()].to_string();
                match self.expression(&text, span.start.saturating_sub(1)..span.end, allow, what)? {
                    Value::Scalar(e) => Some(e),
                    _ => None,
                }
            }
            _ => {
                self.error(
                    ModelError::new(format!("{what} must be an expression string"), Some(span))
                        .hint("write it in quotes, e.g. \"m1\" or \"0.5*l1\""),
                );
                None
            }
        }
    }

    /// A field that is a vector: one expression string giving a vector, or an array of scalar strings.
    /// A `len` of 0 accepts any length.
    fn vector(&mut self, v: &SValue, len: usize, allow: Allow, what: &str) -> Option<Vec<Expr>> {
        let span = v.span();
        let out = match v.get_ref() {
            toml::Value::String(s) => match self.expression(s, span.clone(), allow, what)? {
                Value::Vector(v) => v,
                other => {
                    self.error(ModelError::new(format!("{what} must be a vector, found {}", other.kind()), Some(span)));
                    return None;
                }
            },
            toml::Value::Array(items) => {
                let spans = self.string_spans(span.clone());
                if spans.len() != items.len() || !items.iter().all(|i| i.is_str()) {
                    self.error(
                        ModelError::new(format!("{what} must be an array of expression strings"), Some(span))
                            .hint("write each component in quotes, e.g. [\"0\", \"-g\", \"0\"]"),
                    );
                    return None;
                }
                let mut out = Vec::new();
                for (item, s) in items.iter().zip(spans) {
                    let text = item.as_str().unwrap_or_default();
                    match self.expression(text, s.clone(), allow, what)? {
                        Value::Scalar(e) => out.push(e),
                        other => {
                            self.error(ModelError::new(
                                format!("each component of {what} must be a scalar, found {}", other.kind()),
                                Some(s),
                            ));
                            return None;
                        }
                    }
                }
                out
            }
            _ => {
                self.error(ModelError::new(format!("{what} must be a vector"), Some(span)));
                return None;
            }
        };
        if len != 0 && out.len() != len {
            self.error(
                ModelError::new(format!("{what} has {} components; it needs {len}", out.len()), Some(span)).hint(
                    if len == 2 { "a planar body lives in the x-y plane: give [x, y]" } else { "give [x, y, z]" },
                ),
            );
            return None;
        }
        Some(out)
    }

    /// A 3 × 3 matrix: an array of three arrays of three scalar strings, or an expression string.
    fn matrix(&mut self, v: &SValue, allow: Allow, what: &str) -> Option<[[Expr; 3]; 3]> {
        let span = v.span();
        match v.get_ref() {
            toml::Value::String(s) => match self.expression(s, span.clone(), allow, what)? {
                Value::Matrix(m) => Some(m),
                other => {
                    self.error(ModelError::new(
                        format!("{what} must be a 3 × 3 matrix, found {}", other.kind()),
                        Some(span),
                    ));
                    None
                }
            },
            toml::Value::Array(rows) => {
                let ok = rows.len() == 3
                    && rows.iter().all(|r| r.as_array().is_some_and(|r| r.len() == 3 && r.iter().all(|x| x.is_str())));
                if !ok {
                    self.error(
                        ModelError::new(format!("{what} must be 3 rows of 3 expression strings"), Some(span))
                            .hint("e.g. [[\"ixx\", \"0\", \"0\"], [\"0\", \"iyy\", \"0\"], [\"0\", \"0\", \"izz\"]]"),
                    );
                    return None;
                }
                let spans = self.string_spans(span);
                let mut cells = Vec::new();
                for (k, s) in spans.into_iter().enumerate().take(9) {
                    let text = rows[k / 3].as_array().and_then(|r| r[k % 3].as_str()).unwrap_or_default().to_string();
                    cells.push(match self.expression(&text, s.clone(), allow, what)? {
                        Value::Scalar(e) => e,
                        other => {
                            self.error(ModelError::new(
                                format!("each entry of {what} must be a scalar, found {}", other.kind()),
                                Some(s),
                            ));
                            return None;
                        }
                    });
                }
                if cells.len() != 9 {
                    return None;
                }
                Some(std::array::from_fn(|i| std::array::from_fn(|j| cells[3 * i + j].clone())))
            }
            _ => {
                self.error(ModelError::new(format!("{what} must be a 3 × 3 matrix"), Some(span)));
                None
            }
        }
    }

    fn check_name(&mut self, name: &Spanned<String>, what: &str, seen: &mut Vec<String>) {
        let n = name.get_ref();
        if !is_identifier(n) {
            self.error(
                ModelError::new(format!("`{n}` is not a valid {what} name"), Some(name.span()))
                    .hint("use letters, digits and `_`, starting with a letter, e.g. `q1` or `m_leg`"),
            );
        } else if RESERVED.contains(&n.as_str()) {
            self.error(
                ModelError::new(format!("`{n}` is reserved and cannot name a {what}"), Some(name.span()))
                    .hint("pick another name; sin, cos, Rx, Ry, Rz, dot, pi and e are reserved"),
            );
        } else if seen.contains(n) {
            self.error(
                ModelError::new(format!("`{n}` is declared twice"), Some(name.span()))
                    .hint("coordinates, parameters, bodies and inputs each need a distinct name"),
            );
        }
        seen.push(n.clone());
    }
}

fn toml_error(file: &str, source: &str, e: toml::de::Error) -> ModelErrors {
    let message = e.message().trim_end().to_string();
    let hint = if message.contains("unknown field") {
        Some("see docs/model-format.md for the keys each table takes".to_string())
    } else if message.contains("missing field") {
        Some("add the key; see docs/model-format.md".to_string())
    } else {
        None
    };
    ModelErrors {
        file: file.to_string(),
        source: source.to_string(),
        errors: vec![ModelError::new(message, e.span()).maybe_hint(hint)],
    }
}

/// Parses and validates a model file. `file` is the name used in messages (e.g. `models/leg.toml`).
pub fn parse_model(file: &str, source: &str) -> Result<Model, ModelErrors> {
    let raw: RawFile = toml::from_str(source).map_err(|e| toml_error(file, source, e))?;
    let mut cx = Ctx {
        source,
        errors: Vec::new(),
        coordinates: Vec::new(),
        dependent: Vec::new(),
        parameters: Vec::new(),
        rejected: Vec::new(),
    };
    let mut seen = Vec::new();

    let name = raw.model.name.get_ref().clone();
    if !is_identifier(&name) || name.chars().any(|c| c.is_ascii_uppercase()) {
        cx.error(
            ModelError::new(
                format!("model name `{name}` is not a lower-case Rust identifier"),
                Some(raw.model.name.span()),
            )
            .hint("the name becomes a Rust module: use lower case, digits and `_`, e.g. `exo_hip`"),
        );
    }
    let file_stem = file.rsplit('/').next().unwrap_or(file).trim_end_matches(".toml");
    if file_stem != name {
        cx.error(
            ModelError::new(
                format!("model `{name}` is in a file named `{file_stem}.toml`"),
                Some(raw.model.name.span()),
            )
            .hint(format!("rename the file to `{name}.toml` or the model to `{file_stem}`")),
        );
    }

    for p in &raw.parameters {
        cx.check_name(&p.get_ref().name, "parameter", &mut seen);
        let p = p.get_ref();
        cx.parameters.push(Parameter {
            name: p.name.get_ref().clone(),
            unit: p.unit.clone(),
            meaning: p.meaning.clone(),
        });
    }
    // Independent coordinates first, so that dependent relations can name any of them.
    for c in &raw.coordinates {
        cx.check_name(&c.get_ref().name, "coordinate", &mut seen);
        let c = c.get_ref();
        if c.equals.is_some() && c.dependent {
            cx.error(
                ModelError::new(format!("coordinate `{}` has both `equals` and `dependent = true`", c.name.get_ref()), Some(c.name.span()))
                    .hint("use `equals` for an explicit relation, or `dependent = true` for a coordinate fixed by [[constraints]]"),
            );
        }
        if c.equals.is_none() {
            cx.coordinates.push(Coordinate {
                name: c.name.get_ref().clone(),
                meaning: c.meaning.clone(),
                independent: !c.dependent,
                span: c.name.span(),
            });
        } else {
            cx.dependent.push((c.name.get_ref().clone(), None));
        }
    }
    if !cx.coordinates.iter().any(|c| c.independent) && cx.errors.is_empty() {
        cx.error(
            ModelError::new("the model declares no independent coordinate", None)
                .hint("add [[coordinates]] tables with a `name` (and no `equals`) for each degree of freedom"),
        );
    }
    // Dependent relations are resolved in passes, so that one may use another; what is left is a cycle.
    let mut dependent = Vec::new();
    let mut pending: Vec<&RawCoordinate> =
        raw.coordinates.iter().map(|c| c.get_ref()).filter(|c| c.equals.is_some()).collect();
    while !pending.is_empty() {
        let before = pending.len();
        let mut rest = Vec::new();
        for c in pending {
            let Some(eq) = c.equals.as_ref() else { continue };
            let mut probe = Ctx {
                source,
                errors: Vec::new(),
                coordinates: cx.coordinates.clone(),
                dependent: cx.dependent.clone(),
                parameters: cx.parameters.clone(),
                rejected: Vec::new(),
            };
            match probe.expression(eq.get_ref(), eq.span(), Allow::Configuration, "a coordinate relation") {
                Some(Value::Scalar(def)) => {
                    if let Some(d) = cx.dependent.iter_mut().find(|d| d.0 == *c.name.get_ref()) {
                        d.1 = Some(def.clone());
                    }
                    dependent.push(DependentCoordinate {
                        name: c.name.get_ref().clone(),
                        meaning: c.meaning.clone(),
                        definition: def,
                        text: eq.get_ref().clone(),
                    });
                }
                _ => rest.push(c),
            }
        }
        if rest.len() == before {
            for c in rest {
                let Some(eq) = c.equals.as_ref() else { continue };
                let cyclic = syntax::parse(eq.get_ref()).is_ok()
                    && cx.dependent.iter().any(|d| d.1.is_none() && eq.get_ref().contains(d.0.as_str()));
                if cyclic {
                    cx.error(
                        ModelError::new(
                            format!("coordinate `{}` is defined in terms of itself or in a cycle", c.name.get_ref()),
                            Some(eq.span()),
                        )
                        .hint("write each dependent coordinate in terms of independent coordinates"),
                    );
                } else {
                    cx.expression(eq.get_ref(), eq.span(), Allow::Configuration, "a coordinate relation");
                }
            }
            break;
        }
        pending = rest;
    }
    dependent.sort_by_key(|d| raw.coordinates.iter().position(|c| c.get_ref().name.get_ref() == &d.name));

    let mut parameter_sets = Vec::new();
    let mut set_names = Vec::new();
    for s in &raw.parameter_sets {
        let s = s.get_ref();
        cx.check_name(&s.name, "parameter set", &mut set_names);
        let mut values = vec![f64::NAN; cx.parameters.len()];
        let map_span = s.values.span();
        for (key, v) in s.values.get_ref() {
            let value = *v.get_ref();
            match cx.parameters.iter().position(|p| &p.name == key) {
                Some(i) => {
                    if !value.is_finite() {
                        cx.error(
                            ModelError::new(
                                format!("parameter `{key}` in set `{}` is not finite", s.name.get_ref()),
                                Some(v.span()),
                            )
                            .hint("give a finite number"),
                        );
                    } else if value < 0.0 && is_nonnegative_kind(&cx.parameters[i]) {
                        cx.error(
                            ModelError::new(
                                format!(
                                    "parameter `{key}` in set `{}` is negative, but it is a {}",
                                    s.name.get_ref(),
                                    cx.parameters[i].unit
                                ),
                                Some(v.span()),
                            )
                            .hint("masses must be zero or positive"),
                        );
                    }
                    values[i] = value;
                }
                None => {
                    let span = find_key(source, map_span.clone(), key).unwrap_or(map_span.clone());
                    let hint = nearest(key, cx.parameters.iter().map(|p| p.name.as_str()))
                        .map(|n| format!("did you mean `{n}`?"))
                        .unwrap_or_else(|| "declare it under [[parameters]] first".to_string());
                    cx.error(
                        ModelError::new(
                            format!(
                                "parameter set `{}` names `{key}`, which is not a declared parameter",
                                s.name.get_ref()
                            ),
                            Some(span),
                        )
                        .hint(hint),
                    );
                }
            }
        }
        let missing: Vec<&str> =
            cx.parameters.iter().zip(&values).filter(|(_, v)| v.is_nan()).map(|(p, _)| p.name.as_str()).collect();
        if !missing.is_empty() && !s.values.get_ref().values().any(|v| !v.get_ref().is_finite()) {
            cx.error(
                ModelError::new(
                    format!("parameter set `{}` gives no value to {}", s.name.get_ref(), missing.join(", ")),
                    Some(map_span),
                )
                .hint("every parameter set gives a value to every parameter"),
            );
        }
        parameter_sets.push(ParameterSet {
            name: s.name.get_ref().clone(),
            description: s.description.clone(),
            values,
        });
    }

    let gravity = match &raw.gravity {
        Some(g) => cx.vector(&g.get_ref().vector, 3, Allow::Constant, "the gravity vector"),
        None => Some(vec![Expr::zero(), Expr::zero(), Expr::zero()]),
    };

    let mut bodies = Vec::new();
    let body_names: Vec<String> = raw.bodies.iter().map(|b| b.get_ref().name.get_ref().clone()).collect();
    for b in &raw.bodies {
        let span = b.span();
        let b = b.get_ref();
        cx.check_name(&b.name, "body", &mut seen);
        let name = b.name.get_ref().clone();
        let motion = match b.motion.get_ref().as_str() {
            "planar" => Motion::Planar,
            "spatial" => Motion::Spatial,
            other => {
                cx.error(
                    ModelError::new(format!("body `{name}` has motion `{other}`"), Some(b.motion.span()))
                        .hint("motion is \"planar\" (λ = 3) or \"spatial\" (λ = 6)"),
                );
                continue;
            }
        };
        let what = |field: &str| format!("the {field} of body `{name}`");
        let mass = b.mass.as_ref().map(|m| cx.scalar(m, Allow::Constant, &what("mass")));
        let inertia = match (&b.inertia, motion) {
            (None, _) => Some(None),
            (Some(v), Motion::Planar) => cx.scalar(v, Allow::Constant, &what("inertia")).map(|i| {
                let z = Expr::zero();
                Some([[z.clone(), z.clone(), z.clone()], [z.clone(), z.clone(), z.clone()], [z.clone(), z, i]])
            }),
            (Some(v), Motion::Spatial) => match v.get_ref() {
                toml::Value::Array(a) if a.len() == 3 && a.iter().all(|x| x.is_str()) => {
                    cx.vector(v, 3, Allow::Constant, &what("inertia")).map(|d| {
                        let z = Expr::zero();
                        Some([
                            [d[0].clone(), z.clone(), z.clone()],
                            [z.clone(), d[1].clone(), z.clone()],
                            [z.clone(), z, d[2].clone()],
                        ])
                    })
                }
                _ => cx.matrix(v, Allow::Constant, &what("inertia")).map(Some),
            },
        };
        if let (Some(Some(i)), Some(v)) = (&inertia, &b.inertia) {
            let symmetric = (0..3).all(|r| (0..3).all(|c| i[r][c] == i[c][r]));
            if !symmetric {
                cx.error(
                    ModelError::new(format!("the inertia tensor of body `{name}` is not symmetric"), Some(v.span()))
                        .hint("entry (i, j) must equal entry (j, i): write the same expression in both"),
                );
            }
        }
        let inertia = match inertia {
            Some(Some(i)) => tree::body_inertia(&mut cx, b, &name, motion, i, &parameter_sets).map(Some),
            other => other,
        };
        if b.mass.is_none()
            && b.inertia.is_none()
            && !raw.forces.iter().any(|f| f.get_ref().on.get_ref() == &name)
            && !raw.torques.iter().any(|t| {
                let t = t.get_ref();
                [&t.on, &t.joint, &t.reaction].iter().any(|x| x.as_ref().is_some_and(|x| x.get_ref() == &name))
            })
        {
            cx.error(
                ModelError::new(
                    format!("body `{name}` has no mass, no inertia and no applied effort"),
                    Some(b.name.span()),
                )
                .hint("give it a `mass` and an `inertia`, or remove it: it cannot affect the equations"),
            );
        }
        let tree = tree::tree_joint(&mut cx, b, &name, motion, &bodies, &parameter_sets);
        if tree.is_none() && tree::declares_tree(b) {
            // Its error is recorded; the bodies that hang from it are left out without one of their own.
            if !cx.rejected.contains(&name) {
                cx.rejected.push(name.clone());
            }
            continue;
        }
        let (rotation, angle) = match motion {
            Motion::Planar => {
                if let Some(o) = &b.orientation {
                    cx.error(
                        ModelError::new(
                            format!("planar body `{name}` takes an `angle`, not an `orientation`"),
                            Some(o.span()),
                        )
                        .hint("write angle = \"q1\""),
                    );
                }
                match &b.angle {
                    Some(a) => match cx.scalar(a, Allow::Configuration, &what("angle")) {
                        Some(a) => (Some(syntax::rotation(2, &a)), Some(a)),
                        None => (None, None),
                    },
                    None => {
                        cx.error(
                            ModelError::new(format!("planar body `{name}` has no `angle`"), Some(b.name.span()))
                                .hint("add angle = \"q1\" (or \"0\" for a body that translates)"),
                        );
                        (None, None)
                    }
                }
            }
            Motion::Spatial => {
                if let Some(a) = &b.angle {
                    cx.error(
                        ModelError::new(
                            format!("spatial body `{name}` takes an `orientation`, not an `angle`"),
                            Some(a.span()),
                        )
                        .hint("write orientation = \"Rz(q1)*Rx(q2)\""),
                    );
                }
                match &b.orientation {
                    _ if tree.is_some() => (tree.as_ref().map(|t| t.rotation.clone()), None),
                    Some(o) => (cx.matrix(o, Allow::Configuration, &what("orientation")), None),
                    None => {
                        cx.error(
                            ModelError::new(format!("spatial body `{name}` has no `orientation`"), Some(b.name.span()))
                                .hint("add orientation = \"Rz(q1)\", a product of Rx, Ry and Rz"),
                        );
                        (None, None)
                    }
                }
            }
        };
        let position = match &b.position {
            _ if tree.is_some() => tree.as_ref().map(|t| t.position.clone()),
            Some(p) => cx.vector(p, motion.dim(), Allow::Configuration, &what("position")),
            None => {
                cx.error(
                    ModelError::new(format!("body `{name}` has no `position`"), Some(b.name.span()))
                        .hint("give the centre of mass in frame 0 as a function of the coordinates"),
                );
                None
            }
        };
        let stated_velocity =
            b.velocity.as_ref().map(|v| cx.vector(v, motion.dim(), Allow::Velocity, &what("velocity")));
        let stated_angular = b.angular_velocity.as_ref().map(|v| match motion {
            Motion::Planar => cx.scalar(v, Allow::Velocity, &what("angular velocity")).map(|w| vec![w]),
            Motion::Spatial => cx.vector(v, 3, Allow::Velocity, &what("angular velocity")),
        });
        let (Some(mass), Some(inertia), Some(rotation), Some(position)) =
            (mass.unwrap_or(Some(Expr::zero())), inertia, rotation, position)
        else {
            continue;
        };
        let zero = Expr::zero();
        bodies.push(Body {
            name,
            motion,
            mass,
            inertia: inertia.unwrap_or_else(|| std::array::from_fn(|_| std::array::from_fn(|_| zero.clone()))),
            rotation,
            angle,
            position,
            joint: tree.map(|t| t.joint),
            stated_velocity: match stated_velocity {
                Some(Some(v)) => Some(v),
                Some(None) => continue,
                None => None,
            },
            stated_angular_velocity: match stated_angular {
                Some(Some(v)) => Some(v),
                Some(None) => continue,
                None => None,
            },
            span,
        });
    }
    if raw.bodies.is_empty() && cx.errors.is_empty() {
        cx.error(
            ModelError::new("the model declares no body", None).hint("add [[bodies]] tables; see docs/model-format.md"),
        );
    }

    let find_body = |cx: &mut Ctx, n: &Spanned<String>, role: &str| -> Option<usize> {
        match body_names.iter().position(|b| b == n.get_ref()) {
            Some(i) => Some(i),
            None => {
                let hint = nearest(n.get_ref(), body_names.iter().map(String::as_str))
                    .map(|b| format!("did you mean `{b}`?"))
                    .unwrap_or_else(|| format!("the bodies are: {}", body_names.join(", ")));
                cx.error(
                    ModelError::new(format!("{role} `{}` is not a declared body", n.get_ref()), Some(n.span()))
                        .hint(hint),
                );
                None
            }
        }
    };

    let mut torques = Vec::new();
    for t in &raw.torques {
        let t = t.get_ref();
        cx.check_name(&t.name, "input", &mut seen);
        if let Some(joint) = &t.joint {
            torques.extend(tree::joint_input(&mut cx, t, joint, &bodies));
            continue;
        }
        let (Some(on), Some(axis)) = (&t.on, &t.axis) else {
            cx.error(
                ModelError::new(format!("input `{}` has no `on` and `axis`, and no `joint`", t.name.get_ref()), Some(t.name.span()))
                    .hint("give on = \"<body>\" and axis = [\"0\", \"0\", \"1\"], or joint = \"<body>\" for a tree-form body's joint"),
            );
            continue;
        };
        let body = find_body(&mut cx, on, "the torque's body");
        let reaction = match &t.reaction {
            Some(r) if r.get_ref() == "ground" => Some(None),
            Some(r) => find_body(&mut cx, r, "the torque's reaction body").map(Some),
            None => Some(None),
        };
        let frame = match t.frame.as_ref().map(|f| f.get_ref().as_str()) {
            None | Some("body") => Some(AxisFrame::Body),
            Some("world") => Some(AxisFrame::World),
            Some(other) => {
                let span = t.frame.as_ref().map(|f| f.span());
                cx.error(
                    ModelError::new(format!("torque frame `{other}` is unknown"), span)
                        .hint("frame is \"body\" or \"world\""),
                );
                None
            }
        };
        let axis_span = axis.span();
        let axis = cx.vector(axis, 3, Allow::Constant, &format!("the axis of torque `{}`", t.name.get_ref()));
        if let Some(a) = &axis {
            if a.iter().all(Expr::is_zero) {
                cx.error(
                    ModelError::new(format!("torque `{}` acts about a zero axis", t.name.get_ref()), Some(axis_span))
                        .hint("give a unit axis such as [\"0\", \"0\", \"1\"]"),
                );
            }
        }
        if let (Some(body), Some(reaction), Some(frame), Some(axis)) = (body, reaction, frame, axis) {
            torques.push(Torque {
                name: t.name.get_ref().clone(),
                body,
                axis: [axis[0].clone(), axis[1].clone(), axis[2].clone()],
                frame,
                reaction,
                force: None,
                at_joint: false,
            });
        }
    }

    let mut forces = Vec::new();
    for f in &raw.forces {
        let f = f.get_ref();
        cx.check_name(&f.name, "force", &mut seen);
        let Some(body) = find_body(&mut cx, &f.on, "the force's body") else { continue };
        let dim = match raw.bodies[body].get_ref().motion.get_ref().as_str() {
            "planar" => 2,
            _ => 3,
        };
        let force = cx.vector(&f.force, dim, Allow::Constant, &format!("force `{}`", f.name.get_ref()));
        let point = match &f.point {
            Some(p) => cx.vector(p, dim, Allow::Constant, &format!("the point of force `{}`", f.name.get_ref())),
            None => Some(vec![Expr::zero(); dim]),
        };
        if let (Some(force), Some(point)) = (force, point) {
            forces.push(Force { name: f.name.get_ref().clone(), body, force, point });
        }
    }

    let mut constraints = Vec::new();
    for c in &raw.constraints {
        let span = c.span();
        let c = c.get_ref();
        cx.check_name(&c.name, "constraint", &mut seen);
        let what = format!("constraint `{}`", c.name.get_ref());
        let lhs = cx.vector(&c.lhs, 0, Allow::Configuration, &format!("the left-hand side of {what}"));
        let rhs = cx.vector(&c.rhs, 0, Allow::Configuration, &format!("the right-hand side of {what}"));
        if let (Some(l), Some(r)) = (&lhs, &rhs) {
            if l.len() != r.len() {
                cx.error(
                    ModelError::new(
                        format!("the two sides of {what} have {} and {} components", l.len(), r.len()),
                        Some(c.rhs.span()),
                    )
                    .hint("both sides of a vector loop must be 2-vectors (planar) or 3-vectors"),
                );
            }
        }
        if let (Some(l), Some(r)) = (lhs, rhs) {
            let residual = l.into_iter().zip(r).map(|(a, b)| a.sub(b)).collect();
            constraints.push(Constraint { name: c.name.get_ref().clone(), residual, span });
        }
    }
    let equations: usize = constraints.iter().map(|c| c.residual.len()).sum();
    let dependent_count = cx.coordinates.iter().filter(|c| !c.independent).count();
    if cx.errors.is_empty() && equations != dependent_count {
        let span = raw
            .constraints
            .first()
            .map(|c| c.span())
            .or_else(|| raw.coordinates.iter().find(|c| c.get_ref().dependent).map(|c| c.get_ref().name.span()));
        cx.error(
            ModelError::new(
                format!("the model has {dependent_count} dependent coordinates but {equations} constraint equations"),
                span,
            )
            .hint("each coordinate with `dependent = true` needs one scalar closure equation; a planar loop gives two"),
        );
    }
    let assembly = raw.assembly.as_ref().map(|a| {
        let mut values = vec![None; cx.coordinates.len()];
        for (key, v) in a.get_ref() {
            match cx.coordinates.iter().position(|c| &c.name == key) {
                Some(i) => values[i] = Some(*v.get_ref()),
                None => {
                    let hint = nearest(key, cx.coordinates.iter().map(|c| c.name.as_str()))
                        .map(|n| format!("did you mean `{n}`?"));
                    let span = find_key(source, a.span(), key).unwrap_or(a.span());
                    cx.error(
                        ModelError::new(
                            format!("the assembly pose names `{key}`, which is not a coordinate of q"),
                            Some(span),
                        )
                        .maybe_hint(hint),
                    );
                }
            }
        }
        Assembly { values, span: a.span() }
    });
    if !constraints.is_empty() && assembly.is_none() && cx.errors.is_empty() {
        cx.error(
            ModelError::new("a model with [[constraints]] needs an [assembly] pose", raw.constraints.first().map(|c| c.span()))
                .hint("add an [assembly] table giving every coordinate a value at which the loop closes, e.g. q2 = 1.5707963267948966"),
        );
    }

    // Coordinates and inputs become local variables of the emitted code: keep them clear of its own names.
    let coordinate_names: Vec<String> = cx.coordinates.iter().map(|c| c.name.clone()).collect();
    let clashes = |n: &str| clashes_with_emitted_local(n, coordinate_names.iter().map(String::as_str));
    let local_names =
        raw.coordinates.iter().map(|c| &c.get_ref().name).chain(raw.torques.iter().map(|t| &t.get_ref().name));
    for n in local_names {
        if clashes(n.get_ref()) {
            cx.error(
                ModelError::new(format!("`{}` clashes with a name the generated code uses for its own variables", n.get_ref()), Some(n.span()))
                    .hint("rename it; coordinates and inputs may not be named p, q, qd, qdd, tau, m, rhs, fma, zero, t<N>, d<coordinate>, dd<coordinate>, s_<..> or c_<..>"),
            );
        }
    }

    // Every name must also make valid, distinct Rust identifiers in the role the emitted code gives it.
    cx.errors.extend(crate::names::check(&declared_names(&raw)));

    if !cx.errors.is_empty() {
        return Err(ModelErrors { file: file.to_string(), source: source.to_string(), errors: cx.errors });
    }
    let gravity = gravity.unwrap_or_default();
    Ok(Model {
        name,
        description: raw.model.description,
        file: file.to_string(),
        coordinates: cx.coordinates,
        dependent,
        parameters: cx.parameters,
        parameter_sets,
        gravity: [gravity[0].clone(), gravity[1].clone(), gravity[2].clone()],
        bodies,
        torques,
        forces,
        constraints,
        assembly,
    })
}

/// The model's names that become Rust identifiers, with their roles, for [`crate::names::check`].
fn declared_names(raw: &RawFile) -> Vec<crate::names::Declared<'_>> {
    use crate::names::{Declared, Role};
    fn d(role: Role, n: &Spanned<String>) -> Declared<'_> {
        Declared { role, name: n.get_ref().as_str(), span: n.span() }
    }
    let mut out = vec![Declared { role: Role::Model, name: raw.model.name.get_ref(), span: raw.model.name.span() }];
    let coordinates = raw.coordinates.iter().map(Spanned::get_ref).filter(|c| c.equals.is_none());
    out.extend(coordinates.map(|c| d(Role::Coordinate { independent: !c.dependent }, &c.name)));
    out.extend(raw.parameters.iter().map(|p| d(Role::Parameter, &p.get_ref().name)));
    out.extend(raw.parameter_sets.iter().map(|s| d(Role::ParameterSet, &s.get_ref().name)));
    out.extend(raw.bodies.iter().map(|b| d(Role::Body, &b.get_ref().name)));
    out.extend(raw.torques.iter().map(|t| d(Role::Input, &t.get_ref().name)));
    out
}

/// The local variables of the emitted functions (their arguments and the names bound at their start), which no
/// coordinate or input may be named after (see [`clashes_with_emitted_local`]).
const EMITTED_LOCALS: [&str; 9] = ["p", "q", "qd", "qdd", "tau", "m", "rhs", "fma", "zero"];

/// The local names a model's symbols would take in emitted code, so that validation can keep them unique.
pub fn reserved_locals(coordinate: &str) -> [String; 4] {
    [format!("d{coordinate}"), format!("dd{coordinate}"), format!("s_{coordinate}"), format!("c_{coordinate}")]
}

/// Whether a coordinate or input named `n` would clash with a local variable of the emitted functions in a model
/// with these coordinates: one of [`EMITTED_LOCALS`], a numbered temporary `t<N>`, `s_<N>` or `c_<N>`, or one of a
/// coordinate's [`reserved_locals`]. The model parser rejects such names; the URDF importer renames them.
pub fn clashes_with_emitted_local<'a>(n: &str, coordinates: impl IntoIterator<Item = &'a str>) -> bool {
    EMITTED_LOCALS.contains(&n)
        || (n.len() > 1 && n.starts_with('t') && n[1..].chars().all(|c| c.is_ascii_digit()))
        || ((n.starts_with("s_") || n.starts_with("c_")) && n[2..].chars().all(|c| c.is_ascii_digit()))
        || coordinates.into_iter().any(|c| reserved_locals(c).iter().any(|d| d == n))
}

/// Whether a parameter's unit says it can never be negative: a mass. Lengths may be signed offsets, and
/// parameters in `kg m^2` may be signed products of inertia (inertia tensors are checked as a whole instead).
fn is_nonnegative_kind(p: &Parameter) -> bool {
    p.unit.trim() == "kg"
}

/// The span of `key` inside the inline table at `span`.
fn find_key(source: &str, span: Range<usize>, key: &str) -> Option<Range<usize>> {
    let text = &source[span.clone()];
    let mut from = 0;
    while let Some(i) = text[from..].find(key) {
        let start = from + i;
        let before = text[..start].chars().last();
        let after = text[start + key.len()..].chars().next();
        let boundary = |c: Option<char>| c.is_none_or(|c| !(c.is_ascii_alphanumeric() || c == '_'));
        if boundary(before) && boundary(after) {
            return Some(span.start + start..span.start + start + key.len());
        }
        from = start + key.len();
    }
    None
}
