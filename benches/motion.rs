//! Motion-layer speed on the default (seed) cell.
//!
//! - `planner/wall_detour`: plan the pick-approach → red-drop transfer around the low
//!   guard wall of `tests/motion_planner.rs` (the direct move hits it). Target: median
//!   ≤ 50 ms. It also prints the collision checks the plan used, which with the median
//!   gives [`celldesign::motion::CHECKS_PER_MS`].
//! - `planner/direct`: the same transfer without the wall (one free segment test).
//! - `path/certify_segment`: the full certificate of that transfer.

use std::hint::black_box;

use celldesign::collision::{CollisionModel, Scratch};
use celldesign::kinematics::{UrIk, limit_equivalents};
use celldesign::math::{Iso3, Joints, Vector3};
use celldesign::model::{Cell, Obstacle, ObstacleShape};
use celldesign::motion::{
    PlanBudget, PlanOutcome, PlanRequest, certify_segment, lever_arms_m, plan, plan_with_stats,
};
use celldesign::spec::default_cell;
use criterion::{Criterion, criterion_group, criterion_main};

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

fn bench(c: &mut Criterion) {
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

criterion_group!(benches, bench);
criterion_main!(benches);
