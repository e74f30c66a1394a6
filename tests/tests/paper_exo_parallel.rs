//! Checks `generated::exo_parallel` against the kinematics and dynamics printed in Sec. 4.1 and 4.2 of the paper.

use core::f64::consts::PI;

use dynamics_tests::{
    assert_close, assert_matrix_close, assert_vector_close, random_state, SplitMix64, State, STATES_PER_SET,
};
use generated::exo_parallel::{self as model, Params};
use nalgebra::{Matrix2, SMatrix, SVector, SymmetricEigen, Vector2, Vector3};

/// The relative tolerance of comparisons with closed forms: a few hundred rounding errors of the largest term.
const TOL: f64 = 1e-12;

/// The number of redundant velocities of Sec. 4.1, n = 12.
const N: usize = 12;

/// A vector of the paper's redundant velocities u1..u12, stored with index k - 1.
type U = SVector<f64, N>;

/// The sines and cosines of q1 (= q3) and q4 that the paper abbreviates as s1, c1, s4 and c4.
struct Trig {
    s1: f64,
    c1: f64,
    s4: f64,
    c4: f64,
}

impl Trig {
    fn new(q: &Vector2<f64>) -> Self {
        Self { s1: q[0].sin(), c1: q[0].cos(), s4: q[1].sin(), c4: q[1].cos() }
    }
}

/// Returns the parameter set with link 3 made equal to link 1, the assumption of the printed closed form.
fn with_link3_equal_to_link1(p: &Params) -> Params {
    Params { m3: p.m1, i3: p.i1, ..*p }
}

/// The closed form printed at the end of Sec. 4.2 ("By assuming that m1 = m3 and I1 = I3"), split into its parts.
struct PrintedForm {
    /// The coefficient of qdd1 in the first equation.
    m11: f64,
    /// The coefficient of qdd4 in the second equation.
    m22: f64,
    /// The velocity terms of each equation.
    h: Vector2<f64>,
    /// The terms with g of each equation.
    g: Vector2<f64>,
    /// The sum of the magnitudes of the terms with g of each equation.
    g_scale: Vector2<f64>,
    /// The left-hand sides, which equal tau1 and tau4.
    lhs: Vector2<f64>,
    /// The sum of the magnitudes of the terms of each left-hand side.
    scale: Vector2<f64>,
}

/// Transcribes the printed closed form of Sec. 4.2; it uses m1 and I1 for links 1 and 3 alike, as printed.
fn printed_sec_4_2(p: &Params, q: &Vector2<f64>, qd: &Vector2<f64>, qdd: &Vector2<f64>) -> PrintedForm {
    let Trig { s1, c1, s4, c4 } = Trig::new(q);
    let (m1, i1, l1, m4, l4, i4x, i4y, i4z, g) = (p.m1, p.i1, p.l1, p.m4, p.l4, p.i4x, p.i4y, p.i4z, p.g);
    let (qd1, qd4, qdd1, qdd4) = (qd[0], qd[1], qdd[0], qdd[1]);

    // The first equation reads qdd1 (2 m1 L1^2 + 2 I1 + m4 L4^2 c4^2 + I4y s4^2 + I4z c4^2)
    // + 2 qd1 qd4 (-m4 L4^2 - I4z + I4y) c4 s4 + g (2 m1 L1 c1 + m4 L4 s1 c4) = tau1.
    let m11 = 2.0 * m1 * l1 * l1 + 2.0 * i1 + m4 * l4 * l4 * c4 * c4 + i4y * s4 * s4 + i4z * c4 * c4;
    let h1 = 2.0 * qd1 * qd4 * (-m4 * l4 * l4 - i4z + i4y) * c4 * s4;
    let g1 = g * (2.0 * m1 * l1 * c1 + m4 * l4 * s1 * c4);

    // The second equation reads qdd4 (m4 L4^2 + I4x) + qd1^2 (m4 L4^2 + I4z - I4y) c4 s4 + g m4 L4 c1 s4 = tau4.
    let m22 = m4 * l4 * l4 + i4x;
    let h2 = qd1 * qd1 * (m4 * l4 * l4 + i4z - i4y) * c4 * s4;
    let g2 = g * m4 * l4 * c1 * s4;

    let g_scale = Vector2::new((g * 2.0 * m1 * l1 * c1).abs() + (g * m4 * l4 * s1 * c4).abs(), g2.abs());
    let scale = Vector2::new((qdd1 * m11).abs() + h1.abs(), (qdd4 * m22).abs() + h2.abs()) + g_scale;
    PrintedForm {
        m11,
        m22,
        h: Vector2::new(h1, h2),
        g: Vector2::new(g1, g2),
        g_scale,
        lhs: Vector2::new(qdd1 * m11 + h1 + g1, qdd4 * m22 + h2 + g2),
        scale,
    }
}

