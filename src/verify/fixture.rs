//! The fixtures a suggested fix may move, and moving them in the floor plane.

use crate::collision::BodyKind;
use crate::math::{Point3, Translation3, Vector3};
use crate::model::Cell;

/// A fixture of the cell that can be translated in the floor plane.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Fixture {
    /// A bin, by index in [`Cell::bins`].
    Bin(usize),
    /// The conveyor (and with it the stop point, where cubes are picked).
    Conveyor,
    /// The camera and its mount, together.
    CameraMount,
    /// An obstacle, by index in [`Cell::obstacles`].
    Obstacle(usize),
    /// The robot's base (the arm with it): what the fix search tries when no move of
    /// the blamed fixture clears its findings. No collision body maps to it.
    RobotBase,
}

impl Fixture {
    /// The fixture a collision body belongs to (`None` for the floor).
    pub fn of_body(cell: &Cell, kind: &BodyKind) -> Option<Self> {
        match kind {
            BodyKind::Floor => None,
            BodyKind::Conveyor => Some(Self::Conveyor),
            BodyKind::Camera => Some(Self::CameraMount),
            BodyKind::Bin(id) => cell.bins.iter().position(|b| &b.id == id).map(Self::Bin),
            BodyKind::Obstacle(id) => cell
                .obstacles
                .iter()
                .position(|o| &o.id == id)
                .map(Self::Obstacle),
        }
    }

    /// How messages name it: `the bin`, `the conveyor`, `the camera mount`, `obstacle 'post'`.
    pub fn noun(self, cell: &Cell) -> String {
        match self {
            Self::Bin(i) => format!("bin '{}'", cell.bins[i].id),
            Self::Conveyor => "the conveyor".into(),
            Self::CameraMount => "the camera mount".into(),
            Self::Obstacle(i) => format!("obstacle '{}'", cell.obstacles[i].id),
            Self::RobotBase => "the robot base".into(),
        }
    }

    /// A reference point of the fixture in the world (for "toward the robot").
    pub fn anchor_world(self, cell: &Cell) -> Point3<f64> {
        match self {
            Self::Bin(i) => cell.bins[i].drop_point_world(),
            Self::Conveyor => cell.conveyor.stop_point_world(),
            Self::CameraMount => cell
                .camera
                .mount
                .as_ref()
                .map_or(cell.camera.world_from_camera.translation.vector, |m| {
                    m.world_from_box.translation.vector
                })
                .into(),
            Self::Obstacle(i) => cell.obstacles[i]
                .world_from_obstacle
                .translation
                .vector
                .into(),
            Self::RobotBase => cell.robot.world_from_base.translation.vector.into(),
        }
    }

    /// The cell with this fixture translated by `(dx, dy)` m in the world floor plane.
    pub fn moved(self, cell: &Cell, dx_m: f64, dy_m: f64) -> Cell {
        let t = Translation3::new(dx_m, dy_m, 0.0);
        let mut c = cell.clone();
        match self {
            Self::Bin(i) => c.bins[i].world_from_bin = t * c.bins[i].world_from_bin,
            Self::Conveyor => {
                c.conveyor.world_from_conveyor = t * c.conveyor.world_from_conveyor;
            }
            Self::CameraMount => {
                c.camera.world_from_camera = t * c.camera.world_from_camera;
                if let Some(m) = &mut c.camera.mount {
                    m.world_from_box = t * m.world_from_box;
                }
            }
            Self::Obstacle(i) => {
                c.obstacles[i].world_from_obstacle = t * c.obstacles[i].world_from_obstacle;
            }
            Self::RobotBase => c.robot.world_from_base = t * c.robot.world_from_base,
        }
        c
    }
}

/// Words for a floor-plane offset of a fixture at `anchor_world`: "0.34 m toward the
/// robot", "0.20 m away from the robot", or "0.12 m along (+0.71, −0.71)".
pub fn describe_offset(cell: &Cell, anchor_world: &Point3<f64>, dx_m: f64, dy_m: f64) -> String {
    let d = Vector3::new(dx_m, dy_m, 0.0);
    let dist_m = d.norm();
    let base = cell.robot.world_from_base.translation.vector;
    let to_robot = Vector3::new(base.x - anchor_world.x, base.y - anchor_world.y, 0.0);
    if to_robot.norm() > 1e-9 && dist_m > 0.0 {
        let c = d.dot(&to_robot) / (dist_m * to_robot.norm());
        if c > 0.97 {
            return format!("{dist_m:.2} m toward the robot");
        }
        if c < -0.97 {
            return format!("{dist_m:.2} m away from the robot");
        }
    }
    format!("{dist_m:.2} m (by x {dx_m:+.2} m, y {dy_m:+.2} m)")
}
