//! URDF import: a robot description in URDF becomes the text of a model file in tree form (see
//! docs/urdf.md for the rules). No file I/O: [`import`] takes the file's label and text and returns the model
//! text with notes about what was rounded, merged or ignored, or located errors in the style of model files.
//!
//! The XML is read with `roxmltree`, which keeps the byte position of every element and attribute, so that
//! every error points at the joint or link it is about, and the numbers are written from their original text.

use std::fmt::Write as _;
use std::ops::Range;

use crate::diagnostics::{nearest, ModelError, ModelErrors};
use crate::names::Role;

/// What an import produces: the model's name, the model file's text and the notes to show the user.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Imported {
    /// The model name, `[model] name`; the file should be `models/<name>.toml`.
    pub name: String,
    /// The model file's text.
    pub text: String,
    /// What the import rounded, merged, renamed or ignored, one sentence each.
    pub notes: Vec<String>,
}

/// Angles within this distance of a multiple of π/2 are written as that multiple, exactly.
pub const QUARTER_TURN_TOLERANCE: f64 = 1e-6;

/// Imports the URDF text `source`; `file` is its label in messages and `name` replaces the robot's name as the
/// model name when given.
pub fn import(file: &str, source: &str, name: Option<&str>) -> Result<Imported, ModelErrors> {
    let fail = |errors: Vec<ModelError>| ModelErrors { file: file.to_string(), source: source.to_string(), errors };
    let doc = match roxmltree::Document::parse(source) {
        Ok(d) => d,
        Err(e) => {
            let pos = e.pos();
            let at = offset_of(source, pos.row as usize, pos.col as usize);
            let message = format!("the file is not well-formed XML: {}", strip_position(&e.to_string()));
            return Err(fail(vec![ModelError::new(message, Some(at..at + 1))
                .hint("fix the XML at this place (every tag closed, attributes quoted)")]));
        }
    };
    let mut cx = Reader { errors: Vec::new(), notes: Vec::new() };
    let robot = read_robot(&mut cx, &doc);
    if !cx.errors.is_empty() {
        return Err(fail(cx.errors));
    }
    let Some(robot) = robot else {
        return Err(fail(cx.errors));
    };
    unit_notes(&robot, &mut cx.notes);
    let model_name = match name {
        Some(n) => n.to_string(),
        None if robot.name.is_empty() => "robot".to_string(),
        None => {
            let base = identifier(&robot.name, "robot_");
            if crate::names::usable(&base, Role::Model) {
                base
            } else {
                let named = format!("{base}_robot");
                cx.notes.push(format!(
                    "the model for robot `{}` is named `{named}`, because `{base}` is a Rust keyword or a name the \
                     generated crate uses",
                    robot.name
                ));
                named
            }
        }
    };
    let plan = plan(&mut cx, &robot);
    if !cx.errors.is_empty() {
        return Err(fail(cx.errors));
    }
    let text = write_model(&mut cx, file, &model_name, &robot, &plan);
    Ok(Imported { name: model_name, text, notes: cx.notes })
}

/// `name` made an identifier: lower case, every character other than a letter, digit or `_` replaced by `_`,
/// and `prefix` put before a name that does not start with a letter.
pub fn identifier(name: &str, prefix: &str) -> String {
    let s: String =
        name.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect();
    if s.chars().next().is_some_and(|c| c.is_ascii_alphabetic()) {
        s
    } else {
        format!("{prefix}{s}")
    }
}

/// The byte offset of a 1-based row and column (in characters).
fn offset_of(source: &str, row: usize, col: usize) -> usize {
    let line_start: usize = source.split_inclusive('\n').take(row.saturating_sub(1)).map(str::len).sum();
    let line = &source[line_start.min(source.len())..];
    line_start + line.chars().take(col.saturating_sub(1)).map(char::len_utf8).sum::<usize>()
}

/// roxmltree's messages end with " at ROW:COL"; the rendering shows the place already.
fn strip_position(message: &str) -> String {
    match message.rfind(" at ") {
        Some(i) if message[i + 4..].chars().all(|c| c.is_ascii_digit() || c == ':') => message[..i].to_string(),
        _ => message.to_string(),
    }
}

/// The joint offset (m) and the link mass (kg) beyond which the import notes that the file may be in other units:
/// no joint of a robot arm or a human body is 10 m from the one before it, and no link weighs a tonne.
const LARGE_OFFSET: f64 = 10.0;
const LARGE_MASS: f64 = 1000.0;

/// Notes for numbers that suggest a file in millimetres or grams (URDF is in metres and kilograms): the first
/// joint whose origin lies beyond [`LARGE_OFFSET`] and the first link heavier than [`LARGE_MASS`], with how many
/// more there are. They are notes, not errors: a gantry may be that large.
fn unit_notes(robot: &Robot, notes: &mut Vec<String>) {
    // " (and N more beyond …)" when the first of `count` is not the only one.
    let more = |count: usize, beyond: String| {
        if count > 1 {
            format!(" (and {} more {beyond})", count - 1)
        } else {
            String::new()
        }
    };
    let far: Vec<(&Joint, f64)> = robot
        .joints
        .iter()
        .map(|j| (j, j.xyz.iter().map(|d| d.to_f64().abs()).fold(0.0, f64::max)))
        .filter(|&(_, x)| x > LARGE_OFFSET)
        .collect();
    if let Some((j, x)) = far.first() {
        notes.push(format!(
            "joint `{}` lies {x} m from its parent's frame{}: URDF lengths are in metres, and lengths this large \
             usually mean a file written in millimetres",
            j.name,
            more(far.len(), format!("beyond {LARGE_OFFSET} m"))
        ));
    }
    let heavy: Vec<(&Link, f64)> = robot
        .links
        .iter()
        .filter_map(|l| l.inertial.as_ref().map(|i| (l, i.mass.value)))
        .filter(|&(_, m)| m > LARGE_MASS)
        .collect();
    if let Some((l, m)) = heavy.first() {
        notes.push(format!(
            "link `{}` has a mass of {m} kg{}: URDF masses are in kilograms, and masses this large usually mean a \
             file written in grams",
            l.name,
            more(heavy.len(), format!("above {LARGE_MASS} kg"))
        ));
    }
}

/// An exact decimal m · 10^(−s), as written in the URDF.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Dec {
    m: i128,
    s: u32,
}

/// The largest number of decimal places a model file's numbers may have (`Rational::parse_decimal`).
const MAX_SCALE: u32 = 30;

impl Dec {
    const ZERO: Dec = Dec { m: 0, s: 0 };

    /// The nearest f64 (to within a few units in the last place, enough for the checks that read it).
    fn to_f64(self) -> f64 {
        self.m as f64 / 10f64.powi(i32::try_from(self.s).unwrap_or(i32::MAX))
    }

    /// Parses `[+-]digits[.digits][(e|E)[+-]digits]` exactly; `None` for anything else or too many digits.
    fn parse(text: &str) -> Option<Dec> {
        let (neg, body) = match text.strip_prefix('-') {
            Some(b) => (true, b),
            None => (false, text.strip_prefix('+').unwrap_or(text)),
        };
        let (mantissa, exponent) = match body.find(['e', 'E']) {
            Some(i) => (&body[..i], body[i + 1..].parse::<i32>().ok()?),
            None => (body, 0),
        };
        let (int_part, frac_part) = mantissa.split_once('.').unwrap_or((mantissa, ""));
        if (int_part.is_empty() && frac_part.is_empty())
            || !int_part.chars().chain(frac_part.chars()).all(|c| c.is_ascii_digit())
        {
            return None;
        }
        let mut m: i128 = 0;
        for c in int_part.chars().chain(frac_part.chars()) {
            m = m.checked_mul(10)?.checked_add(i128::from(c as u8 - b'0'))?;
        }
        let scale = i64::try_from(frac_part.len()).ok()? - i64::from(exponent);
        let d = if scale >= 0 {
            Dec { m, s: u32::try_from(scale).ok()? }
        } else {
            Dec { m: m.checked_mul(10i128.checked_pow(u32::try_from(-scale).ok()?)?)?, s: 0 }
        };
        let d = d.normalised();
        (d.s <= MAX_SCALE).then_some(if neg { d.neg() } else { d })
    }

