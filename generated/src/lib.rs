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
//! [`ClosureError::NonFinite`] in a [`LoopError`] that names the loop. Every function is generic over [`Real`] (`f64` and `f32`); the straight-line ones over [`Number`], which the
//! dual numbers of [`Dual`] also have, so that they differentiate themselves in forward mode.
//!
//! # Rounding, and the `std` feature
//!
//! The emitted code writes every product that feeds a sum as [`Number::fmuladd`]`(a, b, c)`. With the `std`
//! feature on a target that has the FMA instruction (x86-64 built with `-C target-feature=+fma` or a
//! `-C target-cpu` that has it, such as `native` on any x86-64 from 2013 on; aarch64), that is one fused
//! multiply-add, rounded once, as C compilers contract `a*b + c` by default; otherwise it is `a * b + c`,
//! rounded twice, and the results are bit for bit those of the plain sums of products. The two paths differ by
//! rounding only (one rounding per fused step instead of two): at the benchmark state, M, h and g of the
//! bundled models differ by at most 2 ε relative to each output's largest entry (docs/performance.md); more
//! is possible where a sum cancels. Embedded `no_std` users get the unfused path and
//! never a software fma (which is slow). `sin_cos` is the same polynomial on both paths, within two units in
//! the last place of libm's. The sines and cosines of a function's coordinates are evaluated together in one
//! loop that the compiler vectorises ([`Number::sincos_array`]), with the same results as one at a time.
//!
//! Everything under `src/models/` and `equations/` is written by `cargo xtask gen`; this file is not.
#![no_std]

// With the `std` feature, `f64::mul_add` is available, which the emitted multiply-adds use where the target has
// the FMA instruction (see [`Number::fmuladd`]); nothing else of std is used.
#[cfg(feature = "std")]
extern crate std;

/// The nalgebra the generated functions take and return, so that controllers need not pin it themselves.
pub use nalgebra;

#[rustfmt::skip]
pub mod models;
pub use models::*;

mod dual;
pub use dual::Dual;

mod ldl;
pub(crate) use ldl::LdlFactor;

mod recursion;

mod tree_factor;
pub(crate) use tree_factor::TreeFactor;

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

/// Which loop `solve_closure` could not close, and why.
///
/// `number` counts the loops from 1 in the order of the module's `LOOPS` (and of the equations file's loop
/// closure section); `dependent` names the loop's dependent coordinates. When the input itself (an
/// independent coordinate or the guess) is not finite, `number` is 0 and `dependent` is empty.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LoopError {
    /// The loop, from 1; 0 for an input that is not finite.
    pub number: usize,
    /// The loop's dependent coordinates, as named in the model file.
    pub dependent: &'static [&'static str],
    /// What went wrong.
    pub kind: ClosureError,
}

impl core::error::Error for LoopError {}

impl core::fmt::Display for LoopError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        if self.number == 0 {
            return write!(f, "{}", self.kind);
        }
        write!(f, "loop {} (", self.number)?;
        for (i, name) in self.dependent.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            f.write_str(name)?;
        }
        write!(f, "): {}", self.kind)
    }
}

/// Solves the small system `a x = b` by Gaussian elimination with partial pivoting; `None` when a pivot is
/// zero (a singular `a`). Allocation-free and panic-free (every access is checked).
fn solve_small<T: Real, const K: usize>(
    mut a: nalgebra::SMatrix<T, K, K>,
    mut b: nalgebra::SVector<T, K>,
) -> Option<nalgebra::SVector<T, K>> {
    let at = |m: &nalgebra::SMatrix<T, K, K>, r: usize, c: usize| m.get((r, c)).copied().unwrap_or(T::zero());
    for col in 0..K {
        let pivot = (col..K).max_by(|&x, &y| {
            at(&a, x, col).abs().partial_cmp(&at(&a, y, col).abs()).unwrap_or(core::cmp::Ordering::Equal)
        })?;
        if at(&a, pivot, col) == T::zero() {
            return None;
        }
        a.swap_rows(col, pivot);
        b.swap_rows(col, pivot);
        let d = at(&a, col, col);
        for row in col + 1..K {
            let f = at(&a, row, col) / d;
            for c in col..K {
                let v = at(&a, row, c) - f * at(&a, col, c);
                if let Some(x) = a.get_mut((row, c)) {
                    *x = v;
                }
            }
            let v = b.get(row).copied().unwrap_or(T::zero()) - f * b.get(col).copied().unwrap_or(T::zero());
            if let Some(x) = b.get_mut(row) {
                *x = v;
            }
        }
    }
    let mut x = b;
    for row in (0..K).rev() {
        let mut v = b.get(row).copied().unwrap_or(T::zero());
        for c in row + 1..K {
            v -= at(&a, row, c) * x.get(c).copied().unwrap_or(T::zero());
        }
        if let Some(y) = x.get_mut(row) {
            *y = v / at(&a, row, row);
        }
    }
    Some(x)
}

