//! A URDF as a cell's robot: the DH form of its chain, limits, and each body's
//! collision pieces and inertial in the frames of [`crate::kinematics::link_frames`].
//!
//! - Frames: body 0 is in DH frame 0, bodies 1–5 in DH frames 1–5, body 6 in the tip
//!   link's frame (the flange). Each body's URDF frame is rigid with its frame there, so
//!   the transform between them is read once at `q = 0`.
//! - Collision: each `<collision>` element is one convex piece that contains it: a box
//!   its eight corners, a cylinder the 16-sided prism around it, a sphere the
//!   icosphere around it, a mesh its vertices (the hull is taken by
//!   [`crate::collision`]).
//! - Visuals: each `<visual>` element placed in its body's frame, for the scene only.
//! - Inertials: the body's `<inertial>` elements combined (parallel-axis theorem) in
//!   the body's frame; `None` unless every moving body has mass.

use std::path::Path;

use crate::kinematics::{LinkInertia, chain_frames, dh_from_chain, link_frames};
use crate::math::{Iso3, Matrix3, Point3, Vector3};
use crate::model::{
    BodyInertia, BodyPiece, BodyVisual, Cell, RobotModel, UrdfArm, UrdfRequest, UrdfRobot,
};
use crate::spec::CellError;

use super::{ArmJointKind, Geometry, LoadOptions, RobotDescription, UrdfError, load_urdf};

/// Transforms within this of the identity (m, and rad as quaternion vector part) are
/// the identity: the DH form of a chain written on DH frames reproduces them to rounding.
const IDENTITY_TOL: f64 = 1e-12;

/// Sides of the prism around a `<cylinder>`.
const CYLINDER_SIDES: usize = 16;

/// Reads a cell file whose `[robot]` may be a URDF: what every command uses.
pub fn load_cell_file(path: &Path) -> Result<Cell, CellError> {
    let load = |req: &UrdfRequest| urdf_robot(req).map_err(|e| e.to_string());
    crate::spec::load_cell_file_with(path, Some(&load))
}

/// A length on the picometre grid of [`crate::kinematics::LENGTH_GRID_PER_M`]: a decimal
/// written with up to 12 places comes back as that decimal after the frame changes.
fn snap_length(v: f64) -> f64 {
    let g = crate::kinematics::LENGTH_GRID_PER_M;
    (v * g).round() / g + 0.0
}

fn near_identity(iso: &Iso3) -> bool {
    iso.translation.vector.norm() <= IDENTITY_TOL && iso.rotation.imag().norm() <= IDENTITY_TOL
}

fn unless_identity(iso: Iso3) -> Option<Iso3> {
    (!near_identity(&iso)).then_some(iso)
}

/// The robot a cell's `[robot] urdf` describes.
pub fn urdf_robot(req: &UrdfRequest) -> Result<UrdfRobot, UrdfError> {
    let options = LoadOptions {
        package_dirs: req.package_dirs.clone(),
        base_link: req.base_link.clone(),
        tip_link: req.tip_link.clone(),
        ..LoadOptions::default()
    };
    let desc = load_urdf(&req.file, &options)?;
    Ok(robot_from_description(&desc))
}

/// [`urdf_robot`] from a description already read.
pub fn robot_from_description(desc: &RobotDescription) -> UrdfRobot {
    let form = dh_from_chain(&desc.chain);
    let base_from_dh0 = unless_identity(form.base_from_dh0);
    let dh6_from_flange = unless_identity(form.flange_from_tip);
    let mut probe = RobotModel::ur10();
    probe.dh = form.dh;
    probe.base_from_dh0 = base_from_dh0;
    probe.dh6_from_flange = dh6_from_flange;
    let frames = link_frames(&probe, &[0.0; 6]);
    let urdf_frames = chain_frames(&desc.chain, &[0.0; 6]);
    let frame_from_body: [Iso3; 7] = std::array::from_fn(|i| {
        let base_from_body = if i == 0 {
            Iso3::identity()
        } else {
            urdf_frames.base_from_joint[i - 1]
        };
        let f = frames[i].inverse() * base_from_body;
        if near_identity(&f) {
            Iso3::identity()
        } else {
            f
        }
    });
    let mut pieces = Vec::new();
    for (i, body) in desc.bodies.iter().enumerate() {
        for (k, c) in body.collisions.iter().enumerate() {
            let to_frame = frame_from_body[i] * c.body_from_geometry;
            let (what, local) = geometry_points(&c.geometry);
            let mut vertices_m: Vec<[f64; 3]> = local
                .iter()
                .map(|p| {
                    let v = to_frame * p;
                    [v.x, v.y, v.z].map(snap_length)
                })
                .collect();
            dedup_points(&mut vertices_m);
            let label = c
                .name
                .as_deref()
                .map_or(String::new(), |n| format!(" `{n}`"));
            pieces.push(BodyPiece {
                body: i,
                link: c.link.clone(),
                name: format!("{} collision {}{label} ({what})", c.link, k + 1),
                vertices_m,
            });
        }
    }
    let visuals = body_visuals(desc, &frame_from_body);
    let inertias = body_inertias(desc, &frame_from_body);
    let effort_nm = desc
        .joints
        .iter()
        .all(|j| j.effort_nm > 0.0)
        .then(|| desc.joints.each_ref().map(|j| j.effort_nm));
    let notes = description_notes(desc, effort_nm.is_some());
    UrdfRobot {
        dh: form.dh,
        base_from_dh0,
        dh6_from_flange,
        lower_rad: desc.joints.each_ref().map(|j| j.lower_rad),
        upper_rad: desc.joints.each_ref().map(|j| j.upper_rad),
        speed_rad_s: desc
            .joints
            .each_ref()
            .map(|j| (j.velocity_rad_s > 0.0).then_some(j.velocity_rad_s)),
        arm: UrdfArm {
            file: desc.file.clone(),
            robot_name: desc.robot_name.clone(),
            base_link: desc.base_link.clone(),
            tip_link: desc.tip_link.clone(),
            joint_names: desc.joints.each_ref().map(|j| j.name.clone()),
            body_names: desc
                .bodies
                .each_ref()
                .map(|b| b.links.first().cloned().unwrap_or_default()),
            pieces,
            inertias,
            effort_nm,
            notes,
            visuals,
        },
    }
}

