//! Sums emitted with multiply-adds: every product that feeds a sum becomes `fma(a, b, acc)`, where the body binds
//! `fma` to `T::fmuladd`, which the generated crate's `Real` computes as one fused multiply-add where the target
//! has the instruction and as `a * b + acc` elsewhere, so that the fallback rounds exactly as the plain sum of
//! products did.

use syn::Expr;

use super::{ast, Emitter};
use crate::expr::Rational;
use crate::program::{Leaf, Node};

impl Emitter<'_> {
    /// The two factors of `n` when it is a product computed inline (not bound to a temporary): a binary
    /// product, or a number times a node (not a negation, which is a subtraction); with `negate`, the first
    /// factor is negated, which rounds as negating the product.
    fn inline_factors(&self, n: usize, negate: bool) -> Option<(Expr, Expr)> {
        if self.bound[n].is_some() {
            return None;
        }
        match &self.program.nodes[n] {
            // Each factor is an argument of its own, so only a negated one may need parentheses.
            Node::Mul(a, b) => {
                let a = if negate { ast::neg(self.at(*a, 2)) } else { self.arg(*a) };
                Some((a, self.arg(*b)))
            }
            Node::Scale(r, a) if *r != Rational::int(-1) => {
                let r = if negate { r.neg() } else { r.clone() };
                let lit = ast::lit(r.abs().to_f64());
                let factor = if r.is_negative() { ast::neg(lit) } else { lit };
                Some((factor, self.arg(*a)))
            }
            _ => None,
        }
    }

    /// `n` as a function argument: a negative literal needs no parentheses there.
    fn arg(&self, n: usize) -> Expr {
        self.negative_literal(n).unwrap_or_else(|| self.at(n, 1))
    }

    /// `−T::lit(x)` without parentheses when `n` is a negative number (or the sine or cosine of a constant angle).
    fn negative_literal(&self, n: usize) -> Option<Expr> {
        let value = match &self.program.nodes[n] {
            _ if self.bound[n].is_some() => None,
            Node::Num(r) => Some(r.to_f64()),
            Node::Leaf(Leaf::Sin(k)) => self.constant_angles[*k].map(|(s, _)| s),
            Node::Leaf(Leaf::Cos(k)) => self.constant_angles[*k].map(|(_, c)| c),
            _ => None,
        };
        value.filter(|v| v.is_sign_negative()).map(|v| ast::neg(ast::lit(-v)))
    }

    /// A sum, its operands in the program's order with the first added one moved to the front (as the plain
    /// emission orders them), accumulated left to right; each later product operand is folded into the running
    /// sum by a multiply-add. Returns the tokens and their precedence (1 sum, 3 call).
    pub(super) fn fused_sum(&self, ops: &[(bool, usize)]) -> (Expr, u8) {
        let mut ops = ops.to_vec();
        let pos = ops.iter().position(|(neg, _)| !neg).unwrap_or(0);
        let first = ops.remove(pos);
        // The first two operands commute without changing a bit (x + y = y + x), so a leading product is
        // folded into the second operand when that one is not a product.
        if let Some(&second) = ops.first() {
            if self.inline_factors(first.1, false).is_some() && self.inline_factors(second.1, false).is_none() {
                ops[0] = first;
                let (t, p) = self.expr(second.1);
                let acc = if second.0 { ast::neg(if p < 3 { ast::paren(t) } else { t }) } else { t };
                return self.accumulate(acc, if second.0 { 2 } else { p }, &ops);
            }
        }
        // A leading negative literal is a unary minus (precedence 2), so it needs no parentheses as the
        // accumulator of a multiply-add or the left operand of a sum.
        let (acc, prec) = if first.0 {
            (ast::neg(self.at(first.1, 3)), 2)
        } else if let Some(t) = self.negative_literal(first.1) {
            (t, 2)
        } else {
            self.expr(first.1)
        };
        self.accumulate(acc, prec, &ops)
    }

    /// `acc` (of precedence `prec`) plus or minus each of `ops` in turn, products by multiply-adds.
    fn accumulate(&self, mut acc: Expr, mut prec: u8, ops: &[(bool, usize)]) -> (Expr, u8) {
        for &(neg, id) in ops {
            // (−a)·b + acc rounds exactly as acc − a·b.
            match self.inline_factors(id, neg) {
                Some((a, b)) => {
                    self.uses_fma.set(true);
                    acc = ast::call(ast::path(&["fma"]), vec![a, b, acc]);
                    prec = 3;
                }
                None => {
                    let t = self.at(id, 2);
                    acc = if neg { ast::sub(acc, t) } else { ast::add(acc, t) };
                    prec = 1;
                }
            }
        }
        (acc, prec)
    }
}

#[cfg(test)]
mod tests {
    use crate::expr::{Expr, Rational, Sym};
    use crate::program::Program;

    const MODEL: &str = r#"
[model]
name = "rod"
[[coordinates]]
name = "q1"
[[coordinates]]
name = "q2"
[[parameters]]
name = "m"
unit = "kg"
[[parameters]]
name = "l"
unit = "m"
[[parameter_sets]]
name = "bench"
values = { m = 1.0, l = 0.25 }
[[bodies]]
name = "rod"
motion = "planar"
mass = "m"
inertia = "m*l^2"
angle = "q1"
position = ["l*cos(q1)", "l*sin(q2)"]
"#;

    /// The emitted text of the one output of `e`, with its `let` lines.
    fn emitted(e: &Expr) -> String {
        let model = crate::parse_model("rod.toml", MODEL).expect("valid");
        let body = super::super::program_body(&model, &Program::new(std::slice::from_ref(e)));
        let (lets, out) = (&body.lets, &body.outputs[0]);
        format!("{} => {}", quote::quote!(#(#lets)*), out).replace(' ', "")
    }

    #[test]
    fn products_in_sums_become_multiply_adds() {
        let (m, l) = (Expr::sym(Sym::Param(0)), Expr::sym(Sym::Param(1)));
        let (q1, q2) = (Expr::sym(Sym::Coord(0)), Expr::sym(Sym::Coord(1)));
        // m q1 + l q2 − m l: the first product starts the sum, the second is fused into it, and the subtracted
        // one is fused with its factor negated.
        let e = m.clone().mul(q1.clone()).add(l.clone().mul(q2.clone())).sub(m.clone().mul(l.clone()));
        let text = emitted(&e);
        assert!(text.starts_with("letfma=T::fmuladd;"), "{text}");
        assert_eq!(text.matches("fma(").count(), 2, "{text}");
        assert!(text.contains("fma(-"), "{text}");
        // A sum of one product and a plain term folds the product into the term, whichever comes first.
        let e = Expr::Num(Rational::new(3, 2)).mul(q1.clone()).add(q2.clone());
        let text = emitted(&e);
        assert!(text.contains("fma(T::lit(1.5),q1,q2)"), "{text}");
        // A plain sum stays a sum.
        assert!(!emitted(&q1.add(q2)).contains("fmuladd"));
    }
}
