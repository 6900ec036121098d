//! The tool as collision geometry: the gripper body, the cup or the fingers, and a
//! carried part.

use std::f64::consts::FRAC_PI_2;

use parry3d_f64::shape::SharedShape;

use crate::math::{Iso3, Point3, Translation3, UnitQuaternion, Vector3, vec_to_parry};
use crate::model::{Cell, Gripper, GripperKind, Tool};

use super::super::CollisionError;
use super::super::error::positive;
use super::TIP_RADIUS_M;
use super::link::{LinkId, LinkPiece, RobotLink};
use super::published::pieces_link;

/// Segments of the regular polygons that stand for the tool's round parts: the polygon
/// circumscribes the circle, so the prism contains the cylinder (and stands at most
/// `r·(1/cos(π/n) − 1)`, 2 % of the radius, outside it).
pub(super) const PRISM_SIDES: usize = 16;

/// A prism around the cylinder of radius `radius_m` on the z axis of `frame_from_local`,
/// from `z0_m` to `z1_m`: its vertices in the frame.
pub(super) fn prism(
    frame_from_local: &Iso3,
    radius_m: f64,
    z0_m: f64,
    z1_m: f64,
) -> Vec<Vector3<f64>> {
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
pub(super) fn boxed(
    frame_from_local: &Iso3,
    lo: Vector3<f64>,
    hi: Vector3<f64>,
) -> Vec<Vector3<f64>> {
    let mut out = Vec::with_capacity(8);
    for k in 0..8 {
        let pick = |bit: usize, i: usize| if k & bit == 0 { lo[i] } else { hi[i] };
        let p = Point3::new(pick(1, 0), pick(2, 1), pick(4, 2));
        out.push((frame_from_local * p).coords);
    }
    out
}

/// The gripper body: the prism around its cylinder from the flange, as one piece.
pub(super) fn gripper_body(radius_m: f64, length_m: f64) -> Result<RobotLink, CollisionError> {
    let body = piece(
        "tool/gripper body",
        prism(&Iso3::identity(), radius_m, 0.0, length_m),
    )?;
    Ok(pieces_link(LinkId::Gripper, vec![body]))
}

/// A convex piece from its vertices.
pub(super) fn piece(
    what: &str,
    vertices_m: Vec<Vector3<f64>>,
) -> Result<LinkPiece, CollisionError> {
    let pts: Vec<_> = vertices_m.iter().map(vec_to_parry).collect();
    let shape = SharedShape::convex_hull(&pts).ok_or_else(|| CollisionError::BadMesh {
        id: what.to_string(),
        reason: "its vertices span no volume".into(),
    })?;
    let hull = shape
        .as_convex_polyhedron()
        .map(super::super::hull::HullGraph::of)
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
pub(super) fn tool_tip(
    tool: &Tool,
    carried: Option<&CarriedPart>,
) -> Result<RobotLink, CollisionError> {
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

/// A part held by the tool, a cube in the TCP frame: what the moves that carry it are
/// certified with ([`super::robot_links_carrying`]).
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

/// Pose of a parry cylinder (axis = local y, centred) that runs along a frame's z from
/// `z0_m` to `z1_m`.
pub(crate) fn frame_from_z_cylinder(z0_m: f64, z1_m: f64) -> Iso3 {
    Iso3::from_parts(
        Translation3::new(0.0, 0.0, 0.5 * (z0_m + z1_m)),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2),
    )
}
