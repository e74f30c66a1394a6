//! The subtree sums, the joints' vectors and the pairs of joints of Carpentier and Mansard's recursion for
//! `linearisation_terms`, as loops over a tree.
//!
//! A model's `linearisation_vectors` (straight-line, generated) gives every body's terms and every joint's
//! motion vectors in spatial vectors of frame 0 (motions (ω, v_O), forces (n_O, f), about frame 0's origin O).
//! What follows is dense arithmetic, the same for every model, so it runs here as loops of a few hundred bytes
//! instead of thousands of straight-line statements that the processor would fetch from its second-level cache
//! on every call (`codegen/src/tree_derivatives.rs` derives the formulas and builds the same as nodes):
//!
//! 1. the subtree sums of the bodies' terms, children before parents;
//! 2. per joint, from its subtree: α = I^C S, β (the angular part of 2 B^Cᵀ S), γ = S ×* F + I^C Ψ̈ + 2 B^C Ψ̇
//!    and δ = 2 B^C S + 2 I^C Ψ̇, with 2 B^C (a, b) = (İ_O a − L_n × a, 2 a × L_f);
//! 3. per joint i and each joint j at or above it, with Q = B τ − τ_ID: ∂Q_i/∂q_j = −(α_i · Ψ̈_j + β_i · Ψ̇_j),
//!    ∂Q_i/∂q̇_j = −(β_i · S_j + 2 α_i · Ψ̇_j), M_ij = α_i · S_j, and ∂Q_j/∂q_i = −S_j · γ_i,
//!    ∂Q_j/∂q̇_i = −S_j · δ_i, M_ji = M_ij; zero for joints on different branches.
//!
//! Step 1 sums in place, in the caller's array of the bodies' terms, and steps 2 and 3 run joint by joint, so a
//! joint's α, β, γ and δ go from registers straight to its pairs: the copies and tables these replaced cost
//! `forward_dynamics_jacobians` more than the subtree sums themselves.

use crate::Number;
use nalgebra::SMatrix;

/// A body's terms, in this order: its mass, its first moment h = m c about O (3), its rotational inertia about O
/// (xx, xy, xz, yy, yz, zz), its force f = I a + v ×* I v (6), the time derivative of its rotational inertia
/// about O (same order) and its angular and linear momenta (3 and 3). Every one is additive over a subtree.
pub const BODY: usize = 28;

/// A joint's motion vectors, in this order: S, Ψ̇ = v_λ × S and Ψ̈ = a_λ × S + v_λ × Ψ̇ (6 each).
pub const JOINT: usize = 18;

type V3<T> = [T; 3];
type V6<T> = [T; 6];

/// `K` numbers of `v` from offset `at` (every offset used here is within `v`).
#[inline(always)]
fn part<T: Number, const L: usize, const K: usize>(v: &[T; L], at: usize) -> [T; K] {
    core::array::from_fn(|k| v.get(at + k).copied().unwrap_or_else(|| T::lit(0.0)))
}

/// `a · b`, by multiply-adds from the first product.
#[inline(always)]
fn dot<T: Number, const K: usize>(a: &[T; K], b: &[T; K]) -> T {
    let mut terms = a.iter().zip(b);
    let Some((x, y)) = terms.next() else { return T::lit(0.0) };
    terms.fold(*x * *y, |acc, (x, y)| T::fmuladd(*x, *y, acc))
}

