//! Loop closure: the constraint Jacobian, the dependent velocities q̇_d = −Φ_d⁻¹ Φ_i q̇_i, and the mobility
//! check of the paper's Sec. 3.2 (coordinates minus the rank of Φ_q at the declared assembly pose).
//!
//! Φ_d⁻¹ is written as adj(Φ_d) / det(Φ_d). The determinant's parameter factor is divided out and its
//! trigonometric part gets a name, D1 = 1 / (that part). Each non-zero velocity ratio G[d, i] = ∂q̇_d/∂q̇_i
//! is a named symbol too, and so is each S[d, i, k] = ∂Ġ[d, i]/∂q̇_k: the equations are then polynomials in
//! these symbols and read like the paper's, whose Δ's are the ratios up to a length factor
//! (G[q3,q1] = (L1/L3) Δ3, G[q2,q1] = (L1/L2) Δ2). Emitted code computes each symbol once.

use crate::cas;
use crate::diagnostics::ModelError;
use crate::expr::{Expr, Sym};
use crate::model::Model;
use crate::simplify::{factor_out, simplify};

/// A named intermediate quantity of the closure, `Sym::Aux(k)`: the loop determinant's reciprocal D, a
/// velocity ratio G[d, i] = ∂q̇_d/∂q̇_i, or a rate S[d, i, k] = ∂Ġ[d, i]/∂q̇_k.
#[derive(Clone, Debug, PartialEq)]
pub struct Aux {
    pub name: String,
    /// Its value, in coordinates, parameters and earlier auxiliary symbols.
    pub definition: Expr,
    /// Its time derivative, where the equations need it.
    pub rate: Option<Expr>,
}

/// The closure of a model's loops; for a model without constraints, every coordinate is independent.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Closure {
    /// Φ(q), every constraint equation stacked in declaration order.
    pub residual: Vec<Expr>,
    /// Φ_d = ∂Φ/∂q_d, NC × NC.
    pub jacobian_dependent: Vec<Vec<Expr>>,
    /// The rate of every coordinate of q, in the independent velocities and the ratios G.
    pub rates: Vec<Expr>,
    /// The auxiliary symbols, in dependency order.
    pub aux: Vec<Aux>,
    /// The mobility: coordinates minus the rank of Φ_q at the assembly pose (and at random assembled poses).
    pub mobility: usize,
}

impl Closure {
    /// The name of a symbol in messages: the closure's own name (`D1`, `G[q3,q1]`, `S[q3,q1,q1]`) for an
    /// auxiliary symbol, the model's name for any other.
    pub fn sym_name(&self, model: &Model, s: Sym) -> String {
        match s {
            Sym::Aux(k) => self.aux.get(k).map(|a| a.name.clone()).unwrap_or_else(|| model.sym_name(s)),
            other => model.sym_name(other),
        }
    }

    /// Replaces every auxiliary symbol by its definition, recursively, with `f` applied to each definition.
    pub fn expand_aux(&self, e: &Expr, f: &impl Fn(&Expr) -> Expr) -> Expr {
        let mut defs: Vec<Expr> = Vec::new();
        for a in &self.aux {
            let d = f(&a.definition).subst(&|s| match s {
                Sym::Aux(k) => defs.get(k).cloned(),
                _ => None,
            });
            defs.push(d);
        }
        e.subst(&|s| match s {
            Sym::Aux(k) => defs.get(k).cloned(),
            _ => None,
        })
    }
}

fn det(m: &[Vec<Expr>]) -> Expr {
    match m.len() {
        0 => Expr::one(),
        1 => m[0][0].clone(),
        n => Expr::sum((0..n).map(|j| {
            let minor: Vec<Vec<Expr>> = m[1..]
                .iter()
                .map(|r| r.iter().enumerate().filter(|(c, _)| *c != j).map(|(_, e)| e.clone()).collect())
                .collect();
            let sign = if j % 2 == 0 { Expr::one() } else { Expr::int(-1) };
            sign.mul(m[0][j].clone()).mul(det(&minor))
        })),
    }
}

/// The adjugate (transposed cofactor matrix).
fn adjugate(m: &[Vec<Expr>]) -> Vec<Vec<Expr>> {
    let n = m.len();
    if n == 1 {
        return vec![vec![Expr::one()]];
    }
    (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    // adj[i][j] = (−1)^(i+j) det(minor without row j and column i).
                    let minor: Vec<Vec<Expr>> = (0..n)
                        .filter(|r| *r != j)
                        .map(|r| (0..n).filter(|c| *c != i).map(|c| m[r][c].clone()).collect())
                        .collect();
                    let sign = if (i + j) % 2 == 0 { Expr::one() } else { Expr::int(-1) };
                    sign.mul(det(&minor))
                })
                .collect()
        })
        .collect()
}

