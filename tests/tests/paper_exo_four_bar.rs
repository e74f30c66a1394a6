//! Checks `generated::exo_four_bar` (and `exo_four_bar_full`) against the general four-bar of Sec. 4.3 of the paper
//! ("By assuming that the parameters L3 and L1 are distinct ..."), and pins the errata of its final closed form.
//!
//! Three forms of the equations of motion M qdd + h + g = tau appear here:
//!
//! - the final closed form of Sec. 4.3 transcribed exactly as printed (`printed_terms`);
//! - a corrected form derived independently here by Lagrange's equations (`corrected_terms`), from the kinetic energy
//!   T = sum of 1/2 m v.v + 1/2 w^T I w of the velocities printed in Sec. 4.1 and 4.3, with the paper's
//!   Delta2 = s_{1-3}/s_{2-3} and Delta3 = s_{2-1}/s_{2-3} and their derivatives along the loop computed analytically,
//!   and from the potential energy of the heights of the centres of mass; as in the paper the coupler of
//!   exo_four_bar enters by its weight only (exo_four_bar_full adds its mass and inertia);
//! - the generated code.
//!
//! The printed form has five wrong terms, all of the leg (link 4); its terms of links 1 and 3, of the coupler and its
//! M22 and g4 are right. See `printed_form_with_the_five_corrections_equals_generated` and the `erratum_*` tests.
//!
//! Abbreviations: s_i = sin(q_i), c_i = cos(q_i), s_{i-j} = sin(q_i - q_j), c_{i-j} = cos(q_i - q_j),
//! r2 = (L1/L2) Delta2 = dq2/dq1 and r3 = (L1/L3) Delta3 = dq3/dq1 along the loop, and ' = d/dq1 along the loop.

use core::f64::consts::PI;

use dynamics_tests::{
    assert_close, assert_matrix_close, assert_vector_close, rk4_step, track_closure, SplitMix64, State,
    ACCELERATION_RANGE, ANGLE_RANGE, STATES_PER_SET, VELOCITY_RANGE,
};
use generated::exo_four_bar::{self as bar};
use generated::exo_four_bar_full as full;
use generated::exo_parallel_coupler as parallel;
use nalgebra::{Matrix2, SMatrix, Vector2, Vector3, Vector4};

/// The relative tolerance of comparisons with closed forms: a few hundred rounding errors of the largest term.
const TOL: f64 = 1e-12;

/// The parameters of either four-bar model, with the coupler's inertial terms switched on or off.
#[derive(Clone, Copy, Debug)]
struct FourBar {
    m1: f64,
    i1: f64,
    m2: f64,
    i2: f64,
    m3: f64,
    i3: f64,
    l1: f64,
    l2: f64,
    l3: f64,
    dy: f64,
    m4: f64,
    l4: f64,
    i4x: f64,
    i4y: f64,
    i4z: f64,
    g: f64,
    /// Whether the coupler's mass m2 and inertia i2 move (exo_four_bar_full) or it only weighs (exo_four_bar, as in
    /// the paper).
    coupler_moves: bool,
}

impl From<&bar::Params> for FourBar {
    fn from(p: &bar::Params) -> Self {
        let bar::Params { m1, i1, m3, i3, l1, m2, l2, l3, dy, m4, l4, i4x, i4y, i4z, g, .. } = *p;
        Self { m1, i1, m2, i2: 0.0, m3, i3, l1, l2, l3, dy, m4, l4, i4x, i4y, i4z, g, coupler_moves: false }
    }
}

impl From<&full::Params> for FourBar {
    fn from(p: &full::Params) -> Self {
        let full::Params { m1, i1, m3, i3, l1, m2, i2, l2, l3, dy, m4, l4, i4x, i4y, i4z, g, .. } = *p;
        Self { m1, i1, m2, i2, m3, i3, l1, l2, l3, dy, m4, l4, i4x, i4y, i4z, g, coupler_moves: true }
    }
}

/// The trigonometric abbreviations of Sec. 4.3 at an assembled configuration, Delta2 and Delta3, the rates
/// r2 = dq2/dq1 and r3 = dq3/dq1, and their derivatives along the loop.
#[derive(Clone, Copy, Debug)]
struct Kin {
    s1: f64,
    c1: f64,
    s2: f64,
    c2: f64,
    s3: f64,
    c3: f64,
    s4: f64,
    c4: f64,
    /// s_{2-1}, c_{2-1}, s_{2-3} and c_{2-3}.
    s21: f64,
    c21: f64,
    s23: f64,
    c23: f64,
    /// Delta2 = s_{1-3}/s_{2-3} and Delta3 = s_{2-1}/s_{2-3}.
    d2: f64,
    d3: f64,
    /// Their derivatives d(Delta)/dq1 along the loop.
    d2p: f64,
    d3p: f64,
    /// r2 = (L1/L2) Delta2 and r3 = (L1/L3) Delta3, and their derivatives.
    r2: f64,
    r3: f64,
    r2p: f64,
    r3p: f64,
}

/// Computes Kin at q = [q1, q2, q3, q4], which must be assembled.
///
/// Differentiating the loop 2 L1 [c1, s1] = [dx, dy] + 2 L3 [c3, s3] + 2 L2 [c2, s2] gives
/// L1 qd1 j1 = L3 qd3 j3 + L2 qd2 j2; its dot products with i2 and i3 give the rates of Sec. 4.3,
/// r3 = (L1/L3) s_{2-1}/s_{2-3} and r2 = (L1/L2) s_{3-1}/s_{3-2}. Their derivatives along the loop follow from the
/// quotient rule with d(q2 - q1)/dq1 = r2 - 1 and d(q2 - q3)/dq1 = r2 - r3:
/// Delta3' = (c_{2-1} (r2 - 1) s_{2-3} - s_{2-1} c_{2-3} (r2 - r3)) / s_{2-3}^2 and
/// Delta2' = (c_{3-1} (r3 - 1) s_{3-2} - s_{3-1} c_{3-2} (r3 - r2)) / s_{3-2}^2.
fn kin(p: &FourBar, q: &Vector4<f64>) -> Kin {
    let (q1, q2, q3, q4) = (q[0], q[1], q[2], q[3]);
    let (s21, c21, s23, c23) = ((q2 - q1).sin(), (q2 - q1).cos(), (q2 - q3).sin(), (q2 - q3).cos());
    let (s31, c31, s32, c32) = ((q3 - q1).sin(), (q3 - q1).cos(), (q3 - q2).sin(), (q3 - q2).cos());
    let d3 = s21 / s23;
    let d2 = s31 / s32;
    let (r2, r3) = (p.l1 / p.l2 * d2, p.l1 / p.l3 * d3);
    let d3p = (c21 * (r2 - 1.0) * s23 - s21 * c23 * (r2 - r3)) / (s23 * s23);
    let d2p = (c31 * (r3 - 1.0) * s32 - s31 * c32 * (r3 - r2)) / (s32 * s32);
    Kin {
        s1: q1.sin(),
        c1: q1.cos(),
        s2: q2.sin(),
        c2: q2.cos(),
        s3: q3.sin(),
        c3: q3.cos(),
        s4: q4.sin(),
        c4: q4.cos(),
        s21,
        c21,
        s23,
        c23,
        d2,
        d3,
        d2p,
        d3p,
        r2,
        r3,
        r2p: p.l1 / p.l2 * d2p,
        r3p: p.l1 / p.l3 * d3p,
    }
}

/// The terms of the equations of motion M qdd + h + g = tau, body by body, named after the printed terms.
///
/// The first equation is m11 qdd1 + h1_v11 qd1^2 + h1_leg_v14 qd1 qd4 + g1 = tau1, with m11, h1_v11 and g1 the sums
/// of the body terms; the second is m22 qdd4 + h4_v11 qd1^2 + g4 = tau4. In both forms M12 = M21 = 0 and h has no
/// qd4^2 term.
#[derive(Clone, Copy, Debug)]
struct Terms {
    m11_link1: f64,
    m11_link3: f64,
    m11_coupler: f64,
    m11_leg: f64,
    h1_v11_link3: f64,
    h1_v11_coupler: f64,
    h1_v11_leg: f64,
    h1_leg_v14: f64,
    g1_link1: f64,
    g1_link3: f64,
    g1_coupler: f64,
    g1_leg: f64,
    m22: f64,
    h4_v11: f64,
    g4: f64,
}

