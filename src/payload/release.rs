//! Release feasibility: at a bin's drop pose the part hanging under the tool clears the
//! bin's floor, lies inside its walls and lands inside the inner footprint with a
//! margin; and how many parts the bin takes before it is full.
//!
//! The part hangs below the TCP by `side − tcp_below_top` ([`GripperKind::tcp_below_top_m`](crate::model::GripperKind::tcp_below_top_m)):
//! a whole side under the vacuum cup, 2 cm under the RG2's fingertips. In plan it
//! reaches its half-diagonal from the drop point (any yaw). The margin asked for, on
//! the floor and on every wall, is the cell's `thresholds.clearance`.
//!
//! Capacity: the parts the controller's releases stack ([`Pile`]: its release cells in
//! turn, each part landing on the parts its footprint overlaps) before the next one
//! would stand above the rim (one layer when the walls are lower than a part) or come
//! down onto the pile at the drop pose. A bin must hold what the certification run can
//! bring it: the certified rate times the bin's largest share of the producer's colours
//! (`m/(m+1)` with at most `m` of a colour in a row), over the run.

use crate::model::{Bin, Cell};

/// The release at one bin.
#[derive(Clone, Debug, PartialEq)]
pub struct ReleaseCheck {
    /// The bin's id.
    pub bin: String,
    /// Height of the hanging part's bottom above the inner floor (m).
    pub bottom_above_floor_m: f64,
    /// Height of the part's bottom above the wall tops (m; negative: inside the walls).
    pub bottom_above_walls_m: f64,
    /// Room between the part (its half-diagonal) and the nearest inner wall, in plan (m).
    pub wall_gap_m: f64,
    /// The margin asked for (m).
    pub margin_m: f64,
    /// Parts the bin holds.
    pub capacity: u64,
    /// Why the part after the last one it holds would not fit.
    pub full: Option<BinFull>,
    /// The most parts the certification run can bring it, and the run (s).
    pub run_parts: Option<(u64, f64)>,
    /// Time to fill it at `rate_per_min` (s), when a rate is given.
    pub fill_time_s: Option<f64>,
    /// The rate of parts into this bin used for `fill_time_s` (per min).
    pub rate_per_min: Option<f64>,
}

impl ReleaseCheck {
    /// The floor is cleared with the margin.
    pub fn clears_floor(&self) -> bool {
        self.bottom_above_floor_m >= self.margin_m
    }

    /// The part lands inside the inner footprint with the margin.
    pub fn inside_footprint(&self) -> bool {
        self.wall_gap_m >= self.margin_m
    }

    /// It holds what the certification run can bring it.
    pub fn holds_the_run(&self) -> bool {
        self.run_parts.is_none_or(|(n, _)| self.capacity >= n)
    }

    /// All three.
    pub fn passes(&self) -> bool {
        self.clears_floor() && self.inside_footprint() && self.holds_the_run()
    }

    /// The fix the check itself knows, when it fails: raise the drop point by what the
    /// floor lacks (a floor-plane move of the bin changes nothing here), or a larger
    /// inner footprint.
    pub fn fix(&self) -> Option<String> {
        let mm = |m: f64| 1e3 * m;
        if !self.clears_floor() {
            return Some(format!(
                "raise drop_height by {:.0} mm",
                mm(self.margin_m - self.bottom_above_floor_m).ceil()
            ));
        }
        if !self.inside_footprint() {
            return Some(format!(
                "an inner footprint at least {:.0} mm wider (both sides), or a smaller part",
                mm(2.0 * (self.margin_m - self.wall_gap_m)).ceil()
            ));
        }
        if !self.holds_the_run() {
            return Some(
                "a larger inner footprint or higher walls, or a bin emptied during the run"
                    .to_string(),
            );
        }
        None
    }

