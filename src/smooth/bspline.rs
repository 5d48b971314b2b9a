//! Clamped uniform cubic B-spline with MATLAB `bsplinepolytraj` semantics.
//!
//! The control points define n − 3 spans of equal parameter time over `[t0, t1]`; the
//! curve passes through the first and last control points, is tangent to the end legs,
//! is C2 everywhere and stays inside the convex hull of each span's four points.

use crate::geom::{Point, Vector};
use crate::params::{positive, ParamError};

/// Sampling of the smoothed path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothParams {
    /// Parameter interval start. Default 0 (Section 2C).
    pub t_start: f64,
    /// Parameter interval end. Default 5 (Section 2C).
    pub t_end: f64,
    /// Number of samples over the interval, both ends included. Default 501 (step 0.01).
    pub samples: usize,
}

impl Default for SmoothParams {
    fn default() -> Self {
        SmoothParams {
            t_start: 0.0,
            t_end: 5.0,
            samples: 501,
        }
    }
}

impl SmoothParams {
    /// Rejects an empty or reversed interval and sample counts outside 2..=10⁷.
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(self.t_start.is_finite() && self.t_start >= 0.0) {
            return Err(ParamError::new(
                "t_start",
                self.t_start,
                "must be finite and >= 0",
            ));
        }
        positive("t_end", self.t_end)?;
        if self.t_end <= self.t_start {
            return Err(ParamError::new(
                "t_end",
                self.t_end,
                "must be larger than t_start",
            ));
        }
        if !(2..=10_000_000).contains(&self.samples) {
            return Err(ParamError::new(
                "t_step",
                self.samples,
                "gives a sample count outside 2 to 10^7 (samples = t_end / t_step + 1)",
            ));
        }
        Ok(())
    }

    /// Sample times, evenly spaced and computed without accumulated drift.
    pub fn times(&self) -> Vec<f64> {
        let n = self.samples.max(2);
        (0..n)
            .map(|k| self.t_start + (self.t_end - self.t_start) * k as f64 / (n - 1) as f64)
            .collect()
    }
}

/// Pads fewer than 4 control points to 4 by inserting the mid-point of the longest leg,
/// which keeps the polygon (and so the curve) on the original legs.
pub fn pad_control_points(points: &[Point]) -> Vec<Point> {
    let mut out = points.to_vec();
    if out.len() == 1 {
        out.push(out[0]);
    }
    while out.len() >= 2 && out.len() < 4 {
        let k = (0..out.len() - 1)
            .max_by(|&a, &b| {
                let la = (out[a + 1] - out[a]).norm();
                let lb = (out[b + 1] - out[b]).norm();
                la.total_cmp(&lb).then(b.cmp(&a))
            })
            .unwrap_or(0);
        let mid = Point::from((out[k].coords + out[k + 1].coords) * 0.5);
        out.insert(k + 1, mid);
    }
    out
}

/// A clamped uniform cubic B-spline over `[t0, t1]`.
#[derive(Clone, Debug, PartialEq)]
pub struct BSpline {
    control: Vec<Point>,
    t0: f64,
    t1: f64,
}

impl BSpline {
    /// A spline over `[t0, t1]`. Fewer than four control points are padded first.
    ///
    /// # Panics
    /// When `control` is empty or `t1 <= t0`.
    pub fn new(control: &[Point], t0: f64, t1: f64) -> Self {
        assert!(!control.is_empty(), "a B-spline needs control points");
        assert!(t1 > t0, "empty parameter interval");
        BSpline {
            control: pad_control_points(control),
            t0,
            t1,
        }
    }

    /// [`BSpline::new`] for user data: a typed error instead of a panic for no control
    /// points, a non-finite one, or an interval that is empty, reversed or not finite.
    pub fn try_new(control: &[Point], t0: f64, t1: f64) -> Result<Self, ParamError> {
        if control.is_empty() {
            return Err(ParamError::new("control", 0, "needs at least one point"));
        }
        if let Some(p) = control
            .iter()
            .find(|p| !(p.x.is_finite() && p.y.is_finite()))
        {
            return Err(ParamError::new(
                "control",
                format!("({}, {})", p.x, p.y),
                "must be finite",
            ));
        }
        if !(t0.is_finite() && t1.is_finite()) {
            return Err(ParamError::new("t_end", t1, "the interval must be finite"));
        }
        if t1 <= t0 {
            return Err(ParamError::new("t_end", t1, "must be larger than t_start"));
        }
        Ok(Self::new(control, t0, t1))
    }

    /// The control points (after padding).
    pub fn control(&self) -> &[Point] {
        &self.control
    }

    /// Number of spans (n − 3).
    pub fn spans(&self) -> usize {
        self.control.len() - 3
    }

