//! The action queue: a cycle is planned as a queue of actions (moves, blends, dwells,
//! settles, grip, release, checks), executed one after the other, step by step.

use std::collections::VecDeque;
use std::sync::Arc;

use crate::math::{Joints, Vector3};
use crate::model::GripperKind;
use crate::motion::TargetId;
use crate::motion::profile::Trajectory;

use super::Simulation;
use crate::sim::perception::Perception;
use crate::sim::report::{CycleStepKind, FailureKind, OccludedPicture, UncertifiedMotion};

/// The TCP speed (m/s, simulated links, over the last step) below which the arm has
/// come to rest at a grasp or release pose. A fixed `sim.settle_time` dwell (0.05 s)
/// at both cost 0.1 s a cycle, 0.3 cubes/min in a 300 s vacuum run; the arm usually
/// is at rest when its move ends.
pub(super) const ARM_AT_REST_M_S: f64 = 0.005;

/// RG2: the fingers' closing speed (sum of both, m/s) below which they have stopped
/// on a part. Free-closing at 0.3 N against the servo damping reads 10 mm/s.
pub(super) const FINGERS_STOPPED_M_S: f64 = 0.002;

/// RG2: how long the grasp check after the lift waits for the fingers to stop (s).
pub(super) const GRIP_SETTLE_S: f64 = 0.5;

#[derive(Clone, Debug)]
pub(super) enum Action {
    /// A trajectory (shared: the queue is cloned as it runs).
    Move(Arc<Trajectory>),
    /// A certified blend through the pick approach ([`crate::motion::CycleBlend`]),
    /// with the time into it (s) at which to check the grasp (the lift's end, as the
    /// arm passes the pick approach), if any.
    Blend(Arc<Trajectory>, Option<f64>),
    /// The way back from a release: blended into the next descent when the next
    /// cube's picture is already taken and the blend is certified, else the move to
    /// the wait pose. The drop's id and configuration.
    Return(TargetId, Joints),
    Dwell(f64),
    /// Wait until the arm has come to rest (TCP slower than [`ARM_AT_REST_M_S`]), at
    /// most this long (s): the `sim.settle_time` before a grasp or a release.
    Settle(f64),
    Grip,
    /// RG2: the fingers have closed; hold the part ([`World::hold_fingers`]).
    HoldGrip,
    /// Let go; over a bin, its id and the release offset (bin frame, m) the part
    /// lands at in the bin's pile.
    Release(Option<(String, Vector3<f64>)>),
    Verify,
    Finish,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Mode {
    /// Executing the action queue.
    Busy,
    /// At the wait pose, watching the stop sensor.
    Idle,
}

/// The actions left of the current cycle, the one being executed and since when.
pub(super) struct ActionQueue {
    pub(super) actions: VecDeque<Action>,
    /// The action being executed and its start time (s).
    pub(super) current: Option<(Action, f64)>,
    pub(super) mode: Mode,
}

impl Default for ActionQueue {
    fn default() -> Self {
        Self {
            actions: VecDeque::new(),
            current: None,
            mode: Mode::Idle,
        }
    }
}

pub(super) fn action_name(a: &Action) -> &'static str {
    match a {
        Action::Move(_) => "a move",
        Action::Blend(..) => "a blended move",
        Action::Return(..) => "the way back from a release",
        Action::Dwell(_) => "a dwell",
        Action::Settle(_) => "the settle before a grasp or release",
        Action::Grip => "a grip",
        Action::HoldGrip => "a hold",
        Action::Release(_) => "a release",
        Action::Verify => "the grasp check",
        Action::Finish => "the cycle's end",
    }
}

/// Where the current action stands after a step.
enum Progress {
    /// Still running.
    Running,
    /// Done: the next action starts.
    Done,
    /// The action replaced the queue (a failed check queued the recovery): run what is
    /// current now.
    Replaced,
}