impl Terms {
    fn m11(&self) -> f64 {
        self.m11_link1 + self.m11_link3 + self.m11_coupler + self.m11_leg
    }

    fn m(&self) -> Matrix2<f64> {
        Matrix2::new(self.m11(), 0.0, 0.0, self.m22)
    }

    fn h(&self, qd: &Vector2<f64>) -> Vector2<f64> {
        let (v11, v14) = (qd[0] * qd[0], qd[0] * qd[1]);
        let h1_v11 = self.h1_v11_link3 + self.h1_v11_coupler + self.h1_v11_leg;
        Vector2::new(h1_v11 * v11 + self.h1_leg_v14 * v14, self.h4_v11 * v11)
    }

    /// The sums of the magnitudes of the terms of h.
    fn h_scale(&self, qd: &Vector2<f64>) -> Vector2<f64> {
        let (v11, v14) = (qd[0] * qd[0], (qd[0] * qd[1]).abs());
        let h1 = (self.h1_v11_link3.abs() + self.h1_v11_coupler.abs() + self.h1_v11_leg.abs()) * v11;
        Vector2::new(h1 + self.h1_leg_v14.abs() * v14, self.h4_v11.abs() * v11)
    }

    fn g(&self) -> Vector2<f64> {
        Vector2::new(self.g1_link1 + self.g1_link3 + self.g1_coupler + self.g1_leg, self.g4)
    }

    /// The sums of the magnitudes of the terms of g.
    fn g_scale(&self) -> Vector2<f64> {
        let g1 = self.g1_link1.abs() + self.g1_link3.abs() + self.g1_coupler.abs() + self.g1_leg.abs();
        Vector2::new(g1, self.g4.abs())
    }

    /// The left-hand sides M qdd + h + g, which equal tau1 and tau4.
    fn lhs(&self, qd: &Vector2<f64>, qdd: &Vector2<f64>) -> Vector2<f64> {
        self.m() * qdd + self.h(qd) + self.g()
    }

    /// The sums of the magnitudes of the terms of the left-hand sides.
    fn lhs_scale(&self, qd: &Vector2<f64>, qdd: &Vector2<f64>) -> Vector2<f64> {
        let m = Vector2::new(
            (self.m11_link1.abs() + self.m11_link3.abs() + self.m11_coupler.abs() + self.m11_leg.abs()) * qdd[0].abs(),
            self.m22.abs() * qdd[1].abs(),
        );
        m + self.h_scale(qd) + self.g_scale()
    }
}

/// Transcribes the final closed form of Sec. 4.3 ("As a consequence, the dynamic equations become") EXACTLY as
/// printed, term by term. The coupler enters by its weight only, as in the paper (exo_four_bar):
///
/// ```text
/// qdd1 (m1 L1^2 + I1 + (I3/L3^2 + m3) L1^2 D3^2 + m4 L4^2 c4^2 + I4y s4^2 + I4z c4^2)
///   + qd1^2 (I3/L3^2 + m3) L1^2 D3^2 (c21/s21 (L1/L2 D2 - 1) + c23/s23 (L1/L3 D3 - L1/L2 D2))
///   + qd1 qd4 (1 + L1/L3 D3) (I4y - I4z - m4 L4^2) c4 s4
///   + g m1 L1 c1 + g m2 L1 (2 c3 D3 + c2 D2) + g m3 L1 D3 c3 + g m4 L4 s3 c4 = tau1
/// qdd4 (m4 L4^2 + I4x) + qd1^2 (m4 L4^2 + (I4z - I4y) L1/L3 D3) c4 s4 L1/L3 D3 + g m4 L4 c3 s4 = tau4
/// ```
///
/// where D2 = Delta2, D3 = Delta3, c21/s21 = c_{2-1}/s_{2-1} and c23/s23 = c_{2-3}/s_{2-3}.
fn printed_terms(p: &FourBar, k: &Kin) -> Terms {
    let FourBar { m1, i1, m2, m3, i3, l1, l2, l3, m4, l4, i4x, i4y, i4z, g, .. } = *p;
    let Kin { c1, c2, s3, c3, s4, c4, s21, c21, s23, c23, d2, d3, .. } = *k;
    Terms {
        m11_link1: m1 * l1 * l1 + i1,
        m11_link3: (i3 / (l3 * l3) + m3) * l1 * l1 * d3 * d3,
        m11_coupler: 0.0,
        m11_leg: m4 * l4 * l4 * c4 * c4 + i4y * s4 * s4 + i4z * c4 * c4,
        h1_v11_link3: (i3 / (l3 * l3) + m3)
            * l1
            * l1
            * d3
            * d3
            * (c21 / s21 * (l1 / l2 * d2 - 1.0) + c23 / s23 * (l1 / l3 * d3 - l1 / l2 * d2)),
        h1_v11_coupler: 0.0,
        h1_v11_leg: 0.0,
        h1_leg_v14: (1.0 + l1 / l3 * d3) * (i4y - i4z - m4 * l4 * l4) * c4 * s4,
        g1_link1: g * m1 * l1 * c1,
        g1_link3: g * m3 * l1 * d3 * c3,
        g1_coupler: g * m2 * l1 * (2.0 * c3 * d3 + c2 * d2),
        g1_leg: g * m4 * l4 * s3 * c4,
        m22: m4 * l4 * l4 + i4x,
        h4_v11: (m4 * l4 * l4 + (i4z - i4y) * l1 / l3 * d3) * c4 * s4 * l1 / l3 * d3,
        g4: g * m4 * l4 * c3 * s4,
    }
}

/// The corrected closed form, derived here by Lagrange's equations in the independent coordinates (q1, q4).
///
/// Each body's kinetic energy is 1/2 mu_b(q1, q4) qd1^2 (plus 1/2 (m4 L4^2 + I4x) qd4^2 for the leg), with, from the
/// velocities of Sec. 4.1 and 4.3 (qd3 = r3 qd1, qd2 = r2 qd1; `kinetic_energy_from_printed_velocities` checks them):
///
/// - link 1: mu = m1 L1^2 + I1;
/// - link 3 (vG3 = L3 qd3 j3, w3 = qd3): mu = (m3 L3^2 + I3) r3^2;
/// - coupler (vG2 = 2 L3 qd3 j3 + L2 qd2 j2, w2 = qd2): mu = m2 (4 L3^2 r3^2 + L2^2 r2^2 + 4 L2 L3 r2 r3 c_{2-3})
///   + I2 r2^2 if it moves, 0 if it only weighs;
/// - leg (4w4 = [qd4, qd3 s4, qd3 c4], 4vG4 = L4 [qd3 c4, 0, -qd4]): mu = r3^2 K with
///   K = m4 L4^2 c4^2 + I4y s4^2 + I4z c4^2.
///
/// With M11 = sum mu_b, M22 = m4 L4^2 + I4x and M12 = 0, Lagrange's equations give
/// h1 = 1/2 dM11/dq1 qd1^2 + dM11/dq4 qd1 qd4 and h4 = -1/2 dM11/dq4 qd1^2, where d/dq1 is along the loop. The
/// potential energy is V = g (m1 L1 s1 + m3 (dy + L3 s3) + m2 (dy + 2 L3 s3 + L2 s2) - m4 L4 c3 c4), from the heights
/// of the centres of mass (the leg's is Rz(q3) Rx(q4) [0, -L4, 0], at height -L4 c3 c4), so g1 = dV/dq1 along the
/// loop and g4 = dV/dq4.
fn corrected_terms(p: &FourBar, k: &Kin) -> Terms {
    let FourBar { m1, i1, m2, i2, m3, i3, l1, l2, l3, m4, l4, i4x, i4y, i4z, g, .. } = *p;
    let Kin { c1, c2, s3, c3, s4, c4, s23, c23, r2, r3, r2p, r3p, .. } = *k;
    let leg_k = m4 * l4 * l4 * c4 * c4 + i4y * s4 * s4 + i4z * c4 * c4;
    let leg_k_q4 = 2.0 * (i4y - i4z - m4 * l4 * l4) * s4 * c4;
    let link3 = m3 * l3 * l3 + i3;
    let (m11_coupler, h1_v11_coupler) = if p.coupler_moves {
        let mu = m2 * (4.0 * l3 * l3 * r3 * r3 + l2 * l2 * r2 * r2 + 4.0 * l2 * l3 * r2 * r3 * c23) + i2 * r2 * r2;
        // d(c_{2-3})/dq1 = -s_{2-3} (r2 - r3).
        let mu_q1 = m2
            * (8.0 * l3 * l3 * r3 * r3p
                + 2.0 * l2 * l2 * r2 * r2p
                + 4.0 * l2 * l3 * ((r2p * r3 + r2 * r3p) * c23 - r2 * r3 * s23 * (r2 - r3)))
            + 2.0 * i2 * r2 * r2p;
        (mu, 0.5 * mu_q1)
    } else {
        (0.0, 0.0)
    };
    Terms {
        m11_link1: m1 * l1 * l1 + i1,
        m11_link3: link3 * r3 * r3,
        m11_coupler,
        m11_leg: r3 * r3 * leg_k,
        h1_v11_link3: link3 * r3 * r3p,
        h1_v11_coupler,
        h1_v11_leg: r3 * r3p * leg_k,
        h1_leg_v14: r3 * r3 * leg_k_q4,
        g1_link1: g * m1 * l1 * c1,
        g1_link3: g * m3 * l3 * c3 * r3,
        g1_coupler: g * m2 * (2.0 * l3 * c3 * r3 + l2 * c2 * r2),
        g1_leg: g * m4 * l4 * s3 * c4 * r3,
        m22: m4 * l4 * l4 + i4x,
        h4_v11: -0.5 * r3 * r3 * leg_k_q4,
        g4: g * m4 * l4 * c3 * s4,
    }
}

