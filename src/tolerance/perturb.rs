//! The parts an installation error displaces, their σ, and one sample's displaced cell.
//!
//! Every part gets a planar offset `(dx, dy)` in the world floor plane (Gaussian, σ per
//! axis, truncated at 3σ by rejection) and a yaw about its own vertical axis (Gaussian, σ,
//! truncated at 3σ); the TCP gets an offset along the three flange axes instead (σ = half
//! the position σ unless `[tolerance.tcp]` says otherwise) and no yaw. The yaw pivots:
//!
//! | part | moved | yaw pivot |
//! |---|---|---|
//! | robot base | `world_from_base` | the base origin (its z axis) |
//! | conveyor | `world_from_conveyor`; the pick point (stop sensor) moves with it | the belt's midpoint |
//! | camera | the camera and its mount together | the mount's centre (the camera when there is no mount) |
//! | bin | `world_from_bin` | the bin's origin (floor centre) |
//! | obstacle | `world_from_obstacle` | its origin |
//!
//! The random numbers of sample `i` come from ChaCha8 seeded with the run's seed on
//! stream `i`, drawn in part order (robot, TCP, conveyor, camera, bins, obstacles), each
//! part `dx, dy, yaw` (TCP: `dx, dy, dz`): a sample is a pure function of
//! (cell, seed, i), whatever the thread count or shard.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::math::{Iso3, Point3, Translation3, UnitQuaternion, Vector3};
use crate::model::{Cell, FixtureTolerance};

/// Which part of the cell an installation error displaces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Part {
    /// The robot base.
    Robot,
    /// The TCP offset (flange → TCP).
    Tcp,
    /// The conveyor, and with it the pick point.
    Conveyor,
    /// The camera and its mount.
    Camera,
    /// A bin, by index in [`Cell::bins`].
    Bin(usize),
    /// An obstacle, by index in [`Cell::obstacles`].
    Obstacle(usize),
}

impl Part {
    /// Every part of a cell, in draw order.
    pub fn all(cell: &Cell) -> Vec<Part> {
        let mut v = vec![Part::Robot, Part::Tcp, Part::Conveyor, Part::Camera];
        v.extend((0..cell.bins.len()).map(Part::Bin));
        v.extend((0..cell.obstacles.len()).map(Part::Obstacle));
        v
    }

    /// Stable key for reports: `robot`, `tcp`, `conveyor`, `camera`, `bin:<id>`,
    /// `obstacle:<id>`.
    pub fn key(self, cell: &Cell) -> String {
        match self {
            Part::Robot => "robot".into(),
            Part::Tcp => "tcp".into(),
            Part::Conveyor => "conveyor".into(),
            Part::Camera => "camera".into(),
            Part::Bin(i) => format!("bin:{}", cell.bins[i].id),
            Part::Obstacle(i) => format!("obstacle:{}", cell.obstacles[i].id),
        }
    }

    /// How messages name it: `the robot base`, `bin 'red'`.
    pub fn noun(self, cell: &Cell) -> String {
        match self {
            Part::Robot => "the robot base".into(),
            Part::Tcp => "the TCP offset".into(),
            Part::Conveyor => "the conveyor".into(),
            Part::Camera => "the camera and its mount".into(),
            Part::Bin(i) => format!("bin '{}'", cell.bins[i].id),
            Part::Obstacle(i) => format!("obstacle '{}'", cell.obstacles[i].id),
        }
    }

    /// The `[tolerance]` override of this part.
    fn overrides(self, cell: &Cell) -> FixtureTolerance {
        let t = &cell.tolerance;
        match self {
            Part::Robot => t.robot,
            Part::Tcp => t.tcp,
            Part::Conveyor => t.conveyor,
            Part::Camera => t.camera,
            Part::Bin(i) => t.bins.get(i).copied().unwrap_or_default(),
            Part::Obstacle(i) => t.obstacles.get(i).copied().unwrap_or_default(),
        }
    }

