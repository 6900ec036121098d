//! The lever-arm step bound: how far any robot point moves for a joint-space step
//! (see the module docs of [`super`]).

use crate::collision::CollisionModel;
use crate::math::Joints;

/// Lever arms `rᵢ` (m) of the six joints, see the module docs.
pub fn lever_arms_m(col: &CollisionModel) -> [f64; 6] {
    let mut out = [0.0f64; 6];
    for link in col.link_lever_arms_m() {
        for (r, l) in out.iter_mut().zip(link) {
            *r = r.max(*l);
        }
    }
    out
}

/// Bound (m) on how far any point of the robot moves for the joint change `delta`.
pub fn cartesian_bound_m(lever_m: &[f64; 6], delta_rad: &Joints) -> f64 {
    (0..6).map(|i| lever_m[i] * delta_rad[i].abs()).sum()
}

/// Number of intervals `N ≥ 1` the segment `a → b` is cut into so that no robot point
/// moves more than `step_m` between two checks (there are `N + 1` checks).
pub fn segment_intervals(lever_m: &[f64; 6], a: &Joints, b: &Joints, step_m: f64) -> usize {
    let d: Joints = std::array::from_fn(|i| b[i] - a[i]);
    let total_m = cartesian_bound_m(lever_m, &d);
    ((total_m / step_m).ceil() as usize).max(1)
}

/// The point `a + (b − a)·s` of a joint-space segment.
#[inline]
pub fn lerp(a: &Joints, b: &Joints, s: f64) -> Joints {
    std::array::from_fn(|i| a[i] + (b[i] - a[i]) * s)
}

/// Check `k` of `n` on the segment `a → b`: exactly `a` for `k = 0` and exactly `b` for
/// `k = n` (no rounding), so a waypoint is the same configuration in both segments it
/// ends, and every certifier and planner samples the same configurations.
#[inline]
pub fn segment_sample(a: &Joints, b: &Joints, k: usize, n: usize) -> Joints {
    if k == 0 {
        *a
    } else if k >= n {
        *b
    } else {
        lerp(a, b, k as f64 / n as f64)
    }
}

/// Joint-space length of a polyline: the sum of the Euclidean norms of its steps (rad).
pub fn joint_length_rad(waypoints: &[Joints]) -> f64 {
    waypoints
        .windows(2)
        .map(|w| {
            (0..6)
                .map(|i| (w[1][i] - w[0][i]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .sum()
}