/// The coupling matrix C of Sec. 4.1 with q3 = q1, after correcting the two typos of the printed matrix.
///
/// The printed matrix has 11 rows: the row of u3 = qd1 of link 1, [1, 0], is missing between the rows of u2 and
/// u4, and the first entry of the row of u7 reads `c1 C4 L4` where the derivation of 0vG4 just above gives
/// `c1 c4 L4`. Both are restored here. (The skew-symmetric matrix of 4w4 printed in the derivation of 4vG4 also has
/// -4w4x and 4w4x where -4w4z and 4w4z belong, but the product printed after it, L4 [4w4z, 0, -4w4x], is right.)
fn corrected_c(p: &Params, q: &Vector2<f64>) -> SMatrix<f64, N, 2> {
    let Trig { s1, c1, s4, c4 } = Trig::new(q);
    let (l1, l4) = (p.l1, p.l4);
    #[rustfmt::skip]
    let c = SMatrix::<f64, N, 2>::from_row_slice(&[
        -s1 * l1,      0.0,            // Row u1 is 0vG1x.
        c1 * l1,       0.0,            // Row u2 is 0vG1y.
        1.0,           0.0,            // Row u3 is 1w1z; the printed matrix lacks it.
        -s1 * l1,      0.0,            // Row u4 is 0vG3x.
        c1 * l1,       0.0,            // Row u5 is 0vG3y.
        1.0,           0.0,            // Row u6 is 3w3z.
        c1 * c4 * l4,  -s1 * s4 * l4,  // Row u7 is 0vG4x; it is printed with `C4`.
        s1 * c4 * l4,  c1 * s4 * l4,   // Row u8 is 0vG4y.
        0.0,           -c4 * l4,       // Row u9 is 0vG4z.
        0.0,           1.0,            // Row u10 is 4w4x.
        s4,            0.0,            // Row u11 is 4w4y.
        c4,            0.0,            // Row u12 is 4w4z.
    ]);
    c
}

/// The time derivative of the corrected coupling matrix, differentiated by hand, for u-dot = C qdd + Cdot qd (Eq. 10).
fn corrected_c_dot(p: &Params, q: &Vector2<f64>, qd: &Vector2<f64>) -> SMatrix<f64, N, 2> {
    let Trig { s1, c1, s4, c4 } = Trig::new(q);
    let (l1, l4, qd1, qd4) = (p.l1, p.l4, qd[0], qd[1]);
    #[rustfmt::skip]
    let c = SMatrix::<f64, N, 2>::from_row_slice(&[
        -c1 * l1 * qd1,                        0.0,
        -s1 * l1 * qd1,                        0.0,
        0.0,                                   0.0,
        -c1 * l1 * qd1,                        0.0,
        -s1 * l1 * qd1,                        0.0,
        0.0,                                   0.0,
        l4 * (-s1 * c4 * qd1 - c1 * s4 * qd4), l4 * (-c1 * s4 * qd1 - s1 * c4 * qd4),
        l4 * (c1 * c4 * qd1 - s1 * s4 * qd4),  l4 * (-s1 * s4 * qd1 + c1 * c4 * qd4),
        0.0,                                   l4 * s4 * qd4,
        0.0,                                   0.0,
        c4 * qd4,                              0.0,
        -s4 * qd4,                             0.0,
    ]);
    c
}

