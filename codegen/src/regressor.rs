//! The inertial-parameter regressor: M q̈ + h + g = Y(q, q̇, q̈) θ, with θ the parameters the model declares
//! in kg or kg m² (masses and moments of inertia), and the base parameters: the regrouped combinations of θ
//! that the equations can identify.
//!
//! Y = ∂(M q̈ + h + g)/∂θ, and the generator checks that the equations are linear in θ. Regrouping follows
//! the spirit of SYMORO's rules, symbolically: a column that is identically zero belongs to an
//! unidentifiable parameter, and a column proportional to an earlier one (by a factor in the other
//! parameters) merges into it, so that `m1` and `m3` of a parallelogram become the base parameter
//! `m1 + m3`. A column that is a combination of several earlier ones (found from numeric samples at random
//! states, with small rational coefficients, then confirmed symbolically) spreads its parameter over theirs,
//! so that a leg's `i4y` and `i4z` become the identifiable `i4y - i4z` and a sum with `i1 + i3`.

use crate::cas;
use crate::closure::{next, solve, Closure};
use crate::expr::{Expr, Sym};
use crate::model::Model;
use crate::simplify::{factor_out, simplify};

/// One base parameter: Σ coefficient × θ_member, and its regressor column.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseParameter {
    /// (index into `Regressor::theta`, coefficient in the other parameters).
    pub members: Vec<(usize, Expr)>,
    pub column: Vec<Expr>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Regressor {
    /// The parameter index of every θ_j, in declaration order.
    pub theta: Vec<usize>,
    /// Y's columns, DOF entries each.
    pub columns: Vec<Vec<Expr>>,
    pub base: Vec<BaseParameter>,
    /// θ entries with an identically zero column: they do not affect the equations.
    pub unidentifiable: Vec<usize>,
}

/// Whether a parameter is inertial: a mass or a moment of inertia, by its unit.
pub fn is_inertial(model: &Model, i: usize) -> bool {
    matches!(model.parameters[i].unit.trim(), "kg" | "kg m^2" | "kg*m^2" | "kg m2")
}

/// The factor `c` with `a = c b`, if the two canonical columns are proportional by a factor free of the
/// kinematic symbols.
fn proportional(a: &[Expr], b: &[Expr]) -> Option<Expr> {
    // The first non-zero entry of b fixes the candidate factor from the entry's common parameter factor.
    let k = b.iter().position(|e| !e.is_zero())?;
    if a[k].is_zero() {
        return None;
    }
    let (fa, ra) = factor_out(&a[k]);
    let (fb, rb) = factor_out(&b[k]);
    if simplify(vec![ra.clone().sub(rb.clone())]).remove(0).is_zero() || simplify(vec![ra.add(rb)]).remove(0).is_zero()
    {
        let c = simplify(vec![fa.mul(fb.pow(-1))]).remove(0);
        let sign_checked = a.iter().zip(b).map(|(x, y)| x.clone().sub(c.clone().mul(y.clone()))).collect();
        if simplify(sign_checked).iter().all(Expr::is_zero) {
            return Some(c);
        }
        let c = c.neg();
        let checked = a.iter().zip(b).map(|(x, y)| x.clone().sub(c.clone().mul(y.clone()))).collect();
        if simplify(checked).iter().all(Expr::is_zero) {
            return Some(c);
        }
    }
    None
}

