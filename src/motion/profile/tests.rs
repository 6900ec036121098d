use super::*;
use crate::math::Joints;
use crate::model::MotionProfile;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SPEED: Joints = [2.094, 2.094, 3.2, 3.2, 3.2, 3.2];
const ACCEL: Joints = [4.0; 6];

fn limits(jerk: Option<f64>) -> MotionLimits {
    MotionLimits {
        speed_rad_s: SPEED,
        accel_rad_s2: ACCEL,
        jerk_rad_s3: jerk.map(|j| [j; 6]),
    }
}

fn random_moves(seed: u64, n: usize, range_rad: f64) -> Vec<(Joints, Joints)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let a: Joints = std::array::from_fn(|_| rng.random_range(-range_rad..range_rad));
            let mut b: Joints = std::array::from_fn(|_| rng.random_range(-range_rad..range_rad));
            // Some joints stay, some move a little: the degenerate cases.
            for v in b.iter_mut().zip(a.iter()) {
                match rng.random_range(0..6) {
                    0 => *v.0 = *v.1,
                    1 => *v.0 = *v.1 + rng.random_range(-0.01..0.01),
                    _ => {}
                }
            }
            (a, b)
        })
        .collect()
}

/// Dense sampling of any trajectory: peaks of |qd|, |qdd| per joint, the largest
/// position jump between neighbouring samples relative to the velocity bound, and
/// the largest velocity jump relative to the acceleration bound.
struct Dense {
    vmax: Joints,
    amax: Joints,
    /// Largest |Δq| / (V·dt) over steps (≤ 1 when continuous with |qd| ≤ V).
    pos_jump: f64,
    /// Largest |Δqd| / (A·dt) over steps.
    vel_jump: f64,
}

fn dense(sample: impl Fn(f64) -> JointSample, duration_s: f64, l: &MotionLimits) -> Dense {
    let n = 20_000;
    let dt = duration_s / n as f64;
    let mut out = Dense {
        vmax: [0.0; 6],
        amax: [0.0; 6],
        pos_jump: 0.0,
        vel_jump: 0.0,
    };
    let mut prev = sample(0.0);
    for k in 1..=n {
        let s = sample(duration_s * k as f64 / n as f64);
        for i in 0..6 {
            out.vmax[i] = out.vmax[i].max(s.qd[i].abs());
            out.amax[i] = out.amax[i].max(s.qdd[i].abs());
            if dt > 0.0 {
                let dq = (s.q[i] - prev.q[i]).abs() / (l.speed_rad_s[i] * dt);
                let dv = (s.qd[i] - prev.qd[i]).abs() / (l.accel_rad_s2[i] * dt);
                out.pos_jump = out.pos_jump.max(dq);
                out.vel_jump = out.vel_jump.max(dv);
            }
        }
        prev = s;
    }
    out
}

fn assert_within_limits(d: &Dense, l: &MotionLimits, what: &str) {
    for i in 0..6 {
        assert!(
            d.vmax[i] <= l.speed_rad_s[i] * (1.0 + 1e-9),
            "{what}: joint {i} |qd| {} > {}",
            d.vmax[i],
            l.speed_rad_s[i]
        );
        assert!(
            d.amax[i] <= l.accel_rad_s2[i] * (1.0 + 1e-9),
            "{what}: joint {i} |qdd| {} > {}",
            d.amax[i],
            l.accel_rad_s2[i]
        );
    }
    // Continuity: a step of dt moves at most V·dt (plus rounding) and changes the speed
    // by at most A·dt.
    assert!(
        d.pos_jump <= 1.0 + 1e-6,
        "{what}: position jump {}",
        d.pos_jump
    );
    assert!(
        d.vel_jump <= 1.0 + 1e-6,
        "{what}: velocity jump {}",
        d.vel_jump
    );
}

// ---- quintic (moved from sim::trajectory) ----

#[test]
fn polynomial_has_zero_end_velocity_and_acceleration() {
    let (s0, v0, a0) = quintic_345(0.0);
    let (s1, v1, a1) = quintic_345(1.0);
    assert_eq!((s0, v0, a0), (0.0, 0.0, 0.0));
    assert!((s1 - 1.0).abs() < 1e-15 && v1.abs() < 1e-15 && a1.abs() < 1e-12);
    let (sh, vh, _) = quintic_345(0.5);
    assert!((sh - 0.5).abs() < 1e-15);
    assert!((vh - PEAK_VEL_FACTOR).abs() < 1e-15);
    let tau_a = 0.5 - 3f64.sqrt() / 6.0;
    let (_, _, ah) = quintic_345(tau_a);
    assert!((ah - PEAK_ACC_FACTOR).abs() < 1e-12, "{ah}");
}

