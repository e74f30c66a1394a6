//! The timing table of the generated dynamics, for `cargo xtask bench` and `benchmarks/peers/run`:
//! `benchmarks ns [--batches K] [--fastest]` prints `model<TAB>function<TAB>ns per call<TAB>operations<TAB>sin_cos
//! calls` lines (the operations count each sin_cos call once; the last column says how many there are; a function
//! name ending in `@const` is timed with the parameters known at compile time, as the peers' C has them, and one
//! ending in `@f32` in single precision; the time is the median batch, or with `--fastest` the fastest, which a
//! loaded machine disturbs less when two builds are compared), and
//! `benchmarks eval MODEL` prints M, h and g at the benchmark state as JSON, for the peers' oracle check.

use std::hint::black_box;
use std::process::ExitCode;

use benchmarks::{batch_samples, for_each_model, state};
use generated::models;

/// (operations, sin_cos calls among them) of one function.
fn ops(counts: &[(&str, usize, usize)], name: &str) -> (usize, usize) {
    counts.iter().find(|(n, ..)| *n == name).map(|(_, c, t)| (*c, *t)).unwrap_or((0, 0))
}

fn plus(a: (usize, usize), b: (usize, usize)) -> (usize, usize) {
    (a.0 + b.0, a.1 + b.1)
}

/// Nanoseconds per call of `f`: the median batch, or the fastest.
fn ns_per_call<R>(batches: usize, fastest: bool, f: impl FnMut() -> R) -> f64 {
    let samples = batch_samples(batches, f);
    samples[if fastest { 0 } else { samples.len() / 2 }]
}

fn timings(batches: usize, fastest: bool) {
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
                    ns_per_call(batches, fastest, || m::mass_matrix(black_box(&p), black_box(&q))),
                    ops(c, "mass_matrix"),
                ),
                (
                    "bias",
                    ns_per_call(batches, fastest, || m::bias(black_box(&p), black_box(&q), black_box(&qd))),
                    ops(c, "bias"),
                ),
                (
                    "gravity",
                    ns_per_call(batches, fastest, || m::gravity(black_box(&p), black_box(&q))),
                    ops(c, "gravity"),
                ),
                (
                    "mass_matrix+bias+gravity",
                    ns_per_call(batches, fastest, || {
                        let (p, q, qd) = (black_box(&p), black_box(&q), black_box(&qd));
                        (m::mass_matrix(p, q), m::bias(p, q, qd), m::gravity(p, q))
                    }),
                    plus(plus(ops(c, "mass_matrix"), ops(c, "bias")), ops(c, "gravity")),
                ),
                (
                    "mass_matrix_bias_gravity",
                    ns_per_call(batches, fastest, || {
                        m::mass_matrix_bias_gravity(black_box(&p), black_box(&q), black_box(&qd))
                    }),
                    ops(c, "mass_matrix_bias_gravity"),
                ),
                // The same two with the parameters known to the compiler, as the peers' generated C has them built
                // in: parameter-only subexpressions fold at compile time.
                (
                    "mass_matrix+bias+gravity@const",
                    ns_per_call(batches, fastest, || {
                        let (q, qd) = (black_box(&q), black_box(&qd));
                        (m::mass_matrix(&p, q), m::bias(&p, q, qd), m::gravity(&p, q))
                    }),
                    plus(plus(ops(c, "mass_matrix"), ops(c, "bias")), ops(c, "gravity")),
                ),
                (
                    "mass_matrix_bias_gravity@const",
                    ns_per_call(batches, fastest, || m::mass_matrix_bias_gravity(&p, black_box(&q), black_box(&qd))),
                    ops(c, "mass_matrix_bias_gravity"),
                ),
                // Single precision, with the parameter set and the state rounded to f32.
                (
                    "mass_matrix_bias_gravity@f32",
                    {
                        let p32 = p.cast::<f32>();
                        let (q32, qd32) = (q.cast::<f32>(), qd.cast::<f32>());
                        ns_per_call(batches, fastest, || {
                            m::mass_matrix_bias_gravity(black_box(&p32), black_box(&q32), black_box(&qd32))
                        })
                    },
                    ops(c, "mass_matrix_bias_gravity"),
                ),
                (
                    "inverse_dynamics",
                    ns_per_call(batches, fastest, || {
                        m::generalized_forces(black_box(&p), black_box(&q), black_box(&qd), black_box(&qdd))
                    }),
                    ops(c, "generalized_forces"),
                ),
                (
                    "mass_matrix_and_rhs",
                    ns_per_call(batches, fastest, || {
                        m::mass_matrix_and_rhs(black_box(&p), black_box(&q), black_box(&qd), black_box(&tau))
                    }),
                    ops(c, "mass_matrix_and_rhs"),
                ),
                (
                    "forward_dynamics",
                    ns_per_call(batches, fastest, || {
                        m::forward_dynamics(black_box(&p), black_box(&q), black_box(&qd), black_box(&tau))
                    }),
                    ops(c, "mass_matrix_and_rhs"),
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

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let fastest = args.iter().any(|a| a == "--fastest");
    let rest: Vec<&str> = args.iter().map(String::as_str).filter(|a| *a != "--fastest").collect();
    match rest.as_slice() {
        ["ns"] => timings(7, fastest),
        ["ns", "--batches", k] => match k.parse::<usize>() {
            Ok(k) if k > 0 => timings(k, fastest),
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
        _ => {
            eprintln!("usage: benchmarks ns [--batches K] [--fastest] | eval MODEL");
            return ExitCode::from(2);
        }
    }
    ExitCode::SUCCESS
}
