//! The cell-aware IK: the one place that turns a TCP pose in the world into joint
//! configurations of the cell's robot.
//!
//! [`CellIk`] does, once, what `verify`, the simulation's controller and `celldesign ik`
//! all need:
//! - the frame change `base_from_tcp = base_from_world · world_from_tcp`, and the flange
//!   target `base_from_flange = base_from_tcp · tcp_from_flange`;
//! - every solution of the arm's IK ([`ArmIk`]: closed form for UR and OPW arms, up to
//!   eight branches);
//! - every 2π-equivalent of each inside the joint limits ([`limit_equivalents`]): with
//!   the UR10's ±360° joints a solution has up to 2⁶ of them, and they are different
//!   motions (joint 3 at +267° or at −93° reaches the same pose, but the move there from
//!   +90° folds the forearm through the upper arm on the way to +267°);
//! - the collision filter: collision depends only on the geometry, which every
//!   2π-equivalent shares, so each analytic solution is checked once;
//! - the nearest solution on a given branch ([`CellIk::nearest_on_branch`]) for the
//!   simulation's local correction of a certified configuration: the analytic solution
//!   of that branch, mapped joint by joint to the equivalent nearest the certified one.
//!   The analytic solution is exact to rounding (the FK round trip is < 1e-9 m, see
//!   `tests/kinematics.rs`), so no numeric refinement follows it.

use crate::collision::{CollisionModel, Scratch};
use crate::kinematics::{ArmIk, Branch, IkSolutions, limit_equivalents, nearest_equivalent};
use crate::math::{Iso3, Joints};
use crate::model::Cell;

use super::MotionError;
use super::carry::Carry;

/// One configuration of a target: joint values inside the limits and their branch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Joint values (rad), inside the limits (not necessarily principal values).
    pub q: Joints,
    /// The analytic branch (`None` for home, which is given as joints).
    pub branch: Option<Branch>,
}

/// The IK of one cell: the analytic solver, the collision model and the base frame.
#[derive(Clone, Debug)]
pub struct CellIk<'a> {
    cell: &'a Cell,
    col: CollisionModel,
    carry: Carry,
    ik: ArmIk,
    base_from_world: Iso3,
}