    fn normalised(mut self) -> Dec {
        if self.m == 0 {
            return Dec::ZERO;
        }
        while self.s > 0 && self.m % 10 == 0 {
            self.m /= 10;
            self.s -= 1;
        }
        self
    }

    fn neg(self) -> Dec {
        Dec { m: -self.m, s: self.s }
    }

    fn is_zero(self) -> bool {
        self.m == 0
    }

    fn add(self, o: Dec) -> Option<Dec> {
        let s = self.s.max(o.s);
        let a = self.m.checked_mul(10i128.checked_pow(s - self.s)?)?;
        let b = o.m.checked_mul(10i128.checked_pow(s - o.s)?)?;
        Some(Dec { m: a.checked_add(b)?, s }.normalised())
    }
}

impl std::fmt::Display for Dec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let digits = self.m.unsigned_abs().to_string();
        let sign = if self.m < 0 { "-" } else { "" };
        let s = self.s as usize;
        if s == 0 {
            write!(f, "{sign}{digits}")
        } else if digits.len() > s {
            write!(f, "{sign}{}.{}", &digits[..digits.len() - s], &digits[digits.len() - s..])
        } else {
            write!(f, "{sign}0.{}{digits}", "0".repeat(s - digits.len()))
        }
    }
}

/// One number of the URDF: its exact decimal and its value.
#[derive(Clone, Copy, Debug)]
struct Num {
    dec: Dec,
    value: f64,
}

/// One angle of an `rpy`: its text in the model file (`pi/2` when it was rounded) and whether it is an exact
/// quarter turn (k in 0..4 for k·π/2).
#[derive(Clone, Debug)]
struct Angle {
    text: String,
    quarter: Option<usize>,
}

impl Angle {
    fn is_zero(&self) -> bool {
        self.quarter == Some(0)
    }
}

#[derive(Clone, Debug)]
struct Inertial {
    mass: Num,
    /// ixx, ixy, ixz, iyy, iyz, izz.
    inertia: [Num; 6],
    xyz: [Dec; 3],
    rpy: [Angle; 3],
}

impl Inertial {
    fn is_zero(&self) -> bool {
        self.mass.value == 0.0 && self.inertia.iter().all(|i| i.value == 0.0)
    }
}

#[derive(Clone, Debug)]
struct Link {
    name: String,
    span: Range<usize>,
    inertial: Option<Inertial>,
}

impl Link {
    fn massive(&self) -> bool {
        self.inertial.as_ref().is_some_and(|i| !i.is_zero())
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
}

impl Kind {
    fn moves(self) -> bool {
        self != Kind::Fixed
    }

    fn word(self) -> &'static str {
        match self {
            Kind::Revolute => "revolute",
            Kind::Continuous => "continuous",
            Kind::Prismatic => "prismatic",
            Kind::Fixed => "fixed",
        }
    }
}

#[derive(Clone, Debug)]
struct Joint {
    name: String,
    span: Range<usize>,
    kind: Kind,
    parent: usize,
    child: usize,
    child_span: Range<usize>,
    xyz: [Dec; 3],
    rpy: [Angle; 3],
    axis: [Dec; 3],
}

#[derive(Clone, Debug)]
struct Robot {
    name: String,
    links: Vec<Link>,
    joints: Vec<Joint>,
}

struct Reader {
    errors: Vec<ModelError>,
    notes: Vec<String>,
}

fn attr<'a>(node: roxmltree::Node<'a, '_>, name: &str) -> Option<(&'a str, Range<usize>)> {
    node.attribute_node(name).map(|a| (a.value(), a.range_value()))
}

fn child<'a, 'i>(node: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    node.children().find(|c| c.is_element() && c.tag_name().name() == tag)
}

impl Reader {
    fn error(&mut self, message: String, span: Range<usize>, hint: &str) {
        self.errors.push(ModelError::new(message, Some(span)).hint(hint));
    }

    /// The numbers of attribute `name` of `node` (`count` of them, `default` when the attribute is absent).
    fn numbers(
        &mut self,
        node: Option<roxmltree::Node<'_, '_>>,
        name: &str,
        count: usize,
        default: Option<&str>,
        what: &str,
    ) -> Option<(Vec<Num>, Range<usize>)> {
        let at = node.and_then(|n| attr(n, name));
        let (text, span) = match (at, default) {
            (Some(a), _) => a,
            (None, Some(d)) => (d, node.map_or(0..0, |n| n.range())),
            (None, None) => {
                let span = node.map_or(0..0, |n| n.range());
                self.error(format!("{what} has no `{name}`"), span, &format!("add {name}=\"...\""));
                return None;
            }
        };
        let tokens: Vec<&str> = text.split_whitespace().collect();
        if tokens.len() != count {
            self.error(
                format!("{what}: `{name}` has {} numbers, not {count}", tokens.len()),
                span,
                &format!("write {count} numbers separated by spaces"),
            );
            return None;
        }
        let mut out = Vec::new();
        for t in tokens {
            let value: f64 = match t.parse() {
                Ok(v) => v,
                Err(_) => {
                    self.error(format!("{what}: `{t}` in `{name}` is not a number"), span, "write a decimal number");
                    return None;
                }
            };
            if !value.is_finite() {
                self.error(
                    format!("{what}: `{name}` contains `{t}`, which is not finite"),
                    span,
                    "give finite numbers",
                );
                return None;
            }
            let dec = Dec::parse(t).or_else(|| Dec::parse(&format!("{value}")));
            match dec {
                Some(dec) => out.push(Num { dec, value }),
                // Too many digits for the exact decimal: past the decimal places a model file holds, or a number
                // too large for its integer part.
                None if value.abs() >= 1.0e18 => {
                    self.error(
                        format!("{what}: `{t}` in `{name}` is too large for a model file to hold exactly"),
                        span,
                        "give lengths in metres, masses in kg and inertias in kg m^2; a number this large is most \
                         likely a mistake of units",
                    );
                    return None;
                }
                None => {
                    self.error(
                        format!("{what}: `{t}` in `{name}` has more decimal places than a model file can hold exactly"),
                        span,
                        "round it to at most 30 decimal places",
                    );
                    return None;
                }
            }
        }
        Some((out, span))
    }

    /// Reads `rpy` of an origin, rounding angles near a multiple of π/2 and noting each rounding.
    fn rpy(&mut self, origin: Option<roxmltree::Node<'_, '_>>, what: &str) -> Option<[Angle; 3]> {
        let (values, _) = self.numbers(origin, "rpy", 3, Some("0 0 0"), what)?;
        let mut out = Vec::new();
        for (i, v) in values.iter().enumerate() {
            let k = (v.value / std::f64::consts::FRAC_PI_2).round();
            let exact = k * std::f64::consts::FRAC_PI_2;
            if (v.value - exact).abs() <= QUARTER_TURN_TOLERANCE {
                let q = (k.rem_euclid(4.0)) as usize;
                let text = ["0", "pi/2", "pi", "-pi/2"][q];
                if !v.dec.is_zero() {
                    self.notes.push(format!(
                        "{what}: {} angle {} written as {text}",
                        ["roll", "pitch", "yaw"][i],
                        v.dec
                    ));
                }
                out.push(Angle { text: text.to_string(), quarter: Some(q) });
            } else {
                out.push(Angle { text: v.dec.to_string(), quarter: None });
            }
        }
        out.try_into().ok()
    }

