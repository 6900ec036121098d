//! The reachability map: for every voxel centre, which tool orientations the robot can
//! take there with at least one IK solution inside the joint limits and free of
//! collision (the reachability index of Zacharias et al., as ROS reuleaux defines it).

use rayon::prelude::*;

use super::grid::VoxelGrid;
use crate::collision::{CollisionModel, Scratch};
use crate::kinematics::{UrIk, jacobian_tcp, limit_equivalents, manipulability};
use crate::math::{Iso3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// How orientations are sampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OrientationSet {
    /// Approach directions (the TCP z axis), spread evenly over the sphere (Fibonacci
    /// lattice).
    pub directions: usize,
    /// Roll angles about each approach direction, evenly over a full turn.
    pub rolls: usize,
}

impl OrientationSet {
    /// Total orientations tried per voxel.
    pub fn count(&self) -> usize {
        self.directions * self.rolls
    }

    /// The orientations, `world_from_tcp` rotations, in a fixed order.
    pub fn rotations(&self) -> Vec<UnitQuaternion<f64>> {
        let mut out = Vec::with_capacity(self.count());
        for d in fibonacci_sphere(self.directions) {
            for r in 0..self.rolls {
                let roll = std::f64::consts::TAU * r as f64 / self.rolls as f64;
                out.push(
                    frame_with_z(&d) * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), roll),
                );
            }
        }
        out
    }

    /// Tool pointing straight down, at `rolls` yaw angles (the pick-and-drop orientation).
    pub fn tool_down(&self, world_from_tcp_down: &UnitQuaternion<f64>) -> Vec<UnitQuaternion<f64>> {
        (0..self.rolls.max(1))
            .map(|r| {
                let yaw = std::f64::consts::TAU * r as f64 / self.rolls.max(1) as f64;
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw) * world_from_tcp_down
            })
            .collect()
    }
}

/// `n` unit vectors evenly spread over the sphere (golden-angle spiral).
pub fn fibonacci_sphere(n: usize) -> Vec<Vector3<f64>> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * i as f64;
            Vector3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

/// A rotation whose z axis is `z` (unit), x chosen from world x (or y when parallel).
fn frame_with_z(z: &Vector3<f64>) -> UnitQuaternion<f64> {
    let reference = if z.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let x = (reference - z * z.dot(&reference)).normalize();
    let y = z.cross(&x);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_basis_unchecked(&[x, y, *z]))
}

/// Per-voxel result.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VoxelReach {
    /// Reachable orientations / tried (0 … 1).
    pub reach_index: f32,
    /// Best Yoshikawa manipulability (TCP Jacobian) over the valid solutions.
    pub manipulability: f32,
    /// Bit `b` set when IK branch `b` (see `Branch::index`) serves some orientation.
    pub branches: u8,
    /// The tool-down orientation is reachable at some yaw.
    pub tool_down: bool,
}

/// A computed map.
#[derive(Clone, Debug, PartialEq)]
pub struct ReachMap {
    /// The grid.
    pub grid: VoxelGrid,
    /// Orientations tried per voxel.
    pub orientations: OrientationSet,
    /// One entry per voxel, `grid.index` order.
    pub voxels: Vec<VoxelReach>,
    /// IK solutions checked for collision in total.
    pub solutions_checked: u64,
}

impl ReachMap {
    /// Occupancy: voxels with a reachability index above zero.
    pub fn reachable(&self) -> Vec<bool> {
        self.voxels.iter().map(|v| v.reach_index > 0.0).collect()
    }

    /// Occupancy of the voxels one branch reaches.
    pub fn reachable_by_branch(&self, branch: usize) -> Vec<bool> {
        self.voxels
            .iter()
            .map(|v| v.branches & (1 << branch) != 0)
            .collect()
    }

    /// Occupancy of the tool-down region.
    pub fn tool_down(&self) -> Vec<bool> {
        self.voxels.iter().map(|v| v.tool_down).collect()
    }

    /// The entry of the voxel containing `p_world`.
    pub fn at(&self, p_world: &Point3<f64>) -> Option<&VoxelReach> {
        let [i, j, k] = self.grid.voxel_of(p_world)?;
        self.voxels.get(self.grid.index(i, j, k))
    }
}

