//! Forward-mode differentiation of straight-line programs: the derivatives of a program's output nodes along
//! one direction (a symbol, or any seed of the symbols' derivatives) become nodes of the same node table.
//!
//! Each node's derivative is built from its operands' derivatives in node order (an operand always precedes the
//! nodes that read it, so no recursion is needed however deep the program). Zeros propagate: a node that does not
//! depend on the direction has the zero node as its derivative and costs nothing, so a direction that moves one
//! joint of a tree touches only the nodes downstream of it. New nodes are interned like every other node, so a
//! derivative shared by several outputs or directions is one node. This serves the linearisation
//! (`linearisation_terms`: ∂Q/∂q and ∂Q/∂q̇ of the structured and recursive forms) and the regressor
//! (`crate::identification`: Y = ∂(M q̈ + h + g)/∂θ), on any [`Program`] DAG.

use crate::expr::{Expr, Rational, Sym};
use crate::model::Model;
use crate::program::{Leaf, Node, Program};
use crate::structured::{Structured, Terms};

/// `a + b`, with `x + (−x)` folded to zero (which the product rule produces where two terms cancel).
fn plus(p: &mut Program, a: usize, b: usize) -> usize {
    let negation_of = |p: &Program, x: usize, y: usize| matches!(&p.nodes[x], Node::Scale(r, i) if *i == y && *r == Rational::int(-1));
    if negation_of(p, a, b) || negation_of(p, b, a) {
        return p.num(Rational::ZERO);
    }
    p.add(a, b)
}

/// `a − b`, with `x − x` folded to zero.
fn minus(p: &mut Program, a: usize, b: usize) -> usize {
    if a == b {
        return p.num(Rational::ZERO);
    }
    let nb = p.neg(b);
    plus(p, a, nb)
}

/// Differentiates the outputs of one node table along many directions, sharing the traversal.
pub struct Tangents {
    order: Vec<usize>,
    outputs: Vec<usize>,
}

impl Tangents {
    /// Prepares the differentiation of `outputs` (nodes of `p`).
    pub fn new(p: &Program, outputs: &[usize]) -> Tangents {
        Tangents { order: p.reachable(outputs), outputs: outputs.to_vec() }
    }

    /// The derivatives of the outputs along the direction in which symbol `s` has derivative `seed(p, s)`
    /// (`None`: zero). The derivative nodes are added to `p`.
    pub fn along(&self, p: &mut Program, seed: &dyn Fn(&mut Program, Sym) -> Option<usize>) -> Vec<usize> {
        let zero = p.num(Rational::ZERO);
        let size = p.nodes.len();
        let mut d = vec![zero; size];
        for &n in &self.order {
            let dn = match &p.nodes[n] {
                Node::Num(_) => continue,
                Node::Leaf(Leaf::Sym(s)) => {
                    let s = *s;
                    seed(p, s).unwrap_or(zero)
                }
                &Node::Leaf(Leaf::Sin(k)) => {
                    let arg = p.angles[k];
                    if d[arg] == zero {
                        continue;
                    }
                    let c = p.cos(arg);
                    p.mul(c, d[arg])
                }
                &Node::Leaf(Leaf::Cos(k)) => {
                    let arg = p.angles[k];
                    if d[arg] == zero {
                        continue;
                    }
                    let s = p.sin(arg);
                    let t = p.mul(s, d[arg]);
                    p.neg(t)
                }
                Node::Add(ops) => {
                    if ops.iter().all(|(_, i)| d[*i] == zero) {
                        continue;
                    }
                    let ops = ops.clone();
                    let mut acc = zero;
                    for (neg, i) in ops {
                        acc = if neg { minus(p, acc, d[i]) } else { plus(p, acc, d[i]) };
                    }
                    acc
                }
                &Node::Mul(a, b) => {
                    if d[a] == zero && d[b] == zero {
                        continue;
                    }
                    let (x, y) = (p.mul(d[a], b), p.mul(a, d[b]));
                    plus(p, x, y)
                }
                Node::Scale(r, a) => {
                    let a = *a;
                    if d[a] == zero {
                        continue;
                    }
                    let r = r.clone();
                    p.scale(r, d[a])
                }
                &Node::Pow(a, k) => {
                    if d[a] == zero {
                        continue;
                    }
                    let lower = if k == 2 { a } else { p.node(Node::Pow(a, k - 1)) };
                    let t = p.mul(lower, d[a]);
                    p.scale(Rational::int(i128::from(k)), t)
                }
                &Node::Recip(a) => {
                    if d[a] == zero {
                        continue;
                    }
                    let sq = p.node(Node::Pow(n, 2));
                    let t = p.mul(sq, d[a]);
                    p.neg(t)
                }
            };
            d[n] = dn;
        }
        self.outputs.iter().map(|&o| d[o]).collect()
    }

