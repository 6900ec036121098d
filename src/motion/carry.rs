//! The part in the moves that carry it.
//!
//! The cycle carries the part from the pick to a drop: the lift (pick → pick approach),
//! the transfer (pick approach → drop) and the blend from the pick through the pick
//! approach to a drop. Each is certified, planned and timed with the tool holding the
//! part ([`CarriedPart`]: the cube at its pose under the TCP, as a prism round every yaw
//! under the vacuum cup, or as the box squared between the RG2's pads, which close on
//! it), whether it is direct, planned or blended, with either gripper. The moves back
//! (drop → pick approach) and down (pick approach → pick) carry nothing.
//!
//! The part rests on the belt at the pick, so at the start of the lift its bottom
//! touches the belt. Until the TCP has risen by [`Carry::trim_m`] (the clearance the
//! check needs, `max(clearance, step/2)`, plus 2 mm) the lift is certified with the
//! part less that slab of its bottom; from then to the end of the move, with the whole
//! part ([`Carry::certify_lift`]).

use crate::collision::{CarriedPart, CollisionError, CollisionModel, Scratch};
use crate::kinematics::world_from_tcp;
use crate::model::Cell;

use super::id::TargetId;
use super::moves::Timing;
use super::path::{CheckSpec, SegmentCheck, certify_timed, certify_timed_or_fail, lever_arms_m};
use super::profile::Trajectory;

/// What a move of the cycle carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Load {
    /// Nothing: the tool alone.
    Empty,
    /// The part, lifted off the belt (it starts on it).
    Lift,
    /// The part, clear of the belt.
    Transfer,
}

impl Load {
    /// The load of the move (or blend) `from → to` of the cycle: from the pick, the lift
    /// (a blend from the pick starts with it); from the pick approach to a drop, the
    /// transfer; else nothing.
    pub fn of(from: &TargetId, to: &TargetId) -> Self {
        match (from, to) {
            (TargetId::Pick, _) => Self::Lift,
            (TargetId::PickApproach, to) if to.bin().is_some() => Self::Transfer,
            _ => Self::Empty,
        }
    }

    /// `true` when the part is on the tool.
    pub fn carries(self) -> bool {
        self != Self::Empty
    }
}

/// The collision models of the carried part, built once per cell.
#[derive(Clone, Debug)]
pub struct Carry {
    /// The tool holding the whole part.
    pub whole: CollisionModel,
    whole_lever_m: [f64; 6],
    /// The tool holding the part less its bottom [`Carry::trim_m`]: the start of the
    /// lift.
    pub lifting: CollisionModel,
    lifting_lever_m: [f64; 6],
    /// The slab of the part's bottom left out at the start of the lift (m).
    pub trim_m: f64,
}

/// The slab of the part's bottom left out at the start of the lift (m): what a check at
/// the pick needs below it, `max(clearance, step/2)`, plus 2 mm, at most half the part.
pub fn lift_trim_m(cell: &Cell) -> f64 {
    let t = &cell.thresholds;
    (t.clearance_m.max(0.5 * t.path_check_step_m) + 0.002).min(0.5 * cell.producer.cube_size_m)
}

impl Carry {
    /// The part of `cell` on the tool of `col` (the cell's model).
    pub fn new(cell: &Cell, col: &CollisionModel) -> Result<Self, CollisionError> {
        let part = CarriedPart::of_cell(cell);
        let trim_m = lift_trim_m(cell);
        let whole = col.carrying(cell, &part)?;
        let lifting = col.carrying(cell, &part.trimmed(trim_m))?;
        Ok(Self {
            whole_lever_m: lever_arms_m(&whole),
            lifting_lever_m: lever_arms_m(&lifting),
            whole,
            lifting,
            trim_m,
        })
    }