    fn xyz(&mut self, origin: Option<roxmltree::Node<'_, '_>>, what: &str) -> Option<[Dec; 3]> {
        let (v, _) = self.numbers(origin, "xyz", 3, Some("0 0 0"), what)?;
        Some([v[0].dec, v[1].dec, v[2].dec])
    }

    fn inertial(&mut self, node: roxmltree::Node<'_, '_>, link: &str) -> Option<Inertial> {
        let what = format!("the inertial of link `{link}`");
        let origin = child(node, "origin");
        let xyz = self.xyz(origin, &what);
        let rpy = self.rpy(origin, &what);
        let Some(mass_node) = child(node, "mass") else {
            self.error(format!("{what} has no <mass>"), node.range(), "add <mass value=\"...\"/>");
            return None;
        };
        let mass = self.numbers(Some(mass_node), "value", 1, None, &format!("the mass of link `{link}`"));
        let Some(inertia_node) = child(node, "inertia") else {
            self.error(format!("{what} has no <inertia>"), node.range(), "add <inertia ixx=\"..\" ixy=\"..\" .../>");
            return None;
        };
        let mut inertia = Vec::new();
        for key in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"] {
            let n = self.numbers(Some(inertia_node), key, 1, None, &format!("the inertia of link `{link}`"));
            inertia.push(n.map(|(v, _)| v[0]));
        }
        let (mass, mass_span) = mass?;
        let mass = mass[0];
        if mass.value < 0.0 {
            self.error(format!("link `{link}` has a negative mass"), mass_span, "masses are zero or positive");
        }
        let inertia: Vec<Num> = inertia.into_iter().collect::<Option<_>>()?;
        let inertia: [Num; 6] = inertia.try_into().ok()?;
        if let Some(why) = not_physical(&inertia.map(|n| n.value)) {
            self.error(
                format!("the inertia of link `{link}` is not physical: {why}"),
                inertia_node.range(),
                "a rigid body's inertia is positive semi-definite and its principal moments satisfy I1 + I2 >= I3",
            );
        }
        Some(Inertial { mass, inertia, xyz: xyz?, rpy: rpy? })
    }
}

/// Why the inertia (ixx, ixy, ixz, iyy, iyz, izz) is not that of a rigid body, if it is not: a negative
/// principal moment or a violated triangle inequality, beyond 1e-9 of the largest principal moment.
fn not_physical(i: &[f64; 6]) -> Option<String> {
    let [a, d, e, b, f, c] = *i;
    let mut eig = symmetric_eigenvalues([[a, d, e], [d, b, f], [e, f, c]]);
    eig.sort_by(f64::total_cmp);
    let tol = 1e-9 * eig[2].abs().max(f64::MIN_POSITIVE);
    if eig[0] < -tol {
        return Some(format!(
            "it is not positive semi-definite (principal moments {}, {}, {})",
            eig[0], eig[1], eig[2]
        ));
    }
    if eig[0] + eig[1] < eig[2] - tol {
        return Some(format!(
            "its principal moments {}, {}, {} violate the triangle inequality I1 + I2 >= I3",
            eig[0], eig[1], eig[2]
        ));
    }
    None
}

