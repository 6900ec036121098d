//! Release feasibility: at a bin's drop pose the part hanging under the tool clears the
//! bin's floor, lies inside its walls and lands inside the inner footprint with a
//! margin; and how many parts the bin takes before it is full.
//!
//! The part hangs below the TCP by `side − tcp_below_top` ([`GripperKind::tcp_below_top_m`](crate::model::GripperKind::tcp_below_top_m)):
//! a whole side under the vacuum cup, 2 cm under the RG2's fingertips. In plan it
//! reaches its half-diagonal from the drop point (any yaw). The margin asked for, on
//! the floor and on every wall, is the cell's `thresholds.clearance`.
//!
//! Capacity: parts stacked in a square grid of the part's side over the inner floor,
//! up to the wall height (`⌊x/s⌋·⌊y/s⌋·⌊h/s⌋`, at least one layer): what the bin's
//! volume holds before parts stand above its rim.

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

    /// Both.
    pub fn passes(&self) -> bool {
        self.clears_floor() && self.inside_footprint()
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
        None
    }
}

/// Parts of side `side_m` in a square grid over `inner_m`, up to `wall_height_m`.
pub fn bin_capacity(inner_m: [f64; 2], wall_height_m: f64, side_m: f64) -> u64 {
    if side_m <= 0.0 {
        return 0;
    }
    let n = |l: f64| (l / side_m + 1e-9).floor().max(0.0) as u64;
    n(inner_m[0]) * n(inner_m[1]) * n(wall_height_m).max(1)
}

/// The release check of `bin` for the cell's part and gripper; `rate_per_min` the
/// certified rate of parts into this bin, for the fill time.
pub fn release_at(cell: &Cell, bin: &Bin, rate_per_min: Option<f64>) -> ReleaseCheck {
    let s = cell.producer.cube_size_m;
    let hang_m = s - cell.tool.gripper.kind.tcp_below_top_m(s);
    let bottom = bin.drop_height_m - hang_m;
    let half_diag = s * std::f64::consts::FRAC_1_SQRT_2;
    let wall_gap_m = 0.5 * bin.inner_size_m[0].min(bin.inner_size_m[1]) - half_diag;
    let capacity = bin_capacity(bin.inner_size_m, bin.wall_height_m, s);
    let rate = rate_per_min.filter(|r| *r > 0.0 && r.is_finite());
    ReleaseCheck {
        bin: bin.id.clone(),
        bottom_above_floor_m: bottom,
        bottom_above_walls_m: bottom - bin.wall_height_m,
        wall_gap_m,
        margin_m: cell.thresholds.clearance_m,
        capacity,
        fill_time_s: rate.map(|r| capacity as f64 * 60.0 / r),
        rate_per_min: rate,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_low_drop_into_a_tray_ends_in_its_floor_and_a_higher_one_clears() {
        let mut cell = crate::spec::default_cell();
        let mut bin = cell.bins[0].clone();
        bin.wall_height_m = 0.03;
        bin.drop_height_m = 0.04;
        let r = release_at(&cell, &bin, None);
        assert!((r.bottom_above_floor_m + 0.02).abs() < 1e-12);
        assert!(!r.passes());
        let w = r.failure().unwrap();
        assert!(w.contains("ends 20 mm into the floor"), "{w}");
        assert!(w.contains("raise drop_height by 30 mm"), "{w}");
        bin.drop_height_m = 0.08;
        assert!(release_at(&cell, &bin, None).passes());
        // A deep tote: dropping inside the walls is fine when the part clears.
        bin.wall_height_m = 0.6;
        bin.drop_height_m = 0.3;
        let r = release_at(&cell, &bin, None);
        assert!(r.passes() && r.bottom_above_walls_m < 0.0, "{r:?}");
        // The RG2 holds the cube 2 cm above its bottom (only the gripper's kind counts).
        cell.tool.gripper.kind = crate::model::GripperKind::Rg2;
        bin.drop_height_m = 0.04;
        assert!((release_at(&cell, &bin, None).bottom_above_floor_m - 0.02).abs() < 1e-12);
    }

    #[test]
    fn the_default_bin_holds_100_cubes_and_fills_in_20_minutes_at_5_per_minute() {
        let cell = crate::spec::default_cell();
        let r = release_at(&cell, &cell.bins[0], Some(5.0));
        assert_eq!(r.capacity, 5 * 5 * 4);
        assert!((r.fill_time_s.unwrap() - 1200.0).abs() < 1e-9);
        assert_eq!(bin_capacity([0.3, 0.3], 0.01, 0.06), 25);
        assert_eq!(bin_capacity([0.05, 0.3], 0.3, 0.06), 0);
    }

    #[test]
    fn a_narrow_bin_is_too_small_for_the_part() {
        let cell = crate::spec::default_cell();
        let mut bin = cell.bins[0].clone();
        bin.inner_size_m = [0.09, 0.3];
        let r = release_at(&cell, &bin, None);
        // 45 mm half-width − 42.4 mm half-diagonal = 2.6 mm < 10 mm.
        assert!(!r.inside_footprint());
        assert!(
            r.failure().unwrap().contains("within 3 mm"),
            "{:?}",
            r.failure()
        );
    }
}
