//! Where a query's start or goal may lie, and why it may not lie elsewhere: what
//! `smoothpath map` draws so a person can pick points before planning.
//!
//! The paper's pipeline takes an end wherever its planning grid (the inflated map) is
//! free. The safety pipeline plans on its disc-inflated grid first and falls back to the
//! SE(2) search, which takes an end wherever the footprint keeps D_s + tolerance at one of
//! its headings; so an end in the planning margin can still be valid, and an end free on
//! the grid can be refused when no heading of the rectangle fits there.

use crate::collision::FootprintChecker;
use crate::geom::Point;
use crate::map::{Cell, Grid, OccupancyMap};
use std::f64::consts::TAU;

/// What a point is, for a start or goal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum EndClass {
    /// Outside the map.
    Outside,
    /// In an occupied cell.
    Obstacle,
    /// In an unknown cell (blocked unless `--unknown free`).
    Unknown,
    /// Free, but the planning grid blocks it (the inflation margin) and, in the safety
    /// pipeline, no heading of the footprint keeps the requirement there.
    Margin,
    /// Safety pipeline: the planning grid blocks it, but the footprint keeps the
    /// requirement at some heading, so the SE(2) search takes it (a turning base).
    FootprintOnly,
    /// Safety pipeline: the planning grid takes it, but no heading of the footprint
    /// keeps the requirement there.
    NoHeading,
    /// A valid start or goal.
    Valid,
}

impl EndClass {
    /// Every class, in drawing order.
    pub const ALL: [EndClass; 7] = [
        EndClass::Outside,
        EndClass::Obstacle,
        EndClass::Unknown,
        EndClass::Margin,
        EndClass::FootprintOnly,
        EndClass::NoHeading,
        EndClass::Valid,
    ];

    /// What the class means, in a legend's words.
    pub fn describe(self) -> &'static str {
        match self {
            EndClass::Outside => "outside the map",
            EndClass::Obstacle => "obstacle",
            EndClass::Unknown => "unknown",
            EndClass::Margin => "inflation margin the planner keeps",
            EndClass::FootprintOnly => "margin, but the footprint keeps D at some heading",
            EndClass::NoHeading => "free, but the footprint keeps D at no heading",
            EndClass::Valid => "valid start or goal",
        }
    }
}

/// The classes of a world's points for one pipeline.
pub struct Ends<'a> {
    map: &'a OccupancyMap,
    planning: &'a Grid,
    footprint: Option<&'a FootprintChecker>,
    headings: u16,
    /// The one heading a fixed-heading robot holds (then `headings` is unused).
    fixed: Option<f64>,
    /// The class of every map cell at its centre, computed once on first use.
    cells: std::sync::OnceLock<Vec<EndClass>>,
}

impl<'a> Ends<'a> {
    /// The paper's pipeline: an end is valid where `planning` is free.
    pub fn new(map: &'a OccupancyMap, planning: &'a Grid) -> Self {
        Ends {
            map,
            planning,
            footprint: None,
            headings: 1,
            fixed: None,
            cells: std::sync::OnceLock::new(),
        }
    }

    /// The safety pipeline: also where `checker`'s footprint keeps its requirement at one
    /// of `headings` evenly spaced headings (the SE(2) search's, 64 by default).
    pub fn with_footprint(mut self, checker: &'a FootprintChecker, headings: u16) -> Self {
        self.footprint = Some(checker);
        self.headings = headings.max(1);
        self
    }

    /// The safety pipeline for a robot that holds one heading (`--heading fixed
    /// --fixed-heading`): where the footprint keeps its requirement at `heading`, radians.
    /// ("At some heading" in the class names then means at that one.)
    pub fn with_footprint_at(mut self, checker: &'a FootprintChecker, heading: f64) -> Self {
        self.footprint = Some(checker);
        self.fixed = Some(heading);
        self
    }

    /// The class of the point `p` (metres, the map's frame).
    pub fn class_at(&self, p: Point) -> EndClass {
        match self.map.cell_at(&p) {
            None => EndClass::Outside,
            Some(Cell::Occupied) => EndClass::Obstacle,
            Some(Cell::Unknown) if self.planning.point_blocked(&p) => EndClass::Unknown,
            Some(_) => {
                let grid_free = !self.planning.point_blocked(&p);
                match (grid_free, self.footprint.map(|c| self.fits(c, p))) {
                    (true, None | Some(true)) => EndClass::Valid,
                    (true, Some(false)) => EndClass::NoHeading,
                    (false, Some(true)) => EndClass::FootprintOnly,
                    (false, _) => EndClass::Margin,
                }
            }
        }
    }

    /// The class of the map cell containing `p`, judged at the cell's centre (what the
    /// `map` figure draws and [`Ends::census`] counts); `Outside` off the map.
    pub fn cell_class_at(&self, p: Point) -> EndClass {
        match self.map.index_of(&p) {
            Some(k) => self.cells()[k],
            None => EndClass::Outside,
        }
    }

    /// How many map cells fall in each class (judged at their centres), in
    /// [`EndClass::ALL`]'s order.
    pub fn census(&self) -> Vec<(EndClass, usize)> {
        let cells = self.cells();
        EndClass::ALL
            .iter()
            .map(|&c| (c, cells.iter().filter(|&&k| k == c).count()))
            .collect()
    }

    fn cells(&self) -> &[EndClass] {
        self.cells.get_or_init(|| {
            let m = self.map;
            let centre = |i: usize, j: usize| {
                Point::new(
                    m.origin.x + (i as f64 + 0.5) * m.resolution,
                    m.origin.y + (j as f64 + 0.5) * m.resolution,
                )
            };
            (0..m.height)
                .flat_map(|j| (0..m.width).map(move |i| (i, j)))
                .map(|(i, j)| self.class_at(centre(i, j)))
                .collect()
        })
    }

    /// Whether the footprint keeps the checker's requirement at one of the headings:
    /// decided by bounds where they suffice (a centre this far from every obstacle fits at
    /// any heading; one this near fits at none, the rectangle always covering its
    /// inscribed disc), by exact clearances in between.
    fn fits(&self, c: &FootprintChecker, p: Point) -> bool {
        let footprint = &c.robot().footprint;
        let need = c.required();
        if c.field().lower_bound(&p) >= footprint.circumscribed_radius() + need {
            return true;
        }
        let reach = footprint.circumscribed_radius() + need + 1.0;
        if let Some((d, _)) = c.index().nearest_point(&p, reach) {
            if d < footprint.inscribed_radius() + need {
                return false;
            }
        }
        match self.fixed {
            Some(h) => c.pose_ok(&p, h),
            None => {
                (0..self.headings).any(|k| c.pose_ok(&p, k as f64 * TAU / self.headings as f64))
            }
        }
    }
}
