//! Robot and cell collision model (parry3d-f64): every collision, contact and clearance
//! query of verify, motion, workspace and the simulation's observer goes through
//! [`CollisionModel`]. Its shapes are used elsewhere too: the simulation
//! (`sim::world`) gives them to rapier, the camera renderer (`vision::render`) ray-casts
//! them, the 3D scene (`scene3d`) meshes them.
//!
//! - [`robot_links`]: the UR links as capsules (and the base column and gripper as
//!   cylinders) in their DH frames, with the numbers and their sources.
//! - [`cell_bodies`]: floor, conveyor, bins, camera and mount, obstacles, each with an
//!   id and a [`BodyKind`].
//! - [`CollisionModel`]: both together; [`CollisionModel::in_collision`] is the fast
//!   boolean for sweeps (allocation-free, bounding-box culled, per-link candidate
//!   lists, one [`Scratch`] per worker), [`CollisionModel::report`] the full answer
//!   with contacts and clearances.
//!
//! Being in collision is a result; [`CollisionError`] only says a cell cannot be turned
//! into geometry (a negative size, a bad mesh).

mod cell_bodies;
mod error;
mod hull;
mod model;
mod narrow;
mod report;
mod robot_links;
#[rustfmt::skip]
mod ur_hulls;

pub use cell_bodies::{
    BodyId, BodyKind, BodyPart, CAMERA_HALF_EXTENTS_M, CONVEYOR_BEAM_DEPTH_M, CellBody, LEG_SIZE_M,
    RAIL_THICKNESS_M, body_clearance_m, cell_bodies, fixture_bodies, obstacle_body, segment_hit,
};
pub use error::CollisionError;
pub use model::{AlongNeed, CollisionModel, PathMemo, Scratch};
pub use report::{CellPair, CollisionReport, LinkPair, depth_words};
pub use robot_links::{
    BASE_LIFT_M, CarriedPart, EMPTY_BODY_RADIUS_M, LinkId, LinkPiece, LinkPrimitive, N_LINKS,
    RobotLink, TIP_RADIUS_M, adjacent, allowed_pairs, link_body, robot_links, robot_links_carrying,
};
