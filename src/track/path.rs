//! The path as the tracker sees it: a polyline with arc length and discrete curvature,
//! projection in a window of arc length (progress never jumps back to an earlier stretch
//! passing nearby), lookahead points and tangents. A path may carry *planned headings*
//! (an SE(2) plan for a holonomic base that translates sideways): then its vertices where
//! the heading or the direction changes are stops, where the robot turns in place.

use super::regulation::turn_curvature;
use crate::geom::{Point, Vector};

/// A polyline with arc length and discrete curvature, for tracking.
#[derive(Clone, Debug)]
pub struct TrackPath {
    pts: Vec<Point>,
    s: Vec<f64>,
    kappa: Vec<f64>,
    /// Planned heading of the leg leaving each point (the last point's: the arrival's).
    headings: Option<Vec<f64>>,
    /// Arc lengths of the vertices where a planned path stops: the heading changes or the
    /// direction turns (empty without planned headings).
    stops: Vec<f64>,
    /// The squared curvature speed limit of every point, for the first limits asked
    /// (see [`TrackPath::curvature_braking_min`]).
    caps: std::sync::OnceLock<SpeedCaps>,
    /// Where each arc-length bucket starts in `s`, so that the tracker's many lookups a
    /// step cost a bucket and a few compares instead of a binary search over the path.
    index: ArcIndex,
    /// The bounding box of every run of [`BLOCK`] segments, so that a projection skips
    /// a run that cannot come closer than its best point so far.
    blocks: Vec<[f64; 4]>,
}

/// Segments per bounding box of [`TrackPath::blocks`].
const BLOCK: usize = 4;

/// `[min x, min y, max x, max y]` of each run of `BLOCK` segments (`BLOCK + 1` points,
/// the last run shorter).
fn block_boxes(pts: &[Point]) -> Vec<[f64; 4]> {
    if pts.len() < 2 {
        return Vec::new();
    }
    (0..pts.len() - 1)
        .step_by(BLOCK)
        .map(|k| {
            let run = &pts[k..(k + BLOCK + 1).min(pts.len())];
            run.iter().fold(
                [
                    f64::INFINITY,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::NEG_INFINITY,
                ],
                |b, q| [b[0].min(q.x), b[1].min(q.y), b[2].max(q.x), b[3].max(q.y)],
            )
        })
        .collect()
}

/// Equal-width buckets over the arc length: `first[b]` is the number of arc lengths
/// below the bucket's lower edge `b · width`. A value in bucket b has its partition point
/// (for `x <= v` and for `x < v` alike) in `first[b] ..= first[b + 1]`, so a search of
/// that short run gives exactly the whole array's answer.
#[derive(Clone, Debug, Default)]
struct ArcIndex {
    width: f64,
    first: Vec<usize>,
}

impl ArcIndex {
    fn new(s: &[f64]) -> Self {
        let (n, len) = (s.len(), s.last().copied().unwrap_or(0.0));
        if n < 2 || !(len > 0.0 && len.is_finite()) {
            return ArcIndex::default();
        }
        let width = len / n as f64;
        let mut first = Vec::with_capacity(n + 2);
        let mut k = 0;
        for b in 0..=n + 1 {
            let edge = Self::edge(width, b);
            while k < n && s[k] < edge {
                k += 1;
            }
            first.push(k);
        }
        ArcIndex { width, first }
    }

    /// The lower edge of bucket `b`, computed one way everywhere.
    fn edge(width: f64, b: usize) -> f64 {
        b as f64 * width
    }

    /// The bucket holding `v` (edge(b) <= v < edge(b + 1)), or `None` outside the
    /// buckets (below 0, past the last, NaN) or without an index.
    fn bucket(&self, v: f64) -> Option<usize> {
        let last = self.first.len().checked_sub(2)?;
        if !(v >= 0.0 && v < Self::edge(self.width, last + 1)) {
            return None;
        }
        let mut b = ((v / self.width) as usize).min(last);
        // The quotient may round across an edge (by one bucket at most): step to the
        // bucket the edges define, or give up on the index if that is not enough.
        if b > 0 && Self::edge(self.width, b) > v {
            b -= 1;
        } else if b < last && Self::edge(self.width, b + 1) <= v {
            b += 1;
        }
        if Self::edge(self.width, b) > v || (b < last && Self::edge(self.width, b + 1) <= v) {
            return None;
        }
        Some(b)
    }