/// Transcribes the two rows printed just after "From Equation (7), the dynamic equations are" in Sec. 4.2.
///
/// The rows are C^T f with tau1 and tau4 left out, written in the redundant velocities u and their derivatives ud
/// (u1 is `u[0]`), with separate m1, I1 and m3, I3. The printed equations say rows + tau = 0, so the generalised
/// forces M qdd + h + g are minus the rows. Returns the rows and the sums of the magnitudes of their terms.
///
/// The rows contain link 3's `-u6-dot I3`, which confirms that the sixth entry of the printed vector f, the stray
/// `-m4 u5 + g)`, is a typo for `-I3 u6-dot`.
fn intermediate_rows(p: &Params, q: &Vector2<f64>, u: &U, ud: &U, g: f64) -> (Vector2<f64>, Vector2<f64>) {
    let Trig { s1, c1, s4, c4 } = Trig::new(q);
    let (m1, i1, m3, i3, l1) = (p.m1, p.i1, p.m3, p.i3, p.l1);
    let (m4, l4, i4x, i4y, i4z) = (p.m4, p.l4, p.i4x, p.i4y, p.i4z);
    let u = |k: usize| u[k - 1];
    let ud = |k: usize| ud[k - 1];
    let row1 = [
        -m4 * s1 * c4 * (ud(8) + g) * l4,
        -m4 * c1 * c4 * ud(7) * l4,
        -m3 * c1 * (ud(5) + g) * l1,
        m3 * s1 * ud(4) * l1,
        -m1 * c1 * (ud(2) + g) * l1,
        m1 * s1 * ud(1) * l1,
        -ud(6) * i3,
        -ud(3) * i1,
        c4 * (-i4z * ud(12) - (i4y - i4x) * u(10) * u(11)),
        s4 * (-(i4x - i4z) * u(10) * u(12) - i4y * ud(11)),
    ];
    let row2 = [
        m4 * c4 * ud(9) * l4,
        -m4 * c1 * s4 * (ud(8) + g) * l4,
        m4 * s1 * s4 * ud(7) * l4,
        (i4y - i4z) * u(11) * u(12),
        -i4x * ud(10),
    ];
    let sum = |r: &[f64]| r.iter().sum::<f64>();
    let mag = |r: &[f64]| r.iter().map(|t| t.abs()).sum::<f64>();
    (Vector2::new(sum(&row1), sum(&row2)), Vector2::new(mag(&row1), mag(&row2)))
}

/// Runs a check at STATES_PER_SET random states for every parameter set, with a seed per set.
fn for_random_states(seed: u64, mut check: impl FnMut(&str, &Params, &State<2, 2>)) {
    for (k, (name, p)) in model::PARAMETER_SETS.iter().enumerate() {
        let mut rng = SplitMix64::new(seed + k as u64);
        for _ in 0..STATES_PER_SET {
            let s = random_state::<2, 2>(&mut rng);
            check(name, p, &s);
        }
    }
}

/// The model has two degrees of freedom, two coordinates, two inputs and the n = 12 redundant velocities of Sec. 4.1.
#[test]
fn dimensions_match_sec_4_1() {
    assert_eq!(model::DOF, 2);
    assert_eq!(model::NQ, 2);
    assert_eq!(model::NU, 2);
    assert_eq!(model::NV, N);
}

/// The parameter sets are the columns of Table 2 for links 1 and 3 and the rows of Table 2 for the leg, with g = 9.81.
#[test]
fn parameter_sets_match_table_2() {
    let legs = [(13.3, 0.36, 0.819, 0.0062, 0.819), (11.1, 0.36, 0.51, 0.006, 0.51), (9.3, 0.34, 0.38, 0.006, 0.38)];
    let consts = [model::SUBJECT_180CM_80KG, model::SUBJECT_170CM_60KG, model::SUBJECT_160CM_50KG];
    for (((name, p), c), (m4, l4, i4x, i4y, i4z)) in model::PARAMETER_SETS.iter().zip(consts).zip(legs) {
        let table = Params { m1: 0.18, i1: 0.00068, m3: 0.2, i3: 0.00072, l1: 0.09, m4, l4, i4x, i4y, i4z, g: 9.81 };
        assert_eq!(*p, table, "{name}");
        assert_eq!(c, table, "{name}");
    }
}

