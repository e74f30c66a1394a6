//! The MMM equations assembled without expansion: every body's redundant velocities u_k, coupling matrix C_k
//! and effort vector f_k stay named intermediates of one shared program, and Cᵀ f is summed body by body.
//!
//! This is the form that scales with the number of bodies. The expanded closed forms of `equations` multiply
//! every product out, which swells exponentially along a chain; here a body's rotation is the product of its
//! declared factors (shared with every body that declares the same prefix), its velocities are forward-mode
//! time derivatives of its pose, C_k is read off u_k by differentiating with respect to each rate, and
//! M = Σ C_kᵀ diag(m_k, I_k) C_k, h = Σ C_kᵀ (inertial efforts at q̈ = 0) and g = −Σ C_kᵀ (constant efforts).
//! Numbers are folded and zeros propagated as the program is built, and entries that are identically a small
//! number (such as Rᵀ R = 1 on the diagonal, or the joint axis in its own body frame) are recognised by
//! evaluation at random points and then checked at others, so the common-subexpression pass sees only real work.
//!
//! A model with loop-closure constraints gets its dependent rates and accelerations as nodes from
//! `crate::structured_loops` (solved at run time, loop by loop). Everything here is plain arithmetic on
//! [`Program`] nodes; no CAS is involved.

use std::collections::BTreeMap;

use crate::efforts::{applied_in, Algebra};
use crate::expr::{Rational, Sym};
use crate::model::{JointKind, Model, Motion};
use crate::program::{Leaf, Node, Program};

/// The structured programs of one model: one node table and the output nodes of each function.
#[derive(Clone, Debug)]
pub struct Structured {
    pub graph: Program,
    /// M, h, g, B, M q̈ + h + g and B τ − h − g summed body by body.
    pub sums: Terms,
    /// The stacked coupling matrix, row by row, in body order.
    pub coupling: Vec<usize>,
    pub kinetic_energy: usize,
    pub potential_energy: usize,
    /// C_kᵀ f_k of each body.
    pub contributions: Vec<Vec<usize>>,
    /// u_k of each body (λ_k entries: v_G in frame 0, then ω in the body frame).
    pub velocities: Vec<Vec<usize>>,
    /// f_k of each body (λ_k entries), as in `efforts::efforts`.
    pub efforts: Vec<Vec<usize>>,
    /// The same terms by the recursive form (`crate::recursive`), for a model declared in tree form.
    pub tree: Option<Terms>,
    /// The derivatives and the regressor on the same node table (`crate::derivative::extend`).
    pub derived: Option<crate::derivative::Derived>,
    /// The rates q̇_d of the dependent coordinates, in `DEPENDENT` order (empty for an open model).
    pub dependent_rates: Vec<usize>,
    /// The closure's residual and Φ_d for the constraint functions, set by `crate::generate` for a loop model
    /// whose closed forms are not expanded (`None` otherwise).
    pub closure: Option<crate::closure::Closure>,
}

/// The output nodes of the equations' terms, in one form.
#[derive(Clone, Debug)]
pub struct Terms {
    /// M(q), row by row (the upper triangle mirrors the lower one).
    pub mass_matrix: Vec<usize>,
    pub bias: Vec<usize>,
    pub gravity: Vec<usize>,
    /// B(q), row by row.
    pub input_matrix: Vec<usize>,
    /// M q̈ + h + g (summed directly, without forming M).
    pub generalized_forces: Vec<usize>,
    /// B τ − h − g.
    pub rhs: Vec<usize>,
    /// h + g, the nonlinear effects (Pinocchio's and CasADi's `nle`). Not among [`Terms::roots_mut`]: rebuilt
    /// after every other root, so that adding it left the other functions' programs as they were.
    pub nonlinear_effects: Vec<usize>,
}

