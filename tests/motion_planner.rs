//! The joint-space planner (`celldesign::motion::planner`) and the path certificates
//! (`celldesign::motion::path`) on the default cell with obstacles added in code.

use celldesign::collision::{CollisionModel, Scratch};
use celldesign::kinematics::{UrIk, limit_equivalents};
use celldesign::math::{Iso3, Joints, Vector3};
use celldesign::model::{Cell, Obstacle, ObstacleShape};
use celldesign::motion::{
    PlanBudget, PlanOutcome, PlanRequest, certify_segment, lever_arms_m, plan, segment_free,
};
use celldesign::spec::default_cell;

/// The cycle's configurations on the cell's branch (R-U-N), each the in-limit
/// equivalent nearest home: the pick approach and per bin (red, blue, green) the drop.
struct Configs {
    pick_approach: Joints,
    drops: Vec<Joints>,
}

fn configs(cell: &Cell) -> Configs {
    let ik = UrIk::new(&cell.robot).unwrap();
    let base_from_world = cell.robot.world_from_base.inverse();
    let home = cell.targets.home;
    let solve = |world_from_tcp: &Iso3| -> Joints {
        let sols = ik.solve_tcp(
            &(base_from_world * world_from_tcp),
            &cell.tool.flange_from_tcp,
            home[5],
        );
        let s = sols
            .iter()
            .find(|s| s.branch.label() == "R-U-N")
            .expect("R-U-N solution");
        limit_equivalents(&s.q, &cell.robot.limits)
            .min_by(|a, b| dist(a, &home).total_cmp(&dist(b, &home)))
            .unwrap()
    };
    let pick = cell.pick_pose_world();
    let approach = Iso3::from_parts(
        (pick.translation.vector + Vector3::z() * cell.targets.approach_height_m).into(),
        pick.rotation,
    );
    Configs {
        pick_approach: solve(&approach),
        drops: cell
            .bins
            .iter()
            .map(|b| solve(&cell.drop_pose_world(b)))
            .collect(),
    }
}

fn dist(a: &Joints, b: &Joints) -> f64 {
    (0..6).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

fn boxed(id: &str, center: [f64; 3], yaw_rad: f64, size_m: [f64; 3]) -> Obstacle {
    Obstacle {
        id: id.into(),
        world_from_obstacle: Iso3::new(
            Vector3::new(center[0], center[1], center[2]),
            Vector3::z() * yaw_rad,
        ),
        shape: ObstacleShape::Box {
            half_extents_m: Vector3::new(size_m[0], size_m[1], size_m[2]) * 0.5,
        },
    }
}

/// A low guard wall across the pick-approach → red-drop transfer, radial at azimuth
/// −45°, 0.65 m high: the gripper (TCP at 0.58 m there) hits it on the direct move, and
/// the arm can go over it.
fn guard_wall() -> Obstacle {
    let r_m = 0.8;
    let (c, s) = (std::f64::consts::FRAC_1_SQRT_2, -std::f64::consts::FRAC_1_SQRT_2);
    boxed(
        "guard_wall",
        [r_m * c, r_m * s, 0.325],
        -std::f64::consts::FRAC_PI_4,
        [0.7, 0.04, 0.65],
    )
}

/// A short pole (0.7 m, radius 0.05 m) under the pick-approach → blue-drop transfer, at
/// (0.62, 0.62), three quarters of the way.
fn pole() -> Obstacle {
    Obstacle {
        id: "pole".into(),
        world_from_obstacle: Iso3::translation(0.62, 0.62, 0.35),
        shape: ObstacleShape::Cylinder {
            radius_m: 0.05,
            half_height_m: 0.35,
        },
    }
}

struct Fixture {
    cell: Cell,
    col: CollisionModel,
    lever: [f64; 6],
    configs: Configs,
}

fn fixture(extra: &[Obstacle]) -> Fixture {
    let cell = default_cell();
    let mut col = CollisionModel::new(&cell).unwrap();
    for o in extra {
        col = col.with_extra_obstacle(o).unwrap();
    }
    let lever = lever_arms_m(&col);
    let configs = configs(&cell);
    Fixture {
        cell,
        col,
        lever,
        configs,
    }
}

impl Fixture {
    fn request(&self, start: Joints, goal: Joints, budget_ms: f64, seed: u64) -> PlanRequest<'_> {
        let t = &self.cell.thresholds;
        PlanRequest {
            col: &self.col,
            lever_m: &self.lever,
            limits: &self.cell.robot.limits,
            start,
            goal,
            clearance_m: t.clearance_m.max(t.self_clearance_m),
            step_m: t.path_check_step_m,
            budget: PlanBudget { budget_ms },
            seed,
        }
    }

    fn body_id(&self, b: usize) -> &str {
        &self.col.bodies()[b].id
    }
}

