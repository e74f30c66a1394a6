//! Syntax trees of straight-line statements, built directly rather than parsed from tokens.
//!
//! A large model's functions are millions of tokens of `let` statements, and parsing them back into syntax for
//! the formatter took most of the human model's generation time (docs/performance.md, "Generation time"). The
//! bodies are therefore built as `syn` trees here, in exactly the shape syn's parser gives the same text (a left
//! operand of a chain of `+` is the chain so far, a parenthesised operand is an `Expr::Paren`), so the formatted
//! source is byte for byte what it was when the bodies were parsed. The items around them stay tokens.

use std::collections::BTreeSet;

use proc_macro2::{Ident, Literal, Span};
use quote::ToTokens;
use syn::punctuated::Punctuated;
use syn::{BinOp, Block, Expr, Pat, Stmt, UnOp};

/// An identifier of the emitted code.
pub fn ident(name: &str) -> Ident {
    Ident::new(name, Span::call_site())
}

/// A path such as `t0`, `T::lit` or `crate::sin_cos`.
pub fn path(segments: &[&str]) -> Expr {
    let segments: Punctuated<syn::PathSegment, syn::Token![::]> =
        segments.iter().map(|s| syn::PathSegment::from(ident(s))).collect();
    Expr::Path(syn::ExprPath { attrs: Vec::new(), qself: None, path: syn::Path { leading_colon: None, segments } })
}

/// The name `id` as an expression.
pub fn name(id: &Ident) -> Expr {
    Expr::Path(syn::ExprPath { attrs: Vec::new(), qself: None, path: syn::Path::from(id.clone()) })
}

/// `base.field`.
pub fn field(base: &str, field: &Ident) -> Expr {
    Expr::Field(syn::ExprField {
        attrs: Vec::new(),
        base: Box::new(path(&[base])),
        dot_token: Default::default(),
        member: syn::Member::Named(field.clone()),
    })
}

/// `func(args…)`.
pub fn call(func: Expr, args: Vec<Expr>) -> Expr {
    Expr::Call(syn::ExprCall {
        attrs: Vec::new(),
        func: Box::new(func),
        paren_token: Default::default(),
        args: args.into_iter().collect(),
    })
}

/// `T::lit(v)` for a non-negative `v`, with the literal's text as `proc_macro2` writes an unsuffixed `f64`.
pub fn lit(v: f64) -> Expr {
    let literal = Expr::Lit(syn::ExprLit { attrs: Vec::new(), lit: syn::Lit::new(Literal::f64_unsuffixed(v)) });
    call(path(&["T", "lit"]), vec![literal])
}

/// `left op right`.
fn binary(left: Expr, op: BinOp, right: Expr) -> Expr {
    Expr::Binary(syn::ExprBinary { attrs: Vec::new(), left: Box::new(left), op, right: Box::new(right) })
}

/// `a + b`.
pub fn add(a: Expr, b: Expr) -> Expr {
    binary(a, BinOp::Add(Default::default()), b)
}

/// `first + b + …`: the name `first` and then the names `rest`, added left to right (a sum always has a first
/// term, so there is no empty sum to stand for).
pub fn sum<'a>(first: &Ident, rest: impl Iterator<Item = &'a Ident>) -> Expr {
    rest.fold(name(first), |acc, id| add(acc, name(id)))
}

/// `a - b`.
pub fn sub(a: Expr, b: Expr) -> Expr {
    binary(a, BinOp::Sub(Default::default()), b)
}

/// `a * b`.
pub fn mul(a: Expr, b: Expr) -> Expr {
    binary(a, BinOp::Mul(Default::default()), b)
}

/// `a / b`.
pub fn div(a: Expr, b: Expr) -> Expr {
    binary(a, BinOp::Div(Default::default()), b)
}

/// `-e`, shaped as the parser reads the text: `-a * b` is (−a)·b, so the minus of a product goes to its leftmost
/// factor (which rounds as negating the product). A sum `e` must be parenthesised by the caller.
pub fn neg(e: Expr) -> Expr {
    match e {
        Expr::Binary(mut b) if matches!(b.op, BinOp::Mul(_) | BinOp::Div(_)) => {
            let left = std::mem::replace(&mut *b.left, Expr::Verbatim(Default::default()));
            *b.left = neg(left);
            Expr::Binary(b)
        }
        e => Expr::Unary(syn::ExprUnary { attrs: Vec::new(), op: UnOp::Neg(Default::default()), expr: Box::new(e) }),
    }
}

