//! One interface to every generated model, so that each simulation is written once.
//!
//! A [`Plant`] is a model with one parameter set and a current pose. The simulations set the pose from the
//! independent coordinates (q1, q4); a closed-loop model solves its loop closure there, warm-started from the
//! previous pose, so that the dependent angles (q2, q3) stay on the assembly branch of the start.

use nalgebra::{Matrix2, SVector, Vector2};

/// A model with one parameter set, evaluated at its current pose.
pub trait Plant {
    /// The model's name, as its module in the `generated` crate.
    fn model(&self) -> &'static str;
    /// The name of the parameter set.
    fn set(&self) -> &'static str;
    /// The names of the coordinates of the full pose, in the order of [`Plant::full_q`].
    fn coordinates(&self) -> &'static [&'static str];
    /// Moves to the pose with the independent coordinates `qi` = (q1, q4), closing any loop.
    fn set_pose(&mut self, qi: &Vector2<f64>) -> Result<(), String>;
    /// Returns to the initial guess of the loop closure (the model's assembly pose), for a fresh start.
    fn reset(&mut self);
    /// The full pose, every coordinate in [`Plant::coordinates`] order.
    fn full_q(&self) -> Vec<f64>;
    /// The torques τ = M q̈ + h + g at the current pose.
    fn inverse_dynamics(&self, qd: &Vector2<f64>, qdd: &Vector2<f64>) -> Vector2<f64>;
    /// The accelerations of the unforced system (τ = 0) at the current pose.
    fn free_accelerations(&self, qd: &Vector2<f64>) -> Result<Vector2<f64>, String>;
    /// The kinetic and the potential energy at the current pose.
    fn energies(&self, qd: &Vector2<f64>) -> (f64, f64);
    /// The gravity vector g(q) of the independent coordinates at the current pose.
    fn gravity(&self) -> Vector2<f64>;
    /// The mass matrix M(q) of the independent coordinates at the current pose.
    fn mass_matrix(&self) -> Matrix2<f64>;
    /// Replaces the gravitational acceleration of the parameter set (a diagnostic of the report).
    fn set_gravity(&mut self, g: f64);
    /// The ground link (dx, dy) of a four-bar, the offset of link 3's pivot from link 1's; `None` without one.
    fn ground_link(&self) -> Option<(f64, f64)> {
        None
    }
    /// Replaces the ground link of a four-bar (a diagnostic of the report: the paper does not state it).
    fn set_ground_link(&mut self, _dx: f64, _dy: f64) -> Result<(), String> {
        Err(format!("{} has no ground link", self.model()))
    }
}

/// The methods of [`Plant`] that read the current pose `self.q` and the parameters `self.p` of a plant of
/// `generated::$module` the same way whether its pose is closed by a loop or not.
macro_rules! plant_methods {
    ($module:ident) => {
        fn model(&self) -> &'static str {
            stringify!($module)
        }
        fn set(&self) -> &'static str {
            self.set
        }
        fn coordinates(&self) -> &'static [&'static str] {
            &generated::$module::COORDINATES
        }
        fn full_q(&self) -> Vec<f64> {
            self.q.iter().copied().collect()
        }
        fn inverse_dynamics(&self, qd: &Vector2<f64>, qdd: &Vector2<f64>) -> Vector2<f64> {
            generated::$module::inverse_dynamics(&self.p, &self.q, qd, qdd)
        }
        fn free_accelerations(&self, qd: &Vector2<f64>) -> Result<Vector2<f64>, String> {
            generated::$module::forward_dynamics(&self.p, &self.q, qd, &Vector2::zeros()).map_err(|e| e.to_string())
        }
        fn energies(&self, qd: &Vector2<f64>) -> (f64, f64) {
            use generated::$module as m;
            (m::kinetic_energy(&self.p, &self.q, qd), m::potential_energy(&self.p, &self.q))
        }
        fn gravity(&self) -> Vector2<f64> {
            generated::$module::gravity(&self.p, &self.q)
        }
        fn mass_matrix(&self) -> Matrix2<f64> {
            generated::$module::mass_matrix(&self.p, &self.q)
        }
        fn set_gravity(&mut self, g: f64) {
            self.p.g = g;
        }
    };
}

