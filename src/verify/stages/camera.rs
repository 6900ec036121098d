//! The camera check, static (no simulation): the camera must see the pick point. The
//! top face of a cube resting at the stop point — its centre and its corners, for the
//! cube square to the belt and turned 45° — must project inside the image, in front of
//! the camera, and the line of sight from the optical centre to each of those points
//! must not pass through any cell body (an obstacle, a bin, the camera mount, the
//! conveyor's rails…). A camera that does not see the pick point makes every detection
//! fail; `verify` says so before any simulation.

use crate::collision::{BodyKind, BodyPart, cell_bodies, segment_hit};
use crate::math::{Point3, Vector3};
use crate::model::Cell;
use crate::vision::PinholeCamera;

use super::super::{CheckKind, Finding, Fixture, Outcome, Subject};
use super::{Context, Stage};

pub(super) const STAGE: Stage = Stage {
    name: "camera",
    run,
};

fn run(cx: &mut Context) -> Vec<Finding> {
    camera_view(cx.cell)
}

/// Points of a resting cube's top face at the pick point (world, m): centre, then the
/// corners of the cube square to the belt and turned 45°, each with a name.
fn top_face_points(cell: &Cell) -> Vec<(String, Point3<f64>)> {
    let conv = &cell.conveyor;
    let s = cell.producer.cube_size_m;
    let centre = conv.world_from_conveyor * Point3::new(conv.stop_x_m, 0.0, s);
    let x = conv.world_from_conveyor * Vector3::x();
    let y = conv.world_from_conveyor * Vector3::y();
    let mut out = vec![("top-face centre".to_string(), centre)];
    for (turn, name) in [(0.0f64, "corner"), (45.0f64, "corner (cube turned 45°)")] {
        let (c, sn) = (turn.to_radians().cos(), turn.to_radians().sin());
        for (a, b) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
            let u = 0.5 * s * (a * c - b * sn);
            let v = 0.5 * s * (a * sn + b * c);
            out.push((name.to_string(), centre + x * u + y * v));
        }
    }
    out
}

/// The camera findings: one for the field of view, one for the line of sight.
pub fn camera_view(cell: &Cell) -> Vec<Finding> {
    let cam = match PinholeCamera::from_camera(&cell.camera) {
        Ok(c) => c,
        Err(e) => {
            return vec![Finding::new(
                CheckKind::Camera,
                Subject::CameraModel,
                Outcome::Fail,
                format!("the camera model is invalid: {e}"),
            )];
        }
    };
    let points = top_face_points(cell);
    vec![
        field_of_view(cell, &cam, &points),
        line_of_sight(cell, &points),
    ]
}

/// Whether every top-face point of a cube at the pick projects into the image.
fn field_of_view(cell: &Cell, cam: &PinholeCamera, points: &[(String, Point3<f64>)]) -> Finding {
    let (w, h) = (
        f64::from(cell.camera.width_px),
        f64::from(cell.camera.height_px),
    );
    let mut outside = Vec::new();
    let (mut u_lo, mut u_hi, mut v_lo, mut v_hi) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (name, p) in points {
        match cam.project(p) {
            Some([u, v]) if (0.0..=w).contains(&u) && (0.0..=h).contains(&v) => {
                u_lo = u_lo.min(u);
                u_hi = u_hi.max(u);
                v_lo = v_lo.min(v);
                v_hi = v_hi.max(v);
            }
            Some([u, v]) => outside.push(format!(
                "{name} ({:.3}, {:.3}, {:.3}) projects to ({u:.0}, {v:.0}) px, outside the {w:.0}×{h:.0} image",
                p.x, p.y, p.z
            )),
            None => outside.push(format!(
                "{name} ({:.3}, {:.3}, {:.3}) is behind the camera",
                p.x, p.y, p.z
            )),
        }
    }
    if outside.is_empty() {
        Finding::new(
            CheckKind::Camera,
            Subject::FieldOfView,
            Outcome::Pass,
            format!(
                "the top face of a cube at the pick point is in view: u {u_lo:.0}…{u_hi:.0} px, v {v_lo:.0}…{v_hi:.0} px of {w:.0}×{h:.0}"
            ),
        )
    } else {
        Finding::new(
            CheckKind::Camera,
            Subject::FieldOfView,
            Outcome::Fail,
            format!(
                "the pick point is outside the camera's field of view: {} of {} top-face points are not in the image; first: {}",
                outside.len(),
                points.len(),
                outside[0]
            ),
        )
        .binding(outside[0].clone())
        // Moving the camera (with its mount) in the floor plane moves its view: the fix
        // search tries that, re-verified like every fix.
        .fixture(Some(Fixture::CameraMount))
    }
}

