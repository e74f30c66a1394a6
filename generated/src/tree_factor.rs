//! The tree-sparse factorisation M = Lᵀ D L of a tree's mass matrix (Featherstone, Rigid Body Dynamics
//! Algorithms, Sec. 6.5), behind `forward_dynamics_jacobians` of branched trees (the generator's
//! `factor_along_the_tree` says which; chains keep `ldl.rs`).
//!
//! In a tree, M_ij is zero unless one of joints i and j is an ancestor of the other. When every joint's parent
//! (the nearest moving joint above it) comes before it, L has the same pattern: row i holds only the entries of
//! i's ancestors, and factoring and solving visit nothing else. The human model's 37 rates have 204 such pairs
//! of the 666 a dense factorisation visits. The solves work on all columns at once, each row held in a local
//! while its sums run (kept in registers), as `ldl.rs` does.

use crate::ldl::{all_finite, by_rows, finite, finite_rows, put_row};
use crate::{DynamicsError, Real};
use nalgebra::SMatrix;

/// M = Lᵀ D L for a tree, computed once and used for many right-hand sides.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TreeFactor<T: Real, const N: usize> {
    /// `rows[i][j]` is L_ij for each ancestor j of i (other entries are never read; L's diagonal is one).
    rows: [[T; N]; N],
    /// 1 / d_i.
    inv_d: [T; N],
    /// The parent of each joint, always before it (see [`TreeFactor::new`]).
    parent: [Option<usize>; N],
}

/// Joint `i`'s parent if it comes before `i`; the generator emits only such tables, and a parent at or after
/// its child is read as none, so no walk up the tree can loop.
#[inline(always)]
fn up<const N: usize>(parent: &[Option<usize>; N], i: usize) -> Option<usize> {
    parent.get(i).copied().flatten().filter(|&j| j < i)
}

/// The joints from `first` up to its root, nearest first (empty when `first` is `None`).
#[inline(always)]
fn line_up<const N: usize>(parent: &[Option<usize>; N], first: Option<usize>) -> impl Iterator<Item = usize> + '_ {
    core::iter::successors(first, |&j| up(parent, j))
}

impl<T: Real, const N: usize> TreeFactor<T, N> {
    /// Factors `m` for the tree `parent` (each joint's parent, before it, or `None` at a root). Reads M_ij only
    /// for i at or below j on one branch, from the upper triangle (i ≤ j); an error when an entry of M is not
    /// finite or a pivot is not positive (or NaN).
    #[inline(never)]
    pub(crate) fn new(m: &SMatrix<T, N, N>, parent: &[Option<usize>; N]) -> Result<Self, DynamicsError> {
        if !all_finite(m.as_slice()) {
            return Err(DynamicsError::NonFinite);
        }
        // Row k of `rows` starts as column k of M, whose entries j ≤ k are M_jk = M_kj: row k of M to the left
        // of the diagonal and M_kk on it. Only those are read, and only at joint k's ancestors j.
        let mut rows: [[T; N]; N] = m.data.0;
        let mut inv_d = [T::zero(); N];
        // Leaves first: joint k's pivot is final once every joint below it has been eliminated; eliminating k
        // updates its ancestors i and their ancestors j (H_ij −= L_ki H_kj, with L_ki = H_ki / d_k).
        for k in (0..N).rev() {
            let Some((above, from_k)) = rows.split_at_mut_checked(k) else { break };
            let Some(row_k) = from_k.first_mut() else { break };
            let d = row_k.get(k).copied().unwrap_or_else(T::zero);
            if d.partial_cmp(&T::zero()) != Some(core::cmp::Ordering::Greater) {
                return Err(DynamicsError::NotPositiveDefinite);
            }
            let inv = T::one() / d;
            if let Some(slot) = inv_d.get_mut(k) {
                *slot = inv;
            }
            for i in line_up(parent, up(parent, k)) {
                let h_ki = row_k.get(i).copied().unwrap_or_else(T::zero);
                let l_ki = h_ki * inv;
                for j in line_up(parent, Some(i)) {
                    let h_kj = row_k.get(j).copied().unwrap_or_else(T::zero);
                    if let Some(h_ij) = above.get_mut(i).and_then(|row| row.get_mut(j)) {
                        *h_ij -= l_ki * h_kj;
                    }
                }
                if let Some(slot) = row_k.get_mut(i) {
                    *slot = l_ki;
                }
            }
        }
        Ok(TreeFactor { rows, inv_d, parent: *parent })
    }

