//! Dual numbers: forward-mode derivatives of any straight-line function of a model, along `N` directions at once.
//!
//! A [`Dual`] carries a value and its derivatives along `N` directions. Every straight-line function is generic
//! over [`Number`], so calling it with duals evaluates it and its directional derivatives in one pass: the chain
//! rule is applied operation by operation, exactly (no step size), with the rounding of the arithmetic itself.
//! The models whose straight-line `linearisation_terms` would be too long to emit ([`jacobians`]) use this at
//! run time, and a controller can use it on any function, e.g. to differentiate `kinetic_energy`.
//!
//! A dual of width `N` is `N + 1` values, and a function run in duals needs that many times the stack of its
//! temporaries: in a debug build (which does not share stack slots between them) the human's energies in duals
//! of all 37 directions overflow a 2 MiB thread stack. Use a few directions at a time, as [`jacobians`] does.

use crate::Number;
use nalgebra::{SMatrix, SVector};

/// A value `re` and its derivatives `eps` along `N` directions: `re + Σ eps[k] ε_k` with ε_j ε_k = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<T, const N: usize> {
    /// The value.
    pub re: T,
    /// The derivatives along the `N` directions.
    pub eps: [T; N],
}

impl<T: Number, const N: usize> Dual<T, N> {
    /// A value that does not move along any direction.
    #[inline]
    pub fn constant(re: T) -> Self {
        Dual { re, eps: [T::lit(0.0); N] }
    }

    /// A value that moves with unit rate along direction `k` (along none when `k ≥ N`).
    #[inline]
    pub fn variable(re: T, k: usize) -> Self {
        let mut d = Dual::constant(re);
        if let Some(e) = d.eps.get_mut(k) {
            *e = T::lit(1.0);
        }
        d
    }

    /// `re` with the derivatives `f(k)` along each direction k.
    #[inline]
    fn with(re: T, f: impl Fn(usize) -> T) -> Self {
        let mut eps = [re; N];
        for (k, e) in eps.iter_mut().enumerate() {
            *e = f(k);
        }
        Dual { re, eps }
    }
}

impl<T: Number, const N: usize> core::ops::Add for Dual<T, N> {
    type Output = Self;
    #[inline]
    fn add(self, b: Self) -> Self {
        Dual::with(self.re + b.re, |k| self.eps[k] + b.eps[k])
    }
}

impl<T: Number, const N: usize> core::ops::Sub for Dual<T, N> {
    type Output = Self;
    #[inline]
    fn sub(self, b: Self) -> Self {
        Dual::with(self.re - b.re, |k| self.eps[k] - b.eps[k])
    }
}

impl<T: Number, const N: usize> core::ops::Neg for Dual<T, N> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Dual::with(-self.re, |k| -self.eps[k])
    }
}

impl<T: Number, const N: usize> core::ops::Mul for Dual<T, N> {
    type Output = Self;
    /// (a + a′ε)(b + b′ε) = ab + (a b′ + a′ b) ε.
    #[inline]
    fn mul(self, b: Self) -> Self {
        Dual::with(self.re * b.re, |k| T::fmuladd(self.re, b.eps[k], self.eps[k] * b.re))
    }
}

impl<T: Number, const N: usize> core::ops::Div for Dual<T, N> {
    type Output = Self;
    /// (a + a′ε)/(b + b′ε) = a/b + (a′ − (a/b) b′)/b ε.
    #[inline]
    fn div(self, b: Self) -> Self {
        let inverse = T::lit(1.0) / b.re;
        let r = self.re * inverse;
        Dual::with(r, |k| (self.eps[k] - r * b.eps[k]) * inverse)
    }
}

impl<T: Number, const N: usize> Number for Dual<T, N> {
    #[inline]
    fn lit(x: f64) -> Self {
        Dual::constant(T::lit(x))
    }

    /// sin(x + x′ε) = sin x + cos x · x′ε and cos(x + x′ε) = cos x − sin x · x′ε.
    #[inline]
    fn sincos(self) -> (Self, Self) {
        let (s, c) = self.re.sincos();
        (Dual::with(s, |k| c * self.eps[k]), Dual::with(c, |k| -(s * self.eps[k])))
    }

