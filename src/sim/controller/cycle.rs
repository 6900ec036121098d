//! A cycle's life: opened when a cube is ready, planned from the picture, given up
//! after its retries (the cube then goes to the reject chute).

use std::collections::VecDeque;
use std::sync::Arc;

use crate::math::{Iso3, Joints, Translation3, UnitQuaternion, Vector3};
use crate::model::{GripperKind, PartColor};
use crate::motion::TargetId;

use super::Simulation;
use super::queue::{Action, Mode};
use crate::sim::options::PickFrames;
use crate::sim::perception::{Perception, PickTarget};
use crate::sim::report::{
    CycleLog, CycleOutcome, CycleStep, CycleStepKind, FailureEvent, FailureKind,
};

pub(super) struct Cycle {
    pub(super) ready_t_s: f64,
    pub(super) color: PartColor,
    pub(super) attempts: u32,
    pub(super) log: CycleLog,
}

impl Cycle {
    pub(super) fn step(&mut self, what: CycleStepKind, time_s: f64) {
        self.log.steps.push(CycleStep { what, time_s });
    }
}

impl Simulation<'_> {
    pub(super) fn fail(&mut self, kind: FailureKind) {
        let retries = self.cell.sim.retries;
        let Some(c) = self.cycle.as_mut() else {
            return;
        };
        c.attempts += 1;
        let t = self.world.time_s();
        c.step(kind.failed_step(), t);
        if c.attempts > retries {
            let attempts = c.attempts;
            self.books.failures.given_up.push(FailureEvent {
                time_s: t,
                kind,
                attempts,
            });
            if let Some(mut c) = self.cycle.take() {
                c.log.outcome = CycleOutcome::GivenUp;
                c.log.attempts = attempts;
                self.books.cycles.push(c.log);
            }
            self.watchdog.last_progress_s = t;
            self.reject_at_stop();
        }
        self.camera.backoff_until_s = self.world.time_s() + 0.5;
    }

    /// After a give-up: the reject gate pushes the cube at the stop point off the belt
    /// into the reject chute beside it, so the line does not stall behind a cube that
    /// cannot be picked (one tipped onto an edge, one the camera cannot see…).
    pub(super) fn reject_at_stop(&mut self) {
        let held = self.carried();
        let Some(i) = (0..self.world.cubes().len()).find(|&i| {
            self.books.bin_of[i].is_none()
                && !self.books.rejected[i]
                && held != Some(i)
                && self
                    .sensors
                    .on_belt_at(&self.world.cube_center_world(i), self.sensors.stop_x_m)
        }) else {
            return;
        };
        // The chute: beside the belt at the stop point, below the belt top.
        let conv = &self.cell.conveyor;
        let world_from_chute = conv.world_from_conveyor
            * Iso3::translation(
                conv.stop_x_m,
                -(0.5 * conv.width_m + 0.2),
                -0.5 * conv.belt_height_m,
            );
        let at = self.world.cube_center_world(i);
        self.world.reject_cube(i, &world_from_chute);
        self.books.rejected[i] = true;
        self.books.ledger.rejected(self.world.time_s(), i, &at);
    }

    /// Opens the cycle for the cube now ready at the stop point (once per cube).
    pub(super) fn ensure_cycle(&mut self, t: f64) {
        if self.cycle.is_none() {
            let mut c = Cycle {
                ready_t_s: t,
                color: PartColor::Red,
                attempts: 0,
                log: CycleLog {
                    color: None,
                    bin: None,
                    attempts: 0,
                    outcome: CycleOutcome::Unfinished,
                    cycle_s: None,
                    steps: Vec::new(),
                },
            };
            c.step(CycleStepKind::Ready, t);
            self.cycle = Some(c);
        }
    }

    /// The way back from the release at `drop_id` blended into the next cycle's
    /// descent (the vacuum, a picture of the next cube already taken on the way, a
    /// certified blend): `true` when the next cycle's actions are queued.
    pub(super) fn blend_into_next(
        &mut self,
        perception: &mut dyn Perception,
        drop_id: &TargetId,
        q_drop: &Joints,
    ) -> bool {
        if self.opts.gripper != GripperKind::Vacuum
            || self.camera.early.is_none()
            || self.cycle.is_some()
            || self.cycle_plan.blend(drop_id, &TargetId::Pick).is_none()
        {
            return false;
        }
        self.queue.actions.clear();
        self.start_cycle_from(perception, Some((drop_id.clone(), *q_drop)));
        self.queue.mode == Mode::Busy && !self.queue.actions.is_empty()
    }

    pub(super) fn start_cycle(&mut self, perception: &mut dyn Perception) {
        self.start_cycle_from(perception, None);
    }

    /// Opens and plans the cycle for the cube at the stop point; `from_drop`: the arm
    /// is still at a release (the drop's id and configuration) and returns through the
    /// pick approach without stopping.
    pub(super) fn start_cycle_from(
        &mut self,
        perception: &mut dyn Perception,
        from_drop: Option<(TargetId, Joints)>,
    ) {
        let t = self.t();
        self.ensure_cycle(t);
        let cubes = self.cube_states();
        let early = self.camera.early.take();
        if let Some(c) = self.cycle.as_mut() {
            c.step(CycleStepKind::Picture, early.as_ref().map_or(t, |e| e.1));
        }
        let q_arm = self.world.joint_positions();
        let target = match early {
            Some((target, _)) => Some(target),
            None => perception.perceive_with_arm(self.cell, &cubes, &q_arm),
        };
        let Some(target) = target else {
            self.books.failures.detection_attempts += 1;
            self.fail(FailureKind::Detection);
            return;
        };
        let Some(bin) = self.cell.bin_for(target.color) else {
            self.books.failures.detection_attempts += 1;
            self.fail(FailureKind::Detection);
            return;
        };
        if let Some(c) = self.cycle.as_mut() {
            c.color = target.color;
            c.log.color = Some(target.color);
            c.log.bin = Some(bin.id.clone());
            c.step(CycleStepKind::Target, t);
        }
        let plan = self.plan(&target, bin.id.clone(), from_drop);
        let Some(mut plan) = plan else {
            self.books.failures.ik_attempts += 1;
            self.fail(FailureKind::Ik);
            return;
        };
        // The picture's result reaches the controller `perception_latency` later.
        let latency_s = self.cell.faults.perception_latency_s;
        if latency_s > 0.0 {
            plan.push_front(Action::Dwell(latency_s));
        }
        // The observer's identification of the cube aimed at: the one whose top face
        // is nearest the aimed point (for contact exemption and the grasp record).
        let yaw = match self.opts.gripper {
            GripperKind::Vacuum => 0.0,
            GripperKind::Rg2 => target.yaw_rad + self.yaw_error_rad(),
        };
        self.grasp.aim = Some((target.top_world, yaw));
        self.grasp.handled = self.cube_nearest(&target.top_world);
        if self.opts.keep_frames {
            self.books.frames.push(PickFrames {
                time_s: t,
                camera: target.frame.clone(),
                top_view: crate::sim::render_top_view(
                    self.cell,
                    &cubes,
                    &self.world.world_from_tcp(),
                ),
            });
        }
        self.queue.actions = plan;
        self.queue.mode = Mode::Busy;
    }

    /// The cycle for one detected cube: the certified cycle, with the grasp (and the
    /// retreat above it) moved to where vision saw the cube and the drop to the bin's
    /// next free cell, each corrected on the certified branch nearest the certified
    /// configuration ([`CellIk::nearest_on_branch`]). The vacuum cup descends from the
    /// wait pose straight to the grasp, as the certified pick approach → pick move
    /// does; the RG2 first turns to the cube's yaw above it.
    pub(super) fn plan(
        &mut self,
        target: &PickTarget,
        bin_id: String,
        from_drop: Option<(TargetId, Joints)>,
    ) -> Option<VecDeque<Action>> {
        let cell = self.cell;
        let g = &cell.tool.gripper;
        let yaw = match self.opts.gripper {
            GripperKind::Vacuum => 0.0,
            GripperKind::Rg2 => target.yaw_rad + self.yaw_error_rad(),
        };
        // The certified pick's depth below the top face and its approach above it
        // (`Cell::pick_pose_world`, `Cell::pick_approach_pose_world`): the RG2's
        // fingertips 2 cm above the belt, so the pads cover the cube's sides. At 1 cm
        // the collision model's TCP tip (8 mm radius) touched the belt in every grasp
        // (1.2 mm deep with the servos' 3 mm sag).
        let grasp_depth_m = self.opts.gripper.tcp_below_top_m(cell.producer.cube_size_m);
        let grasp_p = target.top_world - Vector3::z() * grasp_depth_m;
        let pre_p = grasp_p + Vector3::z() * cell.targets.approach_height_m;
        let grasp = Self::pose_at(cell, &grasp_p, yaw);
        let pre = Self::pose_at(cell, &pre_p, yaw);
        let bi = cell.bins.iter().position(|b| b.id == bin_id)?;
        let bin = &cell.bins[bi];
        let offset = self.drops.next(&bin.id);
        let drop = cell.drop_pose_world(bin);
        // The cup holds the cube at the yaw it had on the belt (up to ±45°): turned
        // back by that yaw at the drop, the cube lands square to the world axes, inside
        // its grid cell. Released at its belt yaw, a cube in a corner cell reached
        // √2·s/2 from its centre and landed on the wall top (slow belt, seed 1: the
        // first cube tipped out of the green bin). The RG2 already squares the cube to
        // its fingers at the grasp.
        let land_yaw_rad = match self.opts.gripper {
            GripperKind::Vacuum => -target.yaw_rad,
            GripperKind::Rg2 => 0.0,
        };
        let drop = Iso3::from_parts(
            Translation3::from(drop.translation.vector + bin.world_from_bin.rotation * offset),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), land_yaw_rad) * drop.rotation,
        );
        let (pa, p, d) = (self.targets.pa, self.targets.pick, self.targets.drops[bi]);
        let q_pre = self.on_branch(&pre, &pa)?;
        let q_grasp = self.on_branch(&grasp, &p)?;
        let q_drop = self.on_branch(&drop, &d)?;
        self.trace.pre_grasp.push((q_pre, q_grasp));
        self.grasp.pose = Some(grasp);
        let settle = cell.sim.settle_time_s;
        let act = g.actuation_time_s;
        let mut a = VecDeque::new();
        let mut q0 = self.servo.q_ref;
        let drop_id = TargetId::BinDrop(bin.id.clone());
        let (pa_id, p_id) = (&TargetId::PickApproach, &TargetId::Pick);
        let back_blend = from_drop.as_ref().and_then(|(from_id, q_from)| {
            let b = self.cycle_plan.blend(from_id, p_id)?;
            Some(self.cycle_plan.retarget_blend(b, &[*q_from, pa.q, q_grasp]))
        });
        if let Some(tr) = back_blend {
            // Still at the last release: back through the pick approach into the
            // descent without stopping.
            self.trace.blended_moves += 1;
            a.push_back(Action::Blend(Arc::new(tr), None));
        } else if let Some((from_id, q_from)) = &from_drop {
            a.push_back(self.cycle_move(from_id, pa_id, q_from, &pa.q));
            a.push_back(self.cycle_move(pa_id, p_id, &pa.q, &q_grasp));
        } else if Some(q0) == self.camera.q_clear {
            // Out of view, beside the wait pose: back along the certified segment.
            a.push_back(Action::Move(Arc::new(
                self.cycle_plan.timing.straight(&q0, &pa.q),
            )));
            q0 = pa.q;
        }
        if from_drop.is_none() {
            match self.opts.gripper {
                GripperKind::Vacuum => a.push_back(self.cycle_move(pa_id, p_id, &q0, &q_grasp)),
                GripperKind::Rg2 => {
                    a.push_back(self.cycle_move(pa_id, p_id, &q0, &q_pre));
                    a.push_back(self.cycle_move(pa_id, p_id, &q_pre, &q_grasp));
                }
            }
        }
        a.push_back(Action::Settle(settle));
        a.push_back(Action::Grip);
        a.push_back(Action::Dwell(act));
        a.push_back(Action::HoldGrip);
        let lift_blend = match self.opts.gripper {
            GripperKind::Vacuum => self.cycle_plan.blend(p_id, &drop_id).map(|b| {
                let tr = self.cycle_plan.retarget_blend(b, &[q_grasp, q_pre, q_drop]);
                // The lift's own duration: when it would have ended, stopping.
                let lift_s = self.cycle_plan.timing.duration_s(&q_grasp, &q_pre);
                (tr, lift_s)
            }),
            GripperKind::Rg2 => None,
        };
        match lift_blend {
            Some((tr, lift_s)) => {
                self.trace.blended_moves += 1;
                a.push_back(Action::Blend(Arc::new(tr), Some(lift_s)));
            }
            None => {
                a.push_back(self.cycle_move(p_id, pa_id, &q_grasp, &q_pre));
                a.push_back(Action::Verify);
                a.push_back(self.cycle_move(pa_id, &drop_id, &q_pre, &q_drop));
            }
        }
        a.push_back(Action::Settle(settle));
        a.push_back(Action::Release(Some((bin.id.clone(), offset))));
        a.push_back(Action::Dwell(act));
        a.push_back(Action::Return(drop_id.clone(), q_drop));
        Some(a)
    }
}
