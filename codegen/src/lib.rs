//! The generator: model files in, equations of motion and Rust source out, with no file I/O.
//!
//! The data flows one way, one function per stage:
//!
//! ```text
//! model text ──parse_model──▶ Model ──closure──▶ loop closure (G, S, D; mobility)
//!     ──kinematics──▶ u_k, C_k, u̇_k ──efforts──▶ f_k
//!     ──assemble──▶ Equations (Q = Cᵀ f split into M, h, g, B; energies; ∂Q/∂q)   [simplified, canonical]
//!     ──regressor──▶ Y = ∂(M q̈ + h + g)/∂θ and the base parameters
//!     ──emit::module──▶ straight-line programs (CSE) as tokens, their statements as syntax trees
//!     ──render──▶ formatted source
//!     ──report──▶ the readable equations file
//! diff::compare reports a design change body by body, then entry by entry (symbolic where the closed forms are
//! expanded, numeric from the structured programs otherwise), with the torque impact along a reference motion.
//! ```
//!
//! Only `cas` names symbolica; every other module speaks [`expr::Expr`]. The `xtask` crate writes files.
//!
//! Without the default feature `cas`, only parsing and validation are built (`expr`, `syntax`,
//! `diagnostics`, `model`): that is what the fuzz target in `codegen/fuzz` links, with no CAS.

#[cfg(feature = "cas")]
pub mod cas;
#[cfg(feature = "cas")]
pub mod closure;
#[cfg(feature = "cas")]
pub mod derivative;
pub mod diagnostics;
#[cfg(feature = "cas")]
pub mod diff;
#[cfg(feature = "cas")]
pub mod efforts;
#[cfg(feature = "cas")]
pub mod emit;
#[cfg(feature = "cas")]
pub mod equations;
pub mod expr;
#[cfg(feature = "cas")]
pub mod figure;
#[cfg(feature = "cas")]
pub mod identification;
#[cfg(feature = "cas")]
pub mod kinematics;
pub mod model;
pub mod names;
#[cfg(feature = "cas")]
pub mod program;
#[cfg(feature = "cas")]
pub mod recursive;
#[cfg(feature = "cas")]
pub mod regressor;
#[cfg(feature = "cas")]
pub mod render;
#[cfg(feature = "cas")]
pub mod report;
#[cfg(feature = "cas")]
pub mod simplify;
#[cfg(feature = "cas")]
pub mod structured;
#[cfg(feature = "cas")]
pub mod structured_loops;
pub mod syntax;
#[cfg(feature = "cas")]
pub mod tree_derivatives;
pub mod urdf;

#[cfg(feature = "cas")]
use std::time::{Duration, Instant};

pub use diagnostics::{ModelError, ModelErrors};
pub use model::{parse_model, Model};