    /// `s.partition_point(pred)` for a predicate true exactly below `v` (`x <= v` or
    /// `x < v`), the same index.
    fn partition(&self, s: &[f64], v: f64, pred: impl Fn(f64) -> bool) -> usize {
        match self.bucket(v) {
            Some(b) => {
                let (lo, hi) = (self.first[b], self.first[b + 1]);
                lo + s[lo..hi].partition_point(|&x| pred(x))
            }
            None => s.partition_point(|&x| pred(x)),
        }
    }
}

/// Squared speed caps of a path's points under one set of limits.
#[derive(Clone, Debug)]
struct SpeedCaps {
    /// The limits' bits: turn rate (NaN's bits for none), acceleration, creep speed.
    key: [u64; 3],
    /// v_k² per point.
    v2: Vec<f64>,
}

/// `|q − p| < r`, decided as `(q - p).norm() < r` decides it, bit for bit: the square
/// root (`norm` is the root of `norm_squared`) is taken only where the squared distance
/// is within a relative 10⁻⁹ of r², the only place its rounding can matter.
fn within(p: &Point, r: f64) -> impl Fn(&Point) -> bool + '_ {
    let r2 = r * r;
    let (below, above) = (r2 * (1.0 - 1e-9), r2 * (1.0 + 1e-9));
    move |q: &Point| {
        let d2 = (q - p).norm_squared();
        // (A negative r, which squares to a positive, is left to the root; a NaN one
        // fails every comparison below, as the root's does.)
        if r < 0.0 {
            (q - p).norm() < r
        } else if d2 < below {
            true
        } else if d2 > above {
            false
        } else {
            (q - p).norm() < r
        }
    }
}

/// Direction change (rad) above which a vertex of a planned-heading path is a stop.
const STOP_TURN: f64 = 1e-3;

impl TrackPath {
    /// Builds the tracking path; consecutive duplicate points are dropped.
    pub fn new(points: &[Point]) -> Self {
        Self::build(points, None)
    }

    /// Builds a tracking path whose point `k` carries the planned heading of the leg
    /// leaving it (`headings.len() == points.len()`; extra or missing entries are cut or
    /// repeat the last). Of consecutive duplicate points the last heading is kept: it is
    /// the heading after a turn in place there.
    pub fn with_headings(points: &[Point], headings: &[f64]) -> Self {
        Self::build(points, Some(headings))
    }

    fn build(points: &[Point], headings: Option<&[f64]>) -> Self {
        let mut pts: Vec<Point> = Vec::with_capacity(points.len());
        let mut hs: Vec<f64> = Vec::new();
        for (k, p) in points.iter().enumerate() {
            let h = headings.map(|h| h.get(k).or(h.last()).copied().unwrap_or(0.0));
            if pts.last().is_none_or(|q| (p - q).norm() > 1e-9) {
                pts.push(*p);
                hs.extend(h);
            } else if let (Some(h), Some(last)) = (h, hs.last_mut()) {
                *last = h;
            }
        }
        let mut s = vec![0.0; pts.len()];
        for k in 1..pts.len() {
            s[k] = s[k - 1] + (pts[k] - pts[k - 1]).norm();
        }
        let mut kappa = vec![0.0; pts.len()];
        for k in 1..pts.len().saturating_sub(1) {
            kappa[k] = turn_curvature(&pts[k - 1], &pts[k], &pts[k + 1]);
        }
        let headings = headings.map(|_| hs);
        let stops = match &headings {
            None => Vec::new(),
            Some(h) => (1..pts.len().saturating_sub(1))
                .filter(|&k| {
                    let (u, v) = (pts[k] - pts[k - 1], pts[k + 1] - pts[k]);
                    let turn = (u.x * v.y - u.y * v.x).atan2(u.dot(&v)).abs();
                    turn > STOP_TURN || crate::geom::wrap_angle(h[k] - h[k - 1]).abs() > 1e-9
                })
                .map(|k| s[k])
                .collect(),
        };
        TrackPath {
            index: ArcIndex::new(&s),
            blocks: block_boxes(&pts),
            pts,
            s,
            kappa,
            headings,
            stops,
            caps: std::sync::OnceLock::new(),
        }
    }

