//! Torque feasibility along the certified trajectories: inverse dynamics
//! ([`crate::kinematics::inverse_dynamics`]) with the arm's published parameters, the
//! tool and, on the moves that carry it, the part, sampled along every timed trajectory
//! of the cycle, against the joints' rated torques; and the part's peak acceleration,
//! for the hold check ([`super::grasp`]).
//!
//! Sampling: every [`SAMPLE_DT_S`] and at both ends. The profiles are piecewise
//! polynomial with accelerations bounded by the cell's limits, so the sampled peaks are
//! within one sample's change of the true ones; [`TORQUE_SAMPLE_MARGIN`] says how much
//! the check allows for it.

use crate::kinematics::{ArmDynamics, FlangeLoad, G_M_S2, inverse_dynamics};
use crate::math::{Iso3, Joints, Vector3};
use crate::model::Cell;
use crate::motion::{CyclePlan, Load, Trajectory};

use super::tool_mass_kg;

/// Time between torque samples along a trajectory (s).
pub const SAMPLE_DT_S: f64 = 0.002;

/// Samples find the peaks to within this fraction (a 2 ms sample of a jerk-free profile
/// misses at most the change of one step); reported, not added to the torques.
pub const TORQUE_SAMPLE_MARGIN: f64 = 0.01;

/// The tool on the flange, and the tool with the part (flange frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Loads {
    /// The tool alone.
    pub tool: FlangeLoad,
    /// The tool with the part held at the grasp.
    pub carrying: FlangeLoad,
    /// The part's centre in the flange frame (m).
    pub part_centre_flange_m: Vector3<f64>,
}

impl Loads {
    /// The cell's tool (a solid cylinder of its body) and part (a solid cube under the
    /// cup, or between the RG2's pads).
    pub fn of_cell(cell: &Cell) -> Self {
        let g = &cell.tool.gripper;
        let tool =
            FlangeLoad::cylinder(tool_mass_kg(g.kind), g.body_radius_m, 0.0, g.body_length_m);
        let s = cell.producer.cube_size_m;
        let centre_tcp = Vector3::new(0.0, 0.0, 0.5 * s - g.kind.tcp_below_top_m(s));
        let part_centre_flange_m =
            cell.tool.flange_from_tcp * crate::math::Point3::from(centre_tcp);
        let part = FlangeLoad::cube(cell.producer.cube_mass_kg, s, part_centre_flange_m.coords);
        Self {
            tool,
            carrying: tool.with(&part),
            part_centre_flange_m: part_centre_flange_m.coords,
        }
    }
}

/// One leg's dynamics.
#[derive(Clone, Debug, PartialEq)]
pub struct LegTorque {
    /// The leg (`pick -> bin:red/drop (through pick/approach)`).
    pub id: String,
    /// It carries the part.
    pub carrying: bool,
    /// Peak |torque| per joint (N·m).
    pub peak_nm: Joints,
    /// When each peak occurs (s from the leg's start).
    pub peak_at_s: Joints,
    /// Peak acceleration of the part's centre, gravity excluded (m/s²); 0 when the leg
    /// does not carry it.
    pub peak_part_accel_m_s2: f64,
}

/// The torque check of a cycle.
#[derive(Clone, Debug, PartialEq)]
pub struct TorqueCheck {
    /// Per leg.
    pub legs: Vec<LegTorque>,
    /// Rated torque per joint (N·m).
    pub rated_nm: Joints,
    /// Rated payload (kg).
    pub rated_payload_kg: f64,
    /// Tool and part (kg).
    pub payload_kg: f64,
    /// Where the arm's inertias come from.
    pub inertia_source: &'static str,
    /// Why the torques are not checked (a URDF without inertials or efforts); the
    /// part's accelerations are still measured.
    pub skipped: Option<&'static str>,
}

impl TorqueCheck {
    /// Peak over every leg per joint: `(N·m, leg index)`.
    pub fn peaks(&self) -> [(f64, usize); 6] {
        std::array::from_fn(|j| {
            self.legs
                .iter()
                .enumerate()
                .map(|(k, l)| (l.peak_nm[j], k))
                .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a })
        })
    }

    /// Rated minus peak per joint (N·m): negative over the rating.
    pub fn margins_nm(&self) -> Joints {
        let p = self.peaks();
        std::array::from_fn(|j| self.rated_nm[j] - p[j].0)
    }

    /// The joints over their rating: `(joint 0-based, peak N·m, leg index)`, worst
    /// fraction first.
    pub fn over(&self) -> Vec<(usize, f64, usize)> {
        let mut v: Vec<(usize, f64, usize)> = self
            .peaks()
            .iter()
            .enumerate()
            .filter(|(j, p)| p.0 > self.rated_nm[*j])
            .map(|(j, p)| (j, p.0, p.1))
            .collect();
        v.sort_by(|a, b| (b.1 / self.rated_nm[b.0]).total_cmp(&(a.1 / self.rated_nm[a.0])));
        v
    }

    /// The payload is within the arm's rating.
    pub fn payload_ok(&self) -> bool {
        self.payload_kg <= self.rated_payload_kg
    }

    /// Peak part acceleration over the carrying legs (m/s²).
    pub fn peak_part_accel_m_s2(&self) -> f64 {
        self.legs
            .iter()
            .map(|l| l.peak_part_accel_m_s2)
            .fold(0.0, f64::max)
    }
}

