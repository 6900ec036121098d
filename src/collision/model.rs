//! The collision model of one cell: robot links, cell bodies, the pairs to check, and
//! the queries (boolean with early exit, full report with clearances).
//!
//! This file holds the model and its scratch space and builds them; [`query`] answers
//! at one configuration and at the checks of a path.

mod query;

pub use query::{AlongNeed, PathMemo};

use parry3d_f64::shape::SharedShape;

use crate::kinematics::link_frames;
use crate::math::{Iso3, Joints, Matrix3, Point3, Vector3};
use crate::model::{Cell, Obstacle, RobotModel};

use super::CollisionError;
use super::cell_bodies::{BodyKind, CellBody, cell_bodies, obstacle_body};
use super::hull::AxisMemo;
use super::narrow::{Need, WorldLink, aabb_gap_m};
use super::report::{CellPair, LinkPair};
use super::robot_links::{
    BASE_LIFT_M, CarriedPart, LinkId, LinkPrimitive, N_LINKS, RobotLink, allowed_pairs, robot_links,
};

/// Bodies farther than a link's reach plus this (m) are never tested against it by the
/// boolean queries; margins larger than this fall back to testing every body.
const CANDIDATE_SLACK_M: f64 = 0.25;

/// Per-worker scratch space for the queries: link frames and world primitives. Create
/// one per rayon worker with [`Scratch::default`]; no query allocates.
#[derive(Clone, Debug)]
pub struct Scratch {
    rot: [Matrix3<f64>; 7],
    pos: [Vector3<f64>; 7],
    links: [WorldLink; N_LINKS],
    /// The boolean queries' separating axes and support vertices per self pair and pair
    /// of pieces (sized at the first query): a bound from any axis is a bound, and the
    /// remembered vertices only change which of two equally high vertices GJK takes.
    axes: Vec<AxisMemo>,
}

impl Default for Scratch {
    fn default() -> Self {
        Self {
            rot: [Matrix3::identity(); 7],
            pos: [Vector3::zeros(); 7],
            links: [WorldLink::default(); N_LINKS],
            axes: Vec::new(),
        }
    }
}

/// A body's world bounding box, kept apart from the body for cache-friendly culling.
#[derive(Clone, Copy, Debug)]
struct Bounds {
    lo: Vector3<f64>,
    hi: Vector3<f64>,
}

/// Link ends in the link's DH frame, for the hot path.
#[derive(Clone, Copy, Debug)]
struct LocalLink {
    frame: usize,
    a: Vector3<f64>,
    b: Vector3<f64>,
    radius_m: f64,
    cylinder: bool,
}

/// The robot plus the cell, ready for queries. Immutable and `Sync`: share one across
/// rayon workers, each with its own [`Scratch`].
#[derive(Clone, Debug)]
pub struct CollisionModel {
    robot: RobotModel,
    links: [RobotLink; N_LINKS],
    local: [LocalLink; N_LINKS],
    bodies: Vec<CellBody>,
    bounds: Vec<Bounds>,
    /// Per moving link, the non-floor bodies it can reach at all (sphere around the
    /// shoulder).
    candidates: [Vec<u32>; N_LINKS],
    /// Heights of the floor bodies (m), tested first and analytically.
    floors_z_m: Vec<f64>,
    /// Per body: whether it is a floor (kept apart from the bodies for the hot loops).
    is_floor: Vec<bool>,
    /// Non-adjacent link pairs, in (a, b) order.
    self_pairs: Vec<(u8, u8)>,
    /// The base column's world primitive (static).
    base_world: WorldLink,
    /// Cell bodies in collision with the static base column (never the floor).
    base_contacts: Vec<CellPair>,
    base_clearance: Option<CellPair>,
    /// Per link, per body (`link · bodies + body`): whether no configuration changes
    /// the pair's distance ([`CollisionModel::pair_is_constant`]).
    constant: Vec<bool>,
    /// Per link, per joint: the lever arm `rᵢ` (m), a bound on the distance from joint
    /// `i`'s axis to any point of the link (0 for the joints that do not move it); the
    /// bound of `crate::motion::path`, link by link.
    lever_m: [[f64; 6]; N_LINKS],
    /// The same for the link's height above a floor: joint 0 turns about the vertical
    /// when the base stands upright, which changes no height.
    floor_lever_m: [[f64; 6]; N_LINKS],
    /// Per self pair: the lever arms of the joints between the two links (only they
    /// move one link relative to the other), on the distal link.
    pair_lever_m: Vec<[f64; 6]>,
    /// The most pieces of any link ([`PathMemo`]'s slots per self pair are its square).
    piece_stride: usize,
}