impl Terms {
    /// The roots, and apart the nonlinear effects' (see [`Terms::nonlinear_effects`]).
    fn roots_mut(&mut self) -> (impl Iterator<Item = &mut usize>, core::slice::IterMut<'_, usize>) {
        let Terms { mass_matrix, bias, gravity, input_matrix, generalized_forces, rhs, nonlinear_effects } = self;
        let roots = mass_matrix
            .iter_mut()
            .chain(bias.iter_mut())
            .chain(gravity.iter_mut())
            .chain(input_matrix.iter_mut())
            .chain(generalized_forces.iter_mut())
            .chain(rhs.iter_mut());
        (roots, nonlinear_effects.iter_mut())
    }
}

impl Structured {
    /// The program computing `outputs` from the shared node table.
    pub fn program(&self, outputs: &[usize]) -> Program {
        self.graph.with_outputs(outputs.to_vec())
    }

    /// Whether B is the n × n identity after folding, so that the inputs are the generalised forces.
    pub fn input_is_identity(&self, n: usize) -> bool {
        self.sums.input_matrix.len() == n * n
            && self.sums.input_matrix.iter().enumerate().all(|(k, &e)| {
                self.graph.as_num(e) == Some(if k / n == k % n { Rational::ONE } else { Rational::ZERO })
            })
    }
}

/// Forward-mode derivatives on a program's nodes, memoised per node.
pub(crate) struct Differentiator {
    memo: BTreeMap<usize, usize>,
}

impl Differentiator {
    pub(crate) fn new() -> Self {
        Differentiator { memo: BTreeMap::new() }
    }

    /// Fixes the derivative of node `n` to `d` (a loop's rate, whose derivative is its acceleration).
    pub(crate) fn seed(&mut self, n: usize, d: usize) {
        self.memo.insert(n, d);
    }

    /// The derivative of node `n`, where `leaf` gives the derivative of each symbol (`None`: zero).
    pub(crate) fn d(&mut self, p: &mut Program, n: usize, leaf: &impl Fn(&mut Program, Sym) -> Option<usize>) -> usize {
        if let Some(&d) = self.memo.get(&n) {
            return d;
        }
        let zero = p.num(Rational::ZERO);
        let d = match p.nodes[n].clone() {
            Node::Num(_) => zero,
            Node::Leaf(Leaf::Sym(s)) => leaf(p, s).unwrap_or(zero),
            Node::Leaf(Leaf::Sin(k)) => {
                let arg = p.angles[k];
                let da = self.d(p, arg, leaf);
                let c = p.cos(arg);
                p.mul(c, da)
            }
            Node::Leaf(Leaf::Cos(k)) => {
                let arg = p.angles[k];
                let da = self.d(p, arg, leaf);
                let s = p.sin(arg);
                let t = p.mul(s, da);
                p.neg(t)
            }
            Node::Add(ops) => {
                let mut acc = zero;
                for (neg, i) in ops {
                    let di = self.d(p, i, leaf);
                    acc = if neg { p.sub(acc, di) } else { p.add(acc, di) };
                }
                acc
            }
            Node::Mul(a, b) => {
                let (da, db) = (self.d(p, a, leaf), self.d(p, b, leaf));
                let (x, y) = (p.mul(da, b), p.mul(a, db));
                p.add(x, y)
            }
            Node::Scale(r, a) => {
                let da = self.d(p, a, leaf);
                p.scale(r, da)
            }
            Node::Pow(a, k) => {
                let da = self.d(p, a, leaf);
                let lower = if k == 2 { a } else { p.node(Node::Pow(a, k - 1)) };
                let t = p.mul(lower, da);
                p.scale(Rational::int(i128::from(k)), t)
            }
            Node::Recip(a) => {
                let da = self.d(p, a, leaf);
                let sq = p.node(Node::Pow(n, 2));
                let t = p.mul(sq, da);
                p.neg(t)
            }
        };
        self.memo.insert(n, d);
        d
    }
}

