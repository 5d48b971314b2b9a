//! A simple polygon cut into convex parts, so a non-convex footprint (an L, a mast
//! notch) is measured exactly by the convex machinery: ear clipping into triangles, then
//! Hertel–Mehlhorn's merge, which removes each diagonal whose removal leaves a convex
//! part. At most four times the fewest convex parts, and a handful for any real
//! footprint (an L is two). Also the simplicity test that refuses an outline crossing
//! itself, naming the vertex.
//!
//! All predicates are f64 orientation signs: footprints have tens of vertices at
//! centimetre spacing, far from where the sign of a 2×2 determinant rounds wrongly.

use crate::geom::Point;

/// Twice the signed area of the triangle a, b, c: positive for a left turn.
fn orient(a: Point, b: Point, c: Point) -> f64 {
    let (u, v) = (b - a, c - a);
    u.x * v.y - u.y * v.x
}

/// Whether `p`, collinear with a and b, lies on the closed segment a–b.
fn within(a: Point, b: Point, p: Point) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// Whether the closed segments a–b and c–d share a point.
fn meet(a: Point, b: Point, c: Point, d: Point) -> bool {
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    let opposite = |s: f64, t: f64| (s > 0.0 && t < 0.0) || (s < 0.0 && t > 0.0);
    if opposite(d1, d2) && opposite(d3, d4) {
        return true;
    }
    (d1 == 0.0 && within(c, d, a))
        || (d2 == 0.0 && within(c, d, b))
        || (d3 == 0.0 && within(a, b, c))
        || (d4 == 0.0 && within(a, b, d))
}

/// The first edge (named by its first vertex, as given) at which the closed outline `v`
/// meets itself: it touches or crosses an earlier edge that is not its neighbour, or it
/// starts at a vertex where the outline folds straight back. `None` for a simple polygon.
pub(super) fn crossing(v: &[Point]) -> Option<usize> {
    let n = v.len();
    let at = |k: usize| v[k % n];
    for j in 0..n {
        // Neighbours share a vertex; they overlap only when the turn folds back.
        let (a, b, c) = (at(j + n - 1), at(j), at(j + 1));
        if orient(a, b, c) == 0.0 && (b - a).dot(&(c - b)) < 0.0 {
            return Some(j);
        }
        for i in 0..j.saturating_sub(1) {
            if i == 0 && j == n - 1 {
                continue; // the closing edge's neighbour
            }
            if meet(at(i), at(i + 1), at(j), at(j + 1)) {
                return Some(j);
            }
        }
    }
    None
}

/// Whether the counter-clockwise polygon `v` turns left or goes straight at every vertex.
pub(super) fn is_convex(v: &[Point]) -> bool {
    let n = v.len();
    (0..n).all(|k| orient(v[k], v[(k + 1) % n], v[(k + 2) % n]) >= 0.0)
}

/// Whether `p` lies in the closed counter-clockwise triangle a, b, c.
fn in_triangle(p: Point, a: Point, b: Point, c: Point) -> bool {
    orient(a, b, p) >= 0.0 && orient(b, c, p) >= 0.0 && orient(c, a, p) >= 0.0
}

