//! The rapier world of the cell: floor, conveyor belt (a moving surface), rails, bins,
//! the robot as a multibody under PD joint servos, the gripper, and the cubes.
//!
//! Every rapier call of the simulation lives here; the rest of [`crate::sim`] talks in
//! nalgebra poses and joint arrays (conversions through [`crate::math`]).

mod arm;
mod gripper;
mod static_cell;
#[cfg(test)]
mod tests;

use rapier3d_f64::prelude::*;

use crate::collision::CollisionModel;
use crate::math::{Iso3, Joints, PPose, PVec, Point3, Vector3, from_parry, to_parry, vec_to_parry};
use crate::model::{Cell, GripperKind, PartColor, SimParams};

use arm::insert_arm;
use gripper::{FINGER_KD_N_S_M, FINGER_KP_N_M, FINGER_SPEED_M_S, ToolSpec, insert_gripper};
use static_cell::insert_static_cell;

/// How long a cube the cup let go of stays out of contact with the tool (s): in
/// 0.1 s it falls 49 mm, clear of the lip ([`World::vacuum_release`]).
const LET_GO_S: f64 = 0.1;

/// Collision group of the cubes.
const G_CUBE: Group = Group::GROUP_1;
/// Collision group of the static cell (floor, belt, rails, bins, base).
const G_STATIC: Group = Group::GROUP_2;
/// Collision group of the gripper (cup, fingers).
const G_TOOL: Group = Group::GROUP_3;
/// Collision group of the arm's housings and the gripper body.
const G_ARM: Group = Group::GROUP_4;

/// What a cube collides with: other cubes, the static cell, the arm and, unless the cup
/// holds it or has just let go of it, the tool.
fn cube_groups(touches_tool: bool) -> InteractionGroups {
    let mut filter = G_CUBE | G_STATIC | G_ARM;
    if touches_tool {
        filter |= G_TOOL;
    }
    InteractionGroups::new(G_CUBE, filter, InteractionTestMode::And)
}

/// The physics world for the cell's `[sim]` parameters and the gripper.
fn physics_world(sim: &SimParams, gripper: GripperKind) -> PhysicsWorld {
    let mut pw = PhysicsWorld::new();
    pw.gravity = PVec::new(0.0, 0.0, -9.81);
    pw.integration_parameters.dt = sim.dt_s;
    // rapier's solver iterations are substeps (TGS soft): each re-assembles and
    // factors the arm's multibody mass matrix and re-solves every contact and joint
    // servo, so the step's cost is about proportional to them. `[sim]
    // solver_iterations` (default 2; see [`crate::model::SimParams`]).
    pw.integration_parameters.num_solver_iterations = sim.solver_iterations;
    // Contacts between two moving bodies (cube–cube, cube–finger pad): rapier's
    // default (30 Hz, ζ = 10) is tuned for piles and, for a 0.1 kg cube squeezed
    // with 40 N, lets each RG2 pad sink ~13 mm into it: deeper than the 8 mm pad,
    // so the contact normal flips and the cube is squeezed out. 120 Hz, ζ = 1
    // keeps the pads within 0.5 mm of the faces.
    pw.integration_parameters.contact_softness = SpringCoefficients::new(120.0, 1.0);
    // The squeeze impulses (40 N) are ~40× the cube's weight: with one PGS sweep per
    // solver iteration the two opposing pad contacts and their friction do not
    // converge and the held cube creeps along and around the pads (3 cm and 30° of
    // slip per lift, measured). Four sweeps converge them. The vacuum cup squeezes
    // nothing: two sweeps converge its joint servos and the cube piles (rapier's
    // default is one), and a 60 s vacuum run with two substeps and two sweeps takes
    // 0.61 of the instructions of four and four (docs/performance.md).
    pw.integration_parameters.num_internal_pgs_iterations = match gripper {
        GripperKind::Rg2 => 4,
        GripperKind::Vacuum => 2,
    };
    pw
}

/// One cube in the world.
#[derive(Clone, Debug)]
pub struct CubeBody {
    /// Sequence number (0 = first produced).
    pub id: usize,
    /// Its colour.
    pub color: PartColor,
    /// The rapier body.
    pub body: RigidBodyHandle,
    /// The rapier collider.
    pub collider: ColliderHandle,
}

