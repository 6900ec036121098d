//! The cell as a 3D scene: binary glTF 2.0 (`.glb`) with the robot as an animatable
//! joint chain, and motion (a simulated run, a certified cycle) as glTF animations.
//!
//! ## Frames and units
//! glTF is metres, right-handed, **y up**; the cell is metres, **z up**. The scene's
//! root node, `world (z up)`, carries the rotation that maps world coordinates to
//! glTF's: `x → x, z → y, y → −z` (−90° about x, [`gltf_from_world`]). Every other node
//! is given in the world frame (or in its parent's frame) below that root, so a node's
//! numbers are the cell file's numbers, and a world point `(x, y, z)` shows at glTF
//! `(x, z, −y)`.
//!
//! ## What is in the scene
//! - Every collision body of the cell ([`crate::collision::cell_bodies`]): floor,
//!   conveyor (belt, rails, legs), bins, camera body and mount, obstacles (boxes,
//!   cylinders, STL meshes). What the checks treat as solid is what is drawn.
//! - The camera's view frustum down to the stop point's depth, and its lens.
//! - Markers: the pick pose and each bin's drop point, with a line up to the approach
//!   height.
//! - The robot: node `robot base` at `world_from_base`, then per joint `joint i`
//!   (rotation `Rz(q_i + θ_offset_i)`, nothing else) and `frame i` (the fixed DH part
//!   `Tz(d)·Tx(a)·Rx(α)`; frame 6 is named `flange`), with each collision link
//!   (`shoulder`, `upper arm`, …, `gripper`, `tcp tip`) under the frame it is fixed in
//!   and a `tcp` node under the flange. Composing the chain is FK
//!   ([`crate::kinematics::link_frames`]).
//! - A URDF arm's `<visual>` shapes (its real link meshes, when STL, and box, cylinder
//!   and sphere primitives) as nodes `visual/<link>` with materials `visual/<link>`,
//!   under the frame of the body the link is fixed to, beside the collision pieces the
//!   checks use. They are decoration: nothing is checked against them. A visual that
//!   is not drawn (a DAE or OBJ mesh, a file that cannot be read, over
//!   [`VISUAL_MAX_TRIANGLES`]) is one of [`CellScene::notes`].
//! - Optionally the reachability map as one vertex-coloured mesh.
//!
//! Colours are the renderer's ([`crate::vision::robot_link_rgb`] and the fixture
//! colours), converted from sRGB to glTF's linear base colour factors.

mod cell;
mod glb;
mod mesh;
mod motion;
mod record;

pub use cell::{
    CellScene, ROOT_NODE, RobotNodes, TCP_NODE, VISUAL_MAX_TRIANGLES, frame_node_name,
    gltf_from_world, joint_node_name, reach_boundary_mesh,
};
pub use glb::{Animation, Channel, Glb, Material, Track, quat_xyzw, srgb_to_linear};
pub use mesh::{LineMesh, TriMesh};
pub use motion::{CubeSamples, JointSamples, SceneMotion};
pub use record::KEY_RATE_HZ;

/// Why a scene could not be built.
#[derive(Debug, thiserror::Error)]
pub enum Scene3dError {
    /// A cell body or robot link could not be built.
    #[error(transparent)]
    Collision(#[from] crate::collision::CollisionError),
    /// Motion samples that cannot be animated.
    #[error("cannot animate: {what}")]
    BadMotion {
        /// What was wrong.
        what: String,
    },
}