    /// What fails, in words with the numbers (mm).
    pub fn failure(&self) -> Option<String> {
        let mm = |m: f64| 1e3 * m;
        if !self.clears_floor() {
            let how = if self.bottom_above_floor_m < 0.0 {
                format!(
                    "ends {:.0} mm into the floor",
                    mm(-self.bottom_above_floor_m)
                )
            } else {
                format!("is {:.0} mm above the floor", mm(self.bottom_above_floor_m))
            };
            return Some(format!(
                "at the drop pose the hanging part {how} ({:.0} mm clearance required): raise drop_height by {:.0} mm",
                mm(self.margin_m),
                mm(self.margin_m - self.bottom_above_floor_m).ceil()
            ));
        }
        if !self.inside_footprint() {
            return Some(format!(
                "the part (half-diagonal in plan) reaches within {:.0} mm of the inner walls ({:.0} mm margin required): the inner footprint is too small for it",
                mm(self.wall_gap_m),
                mm(self.margin_m)
            ));
        }
        if let Some((n, run_s)) = self.run_parts.filter(|_| !self.holds_the_run()) {
            let why = self
                .full
                .map_or(String::new(), |f| format!(": after them {}", f.words()));
            return Some(format!(
                "it holds {} parts{why}; the {run_s:.0} s certification run can bring it {n}",
                self.capacity
            ));
        }
        None
    }
}

/// An upper bound on the parts of side `side_m` a bin of `inner_m` holds: parts do not
/// interpenetrate and stand no higher than the rim (at least one part's height).
pub fn bin_capacity(inner_m: [f64; 2], wall_height_m: f64, side_m: f64) -> u64 {
    if side_m <= 0.0 {
        return 0;
    }
    let n = |l: f64| (l / side_m + 1e-9).floor().max(0.0) as u64;
    n(inner_m[0]) * n(inner_m[1]) * n(wall_height_m).max(1)
}

/// Height of the hanging part's bottom above the bin's inner floor at its drop pose (m).
pub fn release_bottom_m(cell: &Cell, bin: &Bin) -> f64 {
    let s = cell.producer.cube_size_m;
    bin.drop_height_m - (s - cell.tool.gripper.kind.tcp_below_top_m(s))
}

/// The largest share of the parts one colour can take: all with one colour, else at
/// most `m` in a row, so `m/(m+1)`.
pub fn largest_colour_share(cell: &Cell) -> f64 {
    let p = &cell.producer;
    if p.colors.len() <= 1 {
        1.0
    } else {
        let m = f64::from(p.max_same_in_row.max(1));
        m / (m + 1.0)
    }
}

/// Why a bin takes no further part: the next release, in the controller's order, would
/// put a part above the rim or bring the hanging part down onto the parts below.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BinFull {
    /// The part would land on the pile with its top this far above the rim (m).
    AboveRim {
        /// Height of the landed part's top above the wall tops (m).
        over_m: f64,
    },
    /// At the drop pose the hanging part's bottom would be this close above the pile
    /// under it (m; negative: inside it), less than the margin.
    OntoPile {
        /// The pile's top under the release, above the inner floor (m).
        pile_top_m: f64,
        /// The hanging part's bottom above the inner floor at the drop pose (m).
        bottom_m: f64,
    },
}

impl BinFull {
    /// In words, with the numbers (mm).
    pub fn words(&self) -> String {
        match *self {
            Self::AboveRim { over_m } => format!(
                "the next part would stand {:.0} mm above the rim on the pile",
                1e3 * over_m
            ),
            Self::OntoPile {
                pile_top_m,
                bottom_m,
            } => format!(
                "the next part would be lowered onto the parts already there (the pile {:.0} mm high under it, the hanging part's bottom {:.0} mm above the floor)",
                1e3 * pile_top_m,
                1e3 * bottom_m
            ),
        }
    }
}

/// The pile of parts in a bin as the controller's releases build it: each part, of side
/// `side_m`, lands square to the bin at its release offset (bin frame, m) on the highest
/// part whose square footprint overlaps its own (on the floor when none does). The
/// release pattern's stagger relies on the same picture: each cube lands across the
/// cubes below.
#[derive(Clone, Debug)]
pub struct Pile {
    side_m: f64,
    wall_height_m: f64,
    /// The hanging part's bottom above the inner floor at the drop pose (m).
    bottom_m: f64,
    margin_m: f64,
    /// Each landed part: its offset (x, y) and its top above the inner floor (m).
    parts: Vec<([f64; 2], f64)>,
}