/// Rebuilds node `n` with symbols replaced by `leaf` (`None`: kept) and nodes by `fixed`, folding as it goes.
fn rebuild(
    p: &mut Program,
    n: usize,
    leaf: &impl Fn(&mut Program, Sym) -> Option<usize>,
    fixed: &BTreeMap<usize, Rational>,
    memo: &mut BTreeMap<usize, usize>,
) -> usize {
    if let Some(&m) = memo.get(&n) {
        return m;
    }
    let out = if let Some(r) = fixed.get(&n) {
        p.num(r.clone())
    } else {
        match p.nodes[n].clone() {
            Node::Num(_) => n,
            Node::Leaf(Leaf::Sym(s)) => leaf(p, s).unwrap_or(n),
            Node::Leaf(Leaf::Sin(k)) => {
                let a = rebuild(p, p.angles[k], leaf, fixed, memo);
                p.sin(a)
            }
            Node::Leaf(Leaf::Cos(k)) => {
                let a = rebuild(p, p.angles[k], leaf, fixed, memo);
                p.cos(a)
            }
            Node::Add(ops) => {
                let zero = p.num(Rational::ZERO);
                let mut acc = zero;
                for (neg, i) in ops {
                    let x = rebuild(p, i, leaf, fixed, memo);
                    acc = if neg { p.sub(acc, x) } else { p.add(acc, x) };
                }
                acc
            }
            Node::Mul(a, b) => {
                let (x, y) = (rebuild(p, a, leaf, fixed, memo), rebuild(p, b, leaf, fixed, memo));
                p.mul(x, y)
            }
            Node::Scale(r, a) => {
                let x = rebuild(p, a, leaf, fixed, memo);
                p.scale(r, x)
            }
            Node::Pow(a, k) => {
                let x = rebuild(p, a, leaf, fixed, memo);
                match p.as_num(x) {
                    Some(r) => p.num(r.pow(i64::from(k))),
                    None => p.node(Node::Pow(x, k)),
                }
            }
            Node::Recip(a) => {
                let x = rebuild(p, a, leaf, fixed, memo);
                match p.as_num(x) {
                    Some(r) if !r.is_zero() => p.num(r.recip()),
                    _ => p.node(Node::Recip(x)),
                }
            }
        }
    };
    memo.insert(n, out);
    out
}

/// One step of splitmix64: a bijective mix of 64 bits (no dependency, same numbers on every machine).
pub(crate) fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A random sample point: every symbol's value is a hash of the seed, the point's index and the symbol, so that
/// every symbol, however many the model declares, takes its own value.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Point {
    seed: u64,
    index: u64,
}

/// `count` random sample points drawn from `seed`.
pub(crate) fn sample_points(seed: u64, count: usize) -> Vec<Point> {
    (0..count as u64).map(|index| Point { seed, index }).collect()
}

/// The value of each symbol at `point`: parameters in [0.5, 1.5], everything else in [−2, 2].
pub(crate) fn value_at(point: &Point) -> impl Fn(Sym) -> f64 + '_ {
    move |s| {
        let (kind, i) = match s {
            Sym::Param(i) => (0u64, i),
            Sym::Coord(i) => (1, i),
            Sym::Vel(i) => (2, i),
            Sym::Acc(i) => (3, i),
            Sym::Input(i) => (4, i),
            Sym::Aux(i) => (5, i),
        };
        let h = splitmix64(splitmix64(splitmix64(point.seed) ^ point.index) ^ (kind << 56) ^ i as u64);
        let x = ((h >> 11) as f64) / ((1u64 << 53) as f64);
        if kind == 0 {
            0.5 + x
        } else {
            4.0 * x - 2.0
        }
    }
}