/// What `check` says about a description: continuous joints, bodies without collision
/// geometry or mass, missing efforts, links left out.
fn description_notes(desc: &RobotDescription, has_efforts: bool) -> Vec<String> {
    let mut notes = Vec::new();
    for j in &desc.joints {
        if j.kind == ArmJointKind::Continuous {
            notes.push(format!(
                "joint `{}` is continuous: given the limits ±360°",
                j.name
            ));
        }
    }
    let name = |b: &super::Body| b.links.first().map_or("?", String::as_str).to_string();
    let no_geometry: Vec<String> = desc
        .bodies
        .iter()
        .filter(|b| b.collisions.is_empty())
        .map(name)
        .collect();
    if !no_geometry.is_empty() {
        notes.push(format!(
            "no <collision> on {}: each checked as a {:.0} mm point",
            no_geometry.join(", "),
            1e3 * crate::collision::EMPTY_BODY_RADIUS_M
        ));
    }
    let massless: Vec<String> = desc.bodies[1..]
        .iter()
        .filter(|b| b.mass_kg() <= 0.0)
        .map(name)
        .collect();
    if !massless.is_empty() {
        notes.push(format!(
            "no <inertial> mass on {}: the torque check is skipped",
            massless.join(", ")
        ));
    }
    if !has_efforts {
        notes.push("no <limit effort> on some joint: the simulation's servos are uncapped".into());
    }
    if !desc.ignored_links.is_empty() {
        notes.push(format!(
            "links off the chain, not modelled: {}",
            desc.ignored_links.join(", ")
        ));
    }
    notes
}

/// Each body's `<visual>` elements, placed in the body's frame of
/// [`crate::kinematics::link_frames`].
fn body_visuals(desc: &RobotDescription, frame_from_body: &[Iso3; 7]) -> Vec<BodyVisual> {
    desc.bodies
        .iter()
        .enumerate()
        .flat_map(|(i, body)| {
            body.visuals.iter().map(move |v| BodyVisual {
                body: i,
                link: v.link.clone(),
                name: v.name.clone(),
                frame_from_visual: frame_from_body[i] * v.body_from_geometry,
                shape: v.shape.clone(),
            })
        })
        .collect()
}

/// Removes repeated points (bit-equal), keeping the first of each.
fn dedup_points(v: &mut Vec<[f64; 3]>) {
    let mut seen = std::collections::HashSet::with_capacity(v.len());
    v.retain(|p| seen.insert(p.map(f64::to_bits)));
}

/// Points whose hull contains the geometry, in the geometry's frame, and its kind.
fn geometry_points(g: &Geometry) -> (&'static str, Vec<Point3<f64>>) {
    match g {
        Geometry::Box { size_m } => {
            let h = Vector3::from(*size_m) * 0.5;
            let pts = (0..8)
                .map(|k| {
                    let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                    Point3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z)
                })
                .collect();
            ("box", pts)
        }
        Geometry::Cylinder { radius_m, length_m } => {
            let r = radius_m / (std::f64::consts::PI / CYLINDER_SIDES as f64).cos();
            let mut pts = Vec::with_capacity(2 * CYLINDER_SIDES);
            for k in 0..CYLINDER_SIDES {
                let a = std::f64::consts::TAU * k as f64 / CYLINDER_SIDES as f64;
                for z in [-0.5 * length_m, 0.5 * length_m] {
                    pts.push(Point3::new(r * a.cos(), r * a.sin(), z));
                }
            }
            ("cylinder", pts)
        }
        Geometry::Sphere { radius_m } => ("sphere", sphere_cover(*radius_m)),
        Geometry::Mesh(m) => ("mesh", m.vertices_m.clone()),
    }
}

