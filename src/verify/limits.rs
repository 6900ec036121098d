//! Joint-limit findings in values: which joint, the angle a configuration needs there,
//! and the limit it passes. The words come from `Display` at the edge, with the angle
//! wrapped first: an analytic solution's joint is shown as its 2π-equivalent nearest
//! the joint's range, a numeric IK result (which can wind a joint many turns) as that
//! equivalent plus the number of turns.

use std::f64::consts::TAU;

use crate::math::Joints;
use crate::model::JointLimits;

/// A joint outside its position limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitViolation {
    /// The joint, 1-based.
    pub joint: usize,
    /// The angle the configuration needs there (rad): the 2π-equivalent nearest the
    /// joint's range for an analytic solution, the value as given otherwise.
    pub needed_rad: f64,
    /// The joint's lower limit (rad).
    pub lower_rad: f64,
    /// The joint's upper limit (rad).
    pub upper_rad: f64,
}

/// How far `x` lies outside `[lo, hi]` (0 inside).
fn outside_rad(x: f64, lo: f64, hi: f64) -> f64 {
    (lo - x).max(x - hi).max(0.0)
}

/// The 2π-equivalent of `a_rad` nearest the range `[lo, hi]` (inside it when one is);
/// among equivalents inside, the one nearest the range's centre.
pub fn nearest_to_range_rad(a_rad: f64, lo: f64, hi: f64) -> f64 {
    let centre = 0.5 * (lo + hi);
    let e = a_rad + TAU * ((centre - a_rad) / TAU).round();
    [e - TAU, e, e + TAU]
        .into_iter()
        .min_by(|x, y| {
            outside_rad(*x, lo, hi)
                .total_cmp(&outside_rad(*y, lo, hi))
                .then((x - centre).abs().total_cmp(&(y - centre).abs()))
        })
        .unwrap_or(e)
}

impl LimitViolation {
    /// How far past its limit (rad, > 0).
    pub fn by_rad(&self) -> f64 {
        outside_rad(self.needed_rad, self.lower_rad, self.upper_rad)
    }

    /// The limit it passes (rad).
    pub fn limit_rad(&self) -> f64 {
        if self.needed_rad > self.upper_rad {
            self.upper_rad
        } else {
            self.lower_rad
        }
    }

    /// The worst joint of an analytic solution `q` with no 2π-equivalent inside its
    /// limits, its angle mapped to the equivalent nearest the range; `None` when every
    /// joint has an in-limit equivalent.
    pub fn of_solution(q: &Joints, limits: &JointLimits) -> Option<Self> {
        Self::worst(q, limits, true)
    }

    /// The worst joint of `q` outside its limits, the values as given (home, which is
    /// commanded as it is); `None` when `q` is inside.
    pub fn of_joints(q: &Joints, limits: &JointLimits) -> Option<Self> {
        Self::worst(q, limits, false)
    }

    fn worst(q: &Joints, limits: &JointLimits, wrap: bool) -> Option<Self> {
        (0..6)
            .map(|j| {
                let (lo, hi) = (limits.lower_rad[j], limits.upper_rad[j]);
                let needed = if wrap {
                    nearest_to_range_rad(q[j], lo, hi)
                } else {
                    q[j]
                };
                Self {
                    joint: j + 1,
                    needed_rad: needed,
                    lower_rad: lo,
                    upper_rad: hi,
                }
            })
            .filter(|v| v.by_rad() > 0.0)
            .max_by(|a, b| a.by_rad().total_cmp(&b.by_rad()))
    }
}

impl std::fmt::Display for LimitViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let side = if self.needed_rad > self.upper_rad {
            "upper"
        } else {
            "lower"
        };
        write!(
            f,
            "joint {} at {:.1}°, {:.1}° past its {side} limit {:.1}°",
            self.joint,
            self.needed_rad.to_degrees(),
            self.by_rad().to_degrees(),
            self.limit_rad().to_degrees()
        )
    }
}

/// A joint angle from the numeric IK in words, wrapped: `62.2°` when it is its own
/// equivalent nearest the range, else `62.2° + 589 turns` (`−211977.8°` as computed is
/// 589 full turns below the in-limit 62.2°).
pub fn wound_angle(a_rad: f64, lo: f64, hi: f64) -> String {
    let e = nearest_to_range_rad(a_rad, lo, hi);
    let turns = ((a_rad - e) / TAU).round() as i64;
    if turns == 0 {
        format!("{:.1}°", a_rad.to_degrees())
    } else {
        format!(
            "{:.1}° {} {} turn{}",
            e.to_degrees(),
            if turns > 0 { "+" } else { "−" },
            turns.unsigned_abs(),
            if turns.unsigned_abs() == 1 { "" } else { "s" }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::default_cell;

    #[test]
    fn the_needed_angle_is_the_equivalent_nearest_the_range() {
        let (lo, hi) = (-120f64.to_radians(), 120f64.to_radians());
        // 170° is 50° past +120°; its equivalent −190° would be 70° past −120°.
        let e = nearest_to_range_rad(170f64.to_radians(), lo, hi);
        assert!((e.to_degrees() - 170.0).abs() < 1e-9, "{}", e.to_degrees());
        // −200° has no in-limit equivalent: 160° is 40° past +120°, −200° 80° past −120°.
        let e = nearest_to_range_rad(-200f64.to_radians(), lo, hi);
        assert!((e.to_degrees() - 160.0).abs() < 1e-9, "{}", e.to_degrees());
        // Inside: the equivalent inside, wherever the value started.
        let e = nearest_to_range_rad(30f64.to_radians() + 7.0 * TAU, lo, hi);
        assert!((e.to_degrees() - 30.0).abs() < 1e-9);
    }

    #[test]
    fn a_solution_outside_names_the_worst_joint_its_angle_and_limit() {
        let mut limits = default_cell().robot.limits;
        limits.lower_rad[0] = -120f64.to_radians();
        limits.upper_rad[0] = 120f64.to_radians();
        limits.lower_rad[2] = -150f64.to_radians();
        limits.upper_rad[2] = 150f64.to_radians();
        let q = [
            170f64.to_radians(),
            -1.0,
            160f64.to_radians(),
            0.0,
            1.0,
            0.0,
        ];
        let v = LimitViolation::of_solution(&q, &limits).unwrap();
        assert_eq!(v.joint, 1);
        assert!((v.by_rad().to_degrees() - 50.0).abs() < 1e-9);
        assert!((v.limit_rad().to_degrees() - 120.0).abs() < 1e-9);
        assert_eq!(
            v.to_string(),
            "joint 1 at 170.0°, 50.0° past its upper limit 120.0°"
        );
        let inside = [0.0, -1.0, 1.0, 0.0, 1.0, 0.0];
        assert_eq!(LimitViolation::of_solution(&inside, &limits), None);
    }

    #[test]
    fn a_wound_joint_is_printed_as_its_equivalent_and_turns() {
        let (lo, hi) = (-TAU, TAU);
        let s = wound_angle((-211977.8f64).to_radians(), lo, hi);
        assert_eq!(s, "62.2° − 589 turns");
        assert_eq!(wound_angle(1.0, lo, hi), "57.3°");
    }
}
