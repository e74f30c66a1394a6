//! Straight-line programs: a set of output expressions turned into one shared DAG (common subexpressions
//! found by hash-consing), with one sine-cosine pair per distinct angle. No CAS types appear here.
//!
//! Products are built as left-deep chains over factors sorted with the kinematic factors first, so that
//! products sharing their kinematic part (`cos(q4)*sin(q4)*qd1`) share the chain's prefix.

use std::collections::BTreeMap;

use crate::expr::{Expr, Func, Rational, Sym};

/// A value the program reads or computes once.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Leaf {
    Sym(Sym),
    /// The sine of angle `k` of [`Program::angles`].
    Sin(usize),
    Cos(usize),
}

/// A node of the DAG.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Node {
    Leaf(Leaf),
    Num(Rational),
    /// A sum; `true` marks a subtracted operand.
    Add(Vec<(bool, usize)>),
    /// A binary product.
    Mul(usize, usize),
    /// A number times a node.
    Scale(Rational, usize),
    /// An integer power ≥ 2.
    Pow(usize, u32),
    /// The reciprocal.
    Recip(usize),
}

impl Node {
    /// Calls `f` with each node this one reads, in order (a sine or cosine reads its angle through the program's
    /// `angles`, which is not an operand here).
    #[inline]
    pub fn for_each_operand(&self, mut f: impl FnMut(usize)) {
        match self {
            Node::Add(ops) => ops.iter().for_each(|(_, i)| f(*i)),
            Node::Mul(a, b) => {
                f(*a);
                f(*b);
            }
            Node::Scale(_, a) | Node::Pow(a, _) | Node::Recip(a) => f(*a),
            Node::Leaf(_) | Node::Num(_) => {}
        }
    }
}

/// Operation counts of a program, as reported in the generated files.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Cost {
    pub adds: usize,
    pub muls: usize,
    pub divs: usize,
    pub trig: usize,
}

impl Cost {
    pub fn total(&self) -> usize {
        self.adds + self.muls + self.divs + self.trig
    }
}

/// The count of two pieces of code run one after the other.
impl std::ops::Add for Cost {
    type Output = Cost;

    fn add(self, o: Cost) -> Cost {
        Cost { adds: self.adds + o.adds, muls: self.muls + o.muls, divs: self.divs + o.divs, trig: self.trig + o.trig }
    }
}

/// The count of a piece of code run `k` times.
impl std::ops::Mul<usize> for Cost {
    type Output = Cost;

    fn mul(self, k: usize) -> Cost {
        Cost { adds: self.adds * k, muls: self.muls * k, divs: self.divs * k, trig: self.trig * k }
    }
}

/// The hash-consing index from a node to its place. It is only looked up and inserted into, never iterated, so
/// its order cannot reach any output; a hash map with a fixed-seed hasher finds a node with one hash and one
/// comparison where an ordered map compared it with a dozen others (a tenth of a large model's generation).
#[allow(clippy::disallowed_types)]
type Index = std::collections::HashMap<Node, usize, foldhash::fast::FixedState>;

#[derive(Clone, Debug, Default)]
pub struct Program {
    pub nodes: Vec<Node>,
    /// The argument node of every angle whose sine or cosine is used.
    pub angles: Vec<usize>,
    pub outputs: Vec<usize>,
    index: Index,
    angle_index: BTreeMap<Expr, usize>,
}

fn sort_key(e: &Expr) -> (u8, Expr) {
    // Kinematic factors (trig, rates, coordinates) first, parameters and sums last.
    let rank = match e {
        Expr::Fn(..) => 0,
        Expr::Pow(b, _) if matches!(**b, Expr::Fn(..)) => 0,
        Expr::Sym(Sym::Vel(_) | Sym::Acc(_) | Sym::Input(_) | Sym::Coord(_)) => 1,
        Expr::Pow(..) => 2,
        Expr::Sym(Sym::Param(_)) => 2,
        _ => 3,
    };
    (rank, e.clone())
}

