//! Closed loops in the structured form: the dependent rates and accelerations as program nodes, solved at run
//! time from the constraint Jacobian at the current q, one small unrolled solve per independent loop.
//!
//! For each loop (a block of Φ_d, found by `closure::loops`) with equations E and dependent coordinates D,
//! Φ_q = ∂Φ/∂q is formed by forward-mode differentiation of the constraint residuals' nodes, and Φ_D⁻¹ is
//! adj(Φ_D) / det(Φ_D) by cofactors (at most three dependent coordinates per loop). Then
//!
//! ```text
//! q̇_D = G q̇_i,        G = −Φ_D⁻¹ Φ_i                (the velocity ratios, one node per entry)
//! q̈_D = G q̈_i + γ,    γ = −Φ_D⁻¹ (Φ̇_q q̇)           (Φ̇_q by the time derivative of the Φ_q nodes)
//! ```
//!
//! The structured form's time derivative maps each dependent coordinate to its rate node and is seeded with the
//! rate's derivative q̈_D, so u_k, C_k = ∂u_k/∂q̇_i (through G) and u̇_k of a body that moves with a dependent
//! coordinate follow from the same forward-mode rules as an open model's, and every loop quantity stays an
//! ordinary program node (so forward-mode differentiation of the DAG applies to it too). No CAS is involved.

use crate::expr::{Expr, Rational, Sym};
use crate::model::Model;
use crate::program::{Node, Program};
use crate::structured::Differentiator;

/// The most dependent coordinates one loop may have for its unrolled cofactor solve.
pub const LOOP_LIMIT: usize = 3;

/// The run-time closure of a model's loops, as nodes of the structured program.
#[derive(Clone, Debug)]
pub struct LoopNodes {
    /// The rate of every coordinate of q: q̇_i for an independent one, Σ_i G[d, i] q̇_i for a dependent one.
    pub rates: Vec<usize>,
    /// For each dependent coordinate, in order: its rate node and its acceleration G q̈_i + γ.
    pub accelerations: Vec<(usize, usize)>,
    /// The rates of the dependent coordinates, in `DEPENDENT` order.
    pub dependent_rates: Vec<usize>,
}

/// 1 / x, folded when x is a non-zero number.
fn recip(p: &mut Program, x: usize) -> usize {
    match p.as_num(x) {
        Some(r) if !r.is_zero() => p.num(r.recip()),
        _ => p.node(Node::Recip(x)),
    }
}

/// The determinant of a square matrix of nodes (n ≤ 3), by cofactors along the first row.
fn det(p: &mut Program, m: &[Vec<usize>]) -> usize {
    match m.len() {
        0 => p.num(Rational::ONE),
        1 => m[0][0],
        n => {
            let mut acc = p.num(Rational::ZERO);
            for j in 0..n {
                let minor: Vec<Vec<usize>> = m[1..]
                    .iter()
                    .map(|r| r.iter().enumerate().filter(|(c, _)| *c != j).map(|(_, &e)| e).collect())
                    .collect();
                let d = det(p, &minor);
                let t = p.mul(m[0][j], d);
                acc = if j % 2 == 0 { p.add(acc, t) } else { p.sub(acc, t) };
            }
            acc
        }
    }
}

/// The adjugate adj(m), with adj[i][j] = (−1)^(i+j) det(m without row j and column i).
fn adjugate(p: &mut Program, m: &[Vec<usize>]) -> Vec<Vec<usize>> {
    let n = m.len();
    if n == 1 {
        return vec![vec![p.num(Rational::ONE)]];
    }
    (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    let minor: Vec<Vec<usize>> = (0..n)
                        .filter(|r| *r != j)
                        .map(|r| (0..n).filter(|c| *c != i).map(|c| m[r][c]).collect())
                        .collect();
                    let d = det(p, &minor);
                    if (i + j) % 2 == 0 {
                        d
                    } else {
                        p.neg(d)
                    }
                })
                .collect()
        })
        .collect()
}

/// −r Σ_b adj[a][b] v[b]: row `a` of −Φ_D⁻¹ v, with r = 1 / det Φ_D.
fn solved(p: &mut Program, r: usize, adj: &[Vec<usize>], a: usize, v: &[usize]) -> usize {
    let s = crate::structured::dot(p, &adj[a], v);
    let t = p.mul(r, s);
    p.neg(t)
}