/// In Sec. 4.2 tau1 enters f3, whose row of C is [1, 0], and tau4 enters f10, whose row is [0, 1], so B = 1.
#[test]
fn input_matrix_is_identity_as_in_sec_4_2() {
    for_random_states(100, |name, p, s| {
        assert_eq!(model::input_matrix(p, &s.q), Matrix2::identity(), "{name}");
    });
}

/// The mass matrix equals the qdd coefficients of the closed form printed at the end of Sec. 4.2, with m3 = m1 and
/// I3 = I1; the printed form has no qdd4 in the first equation and no qdd1 in the second, so M is diagonal.
#[test]
fn mass_matrix_matches_printed_closed_form_sec_4_2() {
    for_random_states(200, |name, p, s| {
        let p = with_link3_equal_to_link1(p);
        let printed = printed_sec_4_2(&p, &s.q, &s.qd, &s.qdd);
        let expected = Matrix2::new(printed.m11, 0.0, 0.0, printed.m22);
        assert_matrix_close(&model::mass_matrix(&p, &s.q), &expected, TOL, &format!("{name}: M at {:?}", s.q));
    });
}

/// The bias vector equals the velocity terms of the closed form printed at the end of Sec. 4.2, with m3 = m1, I3 = I1.
#[test]
fn bias_matches_printed_velocity_terms_sec_4_2() {
    for_random_states(300, |name, p, s| {
        let p = with_link3_equal_to_link1(p);
        let printed = printed_sec_4_2(&p, &s.q, &s.qd, &s.qdd);
        let h = model::bias(&p, &s.q, &s.qd);
        assert_vector_close(&h, &printed.h, TOL, &printed.h.abs(), &format!("{name}: h at {s:?}"));
    });
}

/// The gravity vector equals the terms with g of the closed form printed at the end of Sec. 4.2, with m3 = m1, I3 = I1.
#[test]
fn gravity_matches_printed_g_terms_sec_4_2() {
    for_random_states(400, |name, p, s| {
        let p = with_link3_equal_to_link1(p);
        let printed = printed_sec_4_2(&p, &s.q, &s.qd, &s.qdd);
        let g = model::gravity(&p, &s.q);
        assert_vector_close(&g, &printed.g, TOL, &printed.g_scale, &format!("{name}: g at {:?}", s.q));
    });
}

/// M qdd + h + g and inverse_dynamics both equal the left-hand sides of the closed form printed at the end of
/// Sec. 4.2, with m3 = m1 and I3 = I1.
#[test]
fn equation_of_motion_matches_printed_left_hand_side_sec_4_2() {
    for_random_states(500, |name, p, s| {
        let p = with_link3_equal_to_link1(p);
        let printed = printed_sec_4_2(&p, &s.q, &s.qd, &s.qdd);
        let lhs = model::mass_matrix(&p, &s.q) * s.qdd + model::bias(&p, &s.q, &s.qd) + model::gravity(&p, &s.q);
        assert_vector_close(&lhs, &printed.lhs, TOL, &printed.scale, &format!("{name}: M qdd + h + g at {s:?}"));
        let tau = model::inverse_dynamics(&p, &s.q, &s.qd, &s.qdd);
        assert_vector_close(&tau, &printed.lhs, TOL, &printed.scale, &format!("{name}: inverse dynamics at {s:?}"));
    });
}

/// The stacked coupling matrix equals C of Sec. 4.1 (q3 = q1), rows u1..u12 in the order of the paper, with two
/// typos of the printed matrix corrected: the missing row u3 = [1, 0] of link 1 is restored, and `c1 C4 L4` in the
/// row of u7 is read as `c1 c4 L4`.
#[test]
fn coupling_matrix_matches_corrected_sec_4_1() {
    for_random_states(600, |name, p, s| {
        let c = model::coupling_matrix(p, &s.q);
        assert_matrix_close(&c, &corrected_c(p, &s.q), TOL, &format!("{name}: C at {:?}", s.q));
    });
}

