//! Computed torque plus PD feedback on the whole ETMICAE (`generated::etmicae`, both legs, 14 independent and 4
//! dependent coordinates), at 1 kHz, following a walking-like pattern of both legs.
//!
//! Run with `cargo run --release -p simulate --example etmicae_control` (optionally followed by an output
//! folder, default `target/etmicae_control`). The plant is the generated forward dynamics of one subject,
//! integrated by the DOPRI5 of `simulate::dopri` between control ticks with the torques held (zero-order hold),
//! its loops closed by `solve_closure` at every evaluation, warm-started. The controller knows the model of one
//! subject: first another subject than the plant's (a parameter mismatch), then the plant's own.
//!
//! The pattern. One gait cycle per second; the left leg half a cycle behind the right. The curves are smooth
//! periodic approximations (two harmonics each), made here, of the ranges and timing of the sagittal joint angles
//! of normal walking in Winter, *Biomechanics and Motor Control of Human Movement* (4th ed., 2009, Ch. 1 and the
//! appendix's gait data): hip flexion about +25° at heel strike to −10° near 55 % of the cycle, knee flexion
//! about 15° in loading and 60° in swing, ankle between 10° of dorsiflexion and 15° of plantarflexion; small
//! abduction and inversion sways of 3° and 2°. They are not fitted to the data. The hip is driven through its
//! four-bar: the actuated coordinate is the crank angle q1, whose reference is the hip curve divided by the
//! four-bar's velocity ratio at the home pose (the loop is nearly a parallelogram there).
//!
//! The controller. Table 1 leaves hip rotation and the MTP joint passive, so the law is the collocated partial
//! feedback linearisation: with a the actuated and u the passive velocities, q̈_a = q̈_ref + K_d ė + K_p e,
//! q̈_u = −M_uu⁻¹ (M_ua q̈_a + n_u) and τ = M_aa q̈_a + M_au q̈_u + n_a, with n = h + g − τ_p, where τ_p are
//! visco-elastic moments at the passive joints that the plant and the controller both include (an assumption
//! of the example, see [`HIP_ROTATION`]); the plant's accelerations are M⁻¹ (B τ − h − g + τ_p) from the
//! generated `mass_matrix_and_rhs`. Because the torques are
//! held for a tick, the law is evaluated at the state predicted for the middle of the tick and with the reference
//! there, which removes the hold's first-order error. The passive joints are not tracked; their excursions are
//! printed.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use generated::etmicae as model;
use model::{Params, DOF, NQ, NU};
use nalgebra::{SMatrix, SVector};
use plotters::prelude::*;
use simulate::dopri::{integrate, Options};

/// The plant's state: the independent coordinates and their rates.
type State = SVector<f64, { 2 * DOF }>;
type Q = SVector<f64, NQ>;
type V = SVector<f64, DOF>;
/// The number of passive joints (hip rotation and MTP of each leg).
const NP: usize = DOF - NU;

/// The control period, 1 kHz.
const DT: f64 = 1e-3;
/// The length of each run: two gait cycles.
const DURATION: f64 = 2.0;
/// The PD gains: natural frequency 50 rad/s, critically damped.
const OMEGA: f64 = 50.0;

/// The passive joints' visco-elastic moments, stiffness [N m/rad] and damping [N m s/rad]: an assumption of this
/// example (the model has no springs), standing in for the ligaments and soft tissue that keep a real hip from
/// turning freely about the thigh and real toes from flailing; without them the passive joints of the free leg
/// whirl, driven by the actuated ones.
const HIP_ROTATION: (f64, f64) = (20.0, 1.0);
const MTP: (f64, f64) = (0.5, 0.03);

/// The passive moments −k q − c q̇ on the passive joints, as generalised forces.
fn passive_moments(qi: &V, qd: &V) -> V {
    V::from_fn(|k, _| {
        let name = model::VELOCITIES[k];
        let (stiffness, damping) = if name.ends_with('5') {
            HIP_ROTATION
        } else if name.ends_with('9') {
            MTP
        } else {
            (0.0, 0.0)
        };
        -stiffness * qi[k] - damping * qd[k]
    })
}

