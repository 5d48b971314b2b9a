//! Heading windows at an end: the headings between two lattice headings at which the
//! footprint placed at a start or goal keeps the requirement, found exactly enough to
//! be a proof when there are none (issue 26 item 4).
//!
//! The signed clearance at a fixed position is `R`-Lipschitz in the heading (`R` the
//! footprint's circumscribed radius about its rotation centre), so on a heading interval
//! [a, b] it never exceeds (c(a) + c(b) + R (b − a)) / 2. Branch and bound on that bound
//! either finds a heading that keeps the requirement or shows that none does, up to an
//! interval of [`RESOLUTION`] radians (a clearance within R · RESOLUTION / 2 ≈ 15 µm of
//! the requirement for a 0.3 m radius is the only thing it cannot tell apart).

use std::f64::consts::TAU;

/// The narrowest heading interval the search splits, radians.
pub(super) const RESOLUTION: f64 = 1e-4;

/// One heading inside each window of `clearance` ≥ `required` that lies strictly between
/// two consecutive headings of the `lattice`-heading lattice neither of which keeps it
/// (a window holding a lattice heading is the lattice's own), in order of angle. Each is
/// the middle of its window as far as bisection finds the window's edges, or the heading
/// first found when that middle does not keep the requirement.
pub(super) fn heading_windows(
    clearance: impl Fn(f64) -> f64,
    lattice: u16,
    required: f64,
    lipschitz: f64,
) -> Vec<f64> {
    let step = TAU / lattice as f64;
    let ends: Vec<f64> = (0..=lattice).map(|k| clearance(k as f64 * step)).collect();
    let mut found = Vec::new();
    for k in 0..lattice as usize {
        let (a, b) = (k as f64 * step, (k + 1) as f64 * step);
        if ends[k] >= required || ends[k + 1] >= required {
            continue;
        }
        if let Some(h) = first_keeping(
            &clearance,
            (a, ends[k]),
            (b, ends[k + 1]),
            required,
            lipschitz,
        ) {
            found.push(middle(&clearance, a, h, b, required));
        }
    }
    found
}

/// A heading in [a, b] (clearances `ca`, `cb` at its ends) whose clearance keeps
/// `required`, by branch and bound on the Lipschitz bound; `None` when the bound shows
/// there is none (to [`RESOLUTION`]). Non-finite clearances prove nothing and find
/// nothing.
fn first_keeping(
    clearance: &impl Fn(f64) -> f64,
    (a, ca): (f64, f64),
    (b, cb): (f64, f64),
    required: f64,
    lipschitz: f64,
) -> Option<f64> {
    let bound = 0.5 * (ca + cb + lipschitz * (b - a));
    // NaN bounds (a non-finite clearance) prove nothing: no window.
    if bound.is_nan() || bound < required || b - a < RESOLUTION {
        return None;
    }
    let m = 0.5 * (a + b);
    let cm = clearance(m);
    if cm >= required {
        return Some(m);
    }
    first_keeping(clearance, (a, ca), (m, cm), required, lipschitz)
        .or_else(|| first_keeping(clearance, (m, cm), (b, cb), required, lipschitz))
}

/// The middle of the window around `h` (which keeps `required`) inside [a, b], whose
/// ends do not: each edge by bisection to [`RESOLUTION`]; `h` itself if that middle does
/// not keep the requirement (a window with a dip the bisection stepped over).
fn middle(clearance: &impl Fn(f64) -> f64, a: f64, h: f64, b: f64, required: f64) -> f64 {
    let edge = |mut inside: f64, mut outside: f64| {
        while (outside - inside).abs() > RESOLUTION {
            let m = 0.5 * (inside + outside);
            if clearance(m) >= required {
                inside = m;
            } else {
                outside = m;
            }
        }
        inside
    };
    let m = 0.5 * (edge(h, a) + edge(h, b));
    if clearance(m) >= required {
        m
    } else {
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A clearance with one narrow peak: 1-Lipschitz, above 0 only within `half` of `at`.
    fn peak(at: f64, half: f64) -> impl Fn(f64) -> f64 {
        move |t: f64| half - (t - at).abs()
    }

    #[test]
    fn a_window_between_lattice_headings_is_found_at_its_middle() {
        // 64 headings (5.6° apart); a 0.6° window centred on 93°, lattice 90° and 95.6°.
        let at = 93f64.to_radians();
        let w = heading_windows(peak(at, 0.3f64.to_radians()), 64, 0.0, 1.0);
        assert_eq!(w.len(), 1);
        assert!((w[0] - at).abs() < 2.0 * RESOLUTION, "{} vs {at}", w[0]);
    }

    #[test]
    fn no_window_is_a_proof_to_the_resolution() {
        // Peaks just below the requirement are never taken for windows; the count of
        // queries stays bounded (the bound prunes all but the peak's neighbourhood).
        let at = 93f64.to_radians();
        let calls = std::cell::Cell::new(0);
        let c = |t: f64| {
            calls.set(calls.get() + 1);
            peak(at, 0.3f64.to_radians())(t) - 0.3f64.to_radians() - 1e-6
        };
        assert!(heading_windows(c, 64, 0.0, 1.0).is_empty());
        assert!(calls.get() < 65 + 200, "{} queries", calls.get());
    }

    #[test]
    fn windows_holding_a_lattice_heading_are_left_to_the_lattice() {
        let w = heading_windows(peak(90f64.to_radians(), 0.01), 64, 0.0, 1.0);
        assert!(w.is_empty());
        // NaN clearances find nothing and do not loop.
        assert!(heading_windows(|_| f64::NAN, 64, 0.0, 1.0).is_empty());
    }
}
