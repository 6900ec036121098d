//! Grasp and release: the gripper acts, the gripper's own sensing judges the grasp
//! after the lift (the vacuum's pressure switch, the RG2's finger width and force),
//! and a failed or lost grasp returns the arm over the pick point.

use crate::math::{Iso3, Point3};
use crate::model::GripperKind;

use super::Simulation;
use super::queue::{Action, FINGERS_STOPPED_M_S};
use crate::sim::accounting;
use crate::sim::perception::{fold_quarter_turn, top_face_axes};
use crate::sim::report::{CycleOutcome, CycleStepKind, FailureKind, GraspRecord};

/// What the controller knows of the current grasp.
#[derive(Default)]
pub(super) struct GraspState {
    /// What the gripper's sensing says: a seal (vacuum) or a finger width that fits a
    /// cube (RG2), checked after the lift.
    pub(super) holding: bool,
    /// The grasp pose the current cycle commands (world).
    pub(super) pose: Option<Iso3>,
    /// The cube the current cycle handles (the observer's identification, for the
    /// contact exemption and the grasp record; the controller never reads it).
    pub(super) handled: Option<usize>,
    /// The grasp point the current cycle aims at and the gripper yaw it commands.
    pub(super) aim: Option<(Point3<f64>, f64)>,
}

