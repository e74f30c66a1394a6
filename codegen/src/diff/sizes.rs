//! How much each entry of M, h, g and B, each body's share of it and each body's pose, u_k, C_k and f_k moved:
//! the largest change over the fixed states and the parameter sets, relative to the largest magnitude of the
//! old value there. Values below 1e-10 of their block's magnitude (all of M, h, g or B) count as zero, so that
//! rounding never reads as a change.

use super::numeric::{states, BodyNumbers, Numeric};

/// Changes below this fraction of a block's largest magnitude are rounding.
const NOISE: f64 = 1e-10;

/// The sizes of the changes, in the order of `super::entries` and of the bodies by name.
#[derive(Clone, Debug, Default)]
pub struct Sizes {
    /// The relative change of every entry: 0 for none, infinity where the old entry was zero.
    pub entries: Vec<f64>,
    /// Whether each body's share of each entry changed, `[body][entry]`.
    pub shares: Vec<Vec<bool>>,
    /// Each body's own quantities.
    pub bodies: Vec<BodySizes>,
    /// How many states (closed, for loop models) and parameter sets the numbers are taken over.
    pub states: usize,
    pub sets: usize,
}

/// The changes of one body's quantities; all zero for a body that only one model has.
#[derive(Clone, Copy, Debug, Default)]
pub struct BodySizes {
    /// The largest displacement of its centre of mass (in the model's length unit).
    pub position: f64,
    /// The largest change of an entry of its rotation matrix (about the angle, in radians, for small ones).
    pub rotation: f64,
    /// Relative changes of u_k, C_k, f_k and of its share C_kᵀ f_k of M, h, g and B.
    pub u: f64,
    pub c: f64,
    pub f: f64,
    pub share: f64,
}

/// Running maxima of |old| and |new − old| for one quantity.
#[derive(Clone, Copy, Debug, Default)]
struct Max {
    old: f64,
    new: f64,
    delta: f64,
}

impl Max {
    fn add(&mut self, a: &[f64], b: &[f64]) {
        if a.len() != b.len() {
            self.delta = f64::INFINITY;
            return;
        }
        for (x, y) in a.iter().zip(b) {
            self.old = self.old.max(x.abs());
            self.new = self.new.max(y.abs());
            self.delta = self.delta.max((y - x).abs());
        }
    }

    /// Like `add`, with the change measured as the Euclidean norm of the difference of the two vectors.
    fn add_norm(&mut self, a: &[f64], b: &[f64]) {
        let norm = |v: &mut dyn Iterator<Item = f64>| v.map(|x| x * x).sum::<f64>().sqrt();
        if a.len() != b.len() {
            self.delta = f64::INFINITY;
            return;
        }
        self.old = self.old.max(norm(&mut a.iter().copied()));
        self.new = self.new.max(norm(&mut b.iter().copied()));
        self.delta = self.delta.max(norm(&mut a.iter().zip(b).map(|(x, y)| y - x)));
    }

    /// The relative change, with `scale` the magnitude below whose `NOISE` fraction a value is zero.
    fn relative(&self, scale: f64) -> f64 {
        let tol = NOISE * scale.max(self.old).max(self.new);
        if self.delta <= tol {
            0.0
        } else if self.old <= tol {
            f64::INFINITY
        } else {
            self.delta / self.old
        }
    }
}

/// Which block (M, h, g, B) each entry belongs to, for `n` coordinates and `nu` inputs.
fn blocks(n: usize, nu: usize) -> Vec<usize> {
    let mut v = vec![0; n * (n + 1) / 2];
    v.extend(std::iter::repeat_n(1, n));
    v.extend(std::iter::repeat_n(2, n));
    v.extend(std::iter::repeat_n(3, n * nu));
    v
}

/// Compares two models numerically. `sets` pairs their parameter values; `bodies` names the bodies of both in
/// report order.
pub fn sizes(old: &Numeric, new: &Numeric, sets: &[(Vec<f64>, Vec<f64>)], bodies: &[String]) -> Sizes {
    let (n, nu) = (old.model.dof(), old.model.inputs());
    let block = blocks(n, nu);
    let count = block.len();
    let index = |m: &Numeric, name: &str| m.model.bodies.iter().position(|b| b.name == name);
    let pairs: Vec<(Option<usize>, Option<usize>)> = bodies.iter().map(|b| (index(old, b), index(new, b))).collect();
    let mut entries = vec![Max::default(); count];
    let mut shares = vec![vec![Max::default(); count]; bodies.len()];
    let mut own = vec![[Max::default(); 6]; bodies.len()];
    let mut used = 0;
    for (pa, pb) in sets {
        for (q, qd, qdd) in states(old.model) {
            let (Some(a), Some(b)) = (old.at(pa, &q, &qd, &qdd), new.at(pb, &q, &qd, &qdd)) else { continue };
            used += 1;
            let total =
                |v: &[BodyNumbers]| -> Vec<f64> { (0..count).map(|e| v.iter().map(|x| x.entries[e]).sum()).collect() };
            let (ta, tb) = (total(&a), total(&b));
            for e in 0..count {
                entries[e].add(&ta[e..=e], &tb[e..=e]);
            }
            let zero = vec![0.0; count];
            for (k, (ia, ib)) in pairs.iter().enumerate() {
                let sa = ia.map_or(&zero, |i| &a[i].entries);
                let sb = ib.map_or(&zero, |i| &b[i].entries);
                for e in 0..count {
                    shares[k][e].add(&sa[e..=e], &sb[e..=e]);
                }
                if let (Some(i), Some(j)) = (ia, ib) {
                    let (x, y) = (&a[*i], &b[*j]);
                    own[k][0].add_norm(&x.position, &y.position);
                    own[k][1].add(&x.rotation, &y.rotation);
                    own[k][2].add(&x.u, &y.u);
                    own[k][3].add(&x.c, &y.c);
                    own[k][4].add(&x.f, &y.f);
                    own[k][5].add(&x.entries, &y.entries);
                }
            }
        }
    }
    let mut scale = [0.0f64; 4];
    for (e, m) in entries.iter().enumerate() {
        scale[block[e]] = scale[block[e]].max(m.old).max(m.new);
    }
    Sizes {
        entries: entries.iter().enumerate().map(|(e, m)| m.relative(scale[block[e]])).collect(),
        shares: shares
            .iter()
            .map(|v| v.iter().enumerate().map(|(e, m)| m.relative(scale[block[e]]) > 0.0).collect())
            .collect(),
        bodies: own
            .iter()
            .map(|o| BodySizes {
                position: if o[0].delta > NOISE * o[0].old.max(1.0) { o[0].delta } else { 0.0 },
                rotation: if o[1].delta > NOISE { o[1].delta } else { 0.0 },
                u: o[2].relative(0.0),
                c: o[3].relative(0.0),
                f: o[4].relative(0.0),
                share: o[5].relative(scale.iter().fold(0.0, |a: f64, b| a.max(*b))),
            })
            .collect(),
        states: used / sets.len().max(1),
        sets: sets.len(),
    }
}