#[inline(always)]
fn cross<T: Number>(a: &V3<T>, b: &V3<T>) -> V3<T> {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

#[inline(always)]
fn add<T: Number, const K: usize>(a: &[T; K], b: &[T; K]) -> [T; K] {
    core::array::from_fn(|k| a[k] + b[k])
}

#[inline(always)]
fn join<T: Number>(a: V3<T>, b: V3<T>) -> V6<T> {
    [a[0], a[1], a[2], b[0], b[1], b[2]]
}

#[inline(always)]
fn halves<T: Number>(x: &V6<T>) -> (V3<T>, V3<T>) {
    ([x[0], x[1], x[2]], [x[3], x[4], x[5]])
}

/// A symmetric matrix stored as (xx, xy, xz, yy, yz, zz) times a vector.
#[inline(always)]
fn symmetric<T: Number>(m: &V6<T>, v: &V3<T>) -> V3<T> {
    let rows = [[m[0], m[1], m[2]], [m[1], m[3], m[4]], [m[2], m[4], m[5]]];
    let [r0, r1, r2] = rows;
    [dot(&r0, v), dot(&r1, v), dot(&r2, v)]
}

/// One subtree's sums, read by name.
struct Subtree<T> {
    m: T,
    h: V3<T>,
    i: V6<T>,
    force: V6<T>,
    i_rate: V6<T>,
    spin: V3<T>,
    momentum: V3<T>,
}

impl<T: Number> Subtree<T> {
    #[inline(always)]
    fn of(b: &[T; BODY]) -> Self {
        Subtree {
            m: b[0],
            h: part(b, 1),
            i: part(b, 4),
            force: part(b, 10),
            i_rate: part(b, 16),
            spin: part(b, 22),
            momentum: part(b, 25),
        }
    }

    /// I x = (I_O ω + h × v, m v + ω × h).
    #[inline(always)]
    fn inertia(&self, x: &V6<T>) -> V6<T> {
        let (w, v) = halves(x);
        let n = add(&symmetric(&self.i, &w), &cross(&self.h, &v));
        let f = add(&[v[0] * self.m, v[1] * self.m, v[2] * self.m], &cross(&w, &self.h));
        join(n, f)
    }

    /// 2 B^C x = (İ_O a − spin × a, 2 a × momentum) for x = (a, b).
    #[inline(always)]
    fn twice_b(&self, x: &V6<T>) -> V6<T> {
        let (a, _) = halves(x);
        let ia = symmetric(&self.i_rate, &a);
        let na = cross(&self.spin, &a);
        let ap = cross(&a, &self.momentum);
        join([ia[0] - na[0], ia[1] - na[1], ia[2] - na[2]], [ap[0] + ap[0], ap[1] + ap[1], ap[2] + ap[2]])
    }
}

/// A joint's vectors from its subtree, which its pairs read.
struct Row<T> {
    alpha: V6<T>,
    beta: V3<T>,
    gamma: V6<T>,
    delta: V6<T>,
}

/// M, ∂Q/∂q and ∂Q/∂q̇ from the bodies' terms (`bodies[k]` for body k, whose parent body is `parent[k]`, a body
/// always after its parent), the joints' vectors (`joints[i]` for rate i, the joint of body `body[i]`) and, for
/// each rate, the rate of the nearest moving joint above it (`None` at a root). The subtree sums are taken in
/// place: `bodies[k]` is left holding the sum over body k's subtree (a copy of the terms would cost more than the
/// sums).
pub(crate) fn linearisation<T: Number, const N: usize, const NB: usize>(
    bodies: &mut [[T; BODY]; NB],
    parent: &[Option<usize>; NB],
    joints: &[[T; JOINT]; N],
    body: &[usize; N],
    above: &[Option<usize>; N],
) -> (SMatrix<T, N, N>, SMatrix<T, N, N>, SMatrix<T, N, N>) {
    sum_subtrees(bodies, parent);
    let mut m = SMatrix::<T, N, N>::from_element(T::lit(0.0));
    let (mut dq, mut dqd) = (m, m);
    rows_and_pairs(bodies, joints, body, above, true, |at, mij, by_q, by_qd| {
        set(&mut m, at, mij);
        set(&mut dq, at, by_q);
        set(&mut dqd, at, by_qd);
    });
    (m, dq, dqd)
}

/// ∂Q/∂q and ∂Q/∂q̇ side by side, by rows, into `out` (row i gets ∂Q_i/∂q in its first N entries and ∂Q_i/∂q̇ in
/// the next N; `W` is 2 N), from the same arguments as [`linearisation`], without M: the right-hand sides of
/// `forward_dynamics_jacobians`, in the layout its solve works in (`LdlFactor::solve_rows`). Entries of joints on
/// different branches are left as they are (zero in a fresh `out`); `bodies` is left holding the subtree sums.
pub(crate) fn jacobian_rows<T: Number, const N: usize, const NB: usize, const W: usize>(
    bodies: &mut [[T; BODY]; NB],
    parent: &[Option<usize>; NB],
    joints: &[[T; JOINT]; N],
    body: &[usize; N],
    above: &[Option<usize>; N],
    out: &mut [[T; W]; N],
) {
    sum_subtrees(bodies, parent);
    rows_and_pairs(bodies, joints, body, above, false, |(i, j), _, by_q, by_qd| {
        if let Some(row) = out.get_mut(i) {
            if let Some(e) = row.get_mut(j) {
                *e = by_q;
            }
            if let Some(e) = row.get_mut(N + j) {
                *e = by_qd;
            }
        }
    });
}

/// Step 1: each body's terms summed over its subtree in place, children before parents.
#[inline(always)]
fn sum_subtrees<T: Number, const NB: usize>(bodies: &mut [[T; BODY]; NB], parent: &[Option<usize>; NB]) {
    for k in (0..NB).rev() {
        let (Some(pa), Some(child)) = (parent.get(k).copied().flatten(), bodies.get(k).copied()) else { continue };
        if let Some(sum) = bodies.get_mut(pa) {
            *sum = add(sum, &child);
        }
    }
}

/// Steps 2 and 3, joint by joint: joint i's α, β, γ and δ from its subtree, then at once its pairs, which read
/// them from registers instead of from a table of every joint's.
#[inline(always)]
fn rows_and_pairs<T: Number, const N: usize, const NB: usize>(
    subtree: &[[T; BODY]; NB],
    joints: &[[T; JOINT]; N],
    body: &[usize; N],
    above: &[Option<usize>; N],
    with_m: bool,
    mut put: impl FnMut((usize, usize), T, T, T),
) {
    for i in 0..N {
        let (Some(ji), Some(c)) = (joints.get(i), body.get(i).and_then(|&b| subtree.get(b))) else { continue };
        let row = joint_row(&Subtree::of(c), ji);
        pairs(i, &row, joints, above, with_m, &mut put);
    }
}

/// Step 2: a joint's α, β, γ and δ from its subtree `c`.
#[inline(always)]
fn joint_row<T: Number>(c: &Subtree<T>, ji: &[T; JOINT]) -> Row<T> {
    let (s, psi_d, psi_dd): (V6<T>, V6<T>, V6<T>) = (part(ji, 0), part(ji, 6), part(ji, 12));
    let (sw, sv) = halves(&s);
    let alpha = c.inertia(&s);
    let beta = {
        let t = add(&symmetric(&c.i_rate, &sw), &cross(&c.spin, &sw));
        let u = cross(&c.momentum, &sv);
        add(&t, &add(&u, &u))
    };
    let (fn_, ff) = halves(&c.force);
    let rigid = join(add(&cross(&sw, &fn_), &cross(&sv, &ff)), cross(&sw, &ff));
    let gamma = add(&add(&rigid, &c.inertia(&psi_dd)), &c.twice_b(&psi_d));
    let ipd = c.inertia(&psi_d);
    let delta = add(&c.twice_b(&s), &add(&ipd, &ipd));
    Row { alpha, beta, gamma, delta }
}

/// Step 3: joint i's pair with itself and with each joint above it, `put((r, c), M_rc, ∂Q_r/∂q_c, ∂Q_r/∂q̇_c)`
/// for both entries of the pair (M_rc is zero unless `with_m`); the entries of joints on different branches are
/// left alone.
#[inline(always)]
fn pairs<T: Number, const N: usize>(
    i: usize,
    row: &Row<T>,
    joints: &[[T; JOINT]; N],
    above: &[Option<usize>; N],
    with_m: bool,
    put: &mut impl FnMut((usize, usize), T, T, T),
) {
    let zero = T::lit(0.0);
    let Row { alpha, beta, gamma, delta } = row;
    let two_alpha = alpha.map(|a| a + a);
    let mut at = Some(i);
    while let Some(j) = at {
        let Some(vj) = joints.get(j) else { break };
        let s: V6<T> = part(vj, 0);
        let psi_d: V6<T> = part(vj, 6);
        let psi_dd: V6<T> = part(vj, 12);
        let (s_w, psi_d_w) = (halves(&s).0, halves(&psi_d).0);
        let mij = if with_m { dot(alpha, &s) } else { zero };
        let by_q = dot(alpha, &psi_dd) + dot(beta, &psi_d_w);
        let by_qd = dot(beta, &s_w) + dot(&two_alpha, &psi_d);
        put((i, j), mij, -by_q, -by_qd);
        if j != i {
            put((j, i), mij, -dot(&s, gamma), -dot(&s, delta));
        }
        at = above.get(j).copied().flatten();
    }
}

/// Writes one entry (the loop's indices are always within the matrix).
#[inline(always)]
fn set<T: Number, const N: usize>(matrix: &mut SMatrix<T, N, N>, at: (usize, usize), value: T) {
    if let Some(e) = matrix.get_mut(at) {
        *e = value;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::sync::atomic::{AtomicUsize, Ordering};
    use nalgebra::SVector;

    /// Additions (and subtractions), multiplications, divisions, sines-and-cosines and negations performed by
    /// [`Counted`] values.
    static COUNTS: [AtomicUsize; 5] = [const { AtomicUsize::new(0) }; 5];

    fn tally(kind: usize, n: usize) {
        if let Some(c) = COUNTS.get(kind) {
            c.fetch_add(n, Ordering::Relaxed);
        }
    }

    fn take_counts() -> [usize; 5] {
        COUNTS.each_ref().map(|c| c.swap(0, Ordering::Relaxed))
    }

    /// An `f64` that counts the operations done on it (only the test below uses it, so the counts are its own).
    #[derive(Clone, Copy, Debug, PartialEq)]
    struct Counted(f64);

    impl core::ops::Add for Counted {
        type Output = Counted;
        fn add(self, o: Counted) -> Counted {
            tally(0, 1);
            Counted(self.0 + o.0)
        }
    }

    impl core::ops::Sub for Counted {
        type Output = Counted;
        fn sub(self, o: Counted) -> Counted {
            tally(0, 1);
            Counted(self.0 - o.0)
        }
    }

    impl core::ops::Mul for Counted {
        type Output = Counted;
        fn mul(self, o: Counted) -> Counted {
            tally(1, 1);
            Counted(self.0 * o.0)
        }
    }

    impl core::ops::Div for Counted {
        type Output = Counted;
        fn div(self, o: Counted) -> Counted {
            tally(2, 1);
            Counted(self.0 / o.0)
        }
    }

    impl core::ops::Neg for Counted {
        type Output = Counted;
        fn neg(self) -> Counted {
            tally(4, 1);
            Counted(-self.0)
        }
    }

    impl Number for Counted {
        fn lit(x: f64) -> Counted {
            Counted(x)
        }

        fn sincos(self) -> (Counted, Counted) {
            tally(3, 1);
            let (s, c) = self.0.sincos();
            (Counted(s), Counted(c))
        }

        fn sincos_array<const M: usize>(x: [Counted; M]) -> ([Counted; M], [Counted; M]) {
            tally(3, M);
            let (s, c) = f64::sincos_array(x.map(|v| v.0));
            (s.map(Counted), c.map(Counted))
        }

        fn fmuladd(a: Counted, b: Counted, c: Counted) -> Counted {
            tally(0, 1);
            tally(1, 1);
            Counted(f64::fmuladd(a.0, b.0, c.0))
        }
    }

    /// The operations `linearisation_vectors` and the loops here perform, counted as they run, are those the
    /// generator reports in `OPERATION_COUNTS` (and the equations files), where `codegen::tree_derivatives`
    /// writes down the loops' counts by hand. The generator counts a negation only where it stands alone (the
    /// negation of a sum of negated terms), not where it is folded into a subtraction or a multiply-add, so the
    /// straight-line count lies between the operations performed without and with the negations; the loops'
    /// count, which leaves out the negations of the derivatives' entries, is exact. For the two models with the
    /// looped recursion, a chain and a branched tree.
    #[test]
    fn the_reported_operation_counts_are_those_performed() {
        macro_rules! check {
            ($m:ident) => {{
                use crate::models::$m as m;
                let name = stringify!($m);
                let reported =
                    |f: &str| m::OPERATION_COUNTS.iter().find(|(g, _, _)| *g == f).map(|&(_, ops, _)| ops).unwrap_or(0);
                let p = m::PARAMETER_SETS[0].1.map(Counted);
                let q = SVector::<f64, { m::NQ }>::from_fn(|i, _| 0.3 + 0.1 * i as f64).map(Counted);
                let qd = SVector::<f64, { m::DOF }>::from_fn(|i, _| 0.2 - 0.05 * i as f64).map(Counted);
                let qdd = qd.map(|x| Counted(2.0 * x.0));
                let tau = SVector::<f64, { m::NU }>::from_fn(|i, _| 1.0 + i as f64).map(Counted);
                take_counts();
                let (mut bodies, mut joints) =
                    ([[Counted(0.0); BODY]; m::RECURSION_PARENT.len()], [[Counted(0.0); JOINT]; m::DOF]);
                m::linearisation_vectors(&p, &q, &qd, &qdd, &mut bodies, &mut joints);
                let [adds, muls, divs, trig, negs] = take_counts();
                let vectors = adds + muls + divs + trig;
                let _ = m::linearisation_terms(&p, &q, &qd, &qdd, &tau);
                let terms: usize = take_counts().iter().take(4).sum();
                let (reported_vectors, reported_terms) =
                    (reported("linearisation_vectors"), reported("linearisation_terms"));
                assert!(
                    (vectors..=vectors + negs).contains(&reported_vectors),
                    "{name}: linearisation_vectors reports {reported_vectors}, performs {vectors} and {negs} negations"
                );
                assert_eq!(terms - vectors, reported_terms - reported_vectors, "{name}: the loops");
            }};
        }
        check!(chain_12);
        check!(human);
    }

    /// `jacobian_rows` holds, side by side by rows, exactly the ∂Q/∂q and ∂Q/∂q̇ of `linearisation`, for the
    /// chain and the branched tree of the looped models, with the tables their `linearisation_terms` passes.
    #[test]
    fn jacobian_rows_are_the_linearisation_by_rows() {
        macro_rules! check {
            ($m:ident) => {{
                use crate::models::$m as m;
                let p = m::PARAMETER_SETS[0].1;
                let q = SVector::<f64, { m::NQ }>::from_fn(|i, _| 0.3 + 0.1 * i as f64);
                let qd = SVector::<f64, { m::DOF }>::from_fn(|i, _| 0.2 - 0.05 * i as f64);
                let qdd = qd.map(|x| 2.0 - x);
                let (mut bodies, mut joints) = ([[0.0; BODY]; m::RECURSION_PARENT.len()], [[0.0; JOINT]; m::DOF]);
                m::linearisation_vectors(&p, &q, &qd, &qdd, &mut bodies, &mut joints);
                let tables = (&m::RECURSION_PARENT, &m::RECURSION_BODY, &m::RECURSION_ABOVE);
                let (_, dq, dqd) = linearisation(&mut bodies.clone(), tables.0, &joints, tables.1, tables.2);
                let mut rows = [[0.0; 2 * m::DOF]; m::DOF];
                jacobian_rows(&mut bodies.clone(), tables.0, &joints, tables.1, tables.2, &mut rows);
                for i in 0..m::DOF {
                    for j in 0..m::DOF {
                        assert_eq!(rows[i][j], dq[(i, j)], "{}: dq ({i}, {j})", stringify!($m));
                        assert_eq!(rows[i][m::DOF + j], dqd[(i, j)], "{}: dqd ({i}, {j})", stringify!($m));
                    }
                }
            }};
        }
        check!(chain_12);
        check!(human);
    }

    /// A body on a slider of unit mass at rest at O, seen by one prismatic joint along x: M is its mass, and with
    /// gravity's acceleration in Ψ̈ only (no velocity) ∂Q/∂q̇ is zero. A second joint on another branch leaves
    /// the cross entries zero; a fixed body below the first adds its mass through the subtree sum.
    #[test]
    fn a_slider_and_a_fixed_child() {
        let mut bodies = [[0.0f64; BODY]; 3];
        bodies[0][0] = 1.0; // the slider
        bodies[1][0] = 2.0; // the second joint's body
        bodies[2][0] = 0.5; // fixed below the slider
        let parent = [None, None, Some(0)];
        let mut joints = [[0.0f64; JOINT]; 2];
        joints[0][3] = 1.0; // S = (0, e_x)
        joints[1][5] = 1.0; // S = (0, e_z)
        let (m, dq, dqd) = linearisation(&mut bodies, &parent, &joints, &[0, 1], &[None, None]);
        assert_eq!(m[(0, 0)], 1.5, "the slider carries its fixed child");
        assert_eq!(m[(1, 1)], 2.0);
        assert_eq!((m[(0, 1)], dq[(0, 1)], dqd[(1, 0)]), (0.0, 0.0, 0.0));
        assert_eq!(dqd[(0, 0)], 0.0);
        assert_eq!(dq[(0, 0)], 0.0);
    }
}
