//! The Rust identifiers the emitted code makes of the model's names, and the checks that keep them valid:
//! no Rust keyword, and no two names that become the same identifier in the same Rust namespace.
//!
//! Each declared name has a role that says what it becomes (see `emit.rs`): the model a module, a parameter a
//! field of `Params`, a parameter set a constant in upper case, a body a variant of the `Body` enum in
//! UpperCamelCase, and coordinates and inputs local variables of the emitted functions (bound by patterns, so
//! they must not be the name of a constant in scope either). Force and constraint names appear only in text
//! (documentation and the equations file), so they need no check here.

use std::ops::Range;

use crate::diagnostics::ModelError;

/// Rust's strict and reserved keywords (2021 edition, with `gen` of 2024), none of which can be an
/// identifier of the emitted code. The weak keywords (`union`, `macro_rules`) are ordinary identifiers.
pub const KEYWORDS: [&str; 52] = [
    "as", "break", "const", "continue", "crate", "else", "enum", "extern", "false", "fn", "for", "if", "impl", "in",
    "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "self", "Self", "static", "struct", "super",
    "trait", "true", "type", "unsafe", "use", "where", "while", "async", "await", "dyn", "abstract", "become", "box",
    "do", "final", "macro", "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "gen",
];

/// The constants every generated module declares itself, which a parameter set's constant must not repeat
/// and a local variable must not be named after.
pub const EMITTED_CONSTANTS: [&str; 16] = [
    "DOF",
    "NQ",
    "NC",
    "NU",
    "NV",
    "COORDINATES",
    "VELOCITIES",
    "DEPENDENT",
    "INPUTS",
    "BODIES",
    "PARAMETER_SETS",
    "NTHETA",
    "THETA",
    "NBASE",
    "BASE_PARAMETERS",
    "OPERATION_COUNTS",
];

/// The enum variants of Rust's prelude: a pattern that names one matches it instead of binding a variable.
const PRELUDE_VARIANTS: [&str; 4] = ["None", "Some", "Ok", "Err"];

/// The names the generated crate's root uses besides the model modules, which `pub use models::*` would
/// shadow or make ambiguous.
const CRATE_NAMES: [&str; 4] = ["core", "libm", "models", "nalgebra"];

/// What a declared name becomes in the emitted code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// The module `generated::<name>`.
    Model,
    /// A local variable; an independent coordinate also gives its rates `d<name>` and `dd<name>`.
    Coordinate { independent: bool },
    /// A field of `Params`.
    Parameter,
    /// A constant `<NAME>` in upper case.
    ParameterSet,
    /// A variant `Body::<Name>` in UpperCamelCase.
    Body,
    /// A local variable.
    Input,
}

impl Role {
    /// Whether a name in this role is a local variable of the emitted functions (a coordinate or an input).
    pub(crate) fn is_local(self) -> bool {
        matches!(self, Role::Coordinate { .. } | Role::Input)
    }

    /// The role's name in messages.
    pub(crate) fn label(self) -> &'static str {
        match self {
            Role::Model => "model",
            Role::Coordinate { .. } => "coordinate",
            Role::Parameter => "parameter",
            Role::ParameterSet => "parameter set",
            Role::Body => "body",
            Role::Input => "input",
        }
    }
}

/// One name as the model file declares it, with where.
#[derive(Clone, Debug)]
pub struct Declared<'a> {
    pub role: Role,
    pub name: &'a str,
    pub span: Range<usize>,
}

/// The `Body` variant of a body: `link_one` → `LinkOne`.
pub fn variant(name: &str) -> String {
    name.split('_')
        .filter(|p| !p.is_empty())
        .map(|p| {
            let mut c = p.chars();
            c.next().map(|f| f.to_ascii_uppercase().to_string() + c.as_str()).unwrap_or_default()
        })
        .collect()
}

/// The constant of a parameter set: `subject_180cm` → `SUBJECT_180CM`.
pub fn constant(name: &str) -> String {
    name.to_ascii_uppercase()
}

