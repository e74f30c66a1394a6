//! The recursive form of the MMM equations, for a model declared entirely in tree form: the same sums as the
//! structured form, regrouped joint by joint over the tree.
//!
//! C_k's column for joint i is joint i's unit twist (a rotation about its axis for a revolute joint, a
//! translation along it for a prismatic one) carried rigidly to body k, so the MMM sum Σ_k C_kᵀ f_k regroups joint
//! by joint: the efforts of all bodies beyond joint i, carried back to its origin body by body and projected on its
//! twist (the moment on the axis of a revolute joint, the force on the axis of a prismatic one).
//! M = Σ_k C_kᵀ diag(m_k, I_k) C_k regroups the same way into composite bodies. Velocities and accelerations are
//! carried forward from parent to child in joint frames (which are the bodies' frames). A fixed joint is a child
//! without a coordinate: it moves rigidly with its parent and adds its efforts and its composite inertia to it.
//! The gravity terms g = ∂V/∂q come from the same composite bodies (each joint's composite mass and first moment
//! against the gravity vector in its frame), not from a third pass, so where M is computed they cost a few
//! operations per joint. Everything is plain arithmetic on the nodes of the structured form's [`Program`].

use crate::expr::{Expr, Rational, Sym};
use crate::model::{AxisFrame, Joint, JointKind, Model};
use crate::program::Program;
use crate::structured::{cross, dot, sum, Terms};

type Vec3 = [usize; 3];
type Mat3 = [[usize; 3]; 3];

fn v_add(p: &mut Program, a: &Vec3, b: &Vec3) -> Vec3 {
    std::array::from_fn(|i| p.add(a[i], b[i]))
}

/// `E v`, or `Eᵀ v` when `transpose`.
fn m_vec(p: &mut Program, e: &Mat3, v: &Vec3, transpose: bool) -> Vec3 {
    std::array::from_fn(|i| {
        let row: Vec<usize> = (0..3).map(|k| if transpose { e[k][i] } else { e[i][k] }).collect();
        dot(p, &row, v)
    })
}

fn scaled(p: &mut Program, a: &Vec3, x: usize) -> Vec3 {
    std::array::from_fn(|i| p.mul(a[i], x))
}

/// A force `f` and a moment `n` about a joint, in the joint's body frame, carried to the parent's frame and
/// joint: E f, and E n + t × E f with t the joint's position from the parent's joint.
fn carry_to_parent(p: &mut Program, e: &Mat3, t: &Vec3, f: &Vec3, n: &Vec3) -> (Vec3, Vec3) {
    let ef = m_vec(p, e, f, false);
    let en = m_vec(p, e, n, false);
    let arm = cross(p, t, &ef);
    (ef, v_add(p, &en, &arm))
}

/// The generalised force of a joint from the force and moment about its origin: the moment on a revolute
/// joint's axis or the force on a prismatic joint's axis.
fn project(p: &mut Program, kind: JointKind, axis: &Vec3, f: &Vec3, n: &Vec3) -> usize {
    match kind {
        JointKind::Prismatic => dot(p, f, axis),
        _ => dot(p, n, axis),
    }
}

/// A composite rigid body about a point, in one frame: mass, first moment m c and inertia about the point.
#[derive(Clone, Copy)]
struct Composite {
    m: usize,
    h: Vec3,
    i: Mat3,
}

/// The nodes of one joint.
pub(crate) struct JointNodes {
    pub(crate) kind: JointKind,
    pub(crate) parent: Option<usize>,
    /// The rate index of the joint's coordinate; `None` for a fixed joint.
    pub(crate) rate: Option<usize>,
    pub(crate) axis: Vec3,
    /// The rotation from the joint frame to the parent's.
    pub(crate) turn: Mat3,
    /// The joint origin from the parent's joint origin, in the parent's frame (travel included).
    pub(crate) offset: Vec3,
    pub(crate) com: Vec3,
}