#[cfg(feature = "cas")]
/// The contents of the files generated for one model, with how long each stage took.
#[derive(Clone, Debug)]
pub struct Generated {
    pub name: String,
    /// The Rust module, for `generated/src/models/<name>.rs`.
    pub rust: String,
    /// The equations file, for `generated/equations/<name>.md`.
    pub equations: String,
    /// The picture of the mechanism at its reference pose, for `generated/figures/<name>.svg`.
    pub figure: String,
    /// (stage, duration), in pipeline order.
    pub timings: Vec<(&'static str, Duration)>,
    /// (function, operation count), in emission order.
    pub costs: Vec<(String, program::Cost)>,
}

#[cfg(feature = "cas")]
/// Everything the derivation of one model produces, before emission.
#[derive(Clone, Debug)]
pub struct Derivation {
    pub closure: closure::Closure,
    pub kinematics: Vec<kinematics::BodyKinematics>,
    pub efforts: Vec<Vec<expr::Expr>>,
    pub equations: equations::Equations,
    /// The inertial regressor, or why the model has none.
    pub regressor: Result<regressor::Regressor, String>,
    pub timings: Vec<(&'static str, Duration)>,
}

#[cfg(feature = "cas")]
/// Derives the equations of one validated model: closure, kinematics, efforts, Cᵀ f split into M, h, g, B.
pub fn derive(model: &Model) -> Result<Derivation, ModelError> {
    let mut timings = Vec::new();
    let mut clock = Instant::now();
    let mut lap = |stage: &'static str, timings: &mut Vec<(&'static str, Duration)>| {
        timings.push((stage, clock.elapsed()));
        clock = Instant::now();
    };
    let closure = closure::closure(model)?;
    lap("closure", &mut timings);
    let kinematics = kinematics::kinematics(model, &closure)?;
    lap("kinematics", &mut timings);
    let efforts = efforts::efforts(model, &kinematics);
    lap("efforts", &mut timings);
    let equations = equations::assemble(model, &closure, &kinematics, &efforts)?;
    lap("equations", &mut timings);
    let regressor = regressor::regressor(model, &closure, &equations.generalized_forces);
    lap("regressor", &mut timings);
    Ok(Derivation { closure, kinematics, efforts, equations, regressor, timings })
}

#[cfg(feature = "cas")]
/// The most coordinates a body's pose may depend on for the closed forms to be expanded. Expanded forms
/// multiply every product out, so they grow exponentially along a chain: a body six joints down a spatial chain
/// already has tens of thousands of terms. A model with loops is expanded under the same limit and only when its
/// symbolic closure can name its intermediates (at most `closure::SYMBOLIC_LIMIT` dependent coordinates).
pub const EXPANSION_LIMIT: usize = 4;

#[cfg(feature = "cas")]
/// Why the closed forms of `model` are not expanded, or `None` when they are.
pub fn not_expanded(model: &Model) -> Option<String> {
    let nd = model.dependent_coordinates().len();
    if nd > closure::SYMBOLIC_LIMIT {
        return Some(format!("the model has {nd} dependent coordinates, more than the {} of the symbolic closure; its loops are closed at run time", closure::SYMBOLIC_LIMIT));
    }
    model.bodies.iter().find_map(|b| {
        let mut coords = std::collections::BTreeSet::new();
        let mut note = |s: expr::Sym| {
            if let expr::Sym::Coord(i) = s {
                coords.insert(i);
            }
        };
        b.rotation.iter().flatten().chain(&b.position).for_each(|e| e.visit_syms(&mut note));
        (coords.len() > EXPANSION_LIMIT).then(|| {
            format!("the pose of body `{}` depends on {} coordinates, more than the {EXPANSION_LIMIT} up to which the closed forms are expanded", b.name, coords.len())
        })
    })
}

#[cfg(feature = "cas")]
/// Derives and emits one validated model. Errors found by the derivation name the model file.
///
/// The closed forms are derived when the model is small enough ([`not_expanded`]), the structured MMM
/// programs when it has no loops; each function is emitted from the cheaper of the two.
pub fn generate(model: &Model) -> Result<Generated, ModelError> {
    let why = not_expanded(model);
    let (derivation, mut timings) = match why {
        None => {
            let d = derive(model)?;
            let t = d.timings.clone();
            (Some(d), t)
        }
        Some(_) => (None, Vec::new()),
    };
    let mut clock = Instant::now();
    let mut lap = |stage: &'static str, timings: &mut Vec<(&'static str, Duration)>| {
        timings.push((stage, clock.elapsed()));
        clock = Instant::now();
    };
    // A loop model that is expanded keeps its closed forms: the structured loop form is cheaper for a few of the
    // four-bars' functions, but in f32 its bias of `exo_four_bar_full` is off by 6e-4 (tests/tests/precision.rs),
    // where the closed forms, whose cancellations are symbolic, stay within 2e-5.
    let mut structured = match (&derivation, model.constraints.is_empty()) {
        (Some(_), false) => None,
        _ => structured::structured(model),
    };
    // A loop model that is not expanded still needs Φ and Φ_d (constraint functions) and its checks.
    let checked = match (&derivation, model.constraints.is_empty()) {
        (None, false) => Some(closure::checked(model)?),
        _ => None,
    };
    if let Some(s) = &mut structured {
        s.closure = checked.clone();
        // A loop model's derivatives follow its constraints (`derivative::loop_ratios`).
        derivative::extend(model, s);
    } else if derivation.is_none() && !model.constraints.is_empty() {
        return Err(ModelError::new(
            format!(
                "the constraints do not fall into loops of at most {} dependent coordinates with as many equations each",
                structured_loops::LOOP_LIMIT
            ),
            model.constraints.first().map(|c| c.span.clone()),
        )
        .hint("two equations are in one loop when they share a dependent coordinate; split a larger loop by choosing more independent coordinates"));
    }
    lap("structured", &mut timings);
    let (items, bodies, functions) = emit::module(model, derivation.as_ref(), structured.as_ref());
    lap("emission", &mut timings);
    let doc = vec![
        format!("Dynamics of `{}`: {}", model.name, model.description),
        String::new(),
        format!("Generated from `{}`; the equations are in `generated/equations/{}.md`.", model.file, model.name),
        "Convention: M(q) q̈ + h(q, q̇) + g(q) = B(q) τ.".to_string(),
    ];
    let rust = render::rust_file(&model.file, &doc, items, bodies).map_err(ModelError::internal)?;
    let equations = report::equations_file(
        model,
        derivation.as_ref(),
        structured.as_ref(),
        checked.as_ref(),
        why.as_deref().unwrap_or(""),
        &functions,
    );
    let figure = figure::figure(model, derivation.as_ref().map(|d| &d.closure).or(checked.as_ref()));
    lap("rendering", &mut timings);
    Ok(Generated {
        name: model.name.clone(),
        rust,
        equations,
        figure,
        timings,
        costs: functions.iter().map(|f| (f.name.clone(), f.cost)).collect(),
    })
}