/// A periodic curve c + Σ a_k cos(2π k t / T − φ_k) in degrees, with its first two derivatives in radians.
struct Curve {
    mean: f64,
    harmonics: &'static [(f64, f64)],
}

impl Curve {
    /// The value, rate and acceleration at t for a cycle of 1 s, delayed by `shift` cycles, times `sign`.
    fn at(&self, t: f64, shift: f64, sign: f64) -> (f64, f64, f64) {
        let w = 2.0 * core::f64::consts::PI;
        let (mut x, mut v, mut a) = (self.mean, 0.0, 0.0);
        for (k, &(amp, phase)) in self.harmonics.iter().enumerate() {
            let kw = (k + 1) as f64 * w;
            let arg = kw * (t - shift) - phase;
            x += amp * arg.cos();
            v -= amp * kw * arg.sin();
            a -= amp * kw * kw * arg.cos();
        }
        let r = sign * core::f64::consts::PI / 180.0;
        (x * r, v * r, a * r)
    }
}

const HIP: Curve = Curve { mean: 7.5, harmonics: &[(17.0, 0.3), (2.5, 1.0)] };
const KNEE: Curve = Curve { mean: 22.0, harmonics: &[(20.0, 4.4), (9.0, 1.9)] };
const ANKLE: Curve = Curve { mean: -1.0, harmonics: &[(8.0, 3.2), (5.0, 2.5)] };
const ABDUCTION: Curve = Curve { mean: 0.0, harmonics: &[(3.0, 0.0)] };
const INVERSION: Curve = Curve { mean: 0.0, harmonics: &[(2.0, 1.5)] };

/// The positions in `qd` of a coordinate, by name.
fn velocity(name: &str) -> usize {
    model::VELOCITIES.iter().position(|v| *v == name).unwrap_or_else(|| panic!("no velocity {name}"))
}

/// The reference of every independent coordinate at t (zero for the passive ones): value, rate, acceleration.
fn reference(t: f64, crank_ratio: f64) -> (V, V, V) {
    let (mut x, mut v, mut a) = (V::zeros(), V::zeros(), V::zeros());
    for (side, shift) in [("r", 0.0), ("l", 0.5)] {
        // Hip flexion is +z; knee flexion turns the shank back, so it is −z; dorsiflexion is +z.
        let joints: [(&str, &Curve, f64); 5] = [
            ("1", &HIP, 1.0 / crank_ratio),
            ("4", &ABDUCTION, 1.0),
            ("6", &KNEE, -1.0),
            ("7", &ANKLE, 1.0),
            ("8", &INVERSION, 1.0),
        ];
        for (number, curve, sign) in joints {
            let k = velocity(&format!("q{side}{number}"));
            (x[k], v[k], a[k]) = curve.at(t, shift, sign);
        }
    }
    (x, v, a)
}

/// A model's loop closure, warm-started from the last pose it closed.
struct Closure {
    p: Params,
    guess: Q,
}

impl Closure {
    fn close(&mut self, qi: &V) -> Result<Q, String> {
        let q = model::solve_closure(&self.p, qi, &self.guess).map_err(|e| format!("closure: {e}"))?;
        self.guess = q;
        Ok(q)
    }
}

/// The partial feedback linearisation of the module doc at (q, qd) for the desired actuated accelerations.
struct Controller {
    closure: Closure,
    actuated: Vec<(usize, usize)>,
    passive: Vec<usize>,
    /// Seconds spent in the generated functions: closing the loops, and M, h, g.
    closing: f64,
    dynamics: f64,
}

