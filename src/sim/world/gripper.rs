//! The gripper in the physics world: the vacuum cup, or the RG2's two finger pads on
//! prismatic joints and its palm, on the flange link. Its input is [`ToolSpec`]: the
//! tool's kind, TCP and dimensions, nothing else of the cell.

use rapier3d_f64::prelude::*;

use crate::collision::LinkId;
use crate::math::{Iso3, Vector3, to_parry};
use crate::model::{Cell, Gripper, GripperKind};

use super::{G_ARM, G_CUBE, G_TOOL};

/// Mass of one RG2 finger (kg).
pub(super) const FINGER_MASS_KG: f64 = 0.04;
// The pads' size is the one the collision model checks.
pub(super) const FINGER_THICKNESS_M: f64 = Gripper::FINGER_THICKNESS_M;
pub(super) const FINGER_WIDTH_M: f64 = Gripper::FINGER_WIDTH_M;
pub(super) const FINGER_LENGTH_M: f64 = Gripper::FINGER_LENGTH_M;
/// Stiffness of each finger's position servo (N/m); with the force cap it is also the
/// centring stiffness of the coupled squeeze ([`World::grip_fingers`]).
pub(super) const FINGER_KP_N_M: f64 = 4000.0;
/// Damping of each finger's position servo (N·s/m).
pub(super) const FINGER_KD_N_S_M: f64 = 60.0;
/// Speed at which each finger's servo reference moves (m/s): half the RG2's top
/// gripping speed of 127 mm/s (OnRobot RG2 data sheet), since both fingers move.
/// Without it the servos snapped the fingers open at ~1000 m/s² and the pad leaving
/// last pushed the cube out of the opening grip sideways.
pub(super) const FINGER_SPEED_M_S: f64 = 0.0635;

/// What the physics needs of the tool.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ToolSpec {
    /// Which gripper.
    pub kind: GripperKind,
    /// The TCP on the flange.
    pub flange_from_tcp: Iso3,
    /// Vacuum: the cup's diameter (m).
    pub cup_diameter_m: f64,
    /// RG2: the fingers' full opening (m).
    pub stroke_m: f64,
    /// RG2: the grip force cap of each finger (N).
    pub force_n: f64,
    /// RG2: the palm's radius (m).
    pub body_radius_m: f64,
    /// RG2: the pads' friction coefficient.
    pub finger_friction: f64,
}

impl ToolSpec {
    /// The cell's tool, as the gripper `kind`.
    pub(crate) fn of_cell(cell: &Cell, kind: GripperKind) -> Self {
        let g = &cell.tool.gripper;
        Self {
            kind,
            flange_from_tcp: cell.tool.flange_from_tcp,
            cup_diameter_m: g.cup_diameter_m,
            stroke_m: g.stroke_m,
            force_n: g.force_n,
            body_radius_m: g.body_radius_m,
            finger_friction: cell.sim.finger_friction,
        }
    }
}

