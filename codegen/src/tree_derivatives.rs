//! The derivatives of a tree's inverse dynamics by Carpentier and Mansard's recursion (RSS 2018), in spatial
//! vectors of frame 0, as nodes of the recursive form's program: M, ∂Q/∂q and ∂Q/∂q̇ for `linearisation_terms`.
//!
//! Motion vectors are (ω, v_O) and force vectors (n_O, f), both about frame 0's origin O, so that their pairing is
//! the plain dot product. Joint i's motion subspace is S_i = (z_i, p_i × z_i) for a revolute joint through p_i and
//! (0, z_i) for a prismatic one. With every quantity in frame 0, a joint j moves everything beyond it rigidly:
//! ∂S_i/∂q_j = S_j × S_i, and what is not rigid collects in two vectors per joint, Ψ̇_j = v_λ(j) × S_j and
//! Ψ̈_j = a_λ(j) × S_j + v_λ(j) × Ψ̇_j (λ the parent, a_0 = −gravity). With f_k = I_k a_k + v_k ×* I_k v_k and the
//! subtree sums I^C_i, B^C_i and F_i of the bodies' inertias, of B_k = ½(v_k ×* I_k − I_k v_k× + (I_k v_k)×̄)
//! and of their forces, for τ_i = S_i · F_i:
//!
//! - j an ancestor of i or i itself: ∂τ_i/∂q_j = S_iᵀ (I^C_i Ψ̈_j + 2 B^C_i Ψ̇_j),
//!   ∂τ_i/∂q̇_j = S_iᵀ (2 B^C_i S_j + 2 I^C_i Ψ̇_j), M_ij = S_iᵀ I^C_i S_j;
//! - j beyond i: ∂τ_i/∂q_j = S_iᵀ (S_j ×* F_j + I^C_j Ψ̈_j + 2 B^C_j Ψ̇_j), ∂τ_i/∂q̇_j = S_iᵀ (2 B^C_j S_j +
//!   2 I^C_j Ψ̇_j), M_ij = S_iᵀ I^C_j S_j;
//! - joints on different branches: zero.
//!
//! (In the first case the derivative of S_i cancels against the rigid part S_j ×* F_i of the forces.) Written out
//! in 3 × 3 blocks, 2 B (a, b) = (K a, 2 a × p) with p = m u + ω × h the body's momentum, so B^C needs only the
//! subtree sums of K's symmetric part, of the angular momenta and of the momenta: the terms of a pair of joints
//! are a few dot products of 6-vectors, computed once per pair instead of a tangent carried through every
//! frame. [`linearise`] builds them; `crate::derivative::extend` keeps whichever of this and the forward mode of
//! the recursive form has fewer operations. Where the recursion is kept, `linearisation_terms` runs it as
//! `linearisation_vectors` (each joint's vectors, straight-line: [`Recursion`]) and the loop over the pairs of
//! joints in `generated::recursion`: the pairs have almost no zeros to fold, and as a loop they are a few hundred
//! bytes of code instead of a third of the straight-line function (`chain_12`: 71 KB of machine code for the
//! vectors against 119 KB for the whole straight-line program, which the processor fetched from its second-level
//! cache on every call).

use crate::derivative::Linearisation;
use crate::expr::{Rational, Sym};
use crate::model::{JointKind, Model};
use crate::program::{Cost, Program};
use crate::recursive::{joint_nodes, JointNodes};
use crate::structured::{cross, dot};

type Vec3 = [usize; 3];
type Vec6 = [usize; 6];
type Mat3 = [[usize; 3]; 3];

fn add3(p: &mut Program, a: &Vec3, b: &Vec3) -> Vec3 {
    std::array::from_fn(|i| p.add(a[i], b[i]))
}

fn add6(p: &mut Program, a: &Vec6, b: &Vec6) -> Vec6 {
    std::array::from_fn(|i| p.add(a[i], b[i]))
}

fn scale3(p: &mut Program, a: &Vec3, x: usize) -> Vec3 {
    std::array::from_fn(|i| p.mul(a[i], x))
}

fn scale6(p: &mut Program, a: &Vec6, x: usize) -> Vec6 {
    std::array::from_fn(|i| p.mul(a[i], x))
}

fn twice6(p: &mut Program, a: &Vec6) -> Vec6 {
    std::array::from_fn(|i| p.scale(Rational::int(2), a[i]))
}