impl Controller {
    fn new(p: Params) -> Controller {
        // B is a selection: input j drives velocity `row`, found from the input matrix at the home pose.
        let home = model::solve_closure(&p, &V::zeros(), &home_guess()).unwrap_or_else(|_| home_guess());
        let b = model::input_matrix(&p, &home);
        let mut actuated = Vec::new();
        for j in 0..NU {
            let row = (0..DOF).max_by(|&x, &y| b[(x, j)].abs().total_cmp(&b[(y, j)].abs())).unwrap_or(0);
            assert!((b[(row, j)] - 1.0).abs() < 1e-12, "input {j} is a unit generalised force");
            actuated.push((row, j));
        }
        let passive = (0..DOF).filter(|k| !actuated.iter().any(|(r, _)| r == k)).collect();
        Controller { closure: Closure { p, guess: home }, actuated, passive, closing: 0.0, dynamics: 0.0 }
    }

    /// The accelerations and torques of the law at (qi, qd) for the desired actuated accelerations `want`.
    fn law(&mut self, qi: &V, qd: &V, want: &V) -> Result<(V, SVector<f64, NU>), String> {
        let clock = Instant::now();
        let q = self.closure.close(qi)?;
        let closed = Instant::now();
        let (m, h, g) = model::mass_matrix_bias_gravity(&self.closure.p, &q, qd);
        self.closing += (closed - clock).as_secs_f64();
        self.dynamics += closed.elapsed().as_secs_f64();
        let n = h + g - passive_moments(qi, qd);
        let mut muu = SMatrix::<f64, NP, NP>::zeros();
        let mut rhs = SVector::<f64, NP>::zeros();
        for (i, &u) in self.passive.iter().enumerate() {
            for (j, &w) in self.passive.iter().enumerate() {
                muu[(i, j)] = m[(u, w)];
            }
            rhs[i] = -n[u] - self.actuated.iter().map(|&(a, _)| m[(u, a)] * want[a]).sum::<f64>();
        }
        let passive_acc = muu.cholesky().ok_or("M_uu is not positive definite")?.solve(&rhs);
        let mut acc = *want;
        for (i, &u) in self.passive.iter().enumerate() {
            acc[u] = passive_acc[i];
        }
        let full = m * acc + n;
        let mut tau = SVector::<f64, NU>::zeros();
        for &(a, j) in &self.actuated {
            tau[j] = full[a];
        }
        Ok((acc, tau))
    }

    /// The torques for the measured state: the PD law on the measured error (fixed for the tick) with the
    /// reference accelerations along the tick, averaged over the tick by Simpson's rule at the states predicted
    /// for its start, middle and end (the accelerations of the prediction, passive joints included, come from the
    /// law at the measured state). Holding this average removes the hold's error to third order in the period.
    fn torques(&mut self, x: &State, t: f64, crank_ratio: f64) -> Result<SVector<f64, NU>, String> {
        let (qi, qd) = split(x);
        let (r, rd, _) = reference(t, crank_ratio);
        let want_at = |s: f64| {
            let (_, _, rdd) = reference(t + s * DT, crank_ratio);
            let mut want = V::zeros();
            for &(k, _) in &self.actuated {
                want[k] = rdd[k] + 2.0 * OMEGA * (rd[k] - qd[k]) + OMEGA * OMEGA * (r[k] - qi[k]);
            }
            want
        };
        let (want0, want_mid, want1) = (want_at(0.0), want_at(0.5), want_at(1.0));
        // The states of the prediction follow the law's own accelerations, as a midpoint rule would.
        let (acc0, tau0) = self.law(&qi, &qd, &want0)?;
        let h = DT / 2.0;
        let (acc_mid, tau_mid) = self.law(&(qi + qd * h + acc0 * (h * h / 2.0)), &(qd + acc0 * h), &want_mid)?;
        let (_, tau1) = self.law(&(qi + qd * DT + acc_mid * (DT * DT / 2.0)), &(qd + acc_mid * DT), &want1)?;
        Ok((tau0 + tau_mid * 4.0 + tau1) / 6.0)
    }
}

fn home_guess() -> Q {
    Q::from_fn(|i, _| if model::COORDINATES[i].ends_with('2') { core::f64::consts::FRAC_PI_2 } else { 0.0 })
}

