//! The generated Jacobians of the forward dynamics, ∂q̈/∂q and ∂q̈/∂q̇, and the partial derivatives of
//! `linearisation_terms`, against central finite differences of the generated dynamics, for every model: open
//! models at random states, closed-loop ones along the constraint manifold (the dependent coordinates are
//! re-solved after each perturbation).

use dynamics_tests::SplitMix64;
use nalgebra::{SVector, Vector2, Vector4};

const H: f64 = 1e-6;

fn assert_jacobian_close(name: &str, symbolic: &nalgebra::Matrix2<f64>, numeric: &nalgebra::Matrix2<f64>) {
    let scale = 1.0 + numeric.amax();
    assert!((symbolic - numeric).amax() <= 1e-6 * scale, "{name}: symbolic\n{symbolic}\nnumeric\n{numeric}");
}

#[test]
fn open_model_jacobians_match_finite_differences() {
    use generated::exo_parallel as m;
    let mut rng = SplitMix64::new(11);
    for (_, p) in m::PARAMETER_SETS {
        for _ in 0..50 {
            let q = Vector2::new(rng.uniform(-1.5, 1.5), rng.uniform(-1.0, 1.0));
            let qd = Vector2::new(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
            let tau = Vector2::new(rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0));
            let (qdd, dq, dqd) = m::forward_dynamics_jacobians(&p, &q, &qd, &tau).expect("regular state");
            assert_eq!(qdd, m::forward_dynamics(&p, &q, &qd, &tau).expect("regular state"));
            let f = |q: &Vector2<f64>, qd: &Vector2<f64>| m::forward_dynamics(&p, q, qd, &tau).expect("regular state");
            let mut num_q = nalgebra::Matrix2::zeros();
            let mut num_qd = nalgebra::Matrix2::zeros();
            for j in 0..2 {
                let e = Vector2::from_fn(|i, _| if i == j { H } else { 0.0 });
                num_q.set_column(j, &((f(&(q + e), &qd) - f(&(q - e), &qd)) / (2.0 * H)));
                num_qd.set_column(j, &((f(&q, &(qd + e)) - f(&q, &(qd - e))) / (2.0 * H)));
            }
            assert_jacobian_close("dqdd/dq", &dq, &num_q);
            assert_jacobian_close("dqdd/dqd", &dqd, &num_qd);
        }
    }
}

#[test]
fn closed_loop_jacobians_match_finite_differences_along_the_manifold() {
    use generated::exo_four_bar as m;
    let mut rng = SplitMix64::new(12);
    for (_, p) in m::PARAMETER_SETS {
        let mut q: SVector<f64, 4> = Vector4::new(0.0, core::f64::consts::FRAC_PI_2, 0.0, 0.0);
        for _ in 0..50 {
            let qi = Vector2::new(rng.uniform(-0.8, 0.8), rng.uniform(-1.0, 1.0));
            q = m::solve_closure(&p, &qi, &q).expect("assembles");
            let qd = Vector2::new(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
            let tau = Vector2::new(rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0));
            let (_, dq, dqd) = m::forward_dynamics_jacobians(&p, &q, &qd, &tau).expect("regular state");
            let f = |qi: &Vector2<f64>, qd: &Vector2<f64>| {
                let full = m::solve_closure(&p, qi, &q).expect("assembles");
                m::forward_dynamics(&p, &full, qd, &tau).expect("regular state")
            };
            let mut num_q = nalgebra::Matrix2::zeros();
            let mut num_qd = nalgebra::Matrix2::zeros();
            for j in 0..2 {
                let e = Vector2::from_fn(|i, _| if i == j { H } else { 0.0 });
                num_q.set_column(j, &((f(&(qi + e), &qd) - f(&(qi - e), &qd)) / (2.0 * H)));
                num_qd.set_column(j, &((f(&qi, &(qd + e)) - f(&qi, &(qd - e))) / (2.0 * H)));
            }
            assert_jacobian_close("dqdd/dq", &dq, &num_q);
            assert_jacobian_close("dqdd/dqd", &dqd, &num_qd);
        }
    }
}

/// Central differences of `f` at `x` along each coordinate, as the columns of a matrix.
fn central_differences<const R: usize, const C: usize>(
    x: &SVector<f64, C>,
    step: f64,
    f: impl Fn(&SVector<f64, C>) -> SVector<f64, R>,
) -> nalgebra::SMatrix<f64, R, C> {
    let mut out = nalgebra::SMatrix::<f64, R, C>::zeros();
    for j in 0..C {
        let mut e = SVector::<f64, C>::zeros();
        e[j] = step;
        out.set_column(j, &((f(&(x + e)) - f(&(x - e))) / (2.0 * step)));
    }
    out
}

