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
//! every function as IEEE arithmetic does, except `forward_dynamics` and `forward_dynamics_jacobians`, which
//! report them as [`DynamicsError::NonFinite`], and `solve_closure`, which reports
//! [`ClosureError::NonFinite`]. Every function is generic over [`Real`] (`f64` and `f32`).
//!
//! Everything under `src/models/` and `equations/` is written by `cargo xtask gen`; this file is not.
#![no_std]

/// The nalgebra the generated functions take and return, so that controllers need not pin it themselves.
pub use nalgebra;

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

impl core::error::Error for DynamicsError {}

impl core::error::Error for ClosureError {}

impl core::fmt::Display for DynamicsError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            DynamicsError::NotPositiveDefinite => "the mass matrix is not positive definite",
            DynamicsError::NonFinite => "an input or intermediate value is not finite",
        })
    }
}

/// Solves `m x = rhs` column by column for a symmetric positive definite `m`, without panicking.
///
/// Not inlined: merged into the long straight-line functions that produce `m`, the factorisation's loops
/// compile several times slower (measured with AVX-512 code generation).
#[inline(never)]
pub(crate) fn solve_spd_columns<T: Real, const N: usize, const C: usize>(
    m: nalgebra::SMatrix<T, N, N>,
    rhs: nalgebra::SMatrix<T, N, C>,
) -> Result<nalgebra::SMatrix<T, N, C>, DynamicsError> {
    if !(m.iter().all(|x| x.is_finite()) && rhs.iter().all(|x| x.is_finite())) {
        return Err(DynamicsError::NonFinite);
    }
    // M = L D Lᵀ with L unit lower triangular, stored below the diagonal of `f` and D on it, so that no square
    // root is needed; the inner sums run down columns of `f` (contiguous in nalgebra's column-major storage).
    let mut f = m;
    for j in 0..N {
        let mut d = f[(j, j)];
        for k in 0..j {
            d -= f[(j, k)] * f[(j, k)] * f[(k, k)];
        }
        if !(d > T::zero()) {
            return Err(DynamicsError::NotPositiveDefinite);
        }
        f[(j, j)] = d;
        for i in j + 1..N {
            let mut s = f[(i, j)];
            for k in 0..j {
                s -= f[(i, k)] * f[(j, k)] * f[(k, k)];
            }
            f[(i, j)] = s / d;
        }
    }
    // L z = b, then D Lᵀ x = z, column by column.
    let mut x = rhs;
    for c in 0..C {
        for i in 0..N {
            let mut s = x[(i, c)];
            for k in 0..i {
                s -= f[(i, k)] * x[(k, c)];
            }
            x[(i, c)] = s;
        }
        for i in (0..N).rev() {
            let mut s = x[(i, c)] / f[(i, i)];
            for k in i + 1..N {
                s -= f[(k, i)] * x[(k, c)];
            }
            x[(i, c)] = s;
        }
    }
    if x.iter().all(|v| v.is_finite()) {
        Ok(x)
    } else {
        Err(DynamicsError::NonFinite)
    }
}

/// Why `solve_closure` could not close a model's loops.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClosureError {
    /// Newton's method did not reach |Φ| ≤ 4500 ε (1e-12 in f64) in 50 iterations (no assembly exists there).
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
pub(crate) fn close_loops<T: Real, const NQ: usize, const DOF: usize, const NC: usize>(
    guess: nalgebra::SVector<T, NQ>,
    fixed: &nalgebra::SVector<T, DOF>,
    independent: &[usize; DOF],
    dependent: &[usize; NC],
    residual: impl Fn(&nalgebra::SVector<T, NQ>) -> nalgebra::SVector<T, NC>,
    newton_step: impl Fn(&nalgebra::SVector<T, NQ>, &nalgebra::SVector<T, NC>) -> Option<nalgebra::SVector<T, NC>>,
) -> Result<nalgebra::SVector<T, NQ>, ClosureError> {
    let amax = |v: &[T]| v.iter().fold(T::zero(), |m, x| if x.abs() > m { x.abs() } else { m });
    // The tolerances scale with the precision: |Φ| ≤ 4500 ε is 1e-12 in f64 and 5e-4 in f32.
    let eps = T::default_epsilon();
    let (step_tol, accept) = (eps * T::lit(8.0), eps * T::lit(4500.0));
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
                *x -= *d;
            }
        }
        let small_step = step.iter().all(|d| d.abs() <= step_tol * (T::one() + amax(q.as_slice())));
        if small_step || amax(r.as_slice()) <= step_tol {
            if !q.iter().all(|x| x.is_finite()) {
                return Err(ClosureError::NonFinite);
            }
            return if amax(residual(&q).as_slice()) <= accept { Ok(q) } else { Err(ClosureError::NotConverged) };
        }
    }
    Err(ClosureError::NotConverged)
}

/// The floating-point types the generated functions work in: `f64`, and `f32` for single-precision FPUs.
pub trait Real: nalgebra::RealField + Copy {
    /// A literal of the emitted code, rounded to this type.
    fn lit(x: f64) -> Self;
    /// The sine and cosine of an angle, in one call.
    fn sincos(self) -> (Self, Self);
}

impl Real for f64 {
    #[inline]
    fn lit(x: f64) -> f64 {
        x
    }

    #[inline]
    fn sincos(self) -> (f64, f64) {
        libm::sincos(self)
    }
}

impl Real for f32 {
    #[inline]
    fn lit(x: f64) -> f32 {
        x as f32
    }

    #[inline]
    fn sincos(self) -> (f32, f32) {
        libm::sincosf(self)
    }
}

/// The sine and cosine of an angle, in one call.
#[inline]
pub(crate) fn sin_cos<T: Real>(x: T) -> (T, T) {
    x.sincos()
}