/// The loop closure of `model` on the program `p`: every coordinate's rate and the dependent accelerations.
/// For an open model every rate is its velocity. `None` when the loops cannot be separated into blocks of at
/// most [`LOOP_LIMIT`] dependent coordinates with as many equations.
pub fn loop_nodes(p: &mut Program, model: &Model) -> Option<LoopNodes> {
    let nq = model.nq();
    let independent = model.independent();
    let mut rates: Vec<usize> = vec![p.num(Rational::ZERO); nq];
    for (k, &j) in independent.iter().enumerate() {
        rates[j] = p.expr(&Expr::sym(Sym::Vel(k)));
    }
    if model.dependent_coordinates().is_empty() {
        return Some(LoopNodes { rates, accelerations: Vec::new(), dependent_rates: Vec::new() });
    }
    let blocks = crate::closure::loops(model)?;
    if blocks.iter().any(|(_, d)| d.len() > LOOP_LIMIT) {
        return None;
    }
    // Φ_q, by forward-mode differentiation of each residual with respect to each coordinate.
    let rows: Vec<usize> = model.constraints.iter().flat_map(|c| c.residual.iter()).map(|e| p.expr(e)).collect();
    let mut by_coord: Vec<Differentiator> = (0..nq).map(|_| Differentiator::new()).collect();
    let jacobian: Vec<Vec<usize>> = rows
        .iter()
        .map(|&r| {
            (0..nq)
                .map(|j| {
                    by_coord[j].d(p, r, &|p: &mut Program, s: Sym| (s == Sym::Coord(j)).then(|| p.num(Rational::ONE)))
                })
                .collect()
        })
        .collect();
    // Per loop: 1/det Φ_D, adj Φ_D, and the velocity ratios G.
    struct Solved {
        eqs: Vec<usize>,
        deps: Vec<usize>,
        r: usize,
        adj: Vec<Vec<usize>>,
        ratios: Vec<Vec<usize>>,
    }
    let mut solved_loops = Vec::new();
    for (eqs, deps) in blocks {
        let phi_d: Vec<Vec<usize>> = eqs.iter().map(|&e| deps.iter().map(|&d| jacobian[e][d]).collect()).collect();
        let d = det(p, &phi_d);
        let r = recip(p, d);
        let adj = adjugate(p, &phi_d);
        let ratios: Vec<Vec<usize>> = (0..deps.len())
            .map(|a| {
                independent
                    .iter()
                    .map(|&i| {
                        let column: Vec<usize> = eqs.iter().map(|&e| jacobian[e][i]).collect();
                        solved(p, r, &adj, a, &column)
                    })
                    .collect()
            })
            .collect();
        for (a, &dcoord) in deps.iter().enumerate() {
            let terms: Vec<usize> = ratios[a].iter().zip(&independent).map(|(&g, &i)| p.mul(g, rates[i])).collect();
            rates[dcoord] = crate::structured::sum(p, terms);
        }
        solved_loops.push(Solved { eqs, deps, r, adj, ratios });
    }
    // γ = −Φ_D⁻¹ (Φ̇_q q̇), with Φ̇_q the time derivative of the Φ_q nodes along every coordinate's rate.
    let leaf_rates = rates.clone();
    let along = move |_: &mut Program, s: Sym| match s {
        Sym::Coord(j) => leaf_rates.get(j).copied(),
        _ => None,
    };
    let mut time = Differentiator::new();
    let mut accelerations = Vec::new();
    let mut by_coordinate: Vec<Option<(usize, usize)>> = vec![None; nq];
    for l in &solved_loops {
        let products: Vec<usize> = l
            .eqs
            .iter()
            .map(|&e| {
                let terms: Vec<usize> = (0..nq)
                    .map(|j| {
                        let djac = time.d(p, jacobian[e][j], &along);
                        p.mul(djac, rates[j])
                    })
                    .collect();
                crate::structured::sum(p, terms)
            })
            .collect();
        for (a, &dcoord) in l.deps.iter().enumerate() {
            let gamma = solved(p, l.r, &l.adj, a, &products);
            let mut acc = gamma;
            for (k, &g) in l.ratios[a].iter().enumerate() {
                let qdd = p.expr(&Expr::sym(Sym::Acc(k)));
                let t = p.mul(g, qdd);
                acc = p.add(acc, t);
            }
            by_coordinate[dcoord] = Some((rates[dcoord], acc));
        }
    }
    let dependent_rates: Vec<usize> = model.dependent_coordinates().iter().map(|&d| rates[d]).collect();
    accelerations.extend(by_coordinate.into_iter().flatten());
    Some(LoopNodes { rates, accelerations, dependent_rates })
}