/// The joints' nodes, or `None` when some body is not in tree form or the rates do not drive one joint each.
pub(crate) fn joint_nodes(p: &mut Program, model: &Model) -> Option<Vec<JointNodes>> {
    let n = model.dof();
    let joints: Vec<&Joint> = model.bodies.iter().map(|b| b.joint.as_ref()).collect::<Option<_>>()?;
    let independent = model.independent();
    let rate: Vec<Option<usize>> = joints
        .iter()
        .map(|j| match j.coordinate {
            Some(c) => independent.iter().position(|&i| i == c).map(Some),
            None => Some(None),
        })
        .collect::<Option<_>>()?;
    let mut driven: Vec<usize> = rate.iter().flatten().copied().collect();
    driven.sort_unstable();
    driven.dedup();
    if driven.len() != n || rate.iter().flatten().count() != n {
        return None;
    }
    let node3 = |p: &mut Program, v: &[Expr; 3]| -> Vec3 { std::array::from_fn(|i| p.expr(&v[i])) };
    let turn: Vec<Mat3> = joints
        .iter()
        .map(|j| {
            let r = j.turn();
            std::array::from_fn(|a| std::array::from_fn(|b| p.expr(&r[a][b])))
        })
        .collect();
    let com: Vec<Vec3> = joints.iter().map(|j| node3(p, &j.centre_of_mass)).collect();
    let mut out = Vec::new();
    for (k, j) in joints.iter().enumerate() {
        // The joint's position in the parent's frame, from the parent's joint (frame 0's origin for the ground).
        let mut offset = match (&j.joint_position, j.parent) {
            (Some(jp), Some(pa)) => {
                let pos = node3(p, jp);
                let c = com[pa];
                v_add(p, &c, &pos)
            }
            _ => node3(p, &j.origin),
        };
        if let Some(travel) = j.travel() {
            let t = node3(p, &travel);
            offset = v_add(p, &offset, &t);
        }
        out.push(JointNodes {
            kind: j.kind,
            parent: j.parent,
            rate: rate[k],
            axis: node3(p, &j.axis),
            turn: turn[k],
            offset,
            com: com[k],
        });
    }
    Some(out)
}

/// The joint each input drives (by body), when every input is a joint input: declared at the joint, or a torque
/// about a revolute joint's axis in the body frame reacting on the parent.
fn input_joints(model: &Model) -> Option<Vec<usize>> {
    model
        .torques
        .iter()
        .map(|t| {
            let j = model.bodies[t.body].joint.as_ref()?;
            let torque = j.kind == JointKind::Revolute
                && t.force.is_none()
                && t.frame == AxisFrame::Body
                && t.reaction == j.parent
                && t.axis == j.axis;
            (t.at_joint || torque).then_some(t.body)
        })
        .collect()
}

