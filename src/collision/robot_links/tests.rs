use super::*;
use crate::kinematics::link_frames;
use crate::math::{Iso3, Point3, Vector3};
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
