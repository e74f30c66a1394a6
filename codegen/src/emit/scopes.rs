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

use proc_macro2::{Delimiter, TokenStream, TokenTree};
use quote::quote;

/// Bodies with at most this many bindings are emitted unchanged.
const UNCHANGED_UP_TO: usize = 256;

/// The number of bindings in one block.
const BLOCK: usize = 128;

/// The statements of `lets`, regrouped into blocks when there are many (see the module documentation). A block
/// hands on only the names that later statements or the `outputs` read.
pub fn bounded(lets: TokenStream, outputs: &[TokenStream]) -> TokenStream {
    let statements = split_statements(lets);
    if statements.len() <= UNCHANGED_UP_TO {
        return statements.into_iter().flat_map(|(_, s)| s).collect();
    }
    let runs: Vec<&[(Vec<TokenTree>, TokenStream)]> = statements.chunks(BLOCK).collect();
    // The names read after each run, found from the end.
    let mut read_later: BTreeSet<String> = BTreeSet::new();
    outputs.iter().for_each(|o| o.clone().into_iter().for_each(|t| collect_idents(&t, &mut read_later)));
    let mut exported: Vec<Vec<TokenTree>> = vec![Vec::new(); runs.len()];
    for (k, run) in runs.iter().enumerate().rev() {
        exported[k] =
            run.iter().flat_map(|(names, _)| names).filter(|n| read_later.contains(&n.to_string())).cloned().collect();
        run.iter().for_each(|(_, s)| s.clone().into_iter().for_each(|t| collect_idents(&t, &mut read_later)));
    }
    let mut out = TokenStream::new();
    for (run, names) in runs.iter().zip(&exported) {
        let body: TokenStream = run.iter().flat_map(|(_, s)| s.clone()).collect();
        if names.is_empty() {
            out.extend(body);
        } else {
            out.extend(quote!(let [#(#names),*] = { #body [#(#names),*] };));
        }
    }
    out
}

/// Every identifier in a token tree.
fn collect_idents(tree: &TokenTree, out: &mut BTreeSet<String>) {
    match tree {
        TokenTree::Ident(i) => {
            out.insert(i.to_string());
        }
        TokenTree::Group(g) => g.stream().into_iter().for_each(|t| collect_idents(&t, out)),
        _ => {}
    }
}

/// The `let` statements of a body, each with the names its pattern binds (`_` binds none).
fn split_statements(lets: TokenStream) -> Vec<(Vec<TokenTree>, TokenStream)> {
    let mut out = Vec::new();
    let mut current: Vec<TokenTree> = Vec::new();
    for tree in lets {
        let end = matches!(&tree, TokenTree::Punct(p) if p.as_char() == ';');
        current.push(tree);
        if end {
            let pattern_end =
                current.iter().position(|t| matches!(t, TokenTree::Punct(p) if p.as_char() == '=')).unwrap_or(0);
            let mut names = Vec::new();
            // The first token is the keyword `let`.
            current.iter().take(pattern_end).skip(1).for_each(|t| collect_names(t, &mut names));
            out.push((names, std::mem::take(&mut current).into_iter().collect()));
        }
    }
    assert!(current.is_empty(), "an emitted body ends inside a statement");
    out
}

/// The identifiers a pattern binds: its identifiers other than `_` (patterns here are names, tuples and arrays).
fn collect_names(tree: &TokenTree, names: &mut Vec<TokenTree>) {
    match tree {
        TokenTree::Ident(i) if i != "_" && i != "mut" => names.push(tree.clone()),
        TokenTree::Group(g) if g.delimiter() != Delimiter::Brace => {
            g.stream().into_iter().for_each(|t| collect_names(&t, names));
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_bodies_are_unchanged_and_long_ones_are_blocks_handing_on_what_is_read_later() {
        let short = quote!(let t0 = x * y; let (s_q1, _) = crate::sin_cos(t0););
        assert_eq!(bounded(short.clone(), &[]).to_string(), short.to_string());
        let mut long = TokenStream::new();
        for k in 0..300 {
            let t = quote::format_ident!("t{k}");
            long.extend(quote!(let #t = x + 1.0;));
        }
        long.extend(quote!(let (s_a, c_a) = crate::sin_cos(t0); let [s_b, _] = pair;));
        // t5 is read by the outputs, t0 and t200 by the last block; nothing else leaves its block.
        long.extend(quote!(let t300 = t200 + s_a;));
        let text = bounded(long, &[quote!(t5 + t300 * c_a + s_b)]).to_string();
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