/// The eigenvalues of a symmetric 3 × 3 matrix (the closed form of Smith, 1961).
fn symmetric_eigenvalues(m: [[f64; 3]; 3]) -> [f64; 3] {
    let p1 = m[0][1].powi(2) + m[0][2].powi(2) + m[1][2].powi(2);
    if p1 == 0.0 {
        return [m[0][0], m[1][1], m[2][2]];
    }
    let q = (m[0][0] + m[1][1] + m[2][2]) / 3.0;
    let p2 = (m[0][0] - q).powi(2) + (m[1][1] - q).powi(2) + (m[2][2] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let b = |r: usize, c: usize| (m[r][c] - if r == c { q } else { 0.0 }) / p;
    let det = b(0, 0) * (b(1, 1) * b(2, 2) - b(1, 2) * b(2, 1)) - b(0, 1) * (b(1, 0) * b(2, 2) - b(1, 2) * b(2, 0))
        + b(0, 2) * (b(1, 0) * b(2, 1) - b(1, 1) * b(2, 0));
    let phi = (det / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
    let e1 = q + 2.0 * p * phi.cos();
    let e3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    [e1, 3.0 * q - e1 - e3, e3]
}

fn read_robot(cx: &mut Reader, doc: &roxmltree::Document<'_>) -> Option<Robot> {
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        cx.error(
            format!("the root element is <{}>, not <robot>", root.tag_name().name()),
            root.range().start..root.range().start + 1,
            "a URDF file holds one <robot name=\"...\"> element",
        );
        return None;
    }
    let name = attr(root, "name").map(|a| a.0.to_string()).unwrap_or_default();
    let mut links: Vec<Link> = Vec::new();
    let mut link_nodes = Vec::new();
    for node in root.children().filter(|c| c.is_element() && c.tag_name().name() == "link") {
        let Some((n, span)) = attr(node, "name") else {
            cx.error("a <link> has no name".into(), node.range(), "add name=\"...\"");
            continue;
        };
        if links.iter().any(|l| l.name == n) {
            cx.error(format!("link `{n}` is declared twice"), span, "give every link a distinct name");
            continue;
        }
        links.push(Link { name: n.to_string(), span, inertial: None });
        link_nodes.push(node);
    }
    for (i, node) in link_nodes.into_iter().enumerate() {
        if let Some(inertial) = child(node, "inertial") {
            let name = links[i].name.clone();
            links[i].inertial = cx.inertial(inertial, &name);
        }
    }
    let mut joints: Vec<Joint> = Vec::new();
    for node in root.children().filter(|c| c.is_element() && c.tag_name().name() == "joint") {
        let Some((n, span)) = attr(node, "name") else {
            cx.error("a <joint> has no name".into(), node.range(), "add name=\"...\"");
            continue;
        };
        if joints.iter().any(|j| j.name == n) {
            cx.error(format!("joint `{n}` is declared twice"), span, "give every joint a distinct name");
            continue;
        }
        let what = format!("joint `{n}`");
        let kind = match attr(node, "type") {
            None => {
                cx.error(
                    format!("{what} has no type"),
                    span.clone(),
                    "add type=\"revolute\" (or continuous, prismatic, fixed)",
                );
                None
            }
            Some(("revolute", _)) => Some(Kind::Revolute),
            Some(("continuous", _)) => Some(Kind::Continuous),
            Some(("prismatic", _)) => Some(Kind::Prismatic),
            Some(("fixed", _)) => Some(Kind::Fixed),
            Some((t @ ("floating" | "planar" | "spherical"), s)) => {
                cx.error(
                    format!("{what} is a {t} joint, which the importer does not support"),
                    s,
                    "only revolute, continuous, prismatic and fixed joints are imported; a floating base or a planar joint needs coordinates of its own: write those bodies in the model file by hand",
                );
                None
            }
            Some((t, s)) => {
                cx.error(
                    format!("{what} has the unknown type `{t}`"),
                    s,
                    "the URDF joint types are revolute, continuous, prismatic, fixed, floating and planar",
                );
                None
            }
        };
        if let Some(m) = child(node, "mimic") {
            cx.error(
                format!("{what} mimics another joint, which the importer does not support"),
                m.range(),
                "remove the <mimic> (the joint then gets a coordinate of its own), or write the relation as `equals` in the model file",
            );
        }
        let link_ref = |cx: &mut Reader, tag: &str| -> Option<(usize, Range<usize>)> {
            let Some(node) = child(node, tag) else {
                cx.error(format!("{what} has no <{tag}>"), span.clone(), &format!("add <{tag} link=\"...\"/>"));
                return None;
            };
            let Some((l, s)) = attr(node, "link") else {
                cx.error(format!("the <{tag}> of {what} names no link"), node.range(), "add link=\"...\"");
                return None;
            };
            match links.iter().position(|k| k.name == l) {
                Some(i) => Some((i, s)),
                None => {
                    let hint = nearest(l, links.iter().map(|k| k.name.as_str()))
                        .map(|k| format!("did you mean `{k}`?"))
                        .unwrap_or_else(|| "declare the link with <link name=\"...\"> or fix the name".to_string());
                    cx.error(format!("the {tag} of {what} is `{l}`, which is not a link of the robot"), s, &hint);
                    None
                }
            }
        };
        let parent = link_ref(cx, "parent");
        let child_link = link_ref(cx, "child");
        let origin = child(node, "origin");
        let xyz = cx.xyz(origin, &format!("the origin of {what}"));
        let rpy = cx.rpy(origin, &format!("the origin of {what}"));
        let axis_node = child(node, "axis");
        let axis = match kind {
            Some(k) if k.moves() => {
                let axis = cx.numbers(axis_node, "xyz", 3, Some("1 0 0"), &format!("the axis of {what}"));
                match axis {
                    Some((v, s)) if v.iter().all(|x| x.value == 0.0) => {
                        cx.error(format!("the axis of {what} is zero"), s, "give the joint's axis, e.g. xyz=\"0 0 1\"");
                        None
                    }
                    Some((v, _)) => Some([v[0].dec, v[1].dec, v[2].dec]),
                    None => None,
                }
            }
            _ => Some([Dec::ZERO; 3]),
        };
        if let (Some(kind), Some((parent, _)), Some((child, child_span)), Some(xyz), Some(rpy), Some(axis)) =
            (kind, parent, child_link, xyz, rpy, axis)
        {
            joints.push(Joint { name: n.to_string(), span, kind, parent, child, child_span, xyz, rpy, axis });
        }
    }
    if links.is_empty() && cx.errors.is_empty() {
        cx.error(
            "the robot has no link".into(),
            root.range().start..root.range().start + 1,
            "add <link> and <joint> elements",
        );
    }
    Some(Robot { name, links, joints })
}

/// Where a link ends up in the model: the body (or the ground) it is part of, and the fixed transform from that
/// body's joint frame to the link's frame.
#[derive(Clone, Debug)]
struct Place {
    /// The link whose body this link is part of; `None` for the ground.
    host: Option<usize>,
    offset: Offset,
}

/// A constant transform: origin o and rotation R, the product of `rpys` in order (each Rz·Ry·Rx).
#[derive(Clone, Debug, Default)]
struct Offset {
    o: [Dec; 3],
    rpys: Vec<[Angle; 3]>,
}

/// The elementary rotation matrices of a quarter turn k·π/2 about axis 0 (x), 1 (y) or 2 (z).
fn quarter_matrix(axis: usize, k: usize) -> [[i128; 3]; 3] {
    let (c, s) = [(1, 0), (0, 1), (-1, 0), (0, -1)][k % 4];
    match axis {
        0 => [[1, 0, 0], [0, c, -s], [0, s, c]],
        1 => [[c, 0, s], [0, 1, 0], [-s, 0, c]],
        _ => [[c, -s, 0], [s, c, 0], [0, 0, 1]],
    }
}

fn mat_mul(a: [[i128; 3]; 3], b: [[i128; 3]; 3]) -> [[i128; 3]; 3] {
    std::array::from_fn(|r| std::array::from_fn(|c| (0..3).map(|k| a[r][k] * b[k][c]).sum()))
}

impl Offset {
    /// The rotation as an integer matrix, when every angle is a quarter turn.
    fn quarter_rotation(&self) -> Option<[[i128; 3]; 3]> {
        let mut r = [[1, 0, 0], [0, 1, 0], [0, 0, 1]];
        for rpy in &self.rpys {
            for (axis, angle) in [(2, &rpy[2]), (1, &rpy[1]), (0, &rpy[0])] {
                r = mat_mul(r, quarter_matrix(axis, angle.quarter?));
            }
        }
        Some(r)
    }

    /// This transform followed by a joint's origin (xyz, rpy): o + R·xyz and R·R(rpy); `None` when R is not a
    /// quarter-turn rotation and xyz is not zero, so that the origin has no exact decimal form.
    fn then(&self, xyz: &[Dec; 3], rpy: &[Angle; 3]) -> Option<Offset> {
        let mut o = self.o;
        if xyz.iter().any(|x| !x.is_zero()) {
            let r = self.quarter_rotation()?;
            for (i, oi) in o.iter_mut().enumerate() {
                for (j, x) in xyz.iter().enumerate() {
                    let term = match r[i][j] {
                        0 => Dec::ZERO,
                        1 => *x,
                        _ => x.neg(),
                    };
                    *oi = oi.add(term)?;
                }
            }
        }
        let mut rpys = self.rpys.clone();
        if !rpy.iter().all(Angle::is_zero) {
            rpys.push(rpy.clone());
        }
        Some(Offset { o, rpys })
    }
}

/// One body of the model: a link with a moving joint, or a link with mass on a fixed joint.
#[derive(Clone, Debug)]
struct PlannedBody {
    link: usize,
    joint: usize,
    /// The body (link index) it hangs from; `None` for the ground.
    parent: Option<usize>,
    offset: Offset,
}

/// Orders the links from the root, decides which become bodies and composes the fixed transforms.
fn plan(cx: &mut Reader, robot: &Robot) -> Vec<PlannedBody> {
    let n = robot.links.len();
    let mut parent_joint: Vec<Option<usize>> = vec![None; n];
    for (j, joint) in robot.joints.iter().enumerate() {
        if joint.parent == joint.child {
            cx.error(
                format!("joint `{}` joins link `{}` to itself", joint.name, robot.links[joint.child].name),
                joint.child_span.clone(),
                "a joint's parent and child are two different links",
            );
        } else if let Some(first) = parent_joint[joint.child] {
            cx.error(
                format!(
                    "link `{}` has two parents: it is the child of joint `{}` and of joint `{}`",
                    robot.links[joint.child].name, robot.joints[first].name, joint.name
                ),
                joint.child_span.clone(),
                "a URDF is a tree: every link but the root is the child of exactly one joint (a closed loop must be written in the model file with [[constraints]])",
            );
        } else {
            parent_joint[joint.child] = Some(j);
        }
    }
    if !cx.errors.is_empty() {
        return Vec::new();
    }
    // A link from which walking up the parents comes back to itself lies on a cycle.
    for start in 0..n {
        let mut path = vec![start];
        let mut at = start;
        while let Some(j) = parent_joint[at] {
            at = robot.joints[j].parent;
            if at == start {
                let names: Vec<String> = path
                    .iter()
                    .rev()
                    .filter_map(|&l| parent_joint[l])
                    .map(|j| format!("`{}`", robot.joints[j].name))
                    .collect();
                let first = path.iter().filter_map(|&l| parent_joint[l]).min().unwrap_or(0);
                cx.error(
                    format!("the joints {} form a cycle", names.join(", ")),
                    robot.joints[first].span.clone(),
                    "a URDF is a tree: remove one joint of the loop (a closed loop must be written in the model file with [[constraints]])",
                );
                return Vec::new();
            }
            if path.contains(&at) {
                break;
            }
            path.push(at);
        }
    }
    let roots: Vec<usize> = (0..n).filter(|&l| parent_joint[l].is_none()).collect();
    match roots.as_slice() {
        [] => {
            cx.error(
                "the robot has no root link".into(),
                robot.links[0].span.clone(),
                "one link must be the child of no joint",
            );
            return Vec::new();
        }
        [_] => {}
        [first, rest @ ..] => {
            for &r in rest {
                cx.error(
                    format!(
                        "link `{}` is the child of no joint, and so is link `{}`: the robot has more than one root",
                        robot.links[r].name, robot.links[*first].name
                    ),
                    robot.links[r].span.clone(),
                    "connect every link to the tree with a joint; only the root link (fixed to the ground) has no parent",
                );
            }
            return Vec::new();
        }
    }
    let root = roots[0];
    if robot.links[root].massive() {
        cx.notes.push(format!(
            "root link `{}` is the ground (a fixed base): its mass and inertia do not enter the equations",
            robot.links[root].name
        ));
    }

    // Place the links parent first, taking the joints in the file's order where the tree allows.
    let mut place: Vec<Option<Place>> = vec![None; n];
    place[root] = Some(Place { host: None, offset: Offset::default() });
    let mut bodies = Vec::new();
    let mut done = vec![false; robot.joints.len()];
    loop {
        let mut progress = false;
        for (j, joint) in robot.joints.iter().enumerate() {
            if done[j] {
                continue;
            }
            let Some(p) = place[joint.parent].clone() else { continue };
            done[j] = true;
            progress = true;
            let child = &robot.links[joint.child];
            let Some(offset) = p.offset.then(&joint.xyz, &joint.rpy) else {
                cx.error(
                    format!(
                        "joint `{}` hangs from link `{}`, which has no mass and is fixed to its parent at a general angle, so the joint's origin has no exact form",
                        joint.name, robot.links[joint.parent].name
                    ),
                    joint.span.clone(),
                    &format!("give link `{}` an <inertial>, or make its fixed joint's rpy multiples of pi/2", robot.links[joint.parent].name),
                );
                continue;
            };
            let host_name =
                |h: Option<usize>| h.map_or("the ground".to_string(), |h| format!("link `{}`", robot.links[h].name));
            if joint.kind == Kind::Fixed && p.host.is_none() {
                let ignored = if child.massive() { ": its mass and inertia do not enter the equations" } else { "" };
                cx.notes.push(format!(
                    "link `{}` is fixed to the ground by joint `{}` and becomes part of it{ignored}",
                    child.name, joint.name
                ));
                place[joint.child] = Some(Place { host: None, offset });
            } else if joint.kind == Kind::Fixed && !child.massive() {
                cx.notes.push(format!(
                    "link `{}` has no mass and is fixed to {} by joint `{}`: merged into it",
                    child.name,
                    host_name(p.host),
                    joint.name
                ));
                place[joint.child] = Some(Place { host: p.host, offset });
            } else {
                bodies.push(PlannedBody { link: joint.child, joint: j, parent: p.host, offset });
                place[joint.child] = Some(Place { host: Some(joint.child), offset: Offset::default() });
            }
        }
        if !progress {
            break;
        }
    }
    if cx.errors.is_empty() && !bodies.iter().any(|b| robot.joints[b.joint].kind.moves()) {
        cx.error(
            "the robot has no moving joint, so the model would have no coordinate".into(),
            robot.links[root].span.clone(),
            "a model needs at least one revolute, continuous or prismatic joint",
        );
    }
    // A moving joint that carries no mass at all has a zero row in the mass matrix.
    for b in &bodies {
        let joint = &robot.joints[b.joint];
        if !joint.kind.moves() {
            continue;
        }
        let carries_mass = bodies.iter().any(|d| robot.links[d.link].massive() && descends(&bodies, d.link, b.link));
        if !carries_mass {
            cx.error(
                format!(
                    "joint `{}` moves only links without mass or inertia, so its row of the mass matrix is zero",
                    joint.name
                ),
                joint.span.clone(),
                &format!(
                    "give link `{}` (or a link beyond it) an <inertial>, or make the joint fixed",
                    robot.links[b.link].name
                ),
            );
        }
    }
    bodies
}

/// Whether body `link` is `ancestor` or hangs from it, through the planned bodies.
fn descends(bodies: &[PlannedBody], link: usize, ancestor: usize) -> bool {
    let mut at = Some(link);
    while let Some(l) = at {
        if l == ancestor {
            return true;
        }
        at = bodies.iter().find(|b| b.link == l).and_then(|b| b.parent);
    }
    false
}

/// Hands out distinct names that the model parser accepts, adding `_2`, `_3`, .. on a clash.
struct Namer {
    taken: Vec<String>,
    coordinates: Vec<String>,
    locals: Vec<String>,
}

/// Names the importer does not hand out besides the parser's reserved ones (`model::RESERVED`): `ground`, which a
/// tree-form body names as its parent, the joint kinds and `g`, the gravity parameter it declares.
const IMPORTER_RESERVED: [&str; 5] = ["ground", "fixed", "revolute", "prismatic", "g"];

impl Namer {
    fn free(&self, n: &str, role: Role) -> bool {
        if crate::model::RESERVED.contains(&n)
            || IMPORTER_RESERVED.contains(&n)
            || self.taken.iter().any(|t| t == n)
            || !crate::names::usable(n, role)
        {
            return false;
        }
        if role.is_local() && crate::model::clashes_with_emitted_local(n, self.coordinates.iter().map(String::as_str)) {
            return false;
        }
        let coordinate = matches!(role, Role::Coordinate { .. });
        !(coordinate && crate::model::reserved_locals(n).iter().any(|d| self.locals.contains(d)))
    }

    fn take(&mut self, base: &str, role: Role, original: &str, notes: &mut Vec<String>) -> String {
        let mut name = base.to_string();
        let mut k = 2;
        while !self.free(&name, role) {
            name = format!("{base}_{k}");
            k += 1;
        }
        if name != base {
            notes.push(format!(
                "the {} for `{original}` is named `{name}`, because `{base}` is reserved or already taken",
                role.label()
            ));
        }
        self.taken.push(name.clone());
        if role.is_local() {
            self.locals.push(name.clone());
        }
        if matches!(role, Role::Coordinate { .. }) {
            self.coordinates.push(name.clone());
        }
        name
    }
}

/// A TOML basic string.
fn quoted(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn vector(v: &[String]) -> String {
    format!("[{}]", v.iter().map(|s| quoted(s)).collect::<Vec<_>>().join(", "))
}

fn decs(v: &[Dec; 3]) -> Vec<String> {
    v.iter().map(Dec::to_string).collect()
}

fn rotation_product(rpys: &[[Angle; 3]]) -> String {
    let mut factors = Vec::new();
    for rpy in rpys {
        for (axis, angle) in [("Rz", &rpy[2]), ("Ry", &rpy[1]), ("Rx", &rpy[0])] {
            if !angle.is_zero() {
                factors.push(format!("{axis}({})", angle.text));
            }
        }
    }
    factors.join("*")
}

fn write_model(cx: &mut Reader, file: &str, model: &str, robot: &Robot, bodies: &[PlannedBody]) -> String {
    let mut namer = Namer { taken: Vec::new(), coordinates: Vec::new(), locals: Vec::new() };
    let notes = &mut cx.notes;
    // Coordinates in the order the URDF lists the joints.
    let mut coordinate = vec![None; robot.joints.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        if joint.kind.moves() && bodies.iter().any(|b| b.joint == j) {
            coordinate[j] = Some(namer.take(
                &identifier(&joint.name, "j_"),
                Role::Coordinate { independent: true },
                &joint.name,
                notes,
            ));
        }
    }
    let mut body_name = vec![String::new(); robot.links.len()];
    for b in bodies {
        let link = &robot.links[b.link];
        body_name[b.link] = namer.take(&identifier(&link.name, "l_"), Role::Body, &link.name, notes);
    }
    let mut input = vec![None; robot.joints.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        if let Some(c) = &coordinate[j] {
            input[j] = Some(namer.take(&format!("tau_{c}"), Role::Input, &joint.name, notes));
        }
    }
    struct Param {
        name: String,
        unit: &'static str,
        meaning: String,
        value: f64,
    }
    let mut params: Vec<Param> = Vec::new();
    let mut inertia_names: Vec<Option<[String; 7]>> = vec![None; robot.links.len()];
    for b in bodies {
        let link = &robot.links[b.link];
        let Some(inertial) = &link.inertial else { continue };
        let body = body_name[b.link].clone();
        let mut names: Vec<String> = Vec::new();
        let mass = namer.take(&format!("m_{body}"), Role::Parameter, &link.name, notes);
        params.push(Param {
            name: mass.clone(),
            unit: "kg",
            meaning: format!("mass of link `{}`", link.name),
            value: inertial.mass.value,
        });
        names.push(mass);
        for (k, key) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"].iter().enumerate() {
            let name = namer.take(&format!("{key}_{body}"), Role::Parameter, &link.name, notes);
            let what = if key[1..2] == key[2..3] { "moment" } else { "product" };
            params.push(Param {
                name: name.clone(),
                unit: "kg m^2",
                meaning: format!(
                    "{what} of inertia {key} of link `{}`, about its centre of mass in its inertial frame",
                    link.name
                ),
                value: inertial.inertia[k].value,
            });
            names.push(name);
        }
        inertia_names[b.link] = names.try_into().ok();
    }
    params.push(Param { name: "g".into(), unit: "m/s^2", meaning: "gravitational acceleration".into(), value: 9.81 });

    let mut out = String::new();
    let w = &mut out;
    let _ =
        writeln!(w, "# Imported from {file} by `cargo xtask import`: edit the URDF and import it again, or edit this");
    let _ = writeln!(w, "# file by hand (it is then no longer tied to the URDF). See docs/urdf.md for the rules.");
    let _ = writeln!(w);
    let _ = writeln!(w, "[model]");
    let _ = writeln!(w, "name = {}", quoted(model));
    let _ = writeln!(
        w,
        "description = {}",
        quoted(&format!("The URDF robot `{}` from {file}, on a fixed base.", robot.name))
    );
    for (j, joint) in robot.joints.iter().enumerate() {
        let Some(c) = &coordinate[j] else { continue };
        let child = &robot.links[joint.child].name;
        let parent = &robot.links[joint.parent].name;
        let meaning = match joint.kind {
            Kind::Prismatic => format!(
                "prismatic joint `{}`: displacement of link `{child}` from `{parent}` along its axis",
                joint.name
            ),
            k => format!(
                "{} joint `{}`: angle of link `{child}` relative to `{parent}` about its axis",
                k.word(),
                joint.name
            ),
        };
        let _ = writeln!(w, "\n[[coordinates]]\nname = {}\nmeaning = {}", quoted(c), quoted(&meaning));
    }
    for p in &params {
        let _ = writeln!(
            w,
            "\n[[parameters]]\nname = {}\nunit = {}\nmeaning = {}",
            quoted(&p.name),
            quoted(p.unit),
            quoted(&p.meaning)
        );
    }
    let values: Vec<String> = params.iter().map(|p| format!("{} = {:?}", p.name, p.value)).collect();
    let _ = writeln!(
        w,
        "\n[[parameter_sets]]\nname = \"urdf\"\ndescription = {}",
        quoted(&format!("the values in {file}, with g = 9.81"))
    );
    let _ = writeln!(w, "values = {{ {} }}", values.join(", "));
    let _ = writeln!(w, "\n[gravity]\nvector = [\"0\", \"0\", \"-g\"]");
    for b in bodies {
        let link = &robot.links[b.link];
        let joint = &robot.joints[b.joint];
        let _ = writeln!(w, "\n[[bodies]]");
        let _ = writeln!(w, "name = {}", quoted(&body_name[b.link]));
        let _ = writeln!(w, "motion = \"spatial\"");
        if let (Some(names), Some(inertial)) = (&inertia_names[b.link], &link.inertial) {
            let [m, ixx, ixy, ixz, iyy, iyz, izz] = names;
            let _ = writeln!(w, "mass = {}", quoted(m));
            let _ = writeln!(
                w,
                "inertia = [[{}, {}, {}], [{}, {}, {}], [{}, {}, {}]]",
                quoted(ixx),
                quoted(ixy),
                quoted(ixz),
                quoted(ixy),
                quoted(iyy),
                quoted(iyz),
                quoted(ixz),
                quoted(iyz),
                quoted(izz)
            );
            if !inertial.rpy.iter().all(Angle::is_zero) {
                let _ = writeln!(
                    w,
                    "inertia_rpy = {}",
                    vector(&inertial.rpy.iter().map(|a| a.text.clone()).collect::<Vec<_>>())
                );
            }
        }
        let _ = writeln!(w, "parent = {}", quoted(&b.parent.map_or("ground".to_string(), |p| body_name[p].clone())));
        match joint.kind {
            Kind::Fixed => {
                let _ = writeln!(w, "joint = \"fixed\"");
            }
            k => {
                let word = if k == Kind::Prismatic { "prismatic" } else { "revolute" };
                let _ = writeln!(w, "joint = \"{word}\"");
                let _ = writeln!(w, "coordinate = {}", quoted(coordinate[b.joint].as_deref().unwrap_or_default()));
                let _ = writeln!(w, "axis = {}", vector(&decs(&joint.axis)));
            }
        }
        if b.offset.o.iter().any(|x| !x.is_zero()) {
            let _ = writeln!(w, "origin = {}", vector(&decs(&b.offset.o)));
        }
        match b.offset.rpys.as_slice() {
            [] => {}
            [rpy] => {
                let _ = writeln!(w, "origin_rpy = {}", vector(&rpy.iter().map(|a| a.text.clone()).collect::<Vec<_>>()));
            }
            rpys => {
                let _ = writeln!(w, "origin_rotation = {}", quoted(&rotation_product(rpys)));
            }
        }
        if let Some(inertial) = &link.inertial {
            if inertial.xyz.iter().any(|x| !x.is_zero()) {
                let _ = writeln!(w, "centre_of_mass = {}", vector(&decs(&inertial.xyz)));
            }
        }
    }
    for b in bodies {
        if let Some(name) = &input[b.joint] {
            let _ = writeln!(w, "\n[[torques]]\nname = {}\njoint = {}", quoted(name), quoted(&body_name[b.link]));
        }
    }
    notes.push(
        "joint limits, <dynamics> (damping, friction), <safety_controller> and <calibration> are not imported; <visual>, <collision>, <transmission> and <gazebo> are ignored".to_string(),
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const INERTIAL: &str = r#"<inertial><origin xyz="0 0 -0.15" rpy="0 0 0"/><mass value="1.2"/>
        <inertia ixx="0.01" ixy="-0.001" ixz="0" iyy="0.012" iyz="0" izz="0.005"/></inertial>"#;

    fn robot(body: &str) -> String {
        format!("<robot name=\"Test-Arm\">\n{body}\n</robot>\n")
    }

    fn link(name: &str) -> String {
        format!("<link name=\"{name}\">{INERTIAL}</link>")
    }

    fn joint(name: &str, kind: &str, parent: &str, child: &str, origin: &str) -> String {
        format!(
            "<joint name=\"{name}\" type=\"{kind}\"><origin {origin}/><parent link=\"{parent}\"/><child link=\"{child}\"/><axis xyz=\"0 0 1\"/></joint>"
        )
    }

    fn ok(text: &str) -> Imported {
        match import("arm.urdf", text, None) {
            Ok(i) => i,
            Err(e) => panic!("the import failed:\n{e}"),
        }
    }

    fn err(text: &str) -> String {
        match import("arm.urdf", text, None) {
            Ok(i) => panic!("the import should fail, but wrote:\n{}", i.text),
            Err(e) => e.to_string(),
        }
    }

    /// The two-link arm of the report: a world root, a fixed base, a shoulder and an elbow.
    pub(crate) fn two_link() -> String {
        robot(
            &[
                "<link name=\"world\"/>".to_string(),
                joint("world_to_base", "fixed", "world", "base_link", "xyz=\"0 0 0.05\""),
                link("base_link"),
                joint("shoulder", "revolute", "base_link", "upper_arm", "xyz=\"0 0 0.1\" rpy=\"0 0 0\""),
                link("upper_arm"),
                joint("elbow", "continuous", "upper_arm", "fore-arm", "xyz=\"0 0 -0.3\" rpy=\"1.5707963 0 0\""),
                link("fore-arm"),
            ]
            .join("\n"),
        )
    }

    #[test]
    fn urdf_two_link_arm_is_written_in_tree_form() {
        let i = ok(&two_link());
        assert_eq!(i.name, "test_arm");
        let t = &i.text;
        for line in [
            "name = \"shoulder\"",
            "name = \"elbow\"",
            "name = \"m_upper_arm\"",
            "name = \"ixy_fore_arm\"",
            "values = { m_upper_arm = 1.2, ixx_upper_arm = 0.01, ixy_upper_arm = -0.001,",
            "vector = [\"0\", \"0\", \"-g\"]",
            "inertia = [[\"ixx_fore_arm\", \"ixy_fore_arm\", \"ixz_fore_arm\"], [\"ixy_fore_arm\", \"iyy_fore_arm\", \"iyz_fore_arm\"], [\"ixz_fore_arm\", \"iyz_fore_arm\", \"izz_fore_arm\"]]",
            "parent = \"ground\"\njoint = \"revolute\"\ncoordinate = \"shoulder\"\naxis = [\"0\", \"0\", \"1\"]\norigin = [\"0\", \"0\", \"0.15\"]",
            "parent = \"upper_arm\"\njoint = \"revolute\"\ncoordinate = \"elbow\"\naxis = [\"0\", \"0\", \"1\"]\norigin = [\"0\", \"0\", \"-0.3\"]\norigin_rpy = [\"pi/2\", \"0\", \"0\"]",
            "centre_of_mass = [\"0\", \"0\", \"-0.15\"]",
            "[[torques]]\nname = \"tau_shoulder\"\njoint = \"upper_arm\"",
            "[[torques]]\nname = \"tau_elbow\"\njoint = \"fore_arm\"",
        ] {
            assert!(t.contains(line), "missing `{line}` in:\n{t}");
        }
        // The base is welded to the ground: it is no body and has no parameters.
        assert!(!t.contains("m_base_link") && !t.contains("name = \"base_link\""), "{t}");
        assert!(i.notes.iter().any(|n| n.contains("roll angle 1.5707963 written as pi/2")), "{:?}", i.notes);
        assert!(i.notes.iter().any(|n| n.contains("`base_link`") && n.contains("do not enter")), "{:?}", i.notes);
        assert!(i.notes.iter().any(|n| n.contains("limits")), "{:?}", i.notes);
    }

    #[test]
    fn urdf_import_output_parses_as_a_model() {
        let i = ok(&two_link());
        let file = format!("models/{}.toml", i.name);
        if let Err(e) = crate::parse_model(&file, &i.text) {
            panic!("the imported model does not parse:\n{e}\n{}", i.text);
        }
    }

    #[test]
    fn urdf_coordinates_follow_the_joint_order_and_bodies_their_parents() {
        // The joint of link b is listed before the joint of its parent a.
        let text = robot(
            &[
                link("root"),
                link("a"),
                link("b"),
                joint("j_b", "revolute", "a", "b", "xyz=\"0 0 1\""),
                joint("j_a", "prismatic", "root", "a", "xyz=\"0 0 0\""),
            ]
            .join("\n"),
        );
        let t = ok(&text).text;
        let pos = |s: &str| t.find(s).unwrap_or_else(|| panic!("no `{s}` in:\n{t}"));
        assert!(pos("[[coordinates]]\nname = \"j_b\"") < pos("[[coordinates]]\nname = \"j_a\""), "{t}");
        assert!(pos("[[bodies]]\nname = \"a\"") < pos("[[bodies]]\nname = \"b\""), "{t}");
        assert!(t.contains("joint = \"prismatic\"\ncoordinate = \"j_a\""), "{t}");
    }

    #[test]
    fn urdf_names_become_identifiers_with_suffixes_on_clashes() {
        assert_eq!(identifier("Elbow Joint-2", "j_"), "elbow_joint_2");
        assert_eq!(identifier("2nd", "j_"), "j_2nd");
        let text = robot(
            &[
                link("base"),
                link("l1"),
                link("l2"),
                link("l3"),
                joint("pi", "revolute", "base", "l1", "xyz=\"0 0 0\""),
                joint("Q", "revolute", "l1", "l2", "xyz=\"0 0 0\""),
                joint("q", "revolute", "l2", "l3", "xyz=\"0 0 0\""),
            ]
            .join("\n"),
        );
        let i = ok(&text);
        assert!(i.text.contains("name = \"pi_2\""), "{}", i.text);
        assert!(i.text.contains("name = \"q_2\"") && i.text.contains("name = \"q_3\""), "{}", i.text);
        assert!(i.notes.iter().any(|n| n.contains("`pi_2`")), "{:?}", i.notes);
    }

    /// A file in millimetres and grams imports (the numbers are valid) with notes that say so.
    #[test]
    fn lengths_and_masses_of_other_units_are_noted() {
        let heavy = "<link name=\"l2\"><inertial><origin xyz=\"0 0 -150\" rpy=\"0 0 0\"/><mass value=\"1200\"/>\
                     <inertia ixx=\"10\" ixy=\"0\" ixz=\"0\" iyy=\"12\" iyz=\"0\" izz=\"5\"/></inertial></link>";
        let text = robot(
            &[
                link("base"),
                link("l1"),
                heavy.to_string(),
                joint("j1", "revolute", "base", "l1", "xyz=\"0 0 300\""),
                joint("j2", "revolute", "l1", "l2", "xyz=\"0 0 250\""),
            ]
            .join("\n"),
        );
        let i = ok(&text);
        let notes = i.notes.join("\n");
        assert!(notes.contains("joint `j1` lies 300 m from its parent's frame (and 1 more beyond 10 m)"), "{notes}");
        assert!(notes.contains("millimetres") && notes.contains("link `l2` has a mass of 1200 kg"), "{notes}");
        let fine = ok(&robot(
            &[link("base"), link("l1"), joint("j1", "revolute", "base", "l1", "xyz=\"0 0 0.3\"")].join("\n"),
        ));
        assert!(!fine.notes.iter().any(|n| n.contains("millimetres") || n.contains("grams")), "{:?}", fine.notes);
    }

    /// Names that the model parser rejects in their role (the emitted code's own locals, Rust keywords, also as
    /// a rate's `d<name>` or a body's variant, a crate name as the model) are renamed, so that every imported
    /// file parses.
    #[test]
    fn urdf_names_the_parser_would_reject_are_renamed() {
        let joints = ["zero", "fma", "self", "o", "type"];
        let mut parts = vec![link("base"), link("self"), link("crate")];
        let links: Vec<String> = (0..joints.len()).map(|k| format!("link{k}")).collect();
        parts.extend(links.iter().skip(2).map(|l| link(l)));
        let child = |k: usize| if k < 2 { ["self", "crate"][k].to_string() } else { links[k].clone() };
        for (k, j) in joints.iter().enumerate() {
            let parent = if k == 0 { "base".to_string() } else { child(k - 1) };
            parts.push(joint(j, "revolute", &parent, &child(k), "xyz=\"0 0 0.1\""));
        }
        let text = format!("<robot name=\"fn\">\n{}\n</robot>\n", parts.join("\n"));
        let i = import("models/x.urdf", &text, None).expect("the URDF imports");
        assert_eq!(i.name, "fn_robot");
        // Joints, then the link `self` (whose variant would be `Self`; `self_2` is the joint's) and so its
        // parameters; `crate` is a fine body (its variant is `Crate`).
        for renamed in ["zero_2", "fma_2", "self_2", "o_2", "type_2", "m_self_3", "ixx_self_3", "m_crate"] {
            assert!(i.text.contains(&format!("name = \"{renamed}\"")), "{renamed} in\n{}", i.text);
        }
        let file = format!("models/{}.toml", i.name);
        if let Err(e) = crate::parse_model(&file, &i.text) {
            panic!("the imported model does not parse:\n{e}\n{}", i.text);
        }
    }

    #[test]
    fn urdf_massless_fixed_links_merge_and_massive_ones_are_fixed_bodies() {
        let text = robot(
            &[
                link("base"),
                link("l1"),
                "<link name=\"flange\"/>".to_string(),
                link("hand"),
                "<link name=\"tool0\"/>".to_string(),
                joint("j1", "revolute", "base", "l1", "xyz=\"0 0 0.1\""),
                joint("to_flange", "fixed", "l1", "flange", "xyz=\"0.1 0 0.2\" rpy=\"0 0 3.1415927\""),
                joint("to_hand", "fixed", "flange", "hand", "xyz=\"0.01 0.02 0.03\" rpy=\"0 0 -0.785398163397\""),
                joint("to_tool", "fixed", "hand", "tool0", "xyz=\"0 0 0.1\""),
            ]
            .join("\n"),
        );
        let i = ok(&text);
        let t = &i.text;
        // The flange's half turn about z maps (0.01, 0.02) to (−0.01, −0.02), exactly.
        assert!(
            t.contains("parent = \"l1\"\njoint = \"fixed\"\norigin = [\"0.09\", \"-0.02\", \"0.23\"]\norigin_rotation = \"Rz(pi)*Rz(-0.785398163397)\""),
            "{t}"
        );
        assert!(!t.contains("flange\"") && !t.contains("tool0\""), "{t}");
        assert!(!t.contains("tau_to_hand"), "{t}");
        assert!(i.notes.iter().any(|n| n.contains("`tool0` has no mass")), "{:?}", i.notes);
    }

    #[test]
    fn urdf_numbers_are_exact_decimals() {
        assert_eq!(Dec::parse("1.5e-3").map(|d| d.to_string()).as_deref(), Some("0.0015"));
        assert_eq!(Dec::parse("-0.3160").map(|d| d.to_string()).as_deref(), Some("-0.316"));
        assert_eq!(Dec::parse("+2E2").map(|d| d.to_string()).as_deref(), Some("200"));
        assert_eq!(Dec::parse("-0.0").map(|d| d.to_string()).as_deref(), Some("0"));
        assert_eq!(Dec::parse("1e-40"), None);
        assert_eq!(Dec::parse("nan"), None);
        let sum = Dec::parse("0.1").and_then(|a| Dec::parse("0.2").and_then(|b| a.add(b)));
        assert_eq!(sum.map(|d| d.to_string()).as_deref(), Some("0.3"));
    }

    #[test]
    fn urdf_quarter_turns_are_rounded_and_noted_only_when_close() {
        let text = robot(
            &[
                link("base"),
                link("l1"),
                joint("j1", "revolute", "base", "l1", "rpy=\"-1.5707963267948966 3.14159 0.3\""),
            ]
            .join("\n"),
        );
        let i = ok(&text);
        assert!(i.text.contains("origin_rpy = [\"-pi/2\", \"3.14159\", \"0.3\"]"), "{}", i.text);
        let rounded: Vec<&String> = i.notes.iter().filter(|n| n.contains("written as")).collect();
        assert_eq!(rounded.len(), 1, "{:?}", i.notes);
        assert!(rounded[0].contains("joint `j1`") && rounded[0].contains("-1.5707963267948966"), "{rounded:?}");
    }

    #[test]
    fn urdf_inertia_checks_name_the_link() {
        assert!(not_physical(&[1.0, 0.0, 0.0, 1.0, 0.0, 1.0]).is_none());
        assert!(not_physical(&[0.0; 6]).is_none());
        assert!(not_physical(&[1.0, 0.4, 0.0, 1.0, 0.0, 1.0]).is_none());
        assert!(not_physical(&[1.0, 1.5, 0.0, 1.0, 0.0, 1.0]).is_some_and(|w| w.contains("semi-definite")));
        let text = robot(&[
            link("base"),
            "<link name=\"bad\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"3\"/></inertial></link>".to_string(),
            joint("j1", "revolute", "base", "bad", "xyz=\"0 0 0\""),
        ]
        .join("\n"));
        let e = err(&text);
        assert!(e.contains("the inertia of link `bad` is not physical") && e.contains("--> arm.urdf:4:"), "{e}");
    }

    #[test]
    fn urdf_errors_are_located_at_the_joint() {
        let text =
            robot(&[link("base"), link("l1"), joint("j1", "floating", "base", "l1", "xyz=\"0 0 0\"")].join("\n"));
        let e = err(&text);
        assert!(e.contains("joint `j1` is a floating joint") && e.contains("--> arm.urdf:6:24"), "{e}");
        let text =
            robot(&[link("base"), link("l1"), joint("j1", "revolute", "base", "l2", "xyz=\"0 0 0\"")].join("\n"));
        let e = err(&text);
        assert!(e.contains("`l2`, which is not a link") && e.contains("did you mean `l1`?"), "{e}");
        let e = err("<robot name=\"x\"><link name=\"a\"></robot>");
        assert!(e.contains("not well-formed XML") && e.contains("--> arm.urdf:1:"), "{e}");
    }
}