/// Asserts that every entry of `actual` is within `1e-6` of `numeric`, relative to the larger of 1 and the
/// largest entry of `numeric`.
fn assert_relative<const R: usize, const C: usize>(
    what: &str,
    actual: &nalgebra::SMatrix<f64, R, C>,
    numeric: &nalgebra::SMatrix<f64, R, C>,
) {
    let scale = 1.0f64.max(numeric.amax());
    let err = (actual - numeric).amax();
    assert!(err <= 1e-6 * scale, "{what}: largest difference {err:e} against a scale of {scale:e}");
}

/// For an open model: ∂Q/∂q and ∂Q/∂q̇ of `linearisation_terms` (Q = B τ − M q̈ − h − g, so −∂τ/∂q and −∂τ/∂q̇
/// of the inverse dynamics when B is the identity) and the Jacobians of `forward_dynamics_jacobians` against
/// central differences of the generated `generalized_forces`, `input_matrix` and `forward_dynamics`, at random
/// states of every parameter set.
macro_rules! check_derivatives {
    ($m:ident) => {
        check_derivatives!($m, bit_for_bit: true)
    };
    ($m:ident, bit_for_bit: $exact:expr) => {{
        use generated::$m as m;
        const N: usize = m::DOF;
        let mut rng = SplitMix64::new(13);
        for (name, p) in m::PARAMETER_SETS {
            for _ in 0..4 {
                let q: SVector<f64, N> = rng.vector(-3.0, 3.0);
                let qd: SVector<f64, N> = rng.vector(-2.0, 2.0);
                let qdd: SVector<f64, N> = rng.vector(-5.0, 5.0);
                let tau: SVector<f64, { m::NU }> = rng.vector(-5.0, 5.0);
                let big_q = |q: &SVector<f64, N>, qd: &SVector<f64, N>| {
                    m::input_matrix(&p, q) * tau - m::generalized_forces(&p, q, qd, &qdd)
                };
                let (mass, dq, dqd) = m::linearisation_terms(&p, &q, &qd, &qdd, &tau);
                let reference = m::mass_matrix(&p, &q);
                assert!((mass - reference).amax() <= 1e-12 * reference.amax(), "{name}: M of linearisation_terms");
                assert_relative(&format!("{name}: dQ/dq"), &dq, &central_differences(&q, 1e-5, |x| big_q(x, &qd)));
                assert_relative(&format!("{name}: dQ/dqd"), &dqd, &central_differences(&qd, 1e-5, |x| big_q(&q, x)));
                let (acc, jq, jqd) = m::forward_dynamics_jacobians(&p, &q, &qd, &tau).expect("regular state");
                let f = |q: &SVector<f64, N>, qd: &SVector<f64, N>| {
                    m::forward_dynamics(&p, q, qd, &tau).expect("regular state")
                };
                // Bit for bit where M is factored densely (`LdlFactor`). Where it is factored along the tree
                // (`TreeFactor`), q̈ solves M q̈ = B τ − h − g to rounding: its residual is at the size of the
                // rounding of M q̈ (the human's M at random states is ill-conditioned, so the two q̈ may differ
                // by more than 1e-12 of their size).
                let fd = f(&q, &qd);
                if $exact {
                    assert_eq!(acc, fd, "{name}: qdd of forward_dynamics_jacobians");
                } else {
                    let (mass, rhs) = m::mass_matrix_and_rhs(&p, &q, &qd, &tau);
                    let residual = (mass * acc - rhs).amax();
                    let scale = N as f64 * mass.amax() * acc.amax() + rhs.amax();
                    assert!(residual <= 1e-14 * scale, "{name}: residual of qdd, {residual:e} of {scale:e}");
                    assert!((acc - fd).amax() <= 1e-10 * fd.amax().max(1.0), "{name}: qdd of forward_dynamics_jacobians");
                }
                assert_relative(&format!("{name}: dqdd/dq"), &jq, &central_differences(&q, 1e-5, |x| f(x, &qd)));
                assert_relative(&format!("{name}: dqdd/dqd"), &jqd, &central_differences(&qd, 1e-5, |x| f(&q, x)));
            }
        }
    }};
}

/// The home pose of the loop models' files, from which every assembled state is tracked: every coupler (a
/// dependent coordinate named `q2`, `qr2` or `ql2`) at π/2, everything else at 0. A new loop model whose loops do
/// not close from this pose fails the test with a message saying so.
fn home_pose<const NQ: usize>(coordinates: &[&str; NQ]) -> SVector<f64, NQ> {
    SVector::<f64, NQ>::from_fn(|i, _| {
        if matches!(coordinates[i], "q2" | "qr2" | "ql2") {
            core::f64::consts::FRAC_PI_2
        } else {
            0.0
        }
    })
}