/// The sum of two symmetric matrices: the entries below the diagonal are the same nodes as those above (a sum
/// is interned with its operands in order, so a[c][r] + b[c][r] is the node of a[r][c] + b[r][c]).
fn add_symmetric(p: &mut Program, a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|r| std::array::from_fn(|c| p.add(a[r][c], b[r][c])))
}

fn mat_vec(p: &mut Program, m: &Mat3, v: &Vec3) -> Vec3 {
    std::array::from_fn(|i| dot(p, &m[i], v))
}

fn mat_mul(p: &mut Program, a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| dot(p, &a[i], &[b[0][j], b[1][j], b[2][j]])))
}

fn ang(v: &Vec6) -> Vec3 {
    [v[0], v[1], v[2]]
}

fn lin(v: &Vec6) -> Vec3 {
    [v[3], v[4], v[5]]
}

fn join(a: Vec3, b: Vec3) -> Vec6 {
    [a[0], a[1], a[2], b[0], b[1], b[2]]
}

/// The motion cross product x × y = (ω_x × ω_y, ω_x × v_y + v_x × ω_y).
fn cross_motion(p: &mut Program, x: &Vec6, y: &Vec6) -> Vec6 {
    let w = cross(p, &ang(x), &ang(y));
    let a = cross(p, &ang(x), &lin(y));
    let b = cross(p, &lin(x), &ang(y));
    join(w, add3(p, &a, &b))
}

/// The force cross product x ×* f = (ω_x × n + v_x × f, ω_x × f) of a motion x and a force f = (n, f).
fn cross_force(p: &mut Program, x: &Vec6, f: &Vec6) -> Vec6 {
    let a = cross(p, &ang(x), &ang(f));
    let b = cross(p, &lin(x), &lin(f));
    let c = cross(p, &ang(x), &lin(f));
    join(add3(p, &a, &b), c)
}

/// A spatial inertia about O: mass, first moment h = m c and rotational inertia about O (symmetric).
#[derive(Clone, Copy)]
struct Inertia {
    m: usize,
    h: Vec3,
    i: Mat3,
}

impl Inertia {
    /// I x = (I_O ω + h × v, m v + ω × h) for a motion x = (ω, v).
    fn apply(&self, p: &mut Program, x: &Vec6) -> Vec6 {
        let (w, v) = (ang(x), lin(x));
        let iw = mat_vec(p, &self.i, &w);
        let hv = cross(p, &self.h, &v);
        let mv = scale3(p, &v, self.m);
        let wh = cross(p, &w, &self.h);
        join(add3(p, &iw, &hv), add3(p, &mv, &wh))
    }

    fn plus(&self, p: &mut Program, o: &Inertia) -> Inertia {
        Inertia { m: p.add(self.m, o.m), h: add3(p, &self.h, &o.h), i: add_symmetric(p, &self.i, &o.i) }
    }
}

/// What the pairs of joints read from a subtree: the composite inertia, the forces' sum F and B^C, held as the
/// sums of K's symmetric part (`sym`), of the angular momenta about O (`spin`) and of the momenta (`momentum`), so
/// that 2 B^C (a, b) = ((sym − spin×) a, 2 a × momentum).
#[derive(Clone, Copy)]
struct Subtree {
    inertia: Inertia,
    force: Vec6,
    sym: Mat3,
    spin: Vec3,
    momentum: Vec3,
}

impl Subtree {
    fn plus(&self, p: &mut Program, o: &Subtree) -> Subtree {
        let sym = add_symmetric(p, &self.sym, &o.sym);
        Subtree {
            inertia: self.inertia.plus(p, &o.inertia),
            force: add6(p, &self.force, &o.force),
            sym,
            spin: add3(p, &self.spin, &o.spin),
            momentum: add3(p, &self.momentum, &o.momentum),
        }
    }

    /// 2 B^C x.
    fn twice_b(&self, p: &mut Program, x: &Vec6) -> Vec6 {
        let a = ang(x);
        let sa = mat_vec(p, &self.sym, &a);
        let na = cross(p, &self.spin, &a);
        let k = std::array::from_fn(|i| p.sub(sa[i], na[i]));
        let ap = cross(p, &a, &self.momentum);
        let two: Vec3 = std::array::from_fn(|i| p.scale(Rational::int(2), ap[i]));
        join(k, two)
    }

