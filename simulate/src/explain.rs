//! Diagnostic studies that explain the differences from the paper: gravity at 10 m/s² and other ground links.
//!
//! None of these changes a shipped model; each runs a copy of a plant with one parameter replaced.

use crate::plant::Plant;
use crate::sims::{self, deg, Motion, Phase};
use crate::{paper, plant, Settings};
use nalgebra::Vector2;

/// Sec. 5.1 and the linearised periods of one model and subject with g = 10 m/s².
#[derive(Clone, Debug)]
pub struct Gravity10 {
    /// The model.
    pub model: &'static str,
    /// The parameter set.
    pub set: &'static str,
    /// Sec. 5.1: max |τ1| and max |τ4| in N·m.
    pub sim1_max_abs_tau: [f64; 2],
    /// The linearised periods of q1 and q4 in s.
    pub periods: [f64; 2],
}

/// The rest angle and the periods of a four-bar with one ground link.
#[derive(Clone, Debug)]
pub struct GroundLink {
    /// The model.
    pub model: &'static str,
    /// Why this ground link is listed.
    pub label: String,
    /// The ground link, link 3's pivot from link 1's, in m.
    pub dx: f64,
    /// The ground link's vertical component in m.
    pub dy: f64,
    /// The equilibrium of q1 in degrees.
    pub equilibrium_q1_deg: f64,
    /// The angle of link 3 (and the leg) at that equilibrium in degrees.
    pub q3_deg: f64,
    /// The linearised periods in s.
    pub periods: [f64; 2],
    /// The periods measured on the Sec. 5.2 trajectory in s.
    pub trajectory_periods: [Option<f64>; 2],
}

/// All diagnostic studies.
#[derive(Clone, Debug, Default)]
pub struct Diagnostics {
    /// Every model run, every subject, with g = 10 m/s².
    pub gravity10: Vec<Gravity10>,
    /// The four-bars for the 1.8 m, 80 kg subject with other ground links.
    pub ground_links: Vec<GroundLink>,
}

/// Fresh plants of a generated model or a printed form.
fn fresh(model: &str) -> Option<Vec<Box<dyn Plant>>> {
    plant::plants(model).or_else(|| paper::printed_plants(model))
}

/// Runs the diagnostic studies on the named models.
pub fn diagnose(models: &[&'static str], s: &Settings) -> Result<Diagnostics, String> {
    let mut out = Diagnostics::default();
    let motion1 = Motion {
        amplitude: s.sim1_amplitude_deg.map(deg),
        period: [s.sim1_period; 2],
        phase: Phase::Sine,
        centre: [0.0; 2],
    };
    // The printed forms of the parallelogram behave as the generated parallelograms here, so only the printed
    // four-bar is added to the generated models.
    let gravity_models = models.iter().filter(|m| !m.starts_with("printed") || **m == paper::PRINTED[2]);
    for &model in gravity_models {
        for mut plant in fresh(model).unwrap_or_default() {
            plant.set_gravity(10.0);
            let sim1 = sims::inverse(plant.as_mut(), &motion1, s.sim1_duration, s.dt)?;
            let lin = sims::linearise(plant.as_mut())?;
            out.gravity10.push(Gravity10 {
                model,
                set: plant.set(),
                sim1_max_abs_tau: sim1.max_abs_tau,
                periods: lin.periods,
            });
        }
    }
    let options = crate::dopri::Options { rtol: s.tolerance, atol: s.tolerance, ..Default::default() };
    let start = Vector2::new(deg(s.sim2_start_deg[0]), deg(s.sim2_start_deg[1]));
    for &model in models {
        let Some(mut plant) = fresh(model).and_then(|p| p.into_iter().next()) else { continue };
        let Some((dx0, dy0)) = plant.ground_link() else { continue };
        let evaluate = |plant: &mut dyn Plant, dx: f64, label: String| -> Result<GroundLink, String> {
            plant.set_ground_link(dx, dy0)?;
            let lin = sims::linearise(plant)?;
            plant.set_pose(&Vector2::new(lin.equilibrium_q1, 0.0))?;
            let q3 = plant.full_q().get(2).copied().unwrap_or(f64::NAN);
            let run = sims::direct(plant, start, s.sim2_duration, s.dt, &options)?;
            Ok(GroundLink {
                model,
                label,
                dx,
                dy: dy0,
                equilibrium_q1_deg: lin.equilibrium_q1.to_degrees(),
                q3_deg: q3.to_degrees(),
                periods: lin.periods,
                trajectory_periods: run.periods,
            })
        };
        out.ground_links.push(evaluate(plant.as_mut(), dx0, "shipped: links 1 and 3 parallel at q1 = 0".into())?);
        out.ground_links.push(evaluate(plant.as_mut(), 0.0, "pivots on one vertical line".into())?);
        // The dx nearest the shipped one, moving towards and past the vertical line by up to 4 cm, that puts the
        // rest angle at the paper's −1.03°, by bisection on a bracket found by scanning (the rest angle is not
        // monotonic in dx: it is nearly symmetric about the shipped, parallel design).
        let target = paper::REPORTED_EQUILIBRIUM_Q1_DEG;
        let rest = |plant: &mut dyn Plant, dx: f64| -> Result<f64, String> {
            plant.set_ground_link(dx, dy0)?;
            Ok(sims::linearise(plant)?.equilibrium_q1.to_degrees() - target)
        };
        let steps = 32;
        let mut bracket = None;
        let mut previous = (dx0, rest(plant.as_mut(), dx0)?);
        for k in 1..=steps {
            let dx = dx0 + 0.04 * k as f64 / steps as f64;
            let value = rest(plant.as_mut(), dx)?;
            if previous.1.signum() != value.signum() {
                bracket = Some((previous, (dx, value)));
                break;
            }
            previous = (dx, value);
        }
        if let Some(((mut a, fa), (mut b, _))) = bracket {
            for _ in 0..60 {
                let mid = 0.5 * (a + b);
                let fm = rest(plant.as_mut(), mid)?;
                if fm.signum() == fa.signum() {
                    a = mid;
                } else {
                    b = mid;
                }
            }
            let dx = 0.5 * (a + b);
            out.ground_links.push(evaluate(plant.as_mut(), dx, format!("chosen to give q1 = {target}° at rest"))?);
        }
    }
    Ok(out)
}