/// For a loop model: ∂Q/∂q and ∂Q/∂q̇ of `linearisation_terms` and the Jacobians of `forward_dynamics_jacobians`
/// against central differences of the generated `input_matrix` τ − `generalized_forces` and `forward_dynamics`
/// along the constraint manifold: the independent coordinates are perturbed and the dependent ones re-solved by
/// `solve_closure` (warm-started at the state), with the independent rates, accelerations and inputs held fixed.
/// The states are assembled poses tracked from the home pose, at every parameter set.
macro_rules! check_loop_derivatives {
    ($m:ident) => {{
        use generated::$m as m;
        const N: usize = m::DOF;
        let independent: [usize; N] = core::array::from_fn(|k| {
            m::COORDINATES.iter().position(|c| *c == m::VELOCITIES[k]).expect("a velocity names a coordinate")
        });
        let mut rng = SplitMix64::new(14);
        for (name, p) in m::PARAMETER_SETS {
            let home = home_pose(&m::COORDINATES);
            let home =
                m::solve_closure(&p, &SVector::from_fn(|k, _| home[independent[k]]), &home).unwrap_or_else(|e| {
                    panic!("{name}: the home pose of the test does not assemble ({e:?}); give this model its own")
                });
            for _ in 0..3 {
                let target: SVector<f64, N> = rng.vector(-1.0, 1.0);
                let q = dynamics_tests::track_closure(&home, &independent, &target, 0.05, |qi, guess| {
                    m::solve_closure(&p, qi, guess)
                })
                .unwrap_or_else(|e| panic!("{name}: no assembly at {target:?}: {e:?}"));
                let at = |qi: &SVector<f64, N>| m::solve_closure(&p, qi, &q).expect("assembles near the state");
                let qd: SVector<f64, N> = rng.vector(-2.0, 2.0);
                let qdd: SVector<f64, N> = rng.vector(-5.0, 5.0);
                let tau: SVector<f64, { m::NU }> = rng.vector(-5.0, 5.0);
                let big_q = |qi: &SVector<f64, N>, qd: &SVector<f64, N>| {
                    let full = at(qi);
                    m::input_matrix(&p, &full) * tau - m::generalized_forces(&p, &full, qd, &qdd)
                };
                let (mass, dq, dqd) = m::linearisation_terms(&p, &q, &qd, &qdd, &tau);
                let reference = m::mass_matrix(&p, &q);
                assert!((mass - reference).amax() <= 1e-12 * reference.amax(), "{name}: M of linearisation_terms");
                let qi = SVector::<f64, N>::from_fn(|k, _| q[independent[k]]);
                assert_relative(&format!("{name}: dQ/dq"), &dq, &central_differences(&qi, 1e-5, |x| big_q(x, &qd)));
                assert_relative(&format!("{name}: dQ/dqd"), &dqd, &central_differences(&qd, 1e-5, |x| big_q(&qi, x)));
                let (acc, jq, jqd) = m::forward_dynamics_jacobians(&p, &q, &qd, &tau).expect("regular state");
                let f = |qi: &SVector<f64, N>, qd: &SVector<f64, N>| {
                    m::forward_dynamics(&p, &at(qi), qd, &tau).expect("regular state")
                };
                assert_eq!(acc, m::forward_dynamics(&p, &q, &qd, &tau).expect("regular state"), "{name}: qdd");
                assert_relative(&format!("{name}: dqdd/dq"), &jq, &central_differences(&qi, 1e-5, |x| f(x, &qd)));
                assert_relative(&format!("{name}: dqdd/dqd"), &jqd, &central_differences(&qd, 1e-5, |x| f(&qi, x)));
            }
        }
    }};
}

/// One test per model: open models at random states, loop models along their constraint manifold. (The models
/// whose straight-line linearisation would exceed `codegen::derivative::OPERATION_LIMIT`, the two `etmicae`,
/// evaluate theirs by dual numbers at run time; the same finite differences check them.)
macro_rules! derivative_test {
    // The four-bar cut open for the loop test has a coupler that carries no inertia about its own angle's
    // axis, so its mass matrix is singular and it has no forward dynamics; `loop_projection.rs` uses its M, h, g.
    (exo_four_bar_open { $($facts:tt)* }) => {};
    // The one branched tree, whose `forward_dynamics_jacobians` factors M along the tree (`emit::factor_along_the_tree`).
    (human { loops: false, $($facts:tt)* }) => {
        #[test]
        fn human() {
            check_derivatives!(human, bit_for_bit: false);
        }
    };
    ($m:ident { loops: false, $($facts:tt)* }) => {
        #[test]
        #[allow(non_snake_case)]
        fn $m() {
            check_derivatives!($m);
        }
    };
    ($m:ident { loops: true, $($facts:tt)* }) => {
        #[test]
        #[allow(non_snake_case)]
        fn $m() {
            check_loop_derivatives!($m);
        }
    };
}

mod every_model_derivatives_match_central_differences {
    use super::*;
    generated::for_each_model!(derivative_test);
}