impl Pile {
    /// An empty bin for releases `bottom_m` above its floor (the hanging part's bottom
    /// at the drop pose), asking `margin_m` between the hanging part and the pile.
    pub fn new(side_m: f64, wall_height_m: f64, bottom_m: f64, margin_m: f64) -> Self {
        Self {
            side_m,
            wall_height_m,
            bottom_m,
            margin_m,
            parts: Vec::new(),
        }
    }

    /// Parts landed so far.
    pub fn len(&self) -> usize {
        self.parts.len()
    }

    /// No part has landed.
    pub fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }

    /// The pile's top under a part released at `offset` (bin frame, m; 0 = the floor).
    pub fn top_under(&self, offset: [f64; 2]) -> f64 {
        let s = self.side_m;
        self.parts
            .iter()
            .filter(|(p, _)| (p[0] - offset[0]).abs() < s && (p[1] - offset[1]).abs() < s)
            .map(|(_, top)| *top)
            .fold(0.0, f64::max)
    }

    /// Why a release at `offset` cannot be made, or `None` when it can.
    pub fn blocks(&self, offset: [f64; 2]) -> Option<BinFull> {
        let under = self.top_under(offset);
        if under > 0.0 && self.bottom_m - under < self.margin_m {
            return Some(BinFull::OntoPile {
                pile_top_m: under,
                bottom_m: self.bottom_m,
            });
        }
        let over_m = under + self.side_m - self.wall_height_m.max(self.side_m);
        (over_m > 1e-9).then_some(BinFull::AboveRim { over_m })
    }

    /// Lands a part released at `offset`.
    pub fn land(&mut self, offset: [f64; 2]) {
        let top = self.top_under(offset) + self.side_m;
        self.parts.push((offset, top));
    }
}

/// The release cell after `cursor` (an index into `cells`, counted round) that the pile
/// takes, with `cells[cursor]` first: the controller's choice of where the next part
/// goes. `Err` with why the cell at `cursor` does not fit when none does: the bin is
/// full.
pub fn next_cell(pile: &Pile, cells: &[[f64; 2]], cursor: usize) -> Result<usize, BinFull> {
    let n = cells.len().max(1);
    let mut first = None;
    for j in 0..cells.len() {
        let i = (cursor + j) % n;
        match pile.blocks(cells[i]) {
            None => return Ok(i),
            Some(why) => {
                first.get_or_insert(why);
            }
        }
    }
    Err(first.unwrap_or(BinFull::AboveRim { over_m: 0.0 }))
}

/// How many parts the bin takes when the controller releases at `cells` in turn
/// (bin-frame offsets, m; one round of its pattern, repeated), each part at the next
/// cell the pile takes ([`next_cell`]), and why the next one would not fit; at most
/// `limit` are counted.
pub fn pile_capacity(
    cells: &[[f64; 2]],
    side_m: f64,
    wall_height_m: f64,
    bottom_m: f64,
    margin_m: f64,
    limit: u64,
) -> (u64, Option<BinFull>) {
    let mut pile = Pile::new(side_m, wall_height_m, bottom_m, margin_m);
    if cells.is_empty() {
        return (0, None);
    }
    let mut cursor = 0;
    for k in 0..limit {
        match next_cell(&pile, cells, cursor) {
            Ok(i) => {
                pile.land(cells[i]);
                cursor = i + 1;
            }
            Err(full) => return (k, Some(full)),
        }
    }
    (limit, None)
}