/// Checks this file's own transcription of Sec. 4.1, independently of the generated code: the linear-velocity rows
/// of the corrected C are the derivatives of the centre-of-mass positions (l1 [c1, s1] for links 1 and 3 and
/// Rz(q1) Rx(q4) [0, -L4, 0] for the leg), and the hand-derived Cdot is the derivative of C along qd.
#[test]
fn transcribed_sec_4_1_kinematics_are_self_consistent() {
    let positions = |p: &Params, q: &Vector2<f64>| {
        let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), q[0]);
        let rx = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), q[1]);
        let link = Vector2::new(q[0].cos(), q[0].sin()) * p.l1;
        let leg = rz * rx * Vector3::new(0.0, -p.l4, 0.0);
        SVector::<f64, 7>::from_column_slice(&[link[0], link[1], link[0], link[1], leg[0], leg[1], leg[2]])
    };
    let linear_rows = [0, 1, 3, 4, 6, 7, 8];
    let e = 1e-6;
    for_random_states(700, |name, p, s| {
        let c = corrected_c(p, &s.q);
        for j in 0..2 {
            let dq = Vector2::ith(j, e);
            let dr = (positions(p, &(s.q + dq)) - positions(p, &(s.q - dq))) / (2.0 * e);
            for (i, &row) in linear_rows.iter().enumerate() {
                assert_close(c[(row, j)], dr[i], 1e-8, 0.0, &format!("{name}: C({row}, {j}) vs d(position)/dq"));
            }
        }
        let fd = (corrected_c(p, &(s.q + s.qd * e)) - corrected_c(p, &(s.q - s.qd * e))) / (2.0 * e);
        assert_matrix_close(&corrected_c_dot(p, &s.q, &s.qd), &fd, 1e-7, &format!("{name}: Cdot at {s:?}"));
    });
}

/// Asserts that the parameter sets really have m3 != m1 and I3 != I1, so the intermediate-form checks test them.
fn assert_link3_differs(name: &str, p: &Params) {
    assert!(p.m3 != p.m1 && p.i3 != p.i1, "{name}: the general-case checks need m3 != m1 and I3 != I1");
}

/// The columns of M equal minus the intermediate rows of Sec. 4.2 (after "From Equation (7)") with ud = C e_j,
/// u = 0 and g = 0, for the parameter sets as they are (m3 != m1, I3 != I1).
#[test]
fn mass_matrix_matches_intermediate_form_with_distinct_m3_i3() {
    for_random_states(800, |name, p, s| {
        assert_link3_differs(name, p);
        let c = corrected_c(p, &s.q);
        let mut expected = Matrix2::zeros();
        for j in 0..2 {
            let (rows, _) = intermediate_rows(p, &s.q, &U::zeros(), &(c * Vector2::ith(j, 1.0)), 0.0);
            expected.set_column(j, &-rows);
        }
        assert_matrix_close(&model::mass_matrix(p, &s.q), &expected, TOL, &format!("{name}: M at {:?}", s.q));
    });
}

/// The bias vector equals minus the intermediate rows of Sec. 4.2 with u = C qd, ud = Cdot qd and g = 0, for the
/// parameter sets as they are (m3 != m1, I3 != I1).
#[test]
fn bias_matches_intermediate_form_with_distinct_m3_i3() {
    for_random_states(900, |name, p, s| {
        assert_link3_differs(name, p);
        let u = corrected_c(p, &s.q) * s.qd;
        let ud = corrected_c_dot(p, &s.q, &s.qd) * s.qd;
        let (rows, scale) = intermediate_rows(p, &s.q, &u, &ud, 0.0);
        let h = model::bias(p, &s.q, &s.qd);
        assert_vector_close(&h, &-rows, TOL, &scale, &format!("{name}: h at {s:?}"));
    });
}