    /// These carried-part models with the bodies and base pose of `col` (a relocated
    /// cell model, [`CollisionModel::relocated`]): equal to [`Carry::new`] of that cell,
    /// without rebuilding the tool's geometry.
    pub fn relocated(&self, col: &CollisionModel) -> Result<Self, CollisionError> {
        let whole = self.whole.with_bodies_of(col)?;
        let lifting = self.lifting.with_bodies_of(col)?;
        Ok(Self {
            whole_lever_m: lever_arms_m(&whole),
            lifting_lever_m: lever_arms_m(&lifting),
            whole,
            lifting,
            trim_m: self.trim_m,
        })
    }

    /// The model a move with `load` is certified with (over the whole move; the lift
    /// also needs [`Carry::certify_lift`]), and its lever arms; `None` for
    /// [`Load::Empty`] (the cell's own model).
    pub fn model(&self, load: Load) -> Option<(&CollisionModel, &[f64; 6])> {
        match load {
            Load::Empty => None,
            Load::Lift => Some((&self.lifting, &self.lifting_lever_m)),
            Load::Transfer => Some((&self.whole, &self.whole_lever_m)),
        }
    }

    /// When the part of a lift along `tr` is whole (s): the first time, on a 1 ms grid,
    /// at which the TCP is [`Carry::trim_m`] above where it started; the end if never.
    pub fn whole_from_s(&self, cell: &Cell, tr: &Trajectory) -> f64 {
        const DT_S: f64 = 1e-3;
        let z = |t_s: f64| {
            world_from_tcp(&cell.robot, &tr.sample(t_s).q, &cell.tool.flange_from_tcp)
                .translation
                .z
        };
        let (z0, d) = (z(0.0), tr.duration_s());
        let n = (d / DT_S).ceil() as usize;
        (0..=n)
            .map(|k| (k as f64 * DT_S).min(d))
            .find(|&t| z(t) - z0 >= self.trim_m)
            .unwrap_or(d)
    }

    /// The certificate of a lift along `tr` (a move from the pick or a blend through the
    /// pick approach), given `start`, its certificate with [`Carry::lifting`] over the
    /// whole of it: that and, from [`Carry::whole_from_s`] to the end, the timed
    /// certificate with the whole part.
    pub fn certify_lift(
        &self,
        cell: &Cell,
        timing: &Timing,
        tr: &Trajectory,
        start: SegmentCheck,
        scratch: &mut Scratch,
    ) -> SegmentCheck {
        let t = &cell.thresholds;
        let t1 = self.whole_from_s(cell, tr);
        let whole = certify_timed(
            &self.whole,
            &self.whole_lever_m,
            |t_s| tr.sample(t1 + t_s).q,
            tr.duration_s() - t1,
            &tr.speed_bound_rad_s(&timing.limits)
                .map(|v| v * (1.0 + 1e-9)),
            t.clearance_m,
            t.self_clearance_m,
            t.path_check_step_m,
            scratch,
        );
        start.and(whole.delayed(t1))
    }