/// The guess with the independent coordinates of `fixed` put in place, or [`ClosureError::NonFinite`] when a
/// value is not finite. Positions out of range are skipped (they cannot occur in generated calls).
pub(crate) fn with_independent<T: Real, const NQ: usize, const DOF: usize>(
    guess: nalgebra::SVector<T, NQ>,
    fixed: &nalgebra::SVector<T, DOF>,
    independent: &[usize; DOF],
) -> Result<nalgebra::SVector<T, NQ>, ClosureError> {
    let mut q = guess;
    for (&i, &v) in independent.iter().zip(fixed.iter()) {
        if let Some(x) = q.get_mut(i) {
            *x = v;
        }
    }
    if q.iter().all(|x| x.is_finite()) {
        Ok(q)
    } else {
        Err(ClosureError::NonFinite)
    }
}

/// Newton's method on one loop: the `K` equations `rows` of Φ(q) = 0 over its `K` dependent coordinates, which
/// are at positions `coordinates` in `q` and `columns` in Φ_d, starting from (and updating) `q`.
///
/// `residual(q)` is all of Φ and `jacobian(q)` all of Φ_d; the loop's block is taken from them (Φ_d is block
/// diagonal over the loops, so the other loops' coordinates do not enter). Allocation-free and panic-free:
/// positions out of range read as zero and are skipped.
pub(crate) fn close_loop<T: Real, const NQ: usize, const NC: usize, const K: usize>(
    q: &mut nalgebra::SVector<T, NQ>,
    rows: &[usize; K],
    coordinates: &[usize; K],
    columns: &[usize; K],
    residual: impl Fn(&nalgebra::SVector<T, NQ>) -> nalgebra::SVector<T, NC>,
    jacobian: impl Fn(&nalgebra::SVector<T, NQ>) -> nalgebra::SMatrix<T, NC, NC>,
) -> Result<(), ClosureError> {
    let amax = |v: &[T]| v.iter().fold(T::zero(), |m, x| if x.abs() > m { x.abs() } else { m });
    // The tolerances scale with the precision: |Φ| ≤ 4500 ε is 1e-12 in f64 and 5e-4 in f32.
    let eps = T::default_epsilon();
    let (step_tol, accept) = (eps * T::lit(8.0), eps * T::lit(4500.0));
    let block = |full: &nalgebra::SVector<T, NC>| {
        nalgebra::SVector::<T, K>::from_fn(|i, _| rows.get(i).and_then(|&r| full.get(r)).copied().unwrap_or(T::zero()))
    };
    for _ in 0..50 {
        let r = block(&residual(q));
        if !r.iter().all(|x| x.is_finite()) {
            return Err(ClosureError::NonFinite);
        }
        let full = jacobian(q);
        let j = nalgebra::SMatrix::<T, K, K>::from_fn(|i, k| match (rows.get(i), columns.get(k)) {
            (Some(&a), Some(&b)) => full.get((a, b)).copied().unwrap_or(T::zero()),
            _ => T::zero(),
        });
        let step = match solve_small(j, r) {
            Some(s) if s.iter().all(|x| x.is_finite()) => s,
            _ => return Err(ClosureError::Singular),
        };
        for (&i, d) in coordinates.iter().zip(step.iter()) {
            if let Some(x) = q.get_mut(i) {
                *x -= *d;
            }
        }
        let small_step = step.iter().all(|d| d.abs() <= step_tol * (T::one() + amax(q.as_slice())));
        if small_step || amax(r.as_slice()) <= step_tol {
            if !q.iter().all(|x| x.is_finite()) {
                return Err(ClosureError::NonFinite);
            }
            return if amax(block(&residual(q)).as_slice()) <= accept {
                Ok(())
            } else {
                Err(ClosureError::NotConverged)
            };
        }
    }
    Err(ClosureError::NotConverged)
}