    /// The values' sines and cosines in one call of `T`'s (vectorised for `f64`), then their derivatives.
    #[inline]
    fn sincos_array<const M: usize>(x: [Self; M]) -> ([Self; M], [Self; M]) {
        let (s, c) = T::sincos_array(x.map(|d| d.re));
        let mut sines = [Dual::constant(T::lit(0.0)); M];
        let mut cosines = sines;
        for (((d, (si, ci)), sd), cd) in x.iter().zip(s.iter().zip(&c)).zip(sines.iter_mut()).zip(cosines.iter_mut()) {
            *sd = Dual::with(*si, |k| *ci * d.eps[k]);
            *cd = Dual::with(*ci, |k| -(*si * d.eps[k]));
        }
        (sines, cosines)
    }

    /// a b + c, with the value fused as `T` fuses it.
    #[inline]
    fn fmuladd(a: Self, b: Self, c: Self) -> Self {
        Dual::with(T::fmuladd(a.re, b.re, c.re), |k| T::fmuladd(a.re, b.eps[k], T::fmuladd(a.eps[k], b.re, c.eps[k])))
    }
}

/// The directions in which the coordinates move when the independent coordinates do: column k is ∂q/∂q_k on the
/// constraint manifold, with 1 in row `independent[k]` and the velocity ratios ∂q̇_d/∂q̇_k (`rates` of the unit
/// rate vector e_k, in `dependent` order) in the rows `dependent`. For an open model `dependent` is empty and
/// this is the identity. The positions are the module's own constants, all below `NQ`.
pub(crate) fn follow<T: Number, const NQ: usize, const DOF: usize, const NC: usize>(
    independent: &[usize; DOF],
    dependent: &[usize; NC],
    rates: impl Fn(&SVector<T, DOF>) -> SVector<T, NC>,
) -> SMatrix<T, NQ, DOF> {
    let (zero, one) = (T::lit(0.0), T::lit(1.0));
    let mut g = SMatrix::<T, NQ, DOF>::from_element(zero);
    for (k, &c) in independent.iter().enumerate() {
        if let Some(x) = g.get_mut((c, k)) {
            *x = one;
        }
        if NC > 0 {
            let unit = SVector::from_fn(|i, _| if i == k { one } else { zero });
            let ratios = rates(&unit);
            for (&d, &r) in dependent.iter().zip(ratios.iter()) {
                if let Some(x) = g.get_mut((d, k)) {
                    *x = r;
                }
            }
        }
    }
    g
}

/// B τ − f: the applied generalised forces of the inputs `tau` through the input matrix `b`, less `f`.
#[inline]
pub(crate) fn applied_minus<T: Number, const DOF: usize, const NU: usize>(
    b: &SMatrix<T, DOF, NU>,
    tau: &SVector<T, NU>,
    f: &SVector<T, DOF>,
) -> SVector<T, DOF> {
    SVector::from_fn(|i, _| b.row(i).iter().zip(tau.iter()).fold(-f[i], |acc, (&bij, &tj)| T::fmuladd(bij, tj, acc)))
}