impl CollisionModel {
    /// Builds the model of a cell: the robot's links with its tool, and every cell body.
    pub fn new(cell: &Cell) -> Result<Self, CollisionError> {
        let links = robot_links(&cell.robot, &cell.tool)?;
        Self::from_parts(&cell.robot, links, cell_bodies(cell)?)
    }

    /// This model with the tool carrying `part` ([`super::robot_links_carrying`]): for
    /// the moves that carry it. The cell's bodies are shared.
    pub fn carrying(&self, cell: &Cell, part: &CarriedPart) -> Result<Self, CollisionError> {
        let links = super::robot_links_carrying(&cell.robot, &cell.tool, part)?;
        Self::from_parts(&cell.robot, links, self.bodies.clone())
    }

    /// This model's robot links (the robot's and the tool's geometry, as built) in
    /// `cell`: the cell's base pose and bodies. For a cell that differs from this
    /// model's only in where its fixtures or the robot's base stand (a fix candidate),
    /// this equals [`CollisionModel::new`] of it without rebuilding the links.
    pub fn relocated(&self, cell: &Cell) -> Result<Self, CollisionError> {
        Self::from_parts(&cell.robot, self.links.clone(), cell_bodies(cell)?)
    }

    /// This model's robot links with `other`'s base pose and bodies (shared, not
    /// rebuilt): [`CollisionModel::relocated`] when the bodies are built already.
    pub fn with_bodies_of(&self, other: &CollisionModel) -> Result<Self, CollisionError> {
        Self::from_parts(&other.robot, self.links.clone(), other.bodies.clone())
    }

    /// Builds the model of the robot alone: the cell's robot and tool, and its floor
    /// (when the cell has one) as the only body; the fixtures are left out
    /// (`workspace --robot-only`).
    pub fn robot_only(cell: &Cell) -> Result<Self, CollisionError> {
        let links = robot_links(&cell.robot, &cell.tool)?;
        let bodies = match cell.floor_z_m {
            Some(z) => vec![CellBody::floor(z)?],
            None => Vec::new(),
        };
        Self::from_parts(&cell.robot, links, bodies)
    }