/// The potential energy V of the corrected form (see `corrected_terms`).
fn potential_energy(p: &FourBar, q: &Vector4<f64>) -> f64 {
    let (s1, s2, s3, c3, c4) = (q[0].sin(), q[1].sin(), q[2].sin(), q[2].cos(), q[3].cos());
    p.g * (p.m1 * p.l1 * s1 + p.m3 * (p.dy + p.l3 * s3) + p.m2 * (p.dy + 2.0 * p.l3 * s3 + p.l2 * s2)
        - p.m4 * p.l4 * c3 * c4)
}

/// The kinetic energy T = sum 1/2 m v.v + 1/2 w^T I w from the velocities printed in Sec. 4.1 and 4.3, as vectors:
/// vG1 = L1 qd1 [-s1, c1], w1 = qd1; vG3 = qd1 L1 Delta3 [-s3, c3], w3 = qd3 = qd1 (L1/L3) Delta3;
/// vG2 = qd1 L1 [-2 s3 Delta3 - s2 Delta2, 2 c3 Delta3 + c2 Delta2], w2 = qd2 = qd1 (L1/L2) Delta2 (only if the
/// coupler moves); 4w4 = [qd4, qd3 s4, qd3 c4] and
/// 0vG4 = L4 [qd3 c4 c3 - qd4 s4 s3, qd3 c4 s3 + qd4 s4 c3, -qd4 c4] (Sec. 4.1, with qd3 of Sec. 4.3).
fn kinetic_energy_from_printed_velocities(p: &FourBar, k: &Kin, qd: &Vector2<f64>) -> f64 {
    let (qd1, qd4) = (qd[0], qd[1]);
    let Kin { s1, c1, s2, c2, s3, c3, s4, c4, d2, d3, .. } = *k;
    let qd3 = qd1 * p.l1 / p.l3 * d3;
    let qd2 = qd1 * p.l1 / p.l2 * d2;
    let v1 = Vector2::new(-s1, c1) * (p.l1 * qd1);
    let v3 = Vector2::new(-s3, c3) * (qd1 * p.l1 * d3);
    let v2 = Vector2::new(-2.0 * s3 * d3 - s2 * d2, 2.0 * c3 * d3 + c2 * d2) * (qd1 * p.l1);
    let w4 = Vector3::new(qd4, qd3 * s4, qd3 * c4);
    let v4 = Vector3::new(qd3 * c4 * c3 - qd4 * s4 * s3, qd3 * c4 * s3 + qd4 * s4 * c3, -qd4 * c4) * p.l4;
    let i4 = Vector3::new(p.i4x, p.i4y, p.i4z);
    let mut t = 0.5 * (p.m1 * v1.norm_squared() + p.i1 * qd1 * qd1)
        + 0.5 * (p.m3 * v3.norm_squared() + p.i3 * qd3 * qd3)
        + 0.5 * (p.m4 * v4.norm_squared() + w4.dot(&i4.component_mul(&w4)));
    if p.coupler_moves {
        t += 0.5 * (p.m2 * v2.norm_squared() + p.i2 * qd2 * qd2);
    }
    t
}

/// M11 = 2 T / qd1^2 with qd4 = 0, from the printed velocities.
fn m11_from_printed_velocities(p: &FourBar, k: &Kin) -> f64 {
    2.0 * kinetic_energy_from_printed_velocities(p, k, &Vector2::new(1.0, 0.0))
}

/// The errata of the final closed form of Sec. 4.3, all in terms of the leg.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Erratum {
    /// M11: `m4 L4^2 c4^2 + I4y s4^2 + I4z c4^2` should be multiplied by (L1/L3 Delta3)^2.
    M11Leg,
    /// h1: the leg's qd1^2 term (L1/L3)^2 Delta3 Delta3' (m4 L4^2 c4^2 + I4y s4^2 + I4z c4^2) is missing.
    H1LegVelocitySquared,
    /// h1: the factor `(1 + L1/L3 Delta3)` of qd1 qd4 should be 2 (L1/L3 Delta3)^2.
    H1LegQd1Qd4,
    /// h4: `(m4 L4^2 + (I4z - I4y) L1/L3 Delta3) c4 s4 L1/L3 Delta3` should be
    /// (m4 L4^2 + I4z - I4y) c4 s4 (L1/L3 Delta3)^2.
    H4,
    /// g1: `g m4 L4 s3 c4` should be multiplied by L1/L3 Delta3.
    G1Leg,
}

/// The five errata, in the order of the printed equations.
const ERRATA: [Erratum; 5] =
    [Erratum::M11Leg, Erratum::H1LegVelocitySquared, Erratum::H1LegQd1Qd4, Erratum::H4, Erratum::G1Leg];

/// The printed form with the terms of the given errata replaced by the corrected terms.
fn printed_with_corrections(p: &FourBar, k: &Kin, corrections: &[Erratum]) -> Terms {
    let mut t = printed_terms(p, k);
    let c = corrected_terms(p, k);
    for e in corrections {
        match e {
            Erratum::M11Leg => t.m11_leg = c.m11_leg,
            Erratum::H1LegVelocitySquared => t.h1_v11_leg = c.h1_v11_leg,
            Erratum::H1LegQd1Qd4 => t.h1_leg_v14 = c.h1_leg_v14,
            Erratum::H4 => t.h4_v11 = c.h4_v11,
            Erratum::G1Leg => t.g1_leg = c.g1_leg,
        }
    }
    t
}

/// The home pose (q1, q2, q3, q4) = (0, pi/2, 0, 0) of the model files, assembled for the shipped ground link.
fn home() -> Vector4<f64> {
    Vector4::new(0.0, PI / 2.0, 0.0, 0.0)
}

/// The assembled configuration with independent coordinates (q1, q4) on the branch of the home pose.
fn assembled_bar(p: &bar::Params, q1: f64, q4: f64) -> Vector4<f64> {
    track_closure(&home(), &[0, 3], &Vector2::new(q1, q4), 0.05, |qi, guess| bar::solve_closure(p, qi, guess))
        .unwrap_or_else(|e| panic!("no assembly at q1 = {q1}, q4 = {q4}: {e}"))
}

/// The same for exo_four_bar_full.
fn assembled_full(p: &full::Params, q1: f64, q4: f64) -> Vector4<f64> {
    track_closure(&home(), &[0, 3], &Vector2::new(q1, q4), 0.05, |qi, guess| full::solve_closure(p, qi, guess))
        .unwrap_or_else(|e| panic!("no assembly at q1 = {q1}, q4 = {q4}: {e}"))
}

/// Draws a random assembled state: q1 anywhere on the crank turn, q4 in ANGLE_RANGE, and qd and qdd in their ranges.
fn random_assembled_state(rng: &mut SplitMix64, assemble: impl Fn(f64, f64) -> Vector4<f64>) -> State<4, 2> {
    let (q1, q4) = (rng.uniform(-PI, PI), rng.uniform(ANGLE_RANGE.0, ANGLE_RANGE.1));
    State {
        q: assemble(q1, q4),
        qd: rng.vector(VELOCITY_RANGE.0, VELOCITY_RANGE.1),
        qdd: rng.vector(ACCELERATION_RANGE.0, ACCELERATION_RANGE.1),
    }
}

