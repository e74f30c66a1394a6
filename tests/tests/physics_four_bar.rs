//! Checks physical properties of the closed-loop four-bar models (exo_four_bar and exo_four_bar_full) at assembled
//! states: the full q = [q1, q2, q3, q4] always comes from `solve_closure`, and derivatives along the motion re-solve
//! the closure, so the properties hold on the constraint manifold where the equations are valid.

use core::f64::consts::PI;

use dynamics_tests::{
    assert_close, assert_matrix_close, assert_vector_close, rk4_step, track_closure, SplitMix64, State,
    ACCELERATION_RANGE, ANGLE_RANGE, STATES_PER_SET, TORQUE_RANGE, VELOCITY_RANGE,
};
use generated::{exo_four_bar as bar, exo_four_bar_full as full, DynamicsError};
use nalgebra::{SVector, Vector2, Vector4};

/// The home pose (q1, q2, q3, q4) = (0, pi/2, 0, 0) of the model files, assembled for the shipped ground link.
fn home() -> Vector4<f64> {
    Vector4::new(0.0, PI / 2.0, 0.0, 0.0)
}

/// Writes the property tests for one four-bar model, in a module named after it.
macro_rules! four_bar_physics_tests {
    ($model:ident) => {
        mod $model {
            use super::*;
            use generated::$model as model;
            use model::{Params, DOF, NQ, NU};

            type Q = SVector<f64, NQ>;
            type V = SVector<f64, DOF>;
            type Tau = SVector<f64, NU>;

            /// Closes the loop at the independent coordinates qi = [q1, q4], from the guess.
            fn close(p: &Params, qi: &V, guess: &Q) -> Q {
                model::solve_closure(p, qi, guess).unwrap_or_else(|e| panic!("no assembly at {qi:?}: {e}"))
            }

            /// The assembled configuration at (q1, q4) on the branch of the home pose, reached from it in steps of
            /// at most 0.05 rad.
            fn assembled(p: &Params, q1: f64, q4: f64) -> Q {
                track_closure(&home(), &[0, 3], &Vector2::new(q1, q4), 0.05, |qi, guess| {
                    model::solve_closure(p, qi, guess)
                })
                .unwrap_or_else(|e| panic!("no assembly at q1 = {q1}, q4 = {q4}: {e}"))
            }

            /// The independent coordinates [q1, q4] of a configuration.
            fn independent(q: &Q) -> V {
                Vector2::new(q[0], q[3])
            }

            /// Runs a check at STATES_PER_SET random assembled states (q1 anywhere on the crank turn, q4, qd and
            /// qdd in their ranges), each with a random torque, for every parameter set.
            fn for_random_states(seed: u64, mut check: impl FnMut(&str, &Params, &State<NQ, DOF>, &Tau)) {
                for (k, (name, p)) in model::PARAMETER_SETS.iter().enumerate() {
                    let mut rng = SplitMix64::new(seed + k as u64);
                    for _ in 0..STATES_PER_SET {
                        let (q1, q4) = (rng.uniform(-PI, PI), rng.uniform(ANGLE_RANGE.0, ANGLE_RANGE.1));
                        let s = State {
                            q: assembled(p, q1, q4),
                            qd: rng.vector(VELOCITY_RANGE.0, VELOCITY_RANGE.1),
                            qdd: rng.vector(ACCELERATION_RANGE.0, ACCELERATION_RANGE.1),
                        };
                        let tau = rng.vector::<NU>(TORQUE_RANGE.0, TORQUE_RANGE.1);
                        check(name, p, &s, &tau);
                    }
                }
            }

            /// Returns the total mechanical energy T + V.
            fn energy(p: &Params, q: &Q, qd: &V) -> f64 {
                model::kinetic_energy(p, q, qd) + model::potential_energy(p, q)
            }

            /// The mass matrix is symmetric to 1e-14 of its largest entry and positive definite (its Cholesky
            /// factorisation exists) at random assembled states.
            #[test]
            fn mass_matrix_is_symmetric_positive_definite() {
                for_random_states(4000, |name, p, s, _| {
                    let m = model::mass_matrix(p, &s.q);
                    let asymmetry = (m[(0, 1)] - m[(1, 0)]).abs();
                    assert!(asymmetry <= 1e-14 * m.amax(), "{name}: M not symmetric at {:?}: {m}", s.q);
                    assert!(m.cholesky().is_some(), "{name}: M not positive definite at {:?}: {m}", s.q);
                });
            }

            /// Inverse dynamics undoes forward dynamics: inverse_dynamics(q, qd, forward_dynamics(q, qd, tau)) = tau,
            /// to 1e-10 of the magnitude of the terms M qdd, h and g; and forward dynamics undoes inverse dynamics
            /// for the random qdd.
            #[test]
            fn inverse_dynamics_undoes_forward_dynamics() {
                for_random_states(4100, |name, p, s, tau| {
                    let qdd = model::forward_dynamics(p, &s.q, &s.qd, tau).expect("regular state");
                    let back = model::inverse_dynamics(p, &s.q, &s.qd, &qdd);
                    let terms = (model::mass_matrix(p, &s.q) * qdd).abs()
                        + model::bias(p, &s.q, &s.qd).abs()
                        + model::gravity(p, &s.q).abs();
                    for i in 0..NU {
                        assert_close(
                            back[i],
                            tau[i],
                            1e-10,
                            terms.amax(),
                            &format!("{name}: tau, entry {i}, at {s:?}"),
                        );
                    }
                    let tau2 = model::inverse_dynamics(p, &s.q, &s.qd, &s.qdd);
                    let qdd2 = model::forward_dynamics(p, &s.q, &s.qd, &tau2).expect("regular state");
                    for i in 0..DOF {
                        assert_close(qdd2[i], s.qdd[i], 1e-9, 0.0, &format!("{name}: qdd, entry {i}, at {s:?}"));
                    }
                });
            }

            /// The kinetic energy, which the generated code computes from the body velocities, equals
            /// 0.5 qd^T M qd to 1e-12.
            #[test]
            fn kinetic_energy_equals_half_qd_m_qd() {
                for_random_states(4200, |name, p, s, _| {
                    let from_m = 0.5 * s.qd.dot(&(model::mass_matrix(p, &s.q) * s.qd));
                    let t = model::kinetic_energy(p, &s.q, &s.qd);
                    assert_close(t, from_m, 1e-12, 0.0, &format!("{name}: T at {s:?}"));
                });
            }

            /// The gravity vector is the gradient of the potential energy along the manifold: g1 = dV/dq1 with q2
            /// and q3 re-solved at q1 +- 1e-6, and g4 = dV/dq4, by central differences. Truncation (about 1e-12 V)
            /// and rounding (about 1e-16 V / 1e-6, plus the closure's, of the same order) are far below 1e-7.
            #[test]
            fn gravity_is_gradient_of_potential_energy_along_the_manifold() {
                let e = 1e-6;
                for_random_states(4300, |name, p, s, _| {
                    let g = model::gravity(p, &s.q);
                    let qi = independent(&s.q);
                    for (j, dof) in [(0, 0), (3, 1)] {
                        let dqi = V::ith(dof, e);
                        let (qp, qm) = (close(p, &(qi + dqi), &s.q), close(p, &(qi - dqi), &s.q));
                        let fd = (model::potential_energy(p, &qp) - model::potential_energy(p, &qm)) / (2.0 * e);
                        assert_close(g[dof], fd, 1e-7, 0.0, &format!("{name}: dV/dq{} at {:?}", j + 1, s.q));
                    }
                });
            }

            /// Along forward dynamics the power of the inputs changes the energy: d(T + V)/dt = qd^T B tau.
            ///
            /// The derivative is a central difference with step 1e-6 of E(q(e), qd + e qdd), where q(e) closes the
            /// loop at [q1, q4] + e qd (so that the dependent coordinates move as the loop demands), with qdd from
            /// forward_dynamics. The tolerance 1e-6 is relative to the magnitude of the terms of
            /// qd^T (M qdd + h + g), as in physics.rs.
            #[test]
            fn energy_rate_equals_input_power() {
                let e = 1e-6;
                for_random_states(4400, |name, p, s, tau| {
                    let qdd = model::forward_dynamics(p, &s.q, &s.qd, tau).expect("regular state");
                    let qi = independent(&s.q);
                    let (qp, qm) = (close(p, &(qi + s.qd * e), &s.q), close(p, &(qi - s.qd * e), &s.q));
                    let (vp, vm) = (s.qd + qdd * e, s.qd - qdd * e);
                    let t_rate = (model::kinetic_energy(p, &qp, &vp) - model::kinetic_energy(p, &qm, &vm)) / (2.0 * e);
                    let v_rate = (model::potential_energy(p, &qp) - model::potential_energy(p, &qm)) / (2.0 * e);
                    let e_rate = (energy(p, &qp, &vp) - energy(p, &qm, &vm)) / (2.0 * e);
                    let power = s.qd.dot(&(model::input_matrix(p, &s.q) * tau));
                    let forces = (model::mass_matrix(p, &s.q) * qdd).abs()
                        + model::bias(p, &s.q, &s.qd).abs()
                        + model::gravity(p, &s.q).abs();
                    let scale = s.qd.abs().dot(&forces) + power.abs() + t_rate.abs() + v_rate.abs();
                    assert_close(e_rate, power, 1e-6, scale, &format!("{name}: dE/dt with tau {tau:?} at {s:?}"));
                });
            }

            /// The bias vector holds only velocity products: h(q, 0) = 0 exactly and h(q, 2 qd) = 4 h(q, qd) to
            /// 1e-12.
            #[test]
            fn bias_is_quadratic_in_velocity() {
                for_random_states(4500, |name, p, s, _| {
                    let h0 = model::bias(p, &s.q, &V::zeros());
                    assert!(h0.iter().all(|&x| x == 0.0), "{name}: h(q, 0) = {h0:?} at {:?}", s.q);
                    let (h1, h2) = (model::bias(p, &s.q, &s.qd), model::bias(p, &s.q, &(s.qd * 2.0)));
                    assert_vector_close(&h2, &(h1 * 4.0), 1e-12, &(h1.abs() * 4.0), &format!("{name}: h at {s:?}"));
                });
            }

            /// With tau = 0 the energy is conserved: a 5 s classic RK4 run with dt = 1e-4 on (q1, q4, qd1, qd4)
            /// from q1 = 5 deg, q4 = 15 deg at rest (the initial state of Sec. 5.2), with the full q from
            /// solve_closure at every evaluation, warm-started from the previous one, keeps T + V within 1e-11 J of
            /// its initial value. The drift is printed.
            ///
            /// The swing has periods near 1.4 s, so omega dt is about 4.5e-4; RK4 changes the energy of an
            /// oscillation by about (omega dt)^6 / 72 of it per step, some 1e-22 J of the 1.5 J swing, 1e-17 J over
            /// the run. Rounding dominates: each evaluation of the 30 to 46 J of |T + V| rounds by a few 1e-15 J,
            /// and the closure, which Newton's method converges quadratically to |Φ| ~ 1e-17 m, moves V by less
            /// than that; the measured drift is below 1e-13 J. The bound 1e-11 J (about 2e-13 of |T + V|) leaves a
            /// margin of a hundred for a different but correct rounding, while a wrong factor in any term drifts by
            /// many orders of magnitude more (the printed form of Sec. 4.3 drifts by 3e-2 J, see
            /// paper_exo_four_bar.rs).
            #[test]
            fn energy_is_conserved_without_inputs() {
                let (dt, steps) = (1e-4, 50_000);
                for (name, p) in model::PARAMETER_SETS.iter() {
                    let mut x = Vector4::new(5f64.to_radians(), 15f64.to_radians(), 0.0, 0.0);
                    let mut q = assembled(p, x[0], x[1]);
                    let tau = Tau::zeros();
                    let e0 = energy(p, &q, &V::zeros());
                    let (mut drift, mut max_speed, mut q3_range) = (0f64, 0f64, (f64::INFINITY, f64::NEG_INFINITY));
                    for _ in 0..steps {
                        x = rk4_step(&x, dt, |x| {
                            q = close(p, &Vector2::new(x[0], x[1]), &q);
                            let qd = Vector2::new(x[2], x[3]);
                            let qdd = model::forward_dynamics(p, &q, &qd, &tau).expect("forward dynamics");
                            Vector4::new(x[2], x[3], qdd[0], qdd[1])
                        });
                        q = close(p, &Vector2::new(x[0], x[1]), &q);
                        let qd = Vector2::new(x[2], x[3]);
                        drift = drift.max((energy(p, &q, &qd) - e0).abs());
                        max_speed = max_speed.max(qd.amax());
                        q3_range = (q3_range.0.min(q[2]), q3_range.1.max(q[2]));
                    }
                    eprintln!(
                        "{} {name}: energy drift {drift:.3e} J over {} s from {e0:.6} J (dt = {dt}, max speed \
                         {max_speed:.3} rad/s, q3 in [{:.2}, {:.2}] deg)",
                        stringify!($model),
                        dt * steps as f64,
                        q3_range.0.to_degrees(),
                        q3_range.1.to_degrees()
                    );
                    // The mechanism must really move, or the conservation check would be empty.
                    assert!(max_speed > 0.3, "{name}: the leg hardly moved (max speed {max_speed} rad/s)");
                    assert!(drift < 1e-11, "{name}: energy drift {drift:e} J from {e0} J");
                }
            }

            /// Forward dynamics reports Err(NonFinite) when any entry of q (the dependent ones included), qd or tau
            /// is NaN or infinite.
            #[test]
            fn forward_dynamics_rejects_non_finite_inputs() {
                let p = &model::SUBJECT_180CM_80KG;
                let q = assembled(p, 0.4, 0.2);
                let (qd, tau) = (Vector2::new(0.5, -1.0), Vector2::new(1.0, 2.0));
                assert!(model::forward_dynamics(p, &q, &qd, &tau).is_ok());
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    for i in 0..NQ {
                        let r = model::forward_dynamics(p, &(q + Q::ith(i, bad)), &qd, &tau);
                        assert_eq!(r, Err(DynamicsError::NonFinite), "q[{i}] = {bad}");
                    }
                    for i in 0..DOF {
                        let r = model::forward_dynamics(p, &q, &(qd + V::ith(i, bad)), &tau);
                        assert_eq!(r, Err(DynamicsError::NonFinite), "qd[{i}] = {bad}");
                        let r = model::forward_dynamics(p, &q, &qd, &(tau + Tau::ith(i, bad)));
                        assert_eq!(r, Err(DynamicsError::NonFinite), "tau[{i}] = {bad}");
                    }
                }
            }
        }
    };
}