/// The identifiers a name becomes in its role, each with what it is, e.g. (`dref`, "the rate of").
fn identifiers(d: &Declared) -> Vec<(String, &'static str)> {
    match d.role {
        Role::Model | Role::Parameter | Role::Input => vec![(d.name.to_string(), "")],
        Role::Coordinate { independent: false } => vec![(d.name.to_string(), "")],
        Role::Coordinate { independent: true } => vec![
            (d.name.to_string(), ""),
            (format!("d{}", d.name), "its rate's local variable "),
            (format!("dd{}", d.name), "its acceleration's local variable "),
        ],
        Role::ParameterSet => vec![(constant(d.name), "its constant ")],
        Role::Body => vec![(variant(d.name), "its enum variant ")],
    }
}

/// Whether `name` passes this module's checks in `role` on its own: an identifier none of whose Rust identifiers
/// is a keyword; for a local variable, not a constant of the generated module or a variant of Rust's prelude;
/// for a model, not a name the generated crate's root uses. (Clashes between two names are [`check`]'s other
/// part.) The URDF importer names what it writes with it, so that its model files pass [`check`].
pub fn usable(name: &str, role: Role) -> bool {
    let d = Declared { role, name, span: 0..0 };
    is_identifier(name)
        && identifiers(&d).iter().all(|(id, _)| !KEYWORDS.contains(&id.as_str()))
        && !(role.is_local() && (EMITTED_CONSTANTS.contains(&name) || PRELUDE_VARIANTS.contains(&name)))
        && !(role == Role::Model && CRATE_NAMES.contains(&name))
}

fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic()) && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Every name whose Rust identifier is a keyword or the same as another's in the same namespace. Names that
/// are not identifiers at all, or declared twice, are reported by the model's own checks and skipped here.
pub fn check(declared: &[Declared]) -> Vec<ModelError> {
    let declared: Vec<&Declared> = declared.iter().filter(|d| is_identifier(d.name)).collect();
    let mut errors = Vec::new();
    for d in &declared {
        let what = d.role.label();
        for (id, part) in identifiers(d) {
            if KEYWORDS.contains(&id.as_str()) {
                let message = if part.is_empty() {
                    format!("{what} name `{}` is a Rust keyword", d.name)
                } else {
                    format!("{what} `{}` would make {part}`{id}`, which is a Rust keyword", d.name)
                };
                errors.push(ModelError::new(message, Some(d.span.clone())).hint(format!(
                    "rename it; `{id}` is a Rust keyword and cannot be an identifier of the generated code"
                )));
            }
        }
    }
    // Two bodies with one variant, or two sets with one constant.
    for role in [Role::Body, Role::ParameterSet] {
        let of_role: Vec<&&Declared> = declared.iter().filter(|d| d.role == role).collect();
        for (i, d) in of_role.iter().enumerate() {
            let (id, part) = identifiers(d).remove(0);
            let earlier = of_role[..i].iter().find(|e| e.name != d.name && identifiers(e)[0].0 == id);
            if let Some(e) = earlier {
                errors.push(
                    ModelError::new(
                        format!(
                            "{} `{}` would make {part}`{id}`, the same as {} `{}`",
                            role.label(),
                            d.name,
                            role.label(),
                            e.name
                        ),
                        Some(d.span.clone()),
                    )
                    .hint(format!(
                        "rename one of them; {} names that differ only by `_` or by case become the same Rust name",
                        role.label()
                    )),
                );
            }
            if role == Role::ParameterSet && EMITTED_CONSTANTS.contains(&id.as_str()) {
                errors.push(
                    ModelError::new(
                        format!(
                            "parameter set `{}` would make {part}`{id}`, which the generated module already declares",
                            d.name
                        ),
                        Some(d.span.clone()),
                    )
                    .hint(format!("rename it; the generated module declares {}", EMITTED_CONSTANTS.join(", "))),
                );
            }
        }
    }
    // Local variables are bound by patterns, where the name of a constant or a prelude variant would match
    // that constant or variant instead.
    let set_constants: Vec<(String, &str)> =
        declared.iter().filter(|d| d.role == Role::ParameterSet).map(|d| (constant(d.name), d.name)).collect();
    for d in declared.iter().filter(|d| d.role.is_local()) {
        let what = d.role.label();
        let clash = if let Some((_, set)) = set_constants.iter().find(|(c, _)| c == d.name) {
            Some(format!("the constant of parameter set `{set}`"))
        } else if EMITTED_CONSTANTS.contains(&d.name) {
            Some("a constant of the generated module".to_string())
        } else if PRELUDE_VARIANTS.contains(&d.name) {
            Some("a variant of Rust's prelude".to_string())
        } else {
            None
        };
        if let Some(clash) = clash {
            errors.push(
                ModelError::new(
                    format!("{what} `{}` would be a local variable named like {clash}", d.name),
                    Some(d.span.clone()),
                )
                .hint(format!(
                    "rename it; {} becomes a local variable of the generated functions, and `{}` there means {clash}",
                    if d.role == Role::Input { "an input" } else { "a coordinate" },
                    d.name
                )),
            );
        }
    }
    for d in declared.iter().filter(|d| d.role == Role::Model) {
        if CRATE_NAMES.contains(&d.name) {
            errors.push(
                ModelError::new(
                    format!("model name `{}` is a name the generated crate already uses", d.name),
                    Some(d.span.clone()),
                )
                .hint(format!(
                    "rename the model (and its file); the generated crate's root uses {}",
                    CRATE_NAMES.join(", ")
                )),
            );
        }
    }
    errors
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(list: &[(Role, &'static str)]) -> Vec<Declared<'static>> {
        list.iter().enumerate().map(|(i, &(role, name))| Declared { role, name, span: i..i + 1 }).collect()
    }

    fn messages(list: &[(Role, &'static str)]) -> Vec<String> {
        check(&names(list)).into_iter().map(|e| e.message).collect()
    }

    #[test]
    fn conversions_follow_the_emitter() {
        assert_eq!(variant("leg_2"), "Leg2");
        assert_eq!(variant("link__one_"), "LinkOne");
        assert_eq!(constant("subject_180cm"), "SUBJECT_180CM");
    }

    #[test]
    fn keywords_are_caught_in_the_role_that_makes_them() {
        assert_eq!(messages(&[(Role::Parameter, "ref")]), ["parameter name `ref` is a Rust keyword"]);
        assert_eq!(
            messages(&[(Role::Body, "self")]),
            ["body `self` would make its enum variant `Self`, which is a Rust keyword"]
        );
        assert_eq!(
            messages(&[(Role::Coordinate { independent: true }, "o")]),
            ["coordinate `o` would make its rate's local variable `do`, which is a Rust keyword"]
        );
        // A body named `ref` becomes `Ref`, a set named `fn` the constant `FN`: both fine.
        assert!(messages(&[(Role::Body, "ref"), (Role::ParameterSet, "fn")]).is_empty());
        assert!(messages(&[(Role::Coordinate { independent: false }, "o")]).is_empty());
    }

    #[test]
    fn names_that_convert_to_one_identifier_clash() {
        assert_eq!(
            messages(&[(Role::Body, "leg_2"), (Role::Body, "leg2")]),
            ["body `leg2` would make its enum variant `Leg2`, the same as body `leg_2`"]
        );
        assert_eq!(messages(&[(Role::ParameterSet, "a"), (Role::ParameterSet, "A")]).len(), 1);
        assert_eq!(messages(&[(Role::ParameterSet, "dof")]).len(), 1);
        // A body and a set in different namespaces, and a body named after a function, do not clash.
        assert!(messages(&[(Role::Body, "mass_matrix"), (Role::ParameterSet, "mass_matrix")]).is_empty());
    }

    #[test]
    fn locals_named_like_constants_clash() {
        assert_eq!(messages(&[(Role::ParameterSet, "bench"), (Role::Input, "BENCH")]).len(), 1);
        assert_eq!(messages(&[(Role::Coordinate { independent: true }, "NQ")]).len(), 1);
        assert_eq!(messages(&[(Role::Input, "None")]).len(), 1);
        assert!(messages(&[(Role::Input, "bench"), (Role::ParameterSet, "bench")]).is_empty());
    }
}