/// What the gripper holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Hold {
    /// Nothing.
    None,
    /// Vacuum: a fixed joint to cube `index`.
    Vacuum {
        cube: usize,
        joint: ImpulseJointHandle,
    },
}

/// What the RG2's finger servos do.
#[derive(Clone, Copy, Debug, PartialEq)]
enum FingerMode {
    /// Position servos to a half-opening ([`World::command_fingers`]).
    Open,
    /// Closing onto a part at the force cap ([`World::grip_fingers`]).
    Squeeze,
    /// Holding a part, the fingers coupled ([`World::hold_fingers`]).
    Hold,
}

/// The belt's contact hook: gives every belt–cube contact the belt's surface velocity.
struct BeltHooks {
    belt: ColliderHandle,
    velocity: PVec,
}

impl PhysicsHooks for BeltHooks {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        // The solver's tangent velocity is that of body 1 relative to body 2 as seen
        // from body 2's side (checked by the belt test below).
        let sign = if context.collider1 == self.belt {
            1.0
        } else if context.collider2 == self.belt {
            -1.0
        } else {
            return;
        };
        let v = self.velocity * sign;
        if let Some(m) = context.rigid_mut() {
            for c in m.solver_contacts.iter_mut() {
                c.tangent_velocity = v;
            }
        }
    }
}

/// The simulated cell.
pub struct World {
    pw: PhysicsWorld,
    belt: ColliderHandle,
    /// Belt travel direction in the world.
    belt_dir: PVec,
    belt_speed_m_s: f64,
    belt_running: bool,
    links: [RigidBodyHandle; 6],
    /// Joint coordinates are measured from this configuration (rad).
    q_zero: Joints,
    /// RG2 finger coordinates are measured from this half-opening (m).
    finger_zero_m: f64,
    joints: [MultibodyJointHandle; 6],
    fingers: Option<[MultibodyJointHandle; 2]>,
    finger_mode: FingerMode,
    /// Where each finger's servo reference is heading (half-opening, m).
    finger_goal_m: [f64; 2],
    /// Each finger's servo reference now (half-opening, m).
    finger_ref_m: [f64; 2],
    /// RG2: the opening (sum of both half-openings, m) before the last step.
    finger_width_before_m: Option<f64>,
    /// The finger servos' force cap (N).
    finger_cap_n: f64,
    kp: [f64; 6],
    kd: [f64; 6],
    finger_force_n: f64,
    cube_half_m: f64,
    cube_mass_kg: f64,
    cube_friction: f64,
    finger_friction: f64,
    flange_from_tcp: Iso3,
    cubes: Vec<CubeBody>,
    hold: Hold,
    /// The arm's and the tool's colliders with a name each, for contact reports.
    arm_parts: Vec<(ColliderHandle, &'static str)>,
    /// Vacuum: the cup's collider.
    cup: Option<ColliderHandle>,
    /// Vacuum: the ejector is on (the cup sucks); a seal forms on a face under the lip.
    suction_on: bool,
    /// Vacuum: the most the seal holds, `|Δp|·A` (N).
    hold_force_n: f64,
    /// Vacuum: the held cube's velocity at the previous step, for its inertial load.
    held_prev_vel: Option<PVec>,
    /// Vacuum: the last seal that broke under load: (time s, load N).
    seal_broke: Option<(f64, f64)>,
    /// A cube the cup has just let go of, and when (s): its contacts with the tool
    /// come back [`LET_GO_S`] later, once it has fallen clear of the lip.
    letting_go: Option<(usize, f64)>,
    /// Vacuum: the largest load the seal carried (N).
    max_seal_load_n: f64,
    cup_tolerance_m: f64,
    /// Vacuum: the cup's lip lies on a face all round ([`crate::payload::seal_fits`]):
    /// else no seal forms.
    lip_fits_face: bool,
    /// Steps taken; time is `steps · dt` (no accumulated sum, so 300 s reads 300 s).
    steps: u64,
}

impl World {
    /// Builds the world with the arm at `q0` (rad).
    ///
    /// `collision` is the cell's collision model: its bodies become the static world
    /// and its robot links the arm's colliders.
    pub fn new(cell: &Cell, collision: &CollisionModel, gripper: GripperKind, q0: &Joints) -> Self {
        Self::build(cell, collision, gripper, q0, true)
    }

