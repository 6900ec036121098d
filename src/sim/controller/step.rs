//! The step loop: per physics step the producer, the sensors, the controller, the
//! servo command, the physics, the servo tracking and the observer, then the watcher
//! and the watchdog.

use std::collections::VecDeque;
use std::time::Instant;

use crate::kinematics::world_from_tcp;
use crate::math::{Iso3, Joints, Point3, Translation3, UnitQuaternion, Vector3};
use crate::model::Cell;

use super::Simulation;
use crate::sim::accounting::Observation;
use crate::sim::options::{SimError, SimRun};
use crate::sim::perception::{CubeState, Perception};

/// Sensors: boxes in the conveyor frame that see cube centres.
pub(super) struct Sensors {
    pub(super) conveyor_from_world: Iso3,
    pub(super) stop_x_m: (f64, f64),
    pub(super) producer_x_m: (f64, f64),
    pub(super) half_width_m: f64,
    pub(super) cube_size_m: f64,
}

impl Sensors {
    pub(super) fn new(cell: &Cell) -> Self {
        let s = cell.producer.cube_size_m;
        let c = &cell.conveyor;
        Self {
            conveyor_from_world: c.world_from_conveyor.inverse(),
            // The belt stops when a cube centre is one braking distance before the stop
            // point (friction μ·g decelerates it), so it comes to rest there.
            stop_x_m: (
                c.stop_x_m - c.speed_m_s.powi(2) / (2.0 * cell.sim.belt_friction.max(0.05) * 9.81),
                c.stop_x_m + s,
            ),
            // The producer's sensor looks three cube lengths down the belt, so cubes
            // never land touching each other (the detector would merge their blobs).
            producer_x_m: (cell.producer.drop_x_m - s, cell.producer.drop_x_m + 3.0 * s),
            half_width_m: 0.5 * c.width_m,
            cube_size_m: s,
        }
    }

    pub(super) fn on_belt_at(&self, p_world: &Point3<f64>, range: (f64, f64)) -> bool {
        let p = self.conveyor_from_world * p_world;
        p.x >= range.0
            && p.x <= range.1
            && p.y.abs() <= self.half_width_m
            && p.z > 0.0
            && p.z < 1.5 * self.cube_size_m
    }

    pub(super) fn on_belt(&self, p_world: &Point3<f64>, length_m: f64) -> bool {
        self.on_belt_at(p_world, (-0.01, length_m + 0.01))
    }
}

#[derive(Default)]
pub(super) struct TrackingAcc {
    pub(super) n: u64,
    pub(super) joint_sq: f64,
    pub(super) joint_max: f64,
    pub(super) tcp_sq: f64,
    pub(super) tcp_max: f64,
    pub(super) tcp_max_carrying: f64,
    pub(super) tcp_max_at_grasp: f64,
}

/// The reference the joint servos follow, how it reaches them, and how well they
/// follow it.
pub(super) struct Servo {
    pub(super) q_ref: Joints,
    pub(super) qd_ref: Joints,
    /// Commands on their way to the servos (`[faults] controller_latency`).
    pub(super) command_delay: VecDeque<(Joints, Joints)>,
    pub(super) delay_steps: usize,
    /// The simulated TCP position after the previous step (world, m).
    pub(super) tcp_before_m: Option<Vector3<f64>>,
    /// The simulated TCP speed over the last step (m/s).
    pub(super) tcp_speed_m_s: f64,
    pub(super) tracking: TrackingAcc,
}

impl Servo {
    /// At rest at `q_wait`, with the cell's controller latency.
    pub(super) fn new(cell: &Cell, q_wait: &Joints) -> Self {
        let delay_steps = (cell.faults.controller_latency_s / cell.sim.dt_s).round() as usize;
        Self {
            q_ref: *q_wait,
            qd_ref: [0.0; 6],
            command_delay: VecDeque::from(vec![(*q_wait, [0.0; 6]); delay_steps]),
            delay_steps,
            tcp_before_m: None,
            tcp_speed_m_s: f64::INFINITY,
            tracking: TrackingAcc::default(),
        }
    }
}

