//! The robot as collision geometry: per link, convex pieces that contain the
//! manufacturer's published collision meshes (the real robot), each link under one
//! bounding capsule; the gripper and its cup or fingers; a custom capsule cover when the
//! cell gives `[robot.links]`.
//!
//! ## The real robot (the default)
//! [`super::ur_hulls`] holds, for the UR3, UR5, UR10 and UR10e, convex pieces derived by
//! `scripts/ur_hulls.py` from ROS-Industrial `universal_robot`'s collision meshes
//! (`ur_description/meshes/<model>/collision/*.stl`, BSD-3-Clause), in the standard-DH
//! frame the link turns with: base in frame 0, shoulder 1, upper arm and its elbow
//! housing 2, forearm 3, wrist 1 in 4, wrist 2 in 5, wrist 3 in the flange frame 6. Each
//! piece is an intersection of supporting planes of the exact hull of its part of the
//! mesh, so it contains the mesh: the script checks every mesh vertex, and
//! `tests/robot_geometry.rs` checks sampled mesh points (and that a cover 2 mm smaller
//! would not hold them). Links with one loose hull are split into up to three pieces (the
//! upper arm: shoulder-side housing, tube, elbow housing). The pieces stand on average
//! 1–2 mm outside the UR10's meshes (at most 15 mm, in the concave corners of a housing);
//! every certified clearance is a distance to them. The base's bottom millimetre is cut
//! ([`BASE_LIFT_M`]) so a pedestal flush with the mounting face is not touched.
//!
//! Each link's bounding capsule ([`bounding_capsule`], which contains its pieces) is the
//! broad phase: a query measures the pieces only when the capsule does not settle it, and
//! the lever-arm bounds of `motion::path` use the capsule's extent.
//!
//! ## The tool
//! The gripper body is a cylinder from the flange (`body_radius_m`, `body_length_m`).
//! Beyond it, the tip link is what the simulation builds (`sim::world`): the vacuum cup
//! as a prism around a cylinder of [`Gripper::cup_outer_radius_m`] (the lip included)
//! and [`Gripper::CUP_HEIGHT_M`], its face at the TCP, on a stem from the body; or the
//! RG2's two finger pads ([`Gripper::FINGER_LENGTH_M`] along the tool axis, ending at
//! the TCP) at the full opening. A carried part adds a prism around it.
//!
//! ## The capsule cover (`[robot.links]`)
//! Frame i is the frame after joint i: frame 1's origin is the shoulder point
//! `(0, 0, d1)`, its z-axis the joint-2 axis; frame 2's origin is the elbow point, frame
//! 3's the wrist-1 point (all three in the "DH plane"), frame 4 is `d4` further along
//! the joint-4 axis (on the joint-5 axis), frame 5 is `d5` along the joint-5 axis (on
//! the joint-6 axis), frame 6 is the flange, `d6` along the joint-6 axis. Because `a2`
//! and `a3` are negative, the previous joint lies at `x = −a` (positive x) of frames 2
//! and 3: the upper arm runs from `(−a2, 0, ·)` to `(0, 0, ·)` in frame 2.
//!
//! The real link tubes are not in the DH plane: UR's `ur_description` URDF for the UR10
//! puts the shoulder-lift joint at `y = 0.220941` m in the shoulder link, the elbow at
//! `y = −0.1719` m in the upper-arm link and wrist 2 at `y = +0.1149` m in the wrist-1
//! link. Measured along the joint-2 axis (DH z1, which is −y of the base at q = 0) the
//! upper-arm tube is at `shoulder_offset_m` = 0.220941, the forearm tube at
//! `elbow_offset_m` = 0.220941 − 0.1719 = 0.049041 and the wrist-2 axis at
//! 0.049041 + 0.1149 = 0.163941 = `d4`, which is why the DH table's d4 has that value.
//!
//! | link | frame | primitive, in that frame | radius |
//! |---|---|---|---|
//! | base column | 0 (base) | cylinder on z, z = 1 mm … d1 | `base_radius_m` |
//! | shoulder | 1 | capsule (0,0,0) → (0,0,shoulder_offset) | `shoulder_radius_m` |
//! | upper arm | 2 | capsule (−a2,0,shoulder_offset) → (0,0,shoulder_offset) | `upper_arm_radius_m` |
//! | elbow | 2 | capsule (0,0,elbow_offset) → (0,0,shoulder_offset) | `upper_arm_radius_m` |
//! | forearm | 3 | capsule (−a3,0,elbow_offset) → (0,0,elbow_offset) | `forearm_radius_m` |
//! | wrist 1 | 3 | capsule (0,0,elbow_offset) → (0,0,d4) | `wrist_radius_m` |
//! | wrist 2 | 4 | capsule (0,0,0) → (0,0,d5) | `wrist_radius_m` |
//! | wrist 3 | 5 | capsule (0,0,0) → (0,0,d6 − r): its cap ends at the flange face | `wrist_radius_m` |
//!
//! The gripper and tool tip are the same as with the real robot (see "The tool").
//! The radii are [`crate::model::LinkGeometry`]'s (UR technical drawings, rounded up;
//! UR10: base Ø190 mm, shoulder Ø150 mm, upper arm Ø120 mm, forearm Ø90 mm, wrists
//! Ø92 mm). The elbow housing, which is not in `LinkGeometry`, uses the upper-arm
//! radius. The base column starts 1 mm above the mounting plane so a pedestal whose top
//! is flush with the base is not touched; the floor is never checked against it.
//!
//! At q = 0 (UR10) this puts the wrist-2 housing 0.0344 m below the mounting plane: the
//! flange axis is 0.0116 m above it and the housing radius is 0.046 m. That is the real
//! robot's geometry (its zero pose is not reachable on a table), not an artefact.

