//! Straight-line programs: a set of output expressions turned into one shared DAG (common subexpressions
//! found by hash-consing), with one sine-cosine pair per distinct angle. No CAS types appear here.
//!
//! Products are built as left-deep chains over factors sorted with the kinematic factors first, so that
//! products sharing their kinematic part (`cos(q4)*sin(q4)*qd1`) share the chain's prefix.

use std::collections::BTreeMap;

use crate::expr::{Expr, Func, Rational, Sym};

/// A value the program reads or computes once.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Leaf {
    Sym(Sym),
    /// The sine of angle `k` of [`Program::angles`].
    Sin(usize),
    Cos(usize),
}

/// A node of the DAG.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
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

#[derive(Clone, Debug, Default)]
pub struct Program {
    pub nodes: Vec<Node>,
    /// The argument node of every angle whose sine or cosine is used.
    pub angles: Vec<usize>,
    pub outputs: Vec<usize>,
    index: BTreeMap<Node, usize>,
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
        self.angles.push(node);
        self.angle_index.insert(arg.clone(), self.angles.len() - 1);
        self.angles.len() - 1
    }

    fn build(&mut self, e: &Expr) -> usize {
        match e {
            Expr::Num(r) => self.intern(Node::Num(*r)),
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
                let p = if n.unsigned_abs() == 1 { base } else { self.intern(Node::Pow(base, n.unsigned_abs() as u32)) };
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
            match &self.nodes[n] {
                Node::Add(ops) => ops.iter().for_each(|(_, i)| uses[*i] += 1),
                Node::Mul(a, b) => {
                    uses[*a] += 1;
                    uses[*b] += 1;
                }
                Node::Scale(_, a) | Node::Pow(a, _) | Node::Recip(a) => uses[*a] += 1,
                Node::Leaf(_) | Node::Num(_) => {}
            }
        }
        for &a in &self.angles {
            uses[a] += 1;
        }
        for &o in &self.outputs {
            uses[o] += 1;
        }
        uses
    }

    /// The nodes reachable from the outputs and angles, in increasing order (a valid evaluation order).
    pub fn live(&self) -> Vec<usize> {
        let mut live = vec![false; self.nodes.len()];
        let mut stack: Vec<usize> = self.outputs.clone();
        stack.extend(&self.angles);
        while let Some(n) = stack.pop() {
            if live[n] {
                continue;
            }
            live[n] = true;
            match &self.nodes[n] {
                Node::Add(ops) => stack.extend(ops.iter().map(|(_, i)| *i)),
                Node::Mul(a, b) => stack.extend([*a, *b]),
                Node::Scale(_, a) | Node::Pow(a, _) | Node::Recip(a) => stack.push(*a),
                Node::Leaf(Leaf::Sin(k) | Leaf::Cos(k)) => stack.push(self.angles[*k]),
                Node::Leaf(_) | Node::Num(_) => {}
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
        let mut v: Vec<usize> = self
            .live()
            .into_iter()
            .filter_map(|n| match self.nodes[n] {
                Node::Leaf(Leaf::Sin(k) | Leaf::Cos(k)) => Some(k),
                _ => None,
            })
            .collect();
        v.sort();
        v.dedup();
        v
    }

    /// The operation count: every live node is computed once.
    pub fn cost(&self) -> Cost {
        let mut c = Cost { trig: self.used_angles().len(), ..Cost::default() };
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
}