fn split(x: &State) -> (V, V) {
    (V::from_fn(|k, _| x[k]), V::from_fn(|k, _| x[DOF + k]))
}

/// What one run gives.
struct Run {
    label: String,
    times: Vec<f64>,
    angles: Vec<Q>,
    torques: Vec<SVector<f64, NU>>,
    worst_error: f64,
    peak_torque: SVector<f64, NU>,
    passive_excursion: f64,
    control_time: f64,
    closing_time: f64,
    dynamics_time: f64,
}

/// One closed-loop run: the plant with `plant` parameters, the controller with `model_params`.
fn run(label: &str, plant: Params, model_params: Params) -> Result<Run, String> {
    let home = model::solve_closure(&plant, &V::zeros(), &home_guess()).map_err(|e| e.to_string())?;
    // The crank's velocity ratio at home: q̇3 = G q̇1 for each hip.
    let unit = V::from_fn(|k, _| if model::VELOCITIES[k] == "qr1" { 1.0 } else { 0.0 });
    let rates = model::dependent_velocities(&plant, &home, &unit);
    let ratio = rates[model::DEPENDENT.iter().position(|d| *d == "qr3").unwrap_or(0)];
    let mut controller = Controller::new(model_params);
    let mut plant_closure = Closure { p: plant, guess: home };
    let (r0, rd0, _) = reference(0.0, ratio);
    let mut x = State::zeros();
    for k in 0..DOF {
        x[k] = r0[k];
        x[DOF + k] = rd0[k];
    }
    let options = Options { rtol: 1e-11, atol: 1e-11, ..Options::default() };
    let steps = (DURATION / DT).round() as usize;
    let mut out = Run {
        label: label.to_string(),
        times: Vec::new(),
        angles: Vec::new(),
        torques: Vec::new(),
        worst_error: 0.0,
        peak_torque: SVector::zeros(),
        passive_excursion: 0.0,
        control_time: 0.0,
        closing_time: 0.0,
        dynamics_time: 0.0,
    };
    let mut control = 0.0;
    for step in 0..steps {
        let t = step as f64 * DT;
        let clock = Instant::now();
        let tau = controller.torques(&x, t, ratio)?;
        control += clock.elapsed().as_secs_f64();
        let (r, _, _) = reference(t, ratio);
        let (qi, _) = split(&x);
        for &(k, _) in &controller.actuated {
            out.worst_error = out.worst_error.max((qi[k] - r[k]).abs());
        }
        for &k in &controller.passive {
            out.passive_excursion = out.passive_excursion.max(qi[k].abs());
        }
        out.peak_torque = out.peak_torque.zip_map(&tau, |a, b| a.max(b.abs()));
        out.times.push(t);
        let q_full = plant_closure.close(&qi)?;
        out.angles.push(q_full);
        out.torques.push(tau);
        let mut last = x;
        integrate(
            |_, y: &State| {
                let (qi, qd) = split(y);
                let q = plant_closure.close(&qi)?;
                let (m, rhs) = model::mass_matrix_and_rhs(&plant_closure.p, &q, &qd, &tau);
                let qdd = m.cholesky().ok_or("M is not positive definite")?.solve(&(rhs + passive_moments(&qi, &qd)));
                let mut dy = State::zeros();
                for k in 0..DOF {
                    dy[k] = qd[k];
                    dy[DOF + k] = qdd[k];
                }
                Ok(dy)
            },
            t,
            x,
            t + DT,
            DT,
            &options,
            |_, y| {
                last = *y;
                Ok(())
            },
        )?;
        x = last;
    }
    out.control_time = control / steps as f64;
    out.closing_time = controller.closing / steps as f64;
    out.dynamics_time = controller.dynamics / steps as f64;
    Ok(out)
}