/// Runs a check at STATES_PER_SET random assembled states for every parameter set of exo_four_bar.
fn for_bar_states(seed: u64, mut check: impl FnMut(&str, &bar::Params, &State<4, 2>)) {
    for (k, (name, p)) in bar::PARAMETER_SETS.iter().enumerate() {
        let mut rng = SplitMix64::new(seed + k as u64);
        for _ in 0..STATES_PER_SET {
            let s = random_assembled_state(&mut rng, |q1, q4| assembled_bar(p, q1, q4));
            check(name, p, &s);
        }
    }
}

/// Runs a check at STATES_PER_SET random assembled states for every parameter set of exo_four_bar_full.
fn for_full_states(seed: u64, mut check: impl FnMut(&str, &full::Params, &State<4, 2>)) {
    for (k, (name, p)) in full::PARAMETER_SETS.iter().enumerate() {
        let mut rng = SplitMix64::new(seed + k as u64);
        for _ in 0..STATES_PER_SET {
            let s = random_assembled_state(&mut rng, |q1, q4| assembled_full(p, q1, q4));
            check(name, p, &s);
        }
    }
}

/// The relative difference |a - b| / max(|a|, |b|, scale), for measuring how far a printed term is off.
fn relative_difference(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(scale).max(f64::MIN_POSITIVE)
}

/// Collects relative differences and asserts that they show a clear margin: the median above `median_min` and the
/// largest above `max_min`. (Where r3 = L1/L3 Delta3 happens to be near 1, several printed leg terms are close to
/// right, so a few small differences are expected; a median of many random states is not fooled by them.)
#[derive(Default)]
struct Margin {
    samples: Vec<f64>,
}

impl Margin {
    fn push(&mut self, d: f64) {
        self.samples.push(d);
    }

    fn assert_clear(&mut self, median_min: f64, max_min: f64, what: &str) {
        self.samples.sort_by(f64::total_cmp);
        let n = self.samples.len();
        assert!(n > 0, "{what}: no samples");
        let (median, max) = (self.samples[n / 2], self.samples[n - 1]);
        eprintln!("{what}: relative error of the printed term, median {median:.3e}, max {max:.3e} over {n} states");
        assert!(median > median_min, "{what}: median relative error {median:e} <= {median_min:e}");
        assert!(max > max_min, "{what}: largest relative error {max:e} <= {max_min:e}");
    }
}

/// The model has two degrees of freedom, four coordinates (q2 and q3 dependent, closed by the two loop equations),
/// two inputs and the 15 redundant velocities u1..u15 of Sec. 4.3 (12 of Sec. 4.1 and u13..u15 of the coupler).
#[test]
fn dimensions_match_sec_4_3() {
    assert_eq!((bar::DOF, bar::NQ, bar::NC, bar::NU, bar::NV), (2, 4, 2, 2, 15));
    assert_eq!((full::DOF, full::NQ, full::NC, full::NU, full::NV), (2, 4, 2, 2, 15));
    assert_eq!(bar::DEPENDENT, ["q2", "q3"]);
    assert_eq!(bar::VELOCITIES, ["q1", "q4"]);
}

/// The parameter sets are Table 2 (the coupler's I2 = 0.0014 kg m^2 only in exo_four_bar_full), with the ground link
/// dx = 2 (L1 - L3), dy = -2 L2 that the paper leaves unstated.
#[test]
fn parameter_sets_match_table_2() {
    let legs = [(13.3, 0.36, 0.819, 0.0062, 0.819), (11.1, 0.36, 0.51, 0.006, 0.51), (9.3, 0.34, 0.38, 0.006, 0.38)];
    for (((_, p), (_, f)), (m4, l4, i4x, i4y, i4z)) in bar::PARAMETER_SETS.iter().zip(full::PARAMETER_SETS).zip(legs) {
        let (l1, l2, l3) = (0.09, 0.2, 0.1);
        let (dx, dy) = (p.dx, p.dy);
        assert_close(dx, 2.0 * (l1 - l3), 1e-15, 0.0, "dx");
        assert_close(dy, -2.0 * l2, 1e-15, 0.0, "dy");
        let table = bar::Params {
            m1: 0.18,
            i1: 0.00068,
            m3: 0.2,
            i3: 0.00072,
            l1,
            m2: 0.15,
            l2,
            l3,
            dx,
            dy,
            m4,
            l4,
            i4x,
            i4y,
            i4z,
            g: 9.81,
        };
        assert_eq!(*p, table);
        let bar::Params { m1, i1, m3, i3, m2, g, .. } = table;
        let full_table = full::Params { m1, i1, m3, i3, l1, m2, i2: 0.0014, l2, l3, dx, dy, m4, l4, i4x, i4y, i4z, g };
        assert_eq!(f, full_table);
    }
}

/// Checks this file's own derivation, independently of the generated code, at random assembled states: Delta2 and
/// Delta3 give the rates of the solved q2 and q3 (central differences of solve_closure in q1), Delta2' and Delta3'
/// are their derivatives along the loop, the corrected M11 equals 2 T / qd1^2 of the printed velocities and its
/// derivatives equal the corrected h terms, and the corrected g is the gradient of V along the loop. Step 1e-6:
/// truncation about 1e-12 of the third derivatives, rounding about 1e-16 / 1e-6; tolerance 1e-7 relative.
#[test]
fn corrected_form_is_self_consistent() {
    let e = 1e-6;
    for (moves, seed) in [(false, 100u64), (true, 200u64)] {
        for (k, (name, pb)) in bar::PARAMETER_SETS.iter().enumerate() {
            let pf = full::PARAMETER_SETS[k].1;
            let fb = if moves { FourBar::from(&pf) } else { FourBar::from(pb) };
            let mut rng = SplitMix64::new(seed + k as u64);
            for _ in 0..STATES_PER_SET {
                let s = random_assembled_state(&mut rng, |q1, q4| assembled_bar(pb, q1, q4));
                let q = s.q;
                let at = |q1: f64, q4: f64| bar::solve_closure(pb, &Vector2::new(q1, q4), &q).expect("closure");
                let (qp, qm) = (at(q[0] + e, q[3]), at(q[0] - e, q[3]));
                let (kq, kp, km) = (kin(&fb, &q), kin(&fb, &qp), kin(&fb, &qm));
                let what = |x: &str| format!("{name} (coupler moves: {moves}): {x} at {q:?}");
                let d = |f: fn(&Kin) -> f64| (f(&kp) - f(&km)) / (2.0 * e);
                assert_close(kq.r2, (qp[1] - qm[1]) / (2.0 * e), 1e-7, 0.0, &what("r2 = dq2/dq1"));
                assert_close(kq.r3, (qp[2] - qm[2]) / (2.0 * e), 1e-7, 0.0, &what("r3 = dq3/dq1"));
                assert_close(kq.d2p, d(|k| k.d2), 1e-7, 0.0, &what("Delta2'"));
                assert_close(kq.d3p, d(|k| k.d3), 1e-7, 0.0, &what("Delta3'"));

                let c = corrected_terms(&fb, &kq);
                let t = kinetic_energy_from_printed_velocities(&fb, &kq, &s.qd);
                let t_form = 0.5 * s.qd.dot(&(c.m() * s.qd));
                assert_close(t, t_form, 1e-13, 0.0, &what("T of the printed velocities vs 1/2 qd^T M qd"));

                let m11 = |k: &Kin| m11_from_printed_velocities(&fb, k);
                let dm11_dq1 = (m11(&kp) - m11(&km)) / (2.0 * e);
                let h1_v11 = c.h1_v11_link3 + c.h1_v11_coupler + c.h1_v11_leg;
                assert_close(h1_v11, 0.5 * dm11_dq1, 1e-7, c.m11(), &what("h1 qd1^2 vs 1/2 dM11/dq1"));
                let (k4p, k4m) = (kin(&fb, &(q + Vector4::ith(3, e))), kin(&fb, &(q - Vector4::ith(3, e))));
                let dm11_dq4 = (m11(&k4p) - m11(&k4m)) / (2.0 * e);
                assert_close(c.h1_leg_v14, dm11_dq4, 1e-7, c.m11(), &what("h1 qd1 qd4 vs dM11/dq4"));
                assert_close(c.h4_v11, -0.5 * dm11_dq4, 1e-7, c.m11(), &what("h4 qd1^2 vs -1/2 dM11/dq4"));

                let v = |q: &Vector4<f64>| potential_energy(&fb, q);
                let dv_dq1 = (v(&qp) - v(&qm)) / (2.0 * e);
                let dv_dq4 = (v(&(q + Vector4::ith(3, e))) - v(&(q - Vector4::ith(3, e)))) / (2.0 * e);
                let g = c.g();
                assert_close(g[0], dv_dq1, 1e-7, c.g_scale()[0], &what("g1 vs dV/dq1"));
                assert_close(g[1], dv_dq4, 1e-7, c.g_scale()[1], &what("g4 vs dV/dq4"));
            }
        }
    }
}

