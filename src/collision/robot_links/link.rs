//! The link vocabulary: which link ([`LinkId`]), its bounding primitive, its convex
//! pieces and the link itself.

use parry3d_f64::shape::SharedShape;

use crate::math::{Iso3, Point3, Vector3};

use super::N_LINKS;

/// One robot collision body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LinkId {
    /// The base column, fixed in the base frame.
    Base,
    /// Shoulder housing on the joint-2 axis.
    Shoulder,
    /// Upper-arm tube, joint 2 → joint 3.
    UpperArm,
    /// Elbow housing on the joint-3 axis.
    Elbow,
    /// Forearm tube, joint 3 → joint 4.
    Forearm,
    /// Wrist-1 housing on the joint-4 axis.
    Wrist1,
    /// Wrist-2 housing on the joint-5 axis.
    Wrist2,
    /// Wrist-3 housing on the joint-6 axis, up to the flange.
    Wrist3,
    /// The gripper body, a cylinder from the flange.
    Gripper,
    /// A small capsule from the gripper end to the TCP.
    Tip,
}

impl LinkId {
    /// Every link, in kinematic order; `ALL[i].index() == i`.
    pub const ALL: [LinkId; N_LINKS] = [
        Self::Base,
        Self::Shoulder,
        Self::UpperArm,
        Self::Elbow,
        Self::Forearm,
        Self::Wrist1,
        Self::Wrist2,
        Self::Wrist3,
        Self::Gripper,
        Self::Tip,
    ];

    /// Position in [`LinkId::ALL`].
    #[inline]
    pub fn index(self) -> usize {
        self as usize
    }

    /// Human-readable name for reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Base => "base column",
            Self::Shoulder => "shoulder",
            Self::UpperArm => "upper arm",
            Self::Elbow => "elbow",
            Self::Forearm => "forearm",
            Self::Wrist1 => "wrist 1",
            Self::Wrist2 => "wrist 2",
            Self::Wrist3 => "wrist 3",
            Self::Gripper => "gripper",
            Self::Tip => "tcp tip",
        }
    }

    /// The DH frame the primitive is fixed in (0 = base, 6 = flange).
    pub fn frame(self) -> usize {
        match self {
            Self::Base => 0,
            Self::Shoulder => 1,
            Self::UpperArm | Self::Elbow => 2,
            Self::Forearm | Self::Wrist1 => 3,
            Self::Wrist2 => 4,
            Self::Wrist3 => 5,
            Self::Gripper | Self::Tip => 6,
        }
    }
}

impl std::fmt::Display for LinkId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A link primitive in its DH frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LinkPrimitive {
    /// A sphere-swept segment; endpoints in the link's DH frame (m).
    Capsule {
        /// First endpoint.
        a_frame: Point3<f64>,
        /// Second endpoint.
        b_frame: Point3<f64>,
        /// Radius (m).
        radius_m: f64,
    },
    /// A cylinder along the z-axis of its DH frame, from `z0_m` to `z1_m`, centred on
    /// the axis.
    Cylinder {
        /// Lower end along the frame's z (m).
        z0_m: f64,
        /// Upper end along the frame's z (m).
        z1_m: f64,
        /// Radius (m).
        radius_m: f64,
    },
}

impl LinkPrimitive {
    /// Largest distance of the primitive's surface from the frame origin (m).
    pub fn extent_from_origin_m(&self) -> f64 {
        match *self {
            Self::Capsule {
                a_frame,
                b_frame,
                radius_m,
            } => a_frame.coords.norm().max(b_frame.coords.norm()) + radius_m,
            Self::Cylinder {
                z0_m,
                z1_m,
                radius_m,
            } => z0_m.abs().max(z1_m.abs()).hypot(radius_m),
        }
    }
}

/// One convex piece of a link's cover, fixed in the link's DH frame.
#[derive(Clone)]
pub struct LinkPiece {
    /// The piece as a parry convex polyhedron, vertices in the link's DH frame.
    pub shape: SharedShape,
    /// Its vertices in the link's DH frame (m): the floor test and the exported scene
    /// use them.
    pub vertices_m: Vec<Vector3<f64>>,
    /// The hull's vertex graph, for the path checks' warm-started distances.
    pub(crate) hull: super::super::hull::HullGraph,
}

impl LinkPiece {
    /// The piece's boundary as triangles (vertices in the link's DH frame, m),
    /// counter-clockwise seen from outside.
    pub fn triangles(&self) -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
        match self.shape.as_convex_polyhedron() {
            Some(poly) => {
                let (v, t) = poly.to_trimesh();
                (v.iter().map(|p| Point3::new(p.x, p.y, p.z)).collect(), t)
            }
            None => (Vec::new(), Vec::new()),
        }
    }
}

impl std::fmt::Debug for LinkPiece {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LinkPiece")
            .field("vertices", &self.vertices_m.len())
            .finish()
    }
}

/// One robot collision link: its bounding primitive, the parry shape for it and, for
/// the real robot's geometry, the convex pieces the primitive contains.
#[derive(Clone)]
pub struct RobotLink {
    /// Which link.
    pub id: LinkId,
    /// The DH frame the link is fixed in (0 = base, 6 = flange).
    pub frame: usize,
    /// The primitive in DH frame `frame`: the link's shape when `pieces` is empty,
    /// otherwise a bound that contains every piece (the broad phase).
    pub primitive: LinkPrimitive,
    /// The parry shape of `primitive`; its pose is `world_from_frame · frame_from_shape`.
    pub shape: SharedShape,
    /// Pose of the shape in the link's DH frame (identity for capsules, whose endpoints
    /// are already in frame coordinates; a y→z rotation plus centre shift for cylinders,
    /// since parry's cylinders run along their local y).
    pub frame_from_shape: Iso3,
    /// The convex pieces whose union is the link (empty: the primitive is the link).
    /// Certified clearances are distances to these.
    pub pieces: Vec<LinkPiece>,
    /// The robot description's name for it (a URDF arm: the link its first piece comes
    /// from); `None`: the preset's [`LinkId::name`].
    pub name: Option<String>,
}

impl RobotLink {
    /// The shapes that are the link, each with its pose in the link's DH frame: the
    /// pieces, or the primitive when there are none.
    pub fn solid_shapes(&self) -> Vec<(&SharedShape, Iso3)> {
        if self.pieces.is_empty() {
            vec![(&self.shape, self.frame_from_shape)]
        } else {
            self.pieces
                .iter()
                .map(|p| (&p.shape, Iso3::identity()))
                .collect()
        }
    }
}

impl std::fmt::Debug for RobotLink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RobotLink")
            .field("id", &self.id)
            .field("frame", &self.frame)
            .field("primitive", &self.primitive)
            .field("pieces", &self.pieces.len())
            .finish()
    }
}
