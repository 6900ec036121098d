//! Motion in the scene: the robot's joints and the cubes over time, turned into glTF
//! animation tracks on a [`CellScene`].
//!
//! - Robot: one rotation track per joint node, `Rz(q_i + θ_offset_i)` at every sample
//!   (LINEAR). A rotation about one fixed axis interpolated by slerp is the rotation by
//!   the linearly interpolated angle, so between keys the viewer shows FK of the
//!   linearly interpolated joints.
//! - Cubes: one node per cube; a STEP scale track 0 → 1 at the time it was produced,
//!   LINEAR translation and rotation tracks from its sampled poses. Keys that repeat
//!   both neighbours (a cube at rest) are dropped: LINEAR between equal keys holds.

use super::Scene3dError;
use super::cell::CellScene;
use super::glb::{Animation, Channel, Track, quat_xyzw};
use crate::math::{Iso3, Joints};
use crate::model::PartColor;

/// The robot's joints sampled over time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointSamples {
    /// Sample times (s), strictly increasing, ≥ 0.
    pub times_s: Vec<f64>,
    /// Joint values (rad) at each time.
    pub q: Vec<Joints>,
}

impl JointSamples {
    /// Appends a sample; a time not after the last one (in f32) is ignored.
    pub fn push(&mut self, time_s: f64, q: Joints) {
        // Keys are stored as f32: a time that rounds to the last one is no new key.
        if self
            .times_s
            .last()
            .is_none_or(|&t| time_s as f32 > t as f32)
        {
            self.times_s.push(time_s);
            self.q.push(q);
        }
    }
}

/// One cube's poses over time.
#[derive(Clone, Debug, PartialEq)]
pub struct CubeSamples {
    /// Its name in the scene (`cube 3 red`).
    pub name: String,
    /// Its colour.
    pub color: PartColor,
    /// When it appeared (s).
    pub produced_s: f64,
    /// Sample times (s), strictly increasing.
    pub times_s: Vec<f64>,
    /// `world_from_cube` at each time.
    pub world_from_cube: Vec<Iso3>,
}

impl CubeSamples {
    /// A cube produced at `produced_s`, with no samples yet.
    pub fn new(id: usize, color: PartColor, produced_s: f64) -> Self {
        Self {
            name: format!("cube {id} {}", color.name()),
            color,
            produced_s,
            times_s: Vec::new(),
            world_from_cube: Vec::new(),
        }
    }

    /// Appends a sample; a time not after the last one (in f32) is ignored.
    pub fn push(&mut self, time_s: f64, world_from_cube: Iso3) {
        // Keys are stored as f32: a time that rounds to the last one is no new key.
        if self
            .times_s
            .last()
            .is_none_or(|&t| time_s as f32 > t as f32)
        {
            self.times_s.push(time_s);
            self.world_from_cube.push(world_from_cube);
        }
    }
}

/// A whole motion: the robot and the cubes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SceneMotion {
    /// The animation's name (`simulation`, `certified cycle`, …).
    pub name: String,
    /// The robot's joints.
    pub robot: JointSamples,
    /// The cubes.
    pub cubes: Vec<CubeSamples>,
}

/// Drops the keys of a flattened track (`n` values per key) equal to both neighbours.
fn compact(times: &[f32], values: &[f32], n: usize) -> (Vec<f32>, Vec<f32>) {
    let k = times.len();
    let (mut t_out, mut v_out) = (Vec::new(), Vec::new());
    for i in 0..k {
        let v = &values[n * i..n * (i + 1)];
        let same = |j: usize| values[n * j..n * (j + 1)] == *v;
        if i > 0 && i + 1 < k && same(i - 1) && same(i + 1) {
            continue;
        }
        t_out.push(times[i]);
        v_out.extend_from_slice(v);
    }
    (t_out, v_out)
}

