//! The reachability map: for every voxel centre, which tool orientations the robot can
//! take there with at least one IK solution inside the joint limits and free of
//! collision (the reachability index of Zacharias et al., as ROS reuleaux defines it).

use rayon::prelude::*;

use super::grid::VoxelGrid;
use crate::collision::{CollisionModel, Scratch};
use crate::kinematics::{ArmIk, Branch, jacobian_tcp, limit_equivalents, manipulability};
use crate::math::{Iso3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use crate::text::fmt_f;

/// A task's orientations: the tool axis (TCP z) within `half_angle_rad` of a world
/// axis, any roll about it.
///
/// Sampling (deterministic, `directions × rolls` orientations): the cone's axis itself
/// first, then `directions − 1` directions of a spherical Fibonacci cap (equal-area:
/// `cos θᵢ = 1 − (1 − cos α)(i + ½)/(directions − 1)`, `φᵢ = i·golden angle`), so the
/// samples are uniform over the cone's solid angle. For each direction `d`, the TCP
/// frame is `rotation_between(axis, d) · R(spin, yaw) · frame`, yaw at `rolls` even
/// steps over a full turn about the unsigned world axis `spin`, and `frame` the TCP
/// frame whose z is the axis (for `tool-down`, the cell's tool-down orientation: the
/// axis samples are then bit-for-bit the orientations of the map's tool-down flag). A
/// half-angle of 0 keeps the axis only (`rolls` orientations).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    /// Cone axis (unit, world).
    pub axis_world: Vector3<f64>,
    /// Half-angle (rad), 0 … π.
    pub half_angle_rad: f64,
    /// `world_from_tcp` rotation of the axis direction at yaw 0.
    pub frame: UnitQuaternion<f64>,
    /// Unsigned world axis the yaw turns about (parallel to `axis_world`).
    pub spin_world: Vector3<f64>,
}

impl Cone {
    /// The tool pointing down within `half_angle_rad`, yaw about the world vertical;
    /// `world_from_tcp_down` is the cell's tool-down orientation (its z is world −z).
    pub fn tool_down(half_angle_rad: f64, world_from_tcp_down: &UnitQuaternion<f64>) -> Self {
        Self {
            axis_world: world_from_tcp_down * Vector3::z(),
            half_angle_rad,
            frame: *world_from_tcp_down,
            spin_world: Vector3::z(),
        }
    }

    /// The tool axis within `half_angle_rad` of the world axis `axis` (0 = x, 1 = y,
    /// 2 = z), its positive (`negative == false`) or negative direction.
    pub fn about_axis(axis: usize, negative: bool, half_angle_rad: f64) -> Self {
        let mut spin = Vector3::zeros();
        spin[axis.min(2)] = 1.0;
        let a = if negative { -spin } else { spin };
        Self {
            axis_world: a,
            half_angle_rad,
            frame: frame_with_z(&a),
            spin_world: spin,
        }
    }
}

/// How orientations are sampled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrientationSet {
    /// Approach directions (the TCP z axis), spread evenly over the sphere (Fibonacci
    /// lattice), or over the cone of `cone`.
    pub directions: usize,
    /// Roll angles about each approach direction, evenly over a full turn.
    pub rolls: usize,
    /// `None`: any orientation (the whole sphere); `Some`: a task cone.
    pub cone: Option<Cone>,
}

impl OrientationSet {
    /// Any orientation: `directions` over the sphere × `rolls`.
    pub fn sphere(directions: usize, rolls: usize) -> Self {
        Self {
            directions,
            rolls,
            cone: None,
        }
    }

    /// A one-line description: "any orientation: 50 directions × 2 rolls", or the cone.
    pub fn describe(&self) -> String {
        match &self.cone {
            None => format!(
                "any orientation: {} directions × {} rolls",
                self.directions, self.rolls
            ),
            Some(c) => {
                let a = c.axis_world;
                let name = ["x", "y", "z"]
                    .iter()
                    .enumerate()
                    .find(|(i, _)| a[*i].abs() > 0.5)
                    .map(|(i, n)| format!("{}{n}", if a[i] < 0.0 { "−" } else { "+" }))
                    .unwrap_or_default();
                let deg = c.half_angle_rad.to_degrees();
                if c.half_angle_rad == 0.0 {
                    format!("tool axis along world {name}: {} rolls", self.rolls)
                } else {
                    format!(
                        "tool axis within {}° of world {name}: {} directions × {} rolls",
                        fmt_f(deg, 1),
                        self.directions,
                        self.rolls
                    )
                }
            }
        }
    }

