//! The L D Lᵀ factorisation behind `forward_dynamics_jacobians`: one factorisation of M, then q̈ and every column
//! of the Jacobians solved with it, in the operation order of the emitted `forward_dynamics`.

use crate::{DynamicsError, Real};
use nalgebra::{SMatrix, SVector};

/// The L D Lᵀ factorisation of a symmetric positive definite matrix M (L unit lower triangular), computed once
/// and used for many right-hand sides: `forward_dynamics_jacobians` solves for q̈ and for every column of its
/// Jacobians with one factorisation.
///
/// The factorisation and the solves perform the same floating-point operations, in the same order, as the
/// unrolled solve of the emitted `forward_dynamics` (d_j = m_jj − Σ_k l_jk w_jk, w_ij = m_ij − Σ_k w_ik l_jk,
/// l_ij = w_ij / d_j as a product with 1 / d_j, then L z = b, y = z / d, Lᵀ x = y, each sum from the lowest
/// index), so q̈ is bit for bit the one `forward_dynamics` returns. Only the upper triangle of M is read.
///
/// The factorisation runs right-looking: once column k of L is known, every later entry subtracts its term k
/// at once, along whole columns that the compiler vectorises; each entry still starts from m_ij and subtracts
/// its terms in increasing k, so the result is that of the sums above. The solves keep the right-hand sides
/// transposed (row i of every column contiguous), so each step updates all columns at once. Not inlined:
/// merged into the long straight-line functions that produce M, loops compile several times slower (measured
/// with AVX-512 code generation for the former `solve_spd_columns`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LdlFactor<T: Real, const N: usize> {
    /// L by columns (`columns.data.0[k]` is column k), zero on and above the diagonal.
    columns: SMatrix<T, N, N>,
    /// L by rows (`rows.data.0[i]` is row i), the transpose of `columns`.
    rows: SMatrix<T, N, N>,
    /// 1 / d_j.
    inv_d: SVector<T, N>,
}

/// True when every entry is finite: x − x is 0 for a finite x and NaN otherwise; the comparisons are combined
/// without branches, so the check vectorises.
#[inline(always)]
fn all_finite<T: Real>(xs: &[T]) -> bool {
    xs.iter().fold(true, |ok, &x| ok & (x - x == T::zero()))
}

impl<T: Real, const N: usize> LdlFactor<T, N> {
    /// Factors `m`; an error when an entry is not finite or a pivot is not positive (or NaN).
    #[inline(never)]
    pub(crate) fn new(m: &SMatrix<T, N, N>) -> Result<Self, DynamicsError> {
        if !all_finite(m.as_slice()) {
            return Err(DynamicsError::NonFinite);
        }
        // Column j of the transpose holds row j of M, so its part from the diagonal down is M's upper triangle.
        let mut a = m.transpose();
        let mut inv_d = SVector::<T, N>::zeros();
        let columns: &mut [[T; N]] = &mut a.data.0;
        for k in 0..N {
            let Some((head, later)) = columns.split_at_mut_checked(k + 1) else { break };
            let Some(column) = head.last_mut() else { break };
            // Column k from the diagonal down is d_k and w_ik, complete now; above it, values never read.
            let d = column.get(k).copied().unwrap_or_else(T::zero);
            if d.partial_cmp(&T::zero()) != Some(core::cmp::Ordering::Greater) {
                return Err(DynamicsError::NotPositiveDefinite);
            }
            let inv = T::lit(1.0) / d;
            if let Some(slot) = inv_d.get_mut(k) {
                *slot = inv;
            }
            let w = *column;
            for (target, &w_jk) in later.iter_mut().zip(w.iter().skip(k + 1)) {
                // Entry (i, j), i ≥ j > k, subtracts w_ik l_jk; the whole column is updated (rows above j are
                // never read), so that the length is fixed.
                let l_jk = w_jk * inv;
                target.iter_mut().zip(&w).for_each(|(x, &w_ik)| *x -= w_ik * l_jk);
            }
            for (i, x) in column.iter_mut().enumerate() {
                *x = if i > k { *x * inv } else { T::zero() };
            }
        }
        Ok(LdlFactor { columns: a, rows: a.transpose(), inv_d })
    }