/// The recursive form of a model declared entirely in tree form, with joint inputs as its only inputs and
/// gravity as its only constant effort; `None` for any other model.
pub fn tree(p: &mut Program, model: &Model) -> Option<Terms> {
    let n = model.dof();
    if !model.forces.is_empty() {
        return None;
    }
    let input_joint = input_joints(model)?;
    let zero = p.num(Rational::ZERO);
    let one = p.num(Rational::ONE);
    let joints = joint_nodes(p, model)?;
    let z3: Vec3 = [zero; 3];
    let node = |p: &mut Program, e: &Expr| p.expr(e);
    let mass: Vec<usize> = model.bodies.iter().map(|b| node(p, &b.mass)).collect();
    let inertia: Vec<Mat3> = model
        .bodies
        .iter()
        .map(|b| std::array::from_fn(|r| std::array::from_fn(|c| node(p, &b.inertia[r][c]))))
        .collect();
    let gravity: Vec3 = std::array::from_fn(|i| node(p, &model.gravity[i]));
    let sym = |p: &mut Program, s: Sym| p.expr(&Expr::sym(s));

    // One inverse-dynamics pass: joint efforts for rates `qd`, accelerations `qdd` and base acceleration `base`.
    let pass = |p: &mut Program, qd: &[usize], qdd: &[usize], base: Vec3| -> Vec<usize> {
        let nb = joints.len();
        let (mut w, mut al, mut acc) = (vec![z3; nb], vec![z3; nb], vec![z3; nb]);
        let (mut f, mut m) = (vec![z3; nb], vec![z3; nb]);
        for (k, j) in joints.iter().enumerate() {
            let (wp, alp, ap) = match j.parent {
                Some(pa) => (w[pa], al[pa], acc[pa]),
                None => (z3, z3, base),
            };
            let e = &j.turn;
            let (rate_k, accel_k) = match j.rate {
                Some(r) => (qd[r], qdd[r]),
                None => (zero, zero),
            };
            let revolute = j.kind == JointKind::Revolute;
            let wr = m_vec(p, e, &wp, true);
            let spin = if revolute { scaled(p, &j.axis, rate_k) } else { z3 };
            w[k] = v_add(p, &wr, &spin);
            let ar = m_vec(p, e, &alp, true);
            al[k] = if revolute {
                let coriolis = cross(p, &wr, &spin);
                let push = scaled(p, &j.axis, accel_k);
                let t = v_add(p, &ar, &coriolis);
                v_add(p, &t, &push)
            } else {
                ar
            };
            // The joint's acceleration, carried from the parent's joint.
            let t_k = j.offset;
            let a1 = cross(p, &alp, &t_k);
            let wt = cross(p, &wp, &t_k);
            let a2 = cross(p, &wp, &wt);
            let s1 = v_add(p, &ap, &a1);
            let s2 = v_add(p, &s1, &a2);
            acc[k] = m_vec(p, e, &s2, true);
            if j.kind == JointKind::Prismatic {
                // The sliding terms: 2 ω × (axis q̇) + axis q̈, in the joint frame.
                let slide = scaled(p, &j.axis, rate_k);
                let c1 = cross(p, &w[k], &slide);
                let c2: Vec3 = std::array::from_fn(|i| p.scale(Rational::int(2), c1[i]));
                let push = scaled(p, &j.axis, accel_k);
                let t = v_add(p, &acc[k], &c2);
                acc[k] = v_add(p, &t, &push);
            }
            // The centre of mass's acceleration and the body's inertial efforts about its joint.
            let c = j.com;
            let b1 = cross(p, &al[k], &c);
            let wc = cross(p, &w[k], &c);
            let b2 = cross(p, &w[k], &wc);
            let g1 = v_add(p, &acc[k], &b1);
            let ag = v_add(p, &g1, &b2);
            let force: Vec3 = std::array::from_fn(|i| p.mul(mass[k], ag[i]));
            let iw = m_vec(p, &inertia[k], &w[k], false);
            let iwd = m_vec(p, &inertia[k], &al[k], false);
            let gyro = cross(p, &w[k], &iw);
            let arm = cross(p, &c, &force);
            let n1 = v_add(p, &iwd, &gyro);
            m[k] = v_add(p, &n1, &arm);
            f[k] = force;
        }
        let mut tau = vec![zero; n];
        for k in (0..joints.len()).rev() {
            let j = &joints[k];
            if let Some(r) = j.rate {
                tau[r] = project(p, j.kind, &j.axis, &f[k], &m[k]);
            }
            if let Some(pa) = j.parent {
                let (ef, carried) = carry_to_parent(p, &j.turn, &j.offset, &f[k], &m[k]);
                f[pa] = v_add(p, &f[pa], &ef);
                m[pa] = v_add(p, &m[pa], &carried);
            }
        }
        tau
    };
    let qd: Vec<usize> = (0..n).map(|k| sym(p, Sym::Vel(k))).collect();
    let qdd: Vec<usize> = (0..n).map(|k| sym(p, Sym::Acc(k))).collect();
    let zeros = vec![zero; n];
    let up: Vec3 = std::array::from_fn(|i| p.neg(gravity[i]));
    let generalized_forces = pass(p, &qd, &qdd, up);
    let bias = pass(p, &qd, &zeros, z3);
    let both = pass(p, &qd, &zeros, up);
    let nu = model.torques.len();
    let input_rate: Vec<usize> = input_joint.iter().map(|&b| joints[b].rate).collect::<Option<_>>()?;
    let mut input_matrix = vec![zero; n * nu];
    for (j, &r) in input_rate.iter().enumerate() {
        input_matrix[r * nu + j] = one;
    }
    let rhs: Vec<usize> = (0..n)
        .map(|i| {
            let applied = (0..nu).filter(|&j| input_rate[j] == i).map(|j| sym(p, Sym::Input(j))).collect::<Vec<_>>();
            let t = sum(p, applied);
            p.sub(t, both[i])
        })
        .collect();
    let comp = composites(p, &joints, &mass, &inertia);
    let mass_matrix = composite_mass_matrix(p, &joints, &comp, n);
    // g from the composite bodies of M, not from a third pass: a rotation and a cross product per joint.
    let gravity_terms = composite_gravity(p, &joints, &comp, &gravity, n);
    Some(Terms {
        mass_matrix,
        bias,
        gravity: gravity_terms,
        input_matrix,
        generalized_forces,
        rhs,
        nonlinear_effects: both,
    })
}