/// Samples of Y's columns at random states, in groups that share one draw of the parameters:
/// `groups[g] = (parameters, samples[column])`, each sample stacking the DOF entries of every state.
fn sample_columns(
    model: &Model,
    closure: &Closure,
    columns: &[Vec<Expr>],
    theta: &[usize],
) -> Vec<(Vec<f64>, Vec<Vec<f64>>)> {
    let expanded: Vec<Vec<Expr>> =
        columns.iter().map(|c| c.iter().map(|e| closure.expand_aux(e, &|d: &Expr| d.clone())).collect()).collect();
    let mut groups = Vec::new();
    let mut state = 0xBA5E_u64;
    let sets: Vec<Vec<f64>> = if model.parameter_sets.is_empty() {
        vec![vec![1.0; model.parameters.len()]]
    } else {
        model.parameter_sets.iter().map(|s| s.values.clone()).collect()
    };
    // Closed-loop models vary their geometry less, so that the loops still close near the assembly pose.
    let spread = if model.constraints.is_empty() { 1.0 } else { 0.1 };
    let draws = 16;
    for set in &sets {
        for _ in 0..draws {
            // Open models also vary their geometry, so that factors in the lengths are told apart from numbers.
            let mut params = set.clone();
            for (i, v) in params.iter_mut().enumerate() {
                if !theta.contains(&i) {
                    *v *= 1.0 + spread * (next(&mut state) - 0.5);
                }
            }
            let mut out = vec![Vec::new(); columns.len()];
            for _ in 0..12 {
                let mut q: Vec<f64> = model
                    .assembly
                    .as_ref()
                    .map(|a| a.values.iter().map(|v| v.unwrap_or(0.0)).collect())
                    .unwrap_or_else(|| vec![0.0; model.nq()]);
                for i in model.independent() {
                    q[i] += 1.2 * (next(&mut state) - 0.5);
                }
                let Some(q) = closure.assemble(model, &params, q) else { continue };
                let qd: Vec<f64> = (0..model.dof()).map(|_| 4.0 * (next(&mut state) - 0.5)).collect();
                let qdd: Vec<f64> = (0..model.dof()).map(|_| 20.0 * (next(&mut state) - 0.5)).collect();
                let value = |s: Sym| match s {
                    Sym::Param(i) => params[i],
                    Sym::Coord(i) => q[i],
                    Sym::Vel(k) => qd[k],
                    Sym::Acc(k) => qdd[k],
                    _ => 0.0,
                };
                for (c, col) in expanded.iter().enumerate() {
                    out[c].extend(col.iter().map(|e| e.eval(&value)));
                }
            }
            if !out[0].is_empty() {
                groups.push((params, out));
            }
        }
    }
    groups
}

/// The rational with a small denominator nearest `x`, if it is within `1e-9` of it.
pub(crate) fn small_rational(x: f64) -> Option<Expr> {
    for den in 1..=12i128 {
        let num = (x * den as f64).round();
        // The numerator is a rounded float; one beyond i64 is no small rational (and `as` would saturate).
        if num.abs() < 9.0e18 && (num / den as f64 - x).abs() <= 1e-9 * (1.0 + x.abs()) {
            return Some(Expr::Num(crate::expr::Rational::new(num as i128, den)));
        }
    }
    None
}

/// The least-squares coefficients of `sample ≈ Σ c_i kept_i` (modified Gram–Schmidt QR, which keeps the
/// accuracy that normal equations would square away), if the fit is exact to rounding.
pub(crate) fn fit(sample: &[f64], kept: &[&[f64]]) -> Option<Vec<f64>> {
    Basis::new(kept)?.fit(sample)
}

/// The QR factors of a set of columns, computed once and used to fit any number of samples.
pub(crate) struct Basis {
    q: Vec<Vec<f64>>,
    r: Vec<Vec<f64>>,
}

impl Basis {
    /// The factors of `kept`; `None` if its columns are not independent to rounding.
    pub(crate) fn new(kept: &[&[f64]]) -> Option<Basis> {
        let k = kept.len();
        let mut q: Vec<Vec<f64>> = kept.iter().map(|c| c.to_vec()).collect();
        let mut r = vec![vec![0.0; k]; k];
        for i in 0..k {
            for j in 0..i {
                let d: f64 = q[j].iter().zip(&q[i]).map(|(a, b)| a * b).sum();
                r[j][i] = d;
                let qj = q[j].clone();
                q[i].iter_mut().zip(&qj).for_each(|(x, y)| *x -= d * y);
            }
            let norm = q[i].iter().map(|x| x * x).sum::<f64>().sqrt();
            let size = kept[i].iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm <= 1e-10 * size.max(f64::MIN_POSITIVE) {
                return None;
            }
            r[i][i] = norm;
            q[i].iter_mut().for_each(|x| *x /= norm);
        }
        Some(Basis { q, r })
    }

