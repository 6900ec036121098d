//! The collision model of one cell: robot links, cell bodies, the pairs to check, and
//! the queries (boolean with early exit, full report with clearances).

use parry3d_f64::shape::SharedShape;

use crate::kinematics::link_frames;
use crate::math::{Iso3, Joints, Matrix3, Point3, Vector3, pose_to_parry_from_rt};
use crate::model::{Cell, Obstacle, RobotModel};

use super::CollisionError;
use super::cell_bodies::{BodyKind, CellBody, cell_bodies, obstacle_body};
use super::hull::{AxisMemo, axis_bound_m, gjk_m};
use super::narrow::{
    Need, Solid, WorldLink, aabb_gap_m, aabb_overlap, link_body_m, link_link_m, pieces_body_m,
    pieces_min_z_m, solids_m,
};
use super::report::{CellPair, CollisionReport, LinkPair};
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

    /// Places every link in the world for `q`: DH frames (world), primitive ends,
    /// bounding boxes and, for cylinders, the parry pose.
    fn place(&self, q: &Joints, s: &mut Scratch) {
        let wb = &self.robot.world_from_base;
        let mut rot = *wb.rotation.to_rotation_matrix().matrix();
        let mut pos = wb.translation.vector;
        if let Some(b) = &self.robot.base_from_dh0 {
            pos += rot * b.translation.vector;
            rot *= b.rotation.to_rotation_matrix().matrix();
        }
        s.rot[0] = rot;
        s.pos[0] = pos;
        for i in 0..6 {
            crate::kinematics::dh_step(&mut rot, &mut pos, &self.robot.dh[i], q[i]);
            if i == 5 {
                crate::kinematics::dh_finish(&self.robot, &mut rot, &mut pos);
            }
            s.rot[i + 1] = rot;
            s.pos[i + 1] = pos;
        }
        for (k, l) in self.local.iter().enumerate() {
            let r = &s.rot[l.frame];
            let p = &s.pos[l.frame];
            let w = &mut s.links[k];
            w.a = r * l.a + p;
            w.b = r * l.b + p;
            w.radius_m = l.radius_m;
            w.cylinder = l.cylinder;
            if l.cylinder {
                // parry cylinder: local y = frame z; local z = −frame y.
                let shape_rot =
                    Matrix3::from_columns(&[r.column(0).into(), r.column(2).into(), -r.column(1)]);
                w.pose = pose_to_parry_from_rt(&shape_rot, &(0.5 * (w.a + w.b)));
            }
            w.update_aabb();
        }
    }

    /// Clearance (m) between link `k`, placed in `s`, and `body` (floors included): to
    /// the link's pieces, after its bounding primitive (which contains them) has not
    /// settled the question.
    #[inline]
    fn link_body(&self, k: usize, s: &Scratch, body: &CellBody, need: Need) -> f64 {
        let link = &self.links[k];
        let l = &s.links[k];
        if link.pieces.is_empty() {
            return link_body_m(l, &*link.shape, body, need.for_primitive());
        }
        let cutoff_m = need.cutoff_m();
        if cutoff_m > f64::NEG_INFINITY {
            let bound = link_body_m(l, &*link.shape, body, Need::Below { margin_m: cutoff_m });
            if bound > cutoff_m {
                return bound;
            }
        }
        let (rot, pos) = (&s.rot[link.frame], &s.pos[link.frame]);
        if let Some(z) = body.floor_z_m {
            return pieces_min_z_m(&link.pieces, rot, pos) - z;
        }
        let frame_pose = pose_to_parry_from_rt(rot, pos);
        pieces_body_m(&link.pieces, &frame_pose, rot, pos, body, need)
    }

    /// Lowest world z (m) of link `k`, placed in `s`.
    #[inline]
    fn link_min_z_m(&self, k: usize, s: &Scratch) -> f64 {
        let link = &self.links[k];
        if link.pieces.is_empty() {
            s.links[k].min_z_m()
        } else {
            pieces_min_z_m(&link.pieces, &s.rot[link.frame], &s.pos[link.frame])
        }
    }

    /// Clearance (m) between links `i` and `j`, placed in `s`.
    #[inline]
    fn link_link(&self, i: usize, j: usize, s: &Scratch, need: Need) -> f64 {
        let (a, b) = (&self.links[i], &self.links[j]);
        let (l1, l2) = (&s.links[i], &s.links[j]);
        if a.pieces.is_empty() && b.pieces.is_empty() {
            return link_link_m(l1, &*a.shape, l2, &*b.shape, need.for_primitive());
        }
        let cutoff_m = need.cutoff_m();
        if cutoff_m > f64::NEG_INFINITY {
            let bound = link_link_m(
                l1,
                &*a.shape,
                l2,
                &*b.shape,
                Need::Below { margin_m: cutoff_m },
            );
            if bound > cutoff_m {
                return bound;
            }
        }
        solids_m(&solid(a, l1, s), &solid(b, l2, s), need)
    }

    /// [`Self::link_link`] with `Need::ExactBelow { above_m }` for one check of a path,
    /// when both links are convex pieces: each pair of pieces is first bounded by the
    /// gap along its separating axis at the path's last measurement, and measured (GJK
    /// from that axis) only when the bound does not settle it. `None` when a link has
    /// no pieces or two pieces intersect (then measure with [`Self::link_link`], which
    /// gives the depth).
    fn link_link_along(
        &self,
        i: usize,
        j: usize,
        s: &Scratch,
        above_m: f64,
        moved_m: f64,
        axes: &mut [AxisMemo],
    ) -> Option<f64> {
        let (a, b) = (&self.links[i], &self.links[j]);
        let usable =
            |l: &RobotLink| !l.pieces.is_empty() && l.pieces.iter().all(|p| !p.hull.is_empty());
        if !usable(a) || !usable(b) {
            return None;
        }
        let bound = link_link_m(
            &s.links[i],
            &*a.shape,
            &s.links[j],
            &*b.shape,
            Need::Below {
                margin_m: above_m.max(0.0),
            },
        );
        if above_m > 0.0 && bound > above_m {
            return Some(bound);
        }
        let pose_a = pose_to_parry_from_rt(&s.rot[a.frame], &s.pos[a.frame]);
        let pose_b = pose_to_parry_from_rt(&s.rot[b.frame], &s.pos[b.frame]);
        let a_from_b = pose_a.inv_mul(&pose_b);
        let mut best = f64::INFINITY;
        for (ka, pa) in a.pieces.iter().enumerate() {
            for (kb, pb) in b.pieces.iter().enumerate() {
                let memo = &mut axes[ka * self.piece_stride + kb];
                let cut_m = above_m.min(best).max(0.0);
                // The pieces' last bound less the motion since, then the gap along the
                // last axis, then GJK.
                let moved_lb = memo.key_m - moved_m - MEMO_SLACK_M;
                if moved_lb > cut_m {
                    best = best.min(moved_lb);
                    continue;
                }
                let lb = axis_bound_m(&pa.hull, &pb.hull, &a_from_b, memo);
                let c = if lb > cut_m {
                    lb
                } else {
                    gjk_m(&pa.hull, &pb.hull, &a_from_b, cut_m, true, memo)?
                };
                memo.key_m = memo.key_m.max(c + moved_m);
                best = best.min(c);
            }
        }
        Some(best)
    }

    /// Whether links `i` and `j` are within `margin_m`, when both are convex pieces: a
    /// pair of pieces clear of the margin along its remembered axis is clear; the rest
    /// are measured by GJK from parry's start direction.
    /// `None` when a link has no pieces.
    fn link_link_within(
        &self,
        i: usize,
        j: usize,
        s: &Scratch,
        margin_m: f64,
        axes: &mut [AxisMemo],
    ) -> Option<bool> {
        let (a, b) = (&self.links[i], &self.links[j]);
        let usable =
            |l: &RobotLink| !l.pieces.is_empty() && l.pieces.iter().all(|p| !p.hull.is_empty());
        if !usable(a) || !usable(b) {
            return None;
        }
        let bound = link_link_m(
            &s.links[i],
            &*a.shape,
            &s.links[j],
            &*b.shape,
            Need::Below { margin_m },
        );
        if bound > margin_m {
            return Some(false);
        }
        let pose_a = pose_to_parry_from_rt(&s.rot[a.frame], &s.pos[a.frame]);
        let pose_b = pose_to_parry_from_rt(&s.rot[b.frame], &s.pos[b.frame]);
        let a_from_b = pose_a.inv_mul(&pose_b);
        for (ka, pa) in a.pieces.iter().enumerate() {
            for (kb, pb) in b.pieces.iter().enumerate() {
                let memo = &mut axes[ka * self.piece_stride + kb];
                if axis_bound_m(&pa.hull, &pb.hull, &a_from_b, memo) > margin_m {
                    continue;
                }
                match gjk_m(
                    &pa.hull,
                    &pb.hull,
                    &a_from_b,
                    margin_m.max(0.0),
                    false,
                    memo,
                ) {
                    Some(d) if d > margin_m => {}
                    _ => return Some(true),
                }
            }
        }
        Some(false)
    }

    /// `true` when the robot at `q` (rad) touches any cell body or two non-adjacent
    /// links touch (clearance ≤ 0). Allocation-free, exits at the first hit.
    #[inline]
    pub fn in_collision(&self, q: &Joints, scratch: &mut Scratch) -> bool {
        self.in_collision_within(q, 0.0, scratch)
    }

    /// `true` when any checked pair is closer than `margin_m` (clearance ≤ margin).
    /// With `margin_m = 0` this is [`Self::in_collision`].
    pub fn in_collision_within(&self, q: &Joints, margin_m: f64, scratch: &mut Scratch) -> bool {
        if self
            .base_clearance
            .is_some_and(|b| b.clearance_m <= margin_m)
        {
            return true;
        }
        if margin_m > CANDIDATE_SLACK_M {
            return self.report_within(q, margin_m, scratch);
        }
        self.place(q, scratch);
        let links = &scratch.links;
        // Cheapest and most common first: the floor, then the arm folding into itself,
        // then the fixtures.
        for &z in &self.floors_z_m {
            let low = (1..N_LINKS).any(|k| {
                links[k].min_z_m() - z <= margin_m && self.link_min_z_m(k, scratch) - z <= margin_m
            });
            if low {
                return true;
            }
        }
        let slots = self.piece_stride * self.piece_stride;
        let mut axes = std::mem::take(&mut scratch.axes);
        if axes.len() != self.self_pairs.len() * slots {
            axes.clear();
            axes.resize(self.self_pairs.len() * slots, AxisMemo::default());
        }
        let mut hit = false;
        for (p, &(i, j)) in self.self_pairs.iter().enumerate() {
            let links = &scratch.links;
            let (l1, l2) = (&links[i as usize], &links[j as usize]);
            if !aabb_overlap(&l1.lo, &l1.hi, &l2.lo, &l2.hi, margin_m) {
                continue;
            }
            let (i, j) = (i as usize, j as usize);
            let within = self
                .link_link_within(
                    i,
                    j,
                    scratch,
                    margin_m,
                    &mut axes[p * slots..(p + 1) * slots],
                )
                .unwrap_or_else(|| {
                    self.link_link(i, j, scratch, Need::Below { margin_m }) <= margin_m
                });
            if within {
                hit = true;
                break;
            }
        }
        scratch.axes = axes;
        if hit {
            return true;
        }
        let links = &scratch.links;
        for (k, cands) in self.candidates.iter().enumerate() {
            let l = &links[k];
            for &b in cands {
                let bounds = &self.bounds[b as usize];
                if !aabb_overlap(&l.lo, &l.hi, &bounds.lo, &bounds.hi, margin_m) {
                    continue;
                }
                let body = &self.bodies[b as usize];
                if self.link_body(k, scratch, body, Need::Below { margin_m }) <= margin_m {
                    return true;
                }
            }
        }
        false
    }

    fn report_within(&self, q: &Joints, margin_m: f64, scratch: &mut Scratch) -> bool {
        let r = self.report(q, scratch);
        r.in_collision
            || r.min_clearance.is_some_and(|p| p.clearance_m <= margin_m)
            || r.min_self_clearance
                .is_some_and(|p| p.clearance_m <= margin_m)
    }

    /// The full result for `q` (rad): every pair in collision, the smallest robot–cell
    /// clearance and the smallest self-clearance, each with its pair.
    pub fn report(&self, q: &Joints, scratch: &mut Scratch) -> CollisionReport {
        self.place(q, scratch);
        let links = &scratch.links;
        let mut out = CollisionReport {
            cell_contacts: self.base_contacts.clone(),
            ..Default::default()
        };
        for &(i, j) in &self.self_pairs {
            let (l1, l2) = (&links[i as usize], &links[j as usize]);
            let gap_m = aabb_gap_m(&l1.lo, &l1.hi, &l2.lo, &l2.hi);
            if gap_m > 0.0
                && out
                    .min_self_clearance
                    .is_some_and(|p| p.clearance_m <= gap_m)
            {
                continue;
            }
            let above_m = out
                .min_self_clearance
                .map_or(f64::INFINITY, |p| p.clearance_m);
            let c = self.link_link(
                i as usize,
                j as usize,
                scratch,
                Need::ExactBelow { above_m },
            );
            let pair = LinkPair {
                a: LinkId::ALL[i as usize],
                b: LinkId::ALL[j as usize],
                clearance_m: c,
            };
            record(pair, &mut out.self_contacts, &mut out.min_self_clearance);
        }
        // Every body against every moving link: the reach-based candidate lists are only
        // valid for the boolean test, not for the minimum.
        for (k, l) in links.iter().enumerate().skip(1) {
            for (b, body) in self.bodies.iter().enumerate() {
                if body.floor_z_m.is_none() {
                    let bounds = &self.bounds[b];
                    let gap_m = aabb_gap_m(&l.lo, &l.hi, &bounds.lo, &bounds.hi);
                    if gap_m > 0.0 && out.min_clearance.is_some_and(|p| p.clearance_m <= gap_m) {
                        continue;
                    }
                }
                let above_m = out.min_clearance.map_or(f64::INFINITY, |p| p.clearance_m);
                let c = self.link_body(k, scratch, body, Need::ExactBelow { above_m });
                let pair = CellPair {
                    link: LinkId::ALL[k],
                    body: b,
                    clearance_m: c,
                };
                record(pair, &mut out.cell_contacts, &mut out.min_clearance);
            }
        }
        out.cell_contacts.sort_by_key(|c| (c.link, c.body));
        out.in_collision = !out.cell_contacts.is_empty() || !out.self_contacts.is_empty();
        out
    }

    /// The smallest robot–cell clearance at `q` (rad) among the pairs `keep(link, body)`
    /// accepts, the base column included; `None` when it accepts none. Reports use it
    /// to leave out the pairs whose distance no configuration changes, and to check
    /// those once.
    pub fn min_clearance_where(
        &self,
        q: &Joints,
        scratch: &mut Scratch,
        keep: impl Fn(LinkId, &CellBody) -> bool,
    ) -> Option<CellPair> {
        self.place(q, scratch);
        let mut best: Option<CellPair> = None;
        for (k, l) in scratch.links.iter().enumerate() {
            let link = LinkId::ALL[k];
            for (b, body) in self.bodies.iter().enumerate() {
                if !keep(link, body) {
                    continue;
                }
                if body.floor_z_m.is_none() {
                    let bounds = &self.bounds[b];
                    let gap_m = aabb_gap_m(&l.lo, &l.hi, &bounds.lo, &bounds.hi);
                    if gap_m > 0.0 && best.is_some_and(|p| p.clearance_m <= gap_m) {
                        continue;
                    }
                }
                let c = self.link_body(k, scratch, body, Need::Exact);
                if best.is_none_or(|p| c < p.clearance_m) {
                    best = Some(CellPair {
                        link,
                        body: b,
                        clearance_m: c,
                    });
                }
            }
        }
        best
    }

    /// [`Self::min_clearance_where`] piece by piece: the smallest robot–cell clearance
    /// at `q` (rad) among the (link, piece, body) triples `keep` accepts, with the
    /// piece's index in the link's [`RobotLink::pieces`] (a link that is its primitive
    /// has the one piece 0). Reports use it to leave out one piece of a link (a housing
    /// centred on a joint's axis) while the link's other pieces still count.
    pub fn closest_piece_where(
        &self,
        q: &Joints,
        scratch: &mut Scratch,
        keep: impl Fn(LinkId, usize, &CellBody) -> bool,
    ) -> Option<(CellPair, usize)> {
        self.place(q, scratch);
        let mut best: Option<(CellPair, usize)> = None;
        for (k, l) in scratch.links.iter().enumerate() {
            let link = LinkId::ALL[k];
            let n_pieces = self.links[k].pieces.len().max(1);
            for (b, body) in self.bodies.iter().enumerate() {
                for piece in 0..n_pieces {
                    if !keep(link, piece, body) {
                        continue;
                    }
                    if body.floor_z_m.is_none() {
                        let bounds = &self.bounds[b];
                        let gap_m = aabb_gap_m(&l.lo, &l.hi, &bounds.lo, &bounds.hi);
                        if gap_m > 0.0 && best.is_some_and(|(p, _)| p.clearance_m <= gap_m) {
                            continue;
                        }
                    }
                    let c = self.piece_body(k, piece, scratch, body);
                    if best.is_none_or(|(p, _)| c < p.clearance_m) {
                        let pair = CellPair {
                            link,
                            body: b,
                            clearance_m: c,
                        };
                        best = Some((pair, piece));
                    }
                }
            }
        }
        best
    }

    /// Exact clearance (m) between piece `piece` of link `k`, placed in `s`, and `body`
    /// (the link's primitive when it has no pieces).
    fn piece_body(&self, k: usize, piece: usize, s: &Scratch, body: &CellBody) -> f64 {
        let link = &self.links[k];
        let Some(p) = link.pieces.get(piece) else {
            return link_body_m(&s.links[k], &*link.shape, body, Need::Exact);
        };
        let one = std::slice::from_ref(p);
        let (rot, pos) = (&s.rot[link.frame], &s.pos[link.frame]);
        if let Some(z) = body.floor_z_m {
            return pieces_min_z_m(one, rot, pos) - z;
        }
        let frame_pose = pose_to_parry_from_rt(rot, pos);
        pieces_body_m(one, &frame_pose, rot, pos, body, Need::Exact)
    }
}

