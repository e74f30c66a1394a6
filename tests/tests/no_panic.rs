//! No function of `generated` panics, whatever the numbers: property tests feed every function arbitrary
//! f64 values (NaN, ±∞, subnormals, huge magnitudes included) for the parameters and the state. The
//! documented behaviour is IEEE propagation of non-finite values, and an error value from
//! `forward_dynamics` and `solve_closure`; a panic fails the test.

use nalgebra::{SVector, Vector2};
use proptest::prelude::*;

fn vec<const N: usize>() -> impl Strategy<Value = SVector<f64, N>> {
    proptest::collection::vec(any::<f64>(), N).prop_map(SVector::from_iterator)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, .. ProptestConfig::default() })]

    #[test]
    fn exo_parallel_never_panics(p in proptest::collection::vec(any::<f64>(), 11), q in vec::<2>(), qd in vec::<2>(), qdd in vec::<2>(), tau in vec::<2>()) {
        use generated::exo_parallel as m;
        let p = m::Params { m1: p[0], i1: p[1], m3: p[2], i3: p[3], l1: p[4], m4: p[5], l4: p[6], i4x: p[7], i4y: p[8], i4z: p[9], g: p[10] };
        let _ = (m::mass_matrix(&p, &q), m::bias(&p, &q, &qd), m::gravity(&p, &q), m::input_matrix(&p, &q));
        let _ = (m::inverse_dynamics(&p, &q, &qd, &qdd), m::generalized_forces(&p, &q, &qd, &qdd), m::coupling_matrix(&p, &q));
        let _ = (m::kinetic_energy(&p, &q, &qd), m::potential_energy(&p, &q), m::regressor(&p, &q, &qd, &qdd));
        let _ = (m::base_regressor(&p, &q, &qd, &qdd), m::base_parameters(&p), m::theta(&p));
        let _ = m::body_contribution(m::Body::Leg, &p, &q, &qd, &qdd, &tau);
        let r = m::forward_dynamics(&p, &q, &qd, &tau);
        let j = m::forward_dynamics_jacobians(&p, &q, &qd, &tau);
        // A non-finite input can never produce a finite "success".
        let finite = q.iter().chain(&qd).chain(&tau).all(|x| x.is_finite());
        if !finite {
            prop_assert!(r.is_err(), "forward_dynamics accepted a non-finite state: {:?}", r);
            prop_assert!(j.is_err());
        }
    }

    #[test]
    fn exo_four_bar_never_panics(p in proptest::collection::vec(any::<f64>(), 16), q in vec::<4>(), qi in vec::<2>(), qd in vec::<2>(), qdd in vec::<2>(), tau in vec::<2>()) {
        use generated::exo_four_bar as m;
        let p = m::Params {
            m1: p[0], i1: p[1], m3: p[2], i3: p[3], l1: p[4], m2: p[5], l2: p[6], l3: p[7], dx: p[8], dy: p[9],
            m4: p[10], l4: p[11], i4x: p[12], i4y: p[13], i4z: p[14], g: p[15],
        };
        let _ = (m::mass_matrix(&p, &q), m::bias(&p, &q, &qd), m::gravity(&p, &q), m::inverse_dynamics(&p, &q, &qd, &qdd));
        let _ = (m::constraint_residual(&p, &q), m::constraint_jacobian(&p, &q), m::dependent_velocities(&p, &q, &qd));
        let _ = (m::kinetic_energy(&p, &q, &qd), m::potential_energy(&p, &q), m::regressor(&p, &q, &qd, &qdd));
        let _ = m::forward_dynamics(&p, &q, &qd, &tau);
        let _ = m::forward_dynamics_jacobians(&p, &q, &qd, &tau);
        let closed = m::solve_closure(&p, &qi, &q);
        if let Ok(full) = closed {
            prop_assert!(full.iter().all(|x| x.is_finite()));
            prop_assert!(m::constraint_residual(&p, &full).amax() <= 1e-12);
        }
    }

    /// Near-physical inputs: forward dynamics of the shipped subjects succeeds at any finite state of
    /// moderate size and round-trips through inverse dynamics.
    #[test]
    fn forward_dynamics_succeeds_for_physical_parameters(q1 in -10.0..10.0f64, q4 in -10.0..10.0f64, qd1 in -50.0..50.0f64, qd4 in -50.0..50.0f64, t1 in -100.0..100.0f64, t4 in -100.0..100.0f64) {
        use generated::exo_parallel as m;
        for (_, p) in m::PARAMETER_SETS {
            let (q, qd, tau) = (Vector2::new(q1, q4), Vector2::new(qd1, qd4), Vector2::new(t1, t4));
            let qdd = m::forward_dynamics(&p, &q, &qd, &tau);
            prop_assert!(qdd.is_ok());
            let back = m::inverse_dynamics(&p, &q, &qd, &qdd.unwrap_or_default());
            prop_assert!((back - tau).amax() <= 1e-9 * (1.0 + tau.amax()));
        }
    }
}