    /// Whether the path carries planned headings.
    pub fn has_headings(&self) -> bool {
        self.headings.is_some()
    }

    /// The planned heading at arc length `s` (that of the leg holding `s`; at a vertex,
    /// the leg leaving it), or `None` without planned headings.
    pub fn heading_at(&self, s: f64) -> Option<f64> {
        let h = self.headings.as_ref()?;
        if self.pts.len() < 2 || s >= self.length() {
            return h.last().copied();
        }
        Some(h[self.segment_at(s.max(0.0))])
    }

    /// Number of stops (vertices where a planned-heading path turns in place).
    pub fn stop_count(&self) -> usize {
        self.stops.len()
    }

    /// The signed turn of the planned heading (radians, the shorter way, as
    /// [`crate::geom::wrap_angle`] breaks a half turn's tie) at the last stop at or
    /// before `s`, if any: the way a planner that proved its turns in place the shorter
    /// way (the SE(2) search) turns there.
    pub fn stop_turn(&self, s: f64) -> Option<f64> {
        let h = self.headings.as_ref()?;
        let k = self.stops.partition_point(|&x| x <= s);
        let stop = *self.stops.get(k.checked_sub(1)?)?;
        // The stop is a vertex: the leg arriving there and the one leaving it.
        let after = self.segment_at(stop);
        Some(crate::geom::wrap_angle(h[after] - h[after - 1]))
    }

    /// The first stop with arc length above `s`, if any.
    pub fn next_stop(&self, s: f64) -> Option<f64> {
        let k = self.stops.partition_point(|&x| x <= s);
        self.stops.get(k).copied()
    }

    /// Total length, metres.
    pub fn length(&self) -> f64 {
        *self.s.last().unwrap_or(&0.0)
    }

    /// Points.
    pub fn points(&self) -> &[Point] {
        &self.pts
    }

    fn segment_at(&self, s: f64) -> usize {
        let k = self.upper(s);
        k.saturating_sub(1).min(self.pts.len().saturating_sub(2))
    }

    /// The number of arc lengths `<= v` (`self.s.partition_point(|&x| x <= v)`).
    fn upper(&self, v: f64) -> usize {
        self.index.partition(&self.s, v, |x| x <= v)
    }

    /// The number of arc lengths `< v` (`self.s.partition_point(|&x| x < v)`).
    fn lower(&self, v: f64) -> usize {
        self.index.partition(&self.s, v, |x| x < v)
    }

    /// Point at arc length `s` (clamped).
    pub fn point_at(&self, s: f64) -> Point {
        if self.pts.len() == 1 {
            return self.pts[0];
        }
        let s = s.clamp(0.0, self.length());
        let k = self.segment_at(s);
        let len = self.s[k + 1] - self.s[k];
        let f = if len > 0.0 {
            (s - self.s[k]) / len
        } else {
            0.0
        };
        self.pts[k] + (self.pts[k + 1] - self.pts[k]) * f
    }

    /// Unit tangent at arc length `s`.
    pub fn tangent_at(&self, s: f64) -> Vector {
        if self.pts.len() < 2 {
            return Vector::x();
        }
        let k = self.segment_at(s.clamp(0.0, self.length()));
        (self.pts[k + 1] - self.pts[k]).normalize()
    }

    /// Direction of travel over the stretch [s, s + ds]: robust to the tiny legs that
    /// clustered control points leave behind (the segment tangent when the chord vanishes).
    /// It lies within the range of the leg headings of that stretch.
    pub fn direction_over(&self, s: f64, ds: f64) -> Vector {
        let chord = self.point_at(s + ds) - self.point_at(s);
        if chord.norm() > 0.25 * ds {
            chord.normalize()
        } else {
            self.tangent_at(s)
        }
    }

    /// Closest point to `p` with arc length in [s0, s1]: (arc length, distance). Of
    /// equally close points, the one on the earliest segment.
    pub fn project(&self, p: &Point, s0: f64, s1: f64) -> (f64, f64) {
        self.project_near(p, s0, s1, s0)
    }