/// `(e)`.
pub fn paren(e: Expr) -> Expr {
    Expr::Paren(syn::ExprParen { attrs: Vec::new(), paren_token: Default::default(), expr: Box::new(e) })
}

/// `[elems…]`.
pub fn array(elems: Vec<Expr>) -> Expr {
    Expr::Array(syn::ExprArray {
        attrs: Vec::new(),
        bracket_token: Default::default(),
        elems: elems.into_iter().collect(),
    })
}

/// The pattern binding `id`.
pub fn bind(id: &Ident) -> Pat {
    Pat::Ident(syn::PatIdent { attrs: Vec::new(), by_ref: None, mutability: None, ident: id.clone(), subpat: None })
}

/// The pattern `_`.
pub fn wild() -> Pat {
    Pat::Wild(syn::PatWild { attrs: Vec::new(), underscore_token: Default::default() })
}

/// The pattern `[elems…]`.
pub fn slice(elems: Vec<Pat>) -> Pat {
    Pat::Slice(syn::PatSlice {
        attrs: Vec::new(),
        bracket_token: Default::default(),
        elems: elems.into_iter().collect(),
    })
}

/// The pattern `(elems…)`, of at least two elements.
pub fn tuple(elems: Vec<Pat>) -> Pat {
    Pat::Tuple(syn::PatTuple { attrs: Vec::new(), paren_token: Default::default(), elems: elems.into_iter().collect() })
}

/// `let pat = init;`.
pub fn local(pat: Pat, init: Expr) -> Stmt {
    Stmt::Local(syn::Local {
        attrs: Vec::new(),
        let_token: Default::default(),
        pat,
        init: Some(syn::LocalInit { eq_token: Default::default(), expr: Box::new(init), diverge: None }),
        semi_token: Default::default(),
    })
}

/// `place = value;`.
pub fn assign(place: Expr, value: Expr) -> Stmt {
    Stmt::Expr(
        Expr::Assign(syn::ExprAssign {
            attrs: Vec::new(),
            left: Box::new(place),
            eq_token: Default::default(),
            right: Box::new(value),
        }),
        Some(Default::default()),
    )
}

/// `{ stmts… tail }`.
pub fn block(mut stmts: Vec<Stmt>, tail: Expr) -> Expr {
    stmts.push(Stmt::Expr(tail, None));
    Expr::Block(syn::ExprBlock {
        attrs: Vec::new(),
        label: None,
        block: Block { brace_token: Default::default(), stmts },
    })
}

/// The names a pattern binds (`_` binds none).
pub fn bound_names(pat: &Pat, out: &mut Vec<Ident>) {
    match pat {
        Pat::Ident(p) => out.push(p.ident.clone()),
        Pat::Slice(p) => p.elems.iter().for_each(|e| bound_names(e, out)),
        Pat::Tuple(p) => p.elems.iter().for_each(|e| bound_names(e, out)),
        Pat::Wild(_) => {}
        other => other.to_token_stream().into_iter().for_each(|t| {
            if let proc_macro2::TokenTree::Ident(i) = t {
                if i != "_" && i != "mut" {
                    out.push(i);
                }
            }
        }),
    }
}

/// Every identifier an expression reads, with the segments of its paths (`T`, `lit`) and field names among them,
/// which only makes the set larger than the names that matter.
pub fn read_names(e: &Expr, out: &mut BTreeSet<String>) {
    match e {
        Expr::Path(p) => p.path.segments.iter().for_each(|s| {
            out.insert(s.ident.to_string());
        }),
        Expr::Lit(_) => {}
        Expr::Binary(b) => {
            read_names(&b.left, out);
            read_names(&b.right, out);
        }
        Expr::Unary(u) => read_names(&u.expr, out),
        Expr::Paren(p) => read_names(&p.expr, out),
        Expr::Field(f) => read_names(&f.base, out),
        Expr::Call(c) => {
            read_names(&c.func, out);
            c.args.iter().for_each(|a| read_names(a, out));
        }
        Expr::Array(a) => a.elems.iter().for_each(|x| read_names(x, out)),
        Expr::Block(b) => b.block.stmts.iter().for_each(|s| stmt_read_names(s, out)),
        other => collect_token_idents(other.to_token_stream(), out),
    }
}