impl Program {
    fn intern(&mut self, n: Node) -> usize {
        if let Some(&i) = self.index.get(&n) {
            return i;
        }
        self.nodes.push(n.clone());
        self.index.insert(n, self.nodes.len() - 1);
        self.nodes.len() - 1
    }

    fn angle(&mut self, arg: &Expr) -> usize {
        if let Some(&k) = self.angle_index.get(arg) {
            return k;
        }
        let node = self.build(arg);
        let k = self.angle_of(node);
        self.angle_index.insert(arg.clone(), k);
        k
    }

    /// The index of the angle whose argument is `node`, registering it if new.
    fn angle_of(&mut self, node: usize) -> usize {
        if let Some(k) = self.angles.iter().position(|&a| a == node) {
            return k;
        }
        self.angles.push(node);
        self.angles.len() - 1
    }

    fn build(&mut self, e: &Expr) -> usize {
        match e {
            Expr::Num(r) => self.intern(Node::Num(r.clone())),
            Expr::Sym(s) => self.intern(Node::Leaf(Leaf::Sym(*s))),
            Expr::Fn(f, a) => {
                let k = self.angle(a);
                self.intern(Node::Leaf(match f {
                    Func::Sin => Leaf::Sin(k),
                    Func::Cos => Leaf::Cos(k),
                }))
            }
            Expr::Pow(b, n) => {
                let base = self.build(b);
                // Exponents are bounded by the model's degree limit (syntax), far below u32::MAX.
                let k =
                    u32::try_from(n.unsigned_abs()).expect("an exponent beyond u32 (the degree limit is far lower)");
                let p = if k == 1 { base } else { self.intern(Node::Pow(base, k)) };
                if *n < 0 {
                    self.intern(Node::Recip(p))
                } else {
                    p
                }
            }
            Expr::Mul(_) => {
                let (c, mut rest) = e.split_coefficient();
                rest.sort_by_key(sort_key);
                let mut acc: Option<usize> = None;
                for f in &rest {
                    let id = self.build(f);
                    acc = Some(match acc {
                        None => id,
                        Some(a) => self.intern(Node::Mul(a, id)),
                    });
                }
                let acc = acc.unwrap_or_else(|| self.intern(Node::Num(Rational::ONE)));
                if c.is_one() {
                    acc
                } else {
                    self.intern(Node::Scale(c, acc))
                }
            }
            Expr::Add(v) => {
                let mut ops: Vec<(bool, usize)> = v
                    .iter()
                    .map(|t| {
                        let (c, _) = t.split_coefficient();
                        if c.is_negative() {
                            (true, self.build(&t.clone().neg()))
                        } else {
                            (false, self.build(t))
                        }
                    })
                    .collect();
                ops.sort_by_key(|(neg, id)| (*neg, *id));
                self.intern(Node::Add(ops))
            }
        }
    }

    /// The node of an expression, sharing every subexpression already in the program.
    pub fn expr(&mut self, e: &Expr) -> usize {
        self.build(e)
    }

    /// The number `r` as a node.
    pub fn num(&mut self, r: Rational) -> usize {
        self.intern(Node::Num(r))
    }

    /// A node as it is, shared if already present (for powers and reciprocals).
    pub fn node(&mut self, n: Node) -> usize {
        self.intern(n)
    }

    /// The value of `n` when it is a number.
    pub fn as_num(&self, n: usize) -> Option<Rational> {
        match &self.nodes[n] {
            Node::Num(r) => Some(r.clone()),
            _ => None,
        }
    }

