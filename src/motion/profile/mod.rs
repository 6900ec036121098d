//! Time parametrisation of joint-space moves: time-optimal synchronised point-to-point
//! profiles, blended multi-waypoint paths, and the 3-4-5 quintic kept for comparison.
//!
//! # Point-to-point: [`PtpMove`]
//! A rest-to-rest move from `start` to `goal` under per-joint limits on speed `V`,
//! acceleration `A` and (optionally) jerk `J` ([`MotionLimits`]).
//!
//! **One joint, acceleration-limited** (the classic bang-coast-bang, Biagiotti &
//! Melchiorri, *Trajectory Planning for Automatic Machines and Robots*, 2008, §3.2):
//! for a distance `d`, if `d ≥ V²/A` the profile is a trapezoid
//! (`T = d/V + V/A`, the speed limit binds), otherwise a triangle with peak speed
//! `√(dA)` (`T = 2√(d/A)`, the acceleration limit binds).
//!
//! **One joint, jerk-limited** (the 7-segment "double S", same book §3.4): jerk `±J`
//! phases of `tj`, an acceleration plateau of `ta`, a cruise of `tv`, mirrored for the
//! deceleration. With peak speed `v` the acceleration phase lasts
//! `t_acc(v) = v/A + A/J` when `v ≥ A²/J` (the plateau `A` is reached), otherwise
//! `t_acc(v) = 2√(v/J)` (peak acceleration `√(vJ)` < `A`); it covers `v·t_acc/2`, so the
//! move lasts `T(v) = t_acc(v) + d/v` as long as `v·t_acc(v) ≤ d`. The peak speed
//! that needs no cruise solves `v·t_acc(v) = d`: `v = A/2·(√(A²/J² + 4d/A) − A/J)` when
//! `d ≥ 2A³/J²`, else `v = (d²J/4)^⅓`. The minimum time uses `min(V, that)`.
//!
//! **Synchronisation.** Every joint starts and stops together, at the duration
//! `T = maxᵢ Tᵢ` of the slowest joint (for rest-to-rest moves every longer duration is
//! feasible for every joint, so this is the time-optimal synchronised duration, the one
//! Ruckig computes: Berscheid & Kröger, "Jerk-limited Real-time Trajectory Generation
//! with Arbitrary Target States", RSS 2021). Each other joint is re-timed to exactly
//! `T` ([`Synchronisation`]):
//! - **phase** (the default): when the slowest joint's profile, scaled by `dᵢ/d_k`, is
//!   within joint `i`'s limits for every joint, all joints share one normalised profile
//!   and the move is a **straight line in joint space** (Ruckig's
//!   `Synchronization::Phase`); otherwise the move falls back to
//! - **time**: each joint keeps its acceleration (and jerk) limit and lowers its cruise
//!   speed until it lasts `T`. `T(v)` above is decreasing in `v`, so the speed is unique:
//!   `v = 2d / (T + √(T² − 4d/A))` without jerk; with jerk and a plateau
//!   `v = 2d / (B + √(B² − 4d/A))`, `B = T − A/J`; with jerk and no plateau
//!   `tj = √(v/J)` is the root in `(0, T/4]` of `tj²(T − 2tj) = d/J`, found by
//!   bisection. The joints then leave the straight line (each is still monotone);
//!   [`PtpMove::max_deviation_rad`] bounds by how much.
//! - **straight**: always a straight line: the normalised progress `s ∈ [0, 1]` gets the
//!   fastest profile under `minᵢ Vᵢ/dᵢ`, `minᵢ Aᵢ/dᵢ`, `minᵢ Jᵢ/dᵢ`. Its duration equals
//!   the optimum when phase synchronisation succeeds, and is longer otherwise.
//!
//! [`PtpMove::limiting`] names the slowest joint and the limit that sets its time: the
//! speed limit if it cruises at `V`, else the acceleration limit if it reaches the
//! plateau `A`, else the jerk limit.
//!
//! # Multi-waypoint paths: [`PathTrajectory`]
//! Linear segments with parabolic blends (LSPB; Craig, *Introduction to Robotics*,
//! 3rd ed., §7.3; Kunz & Stilman, "Turning Paths Into Trajectories Using Parabolic
//! Blends", 2011). Each segment `k` of the polyline `w₀ … wₙ` is crossed in a straight
//! line at constant joint velocity `v_k = (w_{k+1} − w_k)/D_k`; at each waypoint a blend
//! of duration `tb_k` with constant acceleration `(v_k − v_{k−1})/tb_k` (with
//! `v_{−1} = vₙ = 0`: the first and last blends start and stop the arm on the
//! segment) cuts the corner. All joints share the blend times (one joint accelerates
//! at its limit), so outside the interior blends the arm is exactly on the polyline,
//! and within the blend at waypoint `k` joint `i` is at most `|Δv_{k,i}|·tb_k/8` from
//! the point of the polyline at the same time (the parabola's deviation from its two
//! tangents, largest at the blend's middle). [`PathTrajectory::max_deviation_rad`]
//! returns that bound per joint. The segment durations start at the speed limit and
//! are lengthened until neighbouring blends no longer overlap (per segment, then a
//! global scaling that always succeeds); this is feasible but not time-optimal (a
//! TOPP along the path would be faster on long gentle curves).
//! [`PathTrajectory::with_tolerance`] also caps every corner's deviation per joint: a
//! corner that cuts deeper gets its two segments slowed by `√(deviation / tol)` (the
//! deviation `|Δv|²/(8A)` falls with the square of the speed), then the sweep repeats.
//! [`PathTrajectory::new`] keeps the blended timing only when it is faster than
//! stopping at every waypoint ([`PathTrajectory::with_stops`]); a 2-waypoint path is
//! exactly the [`PtpMove`].
//!
//! # Not supported
//! - Moves that do not start and end at rest (no target velocities).
//! - Jerk limits on blended paths: with jerk limits, [`PathTrajectory::new`] stops at
//!   every waypoint with jerk-limited [`PtpMove`]s.
//! - Position limits: the profiles are monotone per joint between rest points (the
//!   point-to-point move never leaves the box between `start` and `goal`), and a blend
//!   stays within [`PathTrajectory::max_deviation_rad`] of the polyline; the caller
//!   checks the polyline against the joint range.
//! - Asymmetric limits (`v_min ≠ −v_max`).
//!
//! # The 3-4-5 quintic: [`QuinticMove`]
//! `s(τ) = 6τ⁵ − 15τ⁴ + 10τ³`, `τ = t / T ∈ [0, 1]`, `q(t) = q₀ + Δ·s(τ)`: zero velocity
//! and acceleration at both ends. Peak speed is `15/8 · Δ / T` (at τ = ½), peak
//! acceleration `10/√3 · Δ / T²` (at τ = ½ ∓ √3/6), peak jerk `60 · Δ / T³` (at the
//! ends). [`QuinticMove::timed`] picks the shortest `T` for which the slowest joint
//! respects both its speed and its acceleration limit; every joint shares that `T`, so
//! they start and stop together.

mod axis;
mod blends;
mod error;
mod limits;
mod overlaps;
mod path_trajectory;
mod ptp;
mod quintic;
mod sample;
mod trajectory;

pub use error::ProfileError;
pub use limits::{LimitKind, MotionLimits};
pub use path_trajectory::PathTrajectory;
pub use ptp::{PtpMove, Synchronisation};
pub use quintic::{
    PEAK_ACC_FACTOR, PEAK_JERK_FACTOR, PEAK_VEL_FACTOR, QuinticMove, min_duration_s, quintic_345,
};
pub use sample::JointSample;
pub use trajectory::{Trajectory, point_to_point};

#[cfg(test)]
mod tests;