    /// [`project`](Self::project) for a caller that knows where the answer is likely to
    /// be (`near`, an arc length): that segment is measured first, so the bound below
    /// skips the rest of the window at once. The answer is the same whatever `near` is.
    pub fn project_near(&self, p: &Point, s0: f64, s1: f64, near: f64) -> (f64, f64) {
        if self.pts.len() < 2 {
            return (0.0, (p - self.pts[0]).norm());
        }
        let (k0, k1) = (self.segment_at(s0), self.segment_at(s1));
        let kh = self.near_segment(s0, near, k0, k1);
        // (arc length, distance, segment): the earliest segment wins a tie, as a scan
        // from k0 keeping only strictly closer points would choose.
        // A non-finite distance (a non-finite `p`) is never kept: the answer is then s0.
        let mut best = (s0, f64::INFINITY, usize::MAX);
        let (sh, dh) = self.segment_candidate(p, kh, s0, s1);
        if dh < best.1 {
            best = (sh, dh, kh);
        }
        // Rounding room for the boxes' test, relative to the coordinates' size.
        let slack = 1e-9 * (1.0 + p.x.abs() + p.y.abs());
        let mut k = k0;
        while k <= k1 {
            // Every candidate of a run of segments lies in its box (up to rounding): a
            // run whose box is farther than `best` holds no closer point, nor a tie.
            if k % BLOCK == 0 && best.1.is_finite() {
                let b = &self.blocks[k / BLOCK];
                let dx = (b[0] - p.x).max(p.x - b[2]).max(0.0);
                let dy = (b[1] - p.y).max(p.y - b[3]).max(0.0);
                let far = best.1 + slack;
                if dx * dx + dy * dy > far * far {
                    k += BLOCK;
                    continue;
                }
            }
            // Every point of segment j ≥ k lies within arc length s[j+1] − s[k] of
            // pts[k], so it is at least |p − pts[k]| − (s[j+1] − s[k]) from p: segments
            // that bound cannot bring below `best` are skipped (same answer, fewer checks).
            if best.1.is_finite() {
                let reach = self.s[k] + (p - self.pts[k]).norm() - best.1 - 1e-9;
                if self.s[k + 1] < reach {
                    // The run's partition point is the whole array's, clamped to it.
                    k = self.lower(reach).clamp(k + 1, k1 + 2) - 1;
                    continue;
                }
            }
            if k == kh {
                // Measured first: only an earlier segment can have replaced it, and its
                // own value, met again, would not replace that.
                k += 1;
                continue;
            }
            let (s, d) = self.segment_candidate(p, k, s0, s1);
            if d < best.1 || (d == best.1 && best.1.is_finite() && k < best.2) {
                best = (s, d, k);
            }
            k += 1;
        }
        (best.0, best.1)
    }

    /// The segment [`Self::project_near`] measures first: that of `near`, within the
    /// window's segments `k0 ..= k1`.
    fn near_segment(&self, s0: f64, near: f64, k0: usize, k1: usize) -> usize {
        // `project` hints the window's start, whose segment is known already.
        let k = if near.to_bits() == s0.to_bits() {
            k0
        } else {
            self.segment_at(near)
        };
        k.clamp(k0.min(k1), k1)
    }

    /// The distance [`Self::project_near`] starts from: that of `p` to the window's part
    /// of the segment at `near`. The projection's distance is never above it (it keeps
    /// only strictly closer candidates), to the bit; for a path of one point, the same
    /// distance as the projection's.
    pub(crate) fn near_distance(&self, p: &Point, s0: f64, s1: f64, near: f64) -> f64 {
        if self.pts.len() < 2 {
            return (p - self.pts[0]).norm();
        }
        let (k0, k1) = (self.segment_at(s0), self.segment_at(s1));
        let kh = self.near_segment(s0, near, k0, k1);
        let d = self.segment_candidate(p, kh, s0, s1).1;
        // A NaN never bounds: the caller then searches.
        if d.is_nan() {
            f64::INFINITY
        } else {
            d
        }
    }

    /// The closest point to `p` of segment `k` with arc length in [s0, s1]: (arc length,
    /// distance).
    fn segment_candidate(&self, p: &Point, k: usize, s0: f64, s1: f64) -> (f64, f64) {
        let (d, f) = crate::geom::segment_distance(p, &self.pts[k], &self.pts[k + 1]);
        let on = self.s[k] + f * (self.s[k + 1] - self.s[k]);
        // max/min rather than clamp: no panic if a degenerate path makes s0 > s1.
        let s = on.max(s0).min(s1);
        let d = if s == on {
            d
        } else {
            (p - self.point_at(s)).norm()
        };
        (s, d)
    }