    /// Knot-space parameter u in [0, n − 3] and its span index.
    fn locate(&self, t: f64) -> (f64, usize) {
        let s = self.spans() as f64;
        let u = ((t - self.t0) / (self.t1 - self.t0)).clamp(0.0, 1.0) * s;
        (
            u,
            (crate::geom::floor_i64(u).max(0) as usize).min(self.spans() - 1),
        )
    }

    /// The span (0-based) that parameter `t` falls in; its control points are
    /// `control[span..span + 4]`.
    pub fn span_of(&self, t: f64) -> usize {
        self.locate(t).1
    }

    /// Knot value at index `k` of the clamped uniform knot vector (n + 4 knots).
    #[inline]
    fn knot(&self, k: isize) -> f64 {
        (k - 3).clamp(0, self.spans() as isize) as f64
    }

    /// De Boor evaluation of the derivative spline of order `d` (0, 1 or 2) in u-space.
    fn eval_u(&self, u: f64, span: usize, d: usize) -> Vector {
        let p = 3 - d;
        // Control points of the d-th derivative spline, for the span's p + 1 points.
        let mut pts: [Vector; 4] = [Vector::zeros(); 4];
        let base = span; // first control point index of this span in the original spline
        for (j, slot) in pts.iter_mut().enumerate().take(p + 1) {
            *slot = self.derivative_control(base + j, d);
        }
        // Knot offset: derivative splines drop d knots at each end.
        let off = d as isize;
        let k = span as isize + 3; // knot span index in the original vector
        for r in 1..=p {
            for j in (r..=p).rev() {
                let i = j as isize + k - p as isize - off; // index into derivative knots
                let lo = self.knot(i + off);
                let hi = self.knot(i + 1 + p as isize - r as isize + off);
                let alpha = if hi > lo { (u - lo) / (hi - lo) } else { 0.0 };
                pts[j] = pts[j - 1] * (1.0 - alpha) + pts[j] * alpha;
            }
        }
        pts[p]
    }

    /// Control point `i` of the d-th derivative spline (u-space).
    fn derivative_control(&self, i: usize, d: usize) -> Vector {
        let c = |k: usize| self.control[k].coords;
        match d {
            0 => c(i),
            1 => self.first_diff(i),
            _ => {
                let (a, b) = (self.first_diff(i), self.first_diff(i + 1));
                let span = self.knot(i as isize + 4) - self.knot(i as isize + 2);
                if span > 0.0 {
                    (b - a) * (2.0 / span)
                } else {
                    Vector::zeros()
                }
            }
        }
    }

    fn first_diff(&self, i: usize) -> Vector {
        let span = self.knot(i as isize + 4) - self.knot(i as isize + 1);
        if span > 0.0 {
            (self.control[i + 1].coords - self.control[i].coords) * (3.0 / span)
        } else {
            Vector::zeros()
        }
    }

    /// Position at parameter `t` (clamped to the interval).
    pub fn position(&self, t: f64) -> Point {
        let (u, s) = self.locate(t);
        Point::from(self.eval_u(u, s, 0))
    }

    /// First derivative with respect to t.
    pub fn velocity(&self, t: f64) -> Vector {
        let (u, s) = self.locate(t);
        self.eval_u(u, s, 1) * self.du_dt()
    }

    /// Second derivative with respect to t.
    pub fn acceleration(&self, t: f64) -> Vector {
        let (u, s) = self.locate(t);
        self.eval_u(u, s, 2) * self.du_dt().powi(2)
    }

    /// Signed curvature (1/m; positive turning left), 0 where the speed vanishes.
    pub fn curvature(&self, t: f64) -> f64 {
        let v = self.velocity(t);
        let a = self.acceleration(t);
        let speed = v.norm();
        if speed < 1e-12 {
            return 0.0;
        }
        (v.x * a.y - v.y * a.x) / speed.powi(3)
    }

    fn du_dt(&self) -> f64 {
        self.spans() as f64 / (self.t1 - self.t0)
    }

    /// Positions at the given times. Equal to [`position`](Self::position) at each time,
    /// bit for bit, but the span's knot terms are computed once per span.
    pub fn sample(&self, times: &[f64]) -> Vec<Point> {
        let mut out = Vec::with_capacity(times.len());
        let mut cached: Option<(usize, SpanCache)> = None;
        for &t in times {
            let (u, span) = self.locate(t);
            if cached.as_ref().is_none_or(|(s, _)| *s != span) {
                cached = Some((span, self.span_cache(span)));
            }
            let c = &cached.as_ref().map(|(_, c)| c).expect("cached above");
            out.push(Point::from(c.eval(u)));
        }
        out
    }