use std::f64::consts::FRAC_PI_2;

use parry3d_f64::shape::SharedShape;

use crate::math::{
    Iso3, Point3, Translation3, UnitQuaternion, Vector3, point_to_parry, vec_to_parry,
};
use crate::model::{
    Cell, Gripper, GripperKind, LinkShapes, RobotModel, RobotSource, Tool, UrdfArm,
};

use super::CollisionError;
use super::error::positive;

/// Radius of the stem between the gripper body and the suction cup (m).
pub const TIP_RADIUS_M: f64 = 0.008;

/// Height above the mounting plane where the base column starts (m).
pub const BASE_LIFT_M: f64 = 0.001;

/// Number of robot collision links.
pub const N_LINKS: usize = 10;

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

/// The allowed-pair matrix: pairs never reported as colliding, because they share a
/// joint (their primitives overlap at the joint by construction) or sit on the same
/// rigid body.
///
/// | pair | why |
/// |---|---|
/// | base column – shoulder | joint 1 |
/// | shoulder – upper arm | joint 2 |
/// | upper arm – elbow | same link |
/// | elbow – forearm | joint 3 |
/// | forearm – wrist 1 | joint 4 housing sits on the forearm end |
/// | wrist 1 – wrist 2 | joint 5 |
/// | wrist 2 – wrist 3 | joint 6 |
/// | wrist 3 – gripper, wrist 3 – tip, gripper – tip | rigid on the flange axis |
///
/// Everything else is checked, including pairs that cannot touch for UR proportions
/// (upper arm – forearm are 0.1719 m apart along the joint axis; forearm – wrist 2 at
/// least d4 − elbow offset; wrist 1 – wrist 3 at least d5): they cost an AABB test.
/// Robot-to-cell, only the base column – floor pair is allowed (plus bodies the base
/// stands on, see [`super::CollisionModel`]).
pub fn adjacent(a: LinkId, b: LinkId) -> bool {
    use LinkId::*;
    let (a, b) = if a <= b { (a, b) } else { (b, a) };
    matches!(
        (a, b),
        (Base, Shoulder)
            | (Shoulder, UpperArm)
            | (UpperArm, Elbow)
            | (Elbow, Forearm)
            | (Forearm, Wrist1)
            | (Wrist1, Wrist2)
            | (Wrist2, Wrist3)
            | (Wrist3, Gripper)
            | (Wrist3, Tip)
            | (Gripper, Tip)
    ) || a == b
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
    pub(crate) hull: super::hull::HullGraph,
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

/// Builds the robot's collision links for a model and tool (see the module docs for
/// every number).
pub fn robot_links(
    model: &RobotModel,
    tool: &Tool,
) -> Result<[RobotLink; N_LINKS], CollisionError> {
    let r_grip = positive("gripper", "body_radius_m", tool.gripper.body_radius_m)?;
    let l_grip = positive("gripper", "body_length_m", tool.gripper.body_length_m)?;
    let mut links = match &model.source {
        RobotSource::Urdf(arm) => urdf_links(model, arm, r_grip, l_grip)?,
        RobotSource::Preset(_) => {
            let links = capsule_links(model, tool)?;
            match model.link_shapes {
                LinkShapes::Capsules => links,
                LinkShapes::Published => published_links(model, links)?,
            }
        }
    };
    links[LinkId::Gripper.index()] = gripper_body(r_grip, l_grip)?;
    links[LinkId::Tip.index()] = tool_tip(tool, None)?;
    Ok(links)
}

/// Which body of a URDF arm each arm link is (module docs, "A URDF arm").
const URDF_BODY: [usize; 8] = [0, 1, 2, 2, 3, 4, 5, 6];

/// The body a link moves with: 0 the base, `i` the body after joint `i`, the tool on
/// the flange's body 6.
pub fn link_body(id: LinkId) -> usize {
    match id {
        LinkId::Gripper | LinkId::Tip => 6,
        _ => URDF_BODY[id.index()],
    }
}

/// The pairs of links never checked against each other, `[a][b]`: [`adjacent`] for the
/// presets. For a URDF arm: links on the same body, and links on bodies one joint
/// apart that are within [`JOINT_GAP_M`] of each other at `q = 0` (they meet at their
/// joint, as the presets' table pairs do); links one joint apart with a wider gap (the
/// UR's upper arm and forearm, 31 mm) are checked.
pub fn allowed_pairs(
    model: &RobotModel,
    links: &[RobotLink; N_LINKS],
) -> [[bool; N_LINKS]; N_LINKS] {
    let mut out = [[false; N_LINKS]; N_LINKS];
    let frames = crate::kinematics::link_frames(model, &[0.0; 6]);
    for (i, a) in LinkId::ALL.iter().enumerate() {
        for (j, b) in LinkId::ALL.iter().enumerate() {
            out[i][j] = match model.source {
                RobotSource::Preset(_) => adjacent(*a, *b),
                RobotSource::Urdf(_) => match link_body(*a).abs_diff(link_body(*b)) {
                    0 => true,
                    1 => links_touch(&links[i], &links[j], &frames),
                    _ => false,
                },
            };
        }
    }
    out
}

/// Links one joint apart closer than this at `q = 0` are taken to meet at the joint (m).
pub const JOINT_GAP_M: f64 = 0.01;

/// Whether two links are within [`JOINT_GAP_M`] at the link frames `frames`.
fn links_touch(a: &RobotLink, b: &RobotLink, frames: &[Iso3; 7]) -> bool {
    let a_shapes = a.solid_shapes();
    let b_shapes = b.solid_shapes();
    a_shapes.iter().any(|(sa, fa)| {
        b_shapes.iter().any(|(sb, fb)| {
            let pa = crate::math::to_parry(&(frames[a.frame] * fa));
            let pb = crate::math::to_parry(&(frames[b.frame] * fb));
            parry3d_f64::query::distance(&pa, &***sa, &pb, &***sb)
                .is_ok_and(|d| d.distance <= JOINT_GAP_M)
        })
    })
}

/// Radius of the point that stands for a URDF body without collision geometry (m).
pub const EMPTY_BODY_RADIUS_M: f64 = 0.001;

/// A URDF arm's links: each body's convex pieces ([`crate::model::UrdfArm::pieces`],
/// in the body's frame of `link_frames`), under their bounding capsule. Body 2 is two
/// links, the upper arm and the elbow: the elbow takes its last piece when it has more
/// than one; otherwise (and for any body without geometry) the link is a
/// [`EMPTY_BODY_RADIUS_M`] sphere inside the body's first piece, or at its frame's
/// origin when the body has none.
fn urdf_links(
    model: &RobotModel,
    arm: &UrdfArm,
    r_grip: f64,
    l_grip: f64,
) -> Result<[RobotLink; N_LINKS], CollisionError> {
    let mut per_body: [Vec<(LinkPiece, &str)>; 7] = Default::default();
    for p in &arm.pieces {
        let mut v: Vec<Vector3<f64>> = p.vertices_m.iter().map(|v| Vector3::from(*v)).collect();
        if p.body == 0 {
            v = clip_below_in_base(model, &v);
        }
        per_body[p.body.min(6)].push((hull_piece(&p.name, v)?, p.link.as_str()));
    }
    let elbow = if per_body[2].len() > 1 {
        per_body[2].pop()
    } else {
        None
    };
    let mut slots: [Option<Vec<(LinkPiece, &str)>>; 8] = Default::default();
    slots[LinkId::Elbow.index()] = elbow.map(|p| vec![p]);
    for (k, id) in LinkId::ALL[..8].iter().enumerate() {
        if *id == LinkId::Elbow {
            continue;
        }
        let b = URDF_BODY[k];
        slots[k] = Some(std::mem::take(&mut per_body[b])).filter(|v| !v.is_empty());
    }
    let gripper = gripper_body(r_grip, l_grip)?;
    let mut out: Vec<RobotLink> = Vec::with_capacity(N_LINKS);
    for (k, id) in LinkId::ALL.iter().enumerate() {
        let link = if k >= 8 {
            gripper.clone()
        } else {
            let (pieces, name) = match slots[k].take() {
                Some(p) => {
                    let name = p[0].1.to_string();
                    (p.into_iter().map(|(piece, _)| piece).collect(), name)
                }
                None => {
                    let centre = match out.iter().find(|l| link_body(l.id) == URDF_BODY[k]) {
                        Some(l) => l.pieces.first().map_or(Vector3::zeros(), |p| {
                            p.vertices_m.iter().sum::<Vector3<f64>>() / p.vertices_m.len() as f64
                        }),
                        None => Vector3::zeros(),
                    };
                    let r = EMPTY_BODY_RADIUS_M;
                    let point = piece(
                        &format!("{id} (no collision geometry)"),
                        boxed(
                            &Iso3::translation(centre.x, centre.y, centre.z),
                            Vector3::repeat(-r),
                            Vector3::repeat(r),
                        ),
                    )?;
                    (vec![point], arm.body_names[URDF_BODY[k]].clone())
                }
            };
            let mut l = pieces_link(*id, pieces);
            l.frame = URDF_BODY[k];
            l.name = Some(name);
            l
        };
        out.push(link);
    }
    out.try_into().map_err(|_| CollisionError::BadMesh {
        id: "robot".into(),
        reason: "link count".into(),
    })
}

/// [`clip_below`] at [`BASE_LIFT_M`] in the robot's base frame, for vertices given in
/// frame 0 of `link_frames` (DH frame 0, which the base frame may be turned from).
fn clip_below_in_base(model: &RobotModel, v: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    match &model.base_from_dh0 {
        None => clip_below(v, BASE_LIFT_M),
        Some(b) => {
            let in_base: Vec<Vector3<f64>> =
                v.iter().map(|p| (b * Point3::from(*p)).coords).collect();
            let inv = b.inverse();
            clip_below(&in_base, BASE_LIFT_M)
                .iter()
                .map(|p| (inv * Point3::from(*p)).coords)
                .collect()
        }
    }
}

/// A convex piece of an arm link from any points whose hull it is: the hull's
/// vertices on the picometre grid, deduplicated and sorted, so that the same hull given
/// as a table or as a mesh is the same piece to the last bit.
fn hull_piece(what: &str, points_m: Vec<Vector3<f64>>) -> Result<LinkPiece, CollisionError> {
    let g = crate::kinematics::LENGTH_GRID_PER_M;
    let pts: Vec<_> = points_m
        .iter()
        .map(|p| vec_to_parry(&p.map(|v| (v * g).round() / g + 0.0)))
        .collect();
    let hull = parry3d_f64::shape::ConvexPolyhedron::from_convex_hull(&pts).ok_or_else(|| {
        CollisionError::BadMesh {
            id: what.to_string(),
            reason: "its vertices span no volume".into(),
        }
    })?;
    let mut v: Vec<Vector3<f64>> = hull
        .points()
        .iter()
        .map(|p| Vector3::new(p.x, p.y, p.z))
        .collect();
    v.sort_by(|a, b| {
        a.x.total_cmp(&b.x)
            .then(a.y.total_cmp(&b.y))
            .then(a.z.total_cmp(&b.z))
    });
    v.dedup();
    piece(what, v)
}

/// The capsule cover of a UR-layout arm, with the gripper and tip capsules.
fn capsule_links(model: &RobotModel, tool: &Tool) -> Result<[RobotLink; N_LINKS], CollisionError> {
    let g = &model.links;
    let [d1, a2, a3, d4, d5, d6] = model.lengths_m();
    let r_base = positive("base column", "radius", g.base_radius_m)?;
    let r_sh = positive("shoulder", "radius", g.shoulder_radius_m)?;
    let r_ua = positive("upper arm", "radius", g.upper_arm_radius_m)?;
    let r_fa = positive("forearm", "radius", g.forearm_radius_m)?;
    let r_w = positive("wrist", "radius", g.wrist_radius_m)?;
    let off_s = g.shoulder_offset_m;
    let off_e = g.elbow_offset_m;
    positive("base column", "d1 − 1 mm", d1 - BASE_LIFT_M)?;
    let r_grip = positive("gripper", "body_radius_m", tool.gripper.body_radius_m)?;
    let l_grip = positive("gripper", "body_length_m", tool.gripper.body_length_m)?;
    let tcp = tool.flange_from_tcp.translation.vector;
    if !tcp.iter().all(|v| v.is_finite()) {
        return Err(CollisionError::BadPose {
            body: "tool (flange_from_tcp)".into(),
        });
    }

    let p = Point3::new;
    let cap = |id: LinkId, a: Point3<f64>, b: Point3<f64>, radius_m| RobotLink {
        id,
        name: None,
        frame: id.frame(),
        pieces: Vec::new(),
        primitive: LinkPrimitive::Capsule {
            a_frame: a,
            b_frame: b,
            radius_m,
        },
        shape: SharedShape::capsule(point_to_parry(&a), point_to_parry(&b), radius_m),
        frame_from_shape: Iso3::identity(),
    };
    let cyl = |id: LinkId, z0_m: f64, z1_m: f64, radius_m| RobotLink {
        id,
        name: None,
        frame: id.frame(),
        pieces: Vec::new(),
        primitive: LinkPrimitive::Cylinder {
            z0_m,
            z1_m,
            radius_m,
        },
        shape: SharedShape::cylinder(0.5 * (z1_m - z0_m), radius_m),
        frame_from_shape: frame_from_z_cylinder(z0_m, z1_m),
    };
    // The wrist-3 capsule ends where its cap meets the flange face.
    let w3_end = (d6 - r_w).max(0.0);
    let tip_start = l_grip.min(tcp.z.max(0.0));
    let links = [
        cyl(LinkId::Base, BASE_LIFT_M, d1, r_base),
        cap(LinkId::Shoulder, p(0.0, 0.0, 0.0), p(0.0, 0.0, off_s), r_sh),
        cap(
            LinkId::UpperArm,
            p(-a2, 0.0, off_s),
            p(0.0, 0.0, off_s),
            r_ua,
        ),
        cap(LinkId::Elbow, p(0.0, 0.0, off_e), p(0.0, 0.0, off_s), r_ua),
        cap(
            LinkId::Forearm,
            p(-a3, 0.0, off_e),
            p(0.0, 0.0, off_e),
            r_fa,
        ),
        cap(LinkId::Wrist1, p(0.0, 0.0, off_e), p(0.0, 0.0, d4), r_w),
        cap(LinkId::Wrist2, p(0.0, 0.0, 0.0), p(0.0, 0.0, d5), r_w),
        cap(LinkId::Wrist3, p(0.0, 0.0, 0.0), p(0.0, 0.0, w3_end), r_w),
        cyl(LinkId::Gripper, 0.0, l_grip, r_grip),
        cap(
            LinkId::Tip,
            p(0.0, 0.0, tip_start),
            Point3::from(tcp),
            TIP_RADIUS_M,
        ),
    ];
    Ok(links)
}

/// Segments of the regular polygons that stand for the tool's round parts: the polygon
/// circumscribes the circle, so the prism contains the cylinder (and stands at most
/// `r·(1/cos(π/n) − 1)`, 2 % of the radius, outside it).
const PRISM_SIDES: usize = 16;

/// A prism around the cylinder of radius `radius_m` on the z axis of `frame_from_local`,
/// from `z0_m` to `z1_m`: its vertices in the frame.
fn prism(frame_from_local: &Iso3, radius_m: f64, z0_m: f64, z1_m: f64) -> Vec<Vector3<f64>> {
    let r = radius_m / (std::f64::consts::PI / PRISM_SIDES as f64).cos();
    let mut out = Vec::with_capacity(2 * PRISM_SIDES);
    for k in 0..PRISM_SIDES {
        let a = std::f64::consts::TAU * k as f64 / PRISM_SIDES as f64;
        for z in [z0_m, z1_m] {
            out.push((frame_from_local * Point3::new(r * a.cos(), r * a.sin(), z)).coords);
        }
    }
    out
}

/// A box `lo..hi` in `frame_from_local`: its corners in the frame.
fn boxed(frame_from_local: &Iso3, lo: Vector3<f64>, hi: Vector3<f64>) -> Vec<Vector3<f64>> {
    let mut out = Vec::with_capacity(8);
    for k in 0..8 {
        let pick = |bit: usize, i: usize| if k & bit == 0 { lo[i] } else { hi[i] };
        let p = Point3::new(pick(1, 0), pick(2, 1), pick(4, 2));
        out.push((frame_from_local * p).coords);
    }
    out
}

/// The gripper body: the prism around its cylinder from the flange, as one piece.
fn gripper_body(radius_m: f64, length_m: f64) -> Result<RobotLink, CollisionError> {
    let body = piece(
        "tool/gripper body",
        prism(&Iso3::identity(), radius_m, 0.0, length_m),
    )?;
    Ok(pieces_link(LinkId::Gripper, vec![body]))
}

/// A convex piece from its vertices.
fn piece(what: &str, vertices_m: Vec<Vector3<f64>>) -> Result<LinkPiece, CollisionError> {
    let pts: Vec<_> = vertices_m.iter().map(vec_to_parry).collect();
    let shape = SharedShape::convex_hull(&pts).ok_or_else(|| CollisionError::BadMesh {
        id: what.to_string(),
        reason: "its vertices span no volume".into(),
    })?;
    let hull = shape
        .as_convex_polyhedron()
        .map(super::hull::HullGraph::of)
        .unwrap_or_default();
    Ok(LinkPiece {
        shape,
        vertices_m,
        hull,
    })
}

/// The tool beyond its body cylinder, in the flange frame, as the simulation builds it
/// (`sim::world`): the vacuum cup (lip included) on a stem from the body, or the RG2's
/// two finger pads, at the full opening or closed on the `carried` part, which is then
/// one more piece ([`CarriedPart`]).
fn tool_tip(tool: &Tool, carried: Option<&CarriedPart>) -> Result<RobotLink, CollisionError> {
    let g = &tool.gripper;
    let flange_from_tcp = &tool.flange_from_tcp;
    let tcp_z = flange_from_tcp.translation.vector.z;
    let mut pieces = Vec::new();
    match g.kind {
        GripperKind::Vacuum => {
            let r_cup = positive("suction cup", "cup_diameter_m", g.cup_outer_radius_m())?;
            pieces.push(piece(
                "tool/suction cup",
                prism(flange_from_tcp, r_cup, -Gripper::CUP_HEIGHT_M, 0.0),
            )?);
            // The stem from the body's end to the cup's back, when there is a gap.
            let stem_m = tcp_z - Gripper::CUP_HEIGHT_M - g.body_length_m;
            if stem_m > 1e-6 {
                pieces.push(piece(
                    "tool/cup stem",
                    prism(
                        flange_from_tcp,
                        TIP_RADIUS_M,
                        -Gripper::CUP_HEIGHT_M - stem_m,
                        -Gripper::CUP_HEIGHT_M,
                    ),
                )?);
            }
        }
        GripperKind::Rg2 => {
            let open_m = carried.map_or(0.5 * g.stroke_m, |p| 0.5 * p.side_m);
            let (t, w, l) = (
                Gripper::FINGER_THICKNESS_M,
                Gripper::FINGER_WIDTH_M,
                Gripper::FINGER_LENGTH_M,
            );
            for side in [1.0, -1.0] {
                let (y0, y1) = (side * open_m, side * (open_m + t));
                pieces.push(piece(
                    "tool/finger pad",
                    boxed(
                        flange_from_tcp,
                        Vector3::new(-0.5 * w, y0.min(y1), -l),
                        Vector3::new(0.5 * w, y0.max(y1), 0.0),
                    ),
                )?);
            }
        }
    }
    if let Some(part) = carried {
        pieces.push(piece(
            "tool/carried part",
            part.vertices_m(flange_from_tcp)?,
        )?);
    }
    Ok(pieces_link(LinkId::Tip, pieces))
}

/// A link made of convex pieces, under their bounding capsule.
fn pieces_link(id: LinkId, pieces: Vec<LinkPiece>) -> RobotLink {
    let all: Vec<Vector3<f64>> = pieces
        .iter()
        .flat_map(|p| p.vertices_m.iter().copied())
        .collect();
    let (a, b, radius_m) = bounding_capsule(&all);
    RobotLink {
        name: None,
        id,
        frame: id.frame(),
        primitive: LinkPrimitive::Capsule {
            a_frame: Point3::from(a),
            b_frame: Point3::from(b),
            radius_m,
        },
        shape: SharedShape::capsule(vec_to_parry(&a), vec_to_parry(&b), radius_m),
        frame_from_shape: Iso3::identity(),
        pieces,
    }
}

/// The arm's links as the convex pieces of [`super::ur_hulls`] for the model's preset,
/// each under a bounding capsule; the gripper and tip of `capsule_links` are kept.
fn published_links(
    model: &RobotModel,
    capsule_links: [RobotLink; N_LINKS],
) -> Result<[RobotLink; N_LINKS], CollisionError> {
    let Some(preset) = model.preset() else {
        return Ok(capsule_links);
    };
    let table = super::ur_hulls::pieces(preset);
    let mut out = capsule_links;
    for link in out.iter_mut() {
        let mine: Vec<_> = table.iter().filter(|p| p.link == link.id).collect();
        let Some(first) = mine.first() else {
            continue;
        };
        let mut pieces = Vec::with_capacity(mine.len());
        for p in &mine {
            let mut vertices_m: Vec<Vector3<f64>> = p
                .vertices_m
                .iter()
                .map(|v| Vector3::new(v[0], v[1], v[2]))
                .collect();
            if link.id == LinkId::Base {
                // The mounting face is flush with the plane the base stands on: the
                // column starts BASE_LIFT_M above it, as the capsule cover does.
                vertices_m = clip_below(&vertices_m, BASE_LIFT_M);
            }
            pieces.push(hull_piece(&format!("{} hull", link.id), vertices_m)?);
        }
        let all: Vec<Vector3<f64>> = pieces
            .iter()
            .flat_map(|p| p.vertices_m.iter().copied())
            .collect();
        let (a, b, radius_m) = bounding_capsule(&all);
        link.frame = first.frame;
        link.primitive = LinkPrimitive::Capsule {
            a_frame: Point3::from(a),
            b_frame: Point3::from(b),
            radius_m,
        };
        link.shape = SharedShape::capsule(vec_to_parry(&a), vec_to_parry(&b), radius_m);
        link.frame_from_shape = Iso3::identity();
        link.pieces = pieces;
    }
    Ok(out)
}

/// The vertices of `hull(points) ∩ {z ≥ z_min_m}`: the points above the plane and
/// where the hull's edges cross it.
fn clip_below(points: &[Vector3<f64>], z_min_m: f64) -> Vec<Vector3<f64>> {
    let pts: Vec<_> = points.iter().map(vec_to_parry).collect();
    let Some(hull) = parry3d_f64::shape::ConvexPolyhedron::from_convex_hull(&pts) else {
        return points.to_vec();
    };
    let (v, tris) = hull.to_trimesh();
    let v: Vec<Vector3<f64>> = v.iter().map(|p| Vector3::new(p.x, p.y, p.z)).collect();
    let mut out: Vec<Vector3<f64>> = v.iter().copied().filter(|p| p.z >= z_min_m).collect();
    for t in &tris {
        for k in 0..3 {
            let (a, b) = (v[t[k] as usize], v[t[(k + 1) % 3] as usize]);
            if (a.z < z_min_m) != (b.z < z_min_m) {
                let s = (z_min_m - a.z) / (b.z - a.z);
                out.push(a + (b - a) * s);
            }
        }
    }
    out
}

/// A capsule that contains `points` (segment ends and radius): its axis is the points'
/// principal axis through the centre of their bounding box across it, its radius the
/// largest distance from that axis, its segment as short as containment allows.
pub(crate) fn bounding_capsule(points: &[Vector3<f64>]) -> (Vector3<f64>, Vector3<f64>, f64) {
    let n = points.len().max(1) as f64;
    let mean = points.iter().sum::<Vector3<f64>>() / n;
    let mut cov = crate::math::Matrix3::zeros();
    for p in points {
        let d = p - mean;
        cov += d * d.transpose();
    }
    let eig = nalgebra::SymmetricEigen::new(cov);
    let k = eig.eigenvalues.imax();
    let u: Vector3<f64> = eig.eigenvectors.column(k).into_owned().normalize();
    let u = if u.iter().all(|v| v.is_finite()) {
        u
    } else {
        Vector3::z()
    };
    // An orthonormal pair across the axis.
    let helper = if u.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let v1 = u.cross(&helper).normalize();
    let v2 = u.cross(&v1);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points {
        let d = p - mean;
        for (i, v) in [v1, v2].iter().enumerate() {
            lo[i] = lo[i].min(d.dot(v));
            hi[i] = hi[i].max(d.dot(v));
        }
    }
    let centre = mean + v1 * 0.5 * (lo[0] + hi[0]) + v2 * 0.5 * (lo[1] + hi[1]);
    let mut radius_m: f64 = 0.0;
    for p in points {
        let d = p - centre;
        let t = d.dot(&u);
        radius_m = radius_m.max((d - u * t).norm());
    }
    let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in points {
        let d = p - centre;
        let t = d.dot(&u);
        let rho = (d - u * t).norm();
        let half = (radius_m * radius_m - rho * rho).max(0.0).sqrt();
        a = a.min(t + half);
        b = b.max(t - half);
    }
    if a > b {
        // Short and wide: a sphere around the middle.
        let mid = 0.5 * (a + b);
        let c = centre + u * mid;
        let r = points.iter().map(|p| (p - c).norm()).fold(0.0, f64::max);
        return (c, c, r);
    }
    (centre + u * a, centre + u * b, radius_m)
}

/// A part held by the tool, a cube in the TCP frame: what the moves that carry it are
/// certified with ([`robot_links_carrying`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarriedPart {
    /// The cube's side (m).
    pub side_m: f64,
    /// How far the TCP sits below the part's top face along the tool axis (m):
    /// [`GripperKind::tcp_below_top_m`].
    pub tcp_below_top_m: f64,
    /// The part's yaw about the tool axis is not known: the vacuum cup holds a cube at
    /// the yaw it had on the belt, so the piece is the prism around it at every yaw
    /// (radius `side/√2`). Otherwise its faces are square to the TCP's x and y, as the
    /// RG2 holds a cube squared between its fingers.
    pub any_yaw: bool,
    /// The slab of the part's bottom left out (m): 0, except on the lift off the belt,
    /// where the part starts resting on it.
    pub bottom_trim_m: f64,
}