/// Numeric helpers for the assembly and mobility checks.
fn eval_at(e: &Expr, params: &[f64], q: &[f64]) -> f64 {
    e.eval(&|s| match s {
        Sym::Param(i) => params[i],
        Sym::Coord(i) => q[i],
        _ => 0.0,
    })
}

/// The rank of a dense matrix by Gaussian elimination with partial pivoting.
pub fn rank(mut a: Vec<Vec<f64>>) -> usize {
    let rows = a.len();
    let cols = a.first().map_or(0, Vec::len);
    let scale = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs())).max(f64::MIN_POSITIVE);
    let mut r = 0;
    for c in 0..cols {
        if r == rows {
            break;
        }
        let p = (r..rows).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs())).unwrap_or(r);
        if a[p][c].abs() <= 1e-9 * scale {
            continue;
        }
        a.swap(r, p);
        let pivot = a[r].clone();
        for row in a.iter_mut().take(rows).skip(r + 1) {
            let f = row[c] / pivot[c];
            for (x, &y) in row[c..cols].iter_mut().zip(&pivot[c..cols]) {
                *x -= f * y;
            }
        }
        r += 1;
    }
    r
}

/// Solves a small dense system; None when it is singular.
pub(crate) fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[p][c].abs() < 1e-14 {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        let (pivot, pivot_b) = (a[c].clone(), b[c]);
        for (row, bi) in a.iter_mut().zip(b.iter_mut()).take(n).skip(c + 1) {
            let f = row[c] / pivot[c];
            for (x, &y) in row[c..n].iter_mut().zip(&pivot[c..n]) {
                *x -= f * y;
            }
            *bi -= f * pivot_b;
        }
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        x[i] = (b[i] - (i + 1..n).map(|k| a[i][k] * x[k]).sum::<f64>()) / a[i][i];
    }
    Some(x)
}

/// Closes the loops numerically by Newton's method on the dependent coordinates, from `q`.
pub(crate) fn close_numerically(
    residual: &[Expr],
    phi_d: &[Vec<Expr>],
    dependent: &[usize],
    params: &[f64],
    mut q: Vec<f64>,
) -> Option<Vec<f64>> {
    for _ in 0..50 {
        let r: Vec<f64> = residual.iter().map(|e| eval_at(e, params, &q)).collect();
        if r.iter().all(|x| x.abs() < 1e-13) {
            return Some(q);
        }
        let jd: Vec<Vec<f64>> = phi_d.iter().map(|row| row.iter().map(|e| eval_at(e, params, &q)).collect()).collect();
        let step = solve(jd, r)?;
        for (k, &i) in dependent.iter().enumerate() {
            q[i] -= step[k];
        }
    }
    None
}

impl Closure {
    /// An assembled pose near `q`, for numeric checks of later stages.
    pub fn assemble(&self, model: &Model, params: &[f64], q: Vec<f64>) -> Option<Vec<f64>> {
        close_numerically(&self.residual, &self.jacobian_dependent, &model.dependent_coordinates(), params, q)
    }
}

/// A small deterministic generator for the random assembled poses of the mobility check.
pub(crate) fn next(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    (z ^ (z >> 31)) as f64 / u64::MAX as f64
}

