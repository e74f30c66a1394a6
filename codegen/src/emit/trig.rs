//! The sines and cosines of a program's angles as emitted code: a constant angle's sine and cosine become
//! literals (the exact values rounded to the nearest `f64`), the angles that are arguments of the function
//! (coordinates) are evaluated together by one `crate::sin_cos_array` call, which the generated crate
//! vectorises, and the remaining angles, computed inside the function, by one `crate::sin_cos` call each.

use proc_macro2::Ident;

use super::ast;
use crate::expr::Rational;
use crate::program::{Leaf, Node, Program};

/// The sine and cosine of the exact rational angle `x`, each rounded to the nearest `f64`: the Taylor series
/// summed exactly until the bound on its remainder can no longer change the rounding.
pub fn constant_sin_cos(x: &Rational) -> (f64, f64) {
    (rounded_series(x, 1), rounded_series(x, 0))
}

/// Σ_k (−1)^k x^(2k+p)/(2k+p)! (p = 1: sine, p = 0: cosine) rounded to the nearest `f64`. Past |x| the terms
/// shrink and alternate, so the remainder is at most the first omitted term; the sum is correctly rounded when
/// rounding its value minus and plus that bound gives the same `f64`.
fn rounded_series(x: &Rational, parity: i128) -> f64 {
    let minus_x2 = x.mul(x).neg();
    let mut term = if parity == 1 { x.clone() } else { Rational::ONE };
    let mut sum = Rational::ZERO;
    let magnitude = x.abs().to_f64();
    for k in 0..10_000_i128 {
        sum = sum.add(&term);
        let n = 2 * k + parity;
        term = term.mul(&minus_x2).mul(&Rational::new(1, (n + 1) * (n + 2)));
        if (n as f64) > magnitude {
            let bound = term.abs();
            let (lo, hi) = (sum.add(&bound.neg()).to_f64(), sum.add(&bound).to_f64());
            if lo == hi {
                return lo;
            }
        }
    }
    // Unreachable for the angles of model files (|x| well below 10⁴); the f64 value is the next best.
    let v = x.to_f64();
    if parity == 1 {
        v.sin()
    } else {
        v.cos()
    }
}

/// A float literal of the emitted code, parenthesised when negative.
pub(super) fn float_literal(v: f64) -> syn::Expr {
    let lit = ast::lit(v.abs());
    if v.is_sign_negative() {
        ast::paren(ast::neg(lit))
    } else {
        lit
    }
}

/// The literal sine and cosine of every angle of `program` whose argument is a number, by angle.
pub(super) fn constant_angles(program: &Program) -> Vec<Option<(f64, f64)>> {
    program
        .angles
        .iter()
        .map(|&a| match &program.nodes[a] {
            Node::Num(r) => Some(constant_sin_cos(r)),
            _ => None,
        })
        .collect()
}

/// The angles evaluated together at the top of the function: the used ones whose argument is a symbol read
/// from the arguments, in angle order; `None` when there are fewer than two (one call is then as good).
pub(super) fn batched_angles(program: &Program, used: &[usize]) -> Option<Vec<usize>> {
    let batch: Vec<usize> = used
        .iter()
        .copied()
        .filter(|&k| matches!(program.nodes[program.angles[k]], Node::Leaf(Leaf::Sym(_))))
        .collect();
    (batch.len() >= 2).then_some(batch)
}

/// `let ([s…], [c…]) = crate::sin_cos_array([x…]);` for the angles `batch`, with `_` for an unused half.
pub(super) fn batch_call(
    batch: &[usize],
    args: Vec<syn::Expr>,
    names: &[(Ident, Ident)],
    sin_used: &[bool],
    cos_used: &[bool],
) -> syn::Stmt {
    let pick = |k: usize, used: &[bool], id: &Ident| if used[k] { ast::bind(id) } else { ast::wild() };
    let sines = batch.iter().map(|&k| pick(k, sin_used, &names[k].0)).collect();
    let cosines = batch.iter().map(|&k| pick(k, cos_used, &names[k].1)).collect();
    let call = ast::call(ast::path(&["crate", "sin_cos_array"]), vec![ast::array(args)]);
    ast::local(ast::tuple(vec![ast::slice(sines), ast::slice(cosines)]), call)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exactly rounded values agree with the platform's `sin` and `cos` of the rounded angle to about a unit
    /// in the last place (absolute; the angle's own rounding moves them by up to half a unit of the angle), and are exact where the answer is known.
    #[test]
    fn constant_angles_round_to_the_nearest_f64() {
        for i in -400..=400 {
            let x = Rational::new(i * 7 + 3, 200);
            let (s, c) = constant_sin_cos(&x);
            let v = x.to_f64();
            assert!((s - v.sin()).abs() <= f64::EPSILON * (1.0 + v.abs()), "sin {v}: {s} {}", v.sin());
            assert!((c - v.cos()).abs() <= f64::EPSILON * (1.0 + v.abs()), "cos {v}: {c} {}", v.cos());
        }
        assert_eq!(constant_sin_cos(&Rational::ZERO), (0.0, 1.0));
        // sin(1/2) = 0.479425538604203000273…, whose nearest f64 is the literal below.
        assert_eq!(constant_sin_cos(&Rational::new(1, 2)).0, 0.479_425_538_604_203);
        assert_eq!(constant_sin_cos(&Rational::new(-3, 25)).0, -constant_sin_cos(&Rational::new(3, 25)).0);
    }
}
