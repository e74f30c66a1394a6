//! Bounded nesting of a function's bindings: a long run of `let`s is regrouped into blocks.
//!
//! Every `let` opens a lexical scope inside the previous one, so a function with ten thousand temporaries has
//! scopes ten thousand deep, and LLVM overflows its stack when it writes debug information for them (a debug
//! build of a controller that calls `linearisation_terms` of a 12-link chain crashed rustc). Here the bindings
//! are cut into runs of [`BLOCK`], and each run becomes
//! `let [t0, t1, ..] = { let t0 = ..; let t1 = ..; ..; [t0, t1, ..] };`, which binds the names that later
//! statements read to the same values, with scopes at most a few hundred deep. Every binding of an emitted body is
//! a scalar of the function's type `T`, so one array holds a run. Short bodies are left as they are.

use std::collections::BTreeSet;

use proc_macro2::Ident;
use syn::{Expr, Stmt};

use super::ast;

/// Bodies with at most this many bindings are emitted unchanged.
const UNCHANGED_UP_TO: usize = 256;

/// The number of bindings in one block.
const BLOCK: usize = 128;

/// The statements `lets`, regrouped into blocks when there are many (see the module documentation). A block
/// hands on only the names that later statements or the `outputs` read.
pub fn bounded(lets: Vec<Stmt>, outputs: &[Expr]) -> Vec<Stmt> {
    if lets.len() <= UNCHANGED_UP_TO {
        return lets;
    }
    let mut runs: Vec<Vec<Stmt>> = Vec::new();
    let mut lets = lets.into_iter().peekable();
    while lets.peek().is_some() {
        runs.push(lets.by_ref().take(BLOCK).collect());
    }
    // The names read after each run, found from the end.
    let mut read_later: BTreeSet<String> = BTreeSet::new();
    outputs.iter().for_each(|o| ast::read_names(o, &mut read_later));
    let mut exported: Vec<Vec<Ident>> = vec![Vec::new(); runs.len()];
    for (k, run) in runs.iter().enumerate().rev() {
        let mut bound = Vec::new();
        run.iter().for_each(|s| binds(s, &mut bound));
        exported[k] = bound.into_iter().filter(|n| read_later.contains(&n.to_string())).collect();
        run.iter().for_each(|s| ast::stmt_read_names(s, &mut read_later));
    }
    let mut out = Vec::new();
    for (run, names) in runs.into_iter().zip(exported) {
        if names.is_empty() {
            out.extend(run);
        } else {
            let tail = ast::array(names.iter().map(ast::name).collect());
            out.push(ast::local(ast::slice(names.iter().map(ast::bind).collect()), ast::block(run, tail)));
        }
    }
    out
}

/// The names a statement binds: those of a `let`'s pattern.
fn binds(s: &Stmt, out: &mut Vec<Ident>) {
    if let Stmt::Local(l) = s {
        ast::bound_names(&l.pat, out);
    }
}

#[cfg(test)]
mod tests {
    use quote::quote;

    use super::*;

    fn stmts(text: &str) -> Vec<Stmt> {
        syn::parse_str::<syn::Block>(&format!("{{ {text} }}")).expect("parses").stmts
    }

    #[test]
    fn short_bodies_are_unchanged_and_long_ones_are_blocks_handing_on_what_is_read_later() {
        let short = "let t0 = x * y; let (s_q1, _) = crate::sin_cos(t0);";
        let text = |s: &[Stmt]| quote!(#(#s)*).to_string();
        assert_eq!(text(&bounded(stmts(short), &[])), text(&stmts(short)));
        let mut long = String::new();
        for k in 0..300 {
            long.push_str(&format!("let t{k} = x + 1.0;"));
        }
        long.push_str("let (s_a, c_a) = crate::sin_cos(t0); let [s_b, _] = pair;");
        // t5 is read by the outputs, t0 and t200 by the last block; nothing else leaves its block.
        long.push_str("let t300 = t200 + s_a;");
        let output: Expr = syn::parse_str("t5 + t300 * c_a + s_b").expect("parses");
        let text = text(&bounded(stmts(&long), &[output]));
        let blocks: Vec<&str> = text.split("let [").skip(1).collect();
        assert_eq!(
            blocks.len(),
            4,
            "three blocks (128, 128, 47 bindings) and the array pattern inside the last: {text}"
        );
        assert!(blocks[0].starts_with("t0 , t5] = {"), "{}", blocks[0]);
        assert!(blocks[1].starts_with("t200] = {"), "{}", blocks[1]);
        assert!(text.ends_with("[c_a , s_b , t300] } ;"), "{text}");
    }
}