    /// [`World::new`]; with `arm_colliders = false` the arm's housings get no
    /// colliders (the tool's cup or fingers stay): for measuring what they cost
    /// (`benches/sim.rs`), never for a certificate.
    pub(crate) fn build(
        cell: &Cell,
        collision: &CollisionModel,
        gripper: GripperKind,
        q0: &Joints,
        arm_colliders: bool,
    ) -> Self {
        let sim = &cell.sim;
        let conv = &cell.conveyor;
        let mut pw = physics_world(sim, gripper);
        let belt = insert_static_cell(&mut pw, collision, sim.belt_friction);
        let arm = insert_arm(&mut pw, cell, collision, gripper, q0, arm_colliders);
        let world_from_flange =
            cell.robot.world_from_base * crate::kinematics::link_frames(&cell.robot, q0)[6];
        let tool = insert_gripper(
            &mut pw,
            arm.links[5],
            &world_from_flange,
            &ToolSpec::of_cell(cell, gripper),
        );
        let (links, joints, fingers) = (arm.links, arm.joints, tool.fingers);
        let mut arm_parts = arm.parts;
        arm_parts.extend(tool.parts);
        let belt_dir = vec_to_parry(&conv.travel_dir_world());
        Self {
            pw,
            belt,
            belt_dir,
            belt_speed_m_s: conv.speed_m_s,
            belt_running: true,
            links,
            q_zero: *q0,
            finger_zero_m: 0.5 * cell.tool.gripper.stroke_m,
            joints,
            fingers,
            finger_mode: FingerMode::Open,
            finger_goal_m: [0.5 * cell.tool.gripper.stroke_m; 2],
            finger_ref_m: [0.5 * cell.tool.gripper.stroke_m; 2],
            finger_width_before_m: None,
            finger_cap_n: cell.tool.gripper.force_n,
            kp: sim.kp_nm_rad,
            kd: sim.kd_nm_s_rad,
            finger_force_n: cell.tool.gripper.force_n,
            cube_half_m: 0.5 * cell.producer.cube_size_m,
            cube_mass_kg: cell.producer.cube_mass_kg,
            cube_friction: sim.belt_friction,
            finger_friction: sim.finger_friction,
            flange_from_tcp: cell.tool.flange_from_tcp,
            cubes: Vec::new(),
            hold: Hold::None,
            cup: tool.cup,
            arm_parts,
            suction_on: false,
            hold_force_n: cell.tool.gripper.vacuum_hold_force_n(),
            held_prev_vel: None,
            seal_broke: None,
            letting_go: None,
            max_seal_load_n: 0.0,
            cup_tolerance_m: cell.tool.gripper.cup_tolerance_m,
            lip_fits_face: crate::payload::seal_fits(
                cell.producer.cube_size_m,
                cell.tool.gripper.cup_diameter_m,
            )
            .seals(),
            steps: 0,
        }
    }

    /// Simulated time since the start (s).
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * self.pw.integration_parameters.dt
    }

    /// Advances the physics by one time step.
    pub fn step(&mut self) {
        let velocity = if self.belt_running {
            self.belt_dir * self.belt_speed_m_s
        } else {
            PVec::ZERO
        };
        self.ramp_fingers();
        self.finger_width_before_m = self.finger_positions_m().map(|x| x[0] + x[1]);
        let hooks = BeltHooks {
            belt: self.belt,
            velocity,
        };
        if self.belt_running {
            // A cube on a slow belt moves below rapier's sleep threshold and fell
            // asleep: the belt then carried nothing (a 0.05 m/s belt stalled after its
            // first cube). Every cube touching the running belt stays awake.
            for c in &self.cubes {
                let body = &self.pw.bodies[c.body];
                if body.is_sleeping()
                    && body.is_enabled()
                    && self
                        .pw
                        .narrow_phase
                        .contact_pair(self.belt, c.collider)
                        .is_some_and(|p| p.has_any_active_contact())
                {
                    self.pw.bodies[c.body].wake_up(true);
                }
            }
        }
        if let Some((c, t0)) = self.letting_go
            && self.time_s() - t0 >= LET_GO_S
        {
            self.set_cube_touches_tool(c, true);
            self.letting_go = None;
        }
        self.pw.step_with_events(&hooks, &());
        self.steps += 1;
        self.update_seal();
    }