four_bar_physics_tests!(exo_four_bar);
four_bar_physics_tests!(exo_four_bar_full);

/// Returns exo_four_bar's parameters with the coupler massless and exo_four_bar_full's with m2 = i2 = 0, both from the
/// same parameter set.
fn massless_coupler(p: &bar::Params) -> (bar::Params, full::Params) {
    let bar::Params { m1, i1, m3, i3, l1, l2, l3, dx, dy, m4, l4, i4x, i4y, i4z, g, .. } = *p;
    let m2 = 0.0;
    (
        bar::Params { m2, ..*p },
        full::Params { m1, i1, m3, i3, l1, m2, i2: 0.0, l2, l3, dx, dy, m4, l4, i4x, i4y, i4z, g },
    )
}

/// exo_four_bar_full with m2 = i2 = 0 equals exo_four_bar with m2 = 0 at random assembled states: the same M, h, g,
/// B, inverse and forward dynamics, T, V, coupling matrix, closure and dependent rates, to 1e-12. And with the
/// shipped m2 the two models have the same g and V (the coupler's weight is the same whether or not it moves).
#[test]
fn full_model_with_massless_coupler_equals_weight_only_model() {
    for (k, ((name, pb), (_, pf_shipped))) in bar::PARAMETER_SETS.iter().zip(full::PARAMETER_SETS).enumerate() {
        let (pb0, pf0) = massless_coupler(pb);
        let mut rng = SplitMix64::new(4600 + k as u64);
        for _ in 0..STATES_PER_SET {
            let (q1, q4) = (rng.uniform(-PI, PI), rng.uniform(ANGLE_RANGE.0, ANGLE_RANGE.1));
            let qd = rng.vector::<2>(VELOCITY_RANGE.0, VELOCITY_RANGE.1);
            let qdd = rng.vector::<2>(ACCELERATION_RANGE.0, ACCELERATION_RANGE.1);
            let tau = rng.vector::<2>(TORQUE_RANGE.0, TORQUE_RANGE.1);
            let qi = Vector2::new(q1, q4);
            let q = track_closure(&home(), &[0, 3], &qi, 0.05, |qi, guess| bar::solve_closure(&pb0, qi, guess))
                .expect("assembly");
            let qf = track_closure(&home(), &[0, 3], &qi, 0.05, |qi, guess| full::solve_closure(&pf0, qi, guess))
                .expect("assembly");
            let what = |x: &str| format!("{name}: {x} at {q:?}");
            assert!((q - qf).amax() <= 1e-14, "{}: {qf:?}", what("closure"));

            assert_matrix_close(&full::mass_matrix(&pf0, &q), &bar::mass_matrix(&pb0, &q), 1e-12, &what("M"));
            let (hf, hb) = (full::bias(&pf0, &q, &qd), bar::bias(&pb0, &q, &qd));
            assert_vector_close(&hf, &hb, 1e-12, &(hf.abs() + hb.abs()), &what("h"));
            let (gf, gb) = (full::gravity(&pf0, &q), bar::gravity(&pb0, &q));
            assert_vector_close(&gf, &gb, 1e-12, &(gf.abs() + gb.abs()), &what("g"));
            assert_eq!(full::input_matrix(&pf0, &q), bar::input_matrix(&pb0, &q), "{}", what("B"));
            let (tf, tb) = (full::inverse_dynamics(&pf0, &q, &qd, &qdd), bar::inverse_dynamics(&pb0, &q, &qd, &qdd));
            assert_vector_close(&tf, &tb, 1e-12, &(tf.abs() + tb.abs()), &what("tau"));
            let af = full::forward_dynamics(&pf0, &q, &qd, &tau).expect("regular state");
            let ab = bar::forward_dynamics(&pb0, &q, &qd, &tau).expect("regular state");
            assert_vector_close(&af, &ab, 1e-11, &(af.abs() + ab.abs()), &what("qdd"));
            let t = full::kinetic_energy(&pf0, &q, &qd);
            assert_close(t, bar::kinetic_energy(&pb0, &q, &qd), 1e-12, 0.0, &what("T"));
            let v = full::potential_energy(&pf0, &q);
            assert_close(v, bar::potential_energy(&pb0, &q), 1e-12, 0.0, &what("V"));
            let c = full::coupling_matrix(&pf0, &q);
            assert_matrix_close(&c, &bar::coupling_matrix(&pb0, &q), 1e-12, &what("C"));
            let rates = full::dependent_velocities(&pf0, &q, &qd);
            assert_eq!(rates, bar::dependent_velocities(&pb0, &q, &qd), "{}", what("dependent rates"));

            let (gf, gb) = (full::gravity(&pf_shipped, &q), bar::gravity(pb, &q));
            assert_vector_close(&gf, &gb, 1e-12, &(gf.abs() + gb.abs()), &what("g with m2"));
            let v = full::potential_energy(&pf_shipped, &q);
            assert_close(v, bar::potential_energy(pb, &q), 1e-12, 0.0, &what("V with m2"));
        }
    }
}