/// Gravity in the robot's base frame (m/s²).
pub fn gravity_base(world_from_base: &Iso3) -> Vector3<f64> {
    world_from_base.rotation.inverse() * Vector3::new(0.0, 0.0, -G_M_S2)
}

/// The dynamics of one timed trajectory with `load` on the flange.
pub fn leg_torque(
    cell: &Cell,
    arm: &ArmDynamics,
    loads: &Loads,
    id: String,
    tr: &Trajectory,
    carrying: bool,
) -> LegTorque {
    let g = gravity_base(&cell.robot.world_from_base);
    let load = if carrying { loads.carrying } else { loads.tool };
    let d = tr.duration_s();
    let n = ((d / SAMPLE_DT_S).ceil() as usize).max(1);
    let mut out = LegTorque {
        id,
        carrying,
        peak_nm: [0.0; 6],
        peak_at_s: [0.0; 6],
        peak_part_accel_m_s2: 0.0,
    };
    for k in 0..=n {
        let t = d * k as f64 / n as f64;
        let s = tr.sample(t);
        let r = inverse_dynamics(&cell.robot, arm, &load, &s.q, &s.qd, &s.qdd, &g);
        for j in 0..6 {
            let a = r.torque_nm[j].abs();
            if a > out.peak_nm[j] {
                out.peak_nm[j] = a;
                out.peak_at_s[j] = t;
            }
        }
        if carrying {
            let a = r.point_accel(&loads.part_centre_flange_m).norm();
            out.peak_part_accel_m_s2 = out.peak_part_accel_m_s2.max(a);
        }
    }
    out
}

/// The torque check along every timed trajectory of the certified cycle: each move
/// (home → pick approach included) and each blend.
pub fn torque_along_plan(cell: &Cell, plan: &CyclePlan) -> TorqueCheck {
    let (arm, skipped) = match ArmDynamics::of_model(&cell.robot) {
        Ok(a) => (a, None),
        Err(why) => (
            ArmDynamics {
                links: [crate::kinematics::LinkInertia::point(0.0, [0.0; 3]); 6],
                rated_torque_nm: cell.robot.rated_torque_nm.unwrap_or([f64::INFINITY; 6]),
                rated_payload_kg: cell.robot.rated_payload_kg.unwrap_or(f64::INFINITY),
            },
            Some(why),
        ),
    };
    let loads = Loads::of_cell(cell);
    let mut legs = Vec::new();
    for m in &plan.moves {
        let c = Load::of(&m.from, &m.to).carries();
        legs.push(leg_torque(
            cell,
            &arm,
            &loads,
            m.id().to_string(),
            &m.trajectory,
            c,
        ));
    }
    for b in &plan.blends {
        legs.push(leg_torque(
            cell,
            &arm,
            &loads,
            b.id().to_string(),
            &b.trajectory,
            b.carrying,
        ));
    }
    TorqueCheck {
        legs,
        rated_nm: arm.rated_torque_nm,
        rated_payload_kg: arm.rated_payload_kg,
        payload_kg: loads.carrying.mass_kg(),
        inertia_source: ArmDynamics::inertia_source(&cell.robot),
        skipped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::Scratch;
    use crate::motion::CellIk;

    #[test]
    fn the_default_cycle_is_within_the_ur10_ratings_and_carrying_costs_torque() {
        let cell = crate::spec::default_cell();
        let ik = CellIk::new(&cell).unwrap();
        let plan = CyclePlan::for_cell(&ik, &mut Scratch::default());
        let t = torque_along_plan(&cell, &plan);
        assert_eq!(t.legs.len(), plan.moves.len() + plan.blends.len());
        assert!(t.over().is_empty(), "{:?}", t.peaks());
        let m = t.margins_nm();
        // The shoulder holds most of the arm: well loaded, within 330 N·m.
        assert!(t.peaks()[1].0 > 50.0 && m[1] > 0.0, "{:?}", t.peaks());
        assert!(
            t.peak_part_accel_m_s2() > 0.5,
            "{}",
            t.peak_part_accel_m_s2()
        );
        assert!((t.payload_kg - 0.4).abs() < 1e-12);
        // A 9.8 kg part on the same cycle: more shoulder torque on the carrying legs.
        let mut heavy = cell.clone();
        heavy.producer.cube_mass_kg = 9.8;
        let h = torque_along_plan(&heavy, &plan);
        assert!(h.peaks()[1].0 > t.peaks()[1].0 + 40.0);
        // 9.8 kg + the 0.3 kg cup is beyond the UR10's 10 kg.
        assert!(!h.payload_ok(), "{}", h.payload_kg);
    }
}
