//! `linearisation_terms` by forward mode at run time, for models whose straight-line derivative program is too long.
//!
//! The emitted function evaluates `input_matrix` and `generalized_forces` in the dual numbers of
//! `generated::Dual`, [`WIDTH`] directions a pass, and reads ∂Q/∂q and ∂Q/∂q̇ of Q = B τ − M q̈ − h − g off
//! their derivative parts (`generated::dual::jacobians`). For a loop model the directions of the independent
//! coordinates move the dependent ones by the velocity ratios of `dependent_velocities`, so the derivatives
//! follow the constraints as those of the straight-line programs do (`crate::derivative::linearise`). The
//! module then holds a few lines instead of a program of tens of thousands of operations, at several times the
//! operations per call.

use proc_macro2::{Literal, TokenStream};
use quote::quote;

use crate::model::Model;
use crate::program::Cost;

/// The number of directions of one pass: the duals of a pass carry this many derivatives each.
pub const WIDTH: usize = 4;

/// What `c`'s operations cost in duals of [`WIDTH`] directions, lane by lane: a sum adds every lane; a product
/// is one product for the value and a product and a multiply-add per lane; a quotient one division and the
/// same per lane as a product; a sine-cosine pair one call and two products per lane.
fn in_duals(c: Cost) -> Cost {
    let w = WIDTH;
    Cost {
        adds: c.adds * (1 + w) + (c.muls + c.divs) * w,
        muls: (c.muls + c.divs) * (1 + 2 * w) + c.trig * 2 * w,
        divs: c.divs,
        trig: c.trig,
    }
}

/// The body of `linearisation_terms` by forward mode, and its cost from those of the functions it calls:
/// `mass_matrix` once, `dependent_velocities` once per independent rate (loop models), and `input_matrix`,
/// `generalized_forces` and B τ − f in duals once per pass.
pub fn linearisation_terms(
    model: &Model,
    mass_matrix: Cost,
    input_matrix: Cost,
    generalized_forces: Cost,
    dependent_velocities: Option<Cost>,
) -> (TokenStream, Cost) {
    let (n, nu) = (model.dof(), model.inputs());
    let width = Literal::usize_unsuffixed(WIDTH);
    let independent = model.independent().into_iter().map(Literal::usize_unsuffixed);
    let dependent: Vec<Literal> = model.dependent_coordinates().into_iter().map(Literal::usize_unsuffixed).collect();
    let follow = if dependent.is_empty() {
        quote!(crate::dual::follow(&[#(#independent),*], &[], |_| {
            nalgebra::SVector::from_data(nalgebra::ArrayStorage([[]]))
        }))
    } else {
        quote!(crate::dual::follow(&[#(#independent),*], &[#(#dependent),*], |t6| {
            dependent_velocities(p, q, t6)
        }))
    };
    // Only names that validation keeps from coordinates and inputs (`t<N>`); the closure's `q` and `qd` are the
    // dual coordinates and rates of one pass.
    let body = quote! {
        let t0: Params<crate::Dual<T, #width>> = p.map(crate::Dual::constant);
        let t1: nalgebra::SVector<crate::Dual<T, #width>, DOF> = qdd.map(crate::Dual::constant);
        let t2: nalgebra::SVector<crate::Dual<T, #width>, NU> = tau.map(crate::Dual::constant);
        let t3 = #follow;
        let (t4, t5) = crate::dual::jacobians(q, qd, &t3, |q, qd| {
            crate::dual::applied_minus(&input_matrix(&t0, q), &t2, &generalized_forces(&t0, q, qd, &t1))
        });
        (mass_matrix(p, q), t4, t5)
    };
    let passes = (2 * n).div_ceil(WIDTH);
    let per_pass = in_duals(input_matrix + generalized_forces + Cost { adds: n * nu, muls: n * nu, divs: 0, trig: 0 });
    let rates = dependent_velocities.map_or(Cost::default(), |r| r * n);
    (body, mass_matrix + per_pass * passes + rates)
}