/// `a · b + c` in f64: one fused multiply-add (a single rounding) where the build has the `std` feature and the
/// target has the FMA instruction (x86-64 with `target_feature = "fma"`, aarch64), else a product and a sum,
/// rounded twice, exactly as `a * b + c`.
#[inline(always)]
fn fmuladd_f64(a: f64, b: f64, c: f64) -> f64 {
    #[cfg(all(feature = "std", any(target_feature = "fma", target_arch = "aarch64")))]
    {
        a.mul_add(b, c)
    }
    #[cfg(not(all(feature = "std", any(target_feature = "fma", target_arch = "aarch64"))))]
    {
        a * b + c
    }
}

/// `a · b + c` in f32, fused under the same conditions as [`fmuladd_f64`].
#[inline(always)]
fn fmuladd_f32(a: f32, b: f32, c: f32) -> f32 {
    #[cfg(all(feature = "std", any(target_feature = "fma", target_arch = "aarch64")))]
    {
        a.mul_add(b, c)
    }
    #[cfg(not(all(feature = "std", any(target_feature = "fma", target_arch = "aarch64"))))]
    {
        a * b + c
    }
}

/// Whether [`sincos_kernel`] is accurate for `x`: |x| < 10⁶ (false for NaN and ±∞).
#[inline(always)]
fn in_kernel_range(x: f64) -> bool {
    x.abs() < 1.0e6
}

/// The sine and cosine of `x` for |x| < 10⁶, to within about one unit in the last place, without a branch, so
/// that a loop over an array of angles vectorises: x = k π/2 + r with |r| ≤ π/4 (π/2 in three parts, so r is
/// exact to |x| < 2^20), then the Taylor series of sin r to r^15 and of cos r to r^16 (by Estrin's scheme),
/// whose truncation errors (below 5e-17 on |r| ≤ π/4) are under half a unit in the last place; the quadrant
/// k mod 4 swaps the two and flips their signs by bit operations.
#[inline(always)]
fn sincos_kernel(x: f64) -> (f64, f64) {
    // π/2 = P1 + P2 + P3, each part with trailing zero bits so that k·P1 and k·P2 are exact for |k| < 2^20.
    const P1: f64 = 1.570_796_326_734_125_6;
    const P2: f64 = 6.077_100_506_303_966e-11;
    const P3: f64 = 2.022_266_248_795_950_6e-21;
    // Adding 1.5·2^52 rounds to the nearest integer k without a library call, and leaves k in the low bits of
    // the sum's representation (two's complement, since 2^51 is a multiple of 4).
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let shifted = x * core::f64::consts::FRAC_2_PI + ROUND;
    let k = shifted - ROUND;
    let quadrant = shifted.to_bits();
    let r = ((x - k * P1) - k * P2) - k * P3;
    // sin r = r + r z P(z) and cos r = 1 + z Q(z) with z = r², P and Q the Taylor coefficients (−1/3!, 1/5!, …
    // and −1/2!, 1/4!, …), evaluated by Estrin's scheme: pairs first, then z², z⁴, so that the multiply-adds
    // do not wait on one another as they do in Horner's rule.
    let z = r * r;
    let z2 = z * z;
    let z4 = z2 * z2;
    let p01 = fmuladd_f64(z, 1.0 / 120.0, -1.0 / 6.0);
    let p23 = fmuladd_f64(z, 1.0 / 362_880.0, -1.0 / 5040.0);
    let p45 = fmuladd_f64(z, 1.0 / 6_227_020_800.0, -1.0 / 39_916_800.0);
    let p6 = -1.0 / 1_307_674_368_000.0;
    let p = fmuladd_f64(z4, fmuladd_f64(z2, p6, p45), fmuladd_f64(z2, p23, p01));
    let q01 = fmuladd_f64(z, 1.0 / 24.0, -0.5);
    let q23 = fmuladd_f64(z, 1.0 / 40_320.0, -1.0 / 720.0);
    let q45 = fmuladd_f64(z, 1.0 / 479_001_600.0, -1.0 / 3_628_800.0);
    let q67 = fmuladd_f64(z, 1.0 / 20_922_789_888_000.0, -1.0 / 87_178_291_200.0);
    let q = fmuladd_f64(z4, fmuladd_f64(z2, q67, q45), fmuladd_f64(z2, q23, q01));
    let s = fmuladd_f64(r * z, p, r);
    let c = fmuladd_f64(z, q, 1.0);
    // Quadrant k: (s, c), (c, −s), (−s, −c), (−c, s) for k mod 4 = 0, 1, 2, 3.
    let (a, b) = if quadrant & 1 == 1 { (c, s) } else { (s, c) };
    let sign_a = (quadrant & 2) << 62;
    let sign_b = ((quadrant ^ (quadrant >> 1)) & 1) << 63;
    (f64::from_bits(a.to_bits() ^ sign_a), f64::from_bits(b.to_bits() ^ sign_b))
}