    /// The angular part of 2 B^Cᵀ s (its linear part is zero): (sym + spin×) ω_s + 2 momentum × v_s.
    fn twice_b_transposed(&self, p: &mut Program, s: &Vec6) -> Vec3 {
        let w = ang(s);
        let sw = mat_vec(p, &self.sym, &w);
        let nw = cross(p, &self.spin, &w);
        let pv = cross(p, &self.momentum, &lin(s));
        std::array::from_fn(|i| {
            let t = p.add(sw[i], nw[i]);
            let two = p.scale(Rational::int(2), pv[i]);
            p.add(t, two)
        })
    }
}

/// The per-joint vectors of the pairs: S, Ψ̇, Ψ̈, and from the joint's subtree α = I^C S, β (the angular part of
/// 2 B^Cᵀ S), γ = S ×* F + I^C Ψ̈ + 2 B^C Ψ̇ and δ = 2 B^C S + 2 I^C Ψ̇.
struct JointVectors {
    body: usize,
    s: Vec6,
    psi_d: Vec6,
    psi_dd: Vec6,
    alpha: Vec6,
    beta: Vec3,
    gamma: Vec6,
    delta: Vec6,
}

/// The recursion as `linearisation_terms` runs it: each body's terms and each joint's motion vectors as nodes
/// of a straight-line program (`linearisation_vectors`), and the subtree sums, the joints' vectors α, β, γ, δ and
/// the pairs of joints as loops of the generated crate (`generated::recursion`, the same formulas as here).
#[derive(Clone, Debug)]
pub struct Recursion {
    /// Per body, its [`BODY`] terms in `generated::recursion`'s order: m, h, I_O (xx, xy, xz, yy, yz, zz), f,
    /// İ_O (same order), the angular and the linear momentum.
    pub bodies: Vec<usize>,
    /// Per body, its parent body.
    pub parent: Vec<Option<usize>>,
    /// Per rate, its joint's [`JOINT`] numbers: S, Ψ̇, Ψ̈.
    pub joints: Vec<usize>,
    /// Per rate, the body of its joint.
    pub body: Vec<usize>,
    /// Per rate, the rate of the nearest moving joint above it.
    pub above: Vec<Option<usize>>,
    /// The loops' operations, counted as `generated::recursion` performs them (dense, nothing folded).
    pub loops: Cost,
}

/// The terms of one body in [`Recursion::bodies`].
pub const BODY: usize = 28;

/// The numbers of one joint in [`Recursion::joints`].
pub const JOINT: usize = 18;