impl CarriedPart {
    /// The cell's cube as its gripper holds it.
    pub fn of_cell(cell: &Cell) -> Self {
        let kind = cell.tool.gripper.kind;
        let side_m = cell.producer.cube_size_m;
        Self {
            side_m,
            tcp_below_top_m: kind.tcp_below_top_m(side_m),
            any_yaw: kind == GripperKind::Vacuum,
            bottom_trim_m: 0.0,
        }
    }

    /// The same part without the bottom `trim_m` of it.
    pub fn trimmed(self, trim_m: f64) -> Self {
        Self {
            bottom_trim_m: trim_m,
            ..self
        }
    }

    /// Where its bottom face is below the TCP, along the tool axis (m).
    pub fn bottom_below_tcp_m(&self) -> f64 {
        self.side_m - self.tcp_below_top_m - self.bottom_trim_m
    }

    /// The piece's vertices in the flange frame.
    fn vertices_m(&self, flange_from_tcp: &Iso3) -> Result<Vec<Vector3<f64>>, CollisionError> {
        let half = 0.5 * positive("carried part", "side", self.side_m)?;
        let top_m = -self.tcp_below_top_m;
        let bottom_m = self.bottom_below_tcp_m();
        positive(
            "carried part",
            "height left after the trim",
            bottom_m - top_m,
        )?;
        Ok(if self.any_yaw {
            prism(
                flange_from_tcp,
                half * std::f64::consts::SQRT_2,
                top_m,
                bottom_m,
            )
        } else {
            boxed(
                flange_from_tcp,
                Vector3::new(-half, -half, top_m),
                Vector3::new(half, half, bottom_m),
            )
        })
    }
}