    /// Builds a model from robot links and an explicit list of bodies.
    pub fn from_parts(
        robot: &RobotModel,
        links: [RobotLink; N_LINKS],
        bodies: Vec<CellBody>,
    ) -> Result<Self, CollisionError> {
        let t = robot.world_from_base.translation.vector;
        if !t.iter().all(|v| v.is_finite()) {
            return Err(CollisionError::BadPose {
                body: "robot base".into(),
            });
        }
        let local = links.each_ref().map(|l| {
            let frame = l.frame;
            match l.primitive {
                LinkPrimitive::Capsule {
                    a_frame,
                    b_frame,
                    radius_m,
                } => LocalLink {
                    frame,
                    a: a_frame.coords,
                    b: b_frame.coords,
                    radius_m,
                    cylinder: false,
                },
                LinkPrimitive::Cylinder {
                    z0_m,
                    z1_m,
                    radius_m,
                } => LocalLink {
                    frame,
                    a: Vector3::new(0.0, 0.0, z0_m),
                    b: Vector3::new(0.0, 0.0, z1_m),
                    radius_m,
                    cylinder: true,
                },
            }
        });
        let mut self_pairs = Vec::new();
        let allowed = allowed_pairs(robot, &links);
        for i in 0..N_LINKS {
            for j in i + 1..N_LINKS {
                if !allowed[i][j] {
                    self_pairs.push((i as u8, j as u8));
                }
            }
        }
        let mut step_m: Vec<f64> = robot.dh.iter().map(|r| r.a_m.abs() + r.d_m.abs()).collect();
        if let Some(f) = &robot.dh6_from_flange {
            step_m[5] += f.translation.vector.norm();
        }
        let lever_m: [[f64; 6]; N_LINKS] = links.each_ref().map(|l| {
            let f = l.frame;
            std::array::from_fn(|i| {
                if i < f {
                    step_m[i..f].iter().sum::<f64>() + l.primitive.extent_from_origin_m()
                } else {
                    0.0
                }
            })
        });
        let z_world = robot.world_from_base.rotation * Vector3::z();
        let upright = z_world.x == 0.0 && z_world.y == 0.0;
        let floor_lever_m = lever_m.map(|mut r| {
            if upright {
                r[0] = 0.0;
            }
            r
        });
        let pair_lever_m = self_pairs
            .iter()
            .map(|&(i, j)| {
                let (fi, fj) = (links[i as usize].frame, links[j as usize].frame);
                let (lo, hi, distal) = if fi <= fj { (fi, fj, j) } else { (fj, fi, i) };
                let r = &lever_m[distal as usize];
                std::array::from_fn(|k| if (lo..hi).contains(&k) { r[k] } else { 0.0 })
            })
            .collect();
        let piece_stride = links.iter().map(|l| l.pieces.len()).max().unwrap_or(0);
        let mut model = Self {
            piece_stride,
            lever_m,
            floor_lever_m,
            pair_lever_m,
            robot: robot.clone(),
            links,
            local,
            bodies: Vec::new(),
            bounds: Vec::new(),
            candidates: Default::default(),
            floors_z_m: Vec::new(),
            is_floor: Vec::new(),
            self_pairs,
            base_world: WorldLink::default(),
            base_contacts: Vec::new(),
            base_clearance: None,
            constant: Vec::new(),
        };
        let mut scratch = Scratch::default();
        model.place(&[0.0; 6], &mut scratch);
        model.base_world = scratch.links[LinkId::Base.index()];
        for body in bodies {
            model.push_body(body);
        }
        Ok(model)
    }

    /// This model with one more obstacle.
    pub fn with_extra_obstacle(&self, obstacle: &Obstacle) -> Result<Self, CollisionError> {
        Ok(self.with_body(obstacle_body(obstacle)?))
    }

    /// This model with one more body.
    pub fn with_body(&self, body: CellBody) -> Self {
        let mut m = self.clone();
        m.push_body(body);
        m
    }