    /// Whether a lift along `tr` is clear with the part it carries at each time: until
    /// [`Carry::whole_from_s`] the part less its bottom slab, from then on the whole
    /// part, each checked in time and stopped at its first failing check. The same
    /// geometry as [`Carry::certify_lift`], which also checks the trimmed part after
    /// that time, where the whole part's clearance bounds it (the trimmed part is
    /// inside the whole one).
    pub fn lift_passes(
        &self,
        cell: &Cell,
        timing: &Timing,
        tr: &Trajectory,
        scratch: &mut Scratch,
    ) -> bool {
        let t1 = self.whole_from_s(cell, tr);
        let speeds = tr
            .speed_bound_rad_s(&timing.limits)
            .map(|v| v * (1.0 + 1e-9));
        let spec = CheckSpec::of_cell(&cell.thresholds);
        let mut timed = |model: &CollisionModel, lever_m: &[f64; 6], from_s: f64, to_s: f64| {
            certify_timed_or_fail(
                model,
                lever_m,
                |t_s| tr.sample(from_s + t_s).q,
                to_s - from_s,
                &speeds,
                spec,
                scratch,
            )
            .is_some()
        };
        timed(&self.lifting, &self.lifting_lever_m, 0.0, t1)
            && timed(&self.whole, &self.whole_lever_m, t1, tr.duration_s())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::LinkId;

    #[test]
    fn the_load_follows_the_part_from_the_pick_to_the_drop() {
        let drop = TargetId::BinDrop("red".into());
        let (pa, pick) = (TargetId::PickApproach, TargetId::Pick);
        assert_eq!(Load::of(&pick, &pa), Load::Lift);
        assert_eq!(Load::of(&pick, &drop), Load::Lift);
        assert_eq!(Load::of(&pa, &drop), Load::Transfer);
        assert_eq!(Load::of(&drop, &pa), Load::Empty);
        assert_eq!(Load::of(&pa, &pick), Load::Empty);
        assert_eq!(Load::of(&TargetId::Home, &pa), Load::Empty);
    }

    #[test]
    fn the_carried_part_is_on_the_tool_tip_where_the_gripper_holds_it() {
        let cell = crate::spec::default_cell();
        let col = CollisionModel::new(&cell).unwrap();
        let carry = Carry::new(&cell, &col).unwrap();
        let tip = LinkId::Tip.index();
        let bare = col.links()[tip].pieces.len();
        assert_eq!(carry.whole.links()[tip].pieces.len(), bare + 1);
        // The vacuum part: from the cup face (the TCP) one side down, at every yaw.
        let s = cell.producer.cube_size_m;
        let part = carry.whole.links()[tip].pieces.last().unwrap();
        let tcp = cell.tool.flange_from_tcp;
        let local: Vec<_> = part
            .vertices_m
            .iter()
            .map(|v| tcp.inverse_transform_point(&(*v).into()))
            .collect();
        let (lo, hi) = local.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
            (lo.min(p.z), hi.max(p.z))
        });
        assert!(lo.abs() < 1e-12 && (hi - s).abs() < 1e-12, "{lo} {hi}");
        let r = local
            .iter()
            .map(|p| p.x.hypot(p.y))
            .fold(f64::MAX, f64::min);
        assert!(r >= s / std::f64::consts::SQRT_2 - 1e-12, "{r}");
        let lifting = carry.lifting.links()[tip].pieces.last().unwrap();
        let hi_lift = lifting
            .vertices_m
            .iter()
            .map(|v| tcp.inverse_transform_point(&(*v).into()).z)
            .fold(f64::MIN, f64::max);
        assert!((hi_lift - (s - carry.trim_m)).abs() < 1e-12);
    }

    /// Belt rails raised to 0.15 m: the bare tool clears them on the direct transfer,
    /// the cube it carries does not, so the transfer is planned around the conveyor.
    /// Certified without the part, the transfer would go straight through the rail.
    #[test]
    fn raised_rails_make_the_carried_transfer_go_around_the_conveyor() {
        use crate::motion::{CyclePlan, MoveKind, segment_free};
        let mut cell = crate::spec::default_cell();
        cell.conveyor.rail_height_m = 0.15;
        let ik = crate::motion::CellIk::new(&cell).unwrap();
        let mut scratch = Scratch::default();
        let plan = CyclePlan::for_cell(&ik, &mut scratch);
        let red = TargetId::BinDrop("red".into());
        let mv = plan.find(&TargetId::PickApproach, &red).unwrap();
        assert_eq!(mv.method.kind(), MoveKind::Planned, "{:?}", mv.method);
        assert!(mv.certified());
        let (a, b) = (plan.configs.pick_approach.unwrap().q, mv.trajectory.goal());
        let t = &cell.thresholds;
        let free = |col: &CollisionModel, scratch: &mut Scratch| {
            segment_free(
                col,
                &lever_arms_m(col),
                &a,
                &b,
                t.clearance_m,
                t.path_check_step_m,
                scratch,
            )
        };
        assert!(
            free(ik.col(), &mut scratch),
            "the bare tool clears the rails"
        );
        assert!(
            !free(&ik.carry().whole, &mut scratch),
            "the carried cube does not"
        );
        // The empty return is the same path backwards, certified without the part.
        let back = plan.find(&red, &TargetId::PickApproach).unwrap();
        assert!(back.certified() && back.method.kind() == MoveKind::Planned);
    }
}