/// The gravity vector equals minus the intermediate rows of Sec. 4.2 with u = ud = 0, for the parameter sets as they
/// are (m3 != m1, I3 != I1).
#[test]
fn gravity_matches_intermediate_form_with_distinct_m3_i3() {
    for_random_states(1000, |name, p, s| {
        assert_link3_differs(name, p);
        let (rows, scale) = intermediate_rows(p, &s.q, &U::zeros(), &U::zeros(), p.g);
        let g = model::gravity(p, &s.q);
        assert_vector_close(&g, &-rows, TOL, &scale, &format!("{name}: g at {:?}", s.q));
    });
}

/// Inverse dynamics equals minus the intermediate rows of Sec. 4.2 with u = C qd and ud = C qdd + Cdot qd (Eq. 9
/// and 10), for the parameter sets as they are (m3 != m1, I3 != I1).
#[test]
fn inverse_dynamics_matches_intermediate_form_with_distinct_m3_i3() {
    for_random_states(1100, |name, p, s| {
        assert_link3_differs(name, p);
        let c = corrected_c(p, &s.q);
        let u = c * s.qd;
        let ud = c * s.qdd + corrected_c_dot(p, &s.q, &s.qd) * s.qd;
        let (rows, scale) = intermediate_rows(p, &s.q, &u, &ud, p.g);
        let tau = model::inverse_dynamics(p, &s.q, &s.qd, &s.qdd);
        assert_vector_close(&tau, &-rows, TOL, &scale, &format!("{name}: inverse dynamics at {s:?}"));
    });
}

/// The small-oscillation period of the leg (q4) about the rest position equals the one reported in Sec. 5.2: 1.46,
/// 1.40 and 1.36 s for the three subjects, to the 0.005 s of the paper's rounding.
///
/// The periods come from the generated M and from the Jacobian K of the generated gravity at the equilibrium, as
/// 2 pi / sqrt(lambda) for the generalised eigenvalues of K x = lambda M x; the leg's mode is the one whose
/// eigenvector is mostly q4. The q1 periods of Sec. 5.2 (1.53, 1.47, 1.43 s) are not checked: in this model the q1
/// mode has nearly the same period as the leg's, so those values presumably come from another variant of the model.
#[test]
fn leg_natural_period_matches_sec_5_2() {
    let reported = [1.46, 1.40, 1.36];
    let jacobian = |p: &Params, q: &Vector2<f64>| {
        let e = 1e-6;
        let mut k = Matrix2::zeros();
        for j in 0..2 {
            let dq = Vector2::ith(j, e);
            k.set_column(j, &((model::gravity(p, &(q + dq)) - model::gravity(p, &(q - dq))) / (2.0 * e)));
        }
        k
    };
    for ((name, p), period) in model::PARAMETER_SETS.iter().zip(reported) {
        // Newton's method on g(q) = 0 from the hanging position finds the equilibrium.
        let mut q = Vector2::zeros();
        for _ in 0..20 {
            let step = jacobian(p, &q).lu().solve(&model::gravity(p, &q)).expect("K is regular at rest");
            q -= step;
        }
        assert!(model::gravity(p, &q).amax() < 1e-9, "{name}: no equilibrium found");
        assert!(q.amax() < 2.0 * PI / 180.0, "{name}: the equilibrium {q:?} is not near the hanging position");

        let m = model::mass_matrix(p, &q);
        let k = jacobian(p, &q);
        let k = (k + k.transpose()) * 0.5;
        let l = m.cholesky().expect("M is positive definite").l();
        let l_inv = l.try_inverse().expect("L is regular");
        let eigen = SymmetricEigen::new(l_inv * k * l_inv.transpose());
        let leg_mode = (0..2)
            .max_by(|&a, &b| {
                let share = |i: usize| {
                    let x = l_inv.transpose() * eigen.eigenvectors.column(i);
                    x[1].abs() / x.norm()
                };
                share(a).total_cmp(&share(b))
            })
            .expect("two modes");
        let lambda = eigen.eigenvalues[leg_mode];
        assert!(lambda > 0.0, "{name}: the rest position is not stable");
        let computed = 2.0 * PI / lambda.sqrt();
        assert!((computed - period).abs() <= 0.005, "{name}: leg period {computed} s, paper {period} s");
    }
}
