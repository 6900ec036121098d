//! Continuous collision certification of joint-space paths: straight segments,
//! polylines (with an allowance for a blended path that leaves the polyline) and timed
//! trajectories, all on the lever-arm step bound.
//!
//! ## The step bound
//! A joint-space segment `q(s) = a + (b − a)·s`, `s ∈ [0, 1]`, is checked at
//! `s_k = k/N`, `k = 0…N`. Between two checks joint `i` turns by `|Δᵢ|/N`. A point at
//! distance `ρ` from joint `i`'s axis moves by at most `ρ·|δqᵢ|` under that rotation
//! (arc ≥ chord), and the displacements of the joints add, so no point of any link
//! moves by more than `Σᵢ rᵢ·|Δᵢ|/N`, where the **lever arm** `rᵢ` bounds the distance
//! from joint `i`'s axis to any point of a link it moves:
//! `rᵢ = max over links in DH frames f ≥ i of (Σ_{k=i}^{f} (|a_k| + |d_k|) + extent)`,
//! the DH offsets bounding the distance from the joint's origin to the link's frame
//! origin and `extent` (`LinkPrimitive::extent_from_origin_m`) the link's surface beyond
//! it, tool included ([`lever_arms_m`], [`cartesian_bound_m`]).
//! `N = ⌈Σᵢ rᵢ·|Δᵢ| / step_m⌉`, so every point moves by at most `h ≤ step_m` between two
//! checks.
//!
//! The same bound holds for the relative motion of two links (only the joints between
//! them move one relative to the other). Every point of the path lies within `h/2` of
//! motion from the nearer of its two checks (the bound is proportional to `|s − s_k|`),
//! so a pair whose clearance is at least `max(threshold, h/2)` at every check cannot
//! touch anywhere along the path: a certificate for the continuous path, not only for
//! the samples ([`certify_segment`], [`certify_polyline`]).
//!
//! ## A path that leaves the polyline (blends)
//! A blended multi-waypoint trajectory cuts the corners of its polyline. If for every
//! time `t` there is a point `p` of the polyline with `|qᵢ(t) − pᵢ| ≤ δᵢ` for every joint
//! (the same `p` for all joints), then moving from `p` to `q(t)` one joint after the
//! other moves no robot point by more than `D = Σᵢ rᵢ·δᵢ` (the bound above, applied to
//! the joint change `q(t) − p`). So the trajectory is certified by certifying the
//! polyline with every required clearance raised by `D`:
//! `max(threshold, h/2) + D` at every check ([`certify_polyline_within`]). For a
//! parabolic blend of half-width `τ` at a corner whose adjacent segments have joint
//! velocities `v⁻` and `v⁺`, the deviation from the corner's polyline is at most
//! `τ·|v⁺ᵢ − v⁻ᵢ|/4` per joint; the profile gives the δ, this module does not assume one.
//!
//! ## A timed trajectory
//! For any trajectory `q(t)`, `t ∈ [0, T]`, whose joint speeds stay below `vᵢ`, two
//! samples `Δt` apart move no point by more than `Σᵢ rᵢ·vᵢ·Δt`. Sampling at
//! `N = ⌈T·Σᵢ rᵢ·vᵢ / step_m⌉ + 1` equal steps gives the same certificate as above for the
//! trajectory itself, blends and all, with no assumption on its shape
//! ([`certify_timed`]). It costs more checks than the polyline (the speed bound is the
//! peak, not the speed at each instant).
//!
//! ## What the results hold
//! [`SegmentCheck`] holds numbers and typed pairs ([`CellPair`], [`LinkPair`]) with
//! where along the path they occur ([`PathAt`]); [`SegmentCheck::describe`] words them.
//! [`segment_free`] is the boolean for planners: [`CollisionModel::in_collision_within`]
//! at every check with early exit, in bisection order (the endpoints, then the middle,
//! then the quarters…) so that a blocked segment is usually refused after a few checks;
//! it allocates nothing.
//!
//! The static base column's contacts with the cell are part of every check's contacts
//! (as in [`CollisionModel::report`]), but not of the minimum clearance, which the
//! layout check reports once ([`CollisionModel::base_clearance`]).

mod certify;
mod check;
mod free;
mod step;

pub use certify::{
    CheckSpec, certify_polyline, certify_polyline_within, certify_segment, certify_timed,
};
pub(crate) use certify::{certify_polyline_within_or_fail, certify_timed_or_fail};
pub use check::{ContactPair, Located, PathAt, SegmentCheck, required_words};
pub use free::segment_free;
pub(crate) use free::{Verdict, segment_verdict};
pub use step::{
    cartesian_bound_m, joint_length_rad, lerp, lever_arms_m, segment_intervals, segment_sample,
};

#[cfg(test)]
mod tests;