/// The sine and cosine of `x`: [`sincos_kernel`], and libm beyond |x| = 10⁶ or for non-finite arguments.
#[inline]
fn sincos_f64(x: f64) -> (f64, f64) {
    if in_kernel_range(x) {
        sincos_kernel(x)
    } else {
        libm::sincos(x)
    }
}

/// The sines and cosines of `N` angles at once, each bit for bit what [`sincos_f64`] gives: when every angle
/// is in the kernel's range, one loop without branches that the compiler turns into SIMD code (four lanes with
/// AVX2); otherwise angle by angle.
#[inline]
fn sincos_f64_array<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    if x.iter().all(|&v| in_kernel_range(v)) {
        for ((xi, si), ci) in x.iter().zip(s.iter_mut()).zip(c.iter_mut()) {
            (*si, *ci) = sincos_kernel(*xi);
        }
    } else {
        for ((xi, si), ci) in x.iter().zip(s.iter_mut()).zip(c.iter_mut()) {
            (*si, *ci) = sincos_f64(*xi);
        }
    }
    (s, c)
}

/// The arithmetic the straight-line functions of the models need: the field operations, literals, the fused
/// multiply-add and the sine and cosine. `f64`, `f32` and the dual numbers [`Dual`] have it, so that every
/// straight-line function also gives its own forward-mode derivatives.
pub trait Number:
    nalgebra::Scalar
    + Copy
    + core::ops::Add<Output = Self>
    + core::ops::Sub<Output = Self>
    + core::ops::Mul<Output = Self>
    + core::ops::Div<Output = Self>
    + core::ops::Neg<Output = Self>
{
    /// A literal of the emitted code, rounded to this type.
    fn lit(x: f64) -> Self;
    /// The sine and cosine of an angle, in one call.
    fn sincos(self) -> (Self, Self);
    /// The sines and cosines of several angles, in one call (vectorised for `f64`).
    fn sincos_array<const N: usize>(x: [Self; N]) -> ([Self; N], [Self; N]);
    /// `a · b + c`, as one fused multiply-add where the target has the instruction and the crate's `std`
    /// feature is on (rounded once), else as `a * b + c` (rounded twice). The emitted code writes every
    /// product that feeds a sum this way.
    fn fmuladd(a: Self, b: Self, c: Self) -> Self;
}

/// The floating-point types the generated functions work in: `f64`, and `f32` for single-precision FPUs. The
/// functions that factor, solve or iterate (`forward_dynamics`, `solve_closure`, …) need this; the
/// straight-line ones need only [`Number`].
pub trait Real: Number + nalgebra::RealField {}

impl Real for f64 {}

impl Real for f32 {}

impl Number for f64 {
    #[inline]
    fn lit(x: f64) -> f64 {
        x
    }

    #[inline]
    fn sincos(self) -> (f64, f64) {
        sincos_f64(self)
    }

    #[inline]
    fn sincos_array<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
        sincos_f64_array(x)
    }

    #[inline(always)]
    fn fmuladd(a: f64, b: f64, c: f64) -> f64 {
        fmuladd_f64(a, b, c)
    }
}

impl Number for f32 {
    #[inline]
    fn lit(x: f64) -> f32 {
        x as f32
    }

    #[inline]
    fn sincos(self) -> (f32, f32) {
        libm::sincosf(self)
    }

    #[inline]
    fn sincos_array<const N: usize>(x: [f32; N]) -> ([f32; N], [f32; N]) {
        let mut s = [0.0; N];
        let mut c = [0.0; N];
        for ((xi, si), ci) in x.iter().zip(s.iter_mut()).zip(c.iter_mut()) {
            (*si, *ci) = libm::sincosf(*xi);
        }
        (s, c)
    }

    #[inline(always)]
    fn fmuladd(a: f32, b: f32, c: f32) -> f32 {
        fmuladd_f32(a, b, c)
    }
}

/// The sine and cosine of an angle, in one call.
#[inline]
pub(crate) fn sin_cos<T: Number>(x: T) -> (T, T) {
    x.sincos()
}