/// The release check of `bin` for the cell's part and gripper. `cells`: the release
/// offsets the controller uses in turn (bin frame, m); `rate_per_min`: the certified
/// rate of parts into this bin, for the fill time; `run`: the certified throughput
/// (per min) and the certification run (s), for the parts the run can bring it.
pub fn release_at(
    cell: &Cell,
    bin: &Bin,
    cells: &[[f64; 2]],
    rate_per_min: Option<f64>,
    run: Option<(f64, f64)>,
) -> ReleaseCheck {
    let s = cell.producer.cube_size_m;
    let bottom = release_bottom_m(cell, bin);
    let half_diag = s * std::f64::consts::FRAC_1_SQRT_2;
    let wall_gap_m = 0.5 * bin.inner_size_m[0].min(bin.inner_size_m[1]) - half_diag;
    let margin_m = cell.thresholds.clearance_m;
    let bound = bin_capacity(bin.inner_size_m, bin.wall_height_m, s);
    let (capacity, full) = pile_capacity(cells, s, bin.wall_height_m, bottom, margin_m, bound + 1);
    let rate = rate_per_min.filter(|r| *r > 0.0 && r.is_finite());
    let produced = cell.producer.colors.contains(&bin.color);
    let run_parts = run
        .filter(|(r, t)| produced && r.is_finite() && *r > 0.0 && t.is_finite() && *t > 0.0)
        .map(|(r, t)| {
            let n = largest_colour_share(cell) * r * t / 60.0;
            ((n - 1e-9).ceil().max(0.0) as u64, t)
        });
    ReleaseCheck {
        bin: bin.id.clone(),
        bottom_above_floor_m: bottom,
        bottom_above_walls_m: bottom - bin.wall_height_m,
        wall_gap_m,
        margin_m,
        capacity,
        full,
        run_parts,
        fill_time_s: rate.map(|r| capacity as f64 * 60.0 / r),
        rate_per_min: rate,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One round of the controller's release pattern over `bin` (bin frame, m).
    fn pattern(cell: &Cell, bin: &Bin) -> Vec<[f64; 2]> {
        let s = cell.producer.cube_size_m;
        (0..crate::payload::drop_pattern_len(bin.inner_size_m, s))
            .map(|k| {
                let o = crate::payload::drop_offset_m(bin.inner_size_m, s, k);
                [o.x, o.y]
            })
            .collect()
    }

    fn at(cell: &Cell, bin: &Bin) -> ReleaseCheck {
        release_at(cell, bin, &pattern(cell, bin), None, None)
    }

    #[test]
    fn a_low_drop_into_a_tray_ends_in_its_floor_and_a_higher_one_clears() {
        let mut cell = crate::spec::default_cell();
        let mut bin = cell.bins[0].clone();
        bin.wall_height_m = 0.03;
        bin.drop_height_m = 0.04;
        let r = at(&cell, &bin);
        assert!((r.bottom_above_floor_m + 0.02).abs() < 1e-12);
        assert!(!r.passes());
        let w = r.failure().unwrap();
        assert!(w.contains("ends 20 mm into the floor"), "{w}");
        assert!(w.contains("raise drop_height by 30 mm"), "{w}");
        bin.drop_height_m = 0.08;
        assert!(at(&cell, &bin).passes());
        // A deep tote: dropping inside the walls is fine when the part clears.
        bin.wall_height_m = 0.6;
        bin.drop_height_m = 0.3;
        let r = at(&cell, &bin);
        assert!(r.passes() && r.bottom_above_walls_m < 0.0, "{r:?}");
        // The RG2 holds the cube 2 cm above its bottom (only the gripper's kind counts).
        cell.tool.gripper.kind = crate::model::GripperKind::Rg2;
        bin.drop_height_m = 0.04;
        assert!((at(&cell, &bin).bottom_above_floor_m - 0.02).abs() < 1e-12);
    }

    #[test]
    fn the_default_bin_holds_two_rounds_of_its_pattern_and_fills_in_10_minutes_at_5_per_minute() {
        // 60 mm cubes in 0.3 m, walls 0.25 m: a 4×4 grid and a 3×3 stagger on it per
        // round, 0.12 m a round; the third round's grid would stand 50 mm above the rim.
        let cell = crate::spec::default_cell();
        let bin = &cell.bins[0];
        let r = release_at(&cell, bin, &pattern(&cell, bin), Some(5.0), None);
        assert_eq!(r.capacity, 2 * (16 + 9));
        match r.full {
            Some(BinFull::AboveRim { over_m }) => assert!((over_m - 0.05).abs() < 1e-9),
            f => panic!("{f:?}"),
        }
        assert!((r.fill_time_s.unwrap() - 600.0).abs() < 1e-9);
        assert_eq!(bin_capacity([0.3, 0.3], 0.01, 0.06), 25);
        assert_eq!(bin_capacity([0.05, 0.3], 0.3, 0.06), 0);
    }

    #[test]
    fn a_bin_must_hold_what_the_certification_run_can_bring_it() {
        let cell = crate::spec::default_cell();
        let bin = &cell.bins[0];
        let cells = pattern(&cell, bin);
        // Three colours, at most two in a row: a bin takes up to 2/3 of 14 per min.
        let r = release_at(&cell, bin, &cells, None, Some((14.0, 120.0)));
        assert_eq!(r.run_parts, Some((19, 120.0)));
        assert!(r.passes(), "{r:?}");
        let r = release_at(&cell, bin, &cells, None, Some((14.0, 600.0)));
        assert_eq!(r.run_parts, Some((94, 600.0)));
        assert!(!r.passes());
        let w = r.failure().unwrap();
        assert!(
            w.contains("it holds 50 parts: after them the next part would stand 50 mm above the rim on the pile; the 600 s certification run can bring it 94"),
            "{w}"
        );
        // 100 mm blocks in the same bin: four in the corners, one across them, and the
        // next corner block lands on that one, 50 mm over the 0.25 m walls.
        let mut heavy = cell.clone();
        heavy.producer.cube_size_m = 0.1;
        let cells = pattern(&heavy, bin);
        let r = release_at(&heavy, bin, &cells, None, Some((14.0, 120.0)));
        assert_eq!(r.capacity, 5);
        assert!(!r.passes());
    }

    #[test]
    fn a_low_release_into_a_tray_stops_at_the_first_part_it_would_come_down_on() {
        // Walls 30 mm, cubes 60 mm, the hanging cube's bottom 20 mm above the floor:
        // the 4×4 grid lands on the floor; the first stagger cell would lower its cube
        // onto four of them.
        let cell = crate::spec::default_cell();
        let mut bin = cell.bins[0].clone();
        bin.wall_height_m = 0.03;
        bin.drop_height_m = 0.08;
        let r = at(&cell, &bin);
        assert_eq!(r.capacity, 16);
        match r.full {
            Some(BinFull::OntoPile {
                pile_top_m,
                bottom_m,
            }) => {
                assert!((pile_top_m - 0.06).abs() < 1e-9 && (bottom_m - 0.02).abs() < 1e-9)
            }
            f => panic!("{f:?}"),
        }
        // Only the cells a controller can reach: two grid cells, then a stagger cell
        // across one of them.
        let cells = pattern(&cell, &bin);
        let some = [cells[0], cells[5], cells[16]];
        let (n, full) = pile_capacity(&some, 0.06, 0.03, 0.02, 0.01, 100);
        assert_eq!(n, 2, "{full:?}");
        // A cell the pile blocks is passed over for the next one that fits.
        let skipping = [cells[0], cells[16], cells[5]];
        assert_eq!(pile_capacity(&skipping, 0.06, 0.03, 0.02, 0.01, 100).0, 2);
        let pile = Pile::new(0.06, 0.03, 0.02, 0.01);
        assert_eq!(next_cell(&pile, &skipping, 1), Ok(1));
    }

    #[test]
    fn a_narrow_bin_is_too_small_for_the_part() {
        let cell = crate::spec::default_cell();
        let mut bin = cell.bins[0].clone();
        bin.inner_size_m = [0.09, 0.3];
        let r = at(&cell, &bin);
        // 45 mm half-width − 42.4 mm half-diagonal = 2.6 mm < 10 mm.
        assert!(!r.inside_footprint());
        assert!(
            r.failure().unwrap().contains("within 3 mm"),
            "{:?}",
            r.failure()
        );
    }
}