    /// Solves M x = b for every column of `b`: Lᵀ w = b from the leaves up, z = D⁻¹ w, then L x = z from the
    /// roots down, all columns at once. An error when the solution is not finite.
    #[inline(never)]
    pub(crate) fn solve<const C: usize>(&self, b: SMatrix<T, N, C>) -> Result<SMatrix<T, N, C>, DynamicsError> {
        // Row i of `x` is entry i of every column.
        let mut x = by_rows(&b);
        let mut solution = b;
        self.sweeps(&mut x, |i, z| put_row(&mut solution, i, z));
        finite(solution)
    }

    /// Solves M x = b in place for right-hand sides held by rows (`rows[i]` is entry i of every column), leaving
    /// the solution by rows and handing each row to `done(i, x_i)` as it becomes final: [`TreeFactor::solve`]
    /// without its two transposes (as `LdlFactor::solve_rows`). An error when the solution is not finite.
    #[inline(never)]
    pub(crate) fn solve_rows<const C: usize>(
        &self,
        rows: &mut [[T; C]; N],
        done: impl FnMut(usize, &[T; C]),
    ) -> Result<(), DynamicsError> {
        self.sweeps(rows, done);
        finite_rows(rows)
    }

    /// The sweeps on right-hand sides held by rows, in place, with `done(i, x_i)` as each row of the solution
    /// becomes final (roots first).
    #[inline(always)]
    fn sweeps<const C: usize>(&self, x: &mut [[T; C]; N], mut done: impl FnMut(usize, &[T; C])) {
        // Lᵀ w = b: once w_i is final, every ancestor j of i loses L_ij w_i.
        for i in (0..N).rev() {
            let Some((above, from_i)) = x.split_at_mut_checked(i) else { break };
            let (Some(&w_i), Some(l_i)) = (from_i.first(), self.rows.get(i)) else { break };
            for j in line_up(&self.parent, up(&self.parent, i)) {
                let l_ij = l_i.get(j).copied().unwrap_or_else(T::zero);
                if let Some(w_j) = above.get_mut(j) {
                    w_j.iter_mut().zip(&w_i).for_each(|(w, &v)| *w -= l_ij * v);
                }
            }
        }
        for (row, &inv) in x.iter_mut().zip(&self.inv_d) {
            row.iter_mut().for_each(|v| *v *= inv);
        }
        // L x = z: x_i = z_i − Σ L_ij x_j over i's ancestors j, which are final before i.
        for i in 0..N {
            let Some((above, from_i)) = x.split_at_mut_checked(i) else { break };
            let (Some(x_i), Some(l_i)) = (from_i.first_mut(), self.rows.get(i)) else { break };
            let mut z = *x_i;
            for j in line_up(&self.parent, up(&self.parent, i)) {
                let l_ij = l_i.get(j).copied().unwrap_or_else(T::zero);
                if let Some(x_j) = above.get(j) {
                    z.iter_mut().zip(x_j).for_each(|(v, &y)| *v -= l_ij * y);
                }
            }
            *x_i = z;
            done(i, &z);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::TreeFactor;
    use crate::ldl::tests::Draws;
    use crate::DynamicsError;
    use nalgebra::SMatrix;

    /// Whether each joint is `i` or one of its ancestors.
    fn line<const N: usize>(parent: &[Option<usize>; N], i: usize) -> [bool; N] {
        let mut on = [false; N];
        let mut at = Some(i);
        while let Some(j) = at {
            on[j] = true;
            at = parent[j];
        }
        on
    }

    /// A tree's mass matrix: Σ over joints k of Jₖᵀ Jₖ with Jₖ nonzero on k's ancestors only (so M_ij is zero
    /// off the branches), plus a diagonal, which is symmetric positive definite with exactly the tree's pattern.
    fn tree_matrix<const N: usize>(parent: &[Option<usize>; N], draws: &mut Draws) -> SMatrix<f64, N, N> {
        let mut m = SMatrix::<f64, N, N>::identity();
        for k in 0..N {
            for _ in 0..3 {
                let mut row = [0.0; N];
                for (x, on) in row.iter_mut().zip(line(parent, k)) {
                    if on {
                        *x = draws.next();
                    }
                }
                for i in 0..N {
                    for j in 0..N {
                        m[(i, j)] += row[i] * row[j];
                    }
                }
            }
        }
        m
    }

    fn check<const N: usize, const C: usize>(parent: [Option<usize>; N], seed: u64) {
        let mut draws = Draws(seed);
        let m = tree_matrix(&parent, &mut draws);
        let b = SMatrix::<f64, N, C>::from_fn(|_, _| 10.0 * draws.next());
        let x = TreeFactor::new(&m, &parent).and_then(|f| f.solve(b)).expect("positive definite");
        let dense = m.cholesky().expect("positive definite").solve(&b);
        let scale = dense.amax().max(1.0);
        assert!((x - dense).amax() <= 1e-12 * scale, "N = {N}: {:e}", (x - dense).amax() / scale);
        assert!((m * x - b).amax() <= 1e-12 * b.amax(), "N = {N}: residual");
        // By rows, in place: the same numbers bit for bit.
        let factor = TreeFactor::new(&m, &parent).expect("positive definite");
        let mut rows: [[f64; C]; N] = b.transpose().data.0;
        factor.solve_rows(&mut rows, |_, _| ()).expect("finite");
        assert_eq!(SMatrix::<f64, C, N>::from_data(nalgebra::ArrayStorage(rows)).transpose(), x, "N = {N}: by rows");
    }

    /// Against a dense Cholesky solve: a chain, a branched tree like the human's (two legs and a trunk with
    /// arms), a forest of two roots, and a single joint.
    #[test]
    fn solves_agree_with_a_dense_factorisation() {
        for seed in 0..10 {
            check::<12, 12>(core::array::from_fn(|i| i.checked_sub(1)), seed);
            check::<12, 1>(core::array::from_fn(|i| i.checked_sub(1)), seed);
            // 0–1–2–3 | 4–5–6 on 0 | 7–8 on 2 | 9–10–11 on 2.
            let branched = [
                None,
                Some(0),
                Some(1),
                Some(2),
                Some(0),
                Some(4),
                Some(5),
                Some(2),
                Some(7),
                Some(2),
                Some(9),
                Some(10),
            ];
            check::<12, 24>(branched, seed);
            check::<5, 3>([None, Some(0), None, Some(2), Some(3)], seed);
            check::<1, 1>([None], seed);
        }
    }

    /// Entries off the branches are never read, and a parent at or after its child is read as none.
    #[test]
    fn reads_only_the_tree() {
        let parent = [None, Some(0), Some(0), Some(1)];
        let m = tree_matrix(&parent, &mut Draws(4));
        let b = SMatrix::<f64, 4, 2>::from_fn(|i, c| (i + c) as f64);
        let mut scribbled = m;
        scribbled[(1, 2)] = 1.0e300;
        scribbled[(3, 2)] = -7.0;
        scribbled[(2, 0)] = 3.0e200;
        let solve =
            |m: &SMatrix<f64, 4, 4>, parent: &[Option<usize>; 4]| TreeFactor::new(m, parent).and_then(|f| f.solve(b));
        assert_eq!(solve(&scribbled, &parent), solve(&m, &parent));
        let forward = [None, Some(0), Some(0), Some(1)];
        let looping = [Some(3), Some(0), Some(0), Some(1)];
        assert_eq!(solve(&m, &looping), solve(&m, &forward));
    }

    /// Non-finite entries and pivots that are not positive are errors, as for `LdlFactor`.
    #[test]
    fn bad_input_is_an_error() {
        let parent = [None, Some(0), Some(1)];
        let m = tree_matrix(&parent, &mut Draws(9));
        let factor = TreeFactor::new(&m, &parent).expect("positive definite");
        let mut bad = m;
        bad[(0, 1)] = f64::NAN;
        assert_eq!(TreeFactor::new(&bad, &parent).err(), Some(DynamicsError::NonFinite));
        let mut b = SMatrix::<f64, 3, 1>::zeros();
        b[(2, 0)] = f64::INFINITY;
        assert_eq!(factor.solve(b).err(), Some(DynamicsError::NonFinite));
        let mut indefinite = m;
        indefinite[(2, 2)] = -1.0;
        assert_eq!(TreeFactor::new(&indefinite, &parent).err(), Some(DynamicsError::NotPositiveDefinite));
        assert_eq!(
            TreeFactor::new(&SMatrix::<f64, 3, 3>::zeros(), &parent).err(),
            Some(DynamicsError::NotPositiveDefinite)
        );
    }
}