    /// The carrot of pure pursuit (Nav2's convention): the first point of the path after
    /// progress `s0` whose Euclidean distance from `p` reaches `lookahead`, interpolated
    /// on its segment; the path's end when none does. Returns the point and its arc length.
    pub fn carrot(&self, p: &Point, s0: f64, lookahead: f64) -> (Point, f64) {
        let n = self.pts.len();
        if n < 2 {
            return (self.pts[0], 0.0);
        }
        let s0 = s0.clamp(0.0, self.length());
        let k0 = self.segment_at(s0);
        let inside = within(p, lookahead);
        for k in k0..n - 1 {
            let (a, sa) = if k == k0 {
                (self.point_at(s0), s0)
            } else {
                (self.pts[k], self.s[k])
            };
            // Past the first segment, `a` is the last one's `b`, already found inside.
            if k == k0 && !inside(&a) {
                // Off the path by more than the lookahead: pursue the progress point.
                return (a, sa);
            }
            let b = self.pts[k + 1];
            if inside(&b) {
                continue;
            }
            // |a + t (b − a) − p| = L: the larger root in [0, 1] (a is inside or the
            // circle is first crossed on this segment).
            let d = b - a;
            let f = a - p;
            let (qa, qb, qc) = (
                d.dot(&d),
                2.0 * f.dot(&d),
                f.dot(&f) - lookahead * lookahead,
            );
            let t = if qa <= 0.0 {
                1.0
            } else {
                let disc = (qb * qb - 4.0 * qa * qc).max(0.0);
                ((-qb + disc.sqrt()) / (2.0 * qa)).clamp(0.0, 1.0)
            };
            return (a + d * t, sa + t * (self.s[k + 1] - sa));
        }
        (self.pts[n - 1], self.length())
    }

