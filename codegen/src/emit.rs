//! Programs to Rust: the only module that builds Rust syntax. It emits one module per model: constants, the
//! `Params` struct and parameter sets, and straight-line dynamics functions, as tokens from `quote!`, with the
//! bodies' statements as syntax trees (`ast`) that `render` splices in.

use std::collections::BTreeMap;

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

use crate::closure::Closure;
use crate::expr::{Expr, Rational, Sym};
use crate::model::Model;
use crate::program::{Cost, Leaf, Node, Program};
use crate::regressor::Regressor;
use crate::simplify::{collect, simplify};
use crate::structured::Structured;
use crate::Derivation;

/// The names the emitted code gives to the model's symbols.
pub struct Names<'a> {
    model: &'a Model,
}

impl Names<'_> {
    fn coord(&self, i: usize) -> Ident {
        format_ident!("{}", self.model.coordinates[i].name)
    }

    fn vel(&self, k: usize) -> Ident {
        format_ident!("d{}", self.model.velocity_coordinate(k).name)
    }

    fn acc(&self, k: usize) -> Ident {
        format_ident!("dd{}", self.model.velocity_coordinate(k).name)
    }

    fn sym(&self, s: Sym) -> syn::Expr {
        match s {
            Sym::Param(i) => ast::field("p", &ast::ident(&self.model.parameters[i].name)),
            Sym::Coord(i) => ast::name(&self.coord(i)),
            Sym::Vel(i) => ast::name(&self.vel(i)),
            Sym::Acc(i) => ast::name(&self.acc(i)),
            Sym::Input(i) => ast::path(&[&self.model.torques[i].name]),
            Sym::Aux(_) => panic!("loop determinants are substituted before emission"),
        }
    }
}

use quote::ToTokens;

mod ast;
mod composed;
pub mod forward_mode;
mod fused;
mod loops;
mod scopes;
mod trig;

/// Precedence of an emitted expression: 1 sum, 2 product, 3 atom.
struct Emitter<'a> {
    program: &'a Program,
    names: &'a Names<'a>,
    bound: Vec<Option<Ident>>,
    angle_names: Vec<(Ident, Ident)>,
    /// The literal sine and cosine of each constant angle.
    constant_angles: Vec<Option<(f64, f64)>>,
    /// For a sum of more than [`MAX_TERMS`] operands: the temporaries holding its partial sums.
    partial: Vec<Option<Vec<Ident>>>,
    /// Whether the body calls `fma` (bound to `T::fmuladd`) or reads `zero` (bound to `T::lit(0.0)`), short names
    /// that keep a large module's many multiply-adds and structural zeros readable.
    uses_fma: std::cell::Cell<bool>,
    uses_zero: std::cell::Cell<bool>,
}

/// The most operands one emitted sum has; a longer sum is split into partial sums bound to temporaries.
const MAX_TERMS: usize = 16;
/// The most leaves (symbols, numbers and temporaries) one emitted expression reads; a larger subexpression is
/// bound to a temporary, so that no statement is so long or deeply nested that rustc needs more than its
/// default stack (style guide, "Bounded output").
const MAX_SIZE: usize = 48;

impl Emitter<'_> {
    fn expr(&self, n: usize) -> (syn::Expr, u8) {
        if let Some(id) = &self.bound[n] {
            return (ast::name(id), 3);
        }
        self.inline(n)
    }

    fn at(&self, n: usize, min: u8) -> syn::Expr {
        let (t, p) = self.expr(n);
        if p < min {
            ast::paren(t)
        } else {
            t
        }
    }

    fn inline(&self, n: usize) -> (syn::Expr, u8) {
        // A long sum already split into partial sums is the sum of those.
        if let Some((first, rest)) = self.partial[n].as_deref().and_then(<[Ident]>::split_first) {
            return (ast::sum(first, rest.iter()), 1);
        }
        match &self.program.nodes[n] {
            Node::Leaf(Leaf::Sym(s)) => (self.names.sym(*s), 3),
            Node::Leaf(Leaf::Sin(k)) => match self.constant_angles[*k] {
                Some((s, _)) => (trig::float_literal(s), 3),
                None => (ast::name(&self.angle_names[*k].0), 3),
            },
            Node::Leaf(Leaf::Cos(k)) => match self.constant_angles[*k] {
                Some((_, c)) => (trig::float_literal(c), 3),
                None => (ast::name(&self.angle_names[*k].1), 3),
            },
            Node::Num(r) if r.is_zero() => {
                self.uses_zero.set(true);
                (ast::path(&["zero"]), 3)
            }
            Node::Num(r) => (trig::float_literal(r.to_f64()), 3),
            Node::Add(ops) => self.fused_sum(ops),
            Node::Mul(a, b) => (ast::mul(self.at(*a, 2), self.at(*b, 3)), 2),
            Node::Scale(r, a) => {
                if *r == Rational::int(-1) {
                    (ast::neg(self.at(*a, 3)), 2)
                } else {
                    (ast::mul(trig::float_literal(r.to_f64()), self.at(*a, 3)), 2)
                }
            }
            // The base is bound to a temporary (`pow_bases`), so each factor is that name.
            Node::Pow(a, k) => ((1..*k).fold(self.at(*a, 3), |out, _| ast::mul(out, self.at(*a, 3))), 2),
            Node::Recip(a) => (ast::div(ast::lit(1.0), self.at(*a, 3)), 2),
        }
    }
}

/// A straight-line function body computing `outputs`: the `let` bindings and the output tokens.
pub struct Body {
    /// The statements, as syntax trees (`ast`).
    pub lets: Vec<syn::Stmt>,
    pub outputs: Vec<TokenStream>,
    pub cost: Cost,
    pub reads: Vec<Sym>,
}

/// Turns expressions into a straight-line body with common subexpressions bound once. The closure's
/// auxiliary symbols are replaced by their (collected) definitions, which the CSE then computes once.
pub fn straight_line(model: &Model, closure: &Closure, outputs: &[Expr]) -> Body {
    program_body(model, &expanded_program(closure, outputs))
}

/// The program of expanded outputs: collected, with the closure's intermediates substituted.
pub fn expanded_program(closure: &Closure, outputs: &[Expr]) -> Program {
    let collected: Vec<Expr> = outputs.iter().map(|e| closure.expand_aux(&collect(e), &collect)).collect();
    Program::new(&collected)
}

/// Turns a program into a straight-line body: every live node used more than once is bound to a temporary.
pub fn program_body(model: &Model, program: &Program) -> Body {
    body_of(model, program, None)
}

/// [`program_body`] for a function that writes its outputs through references instead of returning them:
/// output k is assigned to `destination(k)` as soon as its node is computed, so that no value waits in a
/// register or on the stack for the end of the function (the body's `outputs` are empty). For a long program
/// whose outputs are ready one by one, such as `linearisation_vectors`' bodies and joints, this keeps the
/// register pressure of the values that are done out of the rest of the function.
pub fn program_body_into(model: &Model, program: &Program, destination: &dyn Fn(usize) -> syn::Expr) -> Body {
    body_of(model, program, Some(destination))
}