/// g(q) from the composite bodies of the mass matrix: g = ∂V/∂q with V = −Σ_k m_k G·p_k, so joint i's entry is
/// a_i · (G_i × h_i) for a revolute joint and −m_i (a_i · G_i) for a prismatic one, where h_i is the first moment
/// of everything beyond joint i about its origin and m_i its mass (both in joint i's frame, as
/// [`composites`] builds them for M) and G_i the gravity vector in that frame. Where M is computed too, this
/// costs a rotation of G and a cross product per joint instead of a third pass over the tree.
fn composite_gravity(
    p: &mut Program,
    joints: &[JointNodes],
    comp: &[Composite],
    gravity: &Vec3,
    n: usize,
) -> Vec<usize> {
    let zero = p.num(Rational::ZERO);
    let mut in_frame: Vec<Vec3> = Vec::with_capacity(joints.len());
    let mut g = vec![zero; n];
    for (k, j) in joints.iter().enumerate() {
        let above = match j.parent {
            Some(pa) => in_frame[pa],
            None => *gravity,
        };
        let gk = m_vec(p, &j.turn, &above, true);
        in_frame.push(gk);
        let Some(r) = j.rate else { continue };
        g[r] = match j.kind {
            JointKind::Prismatic => {
                let along = dot(p, &j.axis, &gk);
                let t = p.mul(comp[k].m, along);
                p.neg(t)
            }
            _ => {
                let moment = cross(p, &gk, &comp[k].h);
                dot(p, &j.axis, &moment)
            }
        };
    }
    g
}