    /// The derivatives of the outputs with respect to symbol `s`.
    pub fn partial(&self, p: &mut Program, s: Sym) -> Vec<usize> {
        self.along(p, &|p: &mut Program, t: Sym| (t == s).then(|| p.num(Rational::ONE)))
    }
}

/// The outputs of `linearisation_terms` in one form, each n × n row by row: M, ∂Q/∂q and ∂Q/∂q̇ with
/// Q = B τ − M q̈ − h − g.
#[derive(Clone, Debug)]
pub struct Linearisation {
    pub mass_matrix: Vec<usize>,
    pub dq: Vec<usize>,
    pub dqd: Vec<usize>,
}

impl Linearisation {
    /// The output nodes in the order `linearisation_terms` returns them.
    pub fn outputs(&self) -> Vec<usize> {
        self.mass_matrix.iter().chain(&self.dq).chain(&self.dqd).copied().collect()
    }
}

/// The velocity ratios G[d][k] = ∂q̇_d/∂q̇_k of a loop model's dependent coordinates (in `DEPENDENT` order) with
/// respect to its independent rates, read off the structured form's dependent rates q̇_d = Σ_k G[d][k] q̇_k by
/// forward mode (each derivative is the ratio's own node). On the constraint manifold they are also
/// ∂q_d/∂q_k, the direction in which the dependent coordinates follow an independent one. Empty for an open model.
pub fn loop_ratios(p: &mut Program, model: &Model, dependent_rates: &[usize]) -> Vec<Vec<usize>> {
    if dependent_rates.is_empty() {
        return Vec::new();
    }
    let tangents = Tangents::new(p, dependent_rates);
    let by_rate: Vec<Vec<usize>> = (0..model.dof()).map(|k| tangents.partial(p, Sym::Vel(k))).collect();
    (0..dependent_rates.len()).map(|d| by_rate.iter().map(|col| col[d]).collect()).collect()
}

/// The linearisation of a model's equations in one form (`terms`), by forward-mode derivatives of
/// Q = B τ − (M q̈ + h + g) with respect to each independent coordinate and each rate.
///
/// For a loop model (`ratios` from [`loop_ratios`], empty for an open one) the derivatives follow the
/// constraints: the direction of independent coordinate k seeds every dependent coordinate d with G[d][k], so
/// that ∂Q/∂q_k is the total derivative along the manifold with the independent rates, accelerations and inputs
/// held fixed (the dependent rates and accelerations are nodes of q and follow through their own derivatives).
/// The rates need no seed of this kind: the dependent rates are already nodes of the independent ones.
pub fn linearise(p: &mut Program, model: &Model, terms: &Terms, ratios: &[Vec<usize>]) -> Linearisation {
    let n = model.dof();
    let nu = model.inputs();
    let q: Vec<usize> = (0..n)
        .map(|i| {
            let products: Vec<usize> = (0..nu)
                .map(|j| {
                    let tau = p.expr(&Expr::sym(Sym::Input(j)));
                    p.mul(terms.input_matrix[i * nu + j], tau)
                })
                .collect();
            let applied = crate::structured::sum(p, products);
            p.sub(applied, terms.generalized_forces[i])
        })
        .collect();
    let tangents = Tangents::new(p, &q);
    let independent = model.independent();
    let dependent = model.dependent_coordinates();
    let by_coordinate: Vec<Vec<usize>> = independent
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            tangents.along(p, &|p: &mut Program, s: Sym| match s {
                Sym::Coord(j) if j == c => Some(p.num(Rational::ONE)),
                Sym::Coord(j) => dependent.iter().position(|&d| d == j).and_then(|d| ratios.get(d)).map(|g| g[k]),
                _ => None,
            })
        })
        .collect();
    let by_rate: Vec<Vec<usize>> = (0..n).map(|k| tangents.partial(p, Sym::Vel(k))).collect();
    let entry = |cols: &[Vec<usize>], i: usize, j: usize| cols[j][i];
    Linearisation {
        mass_matrix: terms.mass_matrix.clone(),
        dq: (0..n * n).map(|k| entry(&by_coordinate, k / n, k % n)).collect(),
        dqd: (0..n * n).map(|k| entry(&by_rate, k / n, k % n)).collect(),
    }
}