/// The generated dependent rates are those of Sec. 4.3: qd2 = qd1 (L1/L2) Delta2 with Delta2 = s_{1-3}/s_{2-3}, and
/// qd3 = qd1 (L1/L3) Delta3 with Delta3 = s_{2-1}/s_{2-3}, in both four-bar models.
#[test]
fn dependent_velocities_match_sec_4_3() {
    for_bar_states(300, |name, p, s| {
        let k = kin(&FourBar::from(p), &s.q);
        let expected = Vector2::new(s.qd[0] * p.l1 / p.l2 * k.d2, s.qd[0] * p.l1 / p.l3 * k.d3);
        let scale = Vector2::repeat(expected.amax());
        let what = format!("{name}: dependent rates at {s:?}");
        assert_vector_close(&bar::dependent_velocities(p, &s.q, &s.qd), &expected, TOL, &scale, &what);
    });
    for_full_states(310, |name, p, s| {
        let k = kin(&FourBar::from(p), &s.q);
        let expected = Vector2::new(s.qd[0] * p.l1 / p.l2 * k.d2, s.qd[0] * p.l1 / p.l3 * k.d3);
        let scale = Vector2::repeat(expected.amax());
        let what = format!("{name}: dependent rates at {s:?}");
        assert_vector_close(&full::dependent_velocities(p, &s.q, &s.qd), &expected, TOL, &scale, &what);
    });
}

/// The stacked coupling matrix is C1 of Sec. 4.1 (rows u1..u3), the C3 and C2 printed in Sec. 4.3 (link 3 in rows
/// u4..u6, the coupler in rows u7..u9: the generator orders the blocks by body declaration, while the paper numbers the
/// coupler's velocities u13..u15), and the leg's C4 of Sec. 4.1 with qd3 = qd1 (L1/L3) Delta3 (rows u10..u15):
///
/// C3 = [-s3 L1 D3, 0; c3 L1 D3, 0; L1/L3 D3, 0] and C2 = [L1 (-2 s3 D3 - s2 D2), 0; L1 (2 c3 D3 + c2 D2), 0;
/// L1/L2 D2, 0], as printed.
#[test]
fn coupling_matrix_matches_sec_4_3() {
    for_bar_states(400, |name, p, s| {
        let Kin { s1, c1, s2, c2, s3, c3, s4, c4, d2, d3, r3, .. } = kin(&FourBar::from(p), &s.q);
        let (l1, l2, l3, l4) = (p.l1, p.l2, p.l3, p.l4);
        #[rustfmt::skip]
        let expected = SMatrix::<f64, 15, 2>::from_row_slice(&[
            -s1 * l1,                          0.0,
            c1 * l1,                           0.0,
            1.0,                               0.0,
            -s3 * l1 * d3,                     0.0,
            c3 * l1 * d3,                      0.0,
            l1 / l3 * d3,                      0.0,
            l1 * (-2.0 * s3 * d3 - s2 * d2),   0.0,
            l1 * (2.0 * c3 * d3 + c2 * d2),    0.0,
            l1 / l2 * d2,                      0.0,
            r3 * c4 * c3 * l4,                 -s4 * s3 * l4,
            r3 * c4 * s3 * l4,                 s4 * c3 * l4,
            0.0,                               -c4 * l4,
            0.0,                               1.0,
            r3 * s4,                           0.0,
            r3 * c4,                           0.0,
        ]);
        let c = bar::coupling_matrix(p, &s.q);
        assert_matrix_close(&c, &expected, TOL, &format!("{name}: C at {:?}", s.q));
        assert_matrix_close(&full::coupling_matrix(&full_from_bar(p, 0.0), &s.q), &expected, TOL, name);
    });
}

/// The exo_four_bar_full parameters with the same values as exo_four_bar's and the given coupler inertia.
fn full_from_bar(p: &bar::Params, i2: f64) -> full::Params {
    let bar::Params { m1, i1, m3, i3, l1, m2, l2, l3, dx, dy, m4, l4, i4x, i4y, i4z, g } = *p;
    full::Params { m1, i1, m3, i3, l1, m2, i2, l2, l3, dx, dy, m4, l4, i4x, i4y, i4z, g }
}

/// The generated mass matrix equals the corrected form (see `corrected_terms`) to 1e-12, at random assembled states,
/// for every parameter set of both models.
#[test]
fn mass_matrix_matches_corrected_form() {
    for_bar_states(500, |name, p, s| {
        let c = corrected_terms(&FourBar::from(p), &kin(&FourBar::from(p), &s.q));
        assert_matrix_close(&bar::mass_matrix(p, &s.q), &c.m(), TOL, &format!("{name}: M at {:?}", s.q));
    });
    for_full_states(510, |name, p, s| {
        let c = corrected_terms(&FourBar::from(p), &kin(&FourBar::from(p), &s.q));
        assert_matrix_close(&full::mass_matrix(p, &s.q), &c.m(), TOL, &format!("{name} (full): M at {:?}", s.q));
    });
}

/// The generated bias vector equals the velocity terms of the corrected form to 1e-12 of the magnitude of its terms.
#[test]
fn bias_matches_corrected_form() {
    for_bar_states(600, |name, p, s| {
        let c = corrected_terms(&FourBar::from(p), &kin(&FourBar::from(p), &s.q));
        let what = format!("{name}: h at {s:?}");
        assert_vector_close(&bar::bias(p, &s.q, &s.qd), &c.h(&s.qd), TOL, &c.h_scale(&s.qd), &what);
    });
    for_full_states(610, |name, p, s| {
        let c = corrected_terms(&FourBar::from(p), &kin(&FourBar::from(p), &s.q));
        let what = format!("{name} (full): h at {s:?}");
        assert_vector_close(&full::bias(p, &s.q, &s.qd), &c.h(&s.qd), TOL, &c.h_scale(&s.qd), &what);
    });
}

/// The generated gravity vector equals the terms with g of the corrected form to 1e-12 of the magnitude of its terms.
#[test]
fn gravity_matches_corrected_form() {
    for_bar_states(700, |name, p, s| {
        let c = corrected_terms(&FourBar::from(p), &kin(&FourBar::from(p), &s.q));
        let what = format!("{name}: g at {:?}", s.q);
        assert_vector_close(&bar::gravity(p, &s.q), &c.g(), TOL, &c.g_scale(), &what);
    });
    for_full_states(710, |name, p, s| {
        let c = corrected_terms(&FourBar::from(p), &kin(&FourBar::from(p), &s.q));
        let what = format!("{name} (full): g at {:?}", s.q);
        assert_vector_close(&full::gravity(p, &s.q), &c.g(), TOL, &c.g_scale(), &what);
    });
}

