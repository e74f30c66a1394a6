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
//! generated `mass_matrix_and_rhs`. The passive joints are not tracked; their excursions are printed. They start
//! at rest where their visco-elastic moments hold them against gravity, while the actuated joints start on the
//! pattern.
//!
//! Per tick the controller evaluates the model once, at the measured state: one warm-started `solve_closure`
//! and one `mass_matrix_bias_gravity` (the time printed as model evaluation; the plant's own evaluations are not
//! counted). Only the first tick evaluates it eight times more, to predict the start (below); those count in the
//! printed mean. The torque is held for the tick (a zero-order hold), and the hold, not the model, limits the
//! tracking: holding the law's torque at the sample, the matched run's error is 3.0e-4 rad and scales with Δt
//! (1.5e-4 and 7.5e-5 rad at 0.5 and 0.25 ms); neither the integrator's tolerance (1e-11 or 1e-13 give the same)
//! nor the closure's (|Φ| ≤ 1e-12) shows in it. [`Controller::torques`] compensates the hold so that the
//! sampled loop passes through the positions of the continuous law at every sample: it holds a weighted sum of
//! the law's torques at the last four samples, evaluates the law at the measured velocity shifted by a known Δt²
//! term, and at the first two ticks, which have no history, uses the law's torques predicted by the model. The
//! matched run's worst error is then 6.6e-8 rad, at the first sample (t = 1 ms; the price of bringing the
//! state, which starts on the continuous law's trajectory, onto the sampled one), at most 1.5e-8 rad in the rest
//! of the start-up, while the passive toes, started at rest, speed up to the motion of the feet, and 6.4e-9 rad
//! after it; all of it scales with Δt³ (8.5e-9 and 1.1e-9 rad over the whole run at 0.5 and 0.25 ms). Before,
//! the hold was compensated to second order only: holding the mean over the coming tick of the quadratic
//! through the last three torques, with the first tick's history extrapolated backwards at constant
//! acceleration, left 1.5e-6 rad over the whole run (in the first 11 ms) and 8.5e-7 rad after the start-up,
//! scaling with Δt²; the weights of item 2 of [`Controller::torques`] on three torques and the predicted start
//! left 3.2e-7 rad (at 39 ms) and 1.1e-7 rad.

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
/// The start-up: the passive joints start at rest while the actuated ones move with the pattern, and the
/// transient of the fast passive toes decays within this time; the tracking error is also reported without it.
const START_UP: f64 = 0.1;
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

/// The law evaluated at one state: the torques, the accelerations it asks for (passive joints included) and the
/// mass matrix there.
struct Law {
    tau: SVector<f64, NU>,
    acc: V,
    m: SMatrix<f64, DOF, DOF>,
}

/// The controller of the module doc. Per tick it evaluates the model once, at the measured state: one
/// warm-started `solve_closure` and one `mass_matrix_bias_gravity` (nine times at the first tick, see
/// [`Controller::torques`]).
struct Controller {
    closure: Closure,
    actuated: Vec<(usize, usize)>,
    passive: Vec<usize>,
    /// The law's torques at the last three samples, newest first, for the hold (see [`Controller::torques`]);
    /// with the one at the sample under way they make four.
    history: [SVector<f64, NU>; 3],
    /// The number of ticks so far: the first two enter the hold's regime.
    tick: usize,
    /// The law's torque at t = 2 Δt, predicted at the first tick.
    predicted: SVector<f64, NU>,
    /// Whether the law compensates the zero-order hold (see [`Controller::torques`]).
    compensate_hold: bool,
    /// s = M⁻¹ B τ̇ at the coming sample: the slope of the acceleration that the hold takes away.
    slope: V,
    /// Seconds spent in the generated functions (`solve_closure` and `mass_matrix_bias_gravity`) in the tick
    /// under way.
    spent: f64,
    /// The number of model evaluations so far.
    evaluations: usize,
    /// Seconds spent in the generated functions, per tick.
    model: Vec<f64>,
    /// Seconds spent in the whole law, per tick.
    law: Vec<f64>,
}