/// Derives the closure of a model's loops and checks its assembly pose and mobility.
pub fn closure(model: &Model) -> Result<Closure, ModelError> {
    let nq = model.nq();
    let independent = model.independent();
    let dependent = model.dependent_coordinates();
    let residual: Vec<Expr> = simplify(model.constraints.iter().flat_map(|c| c.residual.clone()).collect());
    let coords: Vec<Sym> = (0..nq).map(Sym::Coord).collect();
    let phi_q: Vec<Vec<Expr>> = cas::jacobian(residual.clone(), coords).into_iter().map(simplify).collect();
    let pick = |cols: &[usize]| -> Vec<Vec<Expr>> {
        phi_q.iter().map(|r| cols.iter().map(|&c| r[c].clone()).collect()).collect()
    };
    let phi_d = pick(&dependent);
    let phi_i = pick(&independent);

    let mut rates: Vec<Expr> = vec![Expr::zero(); nq];
    for (k, &j) in independent.iter().enumerate() {
        rates[j] = Expr::sym(Sym::Vel(k));
    }
    let mut aux: Vec<Aux> = Vec::new();
    if !dependent.is_empty() {
        if dependent.len() > SYMBOLIC_LIMIT {
            return Err(ModelError::new(
                format!(
                    "{} dependent coordinates: the symbolic closure takes at most {SYMBOLIC_LIMIT} per model",
                    dependent.len()
                ),
                model.constraints.first().map(|c| c.span.clone()),
            )
            .hint("this is the expanded form's limit; such a model gets the structured form, which solves each loop at run time"));
        }
        let d = simplify(vec![det(&phi_d)]).remove(0);
        if d.is_zero() {
            return Err(ModelError::new(
                "the dependent coordinates cannot be solved for: det Φ_d is identically zero",
                model.constraints.first().map(|c| c.span.clone()),
            )
            .hint("choose as dependent the coordinates that the loop really fixes"));
        }
        let (factor, part) = factor_out(&d);
        let inv = if part.any_sym(|s| matches!(s, Sym::Coord(_))) {
            aux.push(Aux { name: "D1".to_string(), definition: part.clone().pow(-1), rate: None });
            factor.pow(-1).mul(Expr::sym(Sym::Aux(0)))
        } else {
            factor.mul(part.clone()).pow(-1)
        };
        let adj = adjugate(&phi_d);
        // The velocity ratios G[d, i], each a named symbol where it is not identically zero.
        let mut ratios: Vec<Vec<Option<usize>>> = Vec::new();
        for (r, &j) in dependent.iter().enumerate() {
            let defs: Vec<Expr> = simplify(
                (0..independent.len())
                    .map(|k| {
                        Expr::sum((0..dependent.len()).map(|c| adj[r][c].clone().mul(phi_i[c][k].clone())))
                            .mul(inv.clone())
                            .neg()
                    })
                    .collect(),
            );
            let mut row = Vec::new();
            let mut rate = Vec::new();
            for (k, def) in defs.into_iter().enumerate() {
                if def.is_zero() {
                    row.push(None);
                    continue;
                }
                let name = format!("G[{},{}]", model.coordinates[j].name, model.coordinates[independent[k]].name);
                aux.push(Aux { name, definition: def, rate: None });
                row.push(Some(aux.len() - 1));
                rate.push(Expr::sym(Sym::Aux(aux.len() - 1)).mul(Expr::sym(Sym::Vel(k))));
            }
            rates[j] = Expr::sum(rate);
            ratios.push(row);
        }
        // The rate of D, then of every ratio: Ġ[d, i] = Σ_k S[d, i, k] q̇_k with S named where non-zero.
        let coords: Vec<Sym> = (0..nq).map(Sym::Coord).collect();
        let along = |e: &Expr, rates: &[Expr]| -> Expr {
            let grad = cas::jacobian(vec![e.clone()], coords.clone()).remove(0);
            Expr::sum(grad.into_iter().zip(rates).map(|(g, r)| g.mul(r.clone())))
        };
        if let Some(d) = aux.first_mut().filter(|a| a.name == "D1") {
            let dden = along(&part, &rates);
            d.rate = Some(simplify(vec![Expr::sym(Sym::Aux(0)).pow(2).mul(dden).neg()]).remove(0));
        }
        for (r, &j) in dependent.iter().enumerate() {
            for (i, slot) in ratios[r].iter().enumerate() {
                let Some(a) = *slot else { continue };
                let def = aux[a].definition.clone();
                let mut rate = along(&def, &rates);
                if let Some(dr) = aux.first().filter(|x| x.name == "D1").and_then(|x| x.rate.clone()) {
                    let dd = cas::jacobian(vec![def.clone()], vec![Sym::Aux(0)]).remove(0).remove(0);
                    rate = rate.add(dd.mul(dr));
                }
                let per_velocity = cas::jacobian(vec![rate], (0..independent.len()).map(Sym::Vel).collect()).remove(0);
                let mut terms = Vec::new();
                for (k, sdef) in simplify(per_velocity).into_iter().enumerate() {
                    if sdef.is_zero() {
                        continue;
                    }
                    let name = format!(
                        "S[{},{},{}]",
                        model.coordinates[j].name,
                        model.coordinates[independent[i]].name,
                        model.coordinates[independent[k]].name
                    );
                    aux.push(Aux { name, definition: sdef, rate: None });
                    terms.push(Expr::sym(Sym::Aux(aux.len() - 1)).mul(Expr::sym(Sym::Vel(k))));
                }
                aux[a].rate = Some(Expr::sum(terms));
            }
        }
        // The rates of the S symbols, for gradients along the manifold (linearisation): differentiate each
        // definition along q, through D1 and through the ratios G.
        let first_s = aux.iter().position(|a| a.name.starts_with("S[")).unwrap_or(aux.len());
        for s_index in first_s..aux.len() {
            let def = aux[s_index].definition.clone();
            let mut rate = along(&def, &rates);
            let inner: Vec<(usize, Expr)> =
                aux[..first_s].iter().enumerate().filter_map(|(k, a)| a.rate.clone().map(|r| (k, r))).collect();
            let partials = cas::jacobian(vec![def], inner.iter().map(|(k, _)| Sym::Aux(*k)).collect()).remove(0);
            for ((_, r), d) in inner.iter().zip(partials) {
                rate = rate.add(d.mul(r.clone()));
            }
            aux[s_index].rate = Some(simplify(vec![rate]).remove(0));
        }
    }

    let mobility = check_assembly(model, &residual, &phi_q, &phi_d)?;
    Ok(Closure { residual, jacobian_dependent: phi_d, rates, aux, mobility })
}