/// The generated inverse dynamics equals the left-hand sides of the corrected form, and so do the generated
/// M qdd + h + g; the generated energies equal the corrected T (from the printed velocities) and V.
#[test]
fn inverse_dynamics_and_energies_match_corrected_form() {
    for_bar_states(800, |name, p, s| {
        let fb = FourBar::from(p);
        let k = kin(&fb, &s.q);
        let c = corrected_terms(&fb, &k);
        let (lhs, scale) = (c.lhs(&s.qd, &s.qdd), c.lhs_scale(&s.qd, &s.qdd));
        let what = |x: &str| format!("{name}: {x} at {s:?}");
        assert_vector_close(&bar::inverse_dynamics(p, &s.q, &s.qd, &s.qdd), &lhs, TOL, &scale, &what("tau"));
        let sum = bar::mass_matrix(p, &s.q) * s.qdd + bar::bias(p, &s.q, &s.qd) + bar::gravity(p, &s.q);
        assert_vector_close(&sum, &lhs, TOL, &scale, &what("M qdd + h + g"));
        let t = kinetic_energy_from_printed_velocities(&fb, &k, &s.qd);
        assert_close(bar::kinetic_energy(p, &s.q, &s.qd), t, TOL, 0.0, &what("T"));
        let v = potential_energy(&fb, &s.q);
        assert_close(bar::potential_energy(p, &s.q), v, TOL, p.g * p.m4 * p.l4, &what("V"));
    });
    for_full_states(810, |name, p, s| {
        let fb = FourBar::from(p);
        let k = kin(&fb, &s.q);
        let c = corrected_terms(&fb, &k);
        let (lhs, scale) = (c.lhs(&s.qd, &s.qdd), c.lhs_scale(&s.qd, &s.qdd));
        let what = |x: &str| format!("{name} (full): {x} at {s:?}");
        assert_vector_close(&full::inverse_dynamics(p, &s.q, &s.qd, &s.qdd), &lhs, TOL, &scale, &what("tau"));
        let t = kinetic_energy_from_printed_velocities(&fb, &k, &s.qd);
        assert_close(full::kinetic_energy(p, &s.q, &s.qd), t, TOL, 0.0, &what("T"));
        let v = potential_energy(&fb, &s.q);
        assert_close(full::potential_energy(p, &s.q), v, TOL, p.g * p.m4 * p.l4, &what("V"));
    });
}

/// With the five errata corrected, the printed final closed form of Sec. 4.3 equals the generated exo_four_bar to
/// 1e-12 (M, h, g and inverse dynamics) at random assembled states; and every one of the five corrections is needed:
/// leaving any single one out makes the equations differ from the generated ones by more than 1e-3 of their terms at
/// most states.
#[test]
fn printed_form_with_the_five_corrections_equals_generated() {
    let mut margins: Vec<Margin> = ERRATA.iter().map(|_| Margin::default()).collect();
    for_bar_states(900, |name, p, s| {
        let fb = FourBar::from(p);
        let k = kin(&fb, &s.q);
        let t = printed_with_corrections(&fb, &k, &ERRATA);
        let what = |x: &str| format!("{name}: {x} at {s:?}");
        assert_matrix_close(&bar::mass_matrix(p, &s.q), &t.m(), TOL, &what("M"));
        assert_vector_close(&bar::bias(p, &s.q, &s.qd), &t.h(&s.qd), TOL, &t.h_scale(&s.qd), &what("h"));
        assert_vector_close(&bar::gravity(p, &s.q), &t.g(), TOL, &t.g_scale(), &what("g"));
        let tau = bar::inverse_dynamics(p, &s.q, &s.qd, &s.qdd);
        assert_vector_close(&tau, &t.lhs(&s.qd, &s.qdd), TOL, &t.lhs_scale(&s.qd, &s.qdd), &what("tau"));

        for (i, left_out) in ERRATA.iter().enumerate() {
            let partial: Vec<Erratum> = ERRATA.iter().copied().filter(|e| e != left_out).collect();
            let t = printed_with_corrections(&fb, &k, &partial);
            let scale = t.lhs_scale(&s.qd, &s.qdd);
            let lhs = t.lhs(&s.qd, &s.qdd);
            let d = (0..2).map(|j| relative_difference(lhs[j], tau[j], scale[j])).fold(0.0, f64::max);
            margins[i].push(d);
        }
    });
    for (m, e) in margins.iter_mut().zip(ERRATA) {
        m.assert_clear(1e-3, 1e-2, &format!("left-hand side without the correction {e:?}"));
    }
}

/// Every printed term that is not one of the five errata equals the corresponding corrected term to 1e-12: M11's
/// `m1 L1^2 + I1` (link 1) and `(I3/L3^2 + m3) L1^2 D3^2` (link 3); link 3's velocity term
/// `(I3/L3^2 + m3) L1^2 D3^2 (c21/s21 (L1/L2 D2 - 1) + c23/s23 (L1/L3 D3 - L1/L2 D2))`, which is
/// (m3 L3^2 + I3) r3 r3' written out; the terms with g of link 1 `g m1 L1 c1`, of link 3 `g m3 L1 D3 c3` and of the
/// coupler `g m2 L1 (2 c3 D3 + c2 D2)`; M22 = `m4 L4^2 + I4x`; and g4 = `g m4 L4 c3 s4`. (The coupler has no
/// velocity terms, since it only weighs.)
#[test]
fn printed_terms_other_than_the_errata_are_right() {
    for_bar_states(1000, |name, p, s| {
        let fb = FourBar::from(p);
        let k = kin(&fb, &s.q);
        let (pr, co) = (printed_terms(&fb, &k), corrected_terms(&fb, &k));
        let what = |x: &str| format!("{name}: printed {x} at {:?}", s.q);
        assert_close(pr.m11_link1, co.m11_link1, TOL, 0.0, &what("M11 of link 1"));
        assert_close(pr.m11_link3, co.m11_link3, TOL, 0.0, &what("M11 of link 3"));
        assert_eq!((pr.m11_coupler, co.m11_coupler, pr.h1_v11_coupler, co.h1_v11_coupler), (0.0, 0.0, 0.0, 0.0));
        // The printed link-3 term has 1/s_{2-1} where Delta3^2 has s_{2-1}^2, so it is regular, but it is computed
        // from a quotient; the scale is the magnitude of its two parts.
        let parts = (fb.i3 / (fb.l3 * fb.l3) + fb.m3) * fb.l1 * fb.l1 * k.d3 * k.d3;
        let scale = parts * ((k.c21 / k.s21 * (k.r2 - 1.0)).abs() + (k.c23 / k.s23 * (k.r3 - k.r2)).abs());
        assert_close(pr.h1_v11_link3, co.h1_v11_link3, TOL, scale, &what("qd1^2 term of link 3"));
        assert_close(pr.g1_link1, co.g1_link1, TOL, 0.0, &what("g term of link 1"));
        assert_close(pr.g1_link3, co.g1_link3, TOL, 0.0, &what("g term of link 3"));
        let coupler_scale = fb.g * fb.m2 * fb.l1 * (2.0 * (k.c3 * k.d3).abs() + (k.c2 * k.d2).abs());
        assert_close(pr.g1_coupler, co.g1_coupler, TOL, coupler_scale, &what("g term of the coupler"));
        assert_close(pr.m22, co.m22, TOL, 0.0, &what("M22"));
        assert_close(pr.g4, co.g4, TOL, 0.0, &what("g4"));
    });
}

/// Erratum M11Leg: the printed M11 is not 2 T / qd1^2 of the paper's own printed velocities.
///
/// Printed: M11 = m1 L1^2 + I1 + (I3/L3^2 + m3) L1^2 D3^2 + m4 L4^2 c4^2 + I4y s4^2 + I4z c4^2.
/// Corrected: the leg's part is (L1/L3 D3)^2 (m4 L4^2 c4^2 + I4y s4^2 + I4z c4^2), because the leg turns with link 3
/// (4w4 = [qd4, qd3 s4, qd3 c4], 4vG4 = L4 [qd3 c4, 0, -qd4]) and qd3 = qd1 (L1/L3) D3; with L1 = L3 and D3 = 1
/// (Sec. 4.2) the factor is 1, which is presumably how it was lost. The generated M11 equals 2 T / qd1^2 to 1e-12,
/// the printed one is off by (1 - r3^2) times the leg's part.
#[test]
fn erratum_m11_leg_terms_lack_the_ratio_squared() {
    let mut margin = Margin::default();
    for_bar_states(1100, |name, p, s| {
        let fb = FourBar::from(p);
        let k = kin(&fb, &s.q);
        let truth = m11_from_printed_velocities(&fb, &k);
        assert_close(bar::mass_matrix(p, &s.q)[(0, 0)], truth, TOL, 0.0, &format!("{name}: generated M11"));
        margin.push(relative_difference(printed_terms(&fb, &k).m11(), truth, 0.0));
        let corrected = printed_with_corrections(&fb, &k, &[Erratum::M11Leg]).m11();
        assert_close(corrected, truth, TOL, 0.0, &format!("{name}: printed M11 with the leg's r3^2"));
    });
    margin.assert_clear(0.05, 0.5, "M11 (printed leg terms without (L1/L3 D3)^2)");
}

