//! The L D Lᵀ factorisation behind `forward_dynamics_jacobians`: one factorisation of M, then q̈ and every column
//! of the Jacobians solved with it, in the operation order of the emitted `forward_dynamics`.

use crate::{DynamicsError, Real};
use nalgebra::SMatrix;

/// The L D Lᵀ factorisation of a symmetric positive definite matrix M (L unit lower triangular), computed once
/// and used for many right-hand sides: `forward_dynamics_jacobians` solves for q̈ and for every column of its
/// Jacobians with one factorisation.
///
/// The factorisation and the solves perform the same floating-point operations, in the same order, as the
/// unrolled solve of the emitted `forward_dynamics` (d_j = m_jj − Σ_k l_jk w_jk, w_ij = m_ij − Σ_k w_ik l_jk,
/// l_ij = w_ij / d_j as a product with 1 / d_j, then L z = b, y = z / d, Lᵀ x = y, each sum from the entry
/// computed first: the lowest index, except in Lᵀ x = y, which solves the last row first and sums from the
/// highest index, so that no sum waits on the entry solved just before it until its last term), so q̈ is bit
/// for bit the one `forward_dynamics` returns. Only the upper triangle of M is read. [`LdlFactor::solve_rows`],
/// for the Jacobians' right-hand sides, which no emitted solve has to match, makes each step of the solves one
/// multiply-add instead.
///
/// The factorisation runs right-looking on M's columns: once row k of the reduced upper triangle (w_kj, j > k)
/// is known, every later column j subtracts its term k, w_kj l_ik, at once, along the whole column (a fixed
/// length, which the compiler vectorises; the rows below the diagonal are never read). Each entry still starts
/// from m_ij and subtracts its terms in increasing k, so the result is that of the sums above. The solves keep
/// the right-hand sides transposed (row i of every column contiguous), so that each step updates all columns
/// at once, and read and write them column by column during the two sweeps instead of transposing. Not
/// inlined: merged into the long straight-line functions that produce M, loops compile several times slower
/// (measured with AVX-512 code generation for the former `solve_spd_columns`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LdlFactor<T: Real, const N: usize> {
    /// L by columns (`columns[k]` is column k), zero on and above the diagonal.
    columns: [[T; N]; N],
    /// 1 / d_j.
    inv_d: [T; N],
}

/// True when every entry is finite: x · 0 is ±0 for a finite x and NaN otherwise; the comparisons are combined
/// without branches, so the check vectorises.
#[inline(always)]
pub(crate) fn all_finite<T: Real>(xs: &[T]) -> bool {
    xs.iter().fold(true, |ok, &x| ok & (x * T::zero() == T::zero()))
}

/// Entry `i` of `v` (zero past the end, which the callers never reach).
#[inline(always)]
fn entry<T: Real, const N: usize>(v: &[T; N], i: usize) -> T {
    v.get(i).copied().unwrap_or_else(T::zero)
}

impl<T: Real, const N: usize> LdlFactor<T, N> {
    /// Factors `m`; an error when an entry is not finite or a pivot is not positive (or NaN).
    #[inline(never)]
    pub(crate) fn new(m: &SMatrix<T, N, N>) -> Result<Self, DynamicsError> {
        if !all_finite(m.as_slice()) {
            return Err(DynamicsError::NonFinite);
        }
        // Column j from row 0 to j is M's upper triangle; step k leaves w_kj (j > k) and d_k in row k.
        let mut a: [[T; N]; N] = m.data.0;
        let mut columns = [[T::zero(); N]; N];
        let mut inv_d = [T::zero(); N];
        for (k, (l_column, inv_slot)) in columns.iter_mut().zip(inv_d.iter_mut()).enumerate() {
            let Some((head, later)) = a.split_at_mut_checked(k + 1) else { break };
            let d = head.last().map_or_else(T::zero, |column| entry(column, k));
            if d.partial_cmp(&T::zero()) != Some(core::cmp::Ordering::Greater) {
                return Err(DynamicsError::NotPositiveDefinite);
            }
            let inv = T::lit(1.0) / d;
            *inv_slot = inv;
            for (l_ik, column) in l_column.iter_mut().skip(k + 1).zip(later.iter()) {
                *l_ik = entry(column, k) * inv;
            }
            let l_k = *l_column;
            for column in later.iter_mut() {
                // Column j > k: entry (i, j), i ≤ j, subtracts w_kj l_ik (l_ik is 0 for i ≤ k, rows i > j unread).
                let w_kj = entry(column, k);
                column.iter_mut().zip(&l_k).for_each(|(x, &l_ik)| *x -= w_kj * l_ik);
            }
        }
        Ok(LdlFactor { columns, inv_d })
    }