    /// Vacuum: forms a seal when the suction is on and a cube face lies flat under the
    /// cup's lip; breaks it when the pull on the cup (the cube's weight plus its inertial
    /// load, `m·|a − g|`, while nothing else supports it) exceeds `|Δp|·A`.
    fn update_seal(&mut self) {
        let dt = self.pw.integration_parameters.dt;
        match self.hold {
            Hold::Vacuum { cube, joint } => {
                let b = &self.pw.bodies[self.cubes[cube].body];
                let v = b.linvel();
                let prev = self.held_prev_vel.replace(v);
                let Some(prev) = prev else { return };
                let supported = self
                    .pw
                    .narrow_phase
                    .contact_pairs_with(self.cubes[cube].collider)
                    .any(|p| p.has_any_active_contact());
                if supported {
                    return;
                }
                let a = (v - prev) / dt;
                let g = PVec::new(0.0, 0.0, -9.81);
                let load_n = self.cube_mass_kg * (a - g).length();
                self.max_seal_load_n = self.max_seal_load_n.max(load_n);
                if load_n > self.hold_force_n {
                    self.let_go(cube, joint);
                    self.hold = Hold::None;
                    self.held_prev_vel = None;
                    self.seal_broke = Some((self.time_s(), load_n));
                    // The ejector stays on, but the lip has left the face: no new seal
                    // until the controller cycles the suction.
                    self.suction_on = false;
                }
            }
            Hold::None => {
                if self.suction_on
                    && let Some(i) = self.face_under_cup()
                {
                    self.vacuum_attach(i);
                }
            }
        }
    }

    /// Vacuum: the cube whose top face lies flat under the cup, within the lip's
    /// compliance (`cup_tolerance`) along the face normal and laterally, face normal
    /// within 10° of the cup axis; none when the lip overhangs the face (the seal rule
    /// `verify` checks, [`crate::payload::seal_fits`]).
    fn face_under_cup(&self) -> Option<usize> {
        self.cup?;
        if !self.lip_fits_face {
            return None;
        }
        let tcp = self.world_from_tcp();
        let axis = tcp.rotation * Vector3::z();
        let half = self.cube_half_m;
        let tol = self.cup_tolerance_m;
        self.cubes.iter().position(|c| {
            let body = &self.pw.bodies[c.body];
            if !body.is_enabled() {
                return false;
            }
            let cube = from_parry(body.position());
            if (cube.translation.vector - tcp.translation.vector).norm() > 3.0 * half {
                return false;
            }
            let (up, _) = super::perception::top_face_axes(&cube);
            let top = cube.translation.vector + up * half;
            let d = tcp.translation.vector - top;
            let lateral = (d - up * d.dot(&up)).norm();
            let normal = d.dot(&up).abs();
            -up.dot(&axis) > 10f64.to_radians().cos() && lateral <= tol && normal <= tol
        })
    }

    /// Vacuum: switches the ejector on; the seal forms at the next step if a face lies
    /// under the cup.
    pub fn vacuum_on(&mut self) {
        self.suction_on = true;
    }

    /// Vacuum: the pressure switch: `true` while the cup holds a seal.
    pub fn vacuum_sealed(&self) -> bool {
        matches!(self.hold, Hold::Vacuum { .. })
    }

    /// Vacuum: the last seal that broke under load, `(time s, load N)`.
    pub fn seal_broke(&self) -> Option<(f64, f64)> {
        self.seal_broke
    }

    /// Vacuum: the largest pull the seal carried so far (N), and the most it holds.
    pub fn seal_load_n(&self) -> (f64, f64) {
        (self.max_seal_load_n, self.hold_force_n)
    }

