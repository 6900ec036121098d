//! `[sim]`: the simulation's time step, servos, friction, retries and timeouts.

use crate::model::*;
use crate::spec::raw::*;

use super::validator::{Bound, R, Validator};

/// The servo torque cap when the arm's rated torques are unknown (N·m).
pub const UNCAPPED_TORQUE_NM: f64 = 1e5;

impl Validator<'_> {
    pub(super) fn sim(&self, s: RawSim, robot: &RobotModel) -> R<SimParams> {
        let d = SimParams::default();
        // The servos' torque caps default to the arm's rated torques: the numbers the
        // torque check holds the certified trajectories to. A URDF without efforts
        // leaves the servos uncapped.
        let rated_nm = robot.rated_torque_nm.unwrap_or([UNCAPPED_TORQUE_NM; 6]);
        // The step count is duration / time_step: 0.1 ms keeps it bounded.
        let dt_s = self.num(
            "sim.time_step",
            s.time_step.unwrap_or(d.dt_s),
            Bound::closed(1e-4, 0.02, "s"),
        )?;
        let iters = s.solver_iterations.unwrap_or(d.solver_iterations as i64);
        if !(1..=64).contains(&iters) {
            return self.err(
                "sim.solver_iterations",
                format!("{iters} is out of range"),
                "1 … 64",
            );
        }
        let retries = s.retries.unwrap_or(i64::from(d.retries));
        if !(0..=20).contains(&retries) {
            return self.err(
                "sim.retries",
                format!("{retries} is out of range"),
                "0 … 20",
            );
        }
        let frac = |key: &str, v: Option<f64>, dflt: f64| -> R<f64> {
            self.num(key, v.unwrap_or(dflt), Bound::closed(0.0, 5.0, ""))
        };
        Ok(SimParams {
            dt_s,
            solver_iterations: iters as usize,
            duration_s: self.num(
                "sim.duration",
                s.duration.unwrap_or(d.duration_s),
                Bound::above(0.0, 86_400.0, "s"),
            )?,
            kp_nm_rad: self.num_n(
                "sim.kp",
                s.kp.unwrap_or(d.kp_nm_rad),
                Bound::above(0.0, 1e7, "N·m/rad"),
            )?,
            kd_nm_s_rad: self.num_n(
                "sim.kd",
                s.kd.unwrap_or(d.kd_nm_s_rad),
                Bound::closed(0.0, 1e6, "N·m·s/rad"),
            )?,
            max_torque_nm: self.num_n(
                "sim.max_torque",
                s.max_torque.unwrap_or(rated_nm),
                Bound::above(0.0, 1e5, "N·m"),
            )?,
            retries: retries as u32,
            settle_time_s: self.num(
                "sim.settle_time",
                s.settle_time.unwrap_or(d.settle_time_s),
                Bound::closed(0.0, 60.0, "s"),
            )?,
            belt_friction: frac("sim.belt_friction", s.belt_friction, d.belt_friction)?,
            finger_friction: frac("sim.finger_friction", s.finger_friction, d.finger_friction)?,
            stall_timeout_s: self.positive(
                "sim.stall_timeout",
                s.stall_timeout.unwrap_or(d.stall_timeout_s),
            )?,
        })
    }
}
