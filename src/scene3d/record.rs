//! Motion sources for the scene: a simulated run (the frames a [`crate::sim::Watch`]
//! saw) and the certified cycle of a verify report (each colour's moves, sampled with
//! the profile verify timed them with).

use super::Scene3dError;
use super::motion::{CubeSamples, JointSamples, SceneMotion};
use crate::kinematics::world_from_tcp;
use crate::math::{Iso3, Joints, Translation3, UnitQuaternion};
use crate::model::{Cell, PartColor};
use crate::motion::{Timing, Trajectory};
use crate::sim::SimFrame;
use crate::verify::{CycleTime, MoveCheck, TargetRow};

/// Key rate of sampled moves (Hz): above the 30 Hz a viewer needs, and fine enough that
/// linear interpolation between keys stays within a millimetre of the quintic.
pub const KEY_RATE_HZ: f64 = 60.0;

/// Gravity for a released cube's fall into the bin (m/s²).
const G_M_S2: f64 = 9.81;

impl SceneMotion {
    /// The motion of a simulated run from the frames a watcher recorded: the simulated
    /// joints, and every cube from the first frame it exists in (it appears then).
    pub fn from_sim_frames(name: &str, frames: &[SimFrame]) -> Self {
        let mut robot = JointSamples::default();
        let mut cubes: Vec<CubeSamples> = Vec::new();
        for f in frames {
            robot.push(f.time_s, f.q);
            for c in &f.cubes {
                if c.id >= cubes.len() {
                    // Cubes are numbered in production order; fill any gap in order.
                    for id in cubes.len()..=c.id {
                        cubes.push(CubeSamples::new(id, c.color, f.time_s));
                    }
                }
                cubes[c.id].push(f.time_s, c.world_from_cube);
            }
        }
        Self {
            name: name.into(),
            robot,
            cubes,
        }
    }

    /// The certified cycle of a verify report, one colour after the other in the order
    /// of `cycles`: for each, the moves `pick/approach → pick`, a gripper actuation
    /// dwell, `pick → pick/approach → bin drop`, a dwell, `drop → pick/approach`, each
    /// sampled at [`KEY_RATE_HZ`] from the trajectory verify timed (the cell's
    /// profile, [`Timing`], through the move's planned path or between the
    /// configurations the report gives its targets). A cube of the colour waits at the pick, rides with
    /// the tool from the grasp and falls into the bin at the release.
    ///
    /// Fails when a move the cycle names is missing, a target has no configuration,
    /// or the move's duration differs from the report's (verify would then have timed
    /// the move with another profile than the one sampled here).
    pub fn from_certified_cycles(
        cell: &Cell,
        targets: &[TargetRow],
        moves: &[MoveCheck],
        cycles: &[CycleTime],
    ) -> Result<Self, Scene3dError> {
        let bad = |what: String| Scene3dError::BadMotion { what };
        let q_of = |id: &str| -> Result<Joints, Scene3dError> {
            targets
                .iter()
                .find(|t| t.id == id)
                .and_then(|t| t.q_rad)
                .ok_or_else(|| bad(format!("target `{id}` has no configuration in the report")))
        };
        let timing = Timing::of_cell(cell);
        let act_s = cell.tool.gripper.actuation_time_s.max(0.0);
        let mut out = Self {
            name: "certified cycle".into(),
            ..Default::default()
        };
        let mut t0 = 0.0;
        for cycle in cycles {
            let color = PartColor::from_name(&cycle.color)
                .ok_or_else(|| bad(format!("cycle colour `{}`", cycle.color)))?;
            let bin = cell
                .bins
                .iter()
                .find(|b| b.id == cycle.bin)
                .ok_or_else(|| bad(format!("cycle bin `{}`", cycle.bin)))?;
            let stop = cell.conveyor.stop_point_world();
            let half_m = 0.5 * cell.producer.cube_size_m;
            let on_belt = Iso3::translation(stop.x, stop.y, stop.z + half_m);
            let mut cube = CubeSamples::new(out.cubes.len(), color, t0);
            cube.push(t0, on_belt);
            let mut tcp_from_cube: Option<Iso3> = None;
            // A blended cycle is animated stopping at the pick approach: the report
            // keeps the blends' certificates, not their waypoints' timing (not
            // animated yet).
            let drop = format!("bin:{}/drop", bin.id);
            let ids: Vec<String> = if cycle.blended {
                [
                    ("pick/approach", "pick"),
                    ("pick", "pick/approach"),
                    ("pick/approach", drop.as_str()),
                    (drop.as_str(), "pick/approach"),
                ]
                .iter()
                .map(|(a, b)| format!("{a} -> {b}"))
                .collect()
            } else {
                cycle.moves.clone()
            };
            for id in &ids {
                let m = moves
                    .iter()
                    .find(|m| &m.id() == id)
                    .ok_or_else(|| bad(format!("move `{id}` is not in the report")))?;
                let (a, b) = (q_of(&m.from)?, q_of(&m.to)?);
                // The trajectory verify timed: its planned path (blended or with
                // stops), else the point-to-point move, or its straight-line variant
                // when the certification needed it.
                let candidates = if m.path_rad.len() >= 2 {
                    vec![timing.path(&m.path_rad, m.blended)]
                } else {
                    vec![timing.ptp(&a, &b), timing.straight(&a, &b)]
                };
                let close = |t: &Trajectory| {
                    (t.duration_s() - m.duration_s).abs() <= 1e-9 * (1.0 + m.duration_s)
                };
                let Some(mv) = candidates.into_iter().find(close) else {
                    return Err(bad(format!(
                        "move `{id}`: the report says {} s, and no trajectory of the cell's profile between its targets takes that long",
                        m.duration_s
                    )));
                };
                let n = ((mv.duration_s() * KEY_RATE_HZ).ceil() as usize).max(1);
                for k in 0..=n {
                    let t = mv.duration_s() * k as f64 / n as f64;
                    let q = mv.sample(t).q;
                    out.robot.push(t0 + t, q);
                    if let Some(tc) = tcp_from_cube {
                        let w = world_from_tcp(&cell.robot, &q, &cell.tool.flange_from_tcp);
                        cube.push(t0 + t, w * tc);
                    }
                }
                t0 += mv.duration_s();
                let is_drop = m.to.starts_with("bin:");
                if m.to == "pick" || is_drop {
                    // The gripper acts at rest: hold the pose for the actuation time.
                    out.robot.push(t0 + act_s, b);
                    let w = world_from_tcp(&cell.robot, &b, &cell.tool.flange_from_tcp);
                    if m.to == "pick" {
                        cube.push(t0 + act_s, on_belt);
                        tcp_from_cube = Some(w.inverse() * on_belt);
                    } else if let Some(tc) = tcp_from_cube.take() {
                        let released = w * tc;
                        cube.push(t0 + act_s, released);
                        // Falls straight down onto the bin's inner floor, upright.
                        let floor = bin.world_from_bin.translation.vector.z + half_m;
                        let p = released.translation.vector;
                        let h_m = (p.z - floor).max(0.0);
                        let fall_s = (2.0 * h_m / G_M_S2).sqrt().max(1e-3);
                        let yaw = released.rotation.euler_angles().2;
                        cube.push(
                            t0 + act_s + fall_s,
                            Iso3::from_parts(
                                Translation3::new(p.x, p.y, floor),
                                UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
                            ),
                        );
                    }
                    t0 += act_s;
                }
            }
            out.cubes.push(cube);
        }
        Ok(out)
    }
}