    /// Every touch between an arm or tool collider and a cube: `(part, cube, depth m)`,
    /// appended to `out` (cleared first). Depth is the deepest contact's penetration
    /// (0 when touching within the contact margin).
    pub fn arm_cube_contacts(&self, out: &mut Vec<(&'static str, usize, f64)>) {
        out.clear();
        for &(h, name) in &self.arm_parts {
            for pair in self.pw.narrow_phase.contact_pairs_with(h) {
                if !pair.has_any_active_contact() {
                    continue;
                }
                let other = if pair.collider1 == h {
                    pair.collider2
                } else {
                    pair.collider1
                };
                let Some(c) = self.pw.colliders.get(other) else {
                    continue;
                };
                if c.user_data == 0 || c.user_data >= static_cell::STATIC_TAG {
                    continue;
                }
                let cube = (c.user_data - 1) as usize;
                let depth_m = pair
                    .find_deepest_contact()
                    .map_or(0.0, |(_, k)| (-k.dist).max(0.0));
                out.push((name, cube, depth_m));
            }
        }
    }

    /// Every touch between cube `cube` and a cell body other than the belt's top (which
    /// a part rests on until it is lifted): `(index into the collision model's bodies,
    /// depth m)`, appended to `out` (cleared first). For the part the gripper holds.
    pub fn cube_cell_contacts(&self, cube: usize, out: &mut Vec<(usize, f64)>) {
        out.clear();
        let Some(c) = self.cubes.get(cube) else {
            return;
        };
        for pair in self.pw.narrow_phase.contact_pairs_with(c.collider) {
            if !pair.has_any_active_contact() {
                continue;
            }
            let other = if pair.collider1 == c.collider {
                pair.collider2
            } else {
                pair.collider1
            };
            if other == self.belt {
                continue;
            }
            let Some(o) = self.pw.colliders.get(other) else {
                continue;
            };
            // Rapier's solver also keeps speculative contacts a little apart: only a
            // point at or below zero distance is a touch.
            let deepest_m = pair.find_deepest_contact().map(|(_, k)| k.dist);
            if let Some(dist_m) = deepest_m.filter(|&d| d <= 0.0)
                && o.user_data >= static_cell::STATIC_TAG
            {
                out.push(((o.user_data - static_cell::STATIC_TAG) as usize, -dist_m));
            }
        }
    }

    /// Starts or stops the belt. Restarting wakes the cubes resting on it, and only
    /// those: waking every cube would wake the full bins too, and their resting contacts
    /// would then be solved for the two seconds rapier waits before putting a body back
    /// to sleep — after every pick (measured: 40 % of a 300 s run's wall time).
    pub fn set_belt_running(&mut self, running: bool) {
        if running && !self.belt_running {
            for c in &self.cubes {
                let on_belt = self
                    .pw
                    .narrow_phase
                    .contact_pair(self.belt, c.collider)
                    .is_some_and(|p| p.has_any_active_contact());
                if on_belt {
                    self.pw.bodies[c.body].wake_up(true);
                }
            }
        }
        self.belt_running = running;
    }

    /// Whether the belt moves.
    pub fn belt_running(&self) -> bool {
        self.belt_running
    }

    /// Drops a cube with its centre at `world_from_cube`.
    pub fn spawn_cube(&mut self, color: PartColor, world_from_cube: &Iso3) -> usize {
        let h = self.cube_half_m;
        let body = self.pw.insert_body(
            RigidBodyBuilder::dynamic()
                .pose(to_parry(world_from_cube))
                .linear_damping(0.05)
                .angular_damping(0.2),
        );
        let id = self.cubes.len();
        let collider = ColliderBuilder::cuboid(h, h, h)
            .user_data(id as u128 + 1)
            .mass(self.cube_mass_kg)
            .friction(self.cube_friction)
            .collision_groups(cube_groups(true));
        let collider = self
            .pw
            .colliders
            .insert_with_parent(collider, body, &mut self.pw.bodies);
        self.cubes.push(CubeBody {
            id,
            color,
            body,
            collider,
        });
        id
    }

    /// The cubes produced so far.
    pub fn cubes(&self) -> &[CubeBody] {
        &self.cubes
    }

    /// Pose of cube `i`'s centre in the world.
    pub fn world_from_cube(&self, i: usize) -> Iso3 {
        from_parry(self.pw.bodies[self.cubes[i].body].position())
    }

    /// Whether cube `i` is asleep in the physics (at rest, not simulated until touched).
    pub fn cube_sleeping(&self, i: usize) -> bool {
        self.pw.bodies[self.cubes[i].body].is_sleeping()
    }

    /// Linear speed of cube `i` (m/s).
    pub fn cube_speed_m_s(&self, i: usize) -> f64 {
        self.pw.bodies[self.cubes[i].body].linvel().length()
    }

    /// Measured joint positions (rad).
    pub fn joint_positions(&self) -> Joints {
        let mut q = [0.0; 6];
        for (i, jh) in self.joints.iter().enumerate() {
            if let Some((mb, link)) = self.pw.multibody_joints.get(*jh)
                && let Some(l) = mb.link(link)
            {
                q[i] = self.q_zero[i] + l.joint().coords()[3];
            }
        }
        q
    }

    /// The TCP pose in the world from the simulated links (not from FK).
    pub fn world_from_tcp(&self) -> Iso3 {
        from_parry(self.pw.bodies[self.links[5]].position()) * self.flange_from_tcp
    }

    /// Sets the servo references: position (rad) and velocity (rad/s) per joint.
    pub fn command_joints(&mut self, q_ref: &Joints, qd_ref: &Joints) {
        for (i, jh) in self.joints.iter().enumerate() {
            if let Some((mb, link)) = self.pw.multibody_joints.get_mut(*jh)
                && let Some(l) = mb.link_mut(link)
            {
                l.joint.data.set_motor(
                    JointAxis::AngX,
                    q_ref[i] - self.q_zero[i],
                    qd_ref[i],
                    self.kp[i],
                    self.kd[i],
                );
            }
        }
    }

    /// RG2: commands both fingers to an opening (distance of each pad's inner face from
    /// the TCP axis, m), each by its own position servo whose reference moves at the
    /// gripper's speed, force capped at the gripper's force limit. No-op for the vacuum
    /// cup.
    pub fn command_fingers(&mut self, half_opening_m: f64) {
        self.finger_mode = FingerMode::Open;
        self.finger_goal_m = [half_opening_m; 2];
        self.finger_cap_n = self.finger_force_n;
    }

    /// RG2: closes both fingers onto whatever lies between them at the gripper's
    /// speed, each finger's servo capped at the gripper's force. Follow with
    /// [`World::hold_fingers`] once they have stopped. No-op for the vacuum cup.
    pub fn grip_fingers(&mut self) {
        self.finger_mode = FingerMode::Squeeze;
        self.finger_goal_m = [0.0; 2];
        self.finger_cap_n = self.finger_force_n;
    }

    /// RG2: holds the grip like the real gripper's linkage, in which both fingers move
    /// together: each finger's target becomes its current half-opening minus
    /// `F / kp`, so each squeezes with the gripper's force `F` where it is; the cap
    /// stays at `F` (the gripper's rating is never exceeded).
    ///
    /// Why: two independent servos both driven to a target inside the cube saturate at
    /// their caps, and the net force on cube + fingers is then zero wherever they sit:
    /// under the arm's accelerations the cube and both fingers slid sideways together
    /// (±2 cm measured). With fixed targets a sideways shift `d` changes the two
    /// fingers' forces by `±kp·d` (a restoring `2·kp·d`), and a cube that turns and
    /// opens the fingers is pushed back (the finger on the far side keeps pushing `F`,
    /// the near one relaxes by `kp·d`).
    pub fn hold_fingers(&mut self) {
        if self.finger_mode != FingerMode::Squeeze {
            return;
        }
        let Some(x) = self.finger_positions_m() else {
            return;
        };
        self.finger_mode = FingerMode::Hold;
        let target = x.map(|x| x - self.finger_force_n / FINGER_KP_N_M);
        self.finger_goal_m = target;
        self.finger_ref_m = target;
        self.finger_cap_n = self.finger_force_n;
    }

    /// Moves the finger servo references toward their goals at the gripper's speed and
    /// sets the servos (velocity feed-forward = the reference's speed).
    fn ramp_fingers(&mut self) {
        let Some(fingers) = self.fingers else { return };
        // The linkage closes on a part that got narrower (a cube turning into the pads
        // after a grasp across its corners): when the two fingers together have moved
        // in beyond their squeeze offset, both references follow, so each finger keeps
        // pressing `F`. A sideways shift (one in, one out) leaves the sum, and the
        // centring stiffness, unchanged.
        if self.finger_mode == FingerMode::Hold
            && let Some(x) = self.finger_positions_m()
        {
            let offset_m = self.finger_force_n / FINGER_KP_N_M;
            let slack_m = (x[0] - self.finger_ref_m[0]) + (x[1] - self.finger_ref_m[1]);
            if slack_m < 2.0 * offset_m - 1e-4 {
                let d = 0.5 * (2.0 * offset_m - slack_m);
                for k in 0..2 {
                    self.finger_ref_m[k] = (self.finger_ref_m[k] - d).max(-0.002);
                    self.finger_goal_m[k] = self.finger_ref_m[k];
                }
            }
        }
        let max_step_m = FINGER_SPEED_M_S * self.pw.integration_parameters.dt;
        for (k, jh) in fingers.into_iter().enumerate() {
            let step_m =
                (self.finger_goal_m[k] - self.finger_ref_m[k]).clamp(-max_step_m, max_step_m);
            self.finger_ref_m[k] += step_m;
            let speed_m_s = step_m / self.pw.integration_parameters.dt;
            if let Some((mb, link)) = self.pw.multibody_joints.get_mut(jh)
                && let Some(l) = mb.link_mut(link)
            {
                l.joint.data.set_motor(
                    JointAxis::LinX,
                    self.finger_ref_m[k] - self.finger_zero_m,
                    speed_m_s,
                    FINGER_KP_N_M,
                    FINGER_KD_N_S_M,
                );
                l.joint
                    .data
                    .set_motor_max_force(JointAxis::LinX, self.finger_cap_n);
            }
        }
    }

    /// RG2: the current half-openings of the two fingers (m).
    pub fn finger_positions_m(&self) -> Option<[f64; 2]> {
        let fingers = self.fingers?;
        let mut out = [0.0; 2];
        for (k, jh) in fingers.iter().enumerate() {
            let (mb, link) = self.pw.multibody_joints.get(*jh)?;
            out[k] = self.finger_zero_m + mb.link(link)?.joint().coords()[0];
        }
        Some(out)
    }

    /// RG2: how fast the two fingers closed together over the last step (m/s): the
    /// change of the opening (sum of both half-openings), so a sideways shift of the
    /// pair reads 0. A linkage still closing has not stopped on a part (the gripper's
    /// grip detection waits for the stop). Measured from positions: rapier's joint
    /// velocity of a finger pressed on a cube reads 2.3 mm/s with the finger at rest.
    pub fn finger_closing_speed_m_s(&self) -> Option<f64> {
        let before = self.finger_width_before_m?;
        let x = self.finger_positions_m()?;
        Some((before - (x[0] + x[1])) / self.pw.integration_parameters.dt)
    }

    /// RG2: the squeeze each finger's servo reports (N): `kp·(x − x_ref)` capped at
    /// the force limit, as the gripper reads it from its motor current. With nothing
    /// between the pads a holding finger reaches its reference and the reading drops to
    /// zero.
    pub fn finger_forces_n(&self) -> Option<[f64; 2]> {
        let x = self.finger_positions_m()?;
        Some(std::array::from_fn(|k| {
            (FINGER_KP_N_M * (x[k] - self.finger_ref_m[k])).clamp(0.0, self.finger_cap_n)
        }))
    }

    /// RG2: whether the fingers are closing or holding (not commanded open).
    pub fn fingers_gripping(&self) -> bool {
        self.fingers.is_some() && self.finger_mode != FingerMode::Open
    }

    /// RG2: the number of finger pads touching cube `i`.
    pub fn finger_touches(&self, i: usize) -> usize {
        let Some(fingers) = self.fingers else {
            return 0;
        };
        let cube = self.cubes[i].collider;
        let mut n = 0;
        for jh in fingers {
            let Some((mb, link)) = self.pw.multibody_joints.get(jh) else {
                continue;
            };
            let Some(l) = mb.link(link) else { continue };
            let body = l.rigid_body_handle();
            for &c in self.pw.bodies[body].colliders() {
                if let Some(pair) = self.pw.narrow_phase.contact_pair(c, cube)
                    && pair.has_any_active_contact()
                {
                    n += 1;
                }
            }
        }
        n
    }

    /// The reject gate: takes cube `i` off the belt into the reject chute, out of the
    /// physics (its body is disabled and parked at `world_from_chute`). The cell's
    /// reject gate beside the stop point is not modelled as a body; the controller uses
    /// it only for a cube it gave up on, and the report counts it.
    pub fn reject_cube(&mut self, i: usize, world_from_chute: &Iso3) {
        if self.vacuum_held() == Some(i) {
            self.vacuum_release();
        }
        let body = &mut self.pw.bodies[self.cubes[i].body];
        body.set_position(to_parry(world_from_chute), true);
        body.set_linvel(PVec::ZERO, false);
        body.set_angvel(PVec::ZERO, false);
        body.set_enabled(false);
    }

    /// Vacuum: attaches cube `i` rigidly to the flange where it is now (the seal).
    fn vacuum_attach(&mut self, i: usize) {
        if let Hold::Vacuum { joint, .. } = self.hold {
            self.pw.remove_impulse_joint(joint);
        }
        if let Some((c, _)) = self.letting_go.take() {
            self.set_cube_touches_tool(c, true);
        }
        self.set_cube_touches_tool(i, false);
        let flange = self.links[5];
        let world_from_flange = from_parry(self.pw.bodies[flange].position());
        let world_from_cube = self.world_from_cube(i);
        let flange_from_cube = world_from_flange.inverse() * world_from_cube;
        let joint = FixedJointBuilder::new()
            .local_frame1(to_parry(&flange_from_cube))
            .local_frame2(PPose::IDENTITY)
            .contacts_enabled(false);
        let jh = self
            .pw
            .insert_impulse_joint(flange, self.cubes[i].body, joint);
        self.hold = Hold::Vacuum { cube: i, joint: jh };
    }

    /// Wakes every cube within `radius_m` (horizontally) of `p_world`: the pile a
    /// released cube is about to land on, so it meets moving bodies (a cube at rest in
    /// a bin sleeps; see [`World::set_belt_running`]).
    pub fn wake_cubes_near(&mut self, p_world: &Point3<f64>, radius_m: f64) {
        for c in &self.cubes {
            let b = &mut self.pw.bodies[c.body];
            let t = b.translation();
            let (dx, dy) = (t.x - p_world.x, t.y - p_world.y);
            if b.is_sleeping() && dx * dx + dy * dy <= radius_m * radius_m {
                b.wake_up(true);
            }
        }
    }

    /// Vacuum: releases whatever the cup holds.
    pub fn vacuum_release(&mut self) {
        self.suction_on = false;
        self.held_prev_vel = None;
        if let Hold::Vacuum { cube, joint } = self.hold {
            self.let_go(cube, joint);
        }
        self.hold = Hold::None;
    }

    /// Whether cube `i` collides with the tool (the cup). Off while the cup holds it:
    /// the fixed joint is the hold, and the cup–cube contact solved beside it stored a
    /// push that, at release, kicked the cube 0.11 m/s sideways and 2.3 rad/s (measured)
    /// and carried it 26 mm off its drop cell during the fall, onto a bin wall's top.
    fn set_cube_touches_tool(&mut self, i: usize, on: bool) {
        let c = self.cubes[i].collider;
        self.pw.colliders[c].set_collision_groups(cube_groups(on));
    }

    /// Ends the cup's hold on `cube`: the cube falls free and meets the tool again
    /// [`LET_GO_S`] later.
    fn let_go(&mut self, cube: usize, joint: ImpulseJointHandle) {
        self.pw.remove_impulse_joint(joint);
        self.pw.bodies[self.cubes[cube].body].wake_up(true);
        self.letting_go = Some((cube, self.time_s()));
    }

    /// The cube the vacuum cup holds: the simulator's truth, for the observer and the
    /// accounting, never for the controller (it reads [`World::vacuum_sealed`]).
    pub fn vacuum_held(&self) -> Option<usize> {
        match self.hold {
            Hold::Vacuum { cube, .. } => Some(cube),
            Hold::None => None,
        }
    }

    /// A cube centre's position in the world.
    pub fn cube_center_world(&self, i: usize) -> Point3<f64> {
        Point3::from(self.world_from_cube(i).translation.vector)
    }

    /// Finger friction coefficient in use.
    pub fn finger_friction(&self) -> f64 {
        self.finger_friction
    }
}