/// The linearisation of a model in tree form by Carpentier and Mansard's recursion, as straight-line nodes and
/// as the vectors of the looped form; `None` for a model without a recursive form.
pub fn linearise(p: &mut Program, model: &Model) -> Option<(Linearisation, Recursion)> {
    // The same conditions as the recursive form itself (joint inputs only, no applied forces).
    if !model.forces.is_empty() || !model.constraints.is_empty() {
        return None;
    }
    let n = model.dof();
    let joints = joint_nodes(p, model)?;
    let zero = p.num(Rational::ZERO);
    let one = p.num(Rational::ONE);
    let z3: Vec3 = [zero; 3];
    let z6: Vec6 = [zero; 6];
    let gravity: Vec3 = std::array::from_fn(|i| p.expr(&model.gravity[i]));
    let base_acc = join(z3, std::array::from_fn(|i| p.neg(gravity[i])));
    let identity: Mat3 = std::array::from_fn(|r| std::array::from_fn(|c| if r == c { one } else { zero }));
    let nb = joints.len();

    let (mut rot, mut origin) = (vec![identity; nb], vec![z3; nb]);
    let (mut vel, mut acc) = (vec![z6; nb], vec![z6; nb]);
    let mut subtree = Vec::with_capacity(nb);
    let mut vectors: Vec<JointVectors> = Vec::new();
    for (k, j) in joints.iter().enumerate() {
        let (rp, pp, vp, ap) = match j.parent {
            Some(pa) => (rot[pa], origin[pa], vel[pa], acc[pa]),
            None => (identity, z3, z6, base_acc),
        };
        rot[k] = mat_mul(p, &rp, &j.turn);
        let shift = mat_vec(p, &rp, &j.offset);
        origin[k] = add3(p, &pp, &shift);
        vel[k] = vp;
        acc[k] = ap;
        if let Some(r) = j.rate {
            let z = mat_vec(p, &rot[k], &j.axis);
            let s = match j.kind {
                JointKind::Prismatic => join(z3, z),
                _ => join(z, cross(p, &origin[k], &z)),
            };
            let psi_d = cross_motion(p, &vp, &s);
            let a1 = cross_motion(p, &ap, &s);
            let a2 = cross_motion(p, &vp, &psi_d);
            let psi_dd = add6(p, &a1, &a2);
            let qd = p.expr(&crate::expr::Expr::sym(Sym::Vel(r)));
            let qdd = p.expr(&crate::expr::Expr::sym(Sym::Acc(r)));
            let sv = scale6(p, &s, qd);
            vel[k] = add6(p, &vp, &sv);
            let sa = scale6(p, &s, qdd);
            let pv = scale6(p, &psi_d, qd);
            let t = add6(p, &ap, &sa);
            acc[k] = add6(p, &t, &pv);
            vectors.push(JointVectors { body: k, s, psi_d, psi_dd, alpha: z6, beta: z3, gamma: z6, delta: z6 });
        }
        subtree.push(body_terms(p, model, &joints, k, &rot[k], &origin[k], &vel[k], &acc[k]));
    }
    let bodies = subtree.clone();
    // The subtree sums, children before parents (a child always follows its parent).
    for k in (0..nb).rev() {
        if let Some(pa) = joints[k].parent {
            let sum = subtree[pa].plus(p, &subtree[k]);
            subtree[pa] = sum;
        }
    }
    let above = moving_ancestors(&joints, &vectors);
    let mut out = Linearisation { mass_matrix: vec![zero; n * n], dq: vec![zero; n * n], dqd: vec![zero; n * n] };
    // Each joint's vectors, then at once its pairs with itself and its ancestors (whose vectors of the forward
    // pass are ready), so that the emitted code uses the subtree's vectors right after computing them.
    for x in 0..vectors.len() {
        let c: Subtree = subtree[vectors[x].body];
        let (s, psi_d, psi_dd) = (vectors[x].s, vectors[x].psi_d, vectors[x].psi_dd);
        let alpha = c.inertia.apply(p, &s);
        let beta = c.twice_b_transposed(p, &s);
        let rigid = cross_force(p, &s, &c.force);
        let ipsi = c.inertia.apply(p, &psi_dd);
        let bpsi = c.twice_b(p, &psi_d);
        let t = add6(p, &rigid, &ipsi);
        let gamma = add6(p, &t, &bpsi);
        let bs = c.twice_b(p, &s);
        let ipd = c.inertia.apply(p, &psi_d);
        let ipd2 = twice6(p, &ipd);
        let delta = add6(p, &bs, &ipd2);
        vectors[x] = JointVectors { alpha, beta, gamma, delta, ..vectors[x] };
        row(p, &joints, &vectors, &above, x, n, &mut out)?;
    }
    let recursion = looped(&joints, &bodies, &vectors, &above, n)?;
    Some((out, recursion))
}