impl Simulation<'_> {
    /// The controller's step: when idle, open a cycle for a ready cube; when busy, take
    /// the next picture early if it can, watch the vacuum's pressure switch, and
    /// execute the action queue.
    pub(super) fn control(&mut self, perception: &mut dyn Perception) {
        let t = self.t();
        if self.queue.mode == Mode::Idle {
            self.control_idle(perception, t);
            return;
        }
        // On the way back from a release, with a cube waiting: take the picture as soon
        // as the arm has left the camera's view.
        if self.cycle.is_none()
            && self.camera.early.is_none()
            && t >= self.camera.backoff_until_s
            && self.cube_ready()
            && self.arm_in_view().is_none()
        {
            let cubes = self.cube_states();
            let q = self.world.joint_positions();
            if let Some(target) = perception.perceive_with_arm(self.cell, &cubes, &q) {
                self.camera.early = Some((target, t));
            }
        }
        // The vacuum's pressure switch drops while carrying: the part is gone.
        if self.grasp.holding
            && self.opts.gripper == GripperKind::Vacuum
            && !self.world.vacuum_sealed()
        {
            self.grasp.holding = false;
            self.abort_cycle(Some(CycleStepKind::GripLost));
            self.fail(FailureKind::Grasp);
        }
        self.execute(perception, t);
    }

    /// At the wait pose: a cube ready at the stop point starts a cycle, once the arm
    /// is out of the camera's view (it moves out of view first when it can).
    fn control_idle(&mut self, perception: &mut dyn Perception, t: f64) {
        if t < self.camera.backoff_until_s || !self.cube_ready() {
            return;
        }
        if self.camera.early.is_none()
            && let Some(link) = self.arm_in_view()
        {
            // The arm hides the pick point: no picture. Move out of view first.
            self.ensure_cycle(t);
            self.books.failures.occluded_views += 1;
            if let Some(c) = self.cycle.as_mut() {
                c.step(CycleStepKind::Occluded, t);
            }
            match self.camera.q_clear {
                Some(q) if q != self.servo.q_ref => {
                    let from = self.servo.q_ref;
                    let m = self.cycle_plan.timing.straight(&from, &q);
                    self.queue.actions.push_back(Action::Move(Arc::new(m)));
                    self.queue.actions.push_back(Action::Finish);
                    self.queue.mode = Mode::Busy;
                    return;
                }
                _ => {
                    // Nowhere out of view: take it anyway, and say so.
                    self.books.failures.occluded_pictures.push(OccludedPicture {
                        time_s: t,
                        link: link.to_string(),
                    });
                }
            }
        }
        self.start_cycle(perception);
    }

    /// Runs the queue at time `t`: the current action, and every following one that
    /// completes at once, until one is still running or the queue is empty (idle).
    fn execute(&mut self, perception: &mut dyn Perception, t: f64) {
        loop {
            if self.queue.current.is_none() {
                match self.queue.actions.pop_front() {
                    Some(a) => {
                        self.queue.current = Some((a, t));
                    }
                    None => {
                        self.queue.mode = Mode::Idle;
                        return;
                    }
                }
            }
            let Some((action, t0)) = self.queue.current.clone() else {
                return;
            };
            match self.advance(perception, &action, t0, t) {
                Progress::Running => return,
                Progress::Replaced => continue,
                Progress::Done => {
                    self.servo.qd_ref = [0.0; 6];
                    self.queue.current = None;
                }
            }
        }
    }

    /// One step of `action`, started at `t0`, at time `t`.
    fn advance(
        &mut self,
        perception: &mut dyn Perception,
        action: &Action,
        t0: f64,
        t: f64,
    ) -> Progress {
        let done = match action {
            Action::Move(m) => {
                let s = m.sample(t - t0);
                self.servo.q_ref = s.q;
                self.servo.qd_ref = s.qd;
                t - t0 >= m.duration_s()
            }
            Action::Blend(m, check_at_s) => {
                let s = m.sample(t - t0);
                self.servo.q_ref = s.q;
                self.servo.qd_ref = s.qd;
                if let Some(at_s) = *check_at_s
                    && t - t0 >= at_s
                {
                    // The grasp check as the arm passes the pick approach (the
                    // vacuum's pressure switch reads at once).
                    self.queue.current = Some((Action::Blend(m.clone(), None), t0));
                    self.verify();
                    if self.queue.current.is_none() {
                        // Nothing held: the recovery queue runs.
                        return Progress::Replaced;
                    }
                }
                t - t0 >= m.duration_s()
            }
            Action::Return(drop_id, q_drop) => {
                if !self.blend_into_next(perception, drop_id, q_drop) {
                    let q_wait = self.targets.pa.q;
                    let back = self.cycle_move(drop_id, &TargetId::PickApproach, q_drop, &q_wait);
                    self.queue.actions.push_front(Action::Finish);
                    self.queue.actions.push_front(back);
                }
                true
            }
            Action::Dwell(d) => t - t0 >= *d,
            Action::Settle(d) => {
                t - t0 >= *d || (t > t0 && self.servo.tcp_speed_m_s < ARM_AT_REST_M_S)
            }
            Action::Grip => {
                self.grip();
                true
            }
            Action::HoldGrip => {
                self.world.hold_fingers();
                true
            }
            Action::Release(into) => {
                if let Some((bin, offset)) = into
                    && self.grasp.holding
                {
                    self.drops.landed(bin, offset, t);
                }
                self.release();
                true
            }
            Action::Verify => {
                // The RG2 reports a grip once its fingers have stopped: wait for
                // that, at most `GRIP_SETTLE_S` (a cube turning into the pads stops
                // within it; fingers closing on nothing do not).
                let closing = self.opts.gripper == GripperKind::Rg2
                    && self
                        .world
                        .finger_closing_speed_m_s()
                        .is_some_and(|v| v.abs() >= FINGERS_STOPPED_M_S);
                if closing && t - t0 < GRIP_SETTLE_S {
                    false
                } else {
                    self.verify();
                    true
                }
            }
            Action::Finish => {
                self.queue.actions.clear();
                self.grasp.handled = None;
                self.grasp.aim = None;
                true
            }
        };
        if done {
            Progress::Done
        } else {
            Progress::Running
        }
    }

    /// A direct move with the cell's profile (recovery moves outside the cycle).
    pub(super) fn move_to(&mut self, from: &Joints, to: &Joints) -> Action {
        Action::Move(Arc::new(self.cycle_plan.timing.ptp(from, to)))
    }

    /// The certified move `from -> to` of the cycle, executed from `start` to `goal`:
    /// the certified trajectory itself for its own endpoints, else the same method with
    /// the corrected ends ([`CyclePlan::retarget`]).
    pub(super) fn cycle_move(
        &mut self,
        from: &TargetId,
        to: &TargetId,
        start: &Joints,
        goal: &Joints,
    ) -> Action {
        let t = match self.cycle_plan.find(from, to) {
            Some(mv) if mv.certified() => {
                let t = self.cycle_plan.retarget(mv, start, goal);
                if t == mv.trajectory {
                    self.trace.certified_moves += 1;
                } else {
                    self.trace.corrected_moves += 1;
                }
                t
            }
            found => {
                // No certificate: the move as planned (blocked), or a direct move where
                // the plan has none (a target without a collision-free configuration).
                let (t, why) = match found {
                    Some(mv) => (
                        self.cycle_plan.retarget(mv, start, goal),
                        format!("not certified ({}); executed as planned", mv.method.kind()),
                    ),
                    None => (
                        self.cycle_plan.timing.ptp(start, goal),
                        "not in the certified cycle; executed as a direct move".to_string(),
                    ),
                };
                let what = format!("{from} -> {to}");
                if !self.trace.uncertified.iter().any(|u| u.what == what) {
                    self.trace.uncertified.push(UncertifiedMotion { what, why });
                }
                t
            }
        };
        Action::Move(Arc::new(t))
    }
}
