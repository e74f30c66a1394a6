//! The generated Jacobians of the forward dynamics, ∂q̈/∂q and ∂q̈/∂q̇ (symbolic), against central finite
//! differences of `forward_dynamics`, for an open model and a closed-loop one (where q moves along the
//! constraint manifold: the dependent coordinates are re-solved after each perturbation).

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