    fn push_body(&mut self, body: CellBody) {
        let index = self.bodies.len();
        let (lo, hi) = body.aabb_world();
        let bounds = Bounds {
            lo: lo.coords,
            hi: hi.coords,
        };
        // Reach of each moving link from the shoulder: |shoulder → frame origin| is at
        // most the sum of the DH lengths up to that frame; add the primitive's extent.
        let origin_reach_m = self.robot.frame_reach_from_shoulder_m();
        let shoulder_world =
            self.robot.world_from_base * Point3::from(Vector3::from(self.robot.shoulder_base_m()));
        let s = shoulder_world.coords;
        if let Some(z) = body.floor_z_m {
            self.floors_z_m.push(z);
        }
        for (k, link) in self.links.iter().enumerate() {
            if body.floor_z_m.is_some() {
                break;
            }
            if link.id == LinkId::Base {
                continue;
            }
            let reach_m = origin_reach_m[link.frame] + link.primitive.extent_from_origin_m();
            let gap_m = aabb_gap_m(&s, &s, &bounds.lo, &bounds.hi);
            if gap_m <= reach_m + CANDIDATE_SLACK_M {
                self.candidates[k].push(index as u32);
            }
        }
        // The base column is static: check it once. The floor is allowed against it.
        if body.floor_z_m.is_none() {
            let mut scratch = Scratch::default();
            self.place(&[0.0; 6], &mut scratch);
            let c = self.link_body(LinkId::Base.index(), &scratch, &body, Need::Exact);
            let pair = CellPair {
                link: LinkId::Base,
                body: index,
                clearance_m: c,
            };
            record(pair, &mut self.base_contacts, &mut self.base_clearance);
        }
        self.is_floor.push(body.floor_z_m.is_some());
        self.bodies.push(body);
        self.bounds.push(bounds);
        let nb = self.bodies.len();
        self.constant = (0..N_LINKS * nb)
            .map(|i| self.pair_is_constant(LinkId::ALL[i / nb], &self.bodies[i % nb]))
            .collect();
    }

    /// Whether no configuration changes the distance between robot link `link` and cell
    /// body `body`: the link is fixed in the base frame (the base column, DH frame 0), or
    /// the base stands upright and only joint 1 (about the vertical) moves the link while
    /// the body is a horizontal plane under it: the floor, or the body the base column
    /// stands on ([`Self::is_seat`]). Decided from the link's DH frame and the body's
    /// kind, never from names. Paths leave these pairs out
    /// ([`Self::report_along`]): they are checked once, as the layout.
    pub fn pair_is_constant(&self, link: LinkId, body: &CellBody) -> bool {
        match link.frame() {
            0 => true,
            1 => {
                let z_world = self.robot.world_from_base.rotation * crate::math::Vector3::z();
                let upright = z_world.x.abs() < 1e-12 && z_world.y.abs() < 1e-12 && z_world.z > 0.0;
                upright && (body.kind == BodyKind::Floor || self.is_seat(body))
            }
            _ => false,
        }
    }

    /// Whether the base column stands on `body`: the nearest body to the column, within
    /// [`BASE_LIFT_M`] of it (a mounting plate or pedestal, whose top face the column's
    /// axis passes through).
    pub fn is_seat(&self, body: &CellBody) -> bool {
        self.base_clearance.is_some_and(|p| {
            p.clearance_m > 0.0
                && p.clearance_m <= BASE_LIFT_M + 1e-6
                && std::ptr::eq(&self.bodies[p.body], body)
        })
    }

    /// The robot model the links were built for.
    pub fn robot(&self) -> &RobotModel {
        &self.robot
    }

    /// Per link ([`LinkId::index`] order), per joint: the lever arm (m), a bound on the
    /// distance from the joint's axis to any point of the link, tool included (0 for
    /// the joints that do not move it): `rᵢ = Σ_{k=i}^{f−1} (|a_k| + |d_k|) + extent`
    /// for a link in DH frame `f > i`.
    pub fn link_lever_arms_m(&self) -> &[[f64; 6]; N_LINKS] {
        &self.lever_m
    }

    /// The robot's collision links (shapes and primitives in their DH frames).
    pub fn links(&self) -> &[RobotLink; N_LINKS] {
        &self.links
    }

    /// Every cell body: id, kind, shape, world pose.
    pub fn bodies(&self) -> &[CellBody] {
        &self.bodies
    }

    /// Clearance between the static base column and the nearest cell body other than the
    /// floor (m), the same for every configuration.
    pub fn base_clearance(&self) -> Option<CellPair> {
        self.base_clearance
    }