/// The sines and cosines of several angles, in one call: `(sines, cosines)`.
#[inline]
pub(crate) fn sin_cos_array<T: Number, const N: usize>(x: [T; N]) -> ([T; N], [T; N]) {
    T::sincos_array(x)
}

#[cfg(test)]
mod tests {
    /// The angles of the accuracy tests: −200 to 200 in steps of about 10⁻³.
    fn angles() -> impl Iterator<Item = f64> {
        (-200_000..=200_000).map(|i| i as f64 * 1.0e-3 + (i as f64 * 0.618).sin() * 1.0e-4)
    }

    /// The inlined sine and cosine agree with libm's to two units in the last place (absolute, relative to 1)
    /// over the angles a mechanism meets, and exactly at zero; huge and non-finite arguments go to libm. With the
    /// `std` feature and FMA this checks the fused path, otherwise the unfused one.
    #[test]
    fn sincos_matches_libm() {
        let mut worst: f64 = 0.0;
        for x in angles() {
            let (s, c) = super::sincos_f64(x);
            let (ls, lc) = libm::sincos(x);
            worst = worst.max((s - ls).abs()).max((c - lc).abs());
        }
        assert!(worst <= 2.0 * f64::EPSILON, "worst difference {worst:e}");
        assert_eq!(super::sincos_f64(0.0), (0.0, 1.0));
        for x in [1.0e7, -3.0e9, f64::INFINITY, f64::NAN] {
            let (s, c) = super::sincos_f64(x);
            let (ls, lc) = libm::sincos(x);
            assert!((s == ls || (s.is_nan() && ls.is_nan())) && (c == lc || (c.is_nan() && lc.is_nan())));
        }
    }

    /// The batch of angles gives, lane by lane, the same bits as one angle at a time (so it meets the same
    /// two-unit bound), in batches of 1, 4 and 7 (one SIMD register, and a remainder), also when one angle of a
    /// batch is outside the kernel's range and the batch takes the angle-by-angle path.
    #[test]
    fn sincos_array_matches_scalar() {
        fn check<const N: usize>(x: [f64; N]) {
            let (s, c) = super::sincos_f64_array(x);
            for i in 0..N {
                let (si, ci) = super::sincos_f64(x[i]);
                let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
                assert!(same(s[i], si) && same(c[i], ci), "angle {} of {N}: {:e}", i, x[i]);
            }
        }
        let all: [f64; 7 * 1024] = {
            let mut v = [0.0; 7 * 1024];
            for (slot, x) in v.iter_mut().zip(angles().step_by(57)) {
                *slot = x;
            }
            v
        };
        for chunk in all.chunks_exact(7) {
            let a: [f64; 7] = core::array::from_fn(|i| chunk[i]);
            check(a);
            check([a[0]]);
            check([a[0], a[1], a[2], a[3]]);
        }
        check([0.5, 1.0e7, -2.0, f64::NAN]);
        check([f64::INFINITY, 0.0, -0.0]);
        let f32_batch = super::Number::sincos_array([0.5_f32, -3.0]);
        assert_eq!(f32_batch, ([libm::sinf(0.5), libm::sinf(-3.0)], [libm::cosf(0.5), libm::cosf(-3.0)]));
    }

    /// `fmuladd` is `a * b + c`, rounded once or twice: here exact either way, and close to the product and
    /// sum rounded twice in general.
    #[test]
    fn fmuladd_is_a_product_plus_a_sum() {
        assert_eq!(<f64 as super::Number>::fmuladd(3.0, 0.5, -1.0), 0.5);
        assert_eq!(<f32 as super::Number>::fmuladd(3.0, 0.5, -1.0), 0.5);
        let (a, b, c) = (0.1_f64, 0.7_f64, -0.07_f64);
        let fused = <f64 as super::Number>::fmuladd(a, b, c);
        assert!((fused - (a * b + c)).abs() <= f64::EPSILON * 0.07);
    }

    /// The path taken is the one the configuration promises: (1 + 2⁻³⁰)(1 − 2⁻³⁰) − 1 is −2⁻⁶⁰ rounded once
    /// and 0 rounded twice.
    #[test]
    fn fmuladd_fuses_exactly_when_configured() {
        let e = 1.0 / (1_u64 << 30) as f64;
        let r = <f64 as super::Number>::fmuladd(1.0 + e, 1.0 - e, -1.0);
        if cfg!(all(feature = "std", any(target_feature = "fma", target_arch = "aarch64"))) {
            assert_eq!(r, -(e * e));
        } else {
            assert_eq!(r, 0.0);
        }
    }
}