/// What this module and `crate::identification` add to a structured node table.
#[derive(Clone, Debug)]
pub struct Derived {
    /// The linearisation by the structured form (for a model without a recursive form) or by the recursive form.
    pub linearisation: Option<Linearisation>,
    pub tree_linearisation: Option<Linearisation>,
    /// How the recursive form's linearisation was built (the recursion or the forward mode, with both counts).
    pub method: Option<String>,
    /// The recursion's looped form, which `linearisation_terms` runs where the recursion is kept.
    pub recursion: Option<crate::tree_derivatives::Recursion>,
    /// Why `linearisation_terms` is not a straight-line program but forward mode at run time (dual numbers
    /// through `generalized_forces`, `emit::forward_mode`), when its program is too long.
    pub runtime: Option<String>,
    /// The regressor and the base parameters, or why the model has none.
    pub regressor: Result<crate::identification::ProgramRegressor, String>,
}

/// Adds the derivatives and the regressor to the structured node table `s`: of the recursive form where the
/// model has one (the cheaper of Carpentier and Mansard's recursion and the forward mode), else of the
/// structured form. (Differentiating the structured form as well costs generation time
/// and never won: its derivative programs are 2.5 to 4 times larger, e.g. 78,209 against 19,194 operations for
/// `linearisation_terms` of `chain_12`, and 191,973 against 59,874 for `human`.)
///
/// A linearisation whose straight-line code (for the looped recursion, its `linearisation_vectors`) would take
/// more than [`OPERATION_LIMIT`] operations is dropped, and `runtime` says why: the model's
/// `linearisation_terms` is then evaluated by forward mode at run time.
pub fn extend(model: &Model, s: &mut Structured) {
    let ratios = loop_ratios(&mut s.graph, model, &s.dependent_rates);
    let (mut linearisation, mut tree_linearisation, method, mut recursion) = match &s.tree {
        Some(t) => {
            let (l, method, looped) = cheaper_tree_linearisation(&mut s.graph, model, t);
            (None, Some(l), method, looped)
        }
        None => (Some(linearise(&mut s.graph, model, &s.sums, &ratios)), None, None, None),
    };
    let mut runtime = None;
    if let Some(l) = linearisation.as_ref().or(tree_linearisation.as_ref()) {
        // What the module holds as straight-line code: the recursion's per-body and per-joint vectors where it
        // runs looped (its loops are a few hundred bytes), else the whole program.
        let straight_line = match &recursion {
            Some(r) => r.bodies.iter().chain(&r.joints).copied().collect(),
            None => l.outputs(),
        };
        let cost = s.graph.with_outputs(straight_line).cost().total();
        if cost > OPERATION_LIMIT {
            runtime = Some(format!(
                "`linearisation_terms` is not a straight-line program for this model: the straight-line part of the derivatives of its {} form takes {cost} operations, more than the {OPERATION_LIMIT} up to which it is emitted. It evaluates `input_matrix` and `generalized_forces` in dual numbers instead (`generated::Dual`, {} directions a pass), which keeps the module small at several times the operations (see its cost below)",
                if tree_linearisation.is_some() { "recursive" } else { "structured" },
                crate::emit::forward_mode::WIDTH,
            ));
            (linearisation, tree_linearisation, recursion) = (None, None, None);
        }
    }
    let regressor = crate::identification::regressor(&mut s.graph, model, &s.sums, s.tree.as_ref(), s.closure.as_ref());
    s.derived = Some(Derived { linearisation, tree_linearisation, method, recursion, runtime, regressor });
}