    /// The non-adjacent link pairs that are checked, in (a, b) order.
    pub fn self_pairs(&self) -> impl Iterator<Item = (LinkId, LinkId)> + '_ {
        self.self_pairs
            .iter()
            .map(|&(a, b)| (LinkId::ALL[a as usize], LinkId::ALL[b as usize]))
    }

    /// The shapes that are the robot (each link's pieces, or its primitive when it has
    /// none) and their world poses, `world_from_shape`, for configuration `q` (rad), in
    /// link order. The renderer uses these.
    pub fn robot_shapes(&self, q: &Joints) -> Vec<(LinkId, &SharedShape, Iso3)> {
        let frames = link_frames(&self.robot, q);
        let world_from_base = self.robot.world_from_base;
        let mut out = Vec::new();
        for l in &self.links {
            for (shape, frame_from_shape) in l.solid_shapes() {
                out.push((
                    l.id,
                    shape,
                    world_from_base * frames[l.frame] * frame_from_shape,
                ));
            }
        }
        out
    }

    /// The first robot link (in kinematic order) at joints `q` (rad) that the segment
    /// `from → to` (world) passes through: a line of sight the arm blocks.
    pub fn robot_blocks_segment(
        &self,
        q: &Joints,
        from: &Point3<f64>,
        to: &Point3<f64>,
    ) -> Option<LinkId> {
        use parry3d_f64::query::Ray;
        let dir = to - from;
        let ray = Ray::new(
            crate::math::point_to_parry(from),
            crate::math::vec_to_parry(&dir),
        );
        self.robot_shapes(q)
            .into_iter()
            .find(|(_, shape, world_from_shape)| {
                shape
                    .cast_ray(&crate::math::to_parry(world_from_shape), &ray, 1.0, true)
                    .is_some()
            })
            .map(|(id, _, _)| id)
    }

    /// A link's name in reports: a preset's (`upper arm`, `wrist 2`), or the URDF link its
    /// first piece comes from; the tool's `gripper` and `tcp tip` either way.
    pub fn link_name(&self, id: LinkId) -> &str {
        self.links[id.index()].name.as_deref().unwrap_or(id.name())
    }

    /// "a hits b" for a self-contact.
    pub fn describe_links(&self, pair: &LinkPair) -> String {
        format!("{} hits {}", self.link_name(pair.a), self.link_name(pair.b))
    }

    /// "a – b, clearance 0.0163 m" for a self pair.
    pub fn describe_self_clearance(&self, pair: &LinkPair) -> String {
        format!(
            "{} – {}, clearance {:.4} m",
            self.link_name(pair.a),
            self.link_name(pair.b),
            pair.clearance_m
        )
    }

    /// A one-line description of a robot–cell pair: "forearm hits bin 'red'
    /// (bin:red/wall+x), clearance −0.012 m".
    pub fn describe(&self, pair: &CellPair) -> String {
        self.describe_as(pair, self.link_name(pair.link))
    }

    /// [`CollisionModel::describe`] with the link named `link` (the tool tip holding
    /// a part is named for both).
    pub fn describe_as(&self, pair: &CellPair, link: &str) -> String {
        let body = &self.bodies[pair.body];
        let verb = if pair.clearance_m <= 0.0 {
            "hits"
        } else {
            "is clear of"
        };
        format!(
            "{link} {verb} {} ({}), clearance {:.4} m",
            body.kind, body.id, pair.clearance_m
        )
    }
}

/// A pair with its clearance: a contact when ≤ 0, and a candidate for the minimum.
trait Clearance: Copy {
    fn clearance_m(&self) -> f64;
}

impl Clearance for CellPair {
    fn clearance_m(&self) -> f64 {
        self.clearance_m
    }
}

impl Clearance for LinkPair {
    fn clearance_m(&self) -> f64 {
        self.clearance_m
    }
}

/// Files a measured pair: into `contacts` when touching, into `min` when closest so far.
fn record<P: Clearance>(pair: P, contacts: &mut Vec<P>, min: &mut Option<P>) {
    let c = pair.clearance_m();
    if c <= 0.0 {
        contacts.push(pair);
    }
    if min.is_none_or(|m| c < m.clearance_m()) {
        *min = Some(pair);
    }
}