/// Largest per-joint difference (rad).
pub fn joint_dist_rad(a: &Joints, b: &Joints) -> f64 {
    (0..6).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

impl<'a> CellIk<'a> {
    /// The IK of `cell`: fails when its robot has no closed-form IK or its items
    /// cannot be turned into collision geometry.
    pub fn new(cell: &'a Cell) -> Result<Self, MotionError> {
        let col = CollisionModel::new(cell)?;
        Ok(Self {
            cell,
            carry: Carry::new(cell, &col)?,
            col,
            ik: ArmIk::new(&cell.robot)?,
            base_from_world: cell.robot.world_from_base.inverse(),
        })
    }

    /// The IK of `cell`, a relocation of this one's cell (the same robot and tool, its
    /// fixtures or base moved: a fix candidate): equal to [`CellIk::new`] of it, with
    /// the robot's and the tool's collision geometry reused.
    pub fn relocated<'b>(&self, cell: &'b Cell) -> Result<CellIk<'b>, MotionError> {
        let col = self.col.relocated(cell)?;
        Ok(CellIk {
            cell,
            carry: self.carry.relocated(&col)?,
            col,
            ik: self.ik.clone(),
            base_from_world: cell.robot.world_from_base.inverse(),
        })
    }

    /// The eight branches in index order, named for the cell's arm.
    pub fn branches(&self) -> [Branch; 8] {
        self.ik.branches()
    }

    /// The arm's IK.
    pub fn arm_ik(&self) -> &ArmIk {
        &self.ik
    }

    /// The cell.
    pub fn cell(&self) -> &'a Cell {
        self.cell
    }

    /// The cell's collision model.
    pub fn col(&self) -> &CollisionModel {
        &self.col
    }

    /// The collision models of the carried part.
    pub fn carry(&self) -> &Carry {
        &self.carry
    }

    /// `base_from_flange` for a `world_from_tcp` target.
    pub fn base_from_flange(&self, world_from_tcp: &Iso3) -> Iso3 {
        self.base_from_world * world_from_tcp * self.cell.tool.flange_from_tcp.inverse()
    }

    /// `base_from_tcp` for a `world_from_tcp` target.
    pub fn base_from_tcp(&self, world_from_tcp: &Iso3) -> Iso3 {
        self.base_from_world * world_from_tcp
    }

    /// Every analytic solution (principal values, limits not applied) for a TCP pose
    /// in the world. `q6_hint_rad` resolves the wrist singularity (θ5 = 0).
    pub fn solve(&self, world_from_tcp: &Iso3, q6_hint_rad: f64) -> IkSolutions {
        self.ik.solve_tcp(
            &self.base_from_tcp(world_from_tcp),
            &self.cell.tool.flange_from_tcp,
            q6_hint_rad,
        )
    }

    /// Every analytic solution for a flange pose in the base frame.
    pub fn solve_base_flange(&self, base_from_flange: &Iso3, q6_hint_rad: f64) -> IkSolutions {
        self.ik.solve(base_from_flange, q6_hint_rad)
    }

    /// `true` when `q` is free of collision (cell and self).
    pub fn free(&self, q: &Joints, scratch: &mut Scratch) -> bool {
        !self.col.in_collision(q, scratch)
    }

    /// Every in-limit 2π-equivalent of every collision-free analytic solution, in
    /// branch order, then in the equivalents' enumeration order (deterministic).
    pub fn feasible(
        &self,
        world_from_tcp: &Iso3,
        q6_hint_rad: f64,
        scratch: &mut Scratch,
    ) -> Vec<Config> {
        let mut out = Vec::new();
        for s in &self.solve(world_from_tcp, q6_hint_rad) {
            let mut eq = limit_equivalents(&s.q, &self.cell.robot.limits).peekable();
            let Some(first) = eq.peek().copied() else {
                continue;
            };
            if !self.free(&first, scratch) {
                continue;
            }
            out.extend(eq.map(|q| Config {
                q,
                branch: Some(s.branch),
            }));
        }
        out
    }

    /// Per branch, the in-limit equivalent nearest to `reference` (per joint, which is
    /// exact for the max-norm), nearest first; collision not checked.
    pub fn nearest_per_branch(&self, sols: &IkSolutions, reference: &Joints) -> Vec<Config> {
        let mut out: Vec<(f64, Config)> = sols
            .iter()
            .filter_map(|s| {
                nearest_equivalent(&s.q, &self.cell.robot.limits, reference).map(|q| {
                    (
                        joint_dist_rad(&q, reference),
                        Config {
                            q,
                            branch: Some(s.branch),
                        },
                    )
                })
            })
            .collect();
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out.into_iter().map(|(_, c)| c).collect()
    }

    /// The solution on `branch` for a TCP pose, mapped to the in-limit equivalent
    /// nearest `near` (the certified configuration it corrects); `None` when that
    /// branch has no solution inside the limits. Collision is not checked: the caller
    /// corrects a certified configuration by a small pose change.
    pub fn nearest_on_branch(
        &self,
        world_from_tcp: &Iso3,
        branch: Branch,
        near: &Joints,
    ) -> Option<Joints> {
        let sols = self.solve(world_from_tcp, near[5]);
        let s = sols.get(branch)?;
        nearest_equivalent(&s.q, &self.cell.robot.limits, near)
    }

    /// The collision-free configuration for a pose nearest to `reference`: on `branch`
    /// when it is given and feasible there, else (with `any_branch`) the nearest
    /// feasible one of any branch.
    pub fn feasible_near(
        &self,
        world_from_tcp: &Iso3,
        reference: &Joints,
        branch: Option<Branch>,
        any_branch: bool,
        scratch: &mut Scratch,
    ) -> Option<Config> {
        let sols = self.solve(world_from_tcp, reference[5]);
        let cands = self.nearest_per_branch(&sols, reference);
        if let Some(b) = branch
            && let Some(c) = cands.iter().find(|c| c.branch == Some(b))
            && self.free(&c.q, scratch)
        {
            return Some(*c);
        }
        if !any_branch && branch.is_some() {
            return None;
        }
        cands.into_iter().find(|c| self.free(&c.q, scratch))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::world_from_tcp;
    use crate::math::pose_error;
    use crate::spec::default_cell;

    #[test]
    fn every_feasible_candidate_reaches_the_pose_inside_the_limits_and_free() {
        let cell = default_cell();
        let ik = CellIk::new(&cell).unwrap();
        let mut scratch = Scratch::default();
        let pose = cell.pick_pose_world();
        let cands = ik.feasible(&pose, 0.0, &mut scratch);
        // ±360° limits: 2⁶ equivalents of each free branch.
        assert!(
            !cands.is_empty() && cands.len().is_multiple_of(64),
            "{}",
            cands.len()
        );
        for c in &cands {
            let got = world_from_tcp(&cell.robot, &c.q, &cell.tool.flange_from_tcp);
            let (p, r) = pose_error(&got, &pose);
            assert!(p < 1e-9 && r < 1e-9, "{p} {r}");
            assert!(cell.robot.limits.contains(&c.q));
            assert!(ik.free(&c.q, &mut scratch));
        }
    }

    #[test]
    fn nearest_on_branch_stays_on_the_branch_and_near_the_reference() {
        let cell = default_cell();
        let ik = CellIk::new(&cell).unwrap();
        let mut scratch = Scratch::default();
        let pose = cell.pick_pose_world();
        let c = ik.feasible(&pose, 0.0, &mut scratch)[0];
        // A 2 cm shift of the grasp: the correction on the branch moves the joints a
        // little, and lands on the shifted pose.
        let shifted = Iso3::translation(0.02, -0.01, 0.0) * pose;
        let b = c.branch.unwrap();
        let q = ik.nearest_on_branch(&shifted, b, &c.q).unwrap();
        assert!(joint_dist_rad(&q, &c.q) < 0.1, "{q:?} {:?}", c.q);
        let got = world_from_tcp(&cell.robot, &q, &cell.tool.flange_from_tcp);
        let (p, _) = pose_error(&got, &shifted);
        assert!(p < 1e-9);
        let sols = ik.solve(&shifted, q[5]);
        let on = sols.get(b).unwrap();
        assert!((0..6).all(|i| crate::math::wrap_pi(on.q[i] - q[i]).abs() < 1e-9));
    }
}