/// The vertices of an icosphere (the icosahedron with each face split in four) pushed
/// out so that every face is at least `radius_m` from the centre: its hull contains the
/// sphere.
fn sphere_cover(radius_m: f64) -> Vec<Point3<f64>> {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let ico: [Vector3<f64>; 12] = [
        Vector3::new(-1.0, t, 0.0),
        Vector3::new(1.0, t, 0.0),
        Vector3::new(-1.0, -t, 0.0),
        Vector3::new(1.0, -t, 0.0),
        Vector3::new(0.0, -1.0, t),
        Vector3::new(0.0, 1.0, t),
        Vector3::new(0.0, -1.0, -t),
        Vector3::new(0.0, 1.0, -t),
        Vector3::new(t, 0.0, -1.0),
        Vector3::new(t, 0.0, 1.0),
        Vector3::new(-t, 0.0, -1.0),
        Vector3::new(-t, 0.0, 1.0),
    ]
    .map(|v| v.normalize());
    const FACES: [[usize; 3]; 20] = [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let mut verts: Vec<Vector3<f64>> = ico.to_vec();
    let mut tris = Vec::with_capacity(80);
    let mut mid = std::collections::HashMap::new();
    let mut midpoint = |a: usize, b: usize, verts: &mut Vec<Vector3<f64>>| {
        *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
            verts.push(((verts[a] + verts[b]) * 0.5).normalize());
            verts.len() - 1
        })
    };
    for [a, b, c] in FACES {
        let ab = midpoint(a, b, &mut verts);
        let bc = midpoint(b, c, &mut verts);
        let ca = midpoint(c, a, &mut verts);
        tris.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
    }
    // The smallest distance of a face's plane from the centre, on the unit sphere.
    let inner = tris
        .iter()
        .map(|&[a, b, c]| {
            let n = (verts[b] - verts[a])
                .cross(&(verts[c] - verts[a]))
                .normalize();
            n.dot(&verts[a]).abs()
        })
        .fold(1.0, f64::min);
    let k = radius_m / inner;
    verts.iter().map(|v| Point3::from(v * k)).collect()
}

/// Each moving body's inertials combined in its frame; `None` unless all have mass.
fn body_inertias(desc: &RobotDescription, frame_from_body: &[Iso3; 7]) -> Option<[BodyInertia; 6]> {
    let mut out = [BodyInertia {
        mass_kg: 0.0,
        com_m: [0.0; 3],
        inertia_kg_m2: [[0.0; 3]; 3],
    }; 6];
    for i in 1..7 {
        let body = &desc.bodies[i];
        let mut total = LinkInertia::point(0.0, [0.0; 3]);
        for (_, inertial) in &body.inertials {
            let frame_from_com = frame_from_body[i] * inertial.body_from_com;
            let r: Matrix3<f64> = *frame_from_com.rotation.to_rotation_matrix().matrix();
            let part = LinkInertia {
                mass_kg: inertial.mass_kg,
                com_m: frame_from_com.translation.vector,
                inertia_kg_m2: r * inertial.inertia_kg_m2 * r.transpose(),
            };
            total = if total.mass_kg > 0.0 {
                total.combined(&part)
            } else {
                part
            };
        }
        if total.mass_kg <= 0.0 {
            return None;
        }
        let m = total.inertia_kg_m2;
        out[i - 1] = BodyInertia {
            mass_kg: total.mass_kg,
            com_m: [total.com_m.x, total.com_m.y, total.com_m.z].map(snap_length),
            inertia_kg_m2: std::array::from_fn(|r| std::array::from_fn(|c| snap_length(m[(r, c)]))),
        };
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sphere_cover_contains_the_sphere_and_is_tight() {
        let pts = sphere_cover(0.1);
        let parry: Vec<_> = pts.iter().map(crate::math::point_to_parry).collect();
        let hull = parry3d_f64::shape::ConvexPolyhedron::from_convex_hull(&parry).unwrap();
        let (v, tris) = hull.to_trimesh();
        let mut nearest = f64::INFINITY;
        for t in &tris {
            let [a, b, c] =
                t.map(|k| Vector3::new(v[k as usize].x, v[k as usize].y, v[k as usize].z));
            let n = (b - a).cross(&(c - a)).normalize();
            nearest = nearest.min(n.dot(&a).abs());
        }
        assert!(nearest >= 0.1 - 1e-12, "{nearest}");
        let farthest = pts.iter().map(|p| p.coords.norm()).fold(0.0, f64::max);
        assert!(farthest < 0.1 * 1.1, "{farthest}");
    }
}