/// The nodes that take the same small number (an integer or half-integer of magnitude ≤ 4) at every sample point.
fn constant_nodes(p: &Program, points: &[Point]) -> BTreeMap<usize, Rational> {
    let values: Vec<Vec<f64>> = points.iter().map(|pt| p.values(&value_at(pt))).collect();
    let mut out = BTreeMap::new();
    for n in 0..p.nodes.len() {
        if matches!(p.nodes[n], Node::Num(_)) {
            continue;
        }
        let v0 = values[0][n];
        let twice = (2.0 * v0).round();
        if twice.abs() > 8.0 || (2.0 * v0 - twice).abs() > 1e-11 {
            continue;
        }
        let r = twice / 2.0;
        if values.iter().all(|v| (v[n] - r).abs() <= 1e-11) {
            out.insert(n, Rational::new(twice as i128, 2));
        }
    }
    out
}

pub(crate) fn sum(p: &mut Program, terms: impl IntoIterator<Item = usize>) -> usize {
    let mut acc = p.num(Rational::ZERO);
    for t in terms {
        acc = p.add(acc, t);
    }
    acc
}

pub(crate) fn dot(p: &mut Program, a: &[usize], b: &[usize]) -> usize {
    let terms: Vec<usize> = a.iter().zip(b).map(|(&x, &y)| p.mul(x, y)).collect();
    sum(p, terms)
}

fn mat_vec(p: &mut Program, m: &[[usize; 3]; 3], v: &[usize]) -> Vec<usize> {
    (0..3).map(|r| dot(p, &m[r], v)).collect()
}

pub(crate) fn cross(p: &mut Program, a: &[usize], b: &[usize]) -> [usize; 3] {
    [(1, 2), (2, 0), (0, 1)].map(|(i, j)| {
        let (x, y) = (p.mul(a[i], b[j]), p.mul(a[j], b[i]));
        p.sub(x, y)
    })
}

/// A body's pose as nodes: the rotation from its frame to frame 0, its centre of mass and its joint frame's
/// origin in frame 0 (the centre of mass for a body not in tree form).
struct PoseNodes {
    rotation: [[usize; 3]; 3],
    position: Vec<usize>,
    frame_origin: Vec<usize>,
}

fn mat_mul(p: &mut Program, a: &[[usize; 3]; 3], b: &[[usize; 3]; 3]) -> [[usize; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| dot(p, &a[i], &[b[0][j], b[1][j], b[2][j]])))
}

fn vec_add(p: &mut Program, a: &[usize], b: &[usize]) -> Vec<usize> {
    a.iter().zip(b).map(|(&x, &y)| p.add(x, y)).collect()
}

/// The nodes of a program as an algebra, for the applied efforts.
struct Nodes<'a>(&'a mut Program);

impl Algebra for Nodes<'_> {
    type Value = usize;
    fn constant(&mut self, e: &crate::expr::Expr) -> usize {
        self.0.expr(e)
    }
    fn add(&mut self, a: &usize, b: &usize) -> usize {
        self.0.add(*a, *b)
    }
    fn sub(&mut self, a: &usize, b: &usize) -> usize {
        self.0.sub(*a, *b)
    }
    fn mul(&mut self, a: &usize, b: &usize) -> usize {
        self.0.mul(*a, *b)
    }
}