/// The linearisation of a model with a recursive form: Carpentier and Mansard's recursion
/// (`crate::tree_derivatives`) or the forward mode of the recursive program, whichever takes fewer operations.
/// The second value says which was kept, with both counts, for the equations file.
fn cheaper_tree_linearisation(
    p: &mut Program,
    model: &Model,
    tree: &Terms,
) -> (Linearisation, Option<String>, Option<crate::tree_derivatives::Recursion>) {
    let forward = linearise(p, model, tree, &[]);
    let Some((recursion, looped)) = crate::tree_derivatives::linearise(p, model) else { return (forward, None, None) };
    let cost = |p: &Program, l: &Linearisation| p.with_outputs(l.outputs()).cost().total();
    let (by_recursion, by_forward) = (cost(p, &recursion), cost(p, &forward));
    if by_recursion > by_forward {
        let why = format!("The linearisation of the recursive form is the forward mode of the recursive program: {by_forward} operations, against {by_recursion} for Carpentier and Mansard's recursion in frame-0 spatial vectors (`tree_derivatives`)");
        return (forward, Some(why), None);
    }
    let mut why = format!("The linearisation of the recursive form is built by Carpentier and Mansard's recursion in frame-0 spatial vectors (`tree_derivatives`): {by_recursion} operations, against {by_forward} for the forward mode of the recursive program");
    if by_recursion <= LOOPED_ABOVE {
        return (recursion, Some(why), None);
    }
    why.push_str(&format!(". `linearisation_terms` runs it looped, past {LOOPED_ABOVE} operations: `linearisation_vectors` (each body's terms and each joint's motion vectors, straight-line) and the loops over the subtrees and the pairs of joints of `generated::recursion`"));
    (recursion, Some(why), Some(looped))
}

/// Above this many operations the recursion runs looped (`linearisation_vectors` and the loops of
/// `generated::recursion`), below it as one straight-line program. The loops do dense arithmetic (nothing is
/// folded), so they cost more operations, but far less machine code. Measured side by side with Pinocchio (two
/// runs each of `benchmarks/peers/run derivatives`): looped, `ur5` (4,512 operations straight-line) went from 0.26
/// and 0.27 of Pinocchio's time to 0.42 and 0.46 and `panda` (7,548) from 0.28–0.43 to 0.38 and 0.45, while
/// `chain_12` (11,400) went from 0.44–0.73 to 0.40 and 0.43, and the human (32,952, forward mode at run time
/// before) from 13.5 to 20.7 times Pinocchio's to 0.45 and 0.48.
pub const LOOPED_ABOVE: usize = 10_000;

/// The most operations the straight-line code of `linearisation_terms` may take (for the looped recursion, its
/// `linearisation_vectors`); above it the function is forward mode at run time. `etmicae`'s would take 30,285
/// (13,335 of the 31,282 lines of its module). The human's straight-line recursion would take 32,952: emitted, it
/// ran in 0.37 of Pinocchio's time, but its module grew from 82,575 to 101,985 lines, its generation from 1.7 s
/// to 2.3 s (past the 2 s that issue 11 sets) and the peak memory of the release build of `generated` from 1.17 GB
/// to 1.67 GB; looped, its `linearisation_vectors` takes 10,491 and the module 87,722 lines.
pub const OPERATION_LIMIT: usize = 25_000;

#[cfg(test)]
mod tests {
    use super::*;

    /// The derivative nodes of a small program against the derivative written out by hand, at a few points.
    #[test]
    fn forward_mode_matches_the_hand_derivative() {
        let (q, a) = (Expr::sym(Sym::Coord(0)), Expr::sym(Sym::Param(0)));
        // f = a q² sin(q) + 1/(2 + cos q) + q³.
        let f = a
            .clone()
            .mul(q.clone().pow(2))
            .mul(q.clone().sin())
            .add(Expr::int(2).add(q.clone().cos()).pow(-1))
            .add(q.clone().pow(3));
        let mut p = Program::new(&[f]);
        let out = p.outputs.clone();
        let d = Tangents::new(&p, &out).partial(&mut p, Sym::Coord(0));
        p.outputs = d;
        for x in [-1.3f64, 0.2, 2.1] {
            let value = |s: Sym| if s == Sym::Coord(0) { x } else { 0.7 };
            let expected =
                0.7 * (2.0 * x * x.sin() + x * x * x.cos()) + x.sin() / (2.0 + x.cos()).powi(2) + 3.0 * x * x;
            let got = p.eval(&value)[0];
            assert!((got - expected).abs() <= 1e-12 * (1.0 + expected.abs()), "{got} against {expected}");
        }
    }

    /// A direction the outputs do not depend on gives the zero node and adds no work.
    #[test]
    fn independent_directions_cost_nothing() {
        let q = Expr::sym(Sym::Coord(0));
        let mut p = Program::new(&[q.clone().sin().mul(Expr::sym(Sym::Param(1)))]);
        let out = p.outputs.clone();
        let before = p.nodes.len();
        let d = Tangents::new(&p, &out).partial(&mut p, Sym::Coord(1));
        assert_eq!(p.as_num(d[0]), Some(Rational::ZERO));
        assert!(p.nodes.len() <= before + 1, "only the zero node may be added");
    }
}