/// Erratum H1LegVelocitySquared: the qd1^2 term of the first equation must be 1/2 dM11/dq1 along the loop
/// (Lagrange, since M12 = 0 and M22 is constant), with M11 = 2 T / qd1^2 of the printed velocities, differentiated by
/// central differences with the closure re-solved (step 1e-6).
///
/// Printed: only link 3's term (I3/L3^2 + m3) L1^2 D3^2 (...) = (m3 L3^2 + I3) r3 r3'.
/// Corrected: plus the leg's (L1/L3)^2 D3 D3' (m4 L4^2 c4^2 + I4y s4^2 + I4z c4^2) = r3 r3' K, i.e. the printed
/// bracket multiplied by (I3/L3^2 + m3 + (m4 L4^2 c4^2 + I4y s4^2 + I4z c4^2)/L3^2) L1^2 D3^2. The generated h1
/// matches 1/2 dM11/dq1 to 1e-7; the printed one is off by the leg's share, which dominates (m4 L4^2 >> m3 L3^2).
#[test]
fn erratum_h1_lacks_the_leg_velocity_squared_term() {
    let e = 1e-6;
    let mut margin = Margin::default();
    for_bar_states(1200, |name, p, s| {
        let fb = FourBar::from(p);
        let q = s.q;
        let at = |q1: f64| bar::solve_closure(p, &Vector2::new(q1, q[3]), &q).expect("closure");
        let m11 = |q: &Vector4<f64>| m11_from_printed_velocities(&fb, &kin(&fb, q));
        let truth = 0.5 * (m11(&at(q[0] + e)) - m11(&at(q[0] - e))) / (2.0 * e);
        // The qd1^2 coefficient of the generated h1: h1 at qd = [1, 0].
        let generated = bar::bias(p, &q, &Vector2::new(1.0, 0.0))[0];
        let scale = m11(&q);
        assert_close(generated, truth, 1e-7, scale, &format!("{name}: generated qd1^2 term of h1 at {q:?}"));
        let t = printed_terms(&fb, &kin(&fb, &q));
        let printed = t.h1_v11_link3 + t.h1_v11_coupler + t.h1_v11_leg;
        margin.push(relative_difference(printed, truth, 1e-6 * scale));
    });
    margin.assert_clear(0.5, 0.9, "qd1^2 term of h1 (leg's r3 r3' K missing)");
}

/// Erratum H1LegQd1Qd4: the qd1 qd4 term of the first equation must be dM11/dq4 (Lagrange: d/dt of
/// dT/dqd1 = M11 qd1 contributes dM11/dq4 qd4 qd1, and dT/dq1 has no qd4), with M11 = 2 T / qd1^2 of the printed
/// velocities differentiated by central differences in q4 (step 1e-6).
///
/// Printed: (1 + L1/L3 D3) (I4y - I4z - m4 L4^2) c4 s4.
/// Corrected: 2 (L1/L3 D3)^2 (I4y - I4z - m4 L4^2) c4 s4. Both are 2 (...) for L1 = L3 and D3 = 1 (Sec. 4.2).
#[test]
fn erratum_h1_qd1_qd4_factor_is_two_r3_squared() {
    let e = 1e-6;
    let mut margin = Margin::default();
    for_bar_states(1300, |name, p, s| {
        let fb = FourBar::from(p);
        let q = s.q;
        let m11 = |q: &Vector4<f64>| m11_from_printed_velocities(&fb, &kin(&fb, q));
        let dq4 = Vector4::ith(3, e);
        let truth = (m11(&(q + dq4)) - m11(&(q - dq4))) / (2.0 * e);
        // The qd1 qd4 coefficient of the generated h1, from h1 at qd = [1, 1] and [1, -1].
        let generated =
            0.5 * (bar::bias(p, &q, &Vector2::new(1.0, 1.0)) - bar::bias(p, &q, &Vector2::new(1.0, -1.0)))[0];
        let scale = m11(&q);
        assert_close(generated, truth, 1e-7, scale, &format!("{name}: generated qd1 qd4 term of h1 at {q:?}"));
        margin.push(relative_difference(printed_terms(&fb, &kin(&fb, &q)).h1_leg_v14, truth, 1e-6 * scale));
    });
    margin.assert_clear(0.05, 0.5, "qd1 qd4 term of h1 ((1 + r3) instead of 2 r3^2)");
}

/// Erratum H4: the qd1^2 term of the second equation must be -1/2 dM11/dq4 (Lagrange: dT/dq4 = 1/2 dM11/dq4 qd1^2),
/// with M11 = 2 T / qd1^2 of the printed velocities differentiated by central differences in q4 (step 1e-6).
///
/// Printed: (m4 L4^2 + (I4z - I4y) L1/L3 D3) c4 s4 L1/L3 D3 = (m4 L4^2 r3 + (I4z - I4y) r3^2) c4 s4.
/// Corrected: (m4 L4^2 + I4z - I4y) c4 s4 (L1/L3 D3)^2: the leg's mass term needs r3^2 like its inertia terms.
#[test]
fn erratum_h4_mass_term_needs_the_ratio_squared() {
    let e = 1e-6;
    let mut margin = Margin::default();
    for_bar_states(1400, |name, p, s| {
        let fb = FourBar::from(p);
        let q = s.q;
        let m11 = |q: &Vector4<f64>| m11_from_printed_velocities(&fb, &kin(&fb, q));
        let dq4 = Vector4::ith(3, e);
        let truth = -0.5 * (m11(&(q + dq4)) - m11(&(q - dq4))) / (2.0 * e);
        let generated = bar::bias(p, &q, &Vector2::new(1.0, 0.0))[1];
        let scale = m11(&q);
        assert_close(generated, truth, 1e-7, scale, &format!("{name}: generated qd1^2 term of h4 at {q:?}"));
        margin.push(relative_difference(printed_terms(&fb, &kin(&fb, &q)).h4_v11, truth, 1e-6 * scale));
    });
    margin.assert_clear(0.05, 0.3, "qd1^2 term of h4 (m4 L4^2 r3 instead of m4 L4^2 r3^2)");
}

/// Erratum G1Leg: the printed gravity vector is not the gradient of any potential along the
/// loop, and not the gradient of the potential of the heights.
///
/// Printed: g1 ends with g m4 L4 s3 c4. Corrected: g m4 L4 s3 c4 (L1/L3) D3 = dV/dq3 dq3/dq1 with the leg's
/// V = -m4 g L4 c3 c4. A gradient has equal mixed derivatives, dg1/dq4 = dg4/dq1 (along the loop); the printed g1
/// gives dg1/dq4 = -g m4 L4 s3 s4 while g4 = g m4 L4 c3 s4 gives dg4/dq1 = -g m4 L4 s3 s4 r3. Both sides are
/// evaluated here by central differences (step 1e-6, closure re-solved), and g1 against dV/dq1 of the heights.
#[test]
fn erratum_g1_leg_term_lacks_the_ratio() {
    let e = 1e-6;
    let (mut curl, mut gradient) = (Margin::default(), Margin::default());
    for_bar_states(1500, |name, p, s| {
        let fb = FourBar::from(p);
        let q = s.q;
        let at = |q1: f64| bar::solve_closure(p, &Vector2::new(q1, q[3]), &q).expect("closure");
        let (qp, qm) = (at(q[0] + e), at(q[0] - e));
        let dq4 = Vector4::ith(3, e);
        let scale = fb.g * fb.m4 * fb.l4;
        let dv_dq1 = (potential_energy(&fb, &qp) - potential_energy(&fb, &qm)) / (2.0 * e);
        // Returns g1, dg1/dq4 and dg4/dq1 of a gravity vector.
        let derivatives = |g: &dyn Fn(&Vector4<f64>) -> Vector2<f64>| {
            let dg1_dq4 = (g(&(q + dq4))[0] - g(&(q - dq4))[0]) / (2.0 * e);
            let dg4_dq1 = (g(&qp)[1] - g(&qm)[1]) / (2.0 * e);
            (g(&q)[0], dg1_dq4, dg4_dq1)
        };
        let what = |x: &str| format!("{name}: {x} at {q:?}");
        let (g1, dg1_dq4, dg4_dq1) = derivatives(&|q| bar::gravity(p, q));
        assert_close(dg1_dq4, dg4_dq1, 1e-7, scale, &what("generated dg1/dq4 vs dg4/dq1"));
        assert_close(g1, dv_dq1, 1e-7, scale, &what("generated g1 vs dV/dq1"));
        let (g1, dg1_dq4, dg4_dq1) = derivatives(&|q| printed_terms(&fb, &kin(&fb, q)).g());
        curl.push(relative_difference(dg1_dq4, dg4_dq1, 1e-6 * scale));
        gradient.push(relative_difference(g1, dv_dq1, 1e-6 * scale));
    });
    curl.assert_clear(0.05, 0.5, "printed dg1/dq4 vs dg4/dq1 (not a gradient)");
    gradient.assert_clear(0.05, 0.5, "printed g1 vs dV/dq1");
}