fn body_of(model: &Model, program: &Program, destination: Option<&dyn Fn(usize) -> syn::Expr>) -> Body {
    let names = Names { model };
    let uses = program.uses();
    let live = program.live();
    let bound: Vec<Option<Ident>> = vec![None; program.nodes.len()];
    let mut angle_names = Vec::new();
    for (k, &arg) in program.angles.iter().enumerate() {
        let (s, c) = match &program.nodes[arg] {
            Node::Leaf(Leaf::Sym(Sym::Coord(i))) => {
                let n = &model.coordinates[*i].name;
                (format_ident!("s_{}", n), format_ident!("c_{}", n))
            }
            _ => (format_ident!("s_{}", k), format_ident!("c_{}", k)),
        };
        angle_names.push((s, c));
    }
    let constant_angles = trig::constant_angles(program);
    let partial = vec![None; program.nodes.len()];
    let mut emitter = Emitter {
        program,
        names: &names,
        bound,
        angle_names,
        constant_angles,
        partial,
        uses_fma: std::cell::Cell::new(false),
        uses_zero: std::cell::Cell::new(false),
    };
    // How many leaves each node's inline expression reads (a bound node reads as one).
    let mut size = vec![1usize; program.nodes.len()];
    let mut lets: Vec<syn::Stmt> = Vec::new();
    // Constant angles need no call; the function's own coordinates are evaluated together, first.
    let used_angles: Vec<usize> =
        program.used_angles().into_iter().filter(|&k| emitter.constant_angles[k].is_none()).collect();
    let mut sin_used = vec![false; program.angles.len()];
    let mut cos_used = vec![false; program.angles.len()];
    for &n in &live {
        match program.nodes[n] {
            Node::Leaf(Leaf::Sin(k)) => sin_used[k] = true,
            Node::Leaf(Leaf::Cos(k)) => cos_used[k] = true,
            _ => {}
        }
    }
    let mut pow_bases = vec![false; program.nodes.len()];
    for &m in &live {
        if let Node::Pow(b, _) = program.nodes[m] {
            pow_bases[b] = true;
        }
    }
    let mut next_temp = 0;
    let mut emitted_angles = vec![false; program.angles.len()];
    // Where outputs are written through references, each node's output positions.
    let mut stored: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    if destination.is_some() {
        for (k, &o) in program.outputs.iter().enumerate() {
            stored.entry(o).or_default().push(k);
        }
    }
    if let Some(batch) = trig::batched_angles(program, &used_angles) {
        let args: Vec<syn::Expr> = batch.iter().map(|&k| emitter.at(program.angles[k], 1)).collect();
        lets.push(trig::batch_call(&batch, args, &emitter.angle_names, &sin_used, &cos_used));
        batch.iter().for_each(|&k| emitted_angles[k] = true);
    }
    let mut temp = |lets: &mut Vec<syn::Stmt>, t: syn::Expr| {
        let id = Ident::new(&format!("t{next_temp}"), Span::call_site());
        next_temp += 1;
        lets.push(ast::local(ast::bind(&id), t));
        id
    };
    for &n in &live {
        let node = &program.nodes[n];
        let trivial = matches!(node, Node::Leaf(_) | Node::Num(_));
        // A long sum becomes partial sums of at most MAX_TERMS operands, level by level.
        if let Node::Add(ops) = node {
            if ops.len() > MAX_TERMS {
                let mut parts: Vec<Ident> = ops
                    .chunks(MAX_TERMS)
                    .map(|c| emitter.fused_sum(c).0)
                    .collect::<Vec<_>>()
                    .into_iter()
                    .map(|t| temp(&mut lets, t))
                    .collect();
                while parts.len() > MAX_TERMS {
                    let sums: Vec<syn::Expr> = parts
                        .chunks(MAX_TERMS)
                        .filter_map(|c| c.split_first().map(|(first, rest)| ast::sum(first, rest.iter())))
                        .collect();
                    parts = sums.into_iter().map(|t| temp(&mut lets, t)).collect();
                }
                emitter.partial[n] = Some(parts);
            }
        }
        size[n] = match node {
            Node::Leaf(_) | Node::Num(_) => 1,
            Node::Add(_) if emitter.partial[n].is_some() => emitter.partial[n].as_ref().map_or(1, Vec::len),
            Node::Add(ops) => ops.iter().map(|(_, i)| size[*i]).sum(),
            Node::Mul(a, b) => size[*a] + size[*b],
            Node::Scale(_, a) | Node::Recip(a) => size[*a] + 1,
            Node::Pow(a, k) => size[*a] * *k as usize,
        };
        // Bases of powers are bound so that `x * x` does not compute `x` twice.
        let pow_base = pow_bases[n];
        let angle_arg = program.angles.contains(&n);
        // An output read once is the function's result itself, so its size is bounded by its operands'.
        let large = size[n] > MAX_SIZE && !(uses[n] == 1 && program.outputs.contains(&n));
        if !trivial && (uses[n] > 1 || pow_base || angle_arg || large) {
            let (t, _) = emitter.inline(n);
            let id = temp(&mut lets, t);
            emitter.bound[n] = Some(id);
            size[n] = 1;
        }
        // Emit each used angle's sine and cosine right after its argument is available.
        for &k in &used_angles {
            if !emitted_angles[k] && program.angles[k] <= n {
                emitted_angles[k] = true;
                let (s, c) = &emitter.angle_names[k];
                let (s, c) = (
                    if sin_used[k] { ast::bind(s) } else { ast::wild() },
                    if cos_used[k] { ast::bind(c) } else { ast::wild() },
                );
                let arg = emitter.at(program.angles[k], 1);
                lets.push(ast::local(ast::tuple(vec![s, c]), ast::call(ast::path(&["crate", "sin_cos"]), vec![arg])));
            }
        }
        if let (Some(destination), Some(positions)) = (destination, stored.get(&n)) {
            for &k in positions {
                let value = match emitter.expr(n).0 {
                    syn::Expr::Paren(inner) => *inner.expr,
                    value => value,
                };
                lets.push(ast::assign(destination(k), value));
            }
        }
    }
    let outputs: Vec<syn::Expr> = match destination {
        Some(_) => Vec::new(),
        None => program.outputs.iter().map(|&o| emitter.at(o, 1)).collect(),
    };
    // The short names are bound before the bounded scopes, which hand on only values of type T.
    let mut prelude = Vec::new();
    if emitter.uses_fma.get() {
        prelude.push(ast::local(ast::bind(&ast::ident("fma")), ast::path(&["T", "fmuladd"])));
    }
    if emitter.uses_zero.get() {
        prelude.push(ast::local(ast::bind(&ast::ident("zero")), ast::lit(0.0)));
    }
    prelude.extend(scopes::bounded(lets, &outputs));
    let outputs = outputs.iter().map(ToTokens::to_token_stream).collect();
    Body { lets: prelude, outputs, cost: program.cost(), reads: program.inputs() }
}

fn cost_doc(c: &Cost) -> String {
    format!(
        " Cost: {} additions, {} multiplications, {} divisions, {} sin_cos calls ({} operations).",
        c.adds,
        c.muls,
        c.divs,
        c.trig,
        c.total()
    )
}