/// The most dependent coordinates the symbolic closure ([`closure`]) names intermediates for; a model with more
/// is not expanded, and its loops are closed at run time by the structured form (`crate::structured_loops`).
pub const SYMBOLIC_LIMIT: usize = 3;

/// The closure without its symbolic intermediates, for a model whose forms are not expanded: Φ, Φ_d and the
/// rates of the independent coordinates (the dependent rates are left zero, since the structured form computes
/// them at run time), with the same checks of the assembly pose and the mobility as [`closure`].
pub fn checked(model: &Model) -> Result<Closure, ModelError> {
    let nq = model.nq();
    let residual: Vec<Expr> = simplify(model.constraints.iter().flat_map(|c| c.residual.clone()).collect());
    let coords: Vec<Sym> = (0..nq).map(Sym::Coord).collect();
    let phi_q: Vec<Vec<Expr>> = cas::jacobian(residual.clone(), coords).into_iter().map(simplify).collect();
    let dependent = model.dependent_coordinates();
    let phi_d: Vec<Vec<Expr>> = phi_q.iter().map(|r| dependent.iter().map(|&c| r[c].clone()).collect()).collect();
    let mut rates: Vec<Expr> = vec![Expr::zero(); nq];
    for (k, j) in model.independent().into_iter().enumerate() {
        rates[j] = Expr::sym(Sym::Vel(k));
    }
    let mobility = check_assembly(model, &residual, &phi_q, &phi_d)?;
    Ok(Closure { residual, jacobian_dependent: phi_d, rates, aux: Vec::new(), mobility })
}