impl CellScene {
    /// Adds `motion` as one animation. Fails when the samples are not usable: times not
    /// finite, negative or not increasing, or a count mismatch.
    pub fn add_motion(&mut self, motion: &SceneMotion) -> Result<(), Scene3dError> {
        let bad = |what: String| Err(Scene3dError::BadMotion { what });
        let r = &motion.robot;
        if r.times_s.len() != r.q.len() {
            return bad(format!(
                "{} joint samples for {} times",
                r.q.len(),
                r.times_s.len()
            ));
        }
        check_times("robot", &r.times_s)?;
        let mut anim = Animation {
            name: motion.name.clone(),
            ..Default::default()
        };
        if !r.times_s.is_empty() {
            anim.times_s
                .push(r.times_s.iter().map(|&t| t as f32).collect());
            for j in 0..6 {
                let values: Vec<f32> =
                    r.q.iter()
                        .flat_map(|q| quat_xyzw(&self.robot.joint_rotation(j, q[j])))
                        .collect();
                anim.tracks.push(Track {
                    node: self.robot.joints[j],
                    channel: Channel::Rotation,
                    times: 0,
                    step: false,
                    values,
                });
            }
        }
        for cube in &motion.cubes {
            if cube.times_s.len() != cube.world_from_cube.len() {
                return bad(format!(
                    "{}: {} poses for {} times",
                    cube.name,
                    cube.world_from_cube.len(),
                    cube.times_s.len()
                ));
            }
            check_times(&cube.name, &cube.times_s)?;
            if !(cube.produced_s.is_finite() && cube.produced_s >= 0.0) {
                return bad(format!("{}: produced at {} s", cube.name, cube.produced_s));
            }
            let first = cube
                .world_from_cube
                .first()
                .copied()
                .unwrap_or_else(Iso3::identity);
            let node = self.add_cube(&cube.name, cube.color, &first);
            // Scale: 0 until produced, then 1 (STEP). A cube produced after the start
            // is hidden when no animation plays.
            if cube.produced_s > 0.0 {
                self.glb.set_scale(node, [0.0; 3]);
            }
            let (t_scale, v_scale) = if cube.produced_s > 0.0 {
                (
                    vec![0.0, cube.produced_s as f32],
                    vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
                )
            } else {
                (vec![0.0], vec![1.0, 1.0, 1.0])
            };
            anim.times_s.push(t_scale);
            anim.tracks.push(Track {
                node,
                channel: Channel::Scale,
                times: anim.times_s.len() - 1,
                step: true,
                values: v_scale,
            });
            if cube.times_s.is_empty() {
                continue;
            }
            let times: Vec<f32> = cube.times_s.iter().map(|&t| t as f32).collect();
            let pos: Vec<f32> = cube
                .world_from_cube
                .iter()
                .flat_map(|p| {
                    p.translation
                        .vector
                        .iter()
                        .map(|&v| v as f32)
                        .collect::<Vec<_>>()
                })
                .collect();
            // Quaternion signs kept continuous, so LINEAR (slerp) takes the short way.
            let mut rot: Vec<f32> = Vec::with_capacity(4 * times.len());
            let mut prev: Option<[f32; 4]> = None;
            for p in &cube.world_from_cube {
                let mut q = quat_xyzw(&p.rotation);
                if let Some(pq) = prev
                    && pq.iter().zip(&q).map(|(a, b)| a * b).sum::<f32>() < 0.0
                {
                    q = q.map(|c| -c);
                }
                rot.extend_from_slice(&q);
                prev = Some(q);
            }
            for (channel, values, n) in
                [(Channel::Translation, pos, 3), (Channel::Rotation, rot, 4)]
            {
                let (t, v) = compact(&times, &values, n);
                anim.times_s.push(t);
                anim.tracks.push(Track {
                    node,
                    channel,
                    times: anim.times_s.len() - 1,
                    step: false,
                    values: v,
                });
            }
        }
        self.glb.animation(&anim);
        Ok(())
    }
}

/// Times must be finite, ≥ 0, strictly increasing, and distinct in `f32` (the file's
/// precision).
fn check_times(what: &str, times_s: &[f64]) -> Result<(), Scene3dError> {
    let mut prev: Option<f32> = None;
    for &t in times_s {
        let tf = t as f32;
        if !(t.is_finite() && t >= 0.0) || prev.is_some_and(|p| tf <= p) {
            return Err(Scene3dError::BadMotion {
                what: format!(
                    "{what}: key time {t} s is negative, not finite or not after the previous one"
                ),
            });
        }
        prev = Some(tf);
    }
    Ok(())
}