impl Controller {
    fn new(p: Params, compensate_hold: bool) -> Controller {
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
        Controller {
            closure: Closure { p, guess: home },
            actuated,
            passive,
            history: [SVector::zeros(); 3],
            tick: 0,
            predicted: SVector::zeros(),
            compensate_hold,
            slope: V::zeros(),
            spent: 0.0,
            evaluations: 0,
            model: Vec::new(),
            law: Vec::new(),
        }
    }

    /// The torque to hold over the tick that starts at t in the measured state x.
    ///
    /// The law (a PD on the errors measured at the sample with the reference acceleration as feedforward, and
    /// the partial feedback linearisation) gives the torque τ_k that the continuous law would apply at this
    /// sample. With the torque τ̄ held for Δt = 1 ms, the sampled loop departs from the continuous one by δ, with
    /// δ̈ = M⁻¹ B (τ̄ − τ(t)) within a tick (τ(t) the continuous law's torque). With `compensate_hold`, τ̄ and the
    /// state at which the law is evaluated are chosen so that δ = 0 at every sample up to terms of order Δt³,
    /// so the positions pass through those of the continuous law, which tracks the pattern exactly:
    ///
    /// 1. δ̇ cannot vanish at the samples as well: τ̄ is constant where τ(t) has a slope, so within a tick the
    ///    velocity departs from the continuous law's by a parabola, and the positions agree at both ends of the
    ///    tick only if the sampled velocity is the continuous law's minus s Δt² / 12, with s = M⁻¹ B τ̇ (the next
    ///    term is of order Δt⁴). So the law is evaluated at q̇ + s Δt² / 12, with s extrapolated to this sample
    ///    from the last torques (the cubic through four once there are four) and the last sample's M; pulling
    ///    the measured q̇ to q̇_ref instead holds a position error of about (2/ω) s Δt² / 12.
    /// 2. The torque that keeps δ = 0 at the next sample with that offset is not the mean of τ(t) over the tick.
    ///    Taking M⁻¹ B as constant over a tick, δ = 0 at every sample needs (τ̄_k + τ̄_{k+1}) / 2 = the second
    ///    difference (E − 2 + E⁻¹) / Δt² of the continuous positions, with the shift E = exp(Δt d/dt), so
    ///    τ̄ = 2 (E − 1)² / ((E + 1) (Δt d/dt)²) τ = τ + τ̇ Δt / 2 + τ̈ Δt² / 12 + O(Δt⁴). The mean over the
    ///    tick has τ̈ Δt² / 6 instead and leaves an error of order Δt² (8.5e-7 rad here). There is no Δt³ term,
    ///    so with τ̇ and τ̈ from the cubic through the last four samples, τ̄ = (25 τ_k − 23 τ_{k−1} +
    ///    13 τ_{k−2} − 3 τ_{k−3}) / 12 is right to order Δt⁴; at the third tick, from the quadratic through
    ///    three, τ̄ = (11 τ_k − 7 τ_{k−1} + 2 τ_{k−2}) / 6 (right to order Δt³; used throughout, it leaves
    ///    3.2e-7 rad).
    /// 3. The first two ticks have no history, and the state at t = 0 is the continuous law's own, without the
    ///    offset of item 1. The first tick predicts the law's torques at Δt and 2 Δt with the model
    ///    ([`Controller::predict`]), and the first two held torques bring the state onto the offset by t = 2 Δt:
    ///    τ̄_0 = τ_0 + 3/8 τ̇ Δt + τ̈ Δt² / 12 with the law at the measured q̇; then, since the velocity at
    ///    t = Δt is the continuous law's minus s Δt² / 8, the law at q̇ + s Δt² / 8 and τ̄_1 = τ_1 +
    ///    13/24 τ̇ Δt + τ̈ Δt² / 24 (δ is s Δt³ / 48 at t = Δt, 6.6e-8 rad here, and 5e-9 rad at t = 2 Δt).
    ///
    /// Without `compensate_hold`, τ̄ = τ_k with the law at the measured state.
    fn torques(&mut self, x: &State, t: f64, crank_ratio: f64) -> Result<SVector<f64, NU>, String> {
        let clock = Instant::now();
        self.spent = 0.0;
        let h = DT;
        let (tau, held) = if !self.compensate_hold {
            let now = self.law_at(x, t, crank_ratio, 0.0)?;
            (now.tau, now.tau)
        } else if self.tick == 0 {
            // The state is the continuous law's own: no velocity offset yet.
            let now = self.law_at(x, t, crank_ratio, 0.0)?;
            let (one, two) = self.predict(x, t, crank_ratio, &now)?;
            let rate = (one * 4.0 - now.tau * 3.0 - two) / (2.0 * h);
            let curvature = (now.tau - one * 2.0 + two) / (h * h);
            self.predicted = two;
            self.slope = self.acceleration_of(&now.m, &(rate + curvature * h))?;
            (now.tau, now.tau + rate * (3.0 * h / 8.0) + curvature * (h * h / 12.0))
        } else if self.tick == 1 {
            let now = self.law_at(x, t, crank_ratio, 1.0 / 8.0)?;
            let (last, next) = (self.history[0], self.predicted);
            let rate = (next - last) / (2.0 * h);
            let curvature = (last - now.tau * 2.0 + next) / (h * h);
            self.slope = self.acceleration_of(&now.m, &(rate + curvature * h))?;
            (now.tau, now.tau + rate * (13.0 * h / 24.0) + curvature * (h * h / 24.0))
        } else {
            let now = self.law_at(x, t, crank_ratio, 1.0 / 12.0)?;
            let [last, before, oldest] = self.history;
            // The cubic through the last four samples from the fourth tick on; at the third, the quadratic.
            let (rate, held) = if self.tick >= 3 {
                (
                    (now.tau * 26.0 - last * 57.0 + before * 42.0 - oldest * 11.0) / (6.0 * h),
                    (now.tau * 25.0 - last * 23.0 + before * 13.0 - oldest * 3.0) / 12.0,
                )
            } else {
                (
                    (now.tau * 5.0 - last * 8.0 + before * 3.0) / (2.0 * h),
                    (now.tau * 11.0 - last * 7.0 + before * 2.0) / 6.0,
                )
            };
            self.slope = self.acceleration_of(&now.m, &rate)?;
            (now.tau, held)
        };
        self.history = [tau, self.history[0], self.history[1]];
        self.tick += 1;
        self.model.push(self.spent);
        self.law.push(clock.elapsed().as_secs_f64());
        Ok(held)
    }

