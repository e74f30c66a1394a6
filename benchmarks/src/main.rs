//! The timing table of the generated dynamics, for `cargo xtask bench` and `benchmarks/peers/run`:
//! `benchmarks ns [--batches K] [--fastest | --short]` prints `model<TAB>function<TAB>ns per call<TAB>operations<TAB>sin_cos
//! calls` lines (the operations count each sin_cos call once; the last column says how many there are; a function
//! name ending in `@const` is timed with the parameters known at compile time, as the peers' C has them, and one
//! ending in `@f32` in single precision; the time is the median batch, or with `--fastest` the fastest, which a
//! loaded machine disturbs less when two builds are compared, or with `--short` the fastest of 2,000 short batches
//! of about 20 µs, which the peer script sets beside the peers' drivers measured the same way),
//! `benchmarks eval MODEL` prints M, h and g at the benchmark state as JSON, for the peers' oracle check, and
//! `benchmarks derivatives MODEL [--batches K]` times `linearisation_terms`, `forward_dynamics_jacobians` and
//! `regressor` at the benchmark state (the median batch, and the fastest of 2,000 short batches) and prints the
//! times and values as JSON, for `benchmarks/peers/derivatives.py`
//! to set beside Pinocchio's `computeRNEADerivatives`, `computeABADerivatives` and `computeJointTorqueRegressor`.

use std::hint::black_box;
use std::process::ExitCode;

use benchmarks::{batch_samples, fastest_short_batch, for_each_model, state};
use generated::models;

/// (operations, sin_cos calls among them) of one function.
fn ops(counts: &[(&str, usize, usize)], name: &str) -> (usize, usize) {
    counts.iter().find(|(n, ..)| *n == name).map(|(_, c, t)| (*c, *t)).unwrap_or((0, 0))
}

fn plus(a: (usize, usize), b: (usize, usize)) -> (usize, usize) {
    (a.0 + b.0, a.1 + b.1)
}

/// How `benchmarks ns` reads its batches: the median, the fastest, or (`--short`) the fastest of 2,000 short
/// batches of about 20 µs, as the peers' C and C++ drivers also report.
#[derive(Clone, Copy, PartialEq)]
enum Reading {
    Median,
    Fastest,
    Short,
}

/// Nanoseconds per call of `f` under `reading`.
fn ns_per_call<R>(batches: usize, reading: Reading, mut f: impl FnMut() -> R) -> f64 {
    let samples = batch_samples(batches, &mut f);
    match reading {
        Reading::Median => samples[samples.len() / 2],
        Reading::Fastest => samples[0],
        Reading::Short => fastest_short_batch(samples[0], f),
    }
}