/// Every identifier a statement reads (its initialiser's, for a `let`).
pub fn stmt_read_names(s: &Stmt, out: &mut BTreeSet<String>) {
    match s {
        Stmt::Local(l) => {
            if let Some(init) = &l.init {
                read_names(&init.expr, out);
            }
        }
        Stmt::Expr(e, _) => read_names(e, out),
        other => collect_token_idents(other.to_token_stream(), out),
    }
}

/// Every identifier in a token stream, for the syntax this module does not build itself.
fn collect_token_idents(tokens: proc_macro2::TokenStream, out: &mut BTreeSet<String>) {
    for t in tokens {
        match t {
            proc_macro2::TokenTree::Ident(i) => {
                out.insert(i.to_string());
            }
            proc_macro2::TokenTree::Group(g) => collect_token_idents(g.stream(), out),
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The formatted source of a function whose body is `stmts`.
    fn formatted(stmts: Vec<Stmt>) -> String {
        let mut file: syn::File = syn::parse_str("fn f() {}").expect("parses");
        if let Some(syn::Item::Fn(f)) = file.items.first_mut() {
            f.block.stmts = stmts;
        }
        prettyplease::unparse(&file)
    }

    /// Each built tree formats as the tree syn's parser gives for the same text. The formatter puts parentheses
    /// where a tree's shape needs them, so a tree of another shape (`b - (x + y)` built without its parentheses)
    /// would format differently.
    #[test]
    fn built_trees_are_the_parsed_ones() {
        let (a, b, c) = (ident("a"), ident("b"), ident("c"));
        let cases: Vec<(Stmt, &str)> = vec![
            (
                local(bind(&a), add(sub(name(&b), mul(lit(2.0), name(&c))), neg(paren(add(name(&b), lit(0.5)))))),
                "let a = b - T::lit(2.0) * c + -(b + T::lit(0.5));",
            ),
            (
                local(tuple(vec![bind(&a), wild()]), call(path(&["crate", "sin_cos"]), vec![field("p", &b)])),
                "let (a, _) = crate::sin_cos(p.b);",
            ),
            (
                local(
                    slice(vec![bind(&a), bind(&b)]),
                    block(vec![local(bind(&c), div(lit(1.0), name(&a)))], array(vec![name(&a), name(&c)])),
                ),
                "let [a, b] = { let c = T::lit(1.0) / a; [a, c] };",
            ),
            (local(bind(&a), paren(neg(lit(1e-7)))), "let a = (-T::lit(0.0000001));"),
            (local(bind(&a), sub(name(&b), paren(add(name(&b), name(&c))))), "let a = b - (b + c);"),
            (local(bind(&a), neg(mul(mul(name(&b), name(&c)), name(&a)))), "let a = -b * c * a;"),
        ];
        for (built, text) in cases {
            let parsed: Stmt = syn::parse_str(text).expect("the case parses");
            assert_eq!(formatted(vec![built]), formatted(vec![parsed]), "{text}");
        }
        // The comparison sees shapes: `b - b + c` parses as (b - b) + c, not as this tree.
        let wrong = local(bind(&a), sub(name(&b), add(name(&b), name(&c))));
        let parsed: Stmt = syn::parse_str("let a = b - b + c;").expect("parses");
        assert_ne!(formatted(vec![wrong]), formatted(vec![parsed]));
    }

    #[test]
    fn names_bound_and_read() {
        let stmt: Stmt =
            syn::parse_str("let ([s_a, _], [c_a, c_b]) = crate::sin_cos_array([a, t3 * p.m]);").expect("parses");
        let Stmt::Local(l) = &stmt else { panic!("a let statement") };
        let mut bound = Vec::new();
        bound_names(&l.pat, &mut bound);
        assert_eq!(bound.iter().map(ToString::to_string).collect::<Vec<_>>(), ["s_a", "c_a", "c_b"]);
        let mut read = BTreeSet::new();
        stmt_read_names(&stmt, &mut read);
        assert_eq!(read.into_iter().collect::<Vec<_>>(), ["a", "crate", "p", "sin_cos_array", "t3"]);
    }
}