/// Every body's pose as nodes, in body order (a parent comes before its children).
///
/// A tree-form body's pose is built from its parent's nodes and its own joint, by the formulas of
/// `model::tree` (R = R_p R_origin Rot(axis, q), o = o_p + R_p origin, and so on), so that a body thirteen joints
/// deep costs one joint's work. Building it from the body's declared expressions instead would walk the whole
/// product of its ancestors' rotations, written out in full, once per body: that is what made deep trees slow.
fn pose_nodes(p: &mut Program, model: &Model) -> Vec<PoseNodes> {
    let mut out: Vec<PoseNodes> = Vec::with_capacity(model.bodies.len());
    for body in &model.bodies {
        let exprs = |p: &mut Program, v: &[crate::expr::Expr]| -> Vec<usize> { v.iter().map(|e| p.expr(e)).collect() };
        let matrix = |p: &mut Program, m: &[[crate::expr::Expr; 3]; 3]| -> [[usize; 3]; 3] {
            std::array::from_fn(|i| std::array::from_fn(|j| p.expr(&m[i][j])))
        };
        let Some(j) = &body.joint else {
            let position = exprs(p, &body.position);
            out.push(PoseNodes { rotation: matrix(p, &body.rotation), frame_origin: position.clone(), position });
            continue;
        };
        let parent = j.parent.map(|i| &out[i]);
        let from_parent = |p: &mut Program, v: &[usize]| -> Vec<usize> {
            match parent {
                Some(pa) => mat_vec(p, &pa.rotation, v),
                None => v.to_vec(),
            }
        };
        let mut frame_origin = match (&j.joint_position, parent) {
            (Some(jp), Some(pa)) => {
                let (jp, at) = (exprs(p, jp), pa.position.clone());
                let turned = from_parent(p, &jp);
                vec_add(p, &at, &turned)
            }
            (Some(jp), None) => exprs(p, jp),
            (None, _) => {
                let o = exprs(p, &j.origin);
                let turned = from_parent(p, &o);
                match parent {
                    Some(pa) => vec_add(p, &pa.frame_origin.clone(), &turned),
                    None => turned,
                }
            }
        };
        let local = match (j.kind, j.coordinate) {
            (JointKind::Revolute, Some(_)) => j.turn(),
            _ => j.origin_rotation.clone(),
        };
        let local = matrix(p, &local);
        let rotation = match parent {
            Some(pa) => mat_mul(p, &pa.rotation.clone(), &local),
            None => local,
        };
        if let Some(travel) = j.travel() {
            // The travel R_origin axis q is in the parent's joint frame.
            let travel = exprs(p, &travel);
            let turned = from_parent(p, &travel);
            frame_origin = vec_add(p, &frame_origin, &turned);
        }
        let com = exprs(p, &j.centre_of_mass);
        let to_com = mat_vec(p, &rotation, &com);
        let position = vec_add(p, &frame_origin, &to_com);
        out.push(PoseNodes { rotation, position, frame_origin });
    }
    out
}