/// The looped form: the bodies' terms before the subtree sums, the joints' motion vectors, the tree's tables and
/// the loops' count.
fn looped(
    joints: &[JointNodes],
    bodies: &[Subtree],
    vectors: &[JointVectors],
    above_vector: &[Option<usize>],
    n: usize,
) -> Option<Recursion> {
    let terms: Vec<usize> = bodies
        .iter()
        .flat_map(|b| {
            let i = b.inertia.i;
            let sym = b.sym;
            let mut t = vec![b.inertia.m];
            t.extend(b.inertia.h);
            t.extend([i[0][0], i[0][1], i[0][2], i[1][1], i[1][2], i[2][2]]);
            t.extend(b.force);
            t.extend([sym[0][0], sym[0][1], sym[0][2], sym[1][1], sym[1][2], sym[2][2]]);
            t.extend(b.spin);
            t.extend(b.momentum);
            t
        })
        .collect();
    let mut by_rate = vec![Vec::new(); n];
    let mut body = vec![0; n];
    let mut above = vec![None; n];
    for (jv, up) in vectors.iter().zip(above_vector) {
        let r = joints[jv.body].rate?;
        body[r] = jv.body;
        above[r] = match up {
            Some(y) => Some(joints[vectors[*y].body].rate?),
            None => None,
        };
        by_rate[r] = jv.s.iter().chain(&jv.psi_d).chain(&jv.psi_dd).copied().collect();
    }
    // The loops' operations as `generated::recursion` performs them: 28 sums per child body; per joint α (24
    // products, 18 sums), β (21, 21), γ (63, 60) and δ (45, 48); per row 6 sums for 2 α, and per joint at or
    // above M (6, 5) and the two derivatives (9, 8 each), and below it two dot products (6, 5 each).
    let mut loops = Cost::default();
    loops.adds += 28 * joints.iter().filter(|j| j.parent.is_some()).count();
    for r in 0..n {
        loops.muls += 153;
        loops.adds += 147 + 6;
        let mut at = Some(r);
        while let Some(j) = at {
            loops.muls += 24;
            loops.adds += 21;
            if j != r {
                loops.muls += 12;
                loops.adds += 10;
            }
            at = above[j];
        }
    }
    Some(Recursion {
        bodies: terms,
        parent: joints.iter().map(|j| j.parent).collect(),
        joints: by_rate.concat(),
        body,
        above,
        loops,
    })
}

/// One body's spatial inertia in frame 0 and its contributions to the subtree sums.
#[allow(clippy::too_many_arguments)]
fn body_terms(
    p: &mut Program,
    model: &Model,
    joints: &[JointNodes],
    k: usize,
    rot: &Mat3,
    origin: &Vec3,
    vel: &Vec6,
    acc: &Vec6,
) -> Subtree {
    let body = &model.bodies[k];
    let m = p.expr(&body.mass);
    let local: Mat3 = std::array::from_fn(|r| std::array::from_fn(|c| p.expr(&body.inertia[r][c])));
    let rc = mat_vec(p, rot, &joints[k].com);
    let c = add3(p, origin, &rc);
    let h = scale3(p, &c, m);
    // I_O = R I_G Rᵀ + m (|c|² 1 − c cᵀ), upper triangle mirrored.
    let ri = mat_mul(p, rot, &local);
    let cc = dot(p, &c, &c);
    let mut i = [[p.num(Rational::ZERO); 3]; 3];
    for r in 0..3 {
        for col in r..3 {
            let turned = dot(p, &ri[r], &rot[col]);
            let outer = p.mul(c[r], c[col]);
            let shift = if r == col { p.sub(cc, outer) } else { p.neg(outer) };
            let ms = p.mul(m, shift);
            i[r][col] = p.add(turned, ms);
            i[col][r] = i[r][col];
        }
    }
    let inertia = Inertia { m, h, i };
    let momenta = inertia.apply(p, vel);
    let ia = inertia.apply(p, acc);
    let gyro = cross_force(p, vel, &momenta);
    let force = add6(p, &ia, &gyro);
    // K's symmetric part: ω× I_O − I_O ω× − (h uᵀ + u hᵀ) + 2 (u · h) 1, with (ω× I_O)ᵀ = −I_O ω×.
    let (w, u) = (ang(vel), lin(vel));
    let wi: Mat3 = std::array::from_fn(|r| {
        let col = [i[0][r], i[1][r], i[2][r]];
        cross(p, &w, &col)
    });
    // `wi[c]` is column c of ω× I_O.
    let uh = dot(p, &u, &h);
    let uh2 = p.scale(Rational::int(2), uh);
    let mut sym = [[p.num(Rational::ZERO); 3]; 3];
    for r in 0..3 {
        for col in r..3 {
            let a = p.add(wi[col][r], wi[r][col]);
            let (x, y) = (p.mul(h[r], u[col]), p.mul(u[r], h[col]));
            let outer = p.add(x, y);
            let mut e = p.sub(a, outer);
            if r == col {
                e = p.add(e, uh2);
            }
            sym[r][col] = e;
            sym[col][r] = e;
        }
    }
    Subtree { inertia, force, sym, spin: ang(&momenta), momentum: lin(&momenta) }
}

