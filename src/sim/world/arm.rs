//! The arm in the physics world: a multibody of six revolute links under PD joint
//! servos, with the collision model's link housings as colliders.

use rapier3d_f64::prelude::*;

use crate::collision::CollisionModel;
use crate::kinematics::{ArmDynamics, dh_transform};
use crate::math::{Iso3, Joints, PVec, Vector3, to_parry, vec_to_parry};
use crate::model::{BodyInertia, Cell, GripperKind};

use super::{G_ARM, G_CUBE};

/// Centres of mass of the UR10 links in their DH frames (m), UR's "Parameters for
/// calculations of kinematics and dynamics". Other presets use the same fractions of
/// their own link lengths.
fn link_com_m(cell: &Cell) -> [Vector3<f64>; 6] {
    let [_, a2, a3, _, _, _] = cell.robot.lengths_m();
    let (a2, a3) = if a2 == 0.0 || a3 == 0.0 {
        (0.612, 0.5723)
    } else {
        (a2, a3)
    };
    // UR10: [0.021, 0, 0.027], [0.38, 0, 0.158], [0.24, 0, 0.068],
    // [0, 0.007, 0.018], [0, 0.007, 0.018], [0, 0, -0.026]; a2/a3 scale the arm links.
    let s2 = a2.abs() / 0.612;
    let s3 = a3.abs() / 0.5723;
    [
        Vector3::new(0.021, 0.0, 0.027),
        Vector3::new(0.38 * s2, 0.0, 0.158 * s2),
        Vector3::new(0.24 * s3, 0.0, 0.068 * s3),
        Vector3::new(0.0, 0.007, 0.018),
        Vector3::new(0.0, 0.007, 0.018),
        Vector3::new(0.0, 0.0, -0.026),
    ]
}

/// Each link's published inertial in its frame of `link_frames`, where the
/// description has a tensor for it: the URDF's, or the preset's (the UR10's and UR10e's;
/// the UR3 and UR5 are point masses, whose links get [`rod_inertia`]).
fn published_inertias(cell: &Cell) -> [Option<BodyInertia>; 6] {
    if let Some(arm) = cell.robot.urdf() {
        return arm.inertias.map_or([None; 6], |b| b.map(Some));
    }
    let Ok(arm) = ArmDynamics::of_model(&cell.robot) else {
        return [None; 6];
    };
    arm.links.map(|l| {
        let m = l.inertia_kg_m2;
        (m.abs().max() > 0.0).then(|| BodyInertia {
            mass_kg: l.mass_kg,
            com_m: [l.com_m.x, l.com_m.y, l.com_m.z],
            inertia_kg_m2: std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)])),
        })
    })
}

/// Principal inertias (kg·m²) of a link of mass `m` and length `l` modelled as a rod of
/// radius `r` along its local x (arm links) or a short cylinder (wrists).
fn rod_inertia(m: f64, l: f64, r: f64) -> PVec {
    let axial = 0.5 * m * r * r;
    let perp = m * (3.0 * r * r + l * l) / 12.0;
    PVec::new(axial, perp, perp)
}

/// The six links' mass properties in their body frames: a URDF's or the published
/// inertia where the cell has one, else a rod of the link's length and housing radius;
/// the last link carries the tool's body.
fn link_mass_properties(cell: &Cell, gripper: GripperKind) -> [MassProperties; 6] {
    let tensors = published_inertias(cell);
    let coms = link_com_m(cell);
    let masses = cell.robot.link_masses_kg;
    let lengths = [
        0.15,
        cell.robot.dh[1].a_m.abs(),
        cell.robot.dh[2].a_m.abs(),
        0.12,
        0.12,
        0.05,
    ];
    // Inertia radii from the cell's [robot.links] housings (not fixed UR10 numbers).
    let lg = &cell.robot.links;
    let radii = [
        lg.shoulder_radius_m,
        lg.upper_arm_radius_m,
        lg.forearm_radius_m,
        lg.wrist_radius_m,
        lg.wrist_radius_m,
        lg.wrist_radius_m,
    ];
    std::array::from_fn(|i| {
        let mut mass = masses[i];
        let mut com = coms[i];
        if i == 5 {
            // The tool body rides on the last link.
            let m_tool = crate::payload::tool_mass_kg(gripper);
            let com_tool = cell.tool.flange_from_tcp.translation.vector * 0.5;
            com = (com * mass + com_tool * m_tool) / (mass + m_tool);
            mass += m_tool;
        }
        match &tensors[i] {
            Some(b) => {
                let m = b.inertia_kg_m2;
                let tensor = parry3d_f64::math::Matrix::from_cols_array_2d(&m);
                let arm_part = MassProperties::with_inertia_matrix(
                    vec_to_parry(&Vector3::from(b.com_m)),
                    b.mass_kg,
                    tensor,
                );
                if i == 5 {
                    let m_tool = crate::payload::tool_mass_kg(gripper);
                    let com_tool = cell.tool.flange_from_tcp.translation.vector * 0.5;
                    arm_part + MassProperties::new(vec_to_parry(&com_tool), m_tool, PVec::ZERO)
                } else {
                    arm_part
                }
            }
            None => MassProperties::new(
                vec_to_parry(&com),
                mass,
                rod_inertia(mass, lengths[i], radii[i]),
            ),
        }
    })
}

