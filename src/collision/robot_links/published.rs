//! The real robot: the convex pieces that contain UR's published collision meshes,
//! each link under its bounding capsule.

use parry3d_f64::shape::SharedShape;

use crate::math::{Iso3, Point3, Vector3, vec_to_parry};
use crate::model::RobotModel;

use super::super::CollisionError;
use super::link::{LinkId, LinkPiece, LinkPrimitive, RobotLink};
use super::urdf::hull_piece;
use super::{BASE_LIFT_M, N_LINKS};

/// A link made of convex pieces, under their bounding capsule.
pub(super) fn pieces_link(id: LinkId, pieces: Vec<LinkPiece>) -> RobotLink {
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

/// The arm's links as the convex pieces of [`super::super::ur_hulls`] for the model's preset,
/// each under a bounding capsule; the gripper and tip of `capsule_links` are kept.
pub(super) fn published_links(
    model: &RobotModel,
    capsule_links: [RobotLink; N_LINKS],
) -> Result<[RobotLink; N_LINKS], CollisionError> {
    let Some(preset) = model.preset() else {
        return Ok(capsule_links);
    };
    let table = super::super::ur_hulls::pieces(preset);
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
pub(super) fn clip_below(points: &[Vector3<f64>], z_min_m: f64) -> Vec<Vector3<f64>> {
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
