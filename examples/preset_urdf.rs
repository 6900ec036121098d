//! Writes a built-in UR preset as a URDF that reproduces it exactly: the joint origins
//! are its standard-DH rows, the collision meshes its convex pieces (one ASCII STL per
//! piece, each vertex written so it reads back to the same bits), the inertials its
//! published masses, centres of mass and tensors, the efforts its rated torques, the
//! velocities its speed limits. Body `i`'s frame is URDF's joint frame, DH frame
//! `i − 1` turned by `q_i`; each collision and inertial origin is that body's DH row,
//! so the meshes and centres of mass are written in DH frame `i`, as the preset has
//! them.
//!
//! `cargo run --release --example preset_urdf -- ur10 tests/data/robots/ur10_preset`

use std::fmt::Write as _;
use std::path::Path;

use celldesign::collision::{LinkId, robot_links};
use celldesign::kinematics::ArmDynamics;
use celldesign::math::{Matrix3, Rotation3, Vector3};
use celldesign::model::{DhRow, RobotModel, RobotPreset};

const BODY_LINKS: [&str; 7] = [
    "base_link",
    "shoulder_link",
    "upper_arm_link",
    "forearm_link",
    "wrist_1_link",
    "wrist_2_link",
    "wrist_3_link",
];
const JOINTS: [&str; 6] = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
];

/// The body each of the arm's collision links is on (`collision::link_body`).
fn body_of(id: LinkId) -> usize {
    celldesign::collision::link_body(id)
}

fn origin(row: Option<&DhRow>) -> String {
    match row {
        None => r#"<origin xyz="0 0 0" rpy="0 0 0"/>"#.to_string(),
        Some(r) => format!(
            r#"<origin xyz="{:?} 0 {:?}" rpy="{:?} 0 0"/>"#,
            r.a_m, r.d_m, r.alpha_rad
        ),
    }
}

fn stl(name: &str, v: &[celldesign::math::Point3<f64>], tris: &[[u32; 3]]) -> String {
    let mut s = format!("solid {name}\n");
    for t in tris {
        let [a, b, c] = t.map(|k| v[k as usize]);
        let n = (b - a).cross(&(c - a)).normalize();
        let _ = writeln!(
            s,
            "  facet normal {:e} {:e} {:e}\n    outer loop",
            n.x, n.y, n.z
        );
        for p in [a, b, c] {
            let _ = writeln!(s, "      vertex {:?} {:?} {:?}", p.x, p.y, p.z);
        }
        s += "    endloop\n  endfacet\n";
    }
    s + &format!("endsolid {name}\n")
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (Some(name), Some(out)) = (args.get(1), args.get(2)) else {
        return Err("usage: preset_urdf <ur3|ur5|ur10|ur10e> <out dir>".into());
    };
    let preset = RobotPreset::from_name(name).ok_or("unknown preset")?;
    let model = RobotModel::from_preset(preset);
    let tool = celldesign::spec::default_cell().tool;
    let links = robot_links(&model, &tool)?;
    let dynamics = ArmDynamics::of_preset(preset);
    let out = Path::new(out);
    std::fs::create_dir_all(out.join("meshes"))?;
    // Per body: its collision elements, in link order; the elbow's on a link of its own
    // fixed to the upper arm (the last of body 2's pieces, as the reader splits them).
    let mut collisions: [String; 7] = Default::default();
    let mut elbow = String::new();
    for link in links
        .iter()
        .filter(|l| !matches!(l.id, LinkId::Gripper | LinkId::Tip))
    {
        let body = body_of(link.id);
        for (k, p) in link.pieces.iter().enumerate() {
            let file = format!("{}_{k}.stl", link.id.name().replace(' ', "_"));
            let (v, t) = p.triangles();
            std::fs::write(out.join("meshes").join(&file), stl(&file, &v, &t))?;
            let row = (body > 0).then(|| &model.dh[body - 1]);
            let into = if link.id == LinkId::Elbow {
                &mut elbow
            } else {
                &mut collisions[body]
            };
            let _ = write!(
                into,
                "\n    <collision name=\"{} {k}\">\n      {}\n      <geometry><mesh filename=\"meshes/{file}\"/></geometry>\n    </collision>",
                link.id.name(),
                origin(row)
            );
        }
    }
    let mut urdf = format!(
        "<?xml version=\"1.0\"?>\n<!-- The built-in {name} preset as a URDF, written by examples/preset_urdf.rs: DH joint origins, the convex collision pieces (derived from ROS-Industrial's ur_description meshes, BSD-3-Clause), UR's published dynamics. -->\n<robot name=\"{name}\">\n"
    );
    for (i, body) in BODY_LINKS.iter().enumerate() {
        let mut inertial = String::new();
        if i > 0 {
            let l = &dynamics.links[i - 1];
            let row = &model.dh[i - 1];
            // The inertial frame is the body's DH frame `i` (rpy α about x) moved to the
            // centre of mass: the tensor is the preset's, in that frame.
            let r = Rotation3::from_axis_angle(&Vector3::x_axis(), row.alpha_rad);
            let com_body = r * l.com_m + Vector3::new(row.a_m, 0.0, row.d_m);
            let m: Matrix3<f64> = l.inertia_kg_m2;
            let _ = write!(
                inertial,
                "\n    <inertial>\n      <origin xyz=\"{:?} {:?} {:?}\" rpy=\"{:?} 0 0\"/>\n      <mass value=\"{:?}\"/>\n      <inertia ixx=\"{:?}\" ixy=\"{:?}\" ixz=\"{:?}\" iyy=\"{:?}\" iyz=\"{:?}\" izz=\"{:?}\"/>\n    </inertial>",
                com_body.x,
                com_body.y,
                com_body.z,
                row.alpha_rad,
                l.mass_kg,
                m[(0, 0)],
                m[(0, 1)],
                m[(0, 2)],
                m[(1, 1)],
                m[(1, 2)],
                m[(2, 2)]
            );
        }
        let _ = write!(
            urdf,
            "  <link name=\"{body}\">{}{inertial}\n  </link>\n",
            collisions[i]
        );
    }
    let _ = write!(urdf, "  <link name=\"elbow_link\">{elbow}\n  </link>\n");
    urdf += "  <joint name=\"upper_arm-elbow\" type=\"fixed\">\n    <parent link=\"upper_arm_link\"/>\n    <child link=\"elbow_link\"/>\n    <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n  </joint>\n";
    urdf += "  <link name=\"tool0\"/>\n";
    for (i, j) in JOINTS.iter().enumerate() {
        let row = (i > 0).then(|| &model.dh[i - 1]);
        let _ = write!(
            urdf,
            "  <joint name=\"{j}\" type=\"revolute\">\n    <parent link=\"{}\"/>\n    <child link=\"{}\"/>\n    {}\n    <axis xyz=\"0 0 1\"/>\n    <limit lower=\"{:?}\" upper=\"{:?}\" velocity=\"{:?}\" effort=\"{:?}\"/>\n  </joint>\n",
            BODY_LINKS[i],
            BODY_LINKS[i + 1],
            origin(row),
            model.limits.lower_rad[i],
            model.limits.upper_rad[i],
            model.limits.speed_rad_s[i],
            dynamics.rated_torque_nm[i]
        );
    }
    let _ = write!(
        urdf,
        "  <joint name=\"flange-tool0\" type=\"fixed\">\n    <parent link=\"wrist_3_link\"/>\n    <child link=\"tool0\"/>\n    {}\n  </joint>\n</robot>\n",
        origin(Some(&model.dh[5]))
    );
    std::fs::write(out.join(format!("{name}.urdf")), urdf)?;
    Ok(())
}