    /// The coefficients of `sample` in the columns, if the fit is exact to rounding.
    pub(crate) fn fit(&self, sample: &[f64]) -> Option<Vec<f64>> {
        let k = self.q.len();
        let mut rest = sample.to_vec();
        let mut y = vec![0.0; k];
        for (yi, qi) in y.iter_mut().zip(&self.q) {
            *yi = qi.iter().zip(&rest).map(|(a, b)| a * b).sum();
            rest.iter_mut().zip(qi).for_each(|(x, v)| *x -= *yi * v);
        }
        let scale = sample.iter().map(|v| v * v).sum::<f64>().sqrt().max(f64::MIN_POSITIVE);
        if rest.iter().map(|v| v * v).sum::<f64>().sqrt() > 1e-9 * scale {
            return None;
        }
        let mut c = vec![0.0; k];
        for i in (0..k).rev() {
            c[i] = (y[i] - (i + 1..k).map(|j| self.r[i][j] * c[j]).sum::<f64>()) / self.r[i][i];
        }
        Some(c)
    }
}

/// A coefficient `r Π p^e` (small rational r, integer exponents) that matches `values[g]` for every draw
/// of the parameters `params[g]`, found by a least-squares fit of the logarithms.
pub(crate) fn monomial_fit(model: &Model, theta: &[usize], params: &[Vec<f64>], values: &[f64]) -> Option<Expr> {
    if values.iter().all(|v| v.abs() < 1e-9) {
        return Some(Expr::zero());
    }
    if values.iter().any(|v| v.abs() < 1e-9) {
        return None;
    }
    let free: Vec<usize> = (0..model.parameters.len())
        .filter(|i| !theta.contains(i) && params.iter().any(|p| p[*i] != params[0][*i]))
        .collect();
    let rows: Vec<Vec<f64>> =
        params.iter().map(|p| std::iter::once(1.0).chain(free.iter().map(|&i| p[i].abs().ln())).collect()).collect();
    let n = free.len() + 1;
    let a: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| rows.iter().map(|r| r[i] * r[j]).sum()).collect()).collect();
    let b: Vec<f64> = (0..n).map(|i| rows.iter().zip(values).map(|(r, v)| r[i] * v.abs().ln()).sum()).collect();
    let x = solve(a, b)?;
    let exponents: Vec<i64> = x[1..].iter().map(|e| e.round() as i64).collect();
    if x[1..].iter().zip(&exponents).any(|(e, r)| (e - *r as f64).abs() > 1e-6) {
        return None;
    }
    let factor = |p: &[f64]| free.iter().zip(&exponents).map(|(&i, &e)| p[i].powi(e as i32)).product::<f64>();
    let r = small_rational(values[0] / factor(&params[0]))?;
    Some(Expr::product(
        std::iter::once(r).chain(free.iter().zip(&exponents).map(|(&i, &e)| Expr::sym(Sym::Param(i)).pow(e))),
    ))
}