    /// σ of this part: `(position_m, yaw_rad)`, from `[tolerance]` or the run's values
    /// (the TCP: half the position σ, no yaw).
    pub fn sigma(self, cell: &Cell, position_m: f64, angle_rad: f64) -> (f64, f64) {
        let o = self.overrides(cell);
        match self {
            Part::Tcp => (o.position_m.unwrap_or(0.5 * position_m), 0.0),
            _ => (
                o.position_m.unwrap_or(position_m),
                o.yaw_rad.unwrap_or(angle_rad),
            ),
        }
    }

    /// A reference point in the world floor plane (for "toward the robot").
    pub fn anchor_xy(self, cell: &Cell) -> [f64; 2] {
        let p: Point3<f64> = match self {
            Part::Robot | Part::Tcp => cell.robot.world_from_base.translation.vector.into(),
            Part::Conveyor => cell.conveyor.stop_point_world(),
            Part::Camera => camera_pivot(cell),
            Part::Bin(i) => cell.bins[i].drop_point_world(),
            Part::Obstacle(i) => cell.obstacles[i]
                .world_from_obstacle
                .translation
                .vector
                .into(),
        };
        [p.x, p.y]
    }
}

fn camera_pivot(cell: &Cell) -> Point3<f64> {
    cell.camera
        .mount
        .as_ref()
        .map_or(cell.camera.world_from_camera.translation.vector, |m| {
            m.world_from_box.translation.vector
        })
        .into()
}

/// A rigid floor-plane motion: yaw `yaw_rad` about the vertical through `pivot_world`,
/// then a translation by `(dx_m, dy_m)`; as `world_new_from_world_old`.
pub fn planar_motion(pivot_world: &Point3<f64>, dx_m: f64, dy_m: f64, yaw_rad: f64) -> Iso3 {
    let to = Translation3::new(pivot_world.x + dx_m, pivot_world.y + dy_m, 0.0);
    let back = Translation3::new(-pivot_world.x, -pivot_world.y, 0.0);
    Iso3::from_parts(
        to,
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_rad),
    ) * Iso3::from_parts(back, UnitQuaternion::identity())
}

/// The cell with `part` displaced by `d = [dx_m, dy_m, yaw_rad]` (the TCP:
/// `[dx_m, dy_m, dz_m]` along the flange axes).
pub fn displace(cell: &mut Cell, part: Part, d: [f64; 3]) {
    let [dx, dy, a] = d;
    match part {
        Part::Robot => {
            let b = cell.robot.world_from_base;
            let p: Point3<f64> = b.translation.vector.into();
            cell.robot.world_from_base = planar_motion(&p, dx, dy, a) * b;
        }
        Part::Tcp => {
            cell.tool.flange_from_tcp = Iso3::translation(dx, dy, a) * cell.tool.flange_from_tcp;
        }
        Part::Conveyor => {
            let c = &mut cell.conveyor;
            let mid = c.world_from_conveyor * Point3::new(0.5 * c.length_m, 0.0, 0.0);
            c.world_from_conveyor = planar_motion(&mid, dx, dy, a) * c.world_from_conveyor;
        }
        Part::Camera => {
            let m = planar_motion(&camera_pivot(cell), dx, dy, a);
            cell.camera.world_from_camera = m * cell.camera.world_from_camera;
            if let Some(mount) = &mut cell.camera.mount {
                mount.world_from_box = m * mount.world_from_box;
            }
        }
        Part::Bin(i) => {
            let b = &mut cell.bins[i];
            let p: Point3<f64> = b.world_from_bin.translation.vector.into();
            b.world_from_bin = planar_motion(&p, dx, dy, a) * b.world_from_bin;
        }
        Part::Obstacle(i) => {
            let o = &mut cell.obstacles[i];
            let p: Point3<f64> = o.world_from_obstacle.translation.vector.into();
            o.world_from_obstacle = planar_motion(&p, dx, dy, a) * o.world_from_obstacle;
        }
    }
}

