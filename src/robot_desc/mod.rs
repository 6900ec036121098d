//! Robot descriptions: a URDF file → a 6R [`Chain`], joint limits, and the collision
//! shapes and inertials of each body.
//!
//! ## What is read
//! - Links and joints, `<origin xyz rpy>` (URDF's `rpy` is `Rz(yaw)·Ry(pitch)·Rx(roll)`),
//!   `<axis>`, `<limit lower upper velocity effort>`, `<mimic>`.
//! - `<inertial>` (mass, origin, inertia) and `<collision>` geometry: box, cylinder,
//!   sphere, and STL meshes (binary or ASCII, [`read_stl_vertices`], bounded by
//!   [`MeshLimits`]) with `scale`. `package://NAME/rest` resolves to `DIR/NAME/rest` for
//!   the first of [`LoadOptions::package_dirs`] that has it; other file names are
//!   relative to the URDF.
//! - `<visual>` geometry, for the 3D scene only ([`Visual`]): the same shapes, its STL
//!   mesh resolved but not read here. A visual mesh in another format (DAE, OBJ), one
//!   no package directory has, or a malformed `<visual>` is kept as the reason it is not
//!   drawn, never an error: nothing is checked against visuals.
//!
//! ## The chain
//! Between `base_link` (default: the URDF's root link) and `tip_link` (default: `tool0`
//! when it is below the base, else the base's single leaf) there must be exactly six
//! moving joints, each `revolute` or `continuous`; `fixed` joints are folded into the
//! next moving joint's origin (or into the tip). A `continuous` joint is kept with the
//! limits ±2π (the built-in presets' range) and reported as [`ArmJointKind::Continuous`].
//! `prismatic`, `planar`, `floating` and mimic joints on the chain are errors; off the
//! chain they are ignored, and so are the links below them ([`RobotDescription::ignored_links`]).
//!
//! ## Frames
//! The chain's base frame is `base_link`'s frame; joint `i`'s frame is its child link's
//! frame (URDF: the joint frame), so body `i` (1–6) is everything rigidly attached to
//! joint `i`'s child link and body 0 everything rigidly attached to the base link.
//!
//! ## Errors
//! Every [`UrdfError`] names the file, the element (link or joint) and what is allowed,
//! with the line and column where the text has one. Nothing panics on bad input.

mod arm;
mod cell_robot;
mod error;
mod geometry;
mod mesh;
mod paths;
#[cfg(test)]
mod tests;
mod xml;

use std::path::{Path, PathBuf};

use crate::kinematics::Chain;

pub use cell_robot::{load_cell_file, robot_from_description, urdf_robot};
pub use error::{MeshProblem, TextLoc, UrdfError};
pub use geometry::{Body, Collision, Geometry, Inertial, MeshGeometry, Visual};
pub use mesh::{MeshLimits, read_stl_vertices};
pub use paths::resolve_mesh_uri;
pub use xml::MAX_XML_NODES;

/// Largest URDF file read (bytes).
pub const MAX_URDF_BYTES: u64 = 16 << 20;

/// How to read a URDF.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadOptions {
    /// Directories that hold packages: `package://NAME/rest` is `DIR/NAME/rest`, first
    /// match wins.
    pub package_dirs: Vec<PathBuf>,
    /// The chain's root link; `None`: the URDF's root.
    pub base_link: Option<String>,
    /// The chain's tip link; `None`: `tool0` if below the base, else the single leaf.
    pub tip_link: Option<String>,
    /// Read the collision meshes' vertices (`false`: resolve their paths only).
    pub read_meshes: bool,
    /// Budget per mesh.
    pub mesh_limits: MeshLimits,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            package_dirs: Vec::new(),
            base_link: None,
            tip_link: None,
            read_meshes: true,
            mesh_limits: MeshLimits::default(),
        }
    }
}

/// A chain joint's URDF type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ArmJointKind {
    /// `revolute`, with the URDF's limits.
    Revolute,
    /// `continuous`, given the limits ±2π.
    Continuous,
}

/// One of the chain's six joints as the URDF describes it.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmJoint {
    /// The joint's name.
    pub name: String,
    /// Its type.
    pub kind: ArmJointKind,
    /// Lower position limit (rad).
    pub lower_rad: f64,
    /// Upper position limit (rad).
    pub upper_rad: f64,
    /// `<limit velocity>` (rad/s); 0 when the URDF has no limit element (continuous).
    pub velocity_rad_s: f64,
    /// `<limit effort>` (N·m); 0 when absent, and many URDFs write 0 for "unknown".
    pub effort_nm: f64,
}

/// A 6R arm read from a URDF.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotDescription {
    /// The URDF file.
    pub file: PathBuf,
    /// `<robot name>`.
    pub robot_name: String,
    /// The chain's base link.
    pub base_link: String,
    /// The chain's tip link.
    pub tip_link: String,
    /// The kinematic chain, base link frame to tip link frame.
    pub chain: Chain,
    /// The six moving joints, base first.
    pub joints: [ArmJoint; 6],
    /// Body 0 (the base) and bodies 1–6 (one per joint), see the module docs.
    pub bodies: [Body; 7],
    /// Links in no body: above the base, beside the chain below a moving joint that is
    /// not on it, or below the tip past a moving joint.
    pub ignored_links: Vec<String>,
}

impl RobotDescription {
    /// `true` when every body of the arm (1–6) has an inertial with mass.
    pub fn has_inertials(&self) -> bool {
        self.bodies[1..].iter().all(|b| b.mass_kg() > 0.0)
    }
}

/// Reads and checks the URDF at `path`.
pub fn load_urdf(path: &Path, options: &LoadOptions) -> Result<RobotDescription, UrdfError> {
    let read = |source| UrdfError::Read {
        file: path.to_path_buf(),
        source,
    };
    let size_bytes = std::fs::metadata(path).map_err(read)?.len();
    if size_bytes > MAX_URDF_BYTES {
        return Err(UrdfError::TooLarge {
            file: path.to_path_buf(),
            size_bytes,
            max_bytes: MAX_URDF_BYTES,
        });
    }
    let text = std::fs::read_to_string(path).map_err(read)?;
    parse_urdf(&text, path, options)
}

/// Checks URDF text; `file` names it in errors and anchors relative mesh paths.
pub fn parse_urdf(
    text: &str,
    file: &Path,
    options: &LoadOptions,
) -> Result<RobotDescription, UrdfError> {
    let raw = xml::parse(text, file)?;
    arm::build(&raw, file, options)
}