#[test]
fn numeric_peaks_match_the_closed_form_and_respect_limits() {
    // The base joint swings π (speed-limited), the wrist 0.2 rad.
    let m = QuinticMove::timed(
        [0.0; 6],
        [std::f64::consts::PI, 0.3, -0.4, 0.0, 0.0, 0.2],
        &SPEED,
        &ACCEL,
        0.1,
    );
    let (rv, ra) = m.peak_ratios(&SPEED, &ACCEL);
    assert!((rv - 1.0).abs() < 1e-12 || (ra - 1.0).abs() < 1e-12);
    assert!(rv <= 1.0 + 1e-12 && ra <= 1.0 + 1e-12);
    let n = 20_000;
    let (mut vmax, mut amax) = ([0.0f64; 6], [0.0f64; 6]);
    for k in 0..=n {
        let s = m.sample(m.duration_s * k as f64 / n as f64);
        for i in 0..6 {
            vmax[i] = vmax[i].max(s.qd[i].abs());
            amax[i] = amax[i].max(s.qdd[i].abs());
        }
    }
    for i in 0..6 {
        assert!(
            vmax[i] <= SPEED[i] * (1.0 + 1e-9),
            "joint {i} v {}",
            vmax[i]
        );
        assert!(
            amax[i] <= ACCEL[i] * (1.0 + 1e-6),
            "joint {i} a {}",
            amax[i]
        );
    }
    // Slowest joint: π at 2.094 rad/s → T = 15/8·π/2.094.
    assert!((m.duration_s - PEAK_VEL_FACTOR * std::f64::consts::PI / 2.094).abs() < 1e-12);
    assert!((vmax[0] - 2.094).abs() < 1e-6);
    let end = m.sample(m.duration_s);
    assert_eq!(end.q, m.goal);
}

#[test]
fn short_moves_are_acceleration_limited() {
    let m = QuinticMove::timed(
        [0.0; 6],
        [0.1, 0.0, 0.0, 0.0, 0.0, 0.0],
        &SPEED,
        &ACCEL,
        0.0,
    );
    let expect = (PEAK_ACC_FACTOR * 0.1 / 4.0f64).sqrt();
    assert!((m.duration_s - expect).abs() < 1e-12);
    let (_, ra) = m.peak_ratios(&SPEED, &ACCEL);
    assert!((ra - 1.0).abs() < 1e-12);
}

#[test]
fn quintic_within_jerk_limit_is_slow_enough_and_names_the_jerk() {
    let l = limits(Some(10.0));
    let m = QuinticMove::within([0.0; 6], [0.0, 0.0, 0.0, 0.0, 0.0, 0.05], &l);
    // 60·0.05/10 = 0.3 → T = 0.3^⅓ = 0.669 s, longer than the acceleration bound.
    assert!((m.duration_s - 0.3f64.cbrt()).abs() < 1e-12);
    assert_eq!(m.limiting(&l), (5, LimitKind::Jerk));
}

// ---- single joint, closed form ----

/// Closed-form minimum time of one joint, acceleration-limited.
fn t_trapezoid(d: f64, v: f64, a: f64) -> f64 {
    if d >= v * v / a {
        d / v + v / a
    } else {
        2.0 * (d / a).sqrt()
    }
}

#[test]
fn single_joint_triangle_and_trapezoid_match_the_closed_form() {
    let l = limits(None);
    // Joint 0: V = 2.094, A = 4 → V²/A = 1.096 rad.
    for (d, expect_kind) in [
        (0.3, LimitKind::Acceleration),
        (1.0, LimitKind::Acceleration),
        (1.2, LimitKind::Speed),
        (3.0, LimitKind::Speed),
    ] {
        let goal = [-d, 0.0, 0.0, 0.0, 0.0, 0.0];
        let m = PtpMove::new([0.0; 6], goal, &l);
        let expect = t_trapezoid(d, 2.094, 4.0);
        assert!(
            (m.duration_s() - expect).abs() <= 1e-12 * expect,
            "d {d}: {} vs {expect}",
            m.duration_s()
        );
        assert_eq!(m.limiting(), (0, expect_kind), "d {d}");
        let (rv, ra) = m.peak_ratios();
        assert!((ra - 1.0).abs() < 1e-12, "d {d}: accel ratio {ra}");
        if expect_kind == LimitKind::Speed {
            assert!((rv - 1.0).abs() < 1e-12);
        } else {
            assert!((rv - (d * 4.0f64).sqrt() / 2.094).abs() < 1e-12);
        }
        // Half-way position by symmetry, and the end exactly.
        let mid = m.sample(0.5 * m.duration_s());
        assert!((mid.q[0] + 0.5 * d).abs() < 1e-12);
        assert_eq!(m.sample(m.duration_s()).q, goal);
        assert_eq!(m.sample(m.duration_s() + 1.0).q, goal);
        assert_eq!(m.sample(-1.0).q, [0.0; 6]);
    }
}