/// Whether a cell body hides any top-face point of a cube at the pick from the camera.
fn line_of_sight(cell: &Cell, points: &[(String, Point3<f64>)]) -> Finding {
    let bodies = match cell_bodies(cell) {
        Ok(b) => b,
        Err(e) => {
            return Finding::new(
                CheckKind::Camera,
                Subject::LineOfSight,
                Outcome::Fail,
                format!("the cell cannot be turned into geometry: {e}"),
            );
        }
    };
    let eye = Point3::from(cell.camera.world_from_camera.translation.vector);
    let mut hidden = Vec::new();
    let mut first_body: Option<BodyKind> = None;
    for (name, p) in points {
        // Stop 1 mm short of the face: the face itself is not an obstruction.
        let d = p - eye;
        let to = eye + d * (1.0 - 0.001 / d.norm().max(1e-9));
        for b in &bodies {
            if b.part == BodyPart::CameraBody {
                continue; // the lens looks out of it
            }
            if let Some(t) = segment_hit(b, &eye, &to) {
                let what = match &b.kind {
                    BodyKind::Obstacle(id) => format!("obstacle '{id}'"),
                    k => k.to_string(),
                };
                first_body.get_or_insert_with(|| b.kind.clone());
                hidden.push(format!(
                    "{name} ({:.3}, {:.3}, {:.3}) is hidden behind {what} ({}), {:.3} m from the camera",
                    p.x,
                    p.y,
                    p.z,
                    b.id,
                    t * d.norm()
                ));
                break;
            }
        }
    }
    if hidden.is_empty() {
        Finding::new(
            CheckKind::Camera,
            Subject::LineOfSight,
            Outcome::Pass,
            format!(
                "nothing in the cell blocks the camera's view of the pick point ({} lines of sight)",
                points.len()
            ),
        )
    } else {
        Finding::new(
            CheckKind::Camera,
            Subject::LineOfSight,
            Outcome::Fail,
            format!(
                "the pick point is hidden from the camera: {} of {} lines of sight are blocked; first: {}",
                hidden.len(),
                points.len(),
                hidden[0]
            ),
        )
        .binding(hidden[0].clone())
        .fixture(
            first_body
                .as_ref()
                .filter(|k| **k != BodyKind::Camera)
                .and_then(|k| Fixture::of_body(cell, k)),
        )
        .fix(first_body.filter(|k| *k == BodyKind::Camera).map(|_| {
            "the camera's own mount hides the pick point, which no floor-plane move changes: aim the camera past its mount, or mount it beside the line of sight".to_string()
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::{DEFAULT_CELL_TOML, default_cell, parse_cell};

    #[test]
    fn the_default_camera_sees_the_pick_point() {
        let f = camera_view(&default_cell());
        assert_eq!(f.len(), 2);
        assert!(f.iter().all(|f| f.outcome == Outcome::Pass), "{f:#?}");
    }

    #[test]
    fn a_camera_looking_away_fails_the_field_of_view() {
        let text = DEFAULT_CELL_TOML.replace(
            "look_at = [0.0, -0.8, 0.345]",
            "look_at = [1.5, -0.8, 0.345]",
        );
        let cell = parse_cell(&text, "t.toml", None).unwrap();
        let f = camera_view(&cell);
        assert_eq!(f[0].outcome, Outcome::Fail, "{f:#?}");
        assert!(
            f[0].message.contains("outside the camera's field of view"),
            "{}",
            f[0].message
        );
    }

    #[test]
    fn a_plate_between_the_camera_and_the_belt_hides_the_pick_point() {
        let text = format!(
            "{DEFAULT_CELL_TOML}\n[[obstacles]]\nid = \"shelf\"\nshape = \"box\"\nposition = [0.0, -0.8, 0.9]\nsize = [0.3, 0.3, 0.01]\n"
        );
        let cell = parse_cell(&text, "t.toml", None).unwrap();
        let f = camera_view(&cell);
        assert_eq!(f[0].outcome, Outcome::Pass);
        assert_eq!(f[1].outcome, Outcome::Fail, "{f:#?}");
        assert!(
            f[1].message.contains("obstacle 'shelf'"),
            "{}",
            f[1].message
        );
        assert!(
            f[1].message.contains("0.295 m from the camera"),
            "{}",
            f[1].message
        );
    }
}
