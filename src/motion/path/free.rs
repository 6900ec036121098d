//! The boolean segment test for planners: bisection order, early exit, no allocation.

use crate::collision::{CollisionModel, Scratch};
use crate::math::Joints;

use super::{segment_intervals, segment_sample};

/// What a bounded boolean segment test found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Verdict {
    /// Every check is clear of the margin.
    Free,
    /// Some check is within the margin.
    Blocked,
    /// The check budget ran out before the answer was known.
    OutOfChecks,
}

/// The bisection-order boolean test behind [`segment_free`], with a check counter:
/// `used` is incremented per configuration tested and the test gives up when it reaches
/// `limit`. With `skip_start` the configuration `a` is taken as known to be free.
pub(crate) fn segment_verdict(
    col: &CollisionModel,
    lever_m: &[f64; 6],
    a: &Joints,
    b: &Joints,
    margin_m: f64,
    step_m: f64,
    skip_start: bool,
    used: &mut usize,
    limit: usize,
    scratch: &mut Scratch,
) -> Verdict {
    let n = segment_intervals(lever_m, a, b, step_m);
    let mut test = |k: usize, used: &mut usize| -> Option<Verdict> {
        if *used >= limit {
            return Some(Verdict::OutOfChecks);
        }
        *used += 1;
        let q = segment_sample(a, b, k, n);
        col.in_collision_within(&q, margin_m, scratch)
            .then_some(Verdict::Blocked)
    };
    // The goal end first (the start is usually a tree node already known free), then
    // level by level: odd multiples of `stride`, halving `stride` down to 1. Every
    // k in 1..n has exactly one level (its largest power-of-two divisor).
    if let Some(v) = test(n, used) {
        return v;
    }
    if !skip_start && let Some(v) = test(0, used) {
        return v;
    }
    let mut stride = n.next_power_of_two();
    while stride > 1 {
        stride /= 2;
        let mut k = stride;
        while k < n {
            if let Some(v) = test(k, used) {
                return v;
            }
            k += 2 * stride;
        }
    }
    Verdict::Free
}

/// `true` when every check of the segment `a → b` (rad), cut so that no robot point
/// moves more than `step_m` between checks, has every pair's clearance above `margin_m`
/// (cell and self pairs alike, [`CollisionModel::in_collision_within`]). With
/// `margin_m ≥ max(threshold, step_m/2)` a free segment passes [`certify_segment`] with
/// that threshold. Allocation-free; exits at the first blocked check.
pub fn segment_free(
    col: &CollisionModel,
    lever_m: &[f64; 6],
    a: &Joints,
    b: &Joints,
    margin_m: f64,
    step_m: f64,
    scratch: &mut Scratch,
) -> bool {
    let mut used = 0;
    segment_verdict(
        col,
        lever_m,
        a,
        b,
        margin_m,
        step_m,
        false,
        &mut used,
        usize::MAX,
        scratch,
    ) == Verdict::Free
}
