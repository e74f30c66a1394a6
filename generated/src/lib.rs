//! Generated, allocation-free rigid-body dynamics of the models in `models/`, for controllers to embed.
//!
//! Every model has a module (e.g. [`exo_parallel`]) with its `Params`, its parameter sets and straight-line
//! functions of the equations of motion
//!
//! ```text
//! M(q) q̈ + h(q, q̇) + g(q) = B(q) τ
//! ```
//!
//! with the mass matrix M (`mass_matrix`), the velocity terms h (`bias`), the gravity terms g = ∂V/∂q on the
//! left-hand side (`gravity`) and the input matrix B (`input_matrix`); `inverse_dynamics`,
//! `forward_dynamics`, the stacked coupling matrix C = ∂u/∂q̇ of the modular modelling methodology
//! (`coupling_matrix`) and the energies. Arguments are `p: &Params` and nalgebra static vectors; results are
//! returned by value.
//!
//! This crate is `no_std`, allocates nothing and cannot panic. Non-finite inputs (NaN, ±∞) propagate through
//! every function as IEEE arithmetic does, except `forward_dynamics`, which reports them as
//! [`DynamicsError::NonFinite`].
//!
//! Everything under `src/models/` and `equations/` is written by `cargo xtask gen`; this file is not.
#![no_std]

pub mod models;
pub use models::*;

/// Why `forward_dynamics` could not return accelerations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DynamicsError {
    /// The mass matrix is not positive definite at this state (non-physical parameters).
    NotPositiveDefinite,
    /// An input, or a value computed from the inputs, is NaN or infinite.
    NonFinite,
}

impl core::fmt::Display for DynamicsError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            DynamicsError::NotPositiveDefinite => "the mass matrix is not positive definite",
            DynamicsError::NonFinite => "an input or intermediate value is not finite",
        })
    }
}

/// Solves `m x = rhs` column by column for a symmetric positive definite `m`, without panicking.
#[inline]
pub(crate) fn solve_spd_columns<const N: usize, const C: usize>(
    m: nalgebra::SMatrix<f64, N, N>,
    rhs: nalgebra::SMatrix<f64, N, C>,
) -> Result<nalgebra::SMatrix<f64, N, C>, DynamicsError> {
    if !(m.iter().all(|x| x.is_finite()) && rhs.iter().all(|x| x.is_finite())) {
        return Err(DynamicsError::NonFinite);
    }
    match m.cholesky() {
        Some(c) => {
            let x = c.solve(&rhs);
            if x.iter().all(|v| v.is_finite()) {
                Ok(x)
            } else {
                Err(DynamicsError::NonFinite)
            }
        }
        None => Err(DynamicsError::NotPositiveDefinite),
    }
}

/// Why `solve_closure` could not close a model's loops.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClosureError {
    /// Newton's method did not reach |Φ| ≤ 1e-12 in 50 iterations (for example, no assembly exists there).
    NotConverged,
    /// The Jacobian Φ_d of the closure is singular at an iterate (a singular configuration of the loop).
    Singular,
    /// An input or an iterate is NaN or infinite.
    NonFinite,
}

impl core::fmt::Display for ClosureError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            ClosureError::NotConverged => "the loop-closure iteration did not converge",
            ClosureError::Singular => "the closure Jacobian is singular",
            ClosureError::NonFinite => "an input or iterate is not finite",
        })
    }
}

/// Newton's method on Φ(q) = 0 over the dependent coordinates, with the independent ones held at `fixed`.
///
/// `newton_step(q, r)` solves Φ_d(q) x = r. `independent` and `dependent` are the positions of those
/// coordinates in `q`. Allocation-free and
/// panic-free: positions out of range are skipped (they cannot occur in generated calls).
pub(crate) fn close_loops<const NQ: usize, const DOF: usize, const NC: usize>(
    guess: nalgebra::SVector<f64, NQ>,
    fixed: &nalgebra::SVector<f64, DOF>,
    independent: &[usize; DOF],
    dependent: &[usize; NC],
    residual: impl Fn(&nalgebra::SVector<f64, NQ>) -> nalgebra::SVector<f64, NC>,
    newton_step: impl Fn(&nalgebra::SVector<f64, NQ>, &nalgebra::SVector<f64, NC>) -> Option<nalgebra::SVector<f64, NC>>,
) -> Result<nalgebra::SVector<f64, NQ>, ClosureError> {
    let mut q = guess;
    for (&i, &v) in independent.iter().zip(fixed.iter()) {
        if let Some(x) = q.get_mut(i) {
            *x = v;
        }
    }
    if !q.iter().all(|x| x.is_finite()) {
        return Err(ClosureError::NonFinite);
    }
    for _ in 0..50 {
        let r = residual(&q);
        if !r.iter().all(|x| x.is_finite()) {
            return Err(ClosureError::NonFinite);
        }
        let step = match newton_step(&q, &r) {
            Some(s) if s.iter().all(|x| x.is_finite()) => s,
            _ => return Err(ClosureError::Singular),
        };
        for (&i, d) in dependent.iter().zip(step.iter()) {
            if let Some(x) = q.get_mut(i) {
                *x -= d;
            }
        }
        let small_step = step.iter().all(|d| d.abs() <= 1e-15 * (1.0 + q.amax()));
        if small_step || r.amax() <= 1e-15 {
            return if residual(&q).amax() <= 1e-12 { Ok(q) } else { Err(ClosureError::NotConverged) };
        }
    }
    Err(ClosureError::NotConverged)
}

/// The sine and cosine of an angle, in one call.
#[inline]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// Solves `m x = rhs` for a symmetric positive definite `m` by Cholesky factorisation, without panicking.
#[inline]
pub(crate) fn solve_spd<const N: usize>(
    m: nalgebra::SMatrix<f64, N, N>,
    rhs: nalgebra::SVector<f64, N>,
) -> Result<nalgebra::SVector<f64, N>, DynamicsError> {
    if !(m.iter().all(|x| x.is_finite()) && rhs.iter().all(|x| x.is_finite())) {
        return Err(DynamicsError::NonFinite);
    }
    match m.cholesky() {
        Some(c) => {
            let x = c.solve(&rhs);
            if x.iter().all(|v| v.is_finite()) {
                Ok(x)
            } else {
                Err(DynamicsError::NonFinite)
            }
        }
        None => Err(DynamicsError::NotPositiveDefinite),
    }
}