/// One part's σ as the run uses it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartInfo {
    /// [`Part::key`].
    pub key: String,
    /// [`Part::noun`].
    pub name: String,
    /// σ of the offset per axis (m).
    pub sigma_position_m: f64,
    /// σ of the yaw (rad); 0 for the TCP.
    pub sigma_yaw_rad: f64,
    /// [`Part::anchor_xy`] (m).
    pub anchor_xy_m: [f64; 2],
}

/// A standard normal truncated to `[-3, 3]` by rejection.
fn truncated(rng: &mut ChaCha8Rng) -> f64 {
    loop {
        let z: f64 = StandardNormal.sample(rng);
        if z.abs() <= 3.0 {
            return z;
        }
    }
}

/// The offsets of sample `index`, one `[dx, dy, yaw]` (TCP `[dx, dy, dz]`) per part in
/// `parts` order.
pub fn draw(seed: u64, index: u64, parts: &[PartInfo], tcp_at: Option<usize>) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    parts
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let s = p.sigma_position_m;
            let x = s * truncated(&mut rng);
            let y = s * truncated(&mut rng);
            let third = if Some(k) == tcp_at {
                s * truncated(&mut rng)
            } else {
                p.sigma_yaw_rad * truncated(&mut rng)
            };
            [x, y, third]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::default_cell;

    #[test]
    fn planar_motion_turns_about_the_pivot() {
        let pivot = Point3::new(1.0, 2.0, 0.0);
        let m = planar_motion(&pivot, 0.1, 0.0, std::f64::consts::FRAC_PI_2);
        // The pivot only translates; a point 1 m east of it ends 1 m north.
        assert!(((m * pivot) - Point3::new(1.1, 2.0, 0.0)).norm() < 1e-12);
        let p = m * Point3::new(2.0, 2.0, 0.5);
        assert!((p - Point3::new(1.1, 3.0, 0.5)).norm() < 1e-12, "{p}");
    }

    #[test]
    fn conveyor_yaw_moves_the_pick_point() {
        let cell = default_cell();
        let mut c = cell.clone();
        // 1° about the belt's midpoint (1.0 m along): the stop point (1.8 m along) swings
        // on a chord of 2 · 0.8 m · sin(0.5°) = 13.96 mm.
        displace(&mut c, Part::Conveyor, [0.0, 0.0, 1f64.to_radians()]);
        let d = (c.pick_pose_world().translation.vector
            - cell.pick_pose_world().translation.vector)
            .norm();
        assert!((d - 1.6 * 0.5f64.to_radians().sin()).abs() < 1e-12, "{d}");
    }

    #[test]
    fn draws_are_truncated_and_reproducible() {
        let parts: Vec<PartInfo> = (0..4)
            .map(|k| PartInfo {
                key: format!("p{k}"),
                name: String::new(),
                sigma_position_m: 0.005,
                sigma_yaw_rad: 0.01,
                anchor_xy_m: [0.0; 2],
            })
            .collect();
        let mut max_z: f64 = 0.0;
        let mut sum_sq = 0.0;
        let n = 4000;
        for i in 0..n {
            let d = draw(7, i, &parts, None);
            assert_eq!(d, draw(7, i, &parts, None));
            for p in &d {
                max_z = max_z.max(p[0].abs() / 0.005).max(p[2].abs() / 0.01);
                sum_sq += (p[0] / 0.005).powi(2);
            }
        }
        assert!(max_z <= 3.0);
        assert!(max_z > 2.5, "the tails are sampled: {max_z}");
        // Variance of a standard normal truncated at ±3: 0.9733.
        let var = sum_sq / (4 * n) as f64;
        assert!((var - 0.9733).abs() < 0.04, "{var}");
        assert_ne!(draw(7, 0, &parts, None), draw(8, 0, &parts, None));
    }
}