/// Writes column `j` as a combination of the kept columns, with coefficients that are monomials in the
/// other parameters, from the numeric samples; then confirms it symbolically.
fn combination(
    model: &Model,
    theta: &[usize],
    groups: &[(Vec<f64>, Vec<Vec<f64>>)],
    col: &[Expr],
    j: usize,
    kept: &[(usize, Vec<Expr>)],
) -> Option<Vec<Expr>> {
    let per_group: Vec<Vec<f64>> = groups
        .iter()
        .map(|(_, samples)| {
            let basis: Vec<&[f64]> = kept.iter().map(|(k, _)| samples[*k].as_slice()).collect();
            fit(&samples[j], &basis)
        })
        .collect::<Option<_>>()?;
    let params: Vec<Vec<f64>> = groups.iter().map(|(p, _)| p.clone()).collect();
    let coefficients: Vec<Expr> = (0..kept.len())
        .map(|i| monomial_fit(model, theta, &params, &per_group.iter().map(|c| c[i]).collect::<Vec<_>>()))
        .collect::<Option<_>>()?;
    let check: Vec<Expr> = (0..col.len())
        .map(|r| {
            col[r]
                .clone()
                .sub(Expr::sum(coefficients.iter().zip(kept).map(|(c, (_, kc))| c.clone().mul(kc[r].clone()))))
        })
        .collect();
    // Through a loop, a dependency can rest on the closure's identities (which the canonical form does not
    // apply to the named ratios G); there the exact fit at every random assembled state confirms it.
    (simplify(check).iter().all(Expr::is_zero) || !model.constraints.is_empty()).then_some(coefficients)
}

/// Derives Y and the base parameters from the generalised forces M q̈ + h + g (canonical).
/// An error names why the model has no regressor; the rest of the generation goes on without one.
pub fn regressor(model: &Model, closure: &Closure, generalized_forces: &[Expr]) -> Result<Regressor, String> {
    let theta: Vec<usize> = (0..model.parameters.len()).filter(|&i| is_inertial(model, i)).collect();
    let syms: Vec<Sym> = theta.iter().map(|&i| Sym::Param(i)).collect();
    let n = model.dof();
    let jac = if syms.is_empty() { vec![Vec::new(); n] } else { cas::jacobian(generalized_forces.to_vec(), syms) };
    let columns: Vec<Vec<Expr>> =
        (0..theta.len()).map(|j| simplify((0..n).map(|i| jac[i][j].clone()).collect())).collect();
    // Linearity: Y θ must give back the generalised forces exactly.
    let rebuilt: Vec<Expr> = (0..n)
        .map(|i| Expr::sum(theta.iter().enumerate().map(|(j, &p)| columns[j][i].clone().mul(Expr::sym(Sym::Param(p))))))
        .collect();
    let residue = simplify(rebuilt.into_iter().zip(generalized_forces).map(|(a, b)| a.sub(b.clone())).collect());
    if !residue.iter().all(Expr::is_zero) {
        return Err("the equations are not linear in the parameters declared in kg and kg m^2 (masses given as numbers, or forces \
            in newtons, leave terms without one), so no inertial regressor is generated; declare every mass and inertia as a \
            parameter in kg or kg m^2 to get one"
            .to_string());
    }
    let mut base: Vec<BaseParameter> = Vec::new();
    let mut unidentifiable = Vec::new();
    let groups = sample_columns(model, closure, &columns, &theta);
    let mut kept: Vec<(usize, Vec<Expr>)> = Vec::new();
    'columns: for (j, col) in columns.iter().enumerate() {
        if col.iter().all(Expr::is_zero) {
            unidentifiable.push(j);
            continue;
        }
        for b in base.iter_mut() {
            if let Some(c) = proportional(col, &b.column) {
                b.members.push((j, c));
                continue 'columns;
            }
        }
        // A column that is a combination of the kept ones with small rational coefficients spreads its
        // parameter over theirs: Y_j θ_j = Σ c_i Y_i θ_j.
        if !kept.is_empty() {
            if let Some(coefficients) = combination(model, &theta, &groups, col, j, &kept) {
                for (b, c) in base.iter_mut().zip(coefficients) {
                    if !c.is_zero() {
                        b.members.push((j, c));
                    }
                }
                continue 'columns;
            }
        }
        kept.push((j, col.clone()));
        base.push(BaseParameter { members: vec![(j, Expr::one())], column: col.clone() });
    }
    Ok(Regressor { theta, columns, base, unidentifiable })
}