/// Every joint's composite body: its own body and every body beyond it, about its origin in its frame.
fn composites(p: &mut Program, joints: &[JointNodes], mass: &[usize], inertia: &[Mat3]) -> Vec<Composite> {
    let zero = p.num(Rational::ZERO);
    let nb = joints.len();
    let mut comp: Vec<Composite> = (0..nb)
        .map(|k| {
            let c = joints[k].com;
            let h: Vec3 = std::array::from_fn(|i| p.mul(mass[k], c[i]));
            // I about the joint = I_G + m (|c|² 1 − c cᵀ).
            let cc = dot(p, &c, &c);
            let mut i3 = inertia[k];
            for r in 0..3 {
                for col in r..3 {
                    let outer = p.mul(c[r], c[col]);
                    let shift = if r == col { p.sub(cc, outer) } else { p.neg(outer) };
                    let ms = p.mul(mass[k], shift);
                    i3[r][col] = p.add(inertia[k][r][col], ms);
                    i3[col][r] = i3[r][col];
                }
            }
            Composite { m: mass[k], h, i: i3 }
        })
        .collect();
    for k in (0..nb).rev() {
        let Some(pa) = joints[k].parent else { continue };
        let Composite { m, h, i } = comp[k];
        let e = &joints[k].turn;
        let t = joints[k].offset;
        // Rotate into the parent's frame: h' = E h, I' = E I Eᵀ (upper triangle, mirrored).
        let hr = m_vec(p, e, &h, false);
        let ie: Mat3 = std::array::from_fn(|r| {
            let row = i[r];
            std::array::from_fn(|c| {
                let col = [e[c][0], e[c][1], e[c][2]];
                dot(p, &row, &col)
            })
        });
        let mut ir = [[zero; 3]; 3];
        for r in 0..3 {
            for c in r..3 {
                let col = [ie[0][c], ie[1][c], ie[2][c]];
                ir[r][c] = dot(p, &e[r], &col);
                ir[c][r] = ir[r][c];
            }
        }
        // Shift from the child's joint to the parent's: I'' = I' + 2 (t·h') 1 − t h'ᵀ − h' tᵀ + m (|t|² 1 − t tᵀ).
        let th = dot(p, &t, &hr);
        let tt = dot(p, &t, &t);
        let mut shifted = ir;
        for r in 0..3 {
            for c in r..3 {
                let (a, b) = (p.mul(t[r], hr[c]), p.mul(hr[r], t[c]));
                let cross_terms = p.add(a, b);
                let outer = p.mul(t[r], t[c]);
                let mut x = p.sub(ir[r][c], cross_terms);
                let mo = if r == c {
                    let d = p.sub(tt, outer);
                    let th2 = p.scale(Rational::int(2), th);
                    x = p.add(x, th2);
                    p.mul(m, d)
                } else {
                    let o = p.mul(m, outer);
                    p.neg(o)
                };
                x = p.add(x, mo);
                shifted[r][c] = x;
                shifted[c][r] = x;
            }
        }
        let mt: Vec3 = std::array::from_fn(|r| p.mul(m, t[r]));
        let hs = v_add(p, &hr, &mt);
        let parent = comp[pa];
        let total_m = p.add(parent.m, m);
        let total_h = v_add(p, &parent.h, &hs);
        let mut total_i = parent.i;
        for r in 0..3 {
            for c in r..3 {
                total_i[r][c] = p.add(parent.i[r][c], shifted[r][c]);
                total_i[c][r] = total_i[r][c];
            }
        }
        comp[pa] = Composite { m: total_m, h: total_h, i: total_i };
    }
    comp
}

/// The mass matrix by composite bodies, about each joint in its body's frame.
fn composite_mass_matrix(p: &mut Program, joints: &[JointNodes], comp: &[Composite], n: usize) -> Vec<usize> {
    let zero = p.num(Rational::ZERO);
    let mut mm = vec![zero; n * n];
    for k in 0..joints.len() {
        let Some(rk) = joints[k].rate else { continue };
        let a = joints[k].axis;
        let Composite { m: mk, h, i } = comp[k];
        // The composite's force and moment about the joint for a unit rate of the joint's twist.
        let (mut f, mut m) = match joints[k].kind {
            JointKind::Prismatic => (scaled(p, &a, mk), cross(p, &h, &a)),
            _ => (cross(p, &a, &h), m_vec(p, &i, &a, false)),
        };
        mm[rk * n + rk] = project(p, joints[k].kind, &a, &f, &m);
        let mut at = k;
        while let Some(pa) = joints[at].parent {
            (f, m) = carry_to_parent(p, &joints[at].turn, &joints[at].offset, &f, &m);
            if let Some(rp) = joints[pa].rate {
                mm[rp * n + rk] = project(p, joints[pa].kind, &joints[pa].axis, &f, &m);
                mm[rk * n + rp] = mm[rp * n + rk];
            }
            at = pa;
        }
    }
    mm
}