fn timings(batches: usize, reading: Reading) {
    macro_rules! time_model {
        ($m:ident $($facts:tt)*) => {{
            use models::$m as m;
            let p = m::PARAMETER_SETS[0].1;
            let (q, qd, qdd, tau) = state::<{ m::NQ }, { m::DOF }, { m::NU }>();
            let name = stringify!($m);
            let c = &m::OPERATION_COUNTS;
            let rows = [
                (
                    "mass_matrix",
                    ns_per_call(batches, reading, || m::mass_matrix(black_box(&p), black_box(&q))),
                    ops(c, "mass_matrix"),
                ),
                (
                    "bias",
                    ns_per_call(batches, reading, || m::bias(black_box(&p), black_box(&q), black_box(&qd))),
                    ops(c, "bias"),
                ),
                (
                    "gravity",
                    ns_per_call(batches, reading, || m::gravity(black_box(&p), black_box(&q))),
                    ops(c, "gravity"),
                ),
                (
                    "mass_matrix+bias+gravity",
                    ns_per_call(batches, reading, || {
                        let (p, q, qd) = (black_box(&p), black_box(&q), black_box(&qd));
                        (m::mass_matrix(p, q), m::bias(p, q, qd), m::gravity(p, q))
                    }),
                    plus(plus(ops(c, "mass_matrix"), ops(c, "bias")), ops(c, "gravity")),
                ),
                (
                    "mass_matrix_bias_gravity",
                    ns_per_call(batches, reading, || {
                        m::mass_matrix_bias_gravity(black_box(&p), black_box(&q), black_box(&qd))
                    }),
                    ops(c, "mass_matrix_bias_gravity"),
                ),
                // The same two with the parameters known to the compiler, as the peers' generated C has them built
                // in: parameter-only subexpressions fold at compile time.
                (
                    "mass_matrix+bias+gravity@const",
                    ns_per_call(batches, reading, || {
                        let (q, qd) = (black_box(&q), black_box(&qd));
                        (m::mass_matrix(&p, q), m::bias(&p, q, qd), m::gravity(&p, q))
                    }),
                    plus(plus(ops(c, "mass_matrix"), ops(c, "bias")), ops(c, "gravity")),
                ),
                (
                    "mass_matrix_bias_gravity@const",
                    ns_per_call(batches, reading, || m::mass_matrix_bias_gravity(&p, black_box(&q), black_box(&qd))),
                    ops(c, "mass_matrix_bias_gravity"),
                ),
                // Single precision, with the parameter set and the state rounded to f32.
                (
                    "mass_matrix_bias_gravity@f32",
                    {
                        let p32 = p.cast::<f32>();
                        let (q32, qd32) = (q.cast::<f32>(), qd.cast::<f32>());
                        ns_per_call(batches, reading, || {
                            m::mass_matrix_bias_gravity(black_box(&p32), black_box(&q32), black_box(&qd32))
                        })
                    },
                    ops(c, "mass_matrix_bias_gravity"),
                ),
                (
                    "inverse_dynamics",
                    ns_per_call(batches, reading, || {
                        m::generalized_forces(black_box(&p), black_box(&q), black_box(&qd), black_box(&qdd))
                    }),
                    ops(c, "generalized_forces"),
                ),
                (
                    "mass_matrix_and_rhs",
                    ns_per_call(batches, reading, || {
                        m::mass_matrix_and_rhs(black_box(&p), black_box(&q), black_box(&qd), black_box(&tau))
                    }),
                    ops(c, "mass_matrix_and_rhs"),
                ),
                (
                    "mass_matrix_and_nonlinear_effects",
                    ns_per_call(batches, reading, || {
                        m::mass_matrix_and_nonlinear_effects(black_box(&p), black_box(&q), black_box(&qd))
                    }),
                    ops(c, "mass_matrix_and_nonlinear_effects"),
                ),
                (
                    "forward_dynamics",
                    ns_per_call(batches, reading, || {
                        m::forward_dynamics(black_box(&p), black_box(&q), black_box(&qd), black_box(&tau))
                    }),
                    ops(c, "mass_matrix_and_rhs"),
                ),
                // The derivatives and the identification functions (forward mode at run time where the equations
                // file says so; counted lane by lane there).
                (
                    "linearisation_terms",
                    ns_per_call(batches, reading, || {
                        m::linearisation_terms(
                            black_box(&p),
                            black_box(&q),
                            black_box(&qd),
                            black_box(&qdd),
                            black_box(&tau),
                        )
                    }),
                    ops(c, "linearisation_terms"),
                ),
                (
                    "regressor",
                    ns_per_call(batches, reading, || {
                        m::regressor(black_box(&p), black_box(&q), black_box(&qd), black_box(&qdd))
                    }),
                    ops(c, "regressor"),
                ),
                (
                    "base_regressor",
                    ns_per_call(batches, reading, || {
                        m::base_regressor(black_box(&p), black_box(&q), black_box(&qd), black_box(&qdd))
                    }),
                    ops(c, "base_regressor"),
                ),
            ];
            for (f, ns, (n, trig)) in rows {
                println!("{name}\t{f}\t{ns:.1}\t{n}\t{trig}");
            }
        }};
    }
    for_each_model!(time_model);
}

fn json_list(v: impl Iterator<Item = f64>) -> String {
    format!("[{}]", v.map(|x| format!("{x:e}")).collect::<Vec<_>>().join(", "))
}

fn eval(model: &str) -> bool {
    let mut found = false;
    macro_rules! eval_model {
        ($m:ident $($facts:tt)*) => {
            if model == stringify!($m) {
                use models::$m as m;
                let p = m::PARAMETER_SETS[0].1;
                let (q, qd, _, _) = state::<{ m::NQ }, { m::DOF }, { m::NU }>();
                let mm = m::mass_matrix(&p, &q);
                let rows: Vec<String> = (0..m::DOF).map(|i| json_list((0..m::DOF).map(|j| mm[(i, j)]))).collect();
                println!(
                    "{{\"M\": [{}], \"bias\": {}, \"gravity\": {}}}",
                    rows.join(", "),
                    json_list(m::bias(&p, &q, &qd).iter().copied()),
                    json_list(m::gravity(&p, &q).iter().copied())
                );
                found = true;
            }
        };
    }
    for_each_model!(eval_model);
    found
}

/// A matrix's entries, row by row, as a JSON list.
fn json_rows<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> String {
    json_list((0..R).flat_map(|i| (0..C).map(move |j| m[(i, j)])))
}