/// The grid a map covers: a box around the shoulder of half-size the arm's full
/// extension (links + tool), clipped below at the floor.
pub fn map_grid(
    collision: &CollisionModel,
    flange_from_tcp: &Iso3,
    floor_z_m: Option<f64>,
    voxel_m: f64,
) -> VoxelGrid {
    let robot = collision.robot();
    let radius = max_reach_m(robot, flange_from_tcp);
    let shoulder = robot.world_from_base * Point3::from(robot.shoulder_base_m());
    let mut lo = shoulder - Vector3::repeat(radius);
    let hi = shoulder + Vector3::repeat(radius);
    if let Some(z) = floor_z_m {
        lo.z = lo.z.max(z);
    }
    VoxelGrid::covering(lo, hi, voxel_m)
}

/// Farthest the TCP can be from the shoulder (m): every link length plus the tool.
pub fn max_reach_m(robot: &crate::model::RobotModel, flange_from_tcp: &Iso3) -> f64 {
    let [_, a2, a3, d4, d5, d6] = robot.lengths_m();
    a2.abs()
        + a3.abs()
        + (d4 * d4 + (d5.abs() + d6.abs() + flange_from_tcp.translation.vector.norm()).powi(2))
            .sqrt()
}

/// Computes the map. `progress` is called (from worker threads) with the number of
/// voxels finished since the previous call.
pub fn compute_reach_map(
    collision: &CollisionModel,
    flange_from_tcp: &Iso3,
    world_from_tcp_down: &UnitQuaternion<f64>,
    grid: VoxelGrid,
    orientations: OrientationSet,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<ReachMap, crate::kinematics::KinematicsError> {
    let robot = collision.robot();
    let ik = UrIk::new(robot)?;
    let rotations = orientations.rotations();
    let down = orientations.tool_down(world_from_tcp_down);
    let base_from_world = robot.world_from_base.inverse();
    let shoulder = robot.world_from_base * Point3::from(robot.shoulder_base_m());
    let radius = max_reach_m(robot, flange_from_tcp);
    let tcp_from_flange = flange_from_tcp.inverse();
    let limits = robot.limits;
    let results: Vec<(VoxelReach, u64)> = (0..grid.len())
        .into_par_iter()
        .with_min_len(64)
        .map_init(Scratch::default, |scratch, idx| {
            let [i, j, k] = grid.coords(idx);
            let c = grid.center(i, j, k);
            if (c - shoulder).norm() > radius {
                if idx % 64 == 0 {
                    progress(64);
                }
                return (VoxelReach::default(), 0);
            }
            let mut checked = 0u64;
            // One orientation: returns (reachable, best manipulability, branch bits).
            let mut try_rot = |rot: &UnitQuaternion<f64>, want_all: bool| -> (bool, f64, u8) {
                let world_from_tcp = Iso3::from_parts(Translation3::from(c.coords), *rot);
                let base_from_flange = base_from_world * world_from_tcp * tcp_from_flange;
                let sols = ik.solve(&base_from_flange, 0.0);
                let (mut ok, mut best, mut bits) = (false, 0.0f64, 0u8);
                for s in &sols {
                    let Some(q) = limit_equivalents(&s.q, &limits).next() else {
                        continue;
                    };
                    checked += 1;
                    if collision.in_collision(&q, scratch) {
                        continue;
                    }
                    ok = true;
                    bits |= 1 << s.branch.index();
                    if !want_all {
                        break;
                    }
                    best = best.max(manipulability(&jacobian_tcp(robot, &q, flange_from_tcp)));
                }
                (ok, best, bits)
            };
            let mut v = VoxelReach::default();
            let mut reached = 0usize;
            let mut best = 0.0f64;
            for rot in &rotations {
                let (ok, m, bits) = try_rot(rot, true);
                if ok {
                    reached += 1;
                    best = best.max(m);
                    v.branches |= bits;
                }
            }
            v.tool_down = down.iter().any(|rot| try_rot(rot, false).0);
            v.reach_index = (reached as f64 / rotations.len().max(1) as f64) as f32;
            v.manipulability = best as f32;
            if idx % 64 == 0 {
                progress(64);
            }
            (v, checked)
        })
        .collect();
    let solutions_checked = results.iter().map(|r| r.1).sum();
    Ok(ReachMap {
        grid,
        orientations,
        voxels: results.into_iter().map(|r| r.0).collect(),
        solutions_checked,
    })
}
