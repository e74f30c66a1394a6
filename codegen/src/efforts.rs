//! Per body: the effort vector f_k = [F_a − m v̇_G; M_a − (I ω̇ + ω × I ω)] of Eq. (5), with the applied
//! forces in frame 0 and the applied moments in the body frame.
//!
//! Applied efforts are gravity on the body's mass, the declared constant forces (with the moment of a force
//! applied away from the centre of mass), the actuator torques (with their reactions) and the forces of
//! prismatic joints' inputs, applied at the joint origin to the body and, reversed, to its parent.

use crate::expr::{Expr, Sym};
use crate::kinematics::BodyKinematics;
use crate::model::{AxisFrame, Model, Motion};
use crate::simplify::simplify;

/// The arithmetic the applied efforts need, so that one set of formulas builds them as expressions (for the
/// expanded forms) and as nodes of a program (for the structured form, which must not write out the products
/// of a deep body's rotations).
pub trait Algebra {
    type Value: Clone;
    /// A model expression as a value.
    fn constant(&mut self, e: &Expr) -> Self::Value;
    fn add(&mut self, a: &Self::Value, b: &Self::Value) -> Self::Value;
    fn sub(&mut self, a: &Self::Value, b: &Self::Value) -> Self::Value;
    fn mul(&mut self, a: &Self::Value, b: &Self::Value) -> Self::Value;
}

/// Expressions as themselves.
pub struct Exprs;

impl Algebra for Exprs {
    type Value = Expr;
    fn constant(&mut self, e: &Expr) -> Expr {
        e.clone()
    }
    fn add(&mut self, a: &Expr, b: &Expr) -> Expr {
        a.clone().add(b.clone())
    }
    fn sub(&mut self, a: &Expr, b: &Expr) -> Expr {
        a.clone().sub(b.clone())
    }
    fn mul(&mut self, a: &Expr, b: &Expr) -> Expr {
        a.clone().mul(b.clone())
    }
}

fn cross<A: Algebra>(al: &mut A, a: &[A::Value], b: &[A::Value]) -> [A::Value; 3] {
    [(1, 2), (2, 0), (0, 1)].map(|(i, j)| {
        let (x, y) = (al.mul(&a[i], &b[j]), al.mul(&a[j], &b[i]));
        al.sub(&x, &y)
    })
}

/// `R v`, or `Rᵀ v` when `transpose`.
fn rotate<A: Algebra>(al: &mut A, r: &[[A::Value; 3]; 3], v: &[A::Value], transpose: bool) -> [A::Value; 3] {
    std::array::from_fn(|i| {
        let terms: Vec<A::Value> = (0..3).map(|k| al.mul(if transpose { &r[k][i] } else { &r[i][k] }, &v[k])).collect();
        let s = al.add(&terms[0], &terms[1]);
        al.add(&s, &terms[2])
    })
}

fn pad3<A: Algebra>(al: &mut A, v: &[Expr]) -> [A::Value; 3] {
    std::array::from_fn(|i| al.constant(v.get(i).unwrap_or(&Expr::zero())))
}

/// A body's applied force (frame 0) and moment (body frame).
pub type Applied<V> = ([V; 3], [V; 3]);

/// The applied force (frame 0) and moment (body frame) on every body, as 3-vectors, in expressions.
pub fn applied(model: &Model) -> Vec<Applied<Expr>> {
    let rotations: Vec<&[[Expr; 3]; 3]> = model.bodies.iter().map(|b| &b.rotation).collect();
    applied_in(&mut Exprs, model, &rotations)
}

