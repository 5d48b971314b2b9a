//! RRT-Connect (Algorithm 1; Kuffner & LaValle 2000) with the paper's parameters.

use std::time::Instant;

use super::nearest::Index;
use super::{check_endpoints, Growth, PlanError, Planner, RawPath, Tree};
use crate::geom::Point;
use crate::params::{positive, ParamError};
use crate::rng::Rng;
use crate::validity::Validity;

/// RRT-Connect parameters (Table 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RrtParams {
    /// EXTEND step ε, metres. Default 0.4 m = 20 px at 50 px/m (Table 1).
    pub step: f64,
    /// Connection threshold, metres: the trees join when a node comes this close to
    /// the other tree's new node and the joining segment is free. Default 0.4 m = 20 px.
    pub threshold: f64,
    /// Maximum iterations k. Default 10000 (Table 1).
    pub max_iterations: usize,
    /// Wall-clock budget of one plan, seconds (OMPL's `solve(time)`): planning stops at
    /// whichever of this and `max_iterations` ends first. `None`: no time limit, so the
    /// result depends on the seed alone.
    pub time_limit: Option<f64>,
    /// Most nodes one tree may hold; a CONNECT stops growing there. Bounds the memory and
    /// time of a run whose step is tiny against the map (one CONNECT across a 700 m map at
    /// a 5 mm step adds 140 000 nodes). Default 2 000 000 (about 50 MB a tree).
    pub max_nodes: usize,
}

impl Default for RrtParams {
    fn default() -> Self {
        RrtParams {
            step: 0.4,
            threshold: 0.4,
            max_iterations: 10_000,
            time_limit: None,
            max_nodes: 2_000_000,
        }
    }
}

impl RrtParams {
    /// Rejects parameters that cannot work.
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("step", self.step)?;
        positive("threshold", self.threshold)?;
        if self.max_iterations == 0 {
            return Err(ParamError::new("max_iterations", 0, "must be at least 1"));
        }
        if let Some(t) = self.time_limit {
            positive("time_limit", t)?;
        }
        if self.max_nodes < 2 {
            return Err(ParamError::new(
                "max_nodes",
                self.max_nodes,
                "must be at least 2",
            ));
        }
        Ok(())
    }
}

/// The RRT-Connect planner.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RrtConnect {
    /// Parameters.
    pub params: RrtParams,
}

impl RrtConnect {
    /// A planner with the given parameters.
    pub fn new(params: RrtParams) -> Self {
        RrtConnect { params }
    }

    /// EXTEND: one step of at most ε from the nearest node towards `q`.
    fn extend<V: Validity + ?Sized>(
        &self,
        v: &V,
        (tree, index): (&mut Tree, &mut Index),
        q: &Point,
    ) -> (Growth, usize) {
        let (near, d2) = index.nearest(&tree.nodes, q);
        let from = tree.nodes[near];
        let d = d2.sqrt();
        let (target, status) = if d <= self.params.step {
            (*q, Growth::Reached)
        } else {
            (from + (q - from) * (self.params.step / d), Growth::Advanced)
        };
        if !v.segment_free(&from, &target) {
            return (Growth::Trapped, near);
        }
        let k = tree.add(target, near);
        index.added(&tree.nodes);
        (status, k)
    }

    /// CONNECT: extend `tree` greedily towards `q` until it joins (within the threshold
    /// and with a free joining segment) or is trapped. Returns the joining node.
    fn connect<V: Validity + ?Sized>(
        &self,
        v: &V,
        (tree, index): (&mut Tree, &mut Index),
        q: &Point,
    ) -> Option<usize> {
        let (mut near, d2) = index.nearest(&tree.nodes, q);
        let mut d = d2.sqrt();
        loop {
            let from = tree.nodes[near];
            if d <= self.params.threshold {
                return v.segment_free(&from, q).then_some(near);
            }
            let next = from + (q - from) * (self.params.step / d);
            if tree.nodes.len() >= self.params.max_nodes || !v.segment_free(&from, &next) {
                return None;
            }
            // The new node is nearer to q than any other node, so it is the next nearest.
            near = tree.add(next, near);
            index.added(&tree.nodes);
            d -= self.params.step;
        }
    }
}

impl Planner for RrtConnect {
    fn plan<V: Validity + ?Sized>(
        &self,
        v: &V,
        start: Point,
        goal: Point,
        rng: &mut Rng,
    ) -> Result<RawPath, PlanError> {
        self.params.validate()?;
        check_endpoints(v, start, goal)?;
        let mut trees = [Tree::new(start), Tree::new(goal)];
        if (goal - start).norm() <= self.params.threshold && v.segment_free(&start, &goal) {
            return Ok(finish(trees, vec![start, goal], 0));
        }
        let (lo, hi) = v.bounds();
        let t0 = Instant::now();
        let mut index = [0, 1].map(|_| Index::new(lo, hi, self.params.step));
        let mut a = 0; // index of T_a
        for it in 1..=self.params.max_iterations {
            if let Some(limit) = self.params.time_limit {
                // The clock is read every 16 iterations (~20 µs apart on a 500² map).
                if it % 16 == 1 && it > 1 && t0.elapsed().as_secs_f64() >= limit {
                    return Err(PlanError::TimeLimit {
                        seconds: limit,
                        iterations: it - 1,
                    });
                }
            }
            let q_rand = Point::new(rng.uniform(lo.x, hi.x), rng.uniform(lo.y, hi.y));
            let [ta, tb] = &mut trees;
            let [ia, ib] = &mut index;
            let (grown, other) = if a == 0 {
                ((ta, ia), (tb, ib))
            } else {
                ((tb, ib), (ta, ia))
            };
            let (status, new) = self.extend(v, (grown.0, grown.1), &q_rand);
            if status != Growth::Trapped {
                let q_new = grown.0.nodes[new];
                if let Some(join) = self.connect(v, other, &q_new) {
                    let mut path = trees[a].branch(new);
                    path.reverse();
                    path.extend(trees[1 - a].branch(join));
                    if a == 1 {
                        path.reverse();
                    }
                    path.dedup();
                    return Ok(finish(trees, path, it));
                }
            }
            if trees.iter().any(|t| t.nodes.len() >= self.params.max_nodes) {
                return Err(PlanError::NodeBudget(self.params.max_nodes));
            }
            a = 1 - a; // SWAP
        }
        Err(PlanError::NoPath(self.params.max_iterations))
    }
}

fn finish(trees: [Tree; 2], points: Vec<Point>, iterations: usize) -> RawPath {
    RawPath {
        headings: None,
        points,
        trees,
        iterations,
    }
}