    /// Solves M x = b for every column of `b`; an error when the solution is not finite, which it is not
    /// whenever an entry of `b` is not (every step only subtracts from an entry or scales it by 1 / d_j > 0).
    #[inline(never)]
    pub(crate) fn solve<const C: usize>(&self, b: SMatrix<T, N, C>) -> Result<SMatrix<T, N, C>, DynamicsError> {
        // Row i of `unknowns` is entry i of every column: b, then z, then x.
        let mut unknowns = by_rows(&b);
        let mut solution = b;
        self.sweeps(&mut unknowns, |acc, a, b| acc - a * b, |i, x| put_row(&mut solution, i, x));
        finite(solution)
    }

    /// Solves M x = b in place for right-hand sides held by rows (`rows[i]` is entry i of every column), leaving
    /// the solution by rows and handing each row to `done(i, x_i)` as it becomes final: [`LdlFactor::solve`]
    /// without its two transposes, for a caller that builds its right-hand sides by rows and keeps the solution
    /// where it wants it (the Jacobians of `forward_dynamics_jacobians`, [`split_row`]). The same steps in the same
    /// order, each `acc − a b` one multiply-add ([`crate::Number::fmuladd`]`(−a, b, acc)`, rounded once where the
    /// target fuses, and exactly `solve`'s difference where it does not); an error when the solution is not finite.
    #[inline(never)]
    pub(crate) fn solve_rows<const C: usize>(
        &self,
        rows: &mut [[T; C]; N],
        done: impl FnMut(usize, &[T; C]),
    ) -> Result<(), DynamicsError> {
        self.sweeps(rows, |acc, a, b| T::fmuladd(-a, b, acc), done);
        finite_rows(rows)
    }

    /// The two sweeps on right-hand sides held by rows, in place: L z = b, then y = z / d and Lᵀ x = y, each
    /// step `acc − a b` as `step(acc, a, b)`, with `done(i, x_i)` as each row of the solution becomes final (last
    /// row first).
    #[inline(always)]
    fn sweeps<const C: usize>(
        &self,
        unknowns: &mut [[T; C]; N],
        step: impl Fn(T, T, T) -> T,
        mut done: impl FnMut(usize, &[T; C]),
    ) {
        // L z = b: z_i = b_i − l_i0 z_0 − l_i1 z_1 − …
        for i in 1..N {
            let Some((earlier_rows, rest)) = unknowns.split_at_mut_checked(i) else { break };
            let Some(row) = rest.first_mut() else { break };
            let mut z = *row;
            for (earlier, l_column) in earlier_rows.iter().zip(self.columns.iter()) {
                let l_ik = entry(l_column, i);
                z.iter_mut().zip(earlier).for_each(|(z, &y)| *z = step(*z, l_ik, y));
            }
            *row = z;
        }
        // y = z / d and Lᵀ x = y: x_i = y_i − l_(N−1)i x_(N−1) − … − l_(i+1)i x_(i+1), last row first, each sum
        // from the row solved first so that it waits on x_(i+1) only for its last term.
        for (i, (l_column, &inv)) in self.columns.iter().zip(self.inv_d.iter()).enumerate().rev() {
            let Some((head, later)) = unknowns.split_at_mut_checked(i + 1) else { break };
            let Some(row) = head.last_mut() else { break };
            let mut x = *row;
            x.iter_mut().for_each(|x| *x *= inv);
            for (after, &l_ji) in later.iter().zip(l_column.iter().skip(i + 1)).rev() {
                x.iter_mut().zip(after).for_each(|(x, &y)| *x = step(*x, l_ji, y));
            }
            *row = x;
            done(i, &x);
        }
    }
}

/// Writes row `i` of a solution by rows with 2 N columns (`W`) as row i of `first` (its first N entries) and of
/// `second` (the next N): `forward_dynamics_jacobians` solves for ∂q̈/∂q and ∂q̈/∂q̇ side by side and splits them
/// here, as each row becomes final, straight into the matrices it returns.
#[inline(always)]
pub(crate) fn split_row<T: Real, const N: usize, const W: usize>(
    first: &mut SMatrix<T, N, N>,
    second: &mut SMatrix<T, N, N>,
    i: usize,
    row: &[T; W],
) {
    let (a, b) = row.split_at(N.min(W));
    put_row(first, i, a);
    put_row(second, i, b);
}

/// The columns of `b` held by rows (row i holds entry i of every column), the layout the solves work in.
#[inline(always)]
pub(crate) fn by_rows<T: Real, const N: usize, const C: usize>(b: &SMatrix<T, N, C>) -> [[T; C]; N] {
    let mut rows = [[T::zero(); C]; N];
    for (i, row) in rows.iter_mut().enumerate() {
        for (z, column) in row.iter_mut().zip(b.data.0.iter()) {
            *z = entry(column, i);
        }
    }
    rows
}