/// The independent loops of a model: groups of constraint equations (rows of Φ, in order) with the dependent
/// coordinates they fix (indices into `q`, in order), such that Φ_d is block diagonal with these blocks. Two
/// equations are in one loop when they share a dependent coordinate, directly or through others. `None` when a
/// group has not as many equations as dependent coordinates.
pub fn loops(model: &Model) -> Option<Vec<(Vec<usize>, Vec<usize>)>> {
    let rows: Vec<Expr> = model.constraints.iter().flat_map(|c| c.residual.clone()).collect();
    let dependent = model.dependent_coordinates();
    let uses: Vec<Vec<usize>> = rows
        .iter()
        .map(|e| dependent.iter().copied().filter(|&d| e.any_sym(|s| s == Sym::Coord(d))).collect())
        .collect();
    // Union of equations by shared dependent coordinates (a small fixed-point merge, in order).
    let mut group: Vec<usize> = (0..rows.len()).collect();
    loop {
        let mut changed = false;
        for a in 0..rows.len() {
            for b in a + 1..rows.len() {
                if group[a] != group[b] && uses[a].iter().any(|d| uses[b].contains(d)) {
                    let (keep, drop) = (group[a].min(group[b]), group[a].max(group[b]));
                    group.iter_mut().filter(|g| **g == drop).for_each(|g| *g = keep);
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    let mut out: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
    for g in 0..rows.len() {
        let eqs: Vec<usize> = (0..rows.len()).filter(|&r| group[r] == g).collect();
        if eqs.is_empty() {
            continue;
        }
        let deps: Vec<usize> = dependent.iter().copied().filter(|d| eqs.iter().any(|&r| uses[r].contains(d))).collect();
        if deps.len() != eqs.len() {
            return None;
        }
        out.push((eqs, deps));
    }
    // Every dependent coordinate must be fixed by some loop.
    (out.iter().map(|(_, d)| d.len()).sum::<usize>() == dependent.len()).then_some(out)
}

/// Checks the declared assembly pose (closed, Φ_d regular) for every parameter set and returns the mobility.
fn check_assembly(
    model: &Model,
    residual: &[Expr],
    phi_q: &[Vec<Expr>],
    phi_d: &[Vec<Expr>],
) -> Result<usize, ModelError> {
    let nq = model.nq();
    let independent = model.independent();
    let dependent = model.dependent_coordinates();
    // The assembly pose, for every parameter set, and the mobility there.
    let span =
        model.assembly.as_ref().map(|a| a.span.clone()).or_else(|| model.constraints.first().map(|c| c.span.clone()));
    let mut mobility = nq;
    if !model.constraints.is_empty() {
        let assembly = model
            .assembly
            .as_ref()
            .ok_or_else(|| ModelError::new("a model with constraints needs an [assembly] pose", span.clone()))?;
        let used: Vec<usize> =
            (0..nq).filter(|&i| residual.iter().any(|e| e.any_sym(|s| s == Sym::Coord(i)))).collect();
        let missing: Vec<&str> = used
            .iter()
            .filter(|&&i| assembly.values[i].is_none())
            .map(|&i| model.coordinates[i].name.as_str())
            .collect();
        if !missing.is_empty() {
            return Err(ModelError::new(format!("the assembly pose gives no value to {}", missing.join(", ")), span)
                .hint("give every coordinate the constraints use a value at which the loops close"));
        }
        if model.parameter_sets.is_empty() {
            return Err(ModelError::new(
                "a model with constraints needs a parameter set to check its assembly pose",
                span,
            )
            .hint("add a [[parameter_sets]] entry"));
        }
        let q0: Vec<f64> = assembly.values.iter().map(|v| v.unwrap_or(0.0)).collect();
        let mut ranks = Vec::new();
        for set in &model.parameter_sets {
            let res: Vec<f64> = residual.iter().map(|e| eval_at(e, &set.values, &q0)).collect();
            let worst = res.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            if worst > 1e-9 {
                return Err(ModelError::new(
                    format!(
                        "the assembly pose does not close the loop with parameter set `{}`: |Φ| = {worst:.3e}",
                        set.name
                    ),
                    span,
                )
                .hint("give an assembled pose, or parameters (such as the ground link) that close the loop there"));
            }
            let jd: Vec<Vec<f64>> =
                phi_d.iter().map(|r| r.iter().map(|e| eval_at(e, &set.values, &q0)).collect()).collect();
            if rank(jd) < dependent.len() {
                let names: Vec<&str> = dependent.iter().map(|&i| model.coordinates[i].name.as_str()).collect();
                return Err(ModelError::new(format!("Φ_d is singular at the declared assembly pose: {} cannot be the dependent coordinates there (parameter set `{}`)", names.join(", "), set.name), span)
                    .hint("the loop is at a singular configuration; choose other dependent coordinates or another assembly pose"));
            }
            let full = |q: &[f64]| -> Vec<Vec<f64>> {
                phi_q.iter().map(|r| r.iter().map(|e| eval_at(e, &set.values, q)).collect()).collect()
            };
            ranks.push(rank(full(&q0)));
            // Confirm at random assembled poses near the declared one: move the independent coordinates,
            // close the loop by Newton's method, and take the rank again.
            let mut state = 0x5EED_u64;
            for _ in 0..4 {
                let mut q = q0.clone();
                for &i in &independent {
                    q[i] += 0.4 * (next(&mut state) - 0.5);
                }
                if let Some(q) = close_numerically(residual, phi_d, &dependent, &set.values, q) {
                    ranks.push(rank(full(&q)));
                }
            }
        }
        let r0 = ranks[0];
        if ranks.iter().any(|&r| r != r0) {
            return Err(ModelError::new(
                format!("the rank of the constraint Jacobian changes between assembled poses ({ranks:?})"),
                span,
            )
            .hint("the declared assembly pose is a singular configuration of the loop; declare a regular one"));
        }
        mobility = nq - r0;
    }
    if mobility != independent.len() {
        let names: Vec<&str> = independent.iter().map(|&i| model.coordinates[i].name.as_str()).collect();
        return Err(ModelError::new(
            format!("the mechanism's mobility is {mobility}, but it declares {} independent coordinates ({})", independent.len(), names.join(", ")),
            span,
        )
        .hint("declare as many independent coordinates as the mobility; mark the others `dependent = true` and close them with constraints"));
    }
    Ok(mobility)
}