/// The arm's bodies and joints in the physics world.
pub(super) struct Arm {
    /// The six links, each body frame on its DH frame (the last one the flange).
    pub(super) links: [RigidBodyHandle; 6],
    /// The six revolute joints.
    pub(super) joints: [MultibodyJointHandle; 6],
    /// The link housings' colliders with a name each, for contact reports.
    pub(super) parts: Vec<(ColliderHandle, &'static str)>,
}

/// Inserts the arm at `q0` (rad), the mass of the `gripper`'s body on the last link;
/// with `arm_colliders = false` the housings get no colliders.
pub(super) fn insert_arm(
    pw: &mut PhysicsWorld,
    cell: &Cell,
    collision: &CollisionModel,
    gripper: GripperKind,
    q0: &Joints,
    arm_colliders: bool,
) -> Arm {
    let sim = &cell.sim;
    // The arm: a fixed root at the base frame and six revolute links, each body
    // frame on its DH frame. Joint frames map rapier's free axis (local x) onto the
    // DH joint axis (z of the parent frame).
    let x_to_z =
        crate::math::UnitQuaternion::from_euler_angles(0.0, -std::f64::consts::FRAC_PI_2, 0.0);
    let f1 = to_parry(&Iso3::from_parts(Vector3::zeros().into(), x_to_z));
    let frames = crate::kinematics::link_frames(&cell.robot, q0);
    let world_from_root = match cell.robot.base_from_dh0 {
        None => cell.robot.world_from_base,
        Some(_) => cell.robot.world_from_base * frames[0],
    };
    let root = pw.insert_body(RigidBodyBuilder::fixed().pose(to_parry(&world_from_root)));
    let props = link_mass_properties(cell, gripper);
    let mut links = [root; 6];
    let mut joints_h = Vec::with_capacity(6);
    let mut parent = root;
    for i in 0..6 {
        let body = RigidBodyBuilder::dynamic()
            .pose(to_parry(&(cell.robot.world_from_base * frames[i + 1])))
            .additional_mass_properties(props[i])
            .can_sleep(false);
        let h = pw.insert_body(body);
        // child = parent · F1 · Rx(q) · F2⁻¹ with F1 = R(x→z), F2 = B⁻¹·R(x→z),
        // B = Tz(d)·Tx(a)·Rx(α) (the DH row at q = 0).
        let b = match (i, &cell.robot.dh6_from_flange) {
            (5, Some(f)) => dh_transform(&cell.robot.dh[i], 0.0) * f,
            _ => dh_transform(&cell.robot.dh[i], 0.0),
        };
        let f2 = to_parry(&(b.inverse() * Iso3::from_parts(Vector3::zeros().into(), x_to_z)));
        // The joint coordinate is measured from q0, so the multibody starts where the
        // bodies were placed: F1 also carries Rz(q0).
        let f1 = to_parry(&Iso3::rotation(Vector3::z() * q0[i])) * f1;
        let mut joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
            .local_frame1(f1)
            .local_frame2(f2)
            .motor_model(JointAxis::AngX, MotorModel::ForceBased)
            .motor_max_force(JointAxis::AngX, sim.max_torque_nm[i])
            .build();
        joint.set_motor(
            JointAxis::AngX,
            0.0,
            0.0,
            sim.kp_nm_rad[i],
            sim.kd_nm_s_rad[i],
        );
        let jh = pw
            .insert_multibody_joint(parent, h, joint)
            .expect("a serial chain is a valid multibody");
        joints_h.push(jh);
        links[i] = h;
        parent = h;
    }
    let joints: [MultibodyJointHandle; 6] = std::array::from_fn(|i| joints_h[i]);
    // The arm's housings as colliders on their link bodies: the collision model's
    // own shapes (from the cell's [robot.links]), so the arm pushes cubes it meets
    // and every such touch is seen ([`super::World::arm_cube_contacts`]). Against the static
    // cell they are not solved: the collision model is the observer there, run on
    // the simulated joints at every step. The gripper body and TCP tip are the
    // collision model's envelope of the tool; the physical tool is the cup or the
    // finger pads below (and, for the RG2, a palm above the pads).
    let arm_groups = InteractionGroups::new(G_ARM, G_CUBE, InteractionTestMode::And);
    let mut arm_parts = Vec::new();
    for l in collision.links() {
        let physical = arm_colliders && super::gripper::envelope_is_physical(gripper, l.id);
        if !physical {
            continue;
        }
        let f = l.frame;
        let body = if f == 0 { root } else { links[f - 1] };
        for (shape, frame_from_shape) in l.solid_shapes() {
            let c = ColliderBuilder::new(shape.clone())
                .position(to_parry(&frame_from_shape))
                .collision_groups(arm_groups)
                .density(0.0);
            let h = pw.colliders.insert_with_parent(c, body, &mut pw.bodies);
            arm_parts.push((h, l.id.name()));
        }
    }
    Arm {
        links,
        joints,
        parts: arm_parts,
    }
}