/// Plots the actuated right-leg angles and their torques of one run as an SVG file.
fn plot(run: &Run, file: &str, folder: &std::path::Path) -> Result<PathBuf, String> {
    let path = folder.join(format!("{}.svg", file));
    let shown = path.clone();
    let root = SVGBackend::new(&path, (900, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (top, bottom) = root.split_vertically(350);
    let joints = ["qr1", "qr4", "qr6", "qr7", "qr8"];
    let inputs =
        ["tau_r_hip_flexion", "tau_r_hip_abduction", "tau_r_knee", "tau_r_ankle_flexion", "tau_r_ankle_inversion"];
    let colours = [RED, BLUE, GREEN, MAGENTA, BLACK];
    let series = |f: &dyn Fn(usize, usize) -> f64, n: usize| -> (f64, f64) {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for i in 0..run.times.len() {
            for j in 0..n {
                lo = lo.min(f(i, j));
                hi = hi.max(f(i, j));
            }
        }
        (lo - 0.05 * (hi - lo).abs().max(1e-9), hi + 0.05 * (hi - lo).abs().max(1e-9))
    };
    let angle = |i: usize, j: usize| {
        let k = model::COORDINATES.iter().position(|c| *c == joints[j]).unwrap_or(0);
        run.angles[i][k].to_degrees()
    };
    let torque = |i: usize, j: usize| {
        let k = model::INPUTS.iter().position(|c| *c == inputs[j]).unwrap_or(0);
        run.torques[i][k]
    };
    for (area, title, f, names, unit) in [
        (&top, "right leg: actuated coordinates", &angle as &dyn Fn(usize, usize) -> f64, &joints[..], "deg"),
        (&bottom, "right leg: torques", &torque as &dyn Fn(usize, usize) -> f64, &inputs[..], "N m"),
    ] {
        let (lo, hi) = series(f, names.len());
        let mut chart = ChartBuilder::on(area)
            .caption(format!("{} — {title}", run.label), ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..DURATION, lo..hi)
            .map_err(|e| e.to_string())?;
        chart.configure_mesh().x_desc("t [s]").y_desc(unit).draw().map_err(|e| e.to_string())?;
        for (j, name) in names.iter().enumerate() {
            let colour = colours[j];
            chart
                .draw_series(LineSeries::new((0..run.times.len()).map(|i| (run.times[i], f(i, j))), &colour))
                .map_err(|e| e.to_string())?
                .label(*name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 15, y)], colour));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE)
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(shown)
}

fn main() -> Result<(), String> {
    let folder = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "target/etmicae_control".to_string()));
    std::fs::create_dir_all(&folder).map_err(|e| e.to_string())?;
    let plant = model::SUBJECT_180CM_80KG;
    let runs = [
        ("mismatched", "mismatched: plant 1.80 m 80 kg, model 1.70 m 60 kg", model::SUBJECT_170CM_60KG),
        ("matched", "matched: plant and model 1.80 m 80 kg", model::SUBJECT_180CM_80KG),
    ];
    let mut report = String::new();
    for (file, label, model_params) in runs {
        let r = run(label, plant, model_params)?;
        let path = plot(&r, file, &folder)?;
        let _ = writeln!(report, "{label}");
        let _ = writeln!(report, "  worst tracking error of the actuated coordinates: {:.3e} rad", r.worst_error);
        let _ = writeln!(
            report,
            "  largest excursion of the passive joints (hip rotation, MTP): {:.3e} rad",
            r.passive_excursion
        );
        let _ = writeln!(
            report,
            "  per 1 ms step: {:.2} us in all, of which {:.2} us in mass_matrix_bias_gravity (3 calls) and {:.2} us in solve_closure (3 calls)",
            r.control_time * 1e6,
            r.dynamics_time * 1e6,
            r.closing_time * 1e6
        );
        for (j, name) in model::INPUTS.iter().enumerate() {
            let _ = writeln!(report, "  peak |{name}|: {:.2} N m", r.peak_torque[j]);
        }
        let _ = writeln!(report, "  plot: {}", path.display());
    }
    print!("{report}");
    Ok(())
}