/// Builds the structured programs of a model; `None` when its loops cannot be closed loop by loop
/// (`crate::structured_loops`).
pub fn structured(model: &Model) -> Option<Structured> {
    let n = model.dof();
    let nu = model.inputs();
    let mut p = Program::default();
    let loops = crate::structured_loops::loop_nodes(&mut p, model)?;
    let zero = p.num(Rational::ZERO);
    let half = Rational::new(1, 2);
    // Time derivatives: q → q̇ → q̈, with a dependent coordinate's rate and acceleration from its loop.
    let rates = loops.rates.clone();
    let tangent_leaf = |p: &mut Program, s: Sym| match s {
        Sym::Coord(i) => rates.get(i).copied(),
        Sym::Vel(k) => Some(p.expr(&crate::expr::Expr::sym(Sym::Acc(k)))),
        _ => None,
    };
    let mut time = Differentiator::new();
    for &(rate, acc) in &loops.accelerations {
        time.seed(rate, acc);
        // Products take a scale out of their factors, so a scaled rate is also seeded without its scale.
        if let Node::Scale(r, inner) = p.nodes[rate].clone() {
            let unscaled = p.scale(r.recip(), acc);
            time.seed(inner, unscaled);
        }
    }
    // One differentiator per rate and per input, shared by all bodies (a node's derivative is fixed).
    let mut by_rate: Vec<Differentiator> = (0..n).map(|_| Differentiator::new()).collect();
    let mut by_input: Vec<Differentiator> = (0..nu).map(|_| Differentiator::new()).collect();
    let mut no_acc = BTreeMap::new();
    let mut no_input = BTreeMap::new();

    let mut mass = vec![vec![zero; n]; n];
    let mut bias = vec![zero; n];
    let mut gravity = vec![zero; n];
    let mut input = vec![vec![zero; nu]; n];
    let mut general = vec![zero; n];
    let mut rhs = vec![zero; n];
    let mut coupling = Vec::new();
    let mut contributions = Vec::new();
    let mut velocities = Vec::new();
    let mut efforts = Vec::new();
    let mut kinetic = Vec::new();
    let mut potential = Vec::new();
    let poses = pose_nodes(&mut p, model);
    let rotations: Vec<&[[usize; 3]; 3]> = poses.iter().map(|x| &x.rotation).collect();
    let applied = applied_in(&mut Nodes(&mut p), model, &rotations);
    for (k, body) in model.bodies.iter().enumerate() {
        let dim = body.motion.dim();
        let pos = poses[k].position.clone();
        let r = poses[k].rotation;
        let mut u: Vec<usize> = pos.iter().map(|&x| time.d(&mut p, x, &tangent_leaf)).collect();
        let omega: Vec<usize> = match body.motion {
            Motion::Planar => {
                let angle = body.angle.as_ref().map(|a| p.expr(a)).unwrap_or(zero);
                vec![time.d(&mut p, angle, &tangent_leaf)]
            }
            Motion::Spatial => {
                // ω in the body frame: the axial vector of Rᵀ Ṙ.
                let rd: [[usize; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| r[i][j]));
                let rd = rd.map(|row| row.map(|x| time.d(&mut p, x, &tangent_leaf)));
                let entry = |p: &mut Program, i: usize, j: usize| {
                    let col_i = [r[0][i], r[1][i], r[2][i]];
                    let col_j = [rd[0][j], rd[1][j], rd[2][j]];
                    dot(p, &col_i, &col_j)
                };
                vec![entry(&mut p, 2, 1), entry(&mut p, 0, 2), entry(&mut p, 1, 0)]
            }
        };
        u.extend(omega.iter().copied());
        // C_k = ∂u_k/∂q̇, one column per rate.
        let c: Vec<Vec<usize>> = u
            .iter()
            .map(|&x| {
                (0..n)
                    .map(|j| {
                        by_rate[j]
                            .d(&mut p, x, &|p: &mut Program, s: Sym| (s == Sym::Vel(j)).then(|| p.num(Rational::ONE)))
                    })
                    .collect()
            })
            .collect();
        coupling.extend(c.iter().flatten().copied());
        // u̇_k, and its part at q̈ = 0 (the velocity-product accelerations Ċ_k q̇).
        let a: Vec<usize> = u.iter().map(|&x| time.d(&mut p, x, &tangent_leaf)).collect();
        let acc_zero = |p: &mut Program, s: Sym| matches!(s, Sym::Acc(_)).then(|| p.num(Rational::ZERO));
        let a0: Vec<usize> = a.iter().map(|&x| rebuild(&mut p, x, &acc_zero, &BTreeMap::new(), &mut no_acc)).collect();
        let m = p.expr(&body.mass);
        let inertia: [[usize; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| p.expr(&body.inertia[i][j])));
        // The inertial efforts m v̇_G and I ω̇ + ω × I ω, for accelerations `acc`.
        let inertial = |p: &mut Program, acc: &[usize]| -> Vec<usize> {
            let mut f: Vec<usize> = acc[..dim].iter().map(|&x| p.mul(m, x)).collect();
            match body.motion {
                Motion::Planar => f.push(p.mul(inertia[2][2], acc[2])),
                Motion::Spatial => {
                    let iwd = mat_vec(p, &inertia, &acc[3..6]);
                    let iw = mat_vec(p, &inertia, &omega);
                    let gyro = cross(p, &omega, &iw);
                    f.extend((0..3).map(|i| p.add(iwd[i], gyro[i])));
                }
            }
            f
        };
        let full = inertial(&mut p, &a);
        let velocity_terms = inertial(&mut p, &a0);
        // Applied efforts: the constant ones (gravity, forces) and each input's.
        let (fa, ma) = &applied[k];
        let mut fa_nodes: Vec<usize> = fa[..dim].to_vec();
        match body.motion {
            Motion::Planar => fa_nodes.push(ma[2]),
            Motion::Spatial => fa_nodes.extend(ma.iter().copied()),
        }
        let input_zero = |p: &mut Program, s: Sym| matches!(s, Sym::Input(_)).then(|| p.num(Rational::ZERO));
        let constant: Vec<usize> =
            fa_nodes.iter().map(|&x| rebuild(&mut p, x, &input_zero, &BTreeMap::new(), &mut no_input)).collect();
        let per_input: Vec<Vec<usize>> = (0..nu)
            .map(|j| {
                fa_nodes
                    .iter()
                    .map(|&x| {
                        by_input[j]
                            .d(&mut p, x, &|p: &mut Program, s: Sym| (s == Sym::Input(j)).then(|| p.num(Rational::ONE)))
                    })
                    .collect()
            })
            .collect();
        let column = |i: usize| -> Vec<usize> { c.iter().map(|row| row[i]).collect() };
        let mut contribution = Vec::new();
        // diag(m, I) C_k, column by column, for the mass matrix.
        let weighted: Vec<Vec<usize>> = (0..n)
            .map(|j| {
                let col = column(j);
                let mut w: Vec<usize> = col[..dim].iter().map(|&x| p.mul(m, x)).collect();
                match body.motion {
                    Motion::Planar => w.push(p.mul(inertia[2][2], col[2])),
                    Motion::Spatial => w.extend(mat_vec(&mut p, &inertia, &col[3..6])),
                }
                w
            })
            .collect();
        // The effort vectors whose projections give M q̈ + h + g, B τ − h − g and C_kᵀ f_k.
        let inertial_minus_constant: Vec<usize> = full.iter().zip(&constant).map(|(&x, &y)| p.sub(x, y)).collect();
        let applied_minus_velocity: Vec<usize> =
            fa_nodes.iter().zip(&velocity_terms).map(|(&x, &y)| p.sub(x, y)).collect();
        let f: Vec<usize> = fa_nodes.iter().zip(&full).map(|(&x, &y)| p.sub(x, y)).collect();
        for i in 0..n {
            let ci = column(i);
            for j in 0..=i {
                let t = dot(&mut p, &ci, &weighted[j]);
                mass[i][j] = p.add(mass[i][j], t);
            }
            let t = dot(&mut p, &ci, &velocity_terms);
            bias[i] = p.add(bias[i], t);
            let t = dot(&mut p, &ci, &constant);
            gravity[i] = p.sub(gravity[i], t);
            for j in 0..nu {
                let t = dot(&mut p, &ci, &per_input[j]);
                input[i][j] = p.add(input[i][j], t);
            }
            let t = dot(&mut p, &ci, &inertial_minus_constant);
            general[i] = p.add(general[i], t);
            let t = dot(&mut p, &ci, &applied_minus_velocity);
            rhs[i] = p.add(rhs[i], t);
            contribution.push(dot(&mut p, &ci, &f));
        }
        contributions.push(contribution);
        velocities.push(u.clone());
        efforts.push(f);
        // Energies: T = ½ m v·v + ½ ωᵀ I ω, V = −m g·p (the constant forces are added below).
        let vv = dot(&mut p, &u[..dim], &u[..dim]);
        let mv = p.mul(m, vv);
        kinetic.push(p.scale(half.clone(), mv));
        let iw: Vec<usize> = match body.motion {
            Motion::Planar => vec![p.mul(inertia[2][2], omega[0])],
            Motion::Spatial => mat_vec(&mut p, &inertia, &omega),
        };
        let wiw = dot(&mut p, &omega, &iw);
        kinetic.push(p.scale(half.clone(), wiw));
        let g: Vec<usize> = model.gravity[..dim].iter().map(|e| p.expr(e)).collect();
        let gp = dot(&mut p, &g, &pos);
        let mgp = p.mul(m, gp);
        potential.push(p.neg(mgp));
    }
    for f in &model.forces {
        let body = &model.bodies[f.body];
        let dim = body.motion.dim();
        let mut point = Vec::new();
        let pose = &poses[f.body];
        for i in 0..dim {
            let pos = pose.position[i];
            let offs: Vec<usize> = (0..dim)
                .map(|c| {
                    let x = p.expr(&f.point[c]);
                    p.mul(pose.rotation[i][c], x)
                })
                .collect();
            let off = sum(&mut p, offs);
            point.push(p.add(pos, off));
        }
        let force: Vec<usize> = f.force[..dim].iter().map(|e| p.expr(e)).collect();
        let w = dot(&mut p, &force, &point);
        potential.push(p.neg(w));
    }
    let kinetic_energy = sum(&mut p, kinetic);
    let potential_energy = sum(&mut p, potential);
    let mass_matrix: Vec<usize> =
        (0..n).flat_map(|i| (0..n).map(move |j| (i, j))).map(|(i, j)| mass[i.max(j)][i.min(j)]).collect();
    let nonlinear_effects: Vec<usize> = bias.iter().zip(&gravity).map(|(&h, &g)| p.add(h, g)).collect();
    let mut s = Structured {
        graph: p,
        sums: Terms {
            mass_matrix,
            bias,
            gravity,
            input_matrix: input.into_iter().flatten().collect(),
            generalized_forces: general,
            rhs,
            nonlinear_effects,
        },
        coupling,
        kinetic_energy,
        potential_energy,
        contributions,
        velocities,
        efforts,
        tree: None,
        derived: None,
        dependent_rates: loops.dependent_rates,
        closure: None,
    };
    s.tree = crate::recursive::tree(&mut s.graph, model);
    fold_identities(&mut s);
    Some(s)
}