    /// `a + b`, with numbers folded and zeros dropped; a negated operand becomes a subtraction.
    pub fn add(&mut self, a: usize, b: usize) -> usize {
        match (self.as_num(a), self.as_num(b)) {
            (Some(x), Some(y)) => return self.num(x.add(&y)),
            (Some(x), _) if x.is_zero() => return b,
            (_, Some(y)) if y.is_zero() => return a,
            _ => {}
        }
        let operand = |p: &Program, n: usize| match &p.nodes[n] {
            Node::Scale(r, x) if *r == Rational::int(-1) => (true, *x),
            _ => (false, n),
        };
        let mut ops = vec![operand(self, a), operand(self, b)];
        if ops.iter().all(|(neg, _)| *neg) {
            let sum = self.add(ops[0].1, ops[1].1);
            return self.neg(sum);
        }
        ops.sort();
        self.intern(Node::Add(ops))
    }

    /// `a − b`.
    pub fn sub(&mut self, a: usize, b: usize) -> usize {
        let nb = self.neg(b);
        self.add(a, nb)
    }

    /// `−a`.
    pub fn neg(&mut self, a: usize) -> usize {
        self.scale(Rational::int(-1), a)
    }

    /// `r · a`, with numbers folded.
    pub fn scale(&mut self, r: Rational, a: usize) -> usize {
        if r.is_zero() {
            return self.num(Rational::ZERO);
        }
        if r.is_one() {
            return a;
        }
        match &self.nodes[a] {
            Node::Num(x) => self.num(x.mul(&r)),
            &Node::Scale(ref x, inner) => self.scale(x.mul(&r), inner),
            _ => self.intern(Node::Scale(r, a)),
        }
    }

    /// `a · b`, with numbers folded, zeros and ones exploited, and the operands in a fixed order.
    pub fn mul(&mut self, a: usize, b: usize) -> usize {
        if let Some(x) = self.as_num(a) {
            return self.scale(x, b);
        }
        if let Some(y) = self.as_num(b) {
            return self.scale(y, a);
        }
        // Scales move outside the product, so that −x·y and x·(−y) are one node.
        if let Node::Scale(r, x) = self.nodes[a].clone() {
            let p = self.mul(x, b);
            return self.scale(r, p);
        }
        if let Node::Scale(r, y) = self.nodes[b].clone() {
            let p = self.mul(a, y);
            return self.scale(r, p);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Mul(a, b))
    }

    /// The sine of the angle `arg`.
    pub fn sin(&mut self, arg: usize) -> usize {
        if self.as_num(arg).is_some_and(|r| r.is_zero()) {
            return self.num(Rational::ZERO);
        }
        let k = self.angle_of(arg);
        self.intern(Node::Leaf(Leaf::Sin(k)))
    }

    /// The cosine of the angle `arg`.
    pub fn cos(&mut self, arg: usize) -> usize {
        if self.as_num(arg).is_some_and(|r| r.is_zero()) {
            return self.num(Rational::ONE);
        }
        let k = self.angle_of(arg);
        self.intern(Node::Leaf(Leaf::Cos(k)))
    }

    /// The program computing `outputs` from this one's nodes: only the nodes they need, renumbered in order.
    pub fn with_outputs(&self, outputs: Vec<usize>) -> Program {
        let live = self.reachable(&outputs);
        let mut new_index = vec![usize::MAX; self.nodes.len()];
        for (i, &n) in live.iter().enumerate() {
            new_index[n] = i;
        }
        let mut angle_map = vec![usize::MAX; self.angles.len()];
        let mut out = Program::default();
        for k in self.angles_read(&live) {
            angle_map[k] = out.angles.len();
            out.angles.push(new_index[self.angles[k]]);
        }
        for &n in &live {
            let node = match &self.nodes[n] {
                Node::Leaf(Leaf::Sin(k)) => Node::Leaf(Leaf::Sin(angle_map[*k])),
                Node::Leaf(Leaf::Cos(k)) => Node::Leaf(Leaf::Cos(angle_map[*k])),
                Node::Add(ops) => Node::Add(ops.iter().map(|(neg, i)| (*neg, new_index[*i])).collect()),
                Node::Mul(a, b) => Node::Mul(new_index[*a], new_index[*b]),
                Node::Scale(r, a) => Node::Scale(r.clone(), new_index[*a]),
                Node::Pow(a, k) => Node::Pow(new_index[*a], *k),
                Node::Recip(a) => Node::Recip(new_index[*a]),
                other => other.clone(),
            };
            out.nodes.push(node);
        }
        out.outputs = outputs.iter().map(|&o| new_index[o]).collect();
        out
    }