/// Returns the total energy T + V of the corrected form (= of the printed velocities and the heights).
fn corrected_energy(fb: &FourBar, q: &Vector4<f64>, qd: &Vector2<f64>) -> f64 {
    kinetic_energy_from_printed_velocities(fb, &kin(fb, q), qd) + potential_energy(fb, q)
}

/// Integrates free motion (tau = 0) of the state x = [q1, q4, qd1, qd4] with classic RK4, solving the closure at
/// every evaluation from the previous configuration, with the accelerations given by `qdd(q, qd)`. Returns the
/// largest |E - E0| of the corrected energy and the largest |qd|.
fn free_motion_drift(
    p: &bar::Params,
    seconds: f64,
    dt: f64,
    qdd: impl Fn(&Vector4<f64>, &Vector2<f64>) -> Vector2<f64>,
) -> (f64, f64) {
    let fb = FourBar::from(p);
    let mut x = Vector4::new(5f64.to_radians(), 15f64.to_radians(), 0.0, 0.0);
    let mut q = assembled_bar(p, x[0], x[1]);
    let e0 = corrected_energy(&fb, &q, &Vector2::zeros());
    let (mut drift, mut speed) = (0f64, 0f64);
    let steps = (seconds / dt).round() as usize;
    for _ in 0..steps {
        x = rk4_step(&x, dt, |x| {
            q = bar::solve_closure(p, &Vector2::new(x[0], x[1]), &q).expect("closure along the motion");
            let qd = Vector2::new(x[2], x[3]);
            let a = qdd(&q, &qd);
            Vector4::new(x[2], x[3], a[0], a[1])
        });
        q = bar::solve_closure(p, &Vector2::new(x[0], x[1]), &q).expect("closure along the motion");
        let qd = Vector2::new(x[2], x[3]);
        drift = drift.max((corrected_energy(&fb, &q, &qd) - e0).abs());
        speed = speed.max(qd.amax());
    }
    (drift, speed)
}

/// All errata together: integrated in free motion from the initial state of Sec. 5.2 (q1 = 5 deg, q4 = 15 deg, at rest,
/// tau = 0) for 5 s with RK4 and dt = 1e-3, the printed equations change the energy T + V (of the printed velocities
/// and of the heights) by more than 1e-2 J, while the generated equations, and the printed form with the five
/// corrections, keep it within 1e-10 J. The drifts are printed.
///
/// RK4 changes the energy of an oscillation by about (omega dt)^6 / 72 of it per step: with omega dt = 4.3e-3 and a
/// swing energy of 1.5 J that is 1.3e-16 J per step, 7e-13 J over the 5000 steps, which is what the correct forms
/// show, so 1e-10 J leaves a wide margin. The printed system is not even conservative, since its g is not a gradient
/// (see erratum_g1_leg_term_lacks_the_ratio), so it conserves no energy of any form; its drift of about 3e-2 J is
/// 2 % of the swing energy.
#[test]
fn printed_form_does_not_conserve_energy_in_free_motion() {
    let (seconds, dt) = (5.0, 1e-3);
    for (name, p) in bar::PARAMETER_SETS.iter() {
        let fb = FourBar::from(p);
        let solve = |t: &Terms, qd: &Vector2<f64>| {
            let rhs = -t.h(qd) - t.g();
            Vector2::new(rhs[0] / t.m11(), rhs[1] / t.m22)
        };
        let (generated, speed) = free_motion_drift(p, seconds, dt, |q, qd| {
            bar::forward_dynamics(p, q, qd, &Vector2::zeros()).expect("forward dynamics")
        });
        let (printed, _) = free_motion_drift(p, seconds, dt, |q, qd| solve(&printed_terms(&fb, &kin(&fb, q)), qd));
        let (fixed, _) =
            free_motion_drift(p, seconds, dt, |q, qd| solve(&printed_with_corrections(&fb, &kin(&fb, q), &ERRATA), qd));
        eprintln!(
            "{name}: energy drift over {seconds} s (dt = {dt}): generated {generated:.3e} J, printed {printed:.3e} J, \
             printed with the five corrections {fixed:.3e} J"
        );
        assert!(speed > 0.3, "{name}: the leg hardly moved (max speed {speed} rad/s)");
        assert!(generated < 1e-10, "{name}: generated drift {generated:e} J");
        assert!(fixed < 1e-10, "{name}: corrected printed drift {fixed:e} J");
        assert!(printed > 1e-2, "{name}: printed drift only {printed:e} J");
    }
}

/// Reduction to the parallelogram (Sec. 4.3, first step): with L3 = L1, dx = 0 and dy = -2 L2, exo_four_bar at
/// q = [q1, pi/2, q1, q4] (assembled: the coupler stands vertical and translates) has the same M, h and g as
/// exo_parallel_coupler at [q1, q4] with the same m1, I1, m2, m3, I3, L1, m4, L4, I4x, I4y, I4z and g, to 1e-12,
/// the same T and B, a V lower by the constant g L2 (2 m3 + m2) (link 3's pivot is 2 L2 lower and the coupler's
/// centre L2 below the end of link 1), and the dependent rates qd2 = 0, qd3 = qd1 (Delta2 = 0, Delta3 = 1).
#[test]
fn parallelogram_reduces_to_exo_parallel_coupler() {
    for (k, (name, pp)) in parallel::PARAMETER_SETS.iter().enumerate() {
        let l2 = bar::PARAMETER_SETS[k].1.l2;
        let parallel::Params { m1, i1, m3, i3, l1, m2, m4, l4, i4x, i4y, i4z, g } = *pp;
        let p = bar::Params { m1, i1, m3, i3, l1, m2, l2, l3: l1, dx: 0.0, dy: -2.0 * l2, m4, l4, i4x, i4y, i4z, g };
        let mut rng = SplitMix64::new(1600 + k as u64);
        for _ in 0..STATES_PER_SET {
            let (q1, q4) = (rng.uniform(ANGLE_RANGE.0, ANGLE_RANGE.1), rng.uniform(ANGLE_RANGE.0, ANGLE_RANGE.1));
            let qd = rng.vector::<2>(VELOCITY_RANGE.0, VELOCITY_RANGE.1);
            let q = Vector4::new(q1, PI / 2.0, q1, q4);
            let qp = Vector2::new(q1, q4);
            let what = |x: &str| format!("{name}: {x} at {q:?}");
            assert!(bar::constraint_residual(&p, &q).amax() <= 1e-15, "{}", what("residual"));
            let solved = bar::solve_closure(&p, &qp, &q).expect("closure of the parallelogram");
            // The parallelogram folds (sin(q2 - q3) = 0) at q1 = +-pi/2, where the closure amplifies rounding.
            assert!((solved - q).amax() <= 1e-12, "{}: {solved:?}", what("solve_closure"));

            let m = bar::mass_matrix(&p, &q);
            assert_matrix_close(&m, &parallel::mass_matrix(pp, &qp), TOL, &what("M"));
            let (h, hp) = (bar::bias(&p, &q, &qd), parallel::bias(pp, &qp, &qd));
            assert_vector_close(&h, &hp, TOL, &(h.abs() + hp.abs()), &what("h"));
            let (gb, gp) = (bar::gravity(&p, &q), parallel::gravity(pp, &qp));
            assert_vector_close(&gb, &gp, TOL, &(gb.abs() + gp.abs()), &what("g"));
            assert_eq!(bar::input_matrix(&p, &q), parallel::input_matrix(pp, &qp), "{}", what("B"));
            let t = bar::kinetic_energy(&p, &q, &qd);
            assert_close(t, parallel::kinetic_energy(pp, &qp, &qd), TOL, 0.0, &what("T"));
            let (vb, vp) = (bar::potential_energy(&p, &q), parallel::potential_energy(pp, &qp));
            assert_close(vb - vp, -g * l2 * (2.0 * m3 + m2), TOL, vb.abs() + vp.abs(), &what("V difference"));

            let rates = bar::dependent_velocities(&p, &q, &qd);
            assert!(rates[0].abs() <= 1e-15 * qd[0].abs(), "{}: qd2 = {}", what("rates"), rates[0]);
            assert_close(rates[1], qd[0], TOL, 0.0, &what("qd3"));
        }
    }
}