    /// Total orientations tried per voxel.
    pub fn count(&self) -> usize {
        match self.cone {
            Some(c) if c.half_angle_rad == 0.0 => self.rolls,
            _ => self.directions * self.rolls,
        }
    }

    /// The orientations, `world_from_tcp` rotations, in a fixed order.
    pub fn rotations(&self) -> Vec<UnitQuaternion<f64>> {
        let mut out = Vec::with_capacity(self.count());
        if let Some(cone) = &self.cone {
            let yaws = |out: &mut Vec<UnitQuaternion<f64>>, tilt: Option<UnitQuaternion<f64>>| {
                for r in 0..self.rolls {
                    let yaw = std::f64::consts::TAU * r as f64 / self.rolls as f64;
                    let spun = UnitQuaternion::from_axis_angle(
                        &nalgebra::Unit::new_unchecked(cone.spin_world),
                        yaw,
                    ) * cone.frame;
                    out.push(match tilt {
                        Some(t) => t * spun,
                        None => spun,
                    });
                }
            };
            yaws(&mut out, None);
            if cone.half_angle_rad > 0.0 {
                let pole = frame_with_z(&cone.axis_world);
                for d in fibonacci_cap(self.directions.saturating_sub(1), cone.half_angle_rad) {
                    let d_world = pole * d;
                    let tilt = UnitQuaternion::rotation_between(&cone.axis_world, &d_world)
                        .unwrap_or_else(UnitQuaternion::identity);
                    yaws(&mut out, Some(tilt));
                }
            }
            return out;
        }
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

/// `n` unit vectors evenly spread (equal area) over the cap of half-angle
/// `half_angle_rad` about +z, the pole itself excluded.
pub fn fibonacci_cap(n: usize, half_angle_rad: f64) -> Vec<Vector3<f64>> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let h = 1.0 - half_angle_rad.cos();
    (0..n)
        .map(|i| {
            let z = 1.0 - h * (i as f64 + 0.5) / n as f64;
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
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VoxelReach {
    /// Reachable orientations / tried (0 … 1).
    pub reach_index: f32,
    /// Best Yoshikawa manipulability (TCP Jacobian) over the valid solutions.
    pub manipulability: f32,
    /// Bit `b` set when IK branch `b` (see `Branch::index`) serves some orientation.
    pub branches: u8,
    /// The tool-down orientation is reachable at some yaw.
    pub tool_down: bool,
    /// Index of the IK branch of `best_q` (`Branch::index`); `u8::MAX` when the voxel
    /// is unreachable.
    pub best_branch: u8,
    /// The valid configuration with the best manipulability (rad); zeros when
    /// unreachable.
    pub best_q: [f64; 6],
}

impl Default for VoxelReach {
    fn default() -> Self {
        Self {
            reach_index: 0.0,
            manipulability: 0.0,
            branches: 0,
            tool_down: false,
            best_branch: u8::MAX,
            best_q: [0.0; 6],
        }
    }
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
    /// How the arm's branches are named.
    pub branch_style: crate::kinematics::BranchStyle,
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
    let radius = robot.max_reach_m(flange_from_tcp);
    let shoulder = robot.world_from_base * Point3::from(robot.shoulder_base_m());
    let mut lo = shoulder - Vector3::repeat(radius);
    let hi = shoulder + Vector3::repeat(radius);
    if let Some(z) = floor_z_m {
        lo.z = lo.z.max(z);
    }
    VoxelGrid::covering(lo, hi, voxel_m)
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
    let ik = ArmIk::new(robot)?;
    let rotations = orientations.rotations();
    let down = orientations.tool_down(world_from_tcp_down);
    let base_from_world = robot.world_from_base.inverse();
    let shoulder = robot.world_from_base * Point3::from(robot.shoulder_base_m());
    let radius = robot.max_reach_m(flange_from_tcp);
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
            let mut v = VoxelReach::default();
            let mut best = -1.0f64;
            // One orientation: returns (reachable, branch bits); with `want_all`, every
            // valid solution competes for the voxel's best manipulability.
            let mut try_rot = |rot: &UnitQuaternion<f64>,
                               want_all: bool,
                               v: &mut VoxelReach,
                               best: &mut f64|
             -> (bool, u8) {
                let world_from_tcp = Iso3::from_parts(Translation3::from(c.coords), *rot);
                let base_from_flange = base_from_world * world_from_tcp * tcp_from_flange;
                let sols = ik.solve(&base_from_flange, 0.0);
                let (mut ok, mut bits) = (false, 0u8);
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
                    let m = manipulability(&jacobian_tcp(robot, &q, flange_from_tcp));
                    if m > *best {
                        *best = m;
                        v.best_q = q;
                        v.best_branch = s.branch.index() as u8;
                    }
                }
                (ok, bits)
            };
            let mut reached = 0usize;
            for rot in &rotations {
                let (ok, bits) = try_rot(rot, true, &mut v, &mut best);
                if ok {
                    reached += 1;
                    v.branches |= bits;
                }
            }
            let mut scratch_best = best;
            let mut scratch_v = v;
            v.tool_down = down
                .iter()
                .any(|rot| try_rot(rot, false, &mut scratch_v, &mut scratch_best).0);
            v.reach_index = (reached as f64 / rotations.len().max(1) as f64) as f32;
            v.manipulability = best.max(0.0) as f32;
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
        branch_style: ik.branch_style(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cone_samples_are_inside_the_cone_and_equal_area() {
        let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        for (cone, axis) in [
            (Cone::tool_down(15f64.to_radians(), &down), -Vector3::z()),
            (Cone::about_axis(0, false, 10f64.to_radians()), Vector3::x()),
            (Cone::about_axis(1, true, 40f64.to_radians()), -Vector3::y()),
        ] {
            let set = OrientationSet {
                directions: 400,
                rolls: 3,
                cone: Some(cone),
            };
            let rots = set.rotations();
            assert_eq!(rots.len(), set.count());
            assert_eq!(rots.len(), 1200);
            let cos_a = cone.half_angle_rad.cos();
            let mut sum_cos = 0.0;
            for r in &rots {
                let c = (r * Vector3::z()).dot(&axis);
                assert!(c >= cos_a - 1e-12, "{c} vs {cos_a}");
                sum_cos += c;
            }
            // Uniform over the cap's area: E[cos θ] = (1 + cos α) / 2.
            let mean = sum_cos / rots.len() as f64;
            assert!(
                (mean - 0.5 * (1.0 + cos_a)).abs() < 2e-3 * (1.0 - cos_a) + 1e-12,
                "mean cos {mean}"
            );
            // The first `rolls` are the axis itself.
            for r in &rots[..3] {
                assert!(((r * Vector3::z()).dot(&axis) - 1.0).abs() < 1e-12);
            }
        }
        // The tool-down axis samples are the tool-down flag's orientations, bit for bit.
        let set = OrientationSet {
            directions: 5,
            rolls: 4,
            cone: Some(Cone::tool_down(0.0, &down)),
        };
        assert_eq!(set.rotations(), set.tool_down(&down));
    }
}

/// One CSV row of the reachability map (see [`ReachMap::csv`]).
#[derive(serde::Serialize)]
struct MapRow<'a> {
    x: f64,
    y: f64,
    z: f64,
    reach_index: f32,
    tool_down: u8,
    manipulability: f32,
    branches: String,
    best_branch: Option<&'a str>,
    best_q: [Option<f64>; 6],
}

impl ReachMap {
    /// The map as CSV, one row per voxel:
    /// `x,y,z,reach_index,tool_down,manipulability,branches,best_branch,q1,…,q6`
    /// (voxel centre in world, m; `branches` the IK branches that reach it, `|`-joined);
    /// the last seven give the valid configuration with the best manipulability (rad)
    /// and its IK branch, empty for an unreachable voxel.
    pub fn csv(&self) -> csv::Result<Vec<u8>> {
        let mut w = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(Vec::new());
        w.write_record(
            [
                "x",
                "y",
                "z",
                "reach_index",
                "tool_down",
                "manipulability",
                "branches",
                "best_branch",
            ]
            .into_iter()
            .chain(crate::kinematics::JOINT_COLUMNS),
        )?;
        for (idx, v) in self.voxels.iter().enumerate() {
            let [i, j, k] = self.grid.coords(idx);
            let c = self.grid.center(i, j, k);
            let branches: Vec<&str> = Branch::ALL
                .map(|b| b.with_style(self.branch_style))
                .iter()
                .filter(|b| v.branches & (1 << b.index()) != 0)
                .map(|b| b.label())
                .collect();
            let best = Branch::from_index(usize::from(v.best_branch))
                .map(|b| b.with_style(self.branch_style));
            w.serialize(MapRow {
                x: c.x,
                y: c.y,
                z: c.z,
                reach_index: v.reach_index,
                tool_down: u8::from(v.tool_down),
                manipulability: v.manipulability,
                branches: branches.join("|"),
                best_branch: best.map(Branch::label),
                best_q: std::array::from_fn(|j| best.map(|_| v.best_q[j])),
            })?;
        }
        w.into_inner().map_err(|e| e.into_error().into())
    }
}