/// Closed-form minimum time of one joint with jerk: the double-S cases (Biagiotti &
/// Melchiorri §3.4, written out independently of `Axis`).
fn t_double_s(d: f64, v: f64, a: f64, j: f64) -> f64 {
    // Peak speed reached: try cruising at v first.
    let t_acc = |vp: f64| {
        if vp * j >= a * a {
            vp / a + a / j
        } else {
            2.0 * (vp / j).sqrt()
        }
    };
    if v * t_acc(v) <= d {
        return t_acc(v) + d / v;
    }
    // No cruise: bisection on the peak speed of v·t_acc(v) = d.
    let (mut lo, mut hi) = (0.0, v);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid * t_acc(mid) < d {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    2.0 * t_acc(0.5 * (lo + hi))
}

#[test]
fn single_joint_jerk_limited_matches_the_double_s_cases() {
    // A = 4, J = 10 → plateau reached when the peak speed ≥ A²/J = 1.6 rad/s, a
    // plateau-no-cruise move needs d ≥ 2A³/J² = 1.28 rad.
    let l = limits(Some(10.0));
    for (d, kind) in [
        (0.05, LimitKind::Jerk),        // jerk only: T = 4 (d/2J)^⅓
        (1.0, LimitKind::Jerk),         // peak speed < 1.6 without a plateau
        (1.5, LimitKind::Acceleration), // plateau, no cruise (v = 1.78 < 2.094)
        (4.0, LimitKind::Speed),        // cruise at 2.094
    ] {
        let m = PtpMove::new([0.0; 6], [d, 0.0, 0.0, 0.0, 0.0, 0.0], &l);
        let expect = t_double_s(d, 2.094, 4.0, 10.0);
        assert!(
            (m.duration_s() - expect).abs() <= 1e-9 * expect,
            "d {d}: {} vs {expect}",
            m.duration_s()
        );
        assert_eq!(m.limiting(), (0, kind), "d {d}");
        let dense = dense(|t| m.sample(t), m.duration_s(), &l);
        assert_within_limits(&dense, &l, "jerk-limited single joint");
        assert!(m.peak_jerk_ratio().unwrap() <= 1.0 + 1e-12);
    }
    let t = PtpMove::new([0.0; 6], [0.05, 0.0, 0.0, 0.0, 0.0, 0.0], &l).duration_s();
    assert!((t - 4.0 * (0.05f64 / 20.0).cbrt()).abs() < 1e-12);
}

#[test]
fn jerk_limited_samples_have_bounded_jerk() {
    // Finite differences of qdd stay within J (continuous acceleration).
    let l = limits(Some(10.0));
    for (a, b) in random_moves(7, 40, 3.0) {
        for sync in [Synchronisation::Phase, Synchronisation::Time] {
            let m = PtpMove::with_sync(a, b, &l, sync);
            let n = 20_000;
            let dt = m.duration_s() / n as f64;
            let mut prev = m.sample(0.0);
            for k in 1..=n {
                let s = m.sample(dt * k as f64);
                for i in 0..6 {
                    let jerk = (s.qdd[i] - prev.qdd[i]).abs() / dt;
                    assert!(
                        jerk <= 10.0 * (1.0 + 1e-6),
                        "{sync:?} joint {i} jerk {jerk}"
                    );
                }
                prev = s;
            }
            let d = dense(|t| m.sample(t), m.duration_s(), &l);
            assert_within_limits(&d, &l, "jerk-limited random");
            assert_eq!(m.sample(m.duration_s()).q, b);
        }
    }
}

// ---- synchronisation ----

#[test]
fn synchronised_duration_is_the_slowest_joint_and_all_joints_arrive_together() {
    let l = limits(None);
    for (a, b) in random_moves(1, 300, 3.0) {
        let expect = (0..6)
            .map(|i| t_trapezoid((b[i] - a[i]).abs(), SPEED[i], ACCEL[i]))
            .fold(0.0, f64::max);
        for sync in [Synchronisation::Phase, Synchronisation::Time] {
            let m = PtpMove::with_sync(a, b, &l, sync);
            assert!(
                (m.duration_s() - expect).abs() <= 1e-12 * expect,
                "{sync:?} {} vs {expect}",
                m.duration_s()
            );
            let (k, _) = m.limiting();
            let tk = t_trapezoid((b[k] - a[k]).abs(), SPEED[k], ACCEL[k]);
            assert!((tk - expect).abs() <= 1e-12 * expect);
            // Every joint still moving just before the end, at rest at the end.
            let near_end = m.sample(m.duration_s() * (1.0 - 1e-3));
            for i in 0..6 {
                if (b[i] - a[i]).abs() > 1e-6 {
                    assert!(
                        near_end.qd[i] * (b[i] - a[i]) > 0.0,
                        "joint {i} stopped early"
                    );
                }
            }
            let d = dense(|t| m.sample(t), m.duration_s(), &l);
            assert_within_limits(&d, &l, "synchronised");
            let (rv, ra) = m.peak_ratios();
            assert!(rv <= 1.0 + 1e-12 && ra <= 1.0 + 1e-12);
            assert!(d.vmax.iter().zip(SPEED).all(|(v, s)| v / s <= rv + 1e-9));
        }
    }
}

#[test]
fn phase_synchronised_moves_are_straight_and_time_synchronised_ones_report_their_bend() {
    let mut straight = 0;
    let mut bent = 0;
    for (n, (a, b)) in random_moves(2, 300, 3.0).into_iter().enumerate() {
        // Acceleration-limited and jerk-limited moves.
        let l = limits([None, Some(10.0), Some(40.0)][n % 3]);
        let m = PtpMove::new(a, b, &l);
        let dev = m.max_deviation_rad();
        // Measure the actual deviation from the segment with the same reference
        // (the slowest joint's progress) on a fine grid.
        let k = m.limiting().0;
        let mut measured = [0.0f64; 6];
        for step in 0..=4000 {
            let s = m.sample(m.duration_s() * step as f64 / 4000.0);
            let sk = (s.q[k] - a[k]) / (b[k] - a[k]);
            for i in 0..6 {
                measured[i] = measured[i].max((s.q[i] - (a[i] + sk * (b[i] - a[i]))).abs());
            }
        }
        for i in 0..6 {
            assert!(
                measured[i] <= dev[i] + 1e-9,
                "joint {i}: {} > {}",
                measured[i],
                dev[i]
            );
            // Exact: the grid misses the peak by a second-order amount only.
            assert!(
                dev[i] <= measured[i] + 1e-5,
                "joint {i}: {} vs {}",
                dev[i],
                measured[i]
            );
        }
        if m.is_straight() {
            straight += 1;
            assert!(measured.iter().all(|&e| e < 1e-9), "{measured:?}");
        } else {
            bent += 1;
        }
    }
    // Both cases occur with these limits (speeds differ between joints).
    assert!(
        straight > 10 && bent > 10,
        "straight {straight}, bent {bent}"
    );
}

#[test]
fn straight_synchronisation_is_never_faster_and_equals_phase_when_phase_is_straight() {
    let l = limits(Some(30.0));
    for (a, b) in random_moves(3, 200, 3.0) {
        let p = PtpMove::new(a, b, &l);
        let s = PtpMove::with_sync(a, b, &l, Synchronisation::Straight);
        assert!(s.is_straight());
        assert!(s.duration_s() >= p.duration_s() * (1.0 - 1e-12));
        if p.is_straight() {
            assert!((s.duration_s() - p.duration_s()).abs() <= 1e-9 * p.duration_s());
        }
        let d = dense(|t| s.sample(t), s.duration_s(), &l);
        assert_within_limits(&d, &l, "straight");
        assert_eq!(s.sample(s.duration_s()).q, b);
    }
}

#[test]
fn a_move_of_zero_length_takes_no_time() {
    let q = [0.1, -0.2, 0.3, 0.0, 1.0, -1.0];
    for jerk in [None, Some(40.0)] {
        let m = PtpMove::new(q, q, &limits(jerk));
        assert_eq!(m.duration_s(), 0.0);
        assert_eq!(m.sample(0.5).q, q);
        assert_eq!(m.max_deviation_rad(), [0.0; 6]);
    }
}

#[test]
fn limits_are_validated_with_the_joint_named() {
    let mut l = limits(None);
    assert!(l.validate().is_ok());
    l.accel_rad_s2[3] = 0.0;
    assert_eq!(
        l.validate(),
        Err(ProfileError::BadLimit {
            joint: 3,
            quantity: "acceleration",
            value: 0.0
        })
    );
    let mut l = limits(Some(1.0));
    l.jerk_rad_s3.as_mut().unwrap()[5] = f64::NAN;
    assert!(matches!(
        l.validate(),
        Err(ProfileError::BadLimit {
            joint: 5,
            quantity: "jerk",
            ..
        })
    ));
}

// ---- trajectory enum and kinds ----

#[test]
fn motion_profile_reads_the_cell_file_names() {
    assert_eq!(
        MotionProfile::from_name("time-optimal"),
        Some(MotionProfile::TimeOptimal)
    );
    assert_eq!(
        MotionProfile::from_name("quintic"),
        Some(MotionProfile::Quintic)
    );
    assert_eq!(MotionProfile::from_name("trapezoid"), None);
    assert_eq!(MotionProfile::default().name(), "time-optimal");
}

#[test]
fn point_to_point_time_optimal_beats_the_quintic_by_the_expected_factor() {
    let l = limits(None);
    let a = [0.0; 6];
    // Speed-limited base swing of π: quintic 15/8·π/V, trapezoid π/V + V/A.
    let b = [std::f64::consts::PI, 0.0, 0.0, 0.0, 0.0, 0.0];
    let opt = point_to_point(MotionProfile::TimeOptimal, a, b, &l);
    let q = point_to_point(MotionProfile::Quintic, a, b, &l);
    let pi = std::f64::consts::PI;
    assert!((opt.duration_s() - (pi / 2.094 + 2.094 / 4.0)).abs() < 1e-12);
    assert!((q.duration_s() - 15.0 / 8.0 * pi / 2.094).abs() < 1e-12);
    assert_eq!(opt.limiting(&l), Some((0, LimitKind::Speed)));
    assert_eq!(q.limiting(&l), Some((0, LimitKind::Speed)));
    for t in [&opt, &q] {
        assert_eq!(t.start(), a);
        assert_eq!(t.goal(), b);
        assert_eq!(t.sample(t.duration_s()).q, b);
        let (rv, ra) = t.peak_ratios(&l);
        assert!(rv <= 1.0 + 1e-12 && ra <= 1.0 + 1e-12);
        assert_eq!(t.max_deviation_rad(), [0.0; 6]);
    }
}

// ---- paths ----

/// Distance (per joint, the largest over joints after dividing by `dev`) from `q` to
/// the closest point of the polyline, in the box metric used by `max_deviation_rad`:
/// the smallest `max_i |q_i − p_i| / scale_i`.
fn box_distance_to_polyline(q: &Joints, wps: &[Joints], scale: &Joints) -> f64 {
    let mut best = f64::INFINITY;
    for w in wps.windows(2) {
        // Minimise max_i |q_i − (a_i + s·d_i)| / scale_i over s ∈ [0, 1] by ternary
        // search (convex in s).
        let f = |s: f64| {
            (0..6).fold(0.0f64, |m, i| {
                m.max((q[i] - (w[0][i] + s * (w[1][i] - w[0][i]))).abs() / scale[i])
            })
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..100 {
            let m1 = lo + (hi - lo) / 3.0;
            let m2 = hi - (hi - lo) / 3.0;
            if f(m1) < f(m2) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        best = best.min(f(0.5 * (lo + hi)));
    }
    best
}

fn random_path(rng: &mut ChaCha8Rng, n: usize) -> Vec<Joints> {
    let mut wps = vec![std::array::from_fn(|_| rng.random_range(-2.0..2.0))];
    for _ in 1..n {
        let last: Joints = *wps.last().unwrap();
        wps.push(std::array::from_fn(|i| {
            last[i] + rng.random_range(-1.0..1.0)
        }));
    }
    wps
}

#[test]
fn blended_paths_respect_limits_pass_the_ends_and_stay_within_their_deviation_bound() {
    let l = limits(None);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut faster = 0;
    for trial in 0..60 {
        let wps = random_path(&mut rng, 3 + trial % 5);
        let p = PathTrajectory::blended(&wps, &l).unwrap();
        let stops = PathTrajectory::with_stops(&wps, &l).unwrap();
        let d = dense(|t| p.sample(t), p.duration_s(), &l);
        assert_within_limits(&d, &l, "blended path");
        let (rv, ra) = p.peak_ratios();
        assert!(rv <= 1.0 + 1e-12 && ra <= 1.0 + 1e-12);
        assert!(
            (ra - 1.0).abs() < 1e-9,
            "some joint blends at its limit: {ra}"
        );
        assert_eq!(p.sample(0.0).q, wps[0]);
        assert_eq!(p.sample(p.duration_s()).q, *wps.last().unwrap());
        assert_eq!(p.sample(p.duration_s()).qd, [0.0; 6]);
        // At rest at both ends: the speed just after the start / before the end → 0.
        let eps = 1e-6 * p.duration_s();
        let s0 = p.sample(eps);
        let s1 = p.sample(p.duration_s() - eps);
        for i in 0..6 {
            assert!(s0.qd[i].abs() <= ACCEL[i] * eps * (1.0 + 1e-6));
            assert!(s1.qd[i].abs() <= ACCEL[i] * eps * (1.0 + 1e-6));
        }
        // Deviation bound holds (and is reached: the bound is exact at blend middles).
        let dev = p.max_deviation_rad();
        let scale: Joints = std::array::from_fn(|i| dev[i].max(1e-12));
        let mut worst: f64 = 0.0;
        for k in 0..=2000 {
            let s = p.sample(p.duration_s() * k as f64 / 2000.0);
            worst = worst.max(box_distance_to_polyline(&s.q, &wps, &scale));
        }
        assert!(
            worst <= 1.0 + 1e-6,
            "trial {trial}: deviation {worst} of the bound"
        );
        if p.duration_s() < stops.duration_s() {
            faster += 1;
        }
        // `new` picks the faster of the two.
        let best = PathTrajectory::new(&wps, &l).unwrap();
        assert!(
            (best.duration_s() - p.duration_s().min(stops.duration_s())).abs() < 1e-12,
            "trial {trial}"
        );
    }
    assert!(
        faster >= 40,
        "blending faster than stopping in {faster}/60 paths"
    );
}

#[test]
fn blending_collinear_waypoints_does_not_stop_and_has_no_deviation() {
    let l = limits(None);
    // Three collinear waypoints on joint 0 (1 rad each): the blend at the middle has
    // Δv = 0, so the path is one trapezoid (phase-synchronised: straight) of 2 rad.
    let wps = [
        [0.0; 6],
        [1.0, 0.5, 0.0, 0.0, 0.0, 0.0],
        [2.0, 1.0, 0.0, 0.0, 0.0, 0.0],
    ];
    let p = PathTrajectory::new(&wps, &l).unwrap();
    assert!(p.is_blended());
    let single = PtpMove::new(wps[0], wps[2], &l);
    assert!(
        (p.duration_s() - single.duration_s()).abs() < 1e-9,
        "{} vs {}",
        p.duration_s(),
        single.duration_s()
    );
    assert_eq!(p.max_deviation_rad(), [0.0; 6]);
    let mid = p.sample(0.5 * p.duration_s());
    assert!((mid.q[0] - 1.0).abs() < 1e-9 && (mid.q[1] - 0.5).abs() < 1e-9);
}

#[test]
fn a_right_angle_corner_blends_with_the_classic_deviation() {
    let l = MotionLimits {
        speed_rad_s: [1.0; 6],
        accel_rad_s2: [2.0; 6],
        jerk_rad_s3: None,
    };
    // Long legs (10 rad each) on joints 0 then 1: both cruise at 1 rad/s, the corner
    // blend lasts Δv/A = 0.5 s, deviation 1·0.5/8 per joint; total time 20 + 0.5 (one
    // start) + 0.5 (the corner costs half a blend on each leg... see below).
    let wps = [
        [0.0; 6],
        [10.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [10.0, 10.0, 0.0, 0.0, 0.0, 0.0],
    ];
    let p = PathTrajectory::new(&wps, &l).unwrap();
    assert!(p.is_blended());
    let dev = p.max_deviation_rad();
    assert!((dev[0] - 0.5 / 8.0).abs() < 1e-12 && (dev[1] - 0.5 / 8.0).abs() < 1e-12);
    assert_eq!(&dev[2..], &[0.0; 4]);
    // Start blend 0.5 s (0→1 rad/s), each leg 10 s at 1 rad/s between polyline times,
    // end blend 0.5 s: T = 0.25 + 10 + 10 + 0.25 = 20.5 s. With stops: 2·(10 + 0.5).
    assert!((p.duration_s() - 20.5).abs() < 1e-9, "{}", p.duration_s());
    let stops = PathTrajectory::with_stops(&wps, &l).unwrap();
    assert!((stops.duration_s() - 21.0).abs() < 1e-12);
    // At the corner's polyline time the arm is at (10 − 1/16, 1/16).
    let s = p.sample(0.25 + 10.0);
    assert!((s.q[0] - (10.0 - 0.0625)).abs() < 1e-9 && (s.q[1] - 0.0625).abs() < 1e-9);
}

#[test]
fn a_two_waypoint_path_is_the_point_to_point_move() {
    let l = limits(None);
    for (a, b) in random_moves(5, 20, 3.0) {
        let p = PathTrajectory::new(&[a, b], &l).unwrap();
        let m = PtpMove::new(a, b, &l);
        assert_eq!(p.duration_s(), m.duration_s());
        for k in 0..=50 {
            let t = m.duration_s() * k as f64 / 50.0;
            assert_eq!(p.sample(t), m.sample(t));
        }
        assert_eq!(p.max_deviation_rad(), m.max_deviation_rad());
    }
}

#[test]
fn stops_sum_the_segment_moves_and_stop_at_every_waypoint() {
    let l = limits(Some(40.0));
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let wps = random_path(&mut rng, 5);
    // With jerk limits `new` stops at every waypoint (blends are acceleration-only).
    let p = PathTrajectory::new(&wps, &l).unwrap();
    assert!(!p.is_blended());
    let mut t = 0.0;
    for w in wps.windows(2) {
        t += PtpMove::new(w[0], w[1], &l).duration_s();
        let s = p.sample(t);
        assert!(s.qd.iter().all(|v| v.abs() < 1e-9));
        for i in 0..6 {
            assert!((s.q[i] - w[1][i]).abs() < 1e-9);
        }
    }
    assert!((p.duration_s() - t).abs() < 1e-12);
    let d = dense(|t| p.sample(t), p.duration_s(), &l);
    assert_within_limits(&d, &l, "stops");
}

#[test]
fn bad_paths_are_errors_not_panics() {
    let l = limits(None);
    assert_eq!(
        PathTrajectory::new(&[[0.0; 6]], &l),
        Err(ProfileError::TooFewWaypoints(1))
    );
    let mut w = [[0.0; 6], [1.0; 6]];
    w[1][2] = f64::NAN;
    assert!(matches!(
        PathTrajectory::new(&w, &l),
        Err(ProfileError::BadWaypoint {
            waypoint: 1,
            joint: 2,
            ..
        })
    ));
    // Repeated waypoints are fine.
    let p = PathTrajectory::new(&[[0.0; 6], [0.0; 6], [1.0; 6], [1.0; 6]], &l).unwrap();
    assert_eq!(p.sample(p.duration_s()).q, [1.0; 6]);
    let d = dense(|t| p.sample(t), p.duration_s(), &l);
    assert_within_limits(&d, &l, "repeated waypoints");
}

#[test]
fn cell_limits_and_profile_come_from_the_cell_model() {
    let mut cell = crate::spec::default_cell();
    let l = MotionLimits::of_cell(&cell);
    assert_eq!(l.speed_rad_s, cell.robot.limits.speed_rad_s);
    assert_eq!(l.accel_rad_s2, cell.robot.limits.accel_rad_s2);
    assert_eq!(l.jerk_rad_s3, None);
    cell.motion.jerk_rad_s3 = Some([40.0; 6]);
    assert_eq!(MotionLimits::of_cell(&cell).jerk_rad_s3, Some([40.0; 6]));
    // The cell's profile picks the move type.
    let (a, b) = ([0.0; 6], [0.5; 6]);
    assert!(matches!(
        point_to_point(cell.motion.profile, a, b, &l),
        Trajectory::Ptp(_)
    ));
    cell.motion.profile = MotionProfile::Quintic;
    assert!(matches!(
        point_to_point(cell.motion.profile, a, b, &l),
        Trajectory::Quintic(_)
    ));
}

#[test]
fn a_deviation_tolerance_slows_the_corners_that_cut_too_deep() {
    let l = limits(None);
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let mut slowed = 0;
    for trial in 0..40 {
        let wps = random_path(&mut rng, 3 + trial % 4);
        let free = PathTrajectory::blended(&wps, &l).unwrap();
        let tol: Joints = std::array::from_fn(|i| 0.02 + 0.01 * i as f64);
        let p = PathTrajectory::with_tolerance(&wps, &l, &tol).unwrap();
        let dev = p.max_deviation_rad();
        for i in 0..6 {
            assert!(
                dev[i] <= tol[i] * (1.0 + 1e-9),
                "trial {trial} joint {i}: {} > {}",
                dev[i],
                tol[i]
            );
        }
        // The bound is real: dense samples stay within it of the polyline.
        let scale: Joints = std::array::from_fn(|i| dev[i].max(1e-12));
        for k in 0..=1000 {
            let s = p.sample(p.duration_s() * k as f64 / 1000.0);
            assert!(box_distance_to_polyline(&s.q, &wps, &scale) <= 1.0 + 1e-6);
        }
        let d = dense(|t| p.sample(t), p.duration_s(), &l);
        assert_within_limits(&d, &l, "tolerance path");
        assert_eq!(p.sample(p.duration_s()).q, *wps.last().unwrap());
        // Never slower than stopping with straight moves (both meet the tolerance).
        let stops = PathTrajectory::with_stops(&wps, &l).unwrap();
        let stops_dev = stops.max_deviation_rad();
        if (0..6).all(|i| stops_dev[i] <= tol[i]) {
            assert!(p.duration_s() <= stops.duration_s() + 1e-12);
        }
        let free_dev = free.max_deviation_rad();
        if (0..6).any(|i| free_dev[i] > tol[i]) {
            slowed += 1;
            assert!(p.duration_s() >= free.duration_s() - 1e-12 || !p.is_blended());
        }
    }
    assert!(slowed > 10, "the tolerance binds in {slowed}/40 paths");
    // A tolerance of zero is refused, naming the joint.
    let mut tol = [0.1; 6];
    tol[4] = 0.0;
    assert!(matches!(
        PathTrajectory::with_tolerance(&[[0.0; 6], [1.0; 6], [0.0; 6]], &l, &tol),
        Err(ProfileError::BadLimit {
            joint: 4,
            quantity: "deviation",
            ..
        })
    ));
}

// ---- overlapped (blending by superposition) ----

/// The default cell's lift and transfer (pick → pick approach → red drop, rad, as
/// `verify --format json` reports them on the R-U-N branch, rounded to 1 mrad): a short
/// vertical move into a long base turn.
const LIFT_TRANSFER: [Joints; 3] = [
    [-1.364, -1.752, -1.622, -1.338, -4.712, -1.364],
    [-1.364, -1.728, -1.474, -1.51, -4.712, -1.364],
    [0.183, -1.929, -0.962, -1.821, -4.712, 0.183],
];

#[test]
fn an_overlapped_path_keeps_every_limit_and_beats_stopping() {
    // The default cell's pair, and random three-waypoint paths, with and without jerk
    // limits: sampled densely, every joint's |qd| and |qdd| stay within the limits
    // (and the pieces' own peaks say so), the path ends at rest exactly at its goal,
    // and it is faster than stopping at the middle waypoint by the overlap.
    let mut paths = vec![LIFT_TRANSFER.to_vec()];
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for _ in 0..12 {
        paths.push(
            (0..3)
                .map(|_| std::array::from_fn(|_| rng.random_range(-1.5..1.5)))
                .collect(),
        );
    }
    let mut overlapped = 0;
    for jerk in [None, Some(40.0)] {
        let l = limits(jerk);
        for (n, w) in paths.iter().enumerate() {
            let p = PathTrajectory::overlapped(w, &l, &[f64::INFINITY]).unwrap();
            let stops = PathTrajectory::with_stops(w, &l).unwrap();
            let tau = p.overlaps_s()[0];
            assert!(
                (p.duration_s() - (stops.duration_s() - tau)).abs() < 1e-9,
                "path {n}: {} vs {} − {tau}",
                p.duration_s(),
                stops.duration_s()
            );
            if tau > 0.0 {
                overlapped += 1;
                assert!(p.is_blended() && p.duration_s() < stops.duration_s());
            }
            let d = dense(|t| p.sample(t), p.duration_s(), &l);
            assert_within_limits(&d, &l, &format!("path {n}, jerk {jerk:?}"));
            let (v, a) = p.peak_ratios();
            assert!(v <= 1.0 + 1e-9 && a <= 1.0 + 1e-9, "path {n}: {v} {a}");
            if jerk.is_some() {
                assert!(p.peak_jerk_ratio().unwrap() <= 1.0 + 1e-9);
            }
            let end = p.sample(p.duration_s());
            assert_eq!(end.q, w[2]);
            // The deviation bound holds: every sample within it of the polyline's
            // middle waypoint during the overlap.
            let dev = p.max_deviation_rad();
            let t1 = PtpMove::new(w[0], w[1], &l).duration_s();
            for k in 0..=50 {
                let t = t1 - tau + tau * k as f64 / 50.0;
                let q = p.sample(t).q;
                for i in 0..6 {
                    assert!(
                        (q[i] - w[1][i]).abs() <= dev[i] + 1e-9,
                        "path {n} joint {i}"
                    );
                }
            }
        }
    }
    // Many pairs overlap at all; a joint that decelerates at its limit in the first
    // move while the second accelerates it the other way rules any overlap out (9 of
    // these 26 overlap).
    assert!(overlapped >= 6, "{overlapped} of {}", 2 * paths.len());
}

#[test]
fn the_default_lift_blends_into_the_transfer() {
    // Capped at half the lift (the cell's rule), the overlap reaches the cap: the
    // lift's joints decelerate while the transfer's accelerate the same way.
    let l = limits(None);
    let lift_s = PtpMove::new(LIFT_TRANSFER[0], LIFT_TRANSFER[1], &l).duration_s();
    let cap = 0.5 * lift_s;
    let p = PathTrajectory::overlapped(&LIFT_TRANSFER, &l, &[cap]).unwrap();
    let tau = p.overlaps_s()[0];
    assert!(tau > 0.5 * cap && tau <= cap + 1e-12, "{tau} of {cap}");
    let stops = PathTrajectory::with_stops(&LIFT_TRANSFER, &l).unwrap();
    assert!(p.duration_s() <= stops.duration_s() - 0.5 * cap);
}

#[test]
fn a_zero_cap_is_the_stop_and_go_path() {
    let l = limits(None);
    let p = PathTrajectory::overlapped(&LIFT_TRANSFER, &l, &[0.0]).unwrap();
    let stops = PathTrajectory::with_stops(&LIFT_TRANSFER, &l).unwrap();
    assert_eq!(p.overlaps_s(), &[0.0]);
    assert!(!p.is_blended());
    assert!((p.duration_s() - stops.duration_s()).abs() < 1e-12);
    for k in 0..=40 {
        let t = stops.duration_s() * k as f64 / 40.0;
        let (a, b) = (p.sample(t), stops.sample(t));
        for i in 0..6 {
            assert!((a.q[i] - b.q[i]).abs() < 1e-12 && (a.qd[i] - b.qd[i]).abs() < 1e-12);
        }
    }
}
