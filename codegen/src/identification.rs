//! The inertial-parameter regressor of the structured and recursive forms, and base parameters found
//! numerically: what `regressor`, `base_regressor` and `base_parameters` are built from when the closed forms
//! are not expanded.
//!
//! θ is the same as in `crate::regressor` (every parameter in kg or kg m², in declaration order). The equations
//! are linear in θ, so Y's column j is the forward-mode derivative (`crate::derivative`) of the program for
//! M q̈ + h + g with respect to θ_j; linearity is checked numerically (Y θ against M q̈ + h + g at random points).
//!
//! A loop model's Y is the derivative of its structured loop form, whose dependent rates and accelerations are
//! nodes of the independent ones (`crate::structured_loops`), so Y θ = M q̈ + h + g holds for the projected
//! equations as for an open model; its samples are taken at assembled poses (Newton's method along a path from
//! the assembly pose), where the columns' dependencies hold, with its geometry varied by only ±5 % so that every
//! draw still closes.
//!
//! The base parameters come from Y sampled at random states: for each draw of the other parameters (lengths,
//! gravity; varied by up to ±50 %), Y is stacked over random (q, q̇, q̈). A Householder QR with column pivoting of
//! the first draw's stack picks the base columns: the pivots until the next diagonal entry of R falls to
//! [`RANK_TOLERANCE`] of the first (so a column that is a tiny multiple of a larger one, such as the mass of a link
//! whose centre of mass is near its axis, is not chosen over it). Every other column is written as a combination
//! of the base columns, exact to 1e-9 at every state of every draw. A coefficient that is the same at
//! every draw is a number (a small rational where one is within 1e-9, else the float's exact decimal); one that
//! varies is fitted as r Π pⱼ^eⱼ across the draws, as `crate::regressor` does. If a column does not fit at some
//! draw, or a coefficient fits no monomial, the model gets no base parameters and its equations file says why.
//! The combinations found are then checked in exact rational arithmetic where Y's entries can be exact
//! ([`exact_check`]).

use crate::closure::Closure;
use crate::derivative::Tangents;
use crate::expr::{Expr, Rational, Sym};
use crate::model::Model;
use crate::program::Program;
use crate::regressor::{is_inertial, monomial_fit, small_rational, Basis};
use crate::structured::Terms;

/// A diagonal entry of the pivoted R at most this fraction of the largest one counts as zero in the rank.
pub const RANK_TOLERANCE: f64 = 1e-9;

/// The regressor built on a structured node table.
#[derive(Clone, Debug)]
pub struct ProgramRegressor {
    /// The parameter index of every θ_j, in declaration order.
    pub theta: Vec<usize>,
    /// Y row by row (DOF × NTHETA), as nodes of the structured form, for a model without a recursive form.
    pub structured: Option<Vec<usize>>,
    /// The same by the recursive form, when the model has one.
    pub recursive: Option<Vec<usize>>,
    /// The base parameters, or why none were found.
    pub base: Result<NumericBase, String>,
}

/// Base parameters found by the numeric rank-revealing QR.
#[derive(Clone, Debug)]
pub struct NumericBase {
    /// Each base parameter as (index into θ, coefficient); the first member's column is the base column.
    pub groups: Vec<Vec<(usize, Expr)>>,
    /// θ entries whose column is zero at every sample: they do not affect the equations.
    pub unidentifiable: Vec<usize>,
    /// The number of random states per draw and the number of draws the base was found from.
    pub states: usize,
    pub draws: usize,
    /// The number of random rational states at which every column was checked to equal its combination of the
    /// base columns exactly ([`exact_check`]), or why the check could not be made.
    pub exact: Result<usize, String>,
}

impl NumericBase {
    /// The base parameter `k` as an expression in the parameters.
    pub fn value(&self, theta: &[usize], k: usize) -> Expr {
        Expr::sum(self.groups[k].iter().map(|(j, c)| c.clone().mul(Expr::sym(Sym::Param(theta[*j])))))
    }
}

/// The columns of Y, row by row, for the generalised forces `forces` of one form.
fn columns(p: &mut Program, forces: &[usize], theta: &[usize]) -> Vec<usize> {
    let tangents = Tangents::new(p, forces);
    let cols: Vec<Vec<usize>> = theta.iter().map(|&t| tangents.partial(p, Sym::Param(t))).collect();
    (0..forces.len()).flat_map(|i| cols.iter().map(move |c| c[i])).collect()
}