/// The derivatives mode (see the module documentation); false when there is no such model.
fn derivatives(model: &str, batches: usize) -> bool {
    let mut found = false;
    macro_rules! derivatives_of {
        // Pinocchio's derivatives are for trees.
        ($m:ident { loops: true, $($facts:tt)* }) => {};
        ($m:ident $($facts:tt)*) => {
            if model == stringify!($m) {
                use models::$m as m;
                let p = m::PARAMETER_SETS[0].1;
                let (q, qd, qdd, tau) = state::<{ m::NQ }, { m::DOF }, { m::NU }>();
                let lin = || {
                    m::linearisation_terms(black_box(&p), black_box(&q), black_box(&qd), black_box(&qdd), black_box(&tau))
                };
                let fd = || m::forward_dynamics_jacobians(black_box(&p), black_box(&q), black_box(&qd), black_box(&tau));
                let reg = || m::regressor(black_box(&p), black_box(&q), black_box(&qd), black_box(&qdd));
                let (ns_lin, ns_fd, ns_reg) =
                    (ns_per_call(batches, Reading::Median, lin), ns_per_call(batches, Reading::Median, fd), ns_per_call(batches, Reading::Median, reg));
                let fastest = [
                    fastest_short_batch(ns_lin, lin),
                    fastest_short_batch(ns_fd, fd),
                    fastest_short_batch(ns_reg, reg),
                ];
                let (_, dq, dqd) = m::linearisation_terms(&p, &q, &qd, &qdd, &tau);
                let Ok((acc, jq, jqd)) = m::forward_dynamics_jacobians(&p, &q, &qd, &tau) else { return false };
                let y_theta = m::regressor(&p, &q, &qd, &qdd) * m::theta(&p);
                let c = &m::OPERATION_COUNTS;
                println!(
                    "{{\"model\": \"{model}\", \"q\": {}, \"qd\": {}, \"qdd\": {}, \"tau\": {},\n \"ns_linearisation_terms\": {ns_lin:.1}, \"ns_forward_dynamics_jacobians\": {ns_fd:.1}, \"ns_regressor\": {ns_reg:.1},\n \"fastest_ns\": [{:.1}, {:.1}, {:.1}],\n \"ops_linearisation_terms\": {}, \"ops_regressor\": {}, \"ops_mass_matrix_and_rhs\": {},\n \"dtau_dq\": {},\n \"dtau_dv\": {},\n \"ddq_dq\": {},\n \"ddq_dv\": {},\n \"qdd_forward\": {},\n \"regressor_tau\": {},\n \"generalized_forces\": {}}}",
                    json_list(q.iter().copied()),
                    json_list(qd.iter().copied()),
                    json_list(qdd.iter().copied()),
                    json_list(tau.iter().copied()),
                    fastest[0],
                    fastest[1],
                    fastest[2],
                    ops(c, "linearisation_terms").0,
                    ops(c, "regressor").0,
                    ops(c, "mass_matrix_and_rhs").0,
                    json_rows(&(-dq)),
                    json_rows(&(-dqd)),
                    json_rows(&jq),
                    json_rows(&jqd),
                    json_list(acc.iter().copied()),
                    json_list(y_theta.iter().copied()),
                    json_list(m::generalized_forces(&p, &q, &qd, &qdd).iter().copied()),
                );
                found = true;
            }
        };
    }
    for_each_model!(derivatives_of);
    found
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let reading = if args.iter().any(|a| a == "--short") {
        Reading::Short
    } else if args.iter().any(|a| a == "--fastest") {
        Reading::Fastest
    } else {
        Reading::Median
    };
    let rest: Vec<&str> = args.iter().map(String::as_str).filter(|a| *a != "--fastest" && *a != "--short").collect();
    match rest.as_slice() {
        ["ns"] => timings(7, reading),
        ["ns", "--batches", k] => match k.parse::<usize>() {
            Ok(k) if k > 0 => timings(k, reading),
            _ => {
                eprintln!("error: --batches takes a positive integer, not `{k}`");
                return ExitCode::from(2);
            }
        },
        ["eval", model] => {
            if !eval(model) {
                eprintln!(
                    "error: no generated model `{model}`; the models are {}",
                    benchmarks::model_names().join(", ")
                );
                return ExitCode::from(2);
            }
        }
        ["derivatives", model, rest @ ..] => {
            let batches = match rest {
                [] => 7,
                ["--batches", k] => match k.parse::<usize>() {
                    Ok(k) if k > 0 => k,
                    _ => {
                        eprintln!("error: --batches takes a positive integer, not `{k}`");
                        return ExitCode::from(2);
                    }
                },
                _ => {
                    eprintln!("usage: benchmarks derivatives MODEL [--batches K]");
                    return ExitCode::from(2);
                }
            };
            if !derivatives(model, batches) {
                eprintln!(
                    "error: no generated model `{model}` with regular dynamics at the benchmark state; the models are {}",
                    benchmarks::model_names().join(", ")
                );
                return ExitCode::from(2);
            }
        }
        _ => {
            eprintln!("usage: benchmarks ns [--batches K] [--fastest | --short] | eval MODEL | derivatives MODEL [--batches K]");
            return ExitCode::from(2);
        }
    }
    ExitCode::SUCCESS
}