/// Triangles (as indices into `v`) of the simple counter-clockwise polygon `v` by ear
/// clipping; straight vertices are left out (they lie on an edge of the triangles).
/// `None` only if no ear is found, which a simple polygon rules out.
fn triangulate(v: &[Point]) -> Option<Vec<Vec<usize>>> {
    let n = v.len();
    let mut idx: Vec<usize> = (0..n)
        .filter(|&k| orient(v[(k + n - 1) % n], v[k], v[(k + 1) % n]) != 0.0)
        .collect();
    let mut out = Vec::with_capacity(n);
    while idx.len() > 3 {
        let m = idx.len();
        let ear = (0..m).find(|&i| {
            let (p, c, q) = (idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
            orient(v[p], v[c], v[q]) > 0.0
                && idx
                    .iter()
                    .all(|&k| k == p || k == c || k == q || !in_triangle(v[k], v[p], v[c], v[q]))
        })?;
        out.push(vec![idx[(ear + m - 1) % m], idx[ear], idx[(ear + 1) % m]]);
        idx.remove(ear);
    }
    out.push(idx);
    Some(out)
}

/// `p` and `q` joined along an edge that `p` runs a→b and `q` runs b→a, if they share
/// one: `p` from b round to a, then `q` strictly between a and b.
fn join(p: &[usize], q: &[usize]) -> Option<Vec<usize>> {
    let (np, nq) = (p.len(), q.len());
    for i in 0..np {
        let (a, b) = (p[i], p[(i + 1) % np]);
        let Some(j) = (0..nq).find(|&j| q[j] == b && q[(j + 1) % nq] == a) else {
            continue;
        };
        let mut out: Vec<usize> = (0..np).map(|k| p[(i + 1 + k) % np]).collect();
        out.extend((0..nq - 2).map(|k| q[(j + 2 + k) % nq]));
        return Some(out);
    }
    None
}

/// Convex parts (counter-clockwise vertex lists) whose union is the simple
/// counter-clockwise polygon `v`, interiors disjoint: ear clipping, then each pair of
/// parts sharing a diagonal merged while the merge stays convex (Hertel–Mehlhorn).
pub(super) fn convex_parts(v: &[Point]) -> Option<Vec<Vec<Point>>> {
    let mut parts = triangulate(v)?;
    let convex = |p: &[usize]| is_convex(&p.iter().map(|&k| v[k]).collect::<Vec<_>>());
    'merge: loop {
        for i in 0..parts.len() {
            for j in i + 1..parts.len() {
                if let Some(m) = join(&parts[i], &parts[j]).filter(|m| convex(m)) {
                    parts[i] = m;
                    parts.remove(j);
                    continue 'merge;
                }
            }
        }
        break;
    }
    Some(
        parts
            .into_iter()
            .map(|p| p.into_iter().map(|k| v[k]).collect())
            .collect(),
    )
}

/// Whether `p` is inside the closed polygon `v` (crossing number; a point on the
/// boundary may go either way, which no caller depends on).
pub(super) fn contains(v: &[Point], p: Point) -> bool {
    let n = v.len();
    let mut inside = false;
    for k in 0..n {
        let (a, b) = (v[k], v[(k + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
            inside = !inside;
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(v: &[[f64; 2]]) -> Vec<Point> {
        v.iter().map(|p| Point::new(p[0], p[1])).collect()
    }

    fn area(v: &[Point]) -> f64 {
        let n = v.len();
        0.5 * (0..n)
            .map(|k| v[k].x * v[(k + 1) % n].y - v[(k + 1) % n].x * v[k].y)
            .sum::<f64>()
    }

    #[test]
    fn an_l_is_two_parts_and_a_comb_one_per_tooth_and_spine() {
        let l = pts(&[[0., 0.], [2., 0.], [2., 1.], [1., 1.], [1., 2.], [0., 2.]]);
        let parts = convex_parts(&l).unwrap();
        assert_eq!(parts.len(), 2);
        let sum: f64 = parts.iter().map(|p| area(p)).sum();
        assert!((sum - area(&l)).abs() < 1e-12);
        assert!(parts.iter().all(|p| is_convex(p)));
        // Three teeth on a spine: 7 reflex-free parts at most, the area kept.
        let comb = pts(&[
            [0., 0.],
            [5., 0.],
            [5., 2.],
            [4., 2.],
            [4., 1.],
            [3., 1.],
            [3., 2.],
            [2., 2.],
            [2., 1.],
            [1., 1.],
            [1., 2.],
            [0., 2.],
        ]);
        let parts = convex_parts(&comb).unwrap();
        let sum: f64 = parts.iter().map(|p| area(p)).sum();
        assert!((sum - area(&comb)).abs() < 1e-12);
        assert!(
            parts.len() <= 7 && parts.iter().all(|p| is_convex(p)),
            "{parts:?}"
        );
    }

    #[test]
    fn crossings_are_found_at_the_vertex_that_makes_them() {
        let bowtie = pts(&[[0., 0.], [1., 1.], [1., 0.], [0., 1.]]);
        assert_eq!(crossing(&bowtie), Some(2));
        let touching = pts(&[[0., 0.], [2., 0.], [2., 2.], [1., 0.], [0., 2.]]);
        assert_eq!(crossing(&touching), Some(2));
        let spike = pts(&[[0., 0.], [2., 0.], [1., 0.], [1., 1.]]);
        assert_eq!(crossing(&spike), Some(1));
        let l = pts(&[[0., 0.], [2., 0.], [2., 1.], [1., 1.], [1., 2.], [0., 2.]]);
        assert_eq!(crossing(&l), None);
    }
}
