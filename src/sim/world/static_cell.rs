//! The static cell in the physics world: exactly the collision model's bodies.

use rapier3d_f64::prelude::*;

use crate::collision::{BodyKind, BodyPart, CollisionModel};
use crate::math::to_parry;

use super::{G_CUBE, G_STATIC};

/// `user_data` of the static collider of the collision model's body `i`: this tag plus
/// `i` (a cube's is its id plus one, below the tag).
pub(super) const STATIC_TAG: u128 = 1 << 64;

/// Inserts the collision model's bodies as fixed colliders, the belt with its friction
/// and the contact hook that moves parts along it; returns the belt's collider.
pub(super) fn insert_static_cell(
    pw: &mut PhysicsWorld,
    collision: &CollisionModel,
    belt_friction: f64,
) -> ColliderHandle {
    // The static cell: exactly the collision model's bodies (floor, conveyor belt
    // beam, rails and legs, bin floors and walls, camera body and mount, every
    // obstacle: boxes, cylinders, meshes), so cubes land on, slide along and bounce
    // off the same geometry `verify` checks the arm against.
    let static_groups = InteractionGroups::new(G_STATIC, G_CUBE, InteractionTestMode::And);
    let ground = pw.insert_body(RigidBodyBuilder::fixed());
    let mut belt = None;
    for (i, body) in collision.bodies().iter().enumerate() {
        let mut c = ColliderBuilder::new(body.shape.clone())
            .position(to_parry(&body.world_from_body))
            .user_data(STATIC_TAG + i as u128)
            .collision_groups(static_groups)
            .friction(0.6);
        let is_belt = body.kind == BodyKind::Conveyor && body.part == BodyPart::Belt;
        if is_belt {
            c = c
                .friction(belt_friction)
                .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS);
        }
        let h = pw.colliders.insert_with_parent(c, ground, &mut pw.bodies);
        if is_belt {
            belt = Some(h);
        }
    }
    belt.expect("the collision model always has a conveyor/belt body")
}
