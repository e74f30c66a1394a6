//! Checks `generated::exo_parallel_coupler` against the first step of Sec. 4.3 of the paper and against exo_parallel.

use dynamics_tests::{
    assert_close, assert_matrix_close, assert_vector_close, random_state, SplitMix64, State, STATES_PER_SET,
};
use generated::exo_parallel as base;
use generated::exo_parallel_coupler::{self as model, Params};
use nalgebra::{Matrix2, Vector2};

/// The relative tolerance of comparisons with closed forms: a few hundred rounding errors of the largest term.
const TOL: f64 = 1e-12;

/// Returns the parameter set with link 3 made equal to link 1, the assumption of the printed closed form.
fn with_link3_equal_to_link1(p: &Params) -> Params {
    Params { m3: p.m1, i3: p.i1, ..*p }
}

/// Returns the exo_parallel parameters that the coupler model shares, leaving out m2.
fn shared(p: &Params) -> base::Params {
    base::Params {
        m1: p.m1,
        i1: p.i1,
        m3: p.m3,
        i3: p.i3,
        l1: p.l1,
        m4: p.m4,
        l4: p.l4,
        i4x: p.i4x,
        i4y: p.i4y,
        i4z: p.i4z,
        g: p.g,
    }
}

/// The closed form printed in Sec. 4.3 after "Then, the dynamic equations become", split into its parts.
struct PrintedForm {
    /// The qdd coefficients; the printed form has no qdd4 in the first equation and no qdd1 in the second.
    m: Matrix2<f64>,
    /// The velocity terms of each equation.
    h: Vector2<f64>,
    /// The terms with g of each equation.
    g: Vector2<f64>,
    /// The sums of the magnitudes of the terms with g.
    g_scale: Vector2<f64>,
    /// The left-hand sides, which equal tau1 and tau4.
    lhs: Vector2<f64>,
    /// The sums of the magnitudes of all terms.
    scale: Vector2<f64>,
}