/// The applied force (frame 0) and moment (body frame) on every body, in the algebra `al`, with each body's
/// rotation from its frame to frame 0 given as values of it.
pub fn applied_in<A: Algebra>(al: &mut A, model: &Model, rotations: &[&[[A::Value; 3]; 3]]) -> Vec<Applied<A::Value>> {
    let zero = al.constant(&Expr::zero());
    let mut out: Vec<Applied<A::Value>> = model
        .bodies
        .iter()
        .map(|_| (std::array::from_fn(|_| zero.clone()), std::array::from_fn(|_| zero.clone())))
        .collect();
    for (k, body) in model.bodies.iter().enumerate() {
        for i in 0..3 {
            out[k].0[i] = al.constant(&body.mass.clone().mul(model.gravity[i].clone()));
        }
    }
    for f in &model.forces {
        let force = pad3(al, &f.force);
        let local = rotate(al, rotations[f.body], &force, true);
        let point = pad3(al, &f.point);
        let moment = cross(al, &point, &local);
        for i in 0..3 {
            out[f.body].0[i] = al.add(&out[f.body].0[i], &force[i]);
            out[f.body].1[i] = al.add(&out[f.body].1[i], &moment[i]);
        }
    }
    for (j, t) in model.torques.iter().enumerate() {
        let tau = al.constant(&Expr::sym(Sym::Input(j)));
        let axis = pad3(al, &t.axis);
        // Adds `sign · tau · v` to the force (`0`) or the moment (`1`) of body `b`.
        let mut apply = |al: &mut A, b: usize, moment: bool, v: &[A::Value; 3], negative: bool| {
            let slots = if moment { &mut out[b].1 } else { &mut out[b].0 };
            for (slot, vi) in slots.iter_mut().zip(v) {
                let x = al.mul(&tau, vi);
                *slot = if negative { al.sub(slot, &x) } else { al.add(slot, &x) };
            }
        };
        if let Some(jf) = &t.force {
            // A prismatic joint's force: tau * axis at the joint origin, reversed on the parent at the same point.
            let world = rotate(al, rotations[t.body], &axis, false);
            let point = pad3(al, &jf.point);
            let moment = cross(al, &point, &axis);
            apply(al, t.body, false, &world, false);
            apply(al, t.body, true, &moment, false);
            if let Some(r) = t.reaction {
                let (rp, ra) = (pad3(al, &jf.reaction_point), pad3(al, &jf.reaction_axis));
                let moment = cross(al, &rp, &ra);
                apply(al, r, false, &world, true);
                apply(al, r, true, &moment, true);
            }
            continue;
        }
        let world = match t.frame {
            AxisFrame::World => axis,
            AxisFrame::Body => rotate(al, rotations[t.body], &axis, false),
        };
        let local = rotate(al, rotations[t.body], &world, true);
        apply(al, t.body, true, &local, false);
        if let Some(r) = t.reaction {
            let local = rotate(al, rotations[r], &world, true);
            apply(al, r, true, &local, true);
        }
    }
    out
}

/// The effort vector f_k of every body, in canonical form, λ_k entries each.
pub fn efforts(model: &Model, kin: &[BodyKinematics]) -> Vec<Vec<Expr>> {
    let applied = applied(model);
    model
        .bodies
        .iter()
        .zip(kin)
        .zip(applied)
        .map(|((body, k), (fa, ma))| {
            let m = &body.mass;
            let i = &body.inertia;
            let f = match body.motion {
                Motion::Planar => vec![
                    fa[0].clone().sub(m.clone().mul(k.accelerations[0].clone())),
                    fa[1].clone().sub(m.clone().mul(k.accelerations[1].clone())),
                    ma[2].clone().sub(i[2][2].clone().mul(k.accelerations[2].clone())),
                ],
                Motion::Spatial => {
                    let w = &k.velocities[3..6];
                    let wd = &k.accelerations[3..6];
                    let iw = rotate(&mut Exprs, i, w, false);
                    let iwd = rotate(&mut Exprs, i, wd, false);
                    let gyro = cross(&mut Exprs, w, &iw);
                    let mut f: Vec<Expr> =
                        (0..3).map(|r| fa[r].clone().sub(m.clone().mul(k.accelerations[r].clone()))).collect();
                    f.extend((0..3).map(|r| ma[r].clone().sub(iwd[r].clone().add(gyro[r].clone()))));
                    f
                }
            };
            simplify(f)
        })
        .collect()
}