#[cfg(feature = "cas")]
/// The `generated/src/models.rs` file: every model module, in name order, and the `for_each_model!` macro that
/// lists the same models for the crates that handle every model alike (`benchmarks`, `simulate`).
///
/// The macro calls `$callback!(name { loops: .., coordinates: [..], velocities: [..] })` once per model, in name
/// order: `loops` says whether the model has loop constraints, `coordinates` names the coordinates of `q` and
/// `velocities` the independent ones, as string literals, so that a callback can select models by their shape
/// with literal patterns (simulate's plants take the models whose independent coordinates are q1 and q4). An
/// error only for a bug of the emitter (`render::rust_file`).
pub fn models_index(models: &[&Model]) -> Result<String, String> {
    let mut models = models.to_vec();
    models.sort_by(|a, b| a.name.cmp(&b.name));
    let mods: Vec<proc_macro2::Ident> = models.iter().map(|m| quote::format_ident!("{}", m.name)).collect();
    let calls = models.iter().zip(&mods).map(|(m, module)| {
        let loops = !m.constraints.is_empty();
        let coordinates = m.coordinates.iter().map(|c| c.name.as_str());
        let velocities = m.coordinates.iter().filter(|c| c.independent).map(|c| c.name.as_str());
        quote::quote! {
            $callback!(#module { loops: #loops, coordinates: [#(#coordinates),*], velocities: [#(#velocities),*] });
        }
    });
    let items = quote::quote! {
        #(pub mod #mods;)*

        /// Calls `$callback!(model { loops: bool, coordinates: [..], velocities: [..] })` for every generated
        /// model, in name order: `loops` says whether it has loop constraints, `coordinates` names the
        /// coordinates of `q` and `velocities` the independent ones (string literals). A new model file joins
        /// the list at the next `cargo xtask gen`.
        #[macro_export]
        macro_rules! for_each_model {
            ($callback:ident) => {
                #(#calls)*
            };
        }
    };
    render::rust_file(
        "models/*.toml",
        &["The generated model modules, one per file in `models/`.".to_string()],
        items,
        Vec::new(),
    )
}