impl Simulation<'_> {
    /// The observer's cube whose top face is nearest `p` (world), among those on the
    /// belt.
    pub(super) fn cube_nearest(&self, p: &Point3<f64>) -> Option<usize> {
        let half = 0.5 * self.cell.producer.cube_size_m;
        (0..self.world.cubes().len())
            .filter(|i| self.books.ledger.states()[*i] == accounting::CubeStatus::OnBelt)
            .map(|i| {
                let c = self.world.world_from_cube(i);
                let (up, _) = top_face_axes(&c);
                let top = c.translation.vector + up * half;
                (i, (top - p.coords).norm())
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    pub(super) fn grip(&mut self) {
        let t = self.t();
        let tcp = self.world.world_from_tcp();
        if let Some(grasp) = self.grasp.pose {
            let e = (tcp.translation.vector - grasp.translation.vector).norm();
            self.servo.tracking.tcp_max_at_grasp = self.servo.tracking.tcp_max_at_grasp.max(e);
        }
        if let Some(c) = self.cycle.as_mut() {
            c.step(CycleStepKind::Grasp, t);
        }
        // The grasp record: aimed point vs the handled cube's true top face now.
        if let (Some(i), Some((aim, yaw))) = (self.grasp.handled, self.grasp.aim) {
            let cube = self.world.world_from_cube(i);
            let (up, x_world) = top_face_axes(&cube);
            let top = cube.translation.vector + up * 0.5 * self.cell.producer.cube_size_m;
            let true_yaw = x_world.y.atan2(x_world.x);
            self.books.grasps.push(GraspRecord {
                time_s: t,
                cube: i,
                planned_m: [aim.x, aim.y, aim.z],
                actual_m: [top.x, top.y, top.z],
                offset_m: ((aim.x - top.x).powi(2) + (aim.y - top.y).powi(2)).sqrt(),
                yaw_error_rad: fold_quarter_turn(yaw - true_yaw),
            });
        }
        match self.opts.gripper {
            GripperKind::Vacuum => self.world.vacuum_on(),
            // The open fingers pass the part only with the clearance `verify` checks
            // (`crate::payload::rg2_fits`); else they land on it and close on nothing.
            GripperKind::Rg2 => {
                let g = &self.cell.tool.gripper;
                let fit = crate::payload::rg2_fits(
                    self.cell.producer.cube_size_m,
                    g.stroke_m,
                    self.cell.thresholds.clearance_m,
                );
                if fit.fits() {
                    self.world.grip_fingers();
                }
            }
        }
    }

    pub(super) fn release(&mut self) {
        let t = self.t();
        let was_holding = self.grasp.holding;
        let tcp = self.world.world_from_tcp().translation.vector;
        self.world.wake_cubes_near(&tcp.into(), 0.5);
        match self.opts.gripper {
            GripperKind::Vacuum => self.world.vacuum_release(),
            GripperKind::Rg2 => {
                self.world
                    .command_fingers(0.5 * self.cell.tool.gripper.stroke_m);
            }
        }
        self.grasp.holding = false;
        if let Some(i) = self.grasp.handled
            && self.books.ledger.states()[i] == accounting::CubeStatus::Grasped
        {
            let at = self.world.cube_center_world(i);
            self.books.ledger.released(t, i, &at, false);
        }
        if was_holding && let Some(mut c) = self.cycle.take() {
            c.step(CycleStepKind::Release, t);
            let cycle_s = t - c.ready_t_s;
            self.books.cycle_times.push(cycle_s);
            c.log.cycle_s = Some(cycle_s);
            c.log.outcome = CycleOutcome::Delivered;
            c.log.attempts = c.attempts + 1;
            self.books.cycles.push(c.log);
            self.watchdog.last_progress_s = t;
        }
    }

    /// RG2: the cube whose centre lies between the pads, off the belt (the
    /// simulator's truth, for the observer and the sensors; never for the controller).
    pub(super) fn rg2_between_fingers(&self) -> Option<usize> {
        let tcp = self.world.world_from_tcp();
        let s = self.cell.producer.cube_size_m;
        let tcp_world = Point3::from(tcp.translation.vector);
        let i = (0..self.world.cubes().len())
            .filter(|i| !self.books.rejected[*i])
            .map(|i| (i, (self.world.cube_center_world(i) - tcp_world).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))?
            .0;
        let p = tcp.inverse() * self.world.cube_center_world(i);
        let lifted = !self.sensors.on_belt(
            &self.world.cube_center_world(i),
            self.cell.conveyor.length_m,
        );
        (lifted
            && p.x.abs() < 0.5 * s
            && p.y.abs() < 0.5 * s
            && p.z < 0.01
            && p.z > -s
            && self.world.fingers_gripping()
            && self.world.finger_touches(i) == 2)
            .then_some(i)
    }

    /// RG2: what the gripper's sensing says: both fingers still squeeze (servo force
    /// at least half the grip force) and they stopped ([`FINGERS_STOPPED_M_S`]) on
    /// something as wide as a cube (from face to face up to corner to corner, √2·s).
    ///
    /// The stop matters for a weak grip: at 0.3 N per pad the cube slips out during
    /// the lift and the fingers, against their servo damping, close at only 5 mm/s each;
    /// at the end of a 0.5 s time-optimal lift they were still about a cube's width
    /// apart and pressing, and the width alone read "held" (one failed grasp in 60 s
    /// instead of one per attempt).
    pub(super) fn rg2_width_fits_a_cube(&self) -> bool {
        let s = self.cell.producer.cube_size_m;
        let f = self.cell.tool.gripper.force_n;
        self.world
            .finger_positions_m()
            .is_some_and(|x| (0.8 * s..=1.45 * s).contains(&(x[0] + x[1])))
            && self
                .world
                .finger_closing_speed_m_s()
                .is_some_and(|v| v.abs() < FINGERS_STOPPED_M_S)
            && self
                .world
                .finger_forces_n()
                .is_some_and(|n| n.iter().all(|n| *n >= 0.5 * f))
    }

    pub(super) fn verify(&mut self) {
        let t = self.t();
        let held = match self.opts.gripper {
            GripperKind::Vacuum => self.world.vacuum_sealed(),
            GripperKind::Rg2 => self.rg2_width_fits_a_cube(),
        };
        self.grasp.holding = held;
        if held {
            if let Some(c) = self.cycle.as_mut() {
                c.step(CycleStepKind::Lifted, t);
            }
            return;
        }
        // Nothing held: open, go back over the pick point, try again.
        self.abort_cycle(None);
        self.fail(FailureKind::Grasp);
    }

    /// The gripper's sensing says the part is gone: open, return over the pick point.
    /// `log`: the step to log first (a lost grip); a failed grasp is logged by
    /// [`Self::fail`].
    pub(super) fn abort_cycle(&mut self, log: Option<CycleStepKind>) {
        let t = self.t();
        self.books.failures.grasp_attempts += 1;
        if let Some(what) = log
            && let Some(c) = self.cycle.as_mut()
        {
            c.step(what, t);
        }
        self.queue.actions.clear();
        self.queue.current = None;
        let from = self.servo.q_ref;
        let q_wait = self.targets.pa.q;
        let back = self.move_to(&from, &q_wait);
        self.queue.actions.push_back(Action::Release(None));
        self.queue
            .actions
            .push_back(Action::Dwell(self.cell.tool.gripper.actuation_time_s));
        self.queue.actions.push_back(back);
        self.queue.actions.push_back(Action::Finish);
    }
}