/// A splitmix64 stream for the sample states (the same numbers on every machine).
struct Stream(u64);

impl Stream {
    fn unit(&mut self) -> f64 {
        let z = crate::structured::splitmix64(self.0);
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// The columns a Householder QR with column pivoting picks before the rest fall below [`RANK_TOLERANCE`] of the
/// first pivot: as many as the rank of `cols` (equal-length columns), the best-conditioned ones first.
fn pivoted_columns(cols: &[Vec<f64>]) -> Vec<usize> {
    let mut a: Vec<Vec<f64>> = cols.to_vec();
    let mut order: Vec<usize> = (0..cols.len()).collect();
    let rows = a.first().map_or(0, Vec::len);
    let mut first = 0.0;
    let mut picked = Vec::new();
    for k in 0..a.len().min(rows) {
        // Pivot: the remaining column with the largest norm below row k.
        let norm_below = |c: &Vec<f64>| c[k..].iter().map(|x| x * x).sum::<f64>().sqrt();
        let Some(best) = (k..a.len()).max_by(|&i, &j| norm_below(&a[i]).total_cmp(&norm_below(&a[j]))) else { break };
        a.swap(k, best);
        order.swap(k, best);
        let alpha = norm_below(&a[k]);
        if k == 0 {
            first = alpha;
        }
        if alpha <= RANK_TOLERANCE * first || alpha == 0.0 {
            break;
        }
        picked.push(order[k]);
        // The Householder reflection that maps column k below row k onto a multiple of e_k.
        let sign = if a[k][k] >= 0.0 { 1.0 } else { -1.0 };
        let mut v: Vec<f64> = a[k][k..].to_vec();
        v[0] += sign * alpha;
        let vv: f64 = v.iter().map(|x| x * x).sum();
        for c in a.iter_mut().skip(k) {
            let dot: f64 = v.iter().zip(&c[k..]).map(|(x, y)| x * y).sum();
            let f = 2.0 * dot / vv;
            c[k..].iter_mut().zip(&v).for_each(|(x, y)| *x -= f * y);
        }
    }
    picked
}

/// A coefficient that is the same number at every draw, as an exact number: a small rational where one is within
/// 1e-9, else the decimal with the fewest significant digits within 1e-12 of it (relative), which drops the
/// rounding noise of the fit (the shortest decimal that gives the float back when none is).
fn number(x: f64) -> Expr {
    if let Some(r) = small_rational(x) {
        return r;
    }
    let a = x.abs();
    let text = (1..=16usize)
        .map(|digits| format!("{:.*e}", digits - 1, a))
        .find(|t| t.parse::<f64>().is_ok_and(|v| (v - a).abs() <= 1e-12 * a))
        .unwrap_or_else(|| format!("{a:e}"));
    let r = Rational::parse_decimal(&text).unwrap_or(Rational::ZERO);
    Expr::Num(if x < 0.0 { r.neg() } else { r })
}

/// Y of a model (by its recursive form where it has one, else by the structured form), with the numeric
/// base parameters; an error says why the model has none.
pub fn regressor(
    p: &mut Program,
    model: &Model,
    sums: &Terms,
    tree: Option<&Terms>,
    closure: Option<&Closure>,
) -> Result<ProgramRegressor, String> {
    let theta: Vec<usize> = (0..model.parameters.len()).filter(|&i| is_inertial(model, i)).collect();
    if theta.is_empty() {
        return Err("the model declares no parameter in kg or kg m^2, so there is no inertial regressor".to_string());
    }
    let n = model.dof();
    let nt = theta.len();
    // One form is differentiated: the recursive one where it exists (cheaper to build and to run).
    let forces = &tree.unwrap_or(sums).generalized_forces;
    let y_nodes = columns(p, forces, &theta);
    let (structured, recursive) =
        if tree.is_some() { (None, Some(y_nodes.clone())) } else { (Some(y_nodes.clone()), None) };
    let mut outputs = y_nodes.clone();
    outputs.extend(forces.iter().copied());
    let program = p.with_outputs(outputs);
    let base_values: Vec<f64> =
        model.parameter_sets.first().map(|s| s.values.clone()).unwrap_or_else(|| vec![1.0; model.parameters.len()]);
    let free: Vec<usize> = (0..model.parameters.len()).filter(|i| !theta.contains(i)).collect();
    // A loop model's other parameters are its geometry: varied by ±5 %, so that every draw still assembles. Its
    // dependencies between columns have coefficients in those lengths (through the loops' velocity ratios), and
    // fitting a monomial in every free parameter needs more draws than there are free parameters.
    let (draws, spread) = match (free.is_empty(), model.constraints.is_empty()) {
        (true, _) => (1, 0.5),
        (false, true) => (8, 0.5),
        (false, false) => (8.max(free.len() + 4), 0.05),
    };
    let states = 12usize.max(2 * nt / n.max(1) + 2);
    let mut rng = Stream(0x001d_e471_f1ca);
    // samples[draw][column], each the stacked entries over the draw's states.
    let mut samples: Vec<Vec<Vec<f64>>> = Vec::new();
    let mut params_of_draw: Vec<Vec<f64>> = Vec::new();
    for draw in 0..draws {
        let mut params = base_values.clone();
        for &i in &free {
            if draw > 0 {
                params[i] *= 1.0 + rng.uniform(-spread, spread);
            }
        }
        for &t in &theta {
            params[t] = rng.uniform(0.5, 1.5);
        }
        let mut cols = vec![Vec::with_capacity(states * n); nt];
        for _ in 0..states {
            let q = sample_pose(model, closure, &params, &mut rng)?;
            let qd: Vec<f64> = (0..n).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let qdd: Vec<f64> = (0..n).map(|_| rng.uniform(-5.0, 5.0)).collect();
            let value = |s: Sym| match s {
                Sym::Param(i) => params[i],
                Sym::Coord(i) => q[i],
                Sym::Vel(k) => qd[k],
                Sym::Acc(k) => qdd[k],
                _ => 0.0,
            };
            let v = program.eval(&value);
            // Linearity: Y θ gives back M q̈ + h + g.
            for i in 0..n {
                let forces = v[n * nt + i];
                let rebuilt: f64 = (0..nt).map(|j| v[i * nt + j] * params[theta[j]]).sum();
                if (rebuilt - forces).abs() > 1e-9 * (1.0 + forces.abs()) {
                    return Err("the equations are not linear in the parameters declared in kg and kg m^2 (Y θ differs from M q̈ + h + g at a random point), so no inertial regressor is generated; declare every mass and inertia as a parameter in kg or kg m^2 to get one".to_string());
                }
                for (j, col) in cols.iter_mut().enumerate() {
                    col.push(v[i * nt + j]);
                }
            }
        }
        samples.push(cols);
        params_of_draw.push(params);
    }
    let base = base_parameters(model, &theta, &y_nodes, p, &samples, &params_of_draw, states);
    Ok(ProgramRegressor { theta, structured, recursive, base })
}

/// A random pose: every coordinate in ±3 for an open model. A loop model's independent coordinates are drawn in
/// ±3 as well and reached from the assembly pose in steps of at most 0.1, each closed by Newton's method from the
/// previous pose, so that the pose lies on the constraint manifold, on the assembly branch; a draw whose loops do
/// not close is drawn again (up to 16 times).
fn sample_pose(model: &Model, closure: Option<&Closure>, params: &[f64], rng: &mut Stream) -> Result<Vec<f64>, String> {
    let nq = model.nq();
    let Some(closure) = closure.filter(|_| !model.constraints.is_empty()) else {
        return Ok((0..nq).map(|_| rng.uniform(-3.0, 3.0)).collect());
    };
    let home: Vec<f64> = (0..nq).map(|i| model.assembly_value(i)).collect();
    let independent = model.independent();
    for _ in 0..16 {
        let target: Vec<f64> = independent.iter().map(|_| rng.uniform(-3.0, 3.0)).collect();
        let distance = independent.iter().zip(&target).map(|(&i, t)| (t - home[i]).abs()).fold(0.0, f64::max);
        let steps = (distance / 0.1).ceil().max(1.0) as usize;
        let mut q = closure.assemble(model, params, home.clone());
        for step in 1..=steps {
            let Some(mut at) = q.take() else { break };
            let f = step as f64 / steps as f64;
            for (&i, t) in independent.iter().zip(&target) {
                at[i] = home[i] + f * (t - home[i]);
            }
            q = closure.assemble(model, params, at);
        }
        if let Some(q) = q {
            return Ok(q);
        }
    }
    Err("the loops did not close at 16 random poses in a row, so no regressor is generated".to_string())
}

/// The base parameters from the sampled columns (see the module documentation).
fn base_parameters(
    model: &Model,
    theta: &[usize],
    y_nodes: &[usize],
    p: &Program,
    samples: &[Vec<Vec<f64>>],
    params: &[Vec<f64>],
    states: usize,
) -> Result<NumericBase, String> {
    let nt = theta.len();
    let zero_node = |j: usize| (0..y_nodes.len() / nt).all(|i| p.as_num(y_nodes[i * nt + j]) == Some(Rational::ZERO));
    let norm = |c: &[f64]| c.iter().map(|x| x * x).sum::<f64>().sqrt();
    let largest = samples[0].iter().map(|c| norm(c)).fold(0.0, f64::max);
    let mut unidentifiable = Vec::new();
    let mut nonzero = Vec::new();
    for j in 0..nt {
        if zero_node(j) || samples.iter().all(|s| norm(&s[j]) <= 1e-12 * largest) {
            unidentifiable.push(j);
        } else {
            nonzero.push(j);
        }
    }
    // The base columns: those the pivoted QR of the first draw picks, in θ order.
    let mut kept: Vec<usize> = pivoted_columns(&nonzero.iter().map(|&j| samples[0][j].clone()).collect::<Vec<_>>())
        .into_iter()
        .map(|k| nonzero[k])
        .collect();
    kept.sort_unstable();
    let mut groups: Vec<Vec<(usize, Expr)>> = kept.iter().map(|&j| vec![(j, Expr::one())]).collect();
    // The base columns of every draw, factored once for all the columns fitted to them.
    let bases: Option<Vec<Basis>> =
        samples.iter().map(|s| Basis::new(&kept.iter().map(|&k| s[k].as_slice()).collect::<Vec<_>>())).collect();
    for &j in nonzero.iter().filter(|j| !kept.contains(j)) {
        let per_draw: Vec<Vec<f64>> = bases
            .as_ref()
            .and_then(|b| b.iter().zip(samples).map(|(basis, s)| basis.fit(&s[j])).collect::<Option<_>>())
            .ok_or_else(|| {
                format!(
                    "the column of `{}` is not a combination of the base columns at every draw of the other parameters (the rank changes with them)",
                    model.parameters[theta[j]].name
                )
            })?;
        for (g, &k) in kept.iter().enumerate() {
            let values: Vec<f64> = per_draw.iter().map(|c| c[g]).collect();
            let scale = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if scale <= 1e-10 {
                continue;
            }
            let c = if values.iter().all(|v| (v - values[0]).abs() <= 1e-9 * scale) {
                number(values[0])
            } else {
                monomial_fit(model, theta, params, &values).ok_or_else(|| {
                    format!(
                        "the coefficient of `{}` in the base parameter of `{}` varies with the other parameters in a way that is not a monomial",
                        model.parameters[theta[j]].name,
                        model.parameters[theta[k]].name
                    )
                })?
            };
            if !c.is_zero() {
                groups[g].push((j, c));
            }
        }
    }
    let exact = exact_check(model, theta, &p.with_outputs(y_nodes.to_vec()), &groups);
    Ok(NumericBase { groups, unidentifiable, states, draws: samples.len(), exact })
}

/// The number of rational states [`exact_check`] uses.
const EXACT_STATES: usize = 3;

/// Checks the base parameters in exact rational arithmetic: at [`EXACT_STATES`] random states, every column of Y
/// equals its combination of the base columns (and an unidentifiable column is zero) exactly, with the other
/// parameters at random rationals near their values. A revolute coordinate's sine and cosine are the rational
/// point (2t, 1 − t²)/(1 + t²) of the unit circle for a random rational t, so every entry of Y, a polynomial in
/// the sines, cosines, rates, accelerations and parameters, is an exact rational. A relation that holds at random
/// points of the torus holds everywhere unless the points fall on the zero set of the difference, which random
/// rationals miss. Returns the number of states, or why Y has no exact values (an angle that is not a
/// coordinate, such as a constant rotation by an angle other than a multiple of π/2, or a coordinate that is read
/// both as an angle and as a length).
pub fn exact_check(
    model: &Model,
    theta: &[usize],
    y: &Program,
    groups: &[Vec<(usize, Expr)>],
) -> Result<usize, String> {
    use crate::program::{Leaf, Node};
    if !model.constraints.is_empty() {
        return Err("the model has loops, whose dependent rates are not rational at random states".to_string());
    }
    let live = y.live();
    let mut angle_coordinate: Vec<Option<usize>> = vec![None; y.angles.len()];
    for &n in &live {
        if let Node::Leaf(Leaf::Sin(k) | Leaf::Cos(k)) = y.nodes[n] {
            match y.nodes[y.angles[k]] {
                Node::Leaf(Leaf::Sym(Sym::Coord(i))) => angle_coordinate[k] = Some(i),
                _ => return Err("an angle of Y is not a coordinate (a constant rotation by an angle other than a multiple of π/2, or a sum of coordinates), so its sine has no exact rational value".to_string()),
            }
        }
    }
    let is_angle = |i: usize| angle_coordinate.contains(&Some(i));
    let mut read_as_value = false;
    for &n in &live {
        y.nodes[n].for_each_operand(|o| {
            read_as_value |= matches!(y.nodes[o], Node::Leaf(Leaf::Sym(Sym::Coord(i))) if is_angle(i));
        });
    }
    if read_as_value {
        return Err("a coordinate is read both through its sine and cosine and as a value".to_string());
    }
    let nt = theta.len();
    let n = model.dof();
    let mut rng = Stream(0x0e7a_c7ba_5e5e);
    let mut small = |lo: i128, hi: i128| lo + ((hi - lo + 1) as f64 * rng.unit()) as i128;
    let coefficients: Vec<Expr> = groups.iter().flatten().map(|(_, c)| c.clone()).collect();
    let coefficient_program = Program::new(&coefficients);
    for _ in 0..EXACT_STATES {
        let params: Vec<Rational> = (0..model.parameters.len())
            .map(|i| {
                let reference = model.parameter_sets.first().map_or(1.0, |s| s.values[i]);
                let exact = Rational::parse_decimal(&format!("{reference}")).unwrap_or(Rational::ONE);
                if theta.contains(&i) {
                    Rational::ONE
                } else {
                    exact.mul(&Rational::new(16 + small(-4, 4), 16))
                }
            })
            .collect();
        let coords: Vec<Rational> =
            (0..model.coordinates.len()).map(|_| Rational::new(small(-12, 12), small(1, 7))).collect();
        let rates: Vec<Rational> = (0..n).map(|_| Rational::new(small(-9, 9), small(1, 5))).collect();
        let accelerations: Vec<Rational> = (0..n).map(|_| Rational::new(small(-9, 9), small(1, 5))).collect();
        let value = |s: Sym| match s {
            Sym::Param(i) => params[i].clone(),
            Sym::Coord(i) => coords[i].clone(),
            Sym::Vel(k) => rates[k].clone(),
            Sym::Acc(k) => accelerations[k].clone(),
            _ => Rational::ZERO,
        };
        let angle = |k: usize| {
            let t = &coords[angle_coordinate[k]?];
            let t2 = t.mul(t);
            let scale = Rational::ONE.add(&t2).recip();
            Some((Rational::int(2).mul(t).mul(&scale), Rational::ONE.add(&t2.neg()).mul(&scale)))
        };
        let values = y.exact_eval(&value, &angle).ok_or("Y has no exact value at a random state")?;
        let c = coefficient_program.exact_eval(&value, &|_| None).ok_or("a coefficient has no exact value")?;
        // combination[j]: (base column, coefficient) pairs whose sum is column j.
        let mut combination: Vec<Vec<(usize, Rational)>> = vec![Vec::new(); nt];
        let mut next = 0;
        for group in groups {
            let kept = group[0].0;
            for (j, _) in group {
                combination[*j].push((kept, c[next].clone()));
                next += 1;
            }
        }
        for row in 0..n {
            let entry = |j: usize| &values[row * nt + j];
            for (j, terms) in combination.iter().enumerate() {
                let rebuilt = terms.iter().fold(Rational::ZERO, |acc, (k, c)| acc.add(&c.mul(entry(*k))));
                if rebuilt != *entry(j) {
                    return Err(format!(
                        "the column of `{}` differs from its combination of the base columns in exact arithmetic",
                        model.parameters[theta[j]].name
                    ));
                }
            }
        }
    }
    Ok(EXACT_STATES)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pivoting_picks_the_independent_columns() {
        let a = vec![1.0, 2.0, 3.0, 4.0];
        let b = vec![0.0, 1.0, -1.0, 2.0];
        let c: Vec<f64> = a.iter().zip(&b).map(|(x, y)| 2.0 * x - 3.0 * y).collect();
        let tiny: Vec<f64> = a.iter().map(|x| 1e-6 * x).collect();
        assert_eq!(pivoted_columns(&[a.clone(), b.clone()]).len(), 2);
        // c is the largest and picked first; one of a and b completes the base, and the tiny multiple of a never
        // joins it.
        let picked = pivoted_columns(&[a, b, c, tiny]);
        assert_eq!(picked.len(), 2);
        assert_eq!(picked[0], 2);
        assert!(!picked.contains(&3));
    }

    /// A spatial chain of three links in tree form, with the lines `extra` added to the third link.
    fn chain(extra: &str) -> String {
        let mut text = String::from("[model]\nname = \"c3\"\n");
        for k in 1..=3 {
            text += &format!("[[coordinates]]\nname = \"q{k}\"\n");
            for (p, unit) in [("m", "kg"), ("l", "m"), ("ixx", "kg m^2"), ("iyy", "kg m^2"), ("izz", "kg m^2")] {
                text += &format!("[[parameters]]\nname = \"{p}{k}\"\nunit = \"{unit}\"\n");
            }
        }
        text += "[[parameters]]\nname = \"g\"\nunit = \"m/s^2\"\n[[parameter_sets]]\nname = \"s\"\nvalues = { g = 9.81";
        for k in 1..=3 {
            text += &format!(", m{k} = 1.{k}, l{k} = 0.2{k}, ixx{k} = 0.02{k}, iyy{k} = 0.01{k}, izz{k} = 0.03{k}");
        }
        text += " }\n";
        for (k, axis) in [(1, "Rz"), (2, "Rx"), (3, "Rz")] {
            let parent = if k == 1 { "ground".to_string() } else { format!("link{}", k - 1) };
            let at = if k == 1 { "0".to_string() } else { format!("-l{}", k - 1) };
            text += &format!("[[bodies]]\nname = \"link{k}\"\nmotion = \"spatial\"\nmass = \"m{k}\"\ninertia = [\"ixx{k}\", \"iyy{k}\", \"izz{k}\"]\nparent = \"{parent}\"\njoint = \"{axis}(q{k})\"\njoint_position = [\"0\", \"{at}\", \"0\"]\ncentre_of_mass = [\"0\", \"-l{k}\", \"0\"]\n");
            if k == 3 {
                text += extra;
            }
        }
        text += "[gravity]\nvector = [\"0\", \"0\", \"-g\"]\n";
        text
    }

    /// The regressor of a model's recursive form, with its Y program.
    fn regressor_of(text: &str) -> (Model, ProgramRegressor, Program) {
        let model = crate::parse_model("c3.toml", text).expect("a valid model");
        let mut s = crate::structured::structured(&model).expect("a structured form");
        let r = regressor(&mut s.graph, &model, &s.sums, s.tree.as_ref(), None).expect("a regressor");
        let y = s.graph.with_outputs(r.recursive.clone().expect("a recursive form"));
        (model, r, y)
    }

    #[test]
    fn the_base_of_a_spatial_chain_is_exact_and_a_wrong_coefficient_is_caught() {
        let (model, r, y) = regressor_of(&chain(""));
        let base = r.base.expect("base parameters");
        assert_eq!(base.exact, Ok(EXACT_STATES));
        // A coefficient off by a part in 10^15, which the numeric fit could not see, fails the exact check.
        let mut wrong = base.clone();
        let group = wrong.groups.iter_mut().find(|g| g.len() > 1).expect("a group of two or more");
        group[1].1 = group[1].1.clone().mul(Expr::Num(Rational::new(1_000_000_000_000_001, 1_000_000_000_000_000)));
        let err = exact_check(&model, &r.theta, &y, &wrong.groups).expect_err("not exact");
        assert!(err.contains("differs from its combination"), "{err}");
        // A constant turn by π/4 has no rational sine, so the check is not made, and says why.
        let (model, r, y) = regressor_of(&chain("origin_rotation = \"Rx(pi/4)\"\n"));
        let base = r.base.expect("base parameters");
        let err = exact_check(&model, &r.theta, &y, &base.groups).expect_err("no exact values");
        assert!(err.contains("not a coordinate"), "{err}");
    }

    #[test]
    fn numbers_are_exact_decimals_or_small_rationals() {
        assert_eq!(number(0.5), Expr::Num(Rational::new(1, 2)));
        assert_eq!(number(-0.00680625), Expr::Num(Rational::new(-680625, 100_000_000)));
    }
}