/// A plant of an open-chain model, whose pose is (q1, q4) itself: a module named after the model, with the
/// plant type `OpenPlant` in it.
macro_rules! open_plant {
    ($module:ident) => {
        /// The plant of one open-chain generated model.
        pub mod $module {
            use super::*;

            /// An open-chain generated model with one parameter set.
            pub struct OpenPlant {
                set: &'static str,
                p: generated::$module::Params,
                q: SVector<f64, 2>,
            }

            impl OpenPlant {
                /// Every parameter set of the model, one plant each.
                pub fn all() -> Vec<Box<dyn Plant>> {
                    use generated::$module as m;
                    m::PARAMETER_SETS
                        .iter()
                        .map(|(set, p)| Box::new(OpenPlant { set, p: *p, q: SVector::zeros() }) as Box<dyn Plant>)
                        .collect()
                }
            }

            impl Plant for OpenPlant {
                fn set_pose(&mut self, qi: &Vector2<f64>) -> Result<(), String> {
                    self.q = *qi;
                    Ok(())
                }
                fn reset(&mut self) {
                    self.q = SVector::zeros();
                }
                plant_methods!($module);
            }
        }
    };
}

/// A plant of a closed-loop model with the full pose (q1, q2, q3, q4), q2 and q3 dependent: a module named after
/// the model, with the plant type `LoopPlant` in it.
macro_rules! loop_plant {
    ($module:ident) => {
        /// The plant of one closed-loop generated model.
        pub mod $module {
            use super::*;

            /// A closed-loop generated model with one parameter set and its current assembled pose.
            pub struct LoopPlant {
                set: &'static str,
                p: generated::$module::Params,
                q: SVector<f64, 4>,
                /// The assembled pose at q1 = q4 = 0, the start of every run.
                home: SVector<f64, 4>,
            }

            impl LoopPlant {
                /// Every parameter set of the model, one plant each.
                pub fn all() -> Vec<Box<dyn Plant>> {
                    use generated::$module as m;
                    m::PARAMETER_SETS
                        .iter()
                        .map(|(set, p)| {
                            Box::new(LoopPlant { set, p: *p, q: ASSEMBLY, home: ASSEMBLY }) as Box<dyn Plant>
                        })
                        .collect()
                }
            }

            impl Plant for LoopPlant {
                plant_methods!($module);
                fn set_pose(&mut self, qi: &Vector2<f64>) -> Result<(), String> {
                    use generated::$module as m;
                    self.q = m::solve_closure(&self.p, qi, &self.q).map_err(|e| {
                        format!(
                            "{} ({}): the loop does not close at q1 = {}, q4 = {}: {e}",
                            self.model(),
                            self.set,
                            qi[0],
                            qi[1]
                        )
                    })?;
                    Ok(())
                }
                fn reset(&mut self) {
                    self.q = self.home;
                }
                fn ground_link(&self) -> Option<(f64, f64)> {
                    Some((self.p.dx, self.p.dy))
                }
                fn set_ground_link(&mut self, dx: f64, dy: f64) -> Result<(), String> {
                    self.p.dx = dx;
                    self.p.dy = dy;
                    // The assembly pose of the shipped ground link is only a guess for another one; closing the loop
                    // at q1 = 0 from it finds the nearby assembly, which is then the start of every later run.
                    self.q = ASSEMBLY;
                    self.set_pose(&Vector2::zeros())?;
                    self.home = self.q;
                    Ok(())
                }
            }
        }
    };
}