    fn span_cache(&self, span: usize) -> SpanCache {
        let k = span as isize + 3;
        let mut terms = [(0.0, 0.0); 6];
        let mut n = 0;
        for r in 1..=3isize {
            for j in (r..=3).rev() {
                let lo = self.knot(j + k - 3);
                let hi = self.knot(j + 1 + 3 - r + k - 3);
                terms[n] = (lo, hi - lo);
                n += 1;
            }
        }
        SpanCache {
            pts: [0, 1, 2, 3].map(|j| self.control[span + j].coords),
            terms,
        }
    }
}

/// One span's control points and (lower knot, knot span) terms of de Boor's recursion.
struct SpanCache {
    pts: [Vector; 4],
    terms: [(f64, f64); 6],
}

impl SpanCache {
    /// Same arithmetic as the general de Boor evaluation, so results match bit for bit.
    fn eval(&self, u: f64) -> Vector {
        let mut d = self.pts;
        let mut n = 0;
        for r in 1..=3 {
            for j in (r..=3).rev() {
                let (lo, span) = self.terms[n];
                let alpha = if span > 0.0 { (u - lo) / span } else { 0.0 };
                d[j] = d[j - 1] * (1.0 - alpha) + d[j] * alpha;
                n += 1;
            }
        }
        d[3]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn zigzag() -> Vec<Point> {
        vec![
            Point::new(0.0, 0.0),
            Point::new(1.0, 2.0),
            Point::new(2.0, -1.0),
            Point::new(4.0, 1.0),
            Point::new(5.0, 3.0),
            Point::new(7.0, 0.0),
        ]
    }

    #[test]
    fn interpolates_end_points_and_is_tangent() {
        let s = BSpline::new(&zigzag(), 0.0, 5.0);
        assert!((s.position(0.0) - Point::new(0.0, 0.0)).norm() < 1e-12);
        assert!((s.position(5.0) - Point::new(7.0, 0.0)).norm() < 1e-12);
        let v0 = s.velocity(0.0);
        assert!(
            (v0.x * 2.0 - v0.y * 1.0).abs() < 1e-9,
            "tangent to first leg: {v0:?}"
        );
    }

    #[test]
    fn c2_at_knots() {
        let s = BSpline::new(&zigzag(), 0.0, 5.0);
        let h = 1e-9;
        for k in 1..s.spans() {
            let t = 5.0 * k as f64 / s.spans() as f64;
            for (a, b) in [
                (s.position(t - h).coords, s.position(t + h).coords),
                (s.velocity(t - h), s.velocity(t + h)),
                (s.acceleration(t - h), s.acceleration(t + h)),
            ] {
                assert!(
                    (a - b).norm() < 1e-5,
                    "discontinuity at knot {k}: {a:?} vs {b:?}"
                );
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let s = BSpline::new(&zigzag(), 0.0, 5.0);
        let h = 1e-6;
        for &t in &[0.3, 1.7, 2.2, 4.4] {
            let fd = (s.position(t + h) - s.position(t - h)) / (2.0 * h);
            assert!((fd - s.velocity(t)).norm() < 1e-5);
            let fd2 = (s.velocity(t + h) - s.velocity(t - h)) / (2.0 * h);
            assert!((fd2 - s.acceleration(t)).norm() < 1e-4);
        }
    }

    #[test]
    fn uniform_cubic_matches_closed_form() {
        // Interior span of a uniform cubic: (P0 + 4 P1 + P2) / 6 at its start knot.
        let pts: Vec<Point> = (0..8)
            .map(|i| Point::new(i as f64, (i * i) as f64))
            .collect();
        let s = BSpline::new(&pts, 0.0, 5.0);
        let t = 5.0 * 3.0 / 5.0; // knot u = 3 starts the span of controls 3..=6
        let expect = (pts[3].coords + pts[4].coords * 4.0 + pts[5].coords) / 6.0;
        assert!((s.position(t).coords - expect).norm() < 1e-12);
    }

    #[test]
    fn fast_sampling_equals_position_bits() {
        let s = BSpline::new(&zigzag(), 0.0, 5.0);
        let times = SmoothParams::default().times();
        for (p, &t) in s.sample(&times).iter().zip(&times) {
            assert_eq!(p.x.to_bits(), s.position(t).x.to_bits());
            assert_eq!(p.y.to_bits(), s.position(t).y.to_bits());
        }
    }

    #[test]
    fn padding_two_points_is_a_line() {
        let s = BSpline::new(&[Point::new(0.0, 0.0), Point::new(3.0, 0.0)], 0.0, 5.0);
        assert_eq!(s.control().len(), 4);
        for k in 0..=10 {
            assert!(s.position(k as f64 * 0.5).y.abs() < 1e-12);
        }
        assert!((s.curvature(2.5)).abs() < 1e-12);
    }
}
