//! Motion-layer benchmarks on the default (seed) cell, seeded inputs. Targets (issue 9):
//! a 6-joint time-optimal move ≤ 5 µs; a detour plan around the test wall ≤ 50 ms median.
//!
//! - `profile/ptp_build`: `PtpMove::new` for a random UR10 move (±π per joint), default
//!   cell limits, acceleration-limited.
//! - `profile/ptp_build_jerk`: the same with a 40 rad/s³ jerk limit (7-segment).
//! - `profile/ptp_build_sample`: build + one sample at mid-move.
//! - `profile/ptp_sample`: one sample of a built move.
//! - `profile/ptp_max_deviation_bent`: the exact deviation bound of a move that is not
//!   straight (time-synchronised).
//! - `profile/path_blended_6wp`: LSPB timing of a 6-waypoint path (allocates; also
//!   times the stop-at-every-waypoint alternative it compares against).
//! - `planner/wall_detour`: plan the pick-approach → red-drop transfer around the low
//!   guard wall of `tests/motion_planner.rs` (the direct move hits it). It also prints
//!   the collision checks the plan used, which with the median gives
//!   [`celldesign::motion::CHECKS_PER_MS`].
//! - `planner/direct`: the same transfer without the wall (one free segment test).
//! - `path/certify_segment`: the full certificate of that transfer.
//! - `verify/evaluate_default_cell`: `verify --no-sim` on the default cell through the
//!   library (target ≤ 2 s); `verify/cycle_plan_default_cell`: the certified cycle alone.

use std::hint::black_box;

use celldesign::collision::{CollisionModel, Scratch};
use celldesign::kinematics::{UrIk, limit_equivalents};
use celldesign::math::{Iso3, Joints, Vector3};
use celldesign::model::{Cell, Obstacle, ObstacleShape};
use celldesign::motion::{
    MotionLimits, PathTrajectory, PlanBudget, PlanOutcome, PlanRequest, PtpMove, certify_segment,
    lever_arms_m, plan, plan_with_stats,
};
use celldesign::spec::default_cell;
use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const N: usize = 256;

fn moves(seed: u64) -> Vec<(Joints, Joints)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut q =
        || std::array::from_fn(|_| rng.random_range(-std::f64::consts::PI..std::f64::consts::PI));
    (0..N).map(|_| (q(), q())).collect()
}

fn limits(jerk: Option<f64>) -> MotionLimits {
    let d = |deg: f64| deg.to_radians();
    MotionLimits {
        speed_rad_s: [d(120.0), d(120.0), d(180.0), d(180.0), d(180.0), d(180.0)],
        accel_rad_s2: [d(229.0); 6],
        jerk_rad_s3: jerk.map(|j| [j; 6]),
    }
}

fn bench_profile(c: &mut Criterion) {
    let mv = moves(1);
    let l = limits(None);
    let lj = limits(Some(40.0));
    let mut i = 0;
    c.bench_function("profile/ptp_build", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            black_box(PtpMove::new(black_box(mv[i].0), black_box(mv[i].1), &l))
        })
    });
    c.bench_function("profile/ptp_build_jerk", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            black_box(PtpMove::new(black_box(mv[i].0), black_box(mv[i].1), &lj))
        })
    });
    c.bench_function("profile/ptp_build_sample", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            let m = PtpMove::new(black_box(mv[i].0), black_box(mv[i].1), &l);
            black_box(m.sample(0.5 * m.duration_s()))
        })
    });
    let built: Vec<PtpMove> = mv.iter().map(|(a, b)| PtpMove::new(*a, *b, &l)).collect();
    c.bench_function("profile/ptp_sample", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            let m = &built[i];
            black_box(m.sample(black_box(0.37 * m.duration_s())))
        })
    });
    let bent: Vec<PtpMove> = built.iter().filter(|m| !m.is_straight()).copied().collect();
    let mut j = 0;
    c.bench_function("profile/ptp_max_deviation_bent", |b| {
        b.iter(|| {
            j = (j + 1) % bent.len();
            black_box(black_box(&bent[j]).max_deviation_rad())
        })
    });
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let paths: Vec<Vec<Joints>> = (0..16)
        .map(|_| {
            (0..6)
                .map(|_| std::array::from_fn(|_| rng.random_range(-2.0..2.0)))
                .collect()
        })
        .collect();
    c.bench_function("profile/path_blended_6wp", |b| {
        b.iter(|| {
            i = (i + 1) % paths.len();
            black_box(PathTrajectory::new(black_box(&paths[i]), &l).unwrap())
        })
    });
}

