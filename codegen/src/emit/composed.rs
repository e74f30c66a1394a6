//! Functions emitted as calls of the module's other functions, so that the module holds a program once instead
//! of twice.
//!
//! `mass_matrix_and_rhs` is a call of `mass_matrix_bias_gravity` where B is constant and that costs fewer
//! operations: B τ − h − g needs the same sums as h and g, and assembling it from the call's outputs adds a few
//! additions per row (etmicae: 5,355 against 5,365 operations). `bias` (as `generalized_forces` − `gravity`) and
//! `base_regressor` (as columns of `regressor`) are calls where that costs at most a fifth more
//! ([`within_slack`]).

use proc_macro2::TokenStream;
use quote::{format_ident, quote};

use crate::expr::Rational;
use crate::model::Model;
use crate::program::Cost;

use super::{storage, trig};

/// The body of `mass_matrix_and_rhs` as a call of `mass_matrix_bias_gravity`, and what the assembly of
/// B τ − h − g costs beyond that call.
pub struct Composed {
    pub body: TokenStream,
    pub assembly: Cost,
}

/// Composes `mass_matrix_and_rhs` for the constant input matrix `b`, row-major with `model.inputs()` columns.
pub fn mass_matrix_and_rhs(model: &Model, b: &[Rational]) -> Composed {
    let (n, nu) = (model.dof(), model.inputs());
    let mut assembly = Cost::default();
    // Only names that validation keeps from coordinates and inputs (`m`, `t<N>`): the call's h and g are t0 and
    // t1, their entries t2 onwards.
    let h: Vec<_> = (0..n).map(|i| format_ident!("t{}", 2 + i)).collect();
    let g: Vec<_> = (0..n).map(|i| format_ident!("t{}", 2 + n + i)).collect();
    let taus: Vec<_> = model.torques.iter().map(|t| format_ident!("{}", t.name)).collect();
    let mut reads = vec![false; nu];
    let rows: Vec<TokenStream> = (0..n)
        .map(|i| {
            let mut terms: Vec<TokenStream> = Vec::new();
            for (j, c) in b[i * nu..(i + 1) * nu].iter().enumerate() {
                if c.is_zero() {
                    continue;
                }
                reads[j] = true;
                let tau = &taus[j];
                terms.push(if c.is_one() {
                    quote!(#tau)
                } else {
                    assembly.muls += 1;
                    let c = trig::float_literal(c.to_f64());
                    quote!(#c * #tau)
                });
            }
            let (hi, gi) = (&h[i], &g[i]);
            // Every term after the first is one addition, and h and g are two subtractions (or a negation and
            // a subtraction when the row has no input).
            assembly.adds += terms.len().saturating_sub(1) + 2;
            if terms.is_empty() {
                quote!(-#hi - #gi)
            } else {
                quote!(#(#terms)+* - #hi - #gi)
            }
        })
        .collect();
    let rhs = storage(&rows, n, 1);
    let tau_pattern = taus.iter().zip(&reads).map(|(t, r)| if *r { quote!(#t) } else { quote!(_) });
    let body = quote! {
        let (m, t0, t1) = mass_matrix_bias_gravity(p, q, qd);
        let [[#(#h),*]] = t0.data.0;
        let [[#(#g),*]] = t1.data.0;
        let [[#(#tau_pattern),*]] = tau.data.0;
        (m, nalgebra::SVector::from_data(#rhs))
    };
    Composed { body, assembly }
}

/// Whether a composition of the module's other functions that costs `composed` operations and copies `moved`
/// entries of their results is emitted instead of a program of its own whose best form costs `own`: when the two
/// together are at most a fifth more (a copied entry counted as an operation: a large matrix copied is not free,
/// measured on the human's base regressor). The module then holds one program for two functions (a long program is
/// slow to compile and hard to read), for a small cost in time. This serves functions a controller calls rarely on
/// its own (`bias`, `base_regressor`); `mass_matrix_and_rhs`, on the path of `forward_dynamics`, is composed only
/// where that is cheaper outright.
pub fn within_slack(composed: Cost, moved: usize, own: Cost) -> bool {
    5 * (composed.total() + moved) <= 6 * own.total()
}

/// The body of `bias` as h = generalized_forces(q, q̇, 0) − gravity(q). Its locals are `t<N>`, which validation
/// keeps free.
pub fn bias() -> TokenStream {
    quote! {
        let t0 = nalgebra::SVector::from_element(T::lit(0.0));
        let t1 = generalized_forces(p, q, qd, &t0);
        let t2 = gravity(p, q);
        t1.zip_map(&t2, |t3, t4| t3 - t4)
    }
}

/// The body of `base_regressor` as the columns `kept` (θ indices, in base order) of the `nt` columns of
/// `regressor`.
pub fn base_regressor(nt: usize, kept: &[usize]) -> TokenStream {
    let column = |j: usize| format_ident!("t{}", 1 + j);
    let pattern = (0..nt).map(|j| {
        if kept.contains(&j) {
            let c = column(j);
            quote!(#c)
        } else {
            quote!(_)
        }
    });
    let picked = kept.iter().map(|&j| column(j));
    quote! {
        let t0 = regressor(p, q, qd, qdd);
        let [#(#pattern),*] = t0.data.0;
        nalgebra::SMatrix::from_data(nalgebra::ArrayStorage([#(#picked),*]))
    }
}