impl Structured {
    fn roots_mut(&mut self) -> Vec<&mut usize> {
        let (sums, mut last) = self.sums.roots_mut();
        let mut v: Vec<&mut usize> = sums.collect();
        let mut tree_last = None;
        v.extend(self.coupling.iter_mut());
        v.push(&mut self.kinetic_energy);
        v.push(&mut self.potential_energy);
        v.extend(self.dependent_rates.iter_mut());
        for c in &mut self.contributions {
            v.extend(c.iter_mut());
        }
        if let Some(t) = &mut self.tree {
            let (roots, nle) = t.roots_mut();
            v.extend(roots);
            tree_last = Some(nle);
        }
        // Last, so that the nodes the emitted functions use are rebuilt in the same order as without them.
        for u in self.velocities.iter_mut().chain(self.efforts.iter_mut()) {
            v.extend(u.iter_mut());
        }
        v.extend(&mut last);
        v.extend(tree_last.into_iter().flatten());
        v
    }
}

/// Replaces the nodes that are identically a small number by that number, when the replacement agrees with the
/// original program at independent check points; otherwise leaves the outputs as they are (the rebuilt nodes
/// stay in the table, unused).
fn fold_identities(s: &mut Structured) {
    let found = constant_nodes(&s.graph, &sample_points(0x5eed_0001, 3));
    if found.is_empty() {
        return;
    }
    let before: Vec<usize> = s.roots_mut().into_iter().map(|r| *r).collect();
    // Nodes are only ever appended, so the rebuilt roots live in the same table as the originals, and one
    // evaluation per check point gives both.
    let p = &mut s.graph;
    let mut memo = BTreeMap::new();
    let keep = |_: &mut Program, _: Sym| None;
    let after: Vec<usize> = before.iter().map(|&r| rebuild(p, r, &keep, &found, &mut memo)).collect();
    let checks = sample_points(0x5eed_0002, 4);
    let agrees = checks.iter().all(|pt| {
        let v = p.values(&value_at(pt));
        before.iter().zip(&after).all(|(&a, &b)| (v[a] - v[b]).abs() <= 1e-9 * (1.0 + v[a].abs()))
    });
    if agrees {
        for (r, a) in s.roots_mut().into_iter().zip(after) {
            *r = a;
        }
    }
}