/// Whether a solution held by rows is finite, as an error when it is not (see [`finite`]).
#[inline(always)]
pub(crate) fn finite_rows<T: Real, const N: usize, const C: usize>(rows: &[[T; C]; N]) -> Result<(), DynamicsError> {
    if all_finite(rows.as_flattened()) {
        Ok(())
    } else {
        Err(DynamicsError::NonFinite)
    }
}

/// Writes `row` as row `i` of `solution`, entry k in column k (the solves hold their unknowns by rows, the
/// matrices by columns).
#[inline(always)]
pub(crate) fn put_row<T: Real, const N: usize, const C: usize>(solution: &mut SMatrix<T, N, C>, i: usize, row: &[T]) {
    for (column, &x) in solution.data.0.iter_mut().zip(row.iter()) {
        if let Some(slot) = column.get_mut(i) {
            *slot = x;
        }
    }
}

/// `solution` if every entry is finite, else the error (a solve only subtracts and scales by 1 / d_j > 0, so a
/// non-finite entry anywhere shows up in it).
#[inline(always)]
pub(crate) fn finite<T: Real, const N: usize, const C: usize>(
    solution: SMatrix<T, N, C>,
) -> Result<SMatrix<T, N, C>, DynamicsError> {
    if all_finite(solution.as_slice()) {
        Ok(solution)
    } else {
        Err(DynamicsError::NonFinite)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::LdlFactor;
    use crate::{DynamicsError, Real};
    use nalgebra::SMatrix;

    /// The documented operation order, written out as plain sums with (row, column) indexing: the oracle the
    /// vectorised factorisation and solves must reproduce bit for bit (with the solves' steps as multiply-adds
    /// when `fused`, as `solve_rows` takes them).
    fn reference<T: Real, const N: usize, const C: usize>(
        m: &SMatrix<T, N, N>,
        b: &SMatrix<T, N, C>,
        fused: bool,
    ) -> SMatrix<T, N, C> {
        let step = |acc: T, a: T, b: T| if fused { T::fmuladd(-a, b, acc) } else { acc - a * b };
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
                    z = step(z, l[(i, k)], x[(k, c)]);
                }
                x[(i, c)] = z;
            }
            for i in 0..N {
                x[(i, c)] *= inv_d[i];
            }
            for i in (0..N).rev() {
                let mut s = x[(i, c)];
                for j in (i + 1..N).rev() {
                    s = step(s, l[(j, i)], x[(j, c)]);
                }
                x[(i, c)] = s;
            }
        }
        x
    }

    /// A small deterministic generator (SplitMix64), uniform in [−1, 1); `tree_factor.rs`'s tests draw from it too.
    pub(crate) struct Draws(pub(crate) u64);

    impl Draws {
        pub(crate) fn next(&mut self) -> f64 {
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
            assert_eq!(x, reference(&m, &b, false), "N = {N}, C = {C}, seed {seed}");
            // By rows, in place, with multiply-adds, and split into blocks.
            let mut rows: [[T; C]; N] = b.transpose().data.0;
            let (mut first, mut second) = (SMatrix::<T, N, N>::zeros(), SMatrix::<T, N, N>::zeros());
            let mut handed = SMatrix::<T, N, C>::zeros();
            let split = |i: usize, row: &[T; C]| {
                super::put_row(&mut handed, i, row);
                if C == 2 * N {
                    super::split_row(&mut first, &mut second, i, row);
                }
            };
            LdlFactor::new(&m).and_then(|f| f.solve_rows(&mut rows, split)).expect("positive definite");
            let fused = reference(&m, &b, true);
            assert_eq!(SMatrix::<T, C, N>::from_data(nalgebra::ArrayStorage(rows)).transpose(), fused, "by rows");
            assert_eq!(handed, fused, "the rows handed on");
            if C == 2 * N {
                assert_eq!(first, fused.fixed_view::<N, N>(0, 0), "the first block");
                assert_eq!(second, fused.fixed_view::<N, N>(0, N), "the second block");
            }
            for (solution, how) in [(x, "solve"), (fused, "solve_rows")] {
                let residual = (m * solution - b).amax() / b.amax();
                assert!(
                    residual <= T::lit(1.0e3) * T::default_epsilon(),
                    "N = {N}, C = {C}, {how}: residual {residual:?}"
                );
            }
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
                let mut rows: [[f64; 2]; 4] = bb.transpose().data.0;
                assert_eq!(
                    factor.solve_rows(&mut rows, |_, _| ()).err(),
                    Some(DynamicsError::NonFinite),
                    "{bad} at {at:?}"
                );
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