    /// The points at arc length s_k in [s0, s1] with their squared curvature speed
    /// limit, as (s_k, v_k²): v_k = `curvature_speed_limit(κ_k, turn_limit, a)`, at
    /// least `creep`. The tracker asks this every step, so the caps are computed once
    /// per path (for the first limits asked; others are computed on the spot).
    pub fn curvature_caps(
        &self,
        s0: f64,
        s1: f64,
        turn_limit: Option<f64>,
        a: f64,
        creep: f64,
    ) -> impl Iterator<Item = (f64, f64)> + '_ {
        let cap = move |kappa: f64| {
            let v = super::regulation::curvature_speed_limit(kappa, turn_limit, a).max(creep);
            v * v
        };
        let key = [
            turn_limit.unwrap_or(f64::NAN).to_bits(),
            a.to_bits(),
            creep.to_bits(),
        ];
        let cached = self.caps.get_or_init(|| SpeedCaps {
            key,
            v2: self.kappa.iter().map(|&k| cap(k)).collect(),
        });
        let cached = (cached.key == key).then_some(&cached.v2);
        let k0 = self.lower(s0);
        (k0..self.s.len())
            .take_while(move |&k| self.s[k] <= s1)
            .map(move |k| {
                (
                    self.s[k],
                    cached.map_or_else(|| cap(self.kappa[k]), |v2| v2[k]),
                )
            })
    }

    /// The least v_k² + 2a·max(s_k − s, 0) over [`Self::curvature_caps`] in [s, s1]:
    /// the square of the lowest braking limit those curvatures set (infinite when none
    /// does). The square root is left to the caller, once: it is monotone and correctly
    /// rounded, so it is the least of the roots, to the bit.
    pub fn curvature_braking_min(
        &self,
        s: f64,
        s1: f64,
        turn_limit: Option<f64>,
        a: f64,
        creep: f64,
    ) -> f64 {
        self.curvature_caps(s, s1, turn_limit, a, creep)
            .map(|(sk, v2)| v2 + 2.0 * a * (sk - s).max(0.0))
            .fold(f64::INFINITY, f64::min)
    }

    /// Vertices with arc length in [s0, s1] as (arc length, curvature).
    pub fn curvatures(&self, s0: f64, s1: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
        let k0 = self.lower(s0);
        self.s[k0..]
            .iter()
            .zip(&self.kappa[k0..])
            .take_while(move |(s, _)| **s <= s1)
            .map(|(s, k)| (*s, *k))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one-root braking minimum against the braking limit of every point, to the
    /// bit: for the cached limits and for others.
    #[test]
    fn the_curvature_braking_minimum_is_the_least_braking_limit_exactly() {
        use crate::track::{braking_speed_limit, curvature_speed_limit};
        let mut rng = crate::rng::Rng::new(3, 0);
        let mut pts = vec![Point::new(0.0, 0.0)];
        let mut heading = 0.0f64;
        for _ in 0..300 {
            heading += (rng.below(1000) as f64 / 1000.0 - 0.5) * 0.6;
            let step = 0.005 + rng.below(1000) as f64 / 1000.0 * 0.05;
            let last = *pts.last().unwrap();
            pts.push(last + Vector::new(heading.cos(), heading.sin()) * step);
        }
        let path = TrackPath::new(&pts);
        for (turn, a, creep) in [
            (Some(2.0), 1.0, 0.02),
            (None, 1.0, 0.02),
            (Some(1.5), 0.7, 0.05),
        ] {
            for q in 0..200 {
                let s = path.length() * q as f64 / 200.0;
                let s1 = s + 0.1 + (q % 7) as f64 * 0.3;
                let want = path
                    .curvatures(s, s1)
                    .map(|(sk, k)| {
                        let v = curvature_speed_limit(k, turn, a).max(creep);
                        braking_speed_limit(v, sk - s, a)
                    })
                    .fold(f64::INFINITY, f64::min);
                let got = path.curvature_braking_min(s, s1, turn, a, creep).sqrt();
                assert_eq!(
                    got.to_bits(),
                    want.to_bits(),
                    "s {s} limits {turn:?} {a} {creep}"
                );
            }
        }
    }

    #[test]
    fn projection_is_windowed() {
        // A hairpin: the window keeps progress on the first leg.
        let p = TrackPath::new(&[
            Point::new(0.0, 0.0),
            Point::new(2.0, 0.0),
            Point::new(2.0, 0.2),
            Point::new(0.0, 0.2),
        ]);
        let (s, _) = p.project(&Point::new(0.5, 0.15), 0.0, 1.0);
        assert!((s - 0.5).abs() < 1e-12);
        let (s, _) = p.project(&Point::new(0.5, 0.15), 0.0, p.length());
        assert!(s > 2.0);
    }

    /// The brute-force answer: every segment's closest point (by the textbook
    /// formula), clamped to the window, the least distance on the earliest segment.
    fn brute_project(pts: &[Point], p: &Point, s0: f64, s1: f64) -> (f64, f64) {
        let path = TrackPath::new(pts);
        let mut best = (s0, f64::INFINITY);
        let mut arc = 0.0;
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len = (b - a).norm();
            let t = ((p - a).dot(&(b - a)) / (len * len)).clamp(0.0, 1.0);
            let s = (arc + t * len).max(s0).min(s1);
            let (seg_lo, seg_hi) = (arc, arc + len);
            arc += len;
            if seg_hi < s0 || seg_lo > s1 {
                continue;
            }
            let d = (p - path.point_at(s)).norm();
            if d < best.1 {
                best = (s, d);
            }
        }
        best
    }

    #[test]
    fn projection_near_a_hint_matches_brute_force() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (mut worst, mut cases) = (0.0f64, 0);
        for _ in 0..3000 {
            // A random walk (hairpins and dense stretches included).
            let n = rng.random_range(2..40);
            let mut pts = vec![Point::new(0.0, 0.0)];
            for _ in 1..n {
                let q = *pts.last().unwrap();
                let step = rng.random_range(0.01..0.5);
                let a: f64 = rng.random_range(-3.2..3.2);
                pts.push(q + Vector::new(a.cos(), a.sin()) * step);
            }
            let path = TrackPath::new(&pts);
            let l = path.length();
            let p = Point::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
            let s0 = rng.random_range(0.0..l);
            let s1 = (s0 + rng.random_range(0.0..l)).min(l);
            let near = rng.random_range(0.0..l);
            let got = path.project_near(&p, s0, s1, near);
            let want = brute_project(&pts, &p, s0, s1);
            assert_eq!(
                got,
                path.project(&p, s0, s1),
                "hint {near} changed the answer"
            );
            worst = worst.max((got.1 - want.1).abs());
            assert!((got.1 - want.1).abs() < 1e-12, "{got:?} vs {want:?}");
            assert!((got.0 - want.0).abs() < 1e-9, "{got:?} vs {want:?}");
            cases += 1;
        }
        assert_eq!(cases, 3000);
        assert!(worst < 1e-12);
    }

    /// A random walk of `n` points with legs from 0.1 mm to 0.5 m (dense and sparse
    /// stretches side by side, so buckets hold from none to many arc lengths).
    fn uneven_walk(rng: &mut rand_chacha::ChaCha8Rng, n: usize) -> Vec<Point> {
        use rand::RngExt;
        let mut pts = vec![Point::new(0.0, 0.0)];
        for _ in 1..n {
            let q = *pts.last().unwrap();
            let step = 10f64.powf(rng.random_range(-4.0..-0.3));
            let a: f64 = rng.random_range(-3.2..3.2);
            pts.push(q + Vector::new(a.cos(), a.sin()) * step);
        }
        pts
    }

    /// The bucket index gives `partition_point`'s index for both predicates, to the
    /// index: at the arc lengths themselves, their neighbours by one ulp, the buckets'
    /// edges, random values, and outside the path (negative, past the end, NaN, ∞).
    #[test]
    fn the_arc_index_gives_the_binary_searchs_answers() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut checked = 0;
        for _ in 0..300 {
            let n = rng.random_range(2..300);
            let path = TrackPath::new(&uneven_walk(&mut rng, n));
            let l = path.length();
            let mut probes = vec![-1.0, -0.0, 0.0, l, l * 2.0, f64::NAN, f64::INFINITY];
            probes.push(f64::NEG_INFINITY);
            for &x in &path.s {
                probes.extend([x, x.next_up(), x.next_down()]);
            }
            for b in 0..path.index.first.len() {
                let e = ArcIndex::edge(path.index.width, b);
                probes.extend([e, e.next_up(), e.next_down()]);
            }
            for _ in 0..200 {
                probes.push(rng.random_range(0.0..l));
            }
            for v in probes {
                assert_eq!(path.upper(v), path.s.partition_point(|&x| x <= v), "{v}");
                assert_eq!(path.lower(v), path.s.partition_point(|&x| x < v), "{v}");
                checked += 1;
            }
        }
        assert!(checked > 100_000, "{checked}");
    }

    /// `within` decides `|q − p| < r` as the root does, at random distances and at
    /// distances a few ulps from r.
    #[test]
    fn within_decides_as_the_root_does() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        let mut near_boundary = 0;
        for _ in 0..200_000 {
            let p = Point::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0));
            let r = rng.random_range(0.0..2.0);
            let a: f64 = rng.random_range(-3.2..3.2);
            // Half the points at r give or take a few ulps of the distance.
            let d = if rng.random_bool(0.5) {
                rng.random_range(0.0..3.0)
            } else {
                near_boundary += 1;
                r * (1.0 + rng.random_range(-8.0..8.0) * f64::EPSILON)
            };
            let q = p + Vector::new(a.cos(), a.sin()) * d;
            assert_eq!(within(&p, r)(&q), (q - p).norm() < r, "{p:?} {q:?} {r}");
        }
        assert!(near_boundary > 90_000);
        let (p, q) = (Point::origin(), Point::new(1.0, 0.0));
        for r in [-1.0, 0.0, f64::NAN, f64::INFINITY] {
            assert_eq!(within(&p, r)(&q), (q - p).norm() < r, "{r}");
        }
    }

    /// The near distance bounds the projection's from above, on random uneven walks
    /// (one point to 59) and windows, the hint anywhere in the window.
    #[test]
    fn the_near_distance_bounds_the_projection() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let mut equal = 0;
        for _ in 0..20_000 {
            let n = rng.random_range(1..60);
            let path = TrackPath::new(&uneven_walk(&mut rng, n));
            let l = path.length();
            let p = Point::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
            let s0 = rng.random_range(0.0..=l);
            let s1 = (s0 + rng.random_range(0.0..=l)).min(l);
            let near = rng.random_range(s0..=s1);
            let exact = path.project_near(&p, s0, s1, near).1;
            let bound = path.near_distance(&p, s0, s1, near);
            assert!(exact <= bound, "{exact} > {bound}");
            equal += usize::from(exact == bound);
        }
        // The bound is the answer whenever the closest point is on the hint's segment.
        assert!(equal > 1000, "{equal}");
    }
}