    /// The law's torques at the next two samples, t + Δt and t + 2 Δt, predicted from the state x at t by
    /// integrating the controller's own model under the continuous law, one step of the classical Runge–Kutta
    /// method a tick (two to eight steps a tick give the same tracking to four digits); `now` is the law at x.
    fn predict(
        &mut self,
        x: &State,
        t: f64,
        crank_ratio: f64,
        now: &Law,
    ) -> Result<(SVector<f64, NU>, SVector<f64, NU>), String> {
        let h = DT;
        let derivative = |x: &State, acc: &V| {
            let mut d = State::zeros();
            for k in 0..DOF {
                d[k] = x[DOF + k];
                d[DOF + k] = acc[k];
            }
            d
        };
        let (mut y, mut acc, mut at) = (*x, now.acc, t);
        let mut torques = [SVector::zeros(); 2];
        for torque in &mut torques {
            let k1 = derivative(&y, &acc);
            let y2 = y + k1 * (h / 2.0);
            let k2 = derivative(&y2, &self.law_at(&y2, at + h / 2.0, crank_ratio, 0.0)?.acc);
            let y3 = y + k2 * (h / 2.0);
            let k3 = derivative(&y3, &self.law_at(&y3, at + h / 2.0, crank_ratio, 0.0)?.acc);
            let y4 = y + k3 * h;
            let k4 = derivative(&y4, &self.law_at(&y4, at + h, crank_ratio, 0.0)?.acc);
            y += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
            at += h;
            let end = self.law_at(&y, at, crank_ratio, 0.0)?;
            acc = end.acc;
            *torque = end.tau;
        }
        Ok((torques[0], torques[1]))
    }