/// Transcribes the first closed form of Sec. 4.3 (links 1 and 3 equal, m1 = m3 and I1 = I3, plus the weight of the
/// coupler, which adds g 2 m2 L1 c1 to the first equation).
fn printed_sec_4_3(p: &Params, q: &Vector2<f64>, qd: &Vector2<f64>, qdd: &Vector2<f64>) -> PrintedForm {
    let (s1, c1, s4, c4) = (q[0].sin(), q[0].cos(), q[1].sin(), q[1].cos());
    let (m1, i1, l1, m2, m4, l4, i4x, i4y, i4z, g) = (p.m1, p.i1, p.l1, p.m2, p.m4, p.l4, p.i4x, p.i4y, p.i4z, p.g);
    let (qd1, qd4, qdd1, qdd4) = (qd[0], qd[1], qdd[0], qdd[1]);

    // The first equation reads qdd1 (2 m1 L1^2 + 2 I1 + m4 L4^2 c4^2 + I4y s4^2 + I4z c4^2)
    // + 2 qd1 qd4 (-m4 L4^2 - I4z + I4y) c4 s4 + g (2 m1 L1 c1 + 2 m2 L1 c1 + m4 L4 s1 c4) = tau1.
    let m11 = 2.0 * m1 * l1 * l1 + 2.0 * i1 + m4 * l4 * l4 * c4 * c4 + i4y * s4 * s4 + i4z * c4 * c4;
    let h1 = 2.0 * qd1 * qd4 * (-m4 * l4 * l4 - i4z + i4y) * c4 * s4;
    let g_terms1 = [g * 2.0 * m1 * l1 * c1, g * 2.0 * m2 * l1 * c1, g * m4 * l4 * s1 * c4];

    // The second equation reads qdd4 (m4 L4^2 + I4x) + qd1^2 (m4 L4^2 + I4z - I4y) c4 s4 + g m4 L4 c1 s4 = tau4.
    let m22 = m4 * l4 * l4 + i4x;
    let h2 = qd1 * qd1 * (m4 * l4 * l4 + i4z - i4y) * c4 * s4;
    let g2 = g * m4 * l4 * c1 * s4;

    let g1: f64 = g_terms1.iter().sum();
    let g_scale = Vector2::new(g_terms1.iter().map(|t| t.abs()).sum(), g2.abs());
    PrintedForm {
        m: Matrix2::new(m11, 0.0, 0.0, m22),
        h: Vector2::new(h1, h2),
        g: Vector2::new(g1, g2),
        g_scale,
        lhs: Vector2::new(qdd1 * m11 + h1 + g1, qdd4 * m22 + h2 + g2),
        scale: Vector2::new((qdd1 * m11).abs() + h1.abs(), (qdd4 * m22).abs() + h2.abs()) + g_scale,
    }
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

/// The coupler adds its three redundant velocities u13..u15 of Sec. 4.3 to the 12 of exo_parallel.
#[test]
fn dimensions_match_sec_4_3() {
    assert_eq!((model::DOF, model::NQ, model::NU), (2, 2, 2));
    assert_eq!(model::NV, base::NV + 3);
    assert_eq!(model::NV, 15);
}

/// The parameter sets are exo_parallel's with the coupler mass m2 = 0.15 kg of Table 2 added.
#[test]
fn parameter_sets_are_exo_parallel_with_m2_of_table_2() {
    let consts = [model::SUBJECT_180CM_80KG, model::SUBJECT_170CM_60KG, model::SUBJECT_160CM_50KG];
    for (((name, p), c), (base_name, b)) in model::PARAMETER_SETS.iter().zip(consts).zip(base::PARAMETER_SETS) {
        assert_eq!(*name, base_name);
        assert_eq!(*p, c, "{name}");
        assert_eq!(p.m2, 0.15, "{name}");
        assert_eq!(shared(p), b, "{name}");
    }
}

/// The coupling matrix is exo_parallel's with the coupler's rows C2 = 2 [-s1 L1, 0; c1 L1, 0; 0, 0] of Sec. 4.3
/// inserted after link 3's rows (body declaration order, although the paper numbers them u13..u15).
#[test]
fn coupling_matrix_is_exo_parallel_with_coupler_rows_inserted_sec_4_3() {
    for_random_states(2000, |name, p, s| {
        let c = model::coupling_matrix(p, &s.q);
        let b = base::coupling_matrix(&shared(p), &s.q);
        let (s1, c1) = (s.q[0].sin(), s.q[0].cos());
        let c2 = nalgebra::Matrix3x2::new(-s1 * p.l1, 0.0, c1 * p.l1, 0.0, 0.0, 0.0) * 2.0;
        let what = format!("{name}: C at {:?}", s.q);
        assert_matrix_close(&c.fixed_rows::<6>(0).into_owned(), &b.fixed_rows::<6>(0).into_owned(), TOL, &what);
        assert_matrix_close(&c.fixed_rows::<3>(6).into_owned(), &c2, TOL, &what);
        assert_matrix_close(&c.fixed_rows::<6>(9).into_owned(), &b.fixed_rows::<6>(6).into_owned(), TOL, &what);
    });
}

/// In Sec. 4.3, as in Sec. 4.2, tau1 and tau4 enter the first and second equations alone, so B = 1.
#[test]
fn input_matrix_is_identity_as_in_sec_4_3() {
    for_random_states(2100, |name, p, s| {
        assert_eq!(model::input_matrix(p, &s.q), Matrix2::identity(), "{name}");
    });
}

/// M and h equal the qdd coefficients and the velocity terms of the first closed form of Sec. 4.3, with m3 = m1 and
/// I3 = I1.
#[test]
fn mass_matrix_and_bias_match_printed_closed_form_sec_4_3() {
    for_random_states(2200, |name, p, s| {
        let p = with_link3_equal_to_link1(p);
        let printed = printed_sec_4_3(&p, &s.q, &s.qd, &s.qdd);
        assert_matrix_close(&model::mass_matrix(&p, &s.q), &printed.m, TOL, &format!("{name}: M at {:?}", s.q));
        let h = model::bias(&p, &s.q, &s.qd);
        assert_vector_close(&h, &printed.h, TOL, &printed.h.abs(), &format!("{name}: h at {s:?}"));
    });
}

/// The gravity vector equals the terms with g of the first closed form of Sec. 4.3, including g 2 m2 L1 c1, with
/// m3 = m1 and I3 = I1.
#[test]
fn gravity_matches_printed_closed_form_with_coupler_weight_sec_4_3() {
    for_random_states(2300, |name, p, s| {
        let p = with_link3_equal_to_link1(p);
        let printed = printed_sec_4_3(&p, &s.q, &s.qd, &s.qdd);
        let g = model::gravity(&p, &s.q);
        assert_vector_close(&g, &printed.g, TOL, &printed.g_scale, &format!("{name}: g at {:?}", s.q));
    });
}

/// M qdd + h + g and inverse_dynamics both equal the left-hand sides of the first closed form of Sec. 4.3, with
/// m3 = m1 and I3 = I1.
#[test]
fn inverse_dynamics_matches_printed_left_hand_side_sec_4_3() {
    for_random_states(2400, |name, p, s| {
        let p = with_link3_equal_to_link1(p);
        let printed = printed_sec_4_3(&p, &s.q, &s.qd, &s.qdd);
        let lhs = model::mass_matrix(&p, &s.q) * s.qdd + model::bias(&p, &s.q, &s.qd) + model::gravity(&p, &s.q);
        assert_vector_close(&lhs, &printed.lhs, TOL, &printed.scale, &format!("{name}: M qdd + h + g at {s:?}"));
        let tau = model::inverse_dynamics(&p, &s.q, &s.qd, &s.qdd);
        assert_vector_close(&tau, &printed.lhs, TOL, &printed.scale, &format!("{name}: inverse dynamics at {s:?}"));
    });
}

/// With the same shared parameters (the sets as they are, m3 != m1), the coupler model differs from exo_parallel
/// only by its weight: M, h, B and T are the same, g differs by [2 g m2 L1 c1, 0] (Sec. 4.3) and V by 2 m2 g L1 s1.
#[test]
fn coupler_changes_only_gravity_by_2_g_m2_l1_cos_q1() {
    for_random_states(2500, |name, p, s| {
        let b = shared(p);
        let what = |x: &str| format!("{name}: {x} at {s:?}");
        let m = model::mass_matrix(p, &s.q);
        assert_matrix_close(&m, &base::mass_matrix(&b, &s.q), TOL, &what("M"));
        let h = model::bias(p, &s.q, &s.qd);
        assert_vector_close(&h, &base::bias(&b, &s.q, &s.qd), TOL, &h.abs(), &what("h"));
        assert_eq!(model::input_matrix(p, &s.q), base::input_matrix(&b, &s.q), "{}", what("B"));

        let weight = 2.0 * p.g * p.m2 * p.l1;
        let g = model::gravity(p, &s.q);
        let g_base = base::gravity(&b, &s.q);
        let scale = g.abs() + g_base.abs();
        assert_close(g[0] - g_base[0], weight * s.q[0].cos(), TOL, scale[0], &what("g1 difference"));
        assert_close(g[1] - g_base[1], 0.0, TOL, scale[1], &what("g2 difference"));

        let t = model::kinetic_energy(p, &s.q, &s.qd);
        assert_close(t, base::kinetic_energy(&b, &s.q, &s.qd), TOL, 0.0, &what("T"));
        let v = model::potential_energy(p, &s.q);
        let v_base = base::potential_energy(&b, &s.q);
        let v_diff = weight * s.q[0].sin();
        assert_close(v - v_base, v_diff, TOL, v.abs() + v_base.abs(), &what("V difference"));
    });
}