/// The starting guess of the loop closure: the assembly pose declared in the four-bar model files, with
/// links 1 and 3 along i0 and the coupler along j0, (q1, q2, q3, q4) = (0, π/2, 0, 0).
const ASSEMBLY: SVector<f64, 4> =
    SVector::<f64, 4>::from_array_storage(nalgebra::ArrayStorage([[0.0, core::f64::consts::FRAC_PI_2, 0.0, 0.0]]));

/// Sorts the facts `for_each_model!` gives about a generated model by the shape of the paper's models, which is
/// the shape the plants handle: independent coordinates q1 and q4, either an open chain whose `q` is (q1, q4)
/// or a four-bar whose `q` is (q1, q2, q3, q4) with q2 and q3 dependent. It calls `$then!(open, model)` or
/// `$then!(closed, model)` and ignores every other model (the benchmark chains), so that a new model file of the
/// paper's shape is simulated without an edit here. (A four-bar plant also needs the parameters `dx` and `dy` of
/// the ground link, and every plant the gravity `g`.)
macro_rules! by_shape {
    ($then:ident, $m:ident { loops: false, coordinates: ["q1", "q4"], velocities: ["q1", "q4"] }) => {
        $then!(open, $m);
    };
    ($then:ident, $m:ident { loops: true, coordinates: ["q1", "q2", "q3", "q4"], velocities: ["q1", "q4"] }) => {
        $then!(closed, $m);
    };
    ($then:ident, $($other:tt)*) => {};
}

macro_rules! plant_module {
    (open, $m:ident) => {
        open_plant!($m);
    };
    (closed, $m:ident) => {
        loop_plant!($m);
    };
}

macro_rules! plant_modules {
    ($($facts:tt)*) => {
        by_shape!(plant_module, $($facts)*);
    };
}

generated::for_each_model!(plant_modules);

/// The models of the paper's shape that the study runs by default, in the order of the report: the open chains,
/// then the four-bars, each in name order (`exo_parallel`, `exo_parallel_coupler`, `exo_four_bar`,
/// `exo_four_bar_full`, the order of the paper's Sec. 4.1 to 4.3).
pub fn models() -> Vec<&'static str> {
    let (mut open, mut closed) = (Vec::new(), Vec::new());
    macro_rules! note {
        (open, $m:ident) => {
            open.push(stringify!($m));
        };
        (closed, $m:ident) => {
            closed.push(stringify!($m));
        };
    }
    macro_rules! each {
        ($($facts:tt)*) => {
            by_shape!(note, $($facts)*);
        };
    }
    generated::for_each_model!(each);
    open.extend(closed);
    open
}

/// One plant per parameter set of the named model, or `None` for a name that is not a generated model of the
/// paper's shape.
pub fn plants(model: &str) -> Option<Vec<Box<dyn Plant>>> {
    macro_rules! all_of {
        (open, $m:ident) => {
            if model == stringify!($m) {
                return Some($m::OpenPlant::all());
            }
        };
        (closed, $m:ident) => {
            if model == stringify!($m) {
                return Some($m::LoopPlant::all());
            }
        };
    }
    macro_rules! each {
        ($($facts:tt)*) => {
            by_shape!(all_of, $($facts)*);
        };
    }
    generated::for_each_model!(each);
    None
}

#[cfg(test)]
mod tests {
    /// The generated model list gives exactly the paper's four models in the report's order: the shape test of
    /// `by_shape!` keeps the benchmark chains out and every model of the paper in.
    #[test]
    fn the_paper_models_are_found_by_their_shape() {
        assert_eq!(super::models(), ["exo_parallel", "exo_parallel_coupler", "exo_four_bar", "exo_four_bar_full"]);
        for m in super::models() {
            let plants = super::plants(m).expect("a plant for every listed model");
            assert_eq!(plants.len(), 3, "{m} has three subjects");
            assert!(plants.iter().all(|p| p.model() == m));
        }
        assert!(super::plants("chain_2").is_none());
    }
}