impl Simulation<'_> {
    /// Runs the whole simulated duration (or until the watchdog fires), calling
    /// `progress` once per simulated second and `watch` at its interval.
    pub(in crate::sim) fn run(
        mut self,
        perception: &mut dyn Perception,
        progress: &mut dyn FnMut(f64),
        mut watch: Option<&mut crate::sim::Watch<'_>>,
    ) -> Result<SimRun, SimError> {
        let wall = Instant::now();
        let dt = self.cell.sim.dt_s;
        let n_steps = (self.opts.duration_s / dt).round() as u64;
        let report_every = ((1.0 / dt).round() as u64).max(1);
        let watch_every = watch
            .as_ref()
            .map_or(1, |w| ((w.every_s / dt).round() as u64).max(1));
        let mut steps = 0;
        for step in 0..n_steps {
            self.produce();
            self.sense();
            self.control(perception);
            self.command();
            self.world.step();
            steps += 1;
            self.track();
            self.observe();
            if let Some(w) = watch.as_deref_mut()
                && (step + 1) % watch_every == 0
            {
                (w.on_frame)(&self.frame());
            }
            if self.stalled() {
                break;
            }
            if step % report_every == 0 {
                progress(step as f64 / n_steps as f64);
            }
        }
        progress(1.0);
        let wall_s = wall.elapsed().as_secs_f64();
        Ok(self.finish(steps, wall_s))
    }

    pub(super) fn produce(&mut self) {
        let t = self.t();
        if t < self.producer.next_drop_t_s {
            return;
        }
        let blocked = (0..self.world.cubes().len()).any(|i| {
            self.sensors
                .on_belt_at(&self.world.cube_center_world(i), self.sensors.producer_x_m)
        });
        if blocked {
            return;
        }
        let d = self.producer.seq.next_drop();
        let p = &self.cell.producer;
        let conveyor_from_cube = Iso3::from_parts(
            Translation3::new(
                p.drop_x_m,
                d.lateral_m,
                0.5 * p.cube_size_m + p.drop_height_m,
            ),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), d.yaw_rad),
        );
        let world_from_cube = self.cell.conveyor.world_from_conveyor * conveyor_from_cube;
        self.world.spawn_cube(d.color, &world_from_cube);
        self.books
            .ledger
            .produced(t, &Point3::from(world_from_cube.translation.vector));
        self.books.bin_of.push(None);
        self.books.rejected.push(false);
        self.producer.next_drop_t_s = t + p.interval_s;
    }

    /// The stop sensor stops the belt; bin sensors register arrivals.
    pub(super) fn sense(&mut self) {
        let mut stop = false;
        let held = self.carried();
        for i in 0..self.world.cubes().len() {
            if self.books.bin_of[i].is_some() || self.books.rejected[i] {
                continue;
            }
            // The stop sensor sees a cube in the gripper too: the belt restarts only
            // once the lifted cube has left the sensor's box. Restarting it at the grasp
            // drove the next cube into the one being lifted, and tipped it onto an edge
            // at the stop point (measured: 30–45° leaning cubes the cup cannot seal on).
            let p = self.world.cube_center_world(i);
            if self.sensors.on_belt_at(&p, self.sensors.stop_x_m) {
                stop = true;
                continue;
            }
            if held == Some(i) {
                continue;
            }
            for (b, bin) in self.cell.bins.iter().enumerate() {
                let q = bin.world_from_bin.inverse() * p;
                if q.x.abs() <= 0.5 * bin.inner_size_m[0]
                    && q.y.abs() <= 0.5 * bin.inner_size_m[1]
                    && q.z >= 0.0
                    && q.z <= bin.wall_height_m + self.sensors.cube_size_m
                {
                    self.books.bin_of[i] = Some(b);
                    self.books.bin_sensor[b] += 1;
                    break;
                }
            }
        }
        self.world.set_belt_running(!stop);
    }

    /// The cube at the stop point, at rest.
    pub(super) fn cube_ready(&self) -> bool {
        (0..self.world.cubes().len()).any(|i| {
            self.books.bin_of[i].is_none()
                && !self.books.rejected[i]
                && self
                    .sensors
                    .on_belt_at(&self.world.cube_center_world(i), self.sensors.stop_x_m)
                && self.world.cube_speed_m_s(i) < 0.01
        })
    }

    pub(super) fn cube_states(&self) -> Vec<CubeState> {
        self.world
            .cubes()
            .iter()
            .filter(|c| !self.books.rejected[c.id])
            .map(|c| CubeState {
                id: c.id,
                color: c.color,
                world_from_cube: self.world.world_from_cube(c.id),
            })
            .collect()
    }

    /// Sends the reference to the servos, `[faults] controller_latency` late.
    pub(super) fn command(&mut self) {
        if self.servo.delay_steps == 0 {
            self.world
                .command_joints(&self.servo.q_ref, &self.servo.qd_ref);
            return;
        }
        self.servo
            .command_delay
            .push_back((self.servo.q_ref, self.servo.qd_ref));
        if let Some((q, qd)) = self.servo.command_delay.pop_front() {
            self.world.command_joints(&q, &qd);
        }
    }

    pub(super) fn track(&mut self) {
        let q = self.world.joint_positions();
        let e = (0..6)
            .map(|i| (q[i] - self.servo.q_ref[i]).abs())
            .fold(0.0, f64::max);
        let want = world_from_tcp(
            &self.cell.robot,
            &self.servo.q_ref,
            &self.cell.tool.flange_from_tcp,
        );
        let got = self.world.world_from_tcp();
        let et = (want.translation.vector - got.translation.vector).norm();
        let p = got.translation.vector;
        self.servo.tcp_speed_m_s = self
            .servo
            .tcp_before_m
            .map_or(f64::INFINITY, |b| (p - b).norm() / self.cell.sim.dt_s);
        self.servo.tcp_before_m = Some(p);
        let a = &mut self.servo.tracking;
        a.n += 1;
        a.joint_sq += e * e;
        a.joint_max = a.joint_max.max(e);
        a.tcp_sq += et * et;
        a.tcp_max = a.tcp_max.max(et);
        if self.carrying() {
            self.servo.tracking.tcp_max_carrying = self.servo.tracking.tcp_max_carrying.max(et);
        }
    }

    /// The observer's step: every cube's place into the books, the seal's breaks, and
    /// the arm's contacts.
    pub(super) fn observe(&mut self) {
        let t = self.t();
        if let Some(b) = self.world.seal_broke()
            && self.books.seal_broke_seen != Some(b)
        {
            self.books.seal_broke_seen = Some(b);
            if let Some(i) = self.grasp.handled {
                let at = self.world.cube_center_world(i);
                self.books.ledger.released(t, i, &at, true);
            }
        }
        let carried = self.carried();
        let len = self.cell.conveyor.length_m;
        let s = self.cell.producer.cube_size_m;
        for i in 0..self.world.cubes().len() {
            if self.books.rejected[i] {
                continue;
            }
            let at = self.world.cube_center_world(i);
            let on_belt = self.sensors.on_belt(&at, len);
            let mut in_bin = None;
            let mut in_two_bins = false;
            // A held cube is in the gripper, also where a deep bin's volume reaches up
            // around the drop pose; it is in the bin once let go.
            let held = carried == Some(i);
            for (b, bin) in self.cell.bins.iter().enumerate().filter(|_| !held) {
                let q = bin.world_from_bin.inverse() * at;
                if q.x.abs() <= 0.5 * bin.inner_size_m[0]
                    && q.y.abs() <= 0.5 * bin.inner_size_m[1]
                    && q.z >= 0.0
                    && q.z <= bin.wall_height_m + s
                {
                    in_two_bins |= in_bin.is_some();
                    in_bin = Some(b);
                }
            }
            let o = Observation {
                at,
                on_belt,
                in_bin,
                carried: carried == Some(i) && !on_belt,
                at_rest: self.world.cube_speed_m_s(i) < 0.02,
                in_two_bins,
            };
            self.books.ledger.observe(t, i, &o);
        }
        self.world.arm_cube_contacts(&mut self.books.touches);
        match carried {
            Some(i) => self
                .world
                .cube_cell_contacts(i, &mut self.books.held_touches),
            None => self.books.held_touches.clear(),
        }
        let q = self.world.joint_positions();
        self.observer.observe(
            t,
            &q,
            &self.books.touches,
            self.grasp.handled,
            (carried, &self.books.held_touches),
        );
    }
}