/// The gripper's parts in the physics world.
pub(super) struct ToolParts {
    /// RG2: the two fingers' prismatic joints (+y, −y).
    pub(super) fingers: Option<[MultibodyJointHandle; 2]>,
    /// Vacuum: the cup's collider.
    pub(super) cup: Option<ColliderHandle>,
    /// Its colliders with a name each, for contact reports (`suction cup`, `finger +y`,
    /// `finger -y`, `gripper palm`).
    pub(super) parts: Vec<(ColliderHandle, &'static str)>,
}

/// Whether the collision model's tool envelope link `id` also gets a physical collider
/// on the arm: the gripper body for the vacuum (the cup is below it); never the TCP tip
/// and not the RG2's body (its pads and palm are the physical tool). Every other link
/// housing does.
pub(super) fn envelope_is_physical(kind: GripperKind, id: LinkId) -> bool {
    match id {
        LinkId::Tip => false,
        LinkId::Gripper => kind == GripperKind::Vacuum,
        _ => true,
    }
}

/// Inserts the gripper's contact geometry on the `flange` link body, whose pose is
/// `world_from_flange` at the start.
pub(super) fn insert_gripper(
    pw: &mut PhysicsWorld,
    flange: RigidBodyHandle,
    world_from_flange: &Iso3,
    tool: &ToolSpec,
) -> ToolParts {
    let arm_groups = InteractionGroups::new(G_ARM, G_CUBE, InteractionTestMode::And);
    let mut parts = Vec::new();
    let mut cup = None;
    let tool_groups = InteractionGroups::new(G_TOOL, G_CUBE, InteractionTestMode::And);
    let fingers = match tool.kind {
        GripperKind::Vacuum => {
            // The cup: a short cylinder whose face is the TCP, its lip included (the
            // collision model checks the same shape).
            let cup_h = Gripper::CUP_HEIGHT_M;
            let flange_from_cup = tool.flange_from_tcp
                * Iso3::from_parts(
                    Vector3::new(0.0, 0.0, -0.5 * cup_h).into(),
                    crate::math::UnitQuaternion::from_euler_angles(
                        std::f64::consts::FRAC_PI_2,
                        0.0,
                        0.0,
                    ),
                );
            let c = ColliderBuilder::cylinder(
                0.5 * cup_h,
                0.5 * tool.cup_diameter_m + Gripper::CUP_LIP_WIDTH_M,
            )
            .position(to_parry(&flange_from_cup))
            .collision_groups(tool_groups)
            .density(0.0);
            let h = pw.colliders.insert_with_parent(c, flange, &mut pw.bodies);
            parts.push((h, "suction cup"));
            cup = Some(h);
            None
        }
        GripperKind::Rg2 => {
            // Two pads that slide along the TCP y axis; joint coordinate = the pad's
            // inner face distance from the TCP axis.
            let mut out = Vec::new();
            for side in [1.0, -1.0] {
                out.push(insert_finger(
                    pw,
                    flange,
                    world_from_flange,
                    tool,
                    tool_groups,
                    side,
                    &mut parts,
                ));
            }
            // The palm: the gripper body above the finger roots, 1 cm clear of
            // the top of a cube held with the fingertips 1 cm above the belt.
            let tcp_z_m = tool.flange_from_tcp.translation.vector.z;
            let palm_len_m = (tcp_z_m - FINGER_LENGTH_M - 0.01).max(0.01);
            let c =
                ColliderBuilder::new(SharedShape::cylinder(0.5 * palm_len_m, tool.body_radius_m))
                    .position(to_parry(&Iso3::from_parts(
                        Vector3::new(0.0, 0.0, 0.5 * palm_len_m).into(),
                        crate::math::UnitQuaternion::from_euler_angles(
                            std::f64::consts::FRAC_PI_2,
                            0.0,
                            0.0,
                        ),
                    )))
                    .collision_groups(arm_groups)
                    .density(0.0);
            let ch = pw.colliders.insert_with_parent(c, flange, &mut pw.bodies);
            parts.push((ch, "gripper palm"));
            Some([out[0], out[1]])
        }
    };
    ToolParts {
        fingers,
        cup,
        parts,
    }
}

/// Inserts one RG2 finger (`side` +1 or −1 along the TCP y axis), open, on a prismatic
/// joint to the `flange` body; its collider is named in `parts`.
fn insert_finger(
    pw: &mut PhysicsWorld,
    flange: RigidBodyHandle,
    world_from_flange: &Iso3,
    tool: &ToolSpec,
    tool_groups: InteractionGroups,
    side: f64,
    parts: &mut Vec<(ColliderHandle, &'static str)>,
) -> MultibodyJointHandle {
    let open_m = 0.5 * tool.stroke_m;
    let tcp_from_pad =
        Iso3::translation(0.0, side * 0.5 * FINGER_THICKNESS_M, -0.5 * FINGER_LENGTH_M);
    let world_from_pad = *world_from_flange
        * tool.flange_from_tcp
        * Iso3::translation(0.0, side * open_m, 0.0)
        * tcp_from_pad;
    let body = RigidBodyBuilder::dynamic()
        .pose(to_parry(&world_from_pad))
        .can_sleep(false);
    let h = pw.insert_body(body);
    let c = ColliderBuilder::cuboid(
        0.5 * FINGER_WIDTH_M,
        0.5 * FINGER_THICKNESS_M,
        0.5 * FINGER_LENGTH_M,
    )
    .collision_groups(tool_groups)
    .friction(tool.finger_friction)
    .mass(FINGER_MASS_KG);
    let ch = pw.colliders.insert_with_parent(c, h, &mut pw.bodies);
    parts.push((ch, if side > 0.0 { "finger +y" } else { "finger -y" }));
    // Prismatic along the flange's ±y, anchored at the TCP on the flange.
    let flange_from_anchor = tool.flange_from_tcp
        * Iso3::translation(0.0, side * open_m, 0.0)
        * Iso3::from_parts(
            Vector3::zeros().into(),
            crate::math::UnitQuaternion::from_euler_angles(
                0.0,
                0.0,
                side * std::f64::consts::FRAC_PI_2,
            ),
        );
    let pad_from_anchor = tcp_from_pad.inverse()
        * Iso3::from_parts(
            Vector3::zeros().into(),
            crate::math::UnitQuaternion::from_euler_angles(
                0.0,
                0.0,
                side * std::f64::consts::FRAC_PI_2,
            ),
        );
    let mut joint = GenericJointBuilder::new(JointAxesMask::LOCKED_PRISMATIC_AXES)
        .local_frame1(to_parry(&flange_from_anchor))
        .local_frame2(to_parry(&pad_from_anchor))
        .limits(JointAxis::LinX, [-open_m, 0.002])
        .motor_model(JointAxis::LinX, MotorModel::ForceBased)
        .motor_max_force(JointAxis::LinX, tool.force_n)
        .build();
    joint.set_motor(JointAxis::LinX, 0.0, 0.0, FINGER_KP_N_M, FINGER_KD_N_S_M);
    pw.insert_multibody_joint(flange, h, joint)
        .expect("a finger on the flange is a valid multibody branch")
}