    /// The value of every node, in node order, with the symbols' values given by `value`.
    pub fn values(&self, value: &impl Fn(Sym) -> f64) -> Vec<f64> {
        let mut v: Vec<f64> = Vec::with_capacity(self.nodes.len());
        for n in &self.nodes {
            let x = match n {
                Node::Leaf(Leaf::Sym(s)) => value(*s),
                Node::Leaf(Leaf::Sin(k)) => v[self.angles[*k]].sin(),
                Node::Leaf(Leaf::Cos(k)) => v[self.angles[*k]].cos(),
                Node::Num(r) => r.to_f64(),
                Node::Add(ops) => ops.iter().map(|(neg, i)| if *neg { -v[*i] } else { v[*i] }).sum(),
                Node::Mul(a, b) => v[*a] * v[*b],
                Node::Scale(r, a) => r.to_f64() * v[*a],
                Node::Pow(a, k) => v[*a].powi(i32::try_from(*k).unwrap_or(i32::MAX)),
                Node::Recip(a) => 1.0 / v[*a],
            };
            v.push(x);
        }
        v
    }

    /// The exact values of the outputs, with the symbols' values given by `value` and angle `k`'s sine and cosine
    /// by `angle(k)`: `None` when a live node has no exact value (an angle without one, or a division by zero).
    pub fn exact_eval(
        &self,
        value: &impl Fn(Sym) -> Rational,
        angle: &impl Fn(usize) -> Option<(Rational, Rational)>,
    ) -> Option<Vec<Rational>> {
        let mut v: Vec<Option<Rational>> = vec![None; self.nodes.len()];
        for n in self.live() {
            let get = |i: usize| v[i].as_ref();
            let x = match &self.nodes[n] {
                Node::Leaf(Leaf::Sym(s)) => value(*s),
                Node::Leaf(Leaf::Sin(k)) => angle(*k)?.0,
                Node::Leaf(Leaf::Cos(k)) => angle(*k)?.1,
                Node::Num(r) => r.clone(),
                Node::Add(ops) => ops.iter().try_fold(Rational::ZERO, |acc, (neg, i)| {
                    let x = get(*i)?;
                    Some(if *neg { acc.add(&x.neg()) } else { acc.add(x) })
                })?,
                Node::Mul(a, b) => get(*a)?.mul(get(*b)?),
                Node::Scale(r, a) => r.mul(get(*a)?),
                Node::Pow(a, k) => get(*a)?.pow(i64::from(*k)),
                Node::Recip(a) => {
                    let x = get(*a)?;
                    if x.is_zero() {
                        return None;
                    }
                    x.recip()
                }
            };
            v[n] = Some(x);
        }
        self.outputs.iter().map(|&o| v[o].clone()).collect()
    }

    /// The values of the outputs.
    pub fn eval(&self, value: &impl Fn(Sym) -> f64) -> Vec<f64> {
        let v = self.values(value);
        self.outputs.iter().map(|&o| v[o]).collect()
    }

    /// The program computing `outputs`, in order.
    pub fn new(outputs: &[Expr]) -> Program {
        let mut p = Program::default();
        p.outputs = outputs.iter().map(|e| p.build(e)).collect();
        p
    }

    /// How many times each node is read by other nodes, angles and outputs.
    pub fn uses(&self) -> Vec<usize> {
        let mut uses = vec![0; self.nodes.len()];
        for n in self.live() {
            self.nodes[n].for_each_operand(|i| uses[i] += 1);
        }
        for k in self.used_angles() {
            uses[self.angles[k]] += 1;
        }
        for &o in &self.outputs {
            uses[o] += 1;
        }
        uses
    }