/// The bindings of the arguments a body reads: coordinates, rates, accelerations and inputs. `args` names
/// the function's arguments; an argument the body does not read is consumed with `let _ = ..;`.
fn bindings(model: &Model, reads: &[Sym], args: &TokenStream) -> TokenStream {
    let nq = model.nq();
    let arg_text = args.to_string();
    let takes = |name: &str| arg_text.split(',').any(|a| a.trim().starts_with(&format!("{name} :")));
    let n = model.dof();
    let names = Names { model };
    let pattern = |f: &dyn Fn(usize) -> Option<Ident>, count: usize| -> TokenStream {
        let items = (0..count).map(|i| match f(i) {
            Some(id) => id.to_token_stream(),
            None => quote!(_),
        });
        quote!([[#(#items),*]])
    };
    let mut out = TokenStream::new();
    let has = |s: Sym| reads.contains(&s);
    let mut bind = |arg: &str, count: usize, sym: &dyn Fn(usize) -> Sym, id: &dyn Fn(usize) -> Ident| {
        let ident = format_ident!("{}", arg);
        if (0..count).any(|i| has(sym(i))) {
            let p = pattern(&|i| has(sym(i)).then(|| id(i)), count);
            out.extend(quote!(let #p = #ident.data.0;));
        } else if takes(arg) {
            out.extend(quote!(let _ = #ident;));
        }
    };
    bind("q", nq, &Sym::Coord, &|i| names.coord(i));
    bind("qd", n, &Sym::Vel, &|i| names.vel(i));
    bind("qdd", n, &Sym::Acc, &|i| names.acc(i));
    bind("tau", model.inputs(), &Sym::Input, &|i| format_ident!("{}", model.torques[i].name));
    if !reads.iter().any(|s| matches!(s, Sym::Param(_))) {
        out.extend(quote!(let _ = p;));
    }
    out
}

/// Straight-line tokens solving `m x = rhs` by M = L D Lᵀ (L unit lower triangular, D diagonal and positive
/// exactly when M is positive definite) for an n × n `m` and an n-vector `rhs` in scope, evaluating to
/// `Result<SVector, DynamicsError>`. Unrolled, every entry lives in a register or a stack slot of its own, and
/// the factorisation needs no square root (libm's is an SSE instruction that stalls next to AVX code).
fn cholesky_solve(n: usize) -> TokenStream {
    let m = |r: usize, c: usize| format_ident!("m_{}_{}", r.min(c), r.max(c));
    let l = |i: usize, k: usize| format_ident!("l_{i}_{k}");
    let w = |i: usize, k: usize| format_ident!("w_{i}_{k}");
    let d = |j: usize| format_ident!("d_{j}");
    let inv = |j: usize| format_ident!("inv_{j}");
    let mut out = TokenStream::new();
    // Column-major storage: column c holds M[0][c], M[1][c], ...; only the upper triangle is read.
    let columns = (0..n).map(|c| {
        let rows = (0..n).map(|r| if r <= c { m(r, c).into_token_stream() } else { quote!(_) });
        quote!([#(#rows),*])
    });
    let rhs_names: Vec<Ident> = (0..n).map(|i| format_ident!("b_{i}")).collect();
    out.extend(quote! {
        if !(m.iter().all(|x| x.is_finite()) && rhs.iter().all(|x| x.is_finite())) {
            return Err(crate::DynamicsError::NonFinite);
        }
        let [#(#columns),*] = m.data.0;
        let [[#(#rhs_names),*]] = rhs.data.0;
    });
    for j in 0..n {
        // d_j = m_jj − Σ l_jk (l_jk d_k), and w_ij = l_ij d_j = m_ij − Σ w_ik l_jk.
        let (mjj, dj, ij) = (m(j, j), d(j), inv(j));
        let squares = (0..j).map(|k| {
            let (a, b) = (l(j, k), w(j, k));
            quote!(- #a * #b)
        });
        out.extend(quote! {
            let #dj = #mjj #(#squares)*;
            // A NaN pivot compares as unordered and is rejected too.
            if #dj.partial_cmp(&T::zero()) != Some(core::cmp::Ordering::Greater) {
                return Err(crate::DynamicsError::NotPositiveDefinite);
            }
            let #ij = T::lit(1.0) / #dj;
        });
        for i in j + 1..n {
            let (mij, wij, lij) = (m(i, j), w(i, j), l(i, j));
            let products = (0..j).map(|k| {
                let (a, b) = (w(i, k), l(j, k));
                quote!(- #a * #b)
            });
            out.extend(quote! {
                let #wij = #mij #(#products)*;
                let #lij = #wij * #ij;
            });
        }
    }
    // L z = b, y = D⁻¹ z, then Lᵀ x = y.
    for (i, b) in rhs_names.iter().enumerate() {
        let (z, y, ii) = (format_ident!("z_{i}"), format_ident!("y_{i}"), inv(i));
        let terms = (0..i).map(|k| {
            let (a, zk) = (l(i, k), format_ident!("z_{k}"));
            quote!(- #a * #zk)
        });
        out.extend(quote! {
            let #z = #b #(#terms)*;
            let #y = #z * #ii;
        });
    }
    for i in (0..n).rev() {
        let (x, y) = (format_ident!("x_{i}"), format_ident!("y_{i}"));
        // From the entry solved first, so that only the last term waits on x_(i+1).
        let terms = (i + 1..n).rev().map(|k| {
            let (a, xk) = (l(k, i), format_ident!("x_{k}"));
            quote!(- #a * #xk)
        });
        out.extend(quote!(let #x = #y #(#terms)*;));
    }
    let xs = (0..n).map(|i| format_ident!("x_{i}"));
    out.extend(quote! {
        let x = nalgebra::SVector::from_data(nalgebra::ArrayStorage([[#(#xs),*]]));
        if x.iter().all(|v| v.is_finite()) {
            Ok(x)
        } else {
            Err(crate::DynamicsError::NonFinite)
        }
    });
    out
}

/// Column-major storage tokens for a rows × cols matrix whose entries are given row by row.
fn storage(entries: &[TokenStream], rows: usize, cols: usize) -> TokenStream {
    let columns = (0..cols).map(|c| {
        let col = (0..rows).map(|r| entries[r * cols + c].clone());
        quote!([#(#col),*])
    });
    quote!(nalgebra::ArrayStorage([#(#columns),*]))
}

/// The form an emitted function was built from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    /// The fully expanded, simplified closed forms of the equations file.
    Expanded,
    /// The MMM's structure kept: u_k, C_k and f_k as intermediates, Cᵀ f summed body by body.
    Structured,
    /// Cᵀ f and Cᵀ diag(m, I) C regrouped joint by joint over a tree (composite bodies), for tree-form models.
    Recursive,
    /// B τ − h − g assembled from the closed forms of h, g and B in one program (`mass_matrix_and_rhs`).
    ExpandedParts,
    /// Calls of the module's other functions (named here), e.g. `mass_matrix_and_rhs` as a call of
    /// `mass_matrix_bias_gravity` and B τ − h − g from its outputs (`emit::composed`).
    Composed(&'static str),
}

impl Form {
    pub fn label(self) -> &'static str {
        match self {
            Form::Expanded => "expanded",
            Form::Structured => "structured",
            Form::Recursive => "recursive",
            Form::ExpandedParts => "expanded M, h, g",
            Form::Composed(on) => on,
        }
    }
}

/// One emitted function with its cost and form, for the report; `alternatives` are the costs of the forms
/// that were built but not chosen.
pub struct Function {
    pub name: String,
    pub cost: Cost,
    pub form: Form,
    pub alternatives: Vec<(Form, Cost)>,
}

/// A base parameter's readable definition, e.g. `i1 + i3 + l1^2*m1`.
pub fn base_name(model: &Model, reg: &Regressor, b: &crate::regressor::BaseParameter) -> String {
    let e =
        simplify(vec![Expr::sum(b.members.iter().map(|(j, c)| c.clone().mul(Expr::sym(Sym::Param(reg.theta[*j])))))])
            .remove(0);
    crate::simplify::pretty(&collect(&e), &|s| model.sym_name(s))
}

fn is_identity(b: &[Vec<Expr>]) -> bool {
    b.iter().enumerate().all(|(i, row)| {
        row.len() == b.len() && row.iter().enumerate().all(|(j, e)| if i == j { e.is_one() } else { e.is_zero() })
    })
}

/// The whole module of a model: its tokens, with a placeholder (`render::placeholder_statement`) where each straight-line
/// body goes, the bodies' statements as syntax trees, and the cost of each function.
///
/// `expanded` is the derivation of the closed forms, when the model is small enough to expand, and
/// `structured` the MMM programs, when the model has no loops. Each function that both can compute is emitted
/// from the one with fewer operations (the closed form on a tie).
pub fn module(
    model: &Model,
    expanded: Option<&Derivation>,
    structured: Option<&Structured>,
) -> (TokenStream, Vec<Vec<syn::Stmt>>, Vec<Function>) {
    let n = model.dof();
    let nq = model.nq();
    let dependent = model.dependent_coordinates();
    let nc = dependent.len();
    let nu = model.inputs();
    let nv: usize = model.bodies.iter().map(|b| b.motion.lambda()).sum();
    let functions = std::cell::RefCell::new(Vec::new());
    let items = std::cell::RefCell::new(TokenStream::new());
    // The statements of the straight-line bodies, built as syntax trees rather than tokens (`ast`).
    let bodies = std::cell::RefCell::new(Vec::new());

    let coord_names = model.coordinates.iter().map(|c| c.name.as_str());
    let input_names = model.torques.iter().map(|t| t.name.as_str());
    let body_names = model.bodies.iter().map(|b| b.name.as_str());
    let nb = Literal::usize_unsuffixed(model.bodies.len());
    let (n_lit, nu_lit, nv_lit) =
        (Literal::usize_unsuffixed(n), Literal::usize_unsuffixed(nu), Literal::usize_unsuffixed(nv));
    let (nq_lit, nc_lit) = (Literal::usize_unsuffixed(nq), Literal::usize_unsuffixed(nc));
    let dependent_names = dependent.iter().map(|&i| model.coordinates[i].name.as_str());
    let independent_names = model.independent().into_iter().map(|i| model.coordinates[i].name.clone());
    items.borrow_mut().extend(quote! {
        /// The number of degrees of freedom: the length of `qd` and `qdd`.
        pub const DOF: usize = #n_lit;
        /// The number of coordinates in `q`.
        pub const NQ: usize = #nq_lit;
        /// The number of dependent coordinates, fixed by the loop-closure constraints.
        pub const NC: usize = #nc_lit;
        /// The number of inputs: the length of `tau`.
        pub const NU: usize = #nu_lit;
        /// The number of redundant velocities: the rows of the stacked coupling matrix (Σ λ_k).
        pub const NV: usize = #nv_lit;
        /// The coordinates of `q`, in order.
        pub const COORDINATES: [&str; NQ] = [#(#coord_names),*];
        /// The coordinates whose rates form `qd`, in order.
        pub const VELOCITIES: [&str; DOF] = [#(#independent_names),*];
        /// The dependent coordinates of `q`, in order.
        pub const DEPENDENT: [&str; NC] = [#(#dependent_names),*];
        /// The inputs of `tau`, in order.
        pub const INPUTS: [&str; NU] = [#(#input_names),*];
        /// The bodies, in the order of the coupling matrix's row blocks.
        pub const BODIES: [&str; #nb] = [#(#body_names),*];
    });

    let fields = model.parameters.iter().map(|p| {
        let id = format_ident!("{}", p.name);
        let doc = format!(" {} [{}].", if p.meaning.is_empty() { &p.name } else { &p.meaning }, p.unit);
        quote!(#[doc = #doc] pub #id: T,)
    });
    let casts = model.parameters.iter().map(|p| {
        let id = format_ident!("{}", p.name);
        quote!(#id: T::lit(self.#id),)
    });
    let maps = model.parameters.iter().map(|p| {
        let id = format_ident!("{}", p.name);
        quote!(#id: f(self.#id),)
    });
    items.borrow_mut().extend(quote! {
        /// The model's parameters, one field per declared parameter; `T` is `f64` or `f32`.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Params<T = f64> { #(#fields)* }

        impl Params<f64> {
            /// The same parameters in another precision, e.g. `SUBJECT.cast::<f32>()` for an f32 controller.
            pub fn cast<T: crate::Number>(&self) -> Params<T> {
                Params { #(#casts)* }
            }
        }

        impl<T: Copy> Params<T> {
            /// The same parameters with `f` applied to each, e.g. `p.map(generated::Dual::constant)` to evaluate
            /// a function in dual numbers.
            pub fn map<U>(&self, f: impl Fn(T) -> U) -> Params<U> {
                Params { #(#maps)* }
            }
        }
    });
    let mut set_idents = Vec::new();
    for s in &model.parameter_sets {
        let id = format_ident!("{}", crate::names::constant(&s.name));
        let values = model.parameters.iter().zip(&s.values).map(|(p, v)| {
            let f = format_ident!("{}", p.name);
            let lit = Literal::f64_unsuffixed(*v);
            quote!(#f: #lit,)
        });
        let doc = format!(" Parameter set `{}`: {}.", s.name, s.description.trim_end_matches('.'));
        items.borrow_mut().extend(quote!(#[doc = #doc] pub const #id: Params = Params { #(#values)* };));
        set_idents.push((s.name.clone(), id));
    }
    let ns = Literal::usize_unsuffixed(set_idents.len());
    let sets = set_idents.iter().map(|(name, id)| quote!((#name, #id)));
    items.borrow_mut().extend(quote! {
        /// Every declared parameter set, by name.
        pub const PARAMETER_SETS: [(&str, Params); #ns] = [#(#sets),*];
    });

    let empty_closure = Closure::default();
    let closure =
        expanded.map(|d| &d.closure).or(structured.and_then(|s| s.closure.as_ref())).unwrap_or(&empty_closure);
    // Writes one function with its doc comment, whose last line gives its cost, how it was built (`built`) and
    // the counts of the forms not chosen, and records it for the report.
    let push_function = |name: &str,
                         doc: &str,
                         args: &TokenStream,
                         ret: TokenStream,
                         body: TokenStream,
                         (cost, form, built): (Cost, Form, String),
                         alternatives: Vec<(Form, Cost)>| {
        let doc = format!(" {doc}");
        let others: Vec<String> =
            alternatives.iter().map(|(f, c)| format!("{} with the {} form", c.total(), f.label())).collect();
        let cost_text = if others.is_empty() {
            format!("{} {built}.", cost_doc(&cost))
        } else {
            format!("{} {built} ({}).", cost_doc(&cost), others.join(", "))
        };
        let id = format_ident!("{}", name);
        // A function that writes its results through references returns nothing.
        let ret = if ret.is_empty() { quote!() } else { quote!(-> #ret) };
        items.borrow_mut().extend(quote! {
            #[doc = #doc]
            #[doc = ""]
            #[doc = #cost_text]
            #[inline]
            pub fn #id<T: crate::Number>(#args) #ret { #body }
        });
        functions.borrow_mut().push(Function { name: name.to_string(), cost, form, alternatives });
    };
    // A straight-line body as the tokens of a function's body: the arguments' bindings, `unpack` (statements of the
    // caller's), the body's statements (spliced in apart by `render`) and `result` of its outputs.
    let function_body = |body: Body,
                         args: &TokenStream,
                         unpack: TokenStream,
                         result: &dyn Fn(Vec<TokenStream>) -> TokenStream|
     -> TokenStream {
        let binds = bindings(model, &body.reads, args);
        let lets = {
            let mut bodies = bodies.borrow_mut();
            bodies.push(body.lets);
            crate::render::placeholder_statement(bodies.len() - 1)
        };
        let result = result(body.outputs);
        quote!(#binds #unpack #lets #result)
    };
    // Emits the cheapest of `candidates`, whose operation counts are `costs`, and returns its count. On a tie the
    // earlier one wins (the closed form first). Only the winner is turned into tokens: the others are counted,
    // which for a large model is a small part of the work.
    let emit_ranked = |name: &str,
                       doc: &str,
                       args: TokenStream,
                       ret: TokenStream,
                       candidates: Vec<(Form, Program)>,
                       costs: Vec<Cost>,
                       wrap: &dyn Fn(Vec<TokenStream>) -> TokenStream|
     -> Option<Cost> {
        let best = (0..costs.len()).min_by_key(|&i| (costs[i].total(), i))?;
        let alternatives: Vec<(Form, Cost)> = candidates
            .iter()
            .zip(&costs)
            .enumerate()
            .filter(|(i, _)| *i != best)
            .map(|(_, ((f, _), c))| (*f, *c))
            .collect();
        let (form, program) = &candidates[best];
        let (body, form) = (program_body(model, program), *form);
        let cost = body.cost;
        let code = function_body(body, &args, quote!(), wrap);
        let built = format!("Built from the {} form", form.label());
        push_function(name, doc, &args, ret, code, (cost, form, built), alternatives);
        Some(cost)
    };
    let emit_choice = |name: &str,
                       doc: &str,
                       args: TokenStream,
                       ret: TokenStream,
                       candidates: Vec<(Form, Program)>,
                       wrap: &dyn Fn(Vec<TokenStream>) -> TokenStream| {
        let costs: Vec<Cost> = candidates.iter().map(|(_, p)| p.cost()).collect();
        emit_ranked(name, doc, args, ret, candidates, costs, wrap)
    };
    // Emits `composed` (its body, its count and the form that names the functions it calls) where there is one,
    // else the cheapest of `candidates`; the candidates' counts are the alternatives the doc comment lists.
    let emit_composed_or_ranked = |name: &str,
                                   doc: &str,
                                   args: TokenStream,
                                   ret: TokenStream,
                                   candidates: Vec<(Form, Program)>,
                                   costs: Vec<Cost>,
                                   composed: Option<(TokenStream, Cost, Form)>,
                                   wrap: &dyn Fn(Vec<TokenStream>) -> TokenStream| {
        match composed {
            Some((body, cost, form)) => {
                let alternatives: Vec<(Form, Cost)> = candidates.iter().map(|(f, _)| *f).zip(costs).collect();
                let built = format!("Built on {}", form.label());
                push_function(name, doc, &args, ret, body, (cost, form, built), alternatives);
            }
            None => {
                let _ = emit_ranked(name, doc, args, ret, candidates, costs, wrap);
            }
        }
    };
    let candidates = |outputs: Option<Vec<Expr>>, nodes: Option<Vec<usize>>, tree_nodes: Option<Vec<usize>>| {
        let mut c: Vec<(Form, Program)> = Vec::new();
        if let Some(o) = outputs {
            c.push((Form::Expanded, expanded_program(closure, &o)));
        }
        if let (Some(s), Some(o)) = (structured, nodes) {
            c.push((Form::Structured, s.program(&o)));
        }
        if let (Some(s), Some(o)) = (structured, tree_nodes) {
            c.push((Form::Recursive, s.program(&o)));
        }
        c
    };
    let emit_either =
        |name: &str,
         doc: &str,
         args: TokenStream,
         ret: TokenStream,
         outputs: Option<Vec<Expr>>,
         nodes: Option<Vec<usize>>,
         tree_nodes: Option<Vec<usize>>,
         wrap: &dyn Fn(Vec<TokenStream>) -> TokenStream|
         -> Option<Cost> { emit_choice(name, doc, args, ret, candidates(outputs, nodes, tree_nodes), wrap) };
    let emit = |name: &str,
                doc: &str,
                args: TokenStream,
                ret: TokenStream,
                outputs: Vec<Expr>,
                wrap: &dyn Fn(Vec<TokenStream>) -> TokenStream| {
        let _ = emit_either(name, doc, args, ret, Some(outputs), None, None, wrap);
    };
    let eqs = expanded.map(|d| &d.equations);
    let st = |f: &dyn Fn(&Structured) -> Vec<usize>| structured.map(f);
    let tr = |f: &dyn Fn(&crate::structured::Terms) -> Vec<usize>| structured.and_then(|s| s.tree.as_ref()).map(f);

    let q_arg = quote!(p: &Params<T>, q: &nalgebra::SVector<T, NQ>);
    let q_arg_plain = || quote!(p: &Params<T>, q: &nalgebra::SVector<T, NQ>);
    let (q_arg_c, qd_arg_c) = (q_arg.clone(), quote!(qd: &nalgebra::SVector<T, DOF>));
    let qd_arg = quote!(qd: &nalgebra::SVector<T, DOF>);
    let matrix = |rows: usize, cols: usize| {
        move |o: Vec<TokenStream>| {
            let s = storage(&o, rows, cols);
            quote!(nalgebra::SMatrix::from_data(#s))
        }
    };
    let flat = |m: &[Vec<Expr>]| m.iter().flatten().cloned().collect::<Vec<_>>();

    let mass_matrix_cost = emit_either(
        "mass_matrix",
        "The mass matrix M(q), symmetric positive definite.",
        q_arg.clone(),
        quote!(nalgebra::SMatrix<T, DOF, DOF>),
        eqs.map(|e| flat(&e.mass_matrix)),
        st(&|s| s.sums.mass_matrix.clone()),
        tr(&|t| t.mass_matrix.clone()),
        &matrix(n, n),
    );
    let gravity_cost = emit_either(
        "gravity",
        "The gravity vector g(q) = ∂V/∂q, on the left-hand side as the paper writes it.",
        q_arg.clone(),
        quote!(nalgebra::SVector<T, DOF>),
        eqs.map(|e| e.gravity.clone()),
        st(&|s| s.sums.gravity.clone()),
        tr(&|t| t.gravity.clone()),
        &matrix(n, 1),
    );
    let input_matrix_cost = emit_either(
        "input_matrix",
        "The input matrix B(q), mapping `tau` to generalised forces.",
        q_arg.clone(),
        quote!(nalgebra::SMatrix<T, DOF, NU>),
        eqs.map(|e| flat(&e.input_matrix)),
        st(&|s| s.sums.input_matrix.clone()),
        tr(&|t| t.input_matrix.clone()),
        &matrix(n, nu),
    );

    // M q̈ + h + g, in one program so that shared terms are computed once.
    let lhs: Option<Vec<Expr>> = eqs.map(|e| e.generalized_forces.clone());
    let qdd_arg = quote!(qdd: &nalgebra::SVector<T, DOF>);
    let forces_cost = emit_either(
        "generalized_forces",
        "The generalised forces M(q) q̈ + h(q, q̇) + g(q) that the inputs must supply.",
        quote!(#q_arg, #qd_arg, #qdd_arg),
        quote!(nalgebra::SVector<T, DOF>),
        lhs.clone(),
        st(&|s| s.sums.generalized_forces.clone()),
        tr(&|t| t.generalized_forces.clone()),
        &matrix(n, 1),
    );
    // h alone: its own program, or generalized_forces(q, q̇, 0) − gravity(q) where that costs at most a fifth
    // more (`composed::within_slack`), so that the module holds one program for both.
    let bias_doc = "The bias vector h(q, q̇): Coriolis, centripetal and gyroscopic terms.";
    let bias_args = quote!(#q_arg, #qd_arg);
    let bias_candidates =
        candidates(eqs.map(|e| e.bias.clone()), st(&|s| s.sums.bias.clone()), tr(&|t| t.bias.clone()));
    let bias_costs: Vec<Cost> = bias_candidates.iter().map(|(_, p)| p.cost()).collect();
    let bias_composed = match (forces_cost, gravity_cost, bias_costs.iter().min_by_key(|c| c.total())) {
        (Some(f), Some(g), Some(best)) => {
            let cost = f + g + Cost { adds: n, ..Cost::default() };
            composed::within_slack(cost, 0, *best)
                .then(|| (composed::bias(), cost, Form::Composed("`generalized_forces` − `gravity`")))
        }
        _ => None,
    };
    emit_composed_or_ranked(
        "bias",
        bias_doc,
        bias_args,
        quote!(nalgebra::SVector<T, DOF>),
        bias_candidates,
        bias_costs,
        bias_composed,
        &matrix(n, 1),
    );
    let identity_b = match (eqs, structured) {
        (Some(e), _) => is_identity(&e.input_matrix),
        (None, Some(s)) => s.input_is_identity(n),
        (None, None) => false,
    };
    if identity_b {
        emit_either(
            "inverse_dynamics",
            "The inputs τ = M(q) q̈ + h(q, q̇) + g(q) (B is the identity for this model).",
            quote!(#q_arg, #qd_arg, #qdd_arg),
            quote!(nalgebra::SVector<T, NU>),
            lhs,
            st(&|s| s.sums.generalized_forces.clone()),
            tr(&|t| t.generalized_forces.clone()),
            &matrix(n, 1),
        );
    }

    // The mass matrix and the right-hand side B τ − h − g of the forward dynamics, in one program.
    let tau_arg = quote!(tau: &nalgebra::SVector<T, NU>);
    let both = eqs.map(|e| {
        let rhs: Vec<Expr> =
            simplify(e.generalized.iter().map(|q| q.subst(&|s| matches!(s, Sym::Acc(_)).then(Expr::zero))).collect());
        let mut both = flat(&e.mass_matrix);
        both.extend(rhs);
        both
    });
    let nn = n * n;
    let mut rhs_candidates = candidates(
        both,
        st(&|s| s.sums.mass_matrix.iter().chain(&s.sums.rhs).copied().collect()),
        tr(&|t| t.mass_matrix.iter().chain(&t.rhs).copied().collect()),
    );
    // The closed forms also as pieces: M, h, g and B in one program, then B τ − h − g from their nodes, which
    // keeps the common factors of h and g that one expanded sum would spread out.
    if let Some(e) = eqs {
        let mut parts = flat(&e.mass_matrix);
        parts.extend(e.bias.iter().cloned());
        parts.extend(e.gravity.iter().cloned());
        parts.extend(flat(&e.input_matrix));
        let mut p = expanded_program(closure, &parts);
        let nodes = p.outputs.clone();
        let mut outs: Vec<usize> = nodes[..nn].to_vec();
        for i in 0..n {
            let mut acc = p.num(Rational::ZERO);
            for j in 0..nu {
                let tau_j = p.expr(&Expr::sym(Sym::Input(j)));
                let b_ij = nodes[nn + 2 * n + i * nu + j];
                let t = p.mul(b_ij, tau_j);
                acc = p.add(acc, t);
            }
            let t = p.sub(acc, nodes[nn + i]);
            outs.push(p.sub(t, nodes[nn + n + i]));
        }
        rhs_candidates.push((Form::ExpandedParts, p.with_outputs(outs)));
    }
    // M, h and g in one program, so that a controller needing all three computes each sine and cosine, and
    // every subexpression they share, once.
    let three = |m: &[usize], h: &[usize], g: &[usize]| m.iter().chain(h).chain(g).copied().collect::<Vec<usize>>();
    let mbg_candidates = candidates(
        eqs.map(|e| {
            let mut v = flat(&e.mass_matrix);
            v.extend(e.bias.iter().cloned());
            v.extend(e.gravity.iter().cloned());
            v
        }),
        st(&|s| three(&s.sums.mass_matrix, &s.sums.bias, &s.sums.gravity)),
        tr(&|t| three(&t.mass_matrix, &t.bias, &t.gravity)),
    );
    let mbg_cost = emit_choice("mass_matrix_bias_gravity", "M(q), h(q, q̇) and g(q) in one call: what `mass_matrix`, `bias` and `gravity` return, with their shared work done once.",
        quote!(#q_arg, #qd_arg), quote!((nalgebra::SMatrix<T, DOF, DOF>, nalgebra::SVector<T, DOF>, nalgebra::SVector<T, DOF>)),
        mbg_candidates,
        &move |o: Vec<TokenStream>| {
            let m = storage(&o[..nn], n, n);
            let h = storage(&o[nn..nn + n], n, 1);
            let g = storage(&o[nn + n..], n, 1);
            quote!((nalgebra::SMatrix::from_data(#m), nalgebra::SVector::from_data(#h), nalgebra::SVector::from_data(#g)))
        },
    );
    // With a constant B, calling `mass_matrix_bias_gravity` and assembling B τ − h − g from its outputs may cost
    // fewer operations than a program of its own; the module then holds that program once.
    let constant_b: Option<Vec<Rational>> = match (eqs, structured) {
        (Some(e), _) => {
            e.input_matrix.iter().flatten().map(|x| if let Expr::Num(r) = x { Some(r.clone()) } else { None }).collect()
        }
        (None, Some(s)) => {
            let b = s.program(&s.sums.input_matrix);
            b.outputs.iter().map(|&o| b.as_num(o)).collect()
        }
        (None, None) => None,
    };
    let rhs_costs: Vec<Cost> = rhs_candidates.iter().map(|(_, p)| p.cost()).collect();
    let rhs_best = rhs_costs.iter().map(Cost::total).min();
    let composed = match (&constant_b, mbg_cost) {
        (Some(b), Some(mbg)) => {
            let c = composed::mass_matrix_and_rhs(model, b);
            Some((c.body, mbg + c.assembly, Form::Composed("`mass_matrix_bias_gravity`")))
        }
        _ => None,
    }
    .filter(|(_, cost, _)| rhs_best.is_none_or(|r| cost.total() < r));
    let rhs_wrap = move |o: Vec<TokenStream>| {
        let m = storage(&o[..nn], n, n);
        let r = storage(&o[nn..], n, 1);
        quote!((nalgebra::SMatrix::from_data(#m), nalgebra::SVector::from_data(#r)))
    };
    emit_composed_or_ranked(
        "mass_matrix_and_rhs",
        "The mass matrix M(q) and the right-hand side B τ − h − g of the forward dynamics.",
        quote!(#q_arg, #qd_arg, #tau_arg),
        quote!((nalgebra::SMatrix<T, DOF, DOF>, nalgebra::SVector<T, DOF>)),
        rhs_candidates,
        rhs_costs,
        composed,
        &rhs_wrap,
    );
    // M and h + g in one program: the outputs of Pinocchio's `crba` and `nonLinearEffects` and of CasADi's M and
    // nle, for a controller that needs both (computed torque, τ = M v + h + g). In the recursive form h + g is one
    // pass with gravity as the base's acceleration, which costs less than h and g apart.
    let nle_candidates = candidates(
        eqs.map(|e| {
            let mut v = flat(&e.mass_matrix);
            v.extend(simplify(
                e.generalized_forces.iter().map(|f| f.subst(&|s| matches!(s, Sym::Acc(_)).then(Expr::zero))).collect(),
            ));
            v
        }),
        st(&|s| s.sums.mass_matrix.iter().chain(&s.sums.nonlinear_effects).copied().collect()),
        tr(&|t| t.mass_matrix.iter().chain(&t.nonlinear_effects).copied().collect()),
    );
    let _ = emit_choice(
        "mass_matrix_and_nonlinear_effects",
        "M(q) and the nonlinear effects h(q, q̇) + g(q) in one call, with their shared work done once: the outputs of Pinocchio's `crba` and `nonLinearEffects`, for computed-torque control (τ = M v + h + g).",
        quote!(#q_arg, #qd_arg),
        quote!((nalgebra::SMatrix<T, DOF, DOF>, nalgebra::SVector<T, DOF>)),
        nle_candidates,
        &rhs_wrap,
    );
    let cholesky = cholesky_solve(n);
    let forward = quote! {
        /// The accelerations q̈ = M⁻¹ (B τ − h − g), by a Cholesky factorisation of M.
        ///
        /// Returns [`crate::DynamicsError::NonFinite`] when an input or an intermediate is NaN or infinite,
        /// and [`crate::DynamicsError::NotPositiveDefinite`] when M is not positive definite (for example for
        /// non-physical parameters). It never panics.
        #[inline]
        pub fn forward_dynamics<T: crate::Real>(#q_arg, #qd_arg, #tau_arg) -> Result<nalgebra::SVector<T, DOF>, crate::DynamicsError> {
            let (m, rhs) = mass_matrix_and_rhs(p, q, qd, tau);
            #cholesky
        }
    };

    let coupling: Option<Vec<Expr>> =
        expanded.map(|d| d.kinematics.iter().flat_map(|k| k.coupling.iter().flatten().cloned()).collect());
    emit_either(
        "coupling_matrix",
        "The stacked coupling matrix C(q) = ∂u/∂q̇ of all bodies, in body order (Eq. 3 and 7).",
        q_arg.clone(),
        quote!(nalgebra::SMatrix<T, NV, DOF>),
        coupling,
        st(&|s| s.coupling.clone()),
        None,
        &matrix(nv, n),
    );
    emit_either(
        "kinetic_energy",
        "The kinetic energy T(q, q̇) = Σ ½ m v_G·v_G + ½ ωᵀ I ω, from the bodies' velocities.",
        quote!(#q_arg, #qd_arg),
        quote!(T),
        eqs.map(|e| vec![e.kinetic_energy.clone()]),
        st(&|s| vec![s.kinetic_energy]),
        None,
        &|o: Vec<TokenStream>| o[0].clone(),
    );
    emit_either(
        "potential_energy",
        "The potential energy V(q) of gravity and the constant applied forces.",
        q_arg.clone(),
        quote!(T),
        eqs.map(|e| vec![e.potential_energy.clone()]),
        st(&|s| vec![s.potential_energy]),
        None,
        &|o: Vec<TokenStream>| o[0].clone(),
    );
    let mut closing = TokenStream::new();
    let mut rates_cost = None;
    if nc > 0 {
        emit(
            "constraint_residual",
            "The loop-closure residual Φ(q); zero on every assembled pose.",
            q_arg_plain(),
            quote!(nalgebra::SVector<T, NC>),
            closure.residual.clone(),
            &matrix(nc, 1),
        );
        emit(
            "constraint_jacobian",
            "The Jacobian Φ_d = ∂Φ/∂q_d of the closure with respect to the dependent coordinates.",
            q_arg_plain(),
            quote!(nalgebra::SMatrix<T, NC, NC>),
            flat(&closure.jacobian_dependent),
            &matrix(nc, nc),
        );
        let rates: Option<Vec<Expr>> = expanded.map(|_| dependent.iter().map(|&j| closure.rates[j].clone()).collect());
        rates_cost = emit_either(
            "dependent_velocities",
            "The rates q̇_d = −Φ_d⁻¹ Φ_i q̇_i of the dependent coordinates, in `DEPENDENT` order.",
            quote!(#q_arg_c, #qd_arg_c),
            quote!(nalgebra::SVector<T, NC>),
            rates,
            st(&|s| s.dependent_rates.clone()),
            None,
            &matrix(nc, 1),
        );
        closing.extend(loops::solve_closure(model));
    }
    // The partial derivatives of Q for the linearisation of the forward dynamics: symbolic where the closed
    // forms are expanded, forward-mode derivatives of the structured and recursive programs otherwise.
    let derived = structured.and_then(|s| s.derived.as_ref());
    let lin_candidates = candidates(
        eqs.map(|eqs| {
            let mut partials = flat(&eqs.mass_matrix);
            partials.extend(flat(&eqs.dq_dcoordinates));
            partials.extend(flat(&eqs.dq_dvelocities));
            partials
        }),
        derived.and_then(|d| d.linearisation.as_ref()).map(|l| l.outputs()),
        derived.and_then(|d| d.tree_linearisation.as_ref()).map(|l| l.outputs()),
    );
    let lin_doc = "M(q), ∂Q/∂q and ∂Q/∂q̇ at (q, q̇, q̈, τ), with Q = B τ − M q̈ − h − g; derivatives along the constraint manifold with respect to the independent coordinates.";
    let lin_args = quote!(#q_arg, #qd_arg, qdd: &nalgebra::SVector<T, DOF>, tau: &nalgebra::SVector<T, NU>);
    let lin_ret =
        quote!((nalgebra::SMatrix<T, DOF, DOF>, nalgebra::SMatrix<T, DOF, DOF>, nalgebra::SMatrix<T, DOF, DOF>));
    let runtime = derived.is_some_and(|d| d.runtime.is_some());
    let has_linearisation = !lin_candidates.is_empty() || runtime;
    let looped = structured.zip(derived.and_then(|d| d.recursion.as_ref()));
    // Whether `forward_dynamics_jacobians` factors M along the joints' tree of the looped recursion
    // (`generated::tree_factor`, with the tree `RECURSION_ABOVE`) instead of densely: see `factor_along_the_tree`.
    let mut along_the_tree = false;
    // With the looped recursion, `forward_dynamics_jacobians` takes ∂Q/∂q and ∂Q/∂q̇ by rows, side by side and
    // without M (`generated::recursion::jacobian_rows`), which its solve reads without a transpose.
    let mut jacobian_rows: Option<TokenStream> = None;
    if let Some((s, r)) = looped {
        // Carpentier and Mansard's recursion: the bodies' terms and the joints' motion vectors straight-line, the
        // subtree sums, the joints' α, β, γ, δ and the pairs of joints in loops (`generated::recursion`); the
        // straight-line candidates are listed as the alternatives.
        let vec_doc = "Carpentier and Mansard's recursion in spatial vectors of frame 0: writes each body's terms (m, h, I_O, f, İ_O and its momenta) into `bodies` and each joint's motion vectors (S, Ψ̇, Ψ̈, by rate) into `joints`, which `linearisation_terms` sums over subtrees and pairs (`generated::recursion`). Each value is written as soon as it is computed.";
        let nb = Literal::usize_unsuffixed(r.parent.len());
        let vec_args = quote!(
            #q_arg,
            #qd_arg,
            qdd: &nalgebra::SVector<T, DOF>,
            bodies: &mut [[T; crate::recursion::BODY]; #nb],
            joints: &mut [[T; crate::recursion::JOINT]; DOF]
        );
        let split = r.bodies.len();
        let (body_width, joint_width) = (crate::tree_derivatives::BODY, crate::tree_derivatives::JOINT);
        // The outputs, bodies then joints, are written where they are computed: held to the end of this long
        // function and returned, they were spilled and reloaded (`program_body_into`). Each entry is reached
        // through a reference bound by destructuring the arrays once, as emitted code does not index.
        let entries = |array: &str, rows: usize, width: usize| -> Vec<Vec<Ident>> {
            (0..rows).map(|k| (0..width).map(|c| format_ident!("{array}_{k}_{c}")).collect()).collect()
        };
        let body_entries = entries("bodies", split / body_width, body_width);
        let joint_entries = entries("joints", r.joints.len() / joint_width, joint_width);
        let destination = |k: usize| -> syn::Expr {
            let id = if k < split {
                &body_entries[k / body_width][k % body_width]
            } else {
                &joint_entries[(k - split) / joint_width][(k - split) % joint_width]
            };
            syn::parse_quote!(*#id)
        };
        let unpack = {
            let b = body_entries.iter().map(|row| quote!([#(#row),*]));
            let j = joint_entries.iter().map(|row| quote!([#(#row),*]));
            quote!(let [#(#b),*] = bodies; let [#(#j),*] = joints;)
        };
        let outputs: Vec<usize> = r.bodies.iter().chain(&r.joints).copied().collect();
        let program = s.program(&outputs);
        let vectors = program_body_into(model, &program, &destination);
        let vector_cost = vectors.cost;
        let code = function_body(vectors, &vec_args, unpack, &|_| quote!());
        let built = format!("Built from the {} form", Form::Recursive.label());
        push_function(
            "linearisation_vectors",
            vec_doc,
            &vec_args,
            quote!(),
            code,
            (vector_cost, Form::Recursive, built),
            Vec::new(),
        );
        let parent = r.parent.iter().map(option_tokens);
        let above = r.above.iter().map(option_tokens);
        let body_of = r.body.iter().map(|b| Literal::usize_unsuffixed(*b));
        // The tree's tables once, for `linearisation_terms`, `forward_dynamics_jacobians` and its factor.
        items.borrow_mut().extend(quote! {
            /// The tree of [`linearisation_vectors`]' bodies: each body's parent body.
            pub(crate) const RECURSION_PARENT: [Option<usize>; #nb] = [#(#parent),*];
            /// The body of each rate's joint.
            pub(crate) const RECURSION_BODY: [usize; DOF] = [#(#body_of),*];
            /// For each rate, the rate of the nearest moving joint above it (the tree of the joints).
            pub(crate) const RECURSION_ABOVE: [Option<usize>; DOF] = [#(#above),*];
        });
        // The vectors are used where `linearisation_vectors` returns them (the loops take the subtree sums in
        // place), and the solve writes each row of the Jacobians straight into the returned matrices: moving
        // kilobytes of arrays between locals cost `chain_12`'s `forward_dynamics_jacobians` about 5 %.
        let tables = quote!(&RECURSION_PARENT, joints, &RECURSION_BODY, &RECURSION_ABOVE);
        // The arrays the vectors are written into are zeroed together, in one call of `memset`.
        let body = quote! {
            let _ = tau;
            let mut scratch =
                ([[T::lit(0.0); crate::recursion::BODY]; #nb], [[T::lit(0.0); crate::recursion::JOINT]; DOF]);
            let (bodies, joints) = &mut scratch;
            linearisation_vectors(p, q, qd, qdd, bodies, joints);
            crate::recursion::linearisation(bodies, #tables)
        };
        // Here the Jacobians' rows are zeroed in the same call.
        jacobian_rows = Some(quote! {
            let mut scratch = (
                [[T::lit(0.0); crate::recursion::BODY]; #nb],
                [[T::lit(0.0); crate::recursion::JOINT]; DOF],
                [[T::lit(0.0); 2 * DOF]; DOF],
            );
            let (bodies, joints, x) = &mut scratch;
            linearisation_vectors(p, q, qd, &qdd, bodies, joints);
            crate::recursion::jacobian_rows(bodies, #tables, x);
            let mut out = (qdd, nalgebra::SMatrix::zeros(), nalgebra::SMatrix::zeros());
            let (_, dq, dqd) = &mut out;
            factor.solve_rows(x, |i, row| crate::ldl::split_row(dq, dqd, i, row))?;
            Ok(out)
        });
        along_the_tree = factor_along_the_tree(&r.above);
        let alternatives: Vec<(Form, Cost)> = lin_candidates.iter().map(|(f, prog)| (*f, prog.cost())).collect();
        let on = Form::Composed("`linearisation_vectors` and loops over the subtrees and the pairs of joints");
        let built = "Built on `linearisation_vectors` and the loops of `generated::recursion`".to_string();
        push_function(
            "linearisation_terms",
            lin_doc,
            &lin_args,
            lin_ret,
            body,
            (vector_cost + r.loops, on, built),
            alternatives,
        );
    } else if !lin_candidates.is_empty() {
        emit_choice("linearisation_terms", lin_doc, lin_args, lin_ret, lin_candidates, &move |o: Vec<TokenStream>| {
            let (a, b, c) = (storage(&o[..nn], n, n), storage(&o[nn..2 * nn], n, n), storage(&o[2 * nn..], n, n));
            quote!((nalgebra::SMatrix::from_data(#a), nalgebra::SMatrix::from_data(#b), nalgebra::SMatrix::from_data(#c)))
        });
    } else if let (true, Some(m), Some(b), Some(f)) = (runtime, mass_matrix_cost, input_matrix_cost, forces_cost) {
        let (body, cost) = forward_mode::linearisation_terms(model, m, b, f, rates_cost);
        let built =
            format!("Forward mode at run time, {} directions a pass, counted lane by lane", forward_mode::WIDTH);
        let on = Form::Composed("dual numbers through `input_matrix` and `generalized_forces`");
        push_function("linearisation_terms", lin_doc, &lin_args, lin_ret, body, (cost, on, built), Vec::new());
    }
    if has_linearisation {
        let (factor_doc, factor) = if along_the_tree {
            (
                vec![
                    " derivatives of Q in [`linearisation_terms`]: ∂q̈/∂x = M⁻¹ ∂Q/∂x, with one factorisation of M",
                    " along the tree, M = Lᵀ D L, which skips the entries of joints on different branches",
                    " (`generated::tree_factor`), for q̈ (which agrees with [`forward_dynamics`]'s to rounding) and",
                    " both Jacobians. For LQR and MPC. Errors as [`forward_dynamics`].",
                ],
                quote!(crate::TreeFactor::new(m, &RECURSION_ABOVE)),
            )
        } else {
            (
                vec![
                    " derivatives of Q in [`linearisation_terms`]: ∂q̈/∂x = M⁻¹ ∂Q/∂x, with one L D Lᵀ factorisation",
                    " of M for q̈ (bit for bit [`forward_dynamics`]) and both Jacobians. For LQR and MPC. Errors as",
                    " [`forward_dynamics`].",
                ],
                quote!(crate::LdlFactor::new(m)),
            )
        };
        let doc = [
            " The linearisation of the forward dynamics: the accelerations q̈ and their Jacobians ∂q̈/∂q and",
            " ∂q̈/∂q̇ (with respect to the independent coordinates and velocities), from the partial",
        ]
        .into_iter()
        .chain(factor_doc);
        // M, the right-hand side and the factor are read where they were returned (the factor borrowed from its
        // `Result`), not moved into locals: each move is a copy of a kilobyte or more.
        let jacobians = jacobian_rows.unwrap_or_else(|| {
            quote! {
                let (_, dq, dqd) = linearisation_terms(p, q, qd, &qdd, tau);
                Ok((qdd, factor.solve(dq)?, factor.solve(dqd)?))
            }
        });
        items.borrow_mut().extend(quote! {
            #(#[doc = #doc])*
            pub fn forward_dynamics_jacobians<T: crate::Real>(
                #q_arg,
                #qd_arg,
                tau: &nalgebra::SVector<T, NU>,
            ) -> Result<
                (nalgebra::SVector<T, DOF>, nalgebra::SMatrix<T, DOF, DOF>, nalgebra::SMatrix<T, DOF, DOF>),
                crate::DynamicsError,
            > {
                let (m, rhs) = &mass_matrix_and_rhs(p, q, qd, tau);
                let factor = #factor;
                let factor = factor.as_ref().map_err(|e| *e)?;
                let qdd = factor.solve(*rhs)?;
                #jacobians
            }
        });
    }

    // The inertial-parameter regressor and the base parameters, where the model has them: Y from the closed
    // forms or from the programs' derivatives (`crate::identification`), whichever is cheaper; the base
    // parameters symbolic where the closed forms exist, numeric otherwise.
    let symbolic = expanded.and_then(|d| d.regressor.as_ref().ok());
    let numeric = derived.and_then(|d| d.regressor.as_ref().ok());
    let theta: Option<Vec<usize>> = symbolic.map(|r| r.theta.clone()).or_else(|| numeric.map(|r| r.theta.clone()));
    if let Some(theta) = theta {
        let nt = theta.len();
        let theta_names = theta.iter().map(|&i| model.parameters[i].name.clone());
        let theta_fields = theta.iter().map(|&i| format_ident!("{}", model.parameters[i].name));
        let nt_lit = Literal::usize_unsuffixed(nt);
        items.borrow_mut().extend(quote! {
            /// The number of inertial parameters θ (the masses and inertias the model declares).
            pub const NTHETA: usize = #nt_lit;
            /// The inertial parameters θ, in order.
            pub const THETA: [&str; NTHETA] = [#(#theta_names),*];
            /// The inertial parameters θ of a parameter set.
            pub fn theta<T: crate::Number>(p: &Params<T>) -> nalgebra::SVector<T, NTHETA> {
                let _ = p;
                nalgebra::SVector::from_data(nalgebra::ArrayStorage([[#(p.#theta_fields),*]]))
            }
        });
        // The entries of Y's columns `cols`, row by row, from Y's nodes `y` (row by row).
        let pick = |y: &[usize], cols: &[usize]| -> Vec<usize> {
            (0..n).flat_map(|i| cols.iter().map(move |&j| y[i * nt + j])).collect()
        };
        let all: Vec<usize> = (0..nt).collect();
        let regressor_cost = emit_choice(
            "regressor",
            "The regressor Y(q, q̇, q̈) with M q̈ + h + g = Y θ; the masses and inertias in `p` are not read.",
            quote!(#q_arg, #qd_arg, qdd: &nalgebra::SVector<T, DOF>),
            quote!(nalgebra::SMatrix<T, DOF, NTHETA>),
            candidates(
                symbolic.map(|reg| (0..n).flat_map(|i| reg.columns.iter().map(move |c| c[i].clone())).collect()),
                numeric.and_then(|r| r.structured.as_ref()).map(|y| pick(y, &all)),
                numeric.and_then(|r| r.recursive.as_ref()).map(|y| pick(y, &all)),
            ),
            &matrix(n, nt),
        );
        // (readable name, value, θ index of the base column) of every base parameter.
        let base: Option<(Vec<String>, Vec<Expr>, Vec<usize>)> = match (symbolic, numeric.map(|r| &r.base)) {
            (Some(reg), _) => Some((
                reg.base.iter().map(|b| base_name(model, reg, b)).collect(),
                reg.base
                    .iter()
                    .map(|b| {
                        simplify(vec![Expr::sum(
                            b.members.iter().map(|(j, c)| c.clone().mul(Expr::sym(Sym::Param(reg.theta[*j])))),
                        )])
                        .remove(0)
                    })
                    .collect(),
                reg.base.iter().map(|b| b.members[0].0).collect(),
            )),
            (None, Some(Ok(b))) => {
                let values: Vec<Expr> = (0..b.groups.len()).map(|k| b.value(&theta, k)).collect();
                Some((
                    values.iter().map(|v| crate::simplify::pretty(&collect(v), &|s| model.sym_name(s))).collect(),
                    values,
                    b.groups.iter().map(|g| g[0].0).collect(),
                ))
            }
            _ => None,
        };
        if let Some((base_names, base_values, kept)) = base {
            let nb_base = kept.len();
            let nb_lit = Literal::usize_unsuffixed(nb_base);
            items.borrow_mut().extend(quote! {
                /// The number of base parameters: the combinations of θ the equations can identify.
                pub const NBASE: usize = #nb_lit;
                /// The base parameters, as combinations of θ (coefficients in the other parameters).
                pub const BASE_PARAMETERS: [&str; NBASE] = [#(#base_names),*];
            });
            // Y_b is Y's columns `kept`: the base regressor is a call of `regressor` where that, with the copy of
            // Y's entries, costs at most a fifth more than a program of its own.
            let base_doc = "The base regressor: M q̈ + h + g = Y_b(q, q̇, q̈) θ_b, with linearly independent columns for identification.";
            let base_args = quote!(#q_arg, #qd_arg, qdd: &nalgebra::SVector<T, DOF>);
            let base_candidates = candidates(
                symbolic.map(|reg| (0..n).flat_map(|i| reg.base.iter().map(move |b| b.column[i].clone())).collect()),
                numeric.and_then(|r| r.structured.as_ref()).map(|y| pick(y, &kept)),
                numeric.and_then(|r| r.recursive.as_ref()).map(|y| pick(y, &kept)),
            );
            let base_costs: Vec<Cost> = base_candidates.iter().map(|(_, p)| p.cost()).collect();
            let best_base = base_costs.iter().min_by_key(|c| c.total()).copied();
            let base_composed = match (regressor_cost, best_base) {
                (Some(y), Some(best)) if composed::within_slack(y, n * nt, best) => {
                    Some((composed::base_regressor(nt, &kept), y, Form::Composed("`regressor`")))
                }
                _ => None,
            };
            emit_composed_or_ranked(
                "base_regressor",
                base_doc,
                base_args,
                quote!(nalgebra::SMatrix<T, DOF, NBASE>),
                base_candidates,
                base_costs,
                base_composed,
                &matrix(n, nb_base),
            );
            emit(
                "base_parameters",
                "The base parameters θ_b of a parameter set (see `BASE_PARAMETERS`).",
                quote!(p: &Params<T>),
                quote!(nalgebra::SVector<T, NBASE>),
                base_values,
                &matrix(nb_base, 1),
            );
        }
    }

    // Each body's contribution C_kᵀ f_k to Q = Cᵀ f, so that a user can see and test what one body adds.
    let tau_arg2 = quote!(tau: &nalgebra::SVector<T, NU>);
    let qdd_arg2 = quote!(qdd: &nalgebra::SVector<T, DOF>);
    let mut arms = Vec::new();
    let mut variants = Vec::new();
    for (k, b) in model.bodies.iter().enumerate() {
        let fname = format!("contribution_{}", b.name);
        let doc = format!("The contribution C_kᵀ f_k of body `{}` to Q = Cᵀ f = B τ − M q̈ − h − g (Eq. 7).", b.name);
        emit_either(
            &fname,
            &doc,
            quote!(#q_arg, #qd_arg, #qdd_arg2, #tau_arg2),
            quote!(nalgebra::SVector<T, DOF>),
            eqs.map(|e| e.contributions[k].clone()),
            st(&|s| s.contributions[k].clone()),
            None,
            &matrix(n, 1),
        );
        let variant = format_ident!("{}", crate::names::variant(&b.name));
        let f = format_ident!("{}", &fname);
        let vdoc = format!(" Body `{}`.", b.name);
        variants.push(quote!(#[doc = #vdoc] #variant));
        arms.push(quote!(Body::#variant => #f(p, q, qd, qdd, tau)));
    }
    items.borrow_mut().extend(quote! {
        /// The bodies of the model, for [`body_contribution`].
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Body { #(#variants),* }

        /// The contribution C_kᵀ f_k of one body to Q = Cᵀ f = B τ − M q̈ − h − g; the contributions of all
        /// bodies sum to Q, which is zero on a solution of the equations of motion.
        pub fn body_contribution<T: crate::Number>(
            body: Body,
            #q_arg,
            #qd_arg,
            #qdd_arg2,
            #tau_arg2,
        ) -> nalgebra::SVector<T, DOF> {
            match body { #(#arms),* }
        }
    });
    items.borrow_mut().extend(forward);
    items.borrow_mut().extend(closing);
    let counted = functions.borrow();
    let count_names = counted.iter().map(|f| f.name.as_str());
    let count_values = counted.iter().map(|f| Literal::usize_unsuffixed(f.cost.total()));
    let count_trig = counted.iter().map(|f| Literal::usize_unsuffixed(f.cost.trig));
    let nf = Literal::usize_unsuffixed(counted.len());
    items.borrow_mut().extend(quote! {
        /// The operation count of every straight-line function (additions, multiplications, divisions and
        /// sin_cos calls after common-subexpression elimination), as in each function's documentation, and how
        /// many of those operations are sin_cos calls (each gives a sine and a cosine).
        pub const OPERATION_COUNTS: [(&str, usize, usize); #nf] = [#((#count_names, #count_values, #count_trig)),*];
    });
    drop(counted);

    (items.into_inner(), bodies.into_inner(), functions.into_inner())
}

/// `Some(j)` or `None` as an emitted table entry (the tree tables of the looped recursion and of the factor).
fn option_tokens(a: &Option<usize>) -> TokenStream {
    match a {
        Some(j) => {
            let j = Literal::usize_unsuffixed(*j);
            quote!(Some(#j))
        }
        None => quote!(None),
    }
}

/// Whether `forward_dynamics_jacobians` factors M along the joints' tree (`parent[i]`, the nearest moving joint
/// above joint i) rather than densely: when every joint's parent comes before it and the pairs of joints on one
/// branch, which the tree's factorisation and solves visit, are at most half of all pairs. A chain has all pairs
/// on one branch, and there the dense factorisation's vector updates are faster than the walk up the tree
/// (`chain_12`: factor 0.33 to 0.41 µs against 0.50 to 0.74, each 12-column solve 0.36 to 0.41 against 0.49 to
/// 0.67); the human model (204 of 666 pairs) gains (factor 2.7 to 3.1 against 4.7 to 4.9 µs, each 37-column
/// solve 3.7 to 4.8 against 6.1 to 6.2; scratch timings, fastest of 1,000 batches, 2026-12-17).
fn factor_along_the_tree(parent: &[Option<usize>]) -> bool {
    let n = parent.len();
    if !parent.iter().enumerate().all(|(i, a)| a.is_none_or(|j| j < i)) {
        return false;
    }
    let depth = |mut i: usize| {
        let mut d = 0;
        while let Some(j) = parent[i] {
            (i, d) = (j, d + 1);
        }
        d
    };
    let on_a_branch: usize = (0..n).map(depth).sum();
    2 * on_a_branch <= n * n.saturating_sub(1) / 2
}

#[cfg(test)]
mod tests {
    use super::factor_along_the_tree;

    /// A chain keeps the dense factorisation, a branched tree such as the human's gets the tree's, and a table
    /// with a parent after its child (which the tree's factorisation cannot walk) keeps the dense one.
    #[test]
    fn the_tree_factorisation_is_for_branched_trees() {
        let chain: Vec<Option<usize>> = (0..12).map(|i: usize| i.checked_sub(1)).collect();
        assert!(!factor_along_the_tree(&chain));
        // Two legs of seven from two roots, a trunk of three and two arms and a head on its top.
        let mut human = vec![None, None];
        human.extend((0..12).map(Some));
        human.push(None);
        human.extend((14..22).map(Some));
        human.push(Some(19));
        human.extend((23..29).map(Some));
        human.push(Some(19));
        human.extend((30..36).map(Some));
        assert_eq!(human.len(), 37);
        assert!(factor_along_the_tree(&human));
        assert!(!factor_along_the_tree(&[Some(1), None, Some(0), Some(0)]));
        assert!(factor_along_the_tree(&[None, None, None]));
    }
}