/// The Jacobians ∂Q/∂q and ∂Q/∂q̇ of `residual` Q(q, q̇) at (`q`, `qd`), with respect to the independent
/// coordinates (moving the coordinates along `follow`, see [`follow`]) and the independent rates, by forward
/// mode: the 2 · DOF directions in passes of `W` duals each, so that a pass's temporaries stay small.
pub(crate) fn jacobians<T: Number, const W: usize, const NQ: usize, const DOF: usize>(
    q: &SVector<T, NQ>,
    qd: &SVector<T, DOF>,
    follow: &SMatrix<T, NQ, DOF>,
    residual: impl Fn(&SVector<Dual<T, W>, NQ>, &SVector<Dual<T, W>, DOF>) -> SVector<Dual<T, W>, DOF>,
) -> (SMatrix<T, DOF, DOF>, SMatrix<T, DOF, DOF>) {
    let zero = T::lit(0.0);
    let mut dq = SMatrix::<T, DOF, DOF>::from_element(zero);
    let mut dqd = SMatrix::<T, DOF, DOF>::from_element(zero);
    let mut start = 0;
    while start < 2 * DOF {
        // Direction start + l is coordinate k = start + l for k < DOF, else rate k − DOF.
        let q_dual = SVector::from_fn(|j, _| Dual::with(q[j], |l| follow.get((j, start + l)).copied().unwrap_or(zero)));
        let qd_dual = SVector::from_fn(|i, _| Dual::variable(qd[i], (DOF + i).wrapping_sub(start)));
        let r = residual(&q_dual, &qd_dual);
        for (i, ri) in r.iter().enumerate() {
            for (l, &e) in ri.eps.iter().enumerate() {
                let k = start + l;
                let target = if k < DOF { dq.get_mut((i, k)) } else { dqd.get_mut((i, k - DOF)) };
                if let Some(x) = target {
                    *x = e;
                }
            }
        }
        start += W;
    }
    (dq, dqd)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f(x, y) = x² sin y / (1 + y²) + x y, with its partial derivatives written out by hand.
    #[test]
    fn duals_give_the_hand_derivatives() {
        fn f<T: Number>(x: T, y: T) -> T {
            let (s, _) = y.sincos();
            T::fmuladd(x * x, s / (T::lit(1.0) + y * y), x * y)
        }
        for (x, y) in [(0.3, -1.2), (2.0, 0.7), (-1.5, 3.1)] {
            let d = f(Dual::<f64, 2>::variable(x, 0), Dual::variable(y, 1));
            let den = 1.0 + y * y;
            let fx = 2.0 * x * y.sin() / den + y;
            let fy = x * x * (y.cos() * den - y.sin() * 2.0 * y) / (den * den) + x;
            assert!((d.re - f(x, y)).abs() <= 1e-15 * (1.0 + d.re.abs()));
            assert!((d.eps[0] - fx).abs() <= 1e-14 * (1.0 + fx.abs()), "{} against {fx}", d.eps[0]);
            assert!((d.eps[1] - fy).abs() <= 1e-14 * (1.0 + fy.abs()), "{} against {fy}", d.eps[1]);
        }
    }

    /// The vectorised sines and cosines give the same duals as one at a time.
    #[test]
    fn sincos_array_matches_one_at_a_time() {
        let x = [Dual::<f64, 3>::variable(0.4, 0), Dual::variable(-2.5, 2), Dual::constant(7.0)];
        let (s, c) = Number::sincos_array(x);
        for (i, d) in x.iter().enumerate() {
            assert_eq!((s[i], c[i]), d.sincos());
        }
    }

    /// The Jacobians of a small residual in passes of two directions, against the hand derivatives, with one
    /// coordinate following the other (q₁ = 2 q₀ on the manifold).
    #[test]
    fn jacobians_follow_the_manifold() {
        let q = SVector::<f64, 2>::new(0.5, 1.0);
        let qd = SVector::<f64, 1>::new(-0.8);
        let follow = super::follow::<f64, 2, 1, 1>(&[0], &[1], |e| SVector::<f64, 1>::new(2.0 * e[0]));
        assert_eq!(follow, SMatrix::<f64, 2, 1>::new(1.0, 2.0));
        // Q = q₀ q₁ q̇² + sin q₁: along the manifold dQ/dq₀ = (q₁ + 2 q₀) q̇² + 2 cos q₁, dQ/dq̇ = 2 q₀ q₁ q̇.
        let (dq, dqd) = jacobians::<f64, 2, 2, 1>(&q, &qd, &follow, |q, qd| {
            SVector::from_element(q[0] * q[1] * qd[0] * qd[0] + q[1].sincos().0)
        });
        let expected_q = (1.0 + 2.0 * 0.5) * 0.64 + 2.0 * 1.0f64.cos();
        assert!((dq[(0, 0)] - expected_q).abs() <= 1e-15, "{} against {expected_q}", dq[(0, 0)]);
        assert!((dqd[(0, 0)] - 2.0 * 0.5 * 1.0 * -0.8).abs() <= 1e-15);
    }
}