/// The R-U-N configuration nearest home for a TCP pose (as the tests do).
fn solve(cell: &Cell, world_from_tcp: &Iso3) -> Joints {
    let ik = UrIk::new(&cell.robot).expect("UR10");
    let home = cell.targets.home;
    let sols = ik.solve_tcp(
        &(cell.robot.world_from_base.inverse() * world_from_tcp),
        &cell.tool.flange_from_tcp,
        home[5],
    );
    let s = sols
        .iter()
        .find(|s| s.branch.label() == "R-U-N")
        .expect("R-U-N");
    let d = |q: &Joints| (0..6).map(|i| (q[i] - home[i]).abs()).fold(0.0, f64::max);
    limit_equivalents(&s.q, &cell.robot.limits)
        .min_by(|a, b| d(a).total_cmp(&d(b)))
        .expect("in limits")
}

fn guard_wall() -> Obstacle {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    Obstacle {
        id: "guard_wall".into(),
        world_from_obstacle: Iso3::new(
            Vector3::new(0.8 * h, -0.8 * h, 0.325),
            Vector3::z() * -std::f64::consts::FRAC_PI_4,
        ),
        shape: ObstacleShape::Box {
            half_extents_m: Vector3::new(0.35, 0.02, 0.325),
        },
    }
}

fn bench_planner(c: &mut Criterion) {
    let cell = default_cell();
    let free = CollisionModel::new(&cell).expect("default cell");
    let walled = free.with_extra_obstacle(&guard_wall()).expect("wall");
    let lever = lever_arms_m(&walled);
    let pick = cell.pick_pose_world();
    let approach = Iso3::from_parts(
        (pick.translation.vector + Vector3::z() * cell.targets.approach_height_m).into(),
        pick.rotation,
    );
    let a = solve(&cell, &approach);
    let b = solve(&cell, &cell.drop_pose_world(&cell.bins[0]));
    let t = &cell.thresholds;
    let req = |col| PlanRequest {
        col,
        lever_m: &lever,
        limits: &cell.robot.limits,
        start: a,
        goal: b,
        clearance_m: t.clearance_m.max(t.self_clearance_m),
        step_m: t.path_check_step_m,
        budget: PlanBudget::default(),
        seed: 1,
    };
    let mut s = Scratch::default();
    let wall_req = req(&walled);
    let (out, stats) = plan_with_stats(&wall_req, &mut s);
    assert!(matches!(out, PlanOutcome::Planned { .. }), "{out:?}");
    eprintln!(
        "planner/wall_detour: {} checks, {:.2} ms once ({:.0} checks/ms)",
        stats.checks,
        stats.wall_ms,
        stats.checks as f64 / stats.wall_ms
    );
    let mut g = c.benchmark_group("planner");
    g.bench_function("wall_detour", |bch| {
        bch.iter(|| black_box(plan(black_box(&wall_req), &mut s)))
    });
    let free_req = req(&free);
    g.bench_function("direct", |bch| {
        bch.iter(|| black_box(plan(black_box(&free_req), &mut s)))
    });
    g.finish();
    let mut g = c.benchmark_group("path");
    g.bench_function("certify_segment", |bch| {
        bch.iter(|| {
            black_box(certify_segment(
                &free,
                &lever,
                black_box(&a),
                &b,
                t.clearance_m,
                t.self_clearance_m,
                t.path_check_step_m,
                &mut s,
            ))
        })
    });
    g.finish();
}

/// `verify --no-sim` on the default cell, through the library: every geometric check,
/// the configuration choice, and the certified cycle (target ≤ 2 s). Also the cycle
/// plan alone (configuration choice, moves, certification).
fn bench_verify(c: &mut Criterion) {
    let cell = default_cell();
    let mut g = c.benchmark_group("verify");
    g.sample_size(10);
    g.bench_function("evaluate_default_cell", |b| {
        b.iter(|| celldesign::verify::evaluate(black_box(&cell), false).unwrap())
    });
    let ik = celldesign::motion::CellIk::new(&cell).unwrap();
    g.bench_function("cycle_plan_default_cell", |b| {
        b.iter(|| {
            let mut scratch = celldesign::collision::Scratch::default();
            celldesign::motion::CyclePlan::for_cell(black_box(&ik), &mut scratch)
        })
    });
    g.finish();
}

criterion_group!(benches, bench_profile, bench_planner, bench_verify);
criterion_main!(benches);