    /// The nodes reachable from the outputs (through the angles of the sines and cosines they read), in
    /// increasing order, which is a valid evaluation order.
    pub fn live(&self) -> Vec<usize> {
        self.reachable(&self.outputs)
    }

    /// The nodes reachable from `roots`, in increasing order.
    pub(crate) fn reachable(&self, roots: &[usize]) -> Vec<usize> {
        let mut live = vec![false; self.nodes.len()];
        let mut stack: Vec<usize> = roots.to_vec();
        while let Some(n) = stack.pop() {
            if live[n] {
                continue;
            }
            live[n] = true;
            match &self.nodes[n] {
                Node::Leaf(Leaf::Sin(k) | Leaf::Cos(k)) => stack.push(self.angles[*k]),
                node => node.for_each_operand(|i| stack.push(i)),
            }
        }
        (0..self.nodes.len()).filter(|i| live[*i]).collect()
    }

    /// The symbols the program reads.
    pub fn inputs(&self) -> Vec<Sym> {
        let mut v: Vec<Sym> = self
            .live()
            .into_iter()
            .filter_map(|n| match self.nodes[n] {
                Node::Leaf(Leaf::Sym(s)) => Some(s),
                _ => None,
            })
            .collect();
        v.sort();
        v.dedup();
        v
    }

    /// The angles actually used by live nodes.
    pub fn used_angles(&self) -> Vec<usize> {
        self.angles_read(&self.live())
    }

    /// The angles whose sine or cosine one of `nodes` is.
    fn angles_read(&self, nodes: &[usize]) -> Vec<usize> {
        let mut v: Vec<usize> = nodes
            .iter()
            .copied()
            .filter_map(|n| match self.nodes[n] {
                Node::Leaf(Leaf::Sin(k) | Leaf::Cos(k)) => Some(k),
                _ => None,
            })
            .collect();
        v.sort();
        v.dedup();
        v
    }

    /// The operation count: every live node is computed once, and every used angle costs one sine-cosine
    /// evaluation unless it is a number (whose sine and cosine the emitted code has as literals).
    pub fn cost(&self) -> Cost {
        let trig =
            self.used_angles().into_iter().filter(|&k| !matches!(self.nodes[self.angles[k]], Node::Num(_))).count();
        let mut c = Cost { trig, ..Cost::default() };
        for n in self.live() {
            match &self.nodes[n] {
                Node::Add(ops) => c.adds += ops.len().saturating_sub(1) + usize::from(ops.iter().all(|(neg, _)| *neg)),
                Node::Mul(..) => c.muls += 1,
                Node::Scale(r, _) => c.muls += usize::from(*r != Rational::int(-1)),
                Node::Pow(_, k) => c.muls += *k as usize - 1,
                Node::Recip(_) => c.divs += 1,
                Node::Leaf(_) | Node::Num(_) => {}
            }
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shared_subexpressions_are_computed_once() {
        let q = Expr::sym(Sym::Coord(0));
        let a = Expr::sym(Sym::Param(0));
        let b = Expr::sym(Sym::Param(1));
        let common = q.clone().cos().mul(q.clone().sin());
        let p = Program::new(&[common.clone().mul(a), common.mul(b), q.clone().cos()]);
        let cost = p.cost();
        assert_eq!(cost.trig, 1);
        assert_eq!(cost.muls, 3, "cos*sin once, then one product per output");
        assert_eq!(p.used_angles(), vec![0]);
    }

    #[test]
    fn constant_angles_cost_no_trig() {
        let q = Expr::sym(Sym::Coord(0));
        let a = Expr::Num(Rational::new(3, 25));
        let p = Program::new(&[q.clone().sin().mul(a.clone().cos()), a.sin()]);
        assert_eq!(p.used_angles().len(), 2);
        assert_eq!(p.cost().trig, 1, "only sin(q) is evaluated at run time");
    }
}