    /// The accelerations M⁻¹ B τ̇ that a rate of the torques gives.
    fn acceleration_of(&self, m: &SMatrix<f64, DOF, DOF>, rate: &SVector<f64, NU>) -> Result<V, String> {
        let mut force = V::zeros();
        for &(a, j) in &self.actuated {
            force[a] = rate[j];
        }
        Ok(m.cholesky().ok_or("M is not positive definite")?.solve(&force))
    }

    /// The law at the state x and time t, evaluated at the velocity q̇ + c s Δt² (`offset` = c; see
    /// [`Controller::torques`]).
    fn law_at(&mut self, x: &State, t: f64, crank_ratio: f64, offset: f64) -> Result<Law, String> {
        let (qi, measured) = split(x);
        let qd = measured + self.slope * (offset * DT * DT);
        let evaluation = Instant::now();
        let q = self.closure.close(&qi)?;
        let (m, bias, g) = model::mass_matrix_bias_gravity(&self.closure.p, &q, &qd);
        self.spent += evaluation.elapsed().as_secs_f64();
        self.evaluations += 1;
        let n = bias + g - passive_moments(&qi, &qd);
        let (r, rd, rdd) = reference(t, crank_ratio);
        let mut want = V::zeros();
        for &(k, _) in &self.actuated {
            want[k] = rdd[k] + 2.0 * OMEGA * (rd[k] - qd[k]) + OMEGA * OMEGA * (r[k] - qi[k]);
        }
        // The partial feedback linearisation: the passive accelerations that the desired actuated ones imply.
        let mut muu = SMatrix::<f64, NP, NP>::zeros();
        let mut rhs = SVector::<f64, NP>::zeros();
        for (i, &u) in self.passive.iter().enumerate() {
            for (j, &w) in self.passive.iter().enumerate() {
                muu[(i, j)] = m[(u, w)];
            }
            rhs[i] = -n[u] - self.actuated.iter().map(|&(a, _)| m[(u, a)] * want[a]).sum::<f64>();
        }
        let passive_acc = muu.cholesky().ok_or("M_uu is not positive definite")?.solve(&rhs);
        let mut acc = want;
        for (i, &u) in self.passive.iter().enumerate() {
            acc[u] = passive_acc[i];
        }
        let full = m * acc + n;
        let mut tau = SVector::<f64, NU>::zeros();
        for &(a, j) in &self.actuated {
            tau[j] = full[a];
        }
        Ok(Law { tau, acc, m })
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
    /// The worst tracking error from [`START_UP`] on.
    worst_after_start: f64,
    peak_torque: SVector<f64, NU>,
    passive_excursion: f64,
    /// The median and mean seconds per tick of the whole law, and of its model evaluation.
    control_time: (f64, f64),
    model_time: (f64, f64),
    /// The controller's model evaluations (each one `solve_closure` and one `mass_matrix_bias_gravity`) and
    /// its ticks.
    evaluations: usize,
    ticks: usize,
}

/// The median and the mean of a list of durations.
fn median_and_mean(v: &[f64]) -> (f64, f64) {
    let mut sorted = v.to_vec();
    sorted.sort_by(f64::total_cmp);
    let median = sorted.get(sorted.len() / 2).copied().unwrap_or(0.0);
    (median, v.iter().sum::<f64>() / v.len().max(1) as f64)
}

/// One closed-loop run: the plant with `plant` parameters, the controller with `model_params`.
fn run(label: &str, plant: Params, model_params: Params, compensate_hold: bool) -> Result<Run, String> {
    let home = model::solve_closure(&plant, &V::zeros(), &home_guess()).map_err(|e| e.to_string())?;
    // The crank's velocity ratio at home: q̇3 = G q̇1 for each hip.
    let unit = V::from_fn(|k, _| if model::VELOCITIES[k] == "qr1" { 1.0 } else { 0.0 });
    let rates = model::dependent_velocities(&plant, &home, &unit);
    let ratio = rates[model::DEPENDENT.iter().position(|d| *d == "qr3").unwrap_or(0)];
    let mut controller = Controller::new(model_params, compensate_hold);
    let mut plant_closure = Closure { p: plant, guess: home };
    let (r0, rd0, _) = reference(0.0, ratio);
    let mut x = State::zeros();
    for k in 0..DOF {
        x[k] = r0[k];
        x[DOF + k] = rd0[k];
    }
    // The passive joints start at rest where their visco-elastic moments hold them against gravity.
    {
        for _ in 0..50 {
            let (qi, _) = split(&x);
            let q = plant_closure.close(&qi)?;
            let g = model::gravity(&plant_closure.p, &q);
            for k in 0..DOF {
                let name = model::VELOCITIES[k];
                let stiffness = if name.ends_with('5') {
                    HIP_ROTATION.0
                } else if name.ends_with('9') {
                    MTP.0
                } else {
                    0.0
                };
                if stiffness > 0.0 {
                    x[k] = -g[k] / stiffness;
                }
            }
        }
    }
    let options = Options { rtol: 1e-11, atol: 1e-11, ..Options::default() };
    let steps = (DURATION / DT).round() as usize;
    let mut out = Run {
        label: label.to_string(),
        times: Vec::new(),
        angles: Vec::new(),
        torques: Vec::new(),
        worst_error: 0.0,
        worst_after_start: 0.0,
        peak_torque: SVector::zeros(),
        passive_excursion: 0.0,
        control_time: (0.0, 0.0),
        model_time: (0.0, 0.0),
        evaluations: 0,
        ticks: 0,
    };
    for step in 0..steps {
        let t = step as f64 * DT;
        let tau = controller.torques(&x, t, ratio)?;
        let (r, _, _) = reference(t, ratio);
        let (qi, _) = split(&x);
        for &(k, _) in &controller.actuated {
            out.worst_error = out.worst_error.max((qi[k] - r[k]).abs());
            if t >= START_UP {
                out.worst_after_start = out.worst_after_start.max((qi[k] - r[k]).abs());
            }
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
    out.model_time = median_and_mean(&controller.model);
    out.control_time = median_and_mean(&controller.law);
    out.evaluations = controller.evaluations;
    out.ticks = controller.law.len();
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
        let r = run(label, plant, model_params, true)?;
        let path = plot(&r, file, &folder)?;
        let _ = writeln!(report, "{label}");
        let _ = writeln!(
            report,
            "  worst tracking error of the actuated coordinates: {:.3e} rad ({:.3e} rad from t = {START_UP} s on, after the start-up)",
            r.worst_error, r.worst_after_start
        );
        let _ = writeln!(
            report,
            "  largest excursion of the passive joints (hip rotation, MTP): {:.3e} rad",
            r.passive_excursion
        );
        let _ = writeln!(
            report,
            "  per 1 ms control step: model evaluation ({} evaluations of one solve_closure and one mass_matrix_bias_gravity in {} steps) {:.2} us median, {:.2} us mean; the whole law {:.2} us median, {:.2} us mean",
            r.evaluations,
            r.ticks,
            r.model_time.0 * 1e6,
            r.model_time.1 * 1e6,
            r.control_time.0 * 1e6,
            r.control_time.1 * 1e6,
        );
        for (j, name) in model::INPUTS.iter().enumerate() {
            let _ = writeln!(report, "  peak |{name}|: {:.2} N m", r.peak_torque[j]);
        }
        let _ = writeln!(report, "  plot: {}", path.display());
    }
    // The same matched run without the compensation of the hold, to show what it removes.
    let without = run("matched, no hold compensation", plant, model::SUBJECT_180CM_80KG, false)?;
    let _ = writeln!(
        report,
        "matched, holding the law's torque at the sample instead (no hold compensation): worst tracking error {:.3e} rad ({:.3e} rad after the start-up)",
        without.worst_error, without.worst_after_start
    );
    print!("{report}");
    Ok(())
}