/// Slack (m) taken off every bound a [`PathMemo`] derives, for the rounding of the
/// distance queries (parry's GJK and the analytic distances agree with the exact
/// distance to far better than a micrometre).
const MEMO_SLACK_M: f64 = 1e-6;

/// What [`CollisionModel::report_along`] remembers between the checks of one path:
/// per checked pair (self pairs, then each moving link against each body), a lower
/// bound on its clearance, stored as `clearance + travel` at the check it was measured
/// (or bounded by its boxes), so that at travel `T` the pair's clearance is at least
/// `stored − T`. One memo per path; [`PathMemo::default`] knows nothing.
#[derive(Clone, Debug)]
pub struct PathMemo {
    keys: Vec<f64>,
    /// Per self pair, per pair of their pieces (`stride` × `stride` slots): the last
    /// separating axis and support vertices.
    axes: Vec<AxisMemo>,
    /// Per moving link, the smallest key of its pairs with the floors and with the
    /// other bodies (their keys follow different motions).
    rows: [[f64; 2]; N_LINKS],
    /// Pairs measured exactly, over the memo's life (for benchmarks and tests).
    measured: usize,
}

impl Default for PathMemo {
    fn default() -> Self {
        Self {
            keys: Vec::new(),
            axes: Vec::new(),
            rows: [[f64::NEG_INFINITY; 2]; N_LINKS],
            measured: 0,
        }
    }
}

