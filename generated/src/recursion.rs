//! The pairs of joints of Carpentier and Mansard's recursion for `linearisation_terms`, as a loop over a tree.
//!
//! A model's `linearisation_vectors` (straight-line, generated) gives every joint's vectors in spatial vectors
//! of frame 0; what is left is a few dot products per pair of joints on one branch, the same for every model, so
//! they run here as a loop of a few hundred bytes instead of thousands of straight-line statements that the
//! processor would fetch from the second-level cache on every call. With Q = B τ − τ_ID, for joint i and each
//! joint j at or above it (`codegen/src/tree_derivatives.rs` derives the formulas):
//!
//! - ∂Q_i/∂q_j = −(α_i · Ψ̈_j + β_i · Ψ̇_j), ∂Q_i/∂q̇_j = −(β_i · S_j + 2 α_i · Ψ̇_j), M_ij = α_i · S_j;
//! - ∂Q_j/∂q_i = −S_j · γ_i, ∂Q_j/∂q̇_i = −S_j · δ_i, M_ji = M_ij;
//!
//! and zero for joints on different branches. β pairs with angular parts only (its linear part is zero).

use crate::Number;
use nalgebra::SMatrix;

/// The numbers each joint hands to the loop, in this order: S (6), Ψ̇ (6), Ψ̈ (6), α = I^C S (6), the angular part
/// of β = 2 B^Cᵀ S (3), γ = S ×* F + I^C Ψ̈ + 2 B^C Ψ̇ (6) and δ = 2 B^C S + 2 I^C Ψ̇ (6).
pub const VECTORS: usize = 39;

/// `K` numbers of a joint's vectors from offset `at` (every offset the loop uses is within [`VECTORS`]).
#[inline(always)]
fn part<T: Number, const K: usize>(v: &[T; VECTORS], at: usize) -> [T; K] {
    core::array::from_fn(|k| v.get(at + k).copied().unwrap_or_else(|| T::lit(0.0)))
}

/// `a · b`, by multiply-adds from the first product.
#[inline(always)]
fn dot<T: Number, const K: usize>(a: &[T; K], b: &[T; K]) -> T {
    let mut terms = a.iter().zip(b);
    let Some((x, y)) = terms.next() else { return T::lit(0.0) };
    terms.fold(*x * *y, |acc, (x, y)| T::fmuladd(*x, *y, acc))
}

/// Writes one entry (the loop's indices are always within the matrix).
#[inline(always)]
fn set<T: Number, const N: usize>(matrix: &mut SMatrix<T, N, N>, at: (usize, usize), value: T) {
    if let Some(e) = matrix.get_mut(at) {
        *e = value;
    }
}

/// M, ∂Q/∂q and ∂Q/∂q̇ from the joints' vectors (`vectors[i]` for rate i) and, for each rate, the rate of the
/// nearest moving joint above it (`None` at a root).
pub(crate) fn linearisation<T: Number, const N: usize>(
    vectors: &[[T; VECTORS]; N],
    above: &[Option<usize>; N],
) -> (SMatrix<T, N, N>, SMatrix<T, N, N>, SMatrix<T, N, N>) {
    let zero = T::lit(0.0);
    let mut m = SMatrix::<T, N, N>::from_element(zero);
    let (mut dq, mut dqd) = (m, m);
    for (i, vi) in vectors.iter().enumerate() {
        let alpha: [T; 6] = part(vi, 18);
        let beta: [T; 3] = part(vi, 24);
        let gamma: [T; 6] = part(vi, 27);
        let delta: [T; 6] = part(vi, 33);
        let two_alpha = alpha.map(|a| a + a);
        let mut at = Some(i);
        while let Some(j) = at {
            let Some(vj) = vectors.get(j) else { break };
            let s: [T; 6] = part(vj, 0);
            let psi_d: [T; 6] = part(vj, 6);
            let psi_dd: [T; 6] = part(vj, 12);
            let (s_w, psi_d_w): ([T; 3], [T; 3]) = (part(vj, 0), part(vj, 6));
            let mij = dot(&alpha, &s);
            let by_q = dot(&alpha, &psi_dd) + dot(&beta, &psi_d_w);
            let by_qd = dot(&beta, &s_w) + dot(&two_alpha, &psi_d);
            set(&mut m, (i, j), mij);
            set(&mut dq, (i, j), -by_q);
            set(&mut dqd, (i, j), -by_qd);
            if j != i {
                set(&mut m, (j, i), mij);
                set(&mut dq, (j, i), -dot(&s, &gamma));
                set(&mut dqd, (j, i), -dot(&s, &delta));
            }
            at = above.get(j).copied().flatten();
        }
    }
    (m, dq, dqd)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A three-joint tree (0 the root, 1 and 2 both below it): every entry is the formula's dot products of the
    /// given vectors, and the two branches' entries are zero.
    #[test]
    fn entries_are_the_pairs_dot_products() {
        let mut vectors = [[0.0f64; VECTORS]; 3];
        for (i, v) in vectors.iter_mut().enumerate() {
            for (k, x) in v.iter_mut().enumerate() {
                *x = ((i * VECTORS + k) as f64 * 0.618_033_988_749_895).fract() - 0.5;
            }
        }
        let above = [None, Some(0), Some(0)];
        let (m, dq, dqd) = linearisation(&vectors, &above);
        let d = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let (v0, v1) = (&vectors[0], &vectors[1]);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-15;
        // Joint 1 with its parent 0.
        assert!(close(m[(1, 0)], d(&v1[18..24], &v0[0..6])) && m[(0, 1)] == m[(1, 0)]);
        assert!(close(dq[(1, 0)], -(d(&v1[18..24], &v0[12..18]) + d(&v1[24..27], &v0[6..9]))));
        let two_alpha: [f64; 6] = core::array::from_fn(|k| 2.0 * v1[18 + k]);
        assert!(close(dqd[(1, 0)], -(d(&v1[24..27], &v0[0..3]) + d(&two_alpha, &v0[6..12]))));
        assert!(close(dq[(0, 1)], -d(&v0[0..6], &v1[27..33])));
        assert!(close(dqd[(0, 1)], -d(&v0[0..6], &v1[33..39])));
        // Joint 1 with itself, and the two branches.
        assert!(close(m[(1, 1)], d(&v1[18..24], &v1[0..6])));
        assert!(m[(1, 2)] == 0.0 && dq[(2, 1)] == 0.0 && dqd[(1, 2)] == 0.0);
    }
}