    /// Solves M x = b for every column of `b`; an error when the solution is not finite, which it is not
    /// whenever an entry of `b` is not (every step only subtracts from an entry or scales it by 1 / d_j > 0).
    #[inline(never)]
    pub(crate) fn solve<const C: usize>(&self, b: SMatrix<T, N, C>) -> Result<SMatrix<T, N, C>, DynamicsError> {
        let mut xt = b.transpose();
        let unknowns: &mut [[T; C]] = &mut xt.data.0;
        // L z = b: z_i = b_i − l_i0 z_0 − l_i1 z_1 − …
        for (i, l_row) in self.rows.data.0.iter().enumerate().skip(1) {
            let Some((done, rest)) = unknowns.split_at_mut_checked(i) else { break };
            let Some(row) = rest.first_mut() else { break };
            let mut z = *row;
            for (earlier, &l_ik) in done.iter().zip(l_row) {
                z.iter_mut().zip(earlier).for_each(|(x, &y)| *x -= l_ik * y);
            }
            *row = z;
        }
        // y = z / d.
        for (row, &inv) in unknowns.iter_mut().zip(self.inv_d.iter()) {
            row.iter_mut().for_each(|x| *x *= inv);
        }
        // Lᵀ x = y: x_i = y_i − l_(i+1)i x_(i+1) − l_(i+2)i x_(i+2) − …
        for (i, l_column) in self.columns.data.0.iter().enumerate().rev() {
            let Some((head, later)) = unknowns.split_at_mut_checked(i + 1) else { break };
            let Some(row) = head.last_mut() else { break };
            let mut x = *row;
            for (after, &l_ji) in later.iter().zip(l_column.iter().skip(i + 1)) {
                x.iter_mut().zip(after).for_each(|(x, &y)| *x -= l_ji * y);
            }
            *row = x;
        }
        if all_finite(xt.as_slice()) {
            Ok(xt.transpose())
        } else {
            Err(DynamicsError::NonFinite)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::LdlFactor;
    use crate::{DynamicsError, Real};
    use nalgebra::SMatrix;

    /// The documented operation order, written out as plain sums with (row, column) indexing: the oracle the
    /// vectorised factorisation and solves must reproduce bit for bit.
    fn reference<T: Real, const N: usize, const C: usize>(m: &SMatrix<T, N, N>, b: &SMatrix<T, N, C>) -> SMatrix<T, N, C> {
        let upper = |r: usize, c: usize| m[(r.min(c), r.max(c))];
        let (mut l, mut w, mut inv_d) = (SMatrix::<T, N, N>::zeros(), SMatrix::<T, N, N>::zeros(), [T::zero(); N]);
        for j in 0..N {
            let mut d = upper(j, j);
            for k in 0..j {
                d -= l[(j, k)] * w[(j, k)];
            }
            inv_d[j] = T::lit(1.0) / d;
            for i in j + 1..N {
                let mut s = upper(i, j);
                for k in 0..j {
                    s -= w[(i, k)] * l[(j, k)];
                }
                w[(i, j)] = s;
                l[(i, j)] = s * inv_d[j];
            }
        }
        let mut x = *b;
        for c in 0..C {
            for i in 0..N {
                let mut z = b[(i, c)];
                for k in 0..i {
                    z -= l[(i, k)] * x[(k, c)];
                }
                x[(i, c)] = z;
            }
            for i in 0..N {
                x[(i, c)] *= inv_d[i];
            }
            for i in (0..N).rev() {
                let mut s = x[(i, c)];
                for j in i + 1..N {
                    s -= l[(j, i)] * x[(j, c)];
                }
                x[(i, c)] = s;
            }
        }
        x
    }

    /// A small deterministic generator (SplitMix64), uniform in [−1, 1).
    struct Draws(u64);

    impl Draws {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// A random symmetric positive definite matrix (A Aᵀ + N I, in f64 then rounded to `T`) and right-hand sides.
    fn problem<T: Real, const N: usize, const C: usize>(seed: u64) -> (SMatrix<T, N, N>, SMatrix<T, N, C>) {
        let mut draws = Draws(seed);
        let a = SMatrix::<f64, N, N>::from_fn(|_, _| draws.next());
        let m = a * a.transpose() + SMatrix::<f64, N, N>::identity() * N as f64;
        let b = SMatrix::<f64, N, C>::from_fn(|_, _| 10.0 * draws.next());
        (m.map(T::lit), b.map(T::lit))
    }

    fn check<T: Real, const N: usize, const C: usize>(seeds: u64) {
        for seed in 0..seeds {
            let (m, b) = problem::<T, N, C>(seed);
            let x = LdlFactor::new(&m).and_then(|f| f.solve(b)).expect("positive definite");
            assert_eq!(x, reference(&m, &b), "N = {N}, C = {C}, seed {seed}");
            let residual = (m * x - b).amax() / b.amax();
            assert!(residual <= T::lit(1.0e3) * T::default_epsilon(), "N = {N}, C = {C}: residual {residual:?}");
        }
    }

    /// Bit for bit the plain sums in the documented order, for sizes from 1 to 37 (the human model) and 1, N and
    /// 2N right-hand sides, in f64 and f32; and M x = b to rounding.
    #[test]
    fn factor_and_solve_reproduce_the_documented_order() {
        check::<f64, 1, 1>(5);
        check::<f64, 2, 3>(20);
        check::<f64, 5, 1>(20);
        check::<f64, 9, 9>(20);
        check::<f64, 12, 1>(20);
        check::<f64, 12, 12>(20);
        check::<f64, 12, 24>(20);
        check::<f64, 37, 37>(5);
        check::<f32, 7, 1>(20);
        check::<f32, 12, 12>(20);
    }

    /// Only the upper triangle of M is read: garbage below the diagonal changes nothing.
    #[test]
    fn only_the_upper_triangle_is_read() {
        let (m, b) = problem::<f64, 6, 2>(3);
        let mut scribbled = m;
        for i in 0..6 {
            for j in 0..i {
                scribbled[(i, j)] = 1.0e300 * (i + j) as f64;
            }
        }
        let solve = |m: &SMatrix<f64, 6, 6>| LdlFactor::new(m).and_then(|f| f.solve(b));
        assert_eq!(solve(&scribbled), solve(&m));
    }

    /// Non-finite entries of M or of a right-hand side, and matrices that are not positive definite, are errors.
    #[test]
    fn bad_input_is_an_error() {
        let (m, b) = problem::<f64, 4, 2>(7);
        let factor = LdlFactor::new(&m).expect("positive definite");
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for at in [(0, 0), (3, 1), (2, 0)] {
                let mut mb = m;
                mb[(at.0.min(at.1), at.0.max(at.1))] = bad;
                assert_eq!(LdlFactor::new(&mb).err(), Some(DynamicsError::NonFinite));
                let mut bb = b;
                bb[at] = bad;
                assert_eq!(factor.solve(bb).err(), Some(DynamicsError::NonFinite), "{bad} at {at:?}");
            }
        }
        let mut indefinite = m;
        indefinite[(2, 2)] = -1.0;
        assert_eq!(LdlFactor::new(&indefinite).err(), Some(DynamicsError::NotPositiveDefinite));
        let mut singular = SMatrix::<f64, 4, 4>::identity();
        singular[(3, 3)] = 0.0;
        assert_eq!(LdlFactor::new(&singular).err(), Some(DynamicsError::NotPositiveDefinite));
    }
}