impl PathMemo {
    /// Pairs whose exact distance was computed since the memo was made.
    pub fn measured(&self) -> usize {
        self.measured
    }
}

/// The smallest clearances a [`CollisionModel::report_along`] caller still cares about:
/// pairs certainly at or above them need not be measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlongNeed {
    /// Robot–cell pairs at or above this clearance (m) may be left out of the minimum.
    pub cell_below_m: f64,
    /// Link pairs at or above this clearance (m) may be left out of the minimum.
    pub self_below_m: f64,
}

impl CollisionModel {
    /// [`CollisionModel::report`] for one check of a path, measuring only the pairs that
    /// can matter. `joint_travel_rad` bounds, per joint, the total turn since the path's
    /// first check (`Σ |δqᵢ|` over the steps, never decreasing along one memo's path).
    /// A pair's clearance changes by at most its lever arms times that travel (the
    /// relative motion: for two links, only the joints between them), so a pair is
    /// skipped when a lower bound on its clearance (from `memo`: its last measurement
    /// minus the motion since, or its bounding boxes now) is positive and at or above
    /// `need` or the smallest clearance of its kind already measured at this check.
    ///
    /// What the result holds, against [`CollisionModel::report`] at `q`: the same
    /// contacts (every pair with clearance ≤ 0 is measured); `min_clearance` the same
    /// pair and value whenever the true minimum is below `need.cell_below_m` (otherwise
    /// some pair at or above it, or `None`), and likewise `min_self_clearance`.
    pub fn report_along(
        &self,
        q: &Joints,
        joint_travel_rad: &Joints,
        need: AlongNeed,
        memo: &mut PathMemo,
        scratch: &mut Scratch,
    ) -> CollisionReport {
        let ns = self.self_pairs.len();
        let nb = self.bodies.len();
        let total = ns + (N_LINKS - 1) * nb;
        let slots = self.piece_stride * self.piece_stride;
        if memo.keys.len() != total || memo.axes.len() != ns * slots {
            memo.keys.clear();
            memo.keys.resize(total, f64::NEG_INFINITY);
            memo.axes.clear();
            memo.axes.resize(ns * slots, AxisMemo::default());
            memo.rows = [[f64::NEG_INFINITY; 2]; N_LINKS];
        }
        let travel = |r: &[f64; 6]| -> f64 { (0..6).map(|i| r[i] * joint_travel_rad[i]).sum() };
        let mut out = CollisionReport {
            cell_contacts: self.base_contacts.clone(),
            ..Default::default()
        };
        let mut placed = false;
        // A positive lower bound at or above what is still wanted: the pair cannot be a
        // contact, cannot be the minimum that matters.
        let skip = |lb: f64, below: f64, min: Option<f64>| {
            lb > 0.0 && (lb >= below || min.is_some_and(|m| m <= lb))
        };
        for (p, &(i, j)) in self.self_pairs.iter().enumerate() {
            let moved_m = travel(&self.pair_lever_m[p]);
            let key = &mut memo.keys[p];
            let min = out.min_self_clearance.map(|p| p.clearance_m);
            if skip(*key - moved_m - MEMO_SLACK_M, need.self_below_m, min) {
                continue;
            }
            if !placed {
                self.place(q, scratch);
                placed = true;
            }
            let links = &scratch.links;
            let (l1, l2) = (&links[i as usize], &links[j as usize]);
            let gap_m = aabb_gap_m(&l1.lo, &l1.hi, &l2.lo, &l2.hi);
            if skip(gap_m, need.self_below_m, min) {
                *key = key.max(gap_m + moved_m);
                continue;
            }
            let above_m = min.unwrap_or(f64::INFINITY).min(need.self_below_m);
            let axes = &mut memo.axes[p * slots..(p + 1) * slots];
            let c = self
                .link_link_along(i as usize, j as usize, scratch, above_m, moved_m, axes)
                .unwrap_or_else(|| {
                    self.link_link(
                        i as usize,
                        j as usize,
                        scratch,
                        Need::ExactBelow { above_m },
                    )
                });
            memo.measured += 1;
            *key = c + moved_m;
            let pair = LinkPair {
                a: LinkId::ALL[i as usize],
                b: LinkId::ALL[j as usize],
                clearance_m: c,
            };
            record(pair, &mut out.self_contacts, &mut out.min_self_clearance);
        }
        for k in 1..N_LINKS {
            let moved_m = travel(&self.lever_m[k]);
            let floor_moved_m = travel(&self.floor_lever_m[k]);
            // The whole row first: every key is at least the row's smallest, and no pair
            // of the link moved more than `moved_m`.
            let min = out.min_clearance.map(|p| p.clearance_m);
            let [floor_key, other_key] = memo.rows[k];
            let row_lb = (floor_key - floor_moved_m).min(other_key - moved_m) - MEMO_SLACK_M;
            if skip(row_lb, need.cell_below_m, min) {
                continue;
            }
            let row = ns + (k - 1) * nb..ns + k * nb;
            // The row's smallest keys (floors, other bodies) are gathered as the keys
            // are updated, in body order, for the next check's row test.
            let mut mins = [f64::INFINITY; 2];
            for (b, &is_floor) in self.is_floor.iter().enumerate() {
                if self.constant[k * nb + b] {
                    continue;
                }
                let moved_m = if is_floor { floor_moved_m } else { moved_m };
                let key = &mut memo.keys[row.start + b];
                'pair: {
                    let min = out.min_clearance.map(|p| p.clearance_m);
                    if skip(*key - moved_m - MEMO_SLACK_M, need.cell_below_m, min) {
                        break 'pair;
                    }
                    if !placed {
                        self.place(q, scratch);
                        placed = true;
                    }
                    let l = &scratch.links[k];
                    if !is_floor {
                        let bounds = &self.bounds[b];
                        let gap_m = aabb_gap_m(&l.lo, &l.hi, &bounds.lo, &bounds.hi);
                        if skip(gap_m, need.cell_below_m, min) {
                            *key = key.max(gap_m + moved_m);
                            break 'pair;
                        }
                    }
                    let above_m = min.unwrap_or(f64::INFINITY).min(need.cell_below_m);
                    let c =
                        self.link_body(k, scratch, &self.bodies[b], Need::ExactBelow { above_m });
                    memo.measured += 1;
                    *key = c + moved_m;
                    let pair = CellPair {
                        link: LinkId::ALL[k],
                        body: b,
                        clearance_m: c,
                    };
                    record(pair, &mut out.cell_contacts, &mut out.min_clearance);
                }
                let m = &mut mins[usize::from(!is_floor)];
                *m = m.min(*key);
            }
            memo.rows[k] = mins;
        }
        out.cell_contacts.sort_by_key(|c| (c.link, c.body));
        out.in_collision = !out.cell_contacts.is_empty() || !out.self_contacts.is_empty();
        out
    }
}

/// The solid shapes of link `link`, placed as `l` in `s`.
fn solid<'a>(link: &'a RobotLink, l: &WorldLink, s: &Scratch) -> Solid<'a> {
    let frame_pose = pose_to_parry_from_rt(&s.rot[link.frame], &s.pos[link.frame]);
    Solid {
        pieces: &link.pieces,
        frame_pose,
        primitive: &*link.shape,
        primitive_pose: if l.cylinder { l.pose } else { frame_pose },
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