/// The links of [`robot_links`] with a carried part: the tool tip gains the part as one
/// more piece, and the RG2's pads close on it.
pub fn robot_links_carrying(
    model: &RobotModel,
    tool: &Tool,
    part: &CarriedPart,
) -> Result<[RobotLink; N_LINKS], CollisionError> {
    let mut links = robot_links(model, tool)?;
    links[LinkId::Tip.index()] = tool_tip(tool, Some(part))?;
    Ok(links)
}

/// Pose of a parry cylinder (axis = local y, centred) that runs along a frame's z from
/// `z0_m` to `z1_m`.
pub(crate) fn frame_from_z_cylinder(z0_m: f64, z1_m: f64) -> Iso3 {
    Iso3::from_parts(
        Translation3::new(0.0, 0.0, 0.5 * (z0_m + z1_m)),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::link_frames;
    use crate::model::{Gripper, GripperKind};

    pub(crate) fn vacuum_tool() -> Tool {
        Tool {
            flange_from_tcp: Iso3::translation(0.0, 0.0, 0.12),
            gripper: Gripper {
                kind: GripperKind::Vacuum,
                body_radius_m: 0.04,
                body_length_m: 0.12,
                cup_tolerance_m: 0.01,
                stroke_m: 0.0,
                force_n: 0.0,
                actuation_time_s: 0.2,
                cup_diameter_m: 0.04,
                vacuum_pa: -60e3,
            },
        }
    }

    fn ends(link: &RobotLink, frames: &[Iso3; 7]) -> (Vector3<f64>, Vector3<f64>) {
        match link.primitive {
            LinkPrimitive::Capsule {
                a_frame, b_frame, ..
            } => {
                let f = frames[link.id.frame()];
                ((f * a_frame).coords, (f * b_frame).coords)
            }
            LinkPrimitive::Cylinder { z0_m, z1_m, .. } => {
                let f = frames[link.id.frame()];
                (
                    (f * Point3::new(0.0, 0.0, z0_m)).coords,
                    (f * Point3::new(0.0, 0.0, z1_m)).coords,
                )
            }
        }
    }

    #[test]
    fn ur10_links_at_zero_sit_on_the_real_geometry() {
        // UR10 at q = 0, base frame: arm along −x at shoulder height d1 = 0.1273; the
        // tubes are offset along −y (the joint-2 axis) by the URDF offsets; the flange
        // is at (−1.1843, −0.256141, 0.0116) (Robotics Toolbox's `DH.UR10()`, docs/seed.md).
        let mut m = RobotModel::ur10();
        m.link_shapes = LinkShapes::Capsules;
        let links = robot_links(&m, &vacuum_tool()).unwrap();
        let frames = link_frames(&m, &[0.0; 6]);
        let v = Vector3::new;
        let expect: [(LinkId, Vector3<f64>, Vector3<f64>); N_LINKS] = [
            (LinkId::Base, v(0.0, 0.0, 0.001), v(0.0, 0.0, 0.1273)),
            (
                LinkId::Shoulder,
                v(0.0, 0.0, 0.1273),
                v(0.0, -0.220941, 0.1273),
            ),
            (
                LinkId::UpperArm,
                v(0.0, -0.220941, 0.1273),
                v(-0.612, -0.220941, 0.1273),
            ),
            (
                LinkId::Elbow,
                v(-0.612, -0.049041, 0.1273),
                v(-0.612, -0.220941, 0.1273),
            ),
            (
                LinkId::Forearm,
                v(-0.612, -0.049041, 0.1273),
                v(-1.1843, -0.049041, 0.1273),
            ),
            (
                LinkId::Wrist1,
                v(-1.1843, -0.049041, 0.1273),
                v(-1.1843, -0.163941, 0.1273),
            ),
            (
                LinkId::Wrist2,
                v(-1.1843, -0.163941, 0.1273),
                v(-1.1843, -0.163941, 0.0116),
            ),
            (
                LinkId::Wrist3,
                v(-1.1843, -0.163941, 0.0116),
                v(-1.1843, -0.163941 - (0.0922 - 0.046), 0.0116),
            ),
            (
                LinkId::Gripper,
                v(-1.1843, -0.256141, 0.0116),
                v(-1.1843, -0.376141, 0.0116),
            ),
            (
                LinkId::Tip,
                v(-1.1843, -0.376141, 0.0116),
                v(-1.1843, -0.376141, 0.0116),
            ),
        ];
        // The gripper body and the tip are convex pieces (the tool as the simulation
        // builds it) under bounding capsules of their own.
        for (link, (id, a, b)) in links
            .iter()
            .zip(expect)
            .filter(|(l, _)| !matches!(l.id, LinkId::Gripper | LinkId::Tip))
        {
            assert_eq!(link.id, id);
            let (pa, pb) = ends(link, &frames);
            assert!((pa - a).norm() < 1e-12, "{id}: start {pa} != {a}");
            assert!((pb - b).norm() < 1e-12, "{id}: end {pb} != {b}");
        }
        // The wrist-3 capsule's cap ends exactly at the flange face.
        let flange = frames[6].translation.vector;
        let (_, w3_end) = ends(&links[LinkId::Wrist3.index()], &frames);
        assert!(((flange - w3_end).norm() - 0.046).abs() < 1e-12);
    }

    #[test]
    fn adjacency_is_symmetric_and_has_ten_pairs() {
        let mut n = 0;
        for (i, a) in LinkId::ALL.iter().enumerate() {
            for b in &LinkId::ALL[i + 1..] {
                assert_eq!(adjacent(*a, *b), adjacent(*b, *a));
                n += usize::from(adjacent(*a, *b));
            }
        }
        assert_eq!(n, 10);
        assert!(!adjacent(LinkId::UpperArm, LinkId::Forearm));
        assert!(!adjacent(LinkId::Shoulder, LinkId::Wrist1));
    }

    #[test]
    fn bad_gripper_is_a_typed_error() {
        let mut tool = vacuum_tool();
        tool.gripper.body_length_m = -0.1;
        let err = robot_links(&RobotModel::ur10(), &tool).unwrap_err();
        assert!(matches!(
            err,
            CollisionError::BadLength {
                what: "body_length_m",
                ..
            }
        ));
    }
}
