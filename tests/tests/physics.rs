//! Checks physical properties that every generated model must have, written once and instantiated for each model.

use dynamics_tests::{assert_close, random_state, SplitMix64, State, STATES_PER_SET, TORQUE_RANGE};
use generated::DynamicsError;
use nalgebra::{SMatrix, SVector, SymmetricEigen};

/// Writes the property tests for one generated model, in a module named after it.
macro_rules! physics_tests {
    ($model:ident) => {
        mod $model {
            use super::*;
            use generated::$model as model;
            use model::{Params, DOF, NQ, NU};

            type Q = SVector<f64, NQ>;
            type V = SVector<f64, DOF>;
            type Tau = SVector<f64, NU>;

            /// Runs a check at STATES_PER_SET random states, each with a random torque, for every parameter set.
            fn for_random_states(seed: u64, mut check: impl FnMut(&str, &Params, &State<NQ, DOF>, &Tau)) {
                for (k, (name, p)) in model::PARAMETER_SETS.iter().enumerate() {
                    let mut rng = SplitMix64::new(seed + k as u64);
                    for _ in 0..STATES_PER_SET {
                        let s = random_state::<NQ, DOF>(&mut rng);
                        let tau = rng.vector::<NU>(TORQUE_RANGE.0, TORQUE_RANGE.1);
                        check(name, p, &s, &tau);
                    }
                }
            }

            /// Returns the total mechanical energy T + V.
            fn energy(p: &Params, q: &Q, qd: &V) -> f64 {
                model::kinetic_energy(p, q, qd) + model::potential_energy(p, q)
            }

            /// Returns the time derivative of the state (q, qd) under forward dynamics with the given torque.
            ///
            /// The coordinates and the independent velocities correspond one to one in these models (q = [q1, q4],
            /// qd = [qd1, qd4]), so dq/dt = qd.
            fn derivative(p: &Params, q: &Q, qd: &V, tau: &Tau) -> (Q, V) {
                let qdd = model::forward_dynamics(p, q, qd, tau).expect("forward dynamics at a regular state");
                (Q::from_column_slice(qd.as_slice()), qdd)
            }

            /// Advances the state by one step of the classic fourth-order Runge-Kutta method.
            fn rk4_step(p: &Params, q: &Q, qd: &V, tau: &Tau, dt: f64) -> (Q, V) {
                let (k1q, k1v) = derivative(p, q, qd, tau);
                let (k2q, k2v) = derivative(p, &(q + k1q * (dt / 2.0)), &(qd + k1v * (dt / 2.0)), tau);
                let (k3q, k3v) = derivative(p, &(q + k2q * (dt / 2.0)), &(qd + k2v * (dt / 2.0)), tau);
                let (k4q, k4v) = derivative(p, &(q + k3q * dt), &(qd + k3v * dt), tau);
                (
                    q + (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (dt / 6.0),
                    qd + (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (dt / 6.0),
                )
            }

            /// The mass matrix is symmetric to 1e-14 of its largest entry and positive definite (its Cholesky
            /// factorisation exists) at random states.
            #[test]
            fn mass_matrix_is_symmetric_positive_definite() {
                for_random_states(10, |name, p, s, _| {
                    let m = model::mass_matrix(p, &s.q);
                    let scale = m.amax();
                    for i in 0..DOF {
                        for j in 0..i {
                            let asymmetry = (m[(i, j)] - m[(j, i)]).abs();
                            assert!(asymmetry <= 1e-14 * scale, "{name}: M not symmetric at {:?}: {m}", s.q);
                        }
                    }
                    assert!(m.cholesky().is_some(), "{name}: M not positive definite at {:?}: {m}", s.q);
                });
            }

            /// Inverse dynamics undoes forward dynamics: inverse_dynamics(q, qd, forward_dynamics(q, qd, tau)) = tau,
            /// to 1e-10 of the magnitude of the terms M qdd, h and g.
            #[test]
            fn inverse_dynamics_undoes_forward_dynamics() {
                for_random_states(20, |name, p, s, tau| {
                    let qdd = model::forward_dynamics(p, &s.q, &s.qd, tau).expect("regular state");
                    let back = model::inverse_dynamics(p, &s.q, &s.qd, &qdd);
                    let b = model::input_matrix(p, &s.q);
                    let terms = (model::mass_matrix(p, &s.q) * qdd).abs()
                        + model::bias(p, &s.q, &s.qd).abs()
                        + model::gravity(p, &s.q).abs();
                    let (bt, bback) = (b * tau, b * back);
                    for i in 0..DOF {
                        assert_close(bback[i], bt[i], 1e-10, terms[i], &format!("{name}: B tau, entry {i}, at {s:?}"));
                    }
                    for i in 0..NU {
                        assert_close(
                            back[i],
                            tau[i],
                            1e-10,
                            terms.amax(),
                            &format!("{name}: tau, entry {i}, at {s:?}"),
                        );
                    }
                });
            }

            /// The gravity vector is the gradient of the potential energy, by central differences with step 1e-6;
            /// their truncation error (about 1e-12 V) and rounding error (about 1e-16 V / 1e-6) are far below 1e-7.
            #[test]
            fn gravity_is_gradient_of_potential_energy() {
                let e = 1e-6;
                for_random_states(30, |name, p, s, _| {
                    let g = model::gravity(p, &s.q);
                    for j in 0..NQ {
                        let dq = Q::ith(j, e);
                        let fd = (model::potential_energy(p, &(s.q + dq)) - model::potential_energy(p, &(s.q - dq)))
                            / (2.0 * e);
                        assert_close(g[j], fd, 1e-7, 0.0, &format!("{name}: dV/dq{j} at {:?}", s.q));
                    }
                });
            }

            /// The kinetic energy, which the generated code computes from the body velocities, equals
            /// 0.5 qd^T M qd to 1e-12.
            #[test]
            fn kinetic_energy_equals_half_qd_m_qd() {
                for_random_states(40, |name, p, s, _| {
                    let from_m = 0.5 * s.qd.dot(&(model::mass_matrix(p, &s.q) * s.qd));
                    let t = model::kinetic_energy(p, &s.q, &s.qd);
                    assert_close(t, from_m, 1e-12, 0.0, &format!("{name}: T at {s:?}"));
                });
            }

            /// Along forward dynamics the power of the inputs changes the energy: d(T + V)/dt = qd^T B tau.
            ///
            /// The derivative is a central difference with step 1e-6 of E(q + e qd, qd + e qdd), whose derivative
            /// at e = 0 is dE/dt, with qdd from forward_dynamics. The tolerance 1e-6 is relative to the magnitude
            /// of the terms of qd^T (M qdd + h + g) = qd^T B tau, summed entry by entry, which grows with qdd like
            /// the difference's truncation error (about 1e-12 times the third derivative); the rounding error is
            /// about 1e-16 E / 1e-6, near 1e-8 J/s. Where M11 is small (the leg horizontal) qdd1 reaches 1000
            /// rad/s^2, which is why a scale built from the power alone would be too small.
            #[test]
            fn energy_rate_equals_input_power() {
                let e = 1e-6;
                for_random_states(50, |name, p, s, tau| {
                    let qdd = model::forward_dynamics(p, &s.q, &s.qd, tau).expect("regular state");
                    let dq = Q::from_column_slice(s.qd.as_slice()) * e;
                    let (qp, qm, vp, vm) = (s.q + dq, s.q - dq, s.qd + qdd * e, s.qd - qdd * e);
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
                for_random_states(60, |name, p, s, _| {
                    let h0 = model::bias(p, &s.q, &V::zeros());
                    assert!(h0.iter().all(|&x| x == 0.0), "{name}: h(q, 0) = {h0:?} at {:?}", s.q);
                    let h1 = model::bias(p, &s.q, &s.qd);
                    let h2 = model::bias(p, &s.q, &(s.qd * 2.0));
                    for i in 0..DOF {
                        assert_close(
                            h2[i],
                            4.0 * h1[i],
                            1e-12,
                            0.0,
                            &format!("{name}: h(q, 2 qd), entry {i}, at {s:?}"),
                        );
                    }
                });
            }

            /// With tau = 0 the energy is conserved: a 2 s classic RK4 run with dt = 1e-4 from q1 = 5 deg,
            /// q4 = 15 deg at rest (the initial state of Sec. 5.2) keeps T + V within 1e-10 J of its initial value.
            ///
            /// The swing has periods near 1.4 s, so omega dt is about 5e-4 and RK4's energy error per period is of
            /// order (omega dt)^4 times the swing energy (about 1.5 J), below 1e-13 J; each evaluation of the ~50 J
            /// of potential energy rounds by about 1e-14 J, so rounding alone gives a drift of a few 1e-14 J. The
            /// bound 1e-10 J (2e-12 of |T + V|) leaves a margin of a thousand for a different but correct rounding
            /// in the generated code, while a wrong sign or factor in h, a non-symmetric M or a g that is not the
            /// gradient of V drifts by many orders of magnitude more.
            #[test]
            fn energy_is_conserved_without_inputs() {
                let dt = 1e-4;
                let steps = 20_000;
                for (name, p) in model::PARAMETER_SETS.iter() {
                    let mut q = Q::from_column_slice(&[5f64.to_radians(), 15f64.to_radians()]);
                    let mut qd = V::zeros();
                    let tau = Tau::zeros();
                    let e0 = energy(p, &q, &qd);
                    let mut drift = 0f64;
                    let mut max_speed = 0f64;
                    for _ in 0..steps {
                        (q, qd) = rk4_step(p, &q, &qd, &tau, dt);
                        drift = drift.max((energy(p, &q, &qd) - e0).abs());
                        max_speed = max_speed.max(qd.amax());
                    }
                    // The leg must really swing, or the conservation check would be empty.
                    assert!(max_speed > 0.3, "{name}: the leg hardly moved (max speed {max_speed} rad/s)");
                    assert!(drift < 1e-10, "{name}: energy drift {drift:e} J from {e0} J");
                }
            }

            /// Forward dynamics reports Err(NonFinite) when any entry of q, qd or tau is NaN or infinite.
            #[test]
            fn forward_dynamics_rejects_non_finite_inputs() {
                let p = &model::SUBJECT_180CM_80KG;
                let mut rng = SplitMix64::new(70);
                let s = random_state::<NQ, DOF>(&mut rng);
                let tau = rng.vector::<NU>(TORQUE_RANGE.0, TORQUE_RANGE.1);
                assert!(model::forward_dynamics(p, &s.q, &s.qd, &tau).is_ok());
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    for i in 0..NQ {
                        let mut q = s.q;
                        q[i] = bad;
                        let r = model::forward_dynamics(p, &q, &s.qd, &tau);
                        assert_eq!(r, Err(DynamicsError::NonFinite), "q[{i}] = {bad}");
                    }
                    for i in 0..DOF {
                        let mut qd = s.qd;
                        qd[i] = bad;
                        let r = model::forward_dynamics(p, &s.q, &qd, &tau);
                        assert_eq!(r, Err(DynamicsError::NonFinite), "qd[{i}] = {bad}");
                    }
                    for i in 0..NU {
                        let mut t = tau;
                        t[i] = bad;
                        let r = model::forward_dynamics(p, &s.q, &s.qd, &t);
                        assert_eq!(r, Err(DynamicsError::NonFinite), "tau[{i}] = {bad}");
                    }
                }
            }

            /// Returns the eigenvalues of the symmetric part of a mass matrix.
            fn eigenvalues(m: &SMatrix<f64, DOF, DOF>) -> SVector<f64, DOF> {
                SymmetricEigen::new((m + m.transpose()) * 0.5).eigenvalues
            }

            /// Forward dynamics reports Err(NotPositiveDefinite) when the parameters make M indefinite, here with
            /// I4x = -2 m4 L4^2 (so M22 = -m4 L4^2 < 0 while M11 > 0), and when they make M negative definite, here
            /// with every mass and inertia of the moving bodies negated. The test checks that M really has those
            /// eigenvalue signs.
            #[test]
            fn forward_dynamics_rejects_mass_matrix_that_is_not_positive_definite() {
                let p = model::SUBJECT_180CM_80KG;
                let indefinite = Params { i4x: -2.0 * p.m4 * p.l4 * p.l4, ..p };
                let negative = Params {
                    m1: -p.m1,
                    i1: -p.i1,
                    m3: -p.m3,
                    i3: -p.i3,
                    m4: -p.m4,
                    i4x: -p.i4x,
                    i4y: -p.i4y,
                    i4z: -p.i4z,
                    ..p
                };
                let mut rng = SplitMix64::new(80);
                for _ in 0..STATES_PER_SET {
                    let s = random_state::<NQ, DOF>(&mut rng);
                    let tau = rng.vector::<NU>(TORQUE_RANGE.0, TORQUE_RANGE.1);

                    let ev = eigenvalues(&model::mass_matrix(&indefinite, &s.q));
                    let (lo, hi) = (ev.min(), ev.max());
                    assert!(lo < 0.0 && hi > 0.0, "M is not indefinite at {:?}: eigenvalues {ev:?}", s.q);
                    let r = model::forward_dynamics(&indefinite, &s.q, &s.qd, &tau);
                    assert_eq!(r, Err(DynamicsError::NotPositiveDefinite), "indefinite M at {s:?}");

                    let ev = eigenvalues(&model::mass_matrix(&negative, &s.q));
                    assert!(ev.max() < 0.0, "M is not negative definite at {:?}: eigenvalues {ev:?}", s.q);
                    let r = model::forward_dynamics(&negative, &s.q, &s.qd, &tau);
                    assert_eq!(r, Err(DynamicsError::NotPositiveDefinite), "negative definite M at {s:?}");
                }
            }
        }
    };
}

physics_tests!(exo_parallel);
physics_tests!(exo_parallel_coupler);