/// Every edge certified at the planner's step with the cell's thresholds, and again
/// 10× finer: no contact and clearance at least what the coarse certificate guarantees
/// between its checks (the threshold less half its step). Returns the smallest
/// clearance seen densely.
fn recheck(f: &Fixture, waypoints: &[Joints]) -> f64 {
    let t = &f.cell.thresholds;
    let mut scratch = Scratch::default();
    let mut min_m = f64::INFINITY;
    for (k, w) in waypoints.windows(2).enumerate() {
        let coarse = certify_segment(
            &f.col,
            &f.lever,
            &w[0],
            &w[1],
            t.clearance_m,
            t.self_clearance_m,
            t.path_check_step_m,
            &mut scratch,
        );
        assert!(coarse.passes(), "edge {k}: {}", coarse.describe(&f.col));
        let dense = certify_segment(
            &f.col,
            &f.lever,
            &w[0],
            &w[1],
            0.0,
            0.0,
            t.path_check_step_m / 10.0,
            &mut scratch,
        );
        assert!(dense.first_contact.is_none(), "edge {k}: {}", dense.describe(&f.col));
        assert!(dense.checks - 1 >= 10 * (coarse.checks - 2), "{} {}", dense.checks, coarse.checks);
        // The planner kept every check of its edges above max(clearance, self-clearance,
        // step/2); between checks no point moved more than half a step from one of them.
        let margin_m = t.clearance_m.max(t.self_clearance_m).max(0.5 * t.path_check_step_m);
        let floor_m = margin_m - 0.5 * coarse.step_bound_m;
        let c = dense.min_clearance.unwrap().pair.clearance_m;
        let s = dense.min_self_clearance.unwrap().pair.clearance_m;
        assert!(c >= floor_m, "edge {k}: clearance {c} < {floor_m}");
        assert!(s >= floor_m, "edge {k}: self-clearance {s} < {floor_m}");
        min_m = min_m.min(c);
    }
    min_m
}

fn within_limits(f: &Fixture, waypoints: &[Joints]) -> bool {
    waypoints.iter().all(|q| f.cell.robot.limits.contains(q))
}

#[test]
fn planner_goes_over_a_low_guard_wall_and_every_edge_rechecks_densely() {
    let f = fixture(&[guard_wall()]);
    let (a, b) = (f.configs.pick_approach, f.configs.drops[0]);
    let mut scratch = Scratch::default();
    // Without the wall the transfer is direct.
    let free = fixture(&[]);
    assert_eq!(plan(&free.request(a, b, 200.0, 1), &mut scratch), PlanOutcome::Direct);
    let out = plan(&f.request(a, b, 200.0, 1), &mut scratch);
    let PlanOutcome::Planned {
        waypoints,
        avoided,
        iterations,
        checks,
        length_rad,
        direct_length_rad,
        direct,
    } = out
    else {
        panic!("{out:?}");
    };
    // The direct segment hits the wall, and only the wall is named.
    assert!(direct.first_contact.is_some(), "{}", direct.describe(&f.col));
    let names: Vec<&str> = avoided.iter().map(|&b| f.body_id(b)).collect();
    assert!(names.iter().all(|n| n.contains("guard_wall")) && !names.is_empty(), "{names:?}");
    assert_eq!(waypoints.first(), Some(&a));
    assert_eq!(waypoints.last(), Some(&b));
    assert!(waypoints.len() >= 3, "{}", waypoints.len());
    assert!(within_limits(&f, &waypoints));
    let min_m = recheck(&f, &waypoints);
    // A detour, not a tour of the cell: longer than direct, but not by much.
    assert!(length_rad > direct_length_rad, "{length_rad} vs {direct_length_rad}");
    assert!(length_rad < 2.5 * direct_length_rad, "{length_rad} vs {direct_length_rad}");
    assert!(checks <= PlanBudget { budget_ms: 200.0 }.checks() * 5 / 4);
    println!(
        "wall: {} waypoints, {iterations} iterations, {checks} checks, length {length_rad:.3} rad vs direct {direct_length_rad:.3}, dense min clearance {min_m:.4} m",
        waypoints.len()
    );
}