/// Joint `xi`'s entries of M, ∂Q/∂q and ∂Q/∂q̇ with itself and each of its ancestors j, in both orders (Q =
/// B τ − τ_ID, so the derivatives are those of τ_ID negated).
fn row(
    p: &mut Program,
    joints: &[JointNodes],
    vectors: &[JointVectors],
    above: &[Option<usize>],
    xi: usize,
    n: usize,
    out: &mut Linearisation,
) -> Option<()> {
    let zero = p.num(Rational::ZERO);
    let vi = &vectors[xi];
    let i = joints[vi.body].rate?;
    let two_alpha = twice6(p, &vi.alpha);
    let beta6 = join(vi.beta, [zero; 3]);
    let mut at = Some(xi);
    while let Some(xj) = at {
        let vj = &vectors[xj];
        let j = joints[vj.body].rate?;
        let a = dot(p, &vi.alpha, &vj.psi_dd);
        let b2 = dot(p, &beta6, &vj.psi_d);
        let d = p.add(a, b2);
        out.dq[i * n + j] = p.neg(d);
        let a = dot(p, &beta6, &vj.s);
        let b2 = dot(p, &two_alpha, &vj.psi_d);
        let d = p.add(a, b2);
        out.dqd[i * n + j] = p.neg(d);
        out.mass_matrix[i * n + j] = dot(p, &vi.alpha, &vj.s);
        if xj != xi {
            // Row j of joint i beyond it.
            let d = dot(p, &vj.s, &vi.gamma);
            out.dq[j * n + i] = p.neg(d);
            let d = dot(p, &vj.s, &vi.delta);
            out.dqd[j * n + i] = p.neg(d);
            out.mass_matrix[j * n + i] = out.mass_matrix[i * n + j];
        }
        at = above[xj];
    }
    Some(())
}

/// Per joint (by its index in `vectors`), the joint nearest above it that moves: the first body with a rate on
/// the way up from its body's parent, or `None` below a root. `row` walks these up, and the looped form's
/// `above` table is this one by rate.
fn moving_ancestors(joints: &[JointNodes], vectors: &[JointVectors]) -> Vec<Option<usize>> {
    let mut at_body = vec![None; joints.len()];
    for (x, jv) in vectors.iter().enumerate() {
        at_body[jv.body] = Some(x);
    }
    vectors
        .iter()
        .map(|jv| {
            let mut up = joints[jv.body].parent;
            while let Some(b) = up {
                if at_body[b].is_some() {
                    return at_body[b];
                }
                up = joints[b].parent;
            }
            None
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::Sym;

    /// A deterministic point: every symbol gets its own value.
    fn value(s: Sym) -> f64 {
        let k = match s {
            Sym::Param(i) => 1000 + i,
            Sym::Coord(i) => 2000 + i,
            Sym::Vel(i) => 3000 + i,
            Sym::Acc(i) => 4000 + i,
            Sym::Input(i) => 5000 + i,
            _ => 6000,
        } as f64;
        let x = (k * 0.618_033_988_749_895).fract();
        match s {
            Sym::Param(_) => 0.5 + x,
            _ => 2.0 * x - 1.0,
        }
    }

    /// The recursion against the forward mode of the recursive form (`crate::derivative::linearise`), entry by
    /// entry, for a spatial chain, an arm with a fixed flange and an arm with a prismatic gripper.
    #[test]
    fn matches_forward_mode() {
        for (file, text) in [
            ("chain_4.toml", include_str!("../../models/chain_4.toml")),
            ("ur5.toml", include_str!("../../models/ur5.toml")),
            ("panda.toml", include_str!("../../models/panda.toml")),
            ("chain_12.toml", include_str!("../../models/chain_12.toml")),
            ("human.toml", include_str!("../../models/human.toml")),
        ] {
            let model = crate::parse_model(file, text).expect("a shipped model");
            let mut s = crate::structured::structured(&model).expect("a structured form");
            let tree = s.tree.clone().expect("a recursive form");
            let forward = crate::derivative::linearise(&mut s.graph, &model, &tree, &[]);
            let (ours, _) = linearise(&mut s.graph, &model).expect("a tree");
            let want = s.graph.with_outputs(forward.outputs()).eval(&value);
            let got = s.graph.with_outputs(ours.outputs()).eval(&value);
            let scale = want.iter().fold(1.0f64, |a, x| a.max(x.abs()));
            for (k, (g, w)) in got.iter().zip(&want).enumerate() {
                assert!((g - w).abs() <= 1e-11 * scale, "{file}: output {k}: {g} against {w}");
            }
        }
    }
}
