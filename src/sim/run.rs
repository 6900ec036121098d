//! Running the simulation: the entry points that build the certified cycle and hand it
//! to the controller ([`super::controller`]); the options and results are in
//! [`super::options`].

use std::sync::Arc;

use crate::model::Cell;
use crate::motion::{CellIk, CyclePlan};
use crate::payload::BinCells;

use super::controller::Simulation;
use super::options::{SimError, SimOptions, SimRun, cell_with_gripper};
use super::perception::Perception;

/// Runs the simulation with the analytic IK and the given perception.
pub fn simulate_with(
    cell: &Cell,
    opts: &SimOptions,
    perception: &mut dyn Perception,
    progress: &mut dyn FnMut(f64),
) -> Result<SimRun, SimError> {
    simulate_watched(cell, opts, perception, progress, None)
}

/// [`simulate_with`], calling `watch` every `watch.every_s` of simulated time with the
/// state of the run ([`super::SimFrame`]): for videos and animations.
pub fn simulate_watched(
    cell: &Cell,
    opts: &SimOptions,
    perception: &mut dyn Perception,
    progress: &mut dyn FnMut(f64),
    watch: Option<&mut super::Watch<'_>>,
) -> Result<SimRun, SimError> {
    check_duration(opts)?;
    let ik = CellIk::new(cell).map_err(|_| SimError::UnsupportedRobot)?;
    let mut scratch = crate::collision::Scratch::default();
    let plan = CyclePlan::for_cell(&ik, &mut scratch);
    Simulation::new(cell, opts, ik, plan, None)?.run(perception, progress, watch)
}

/// [`simulate`] of a cycle planned already, with the default perception: `ik` is the
/// cell's, `plan` its [`CyclePlan::for_cell`] and `release_cells`, when given, its
/// [`super::release_cells`] — what `verify` computed in its static checks, not computed
/// again. When `opts.gripper` is not the cell's own (the plan is then another cell's),
/// this is [`simulate`].
pub fn simulate_planned(
    opts: &SimOptions,
    ik: CellIk<'_>,
    plan: CyclePlan,
    release_cells: Option<Arc<BinCells>>,
) -> Result<SimRun, SimError> {
    let cell = ik.cell();
    if cell.tool.gripper.kind != opts.gripper {
        return simulate(cell, opts);
    }
    check_duration(opts)?;
    let mut p = super::default_perception(cell)?;
    Simulation::new(cell, opts, ik, plan, release_cells)?.run(p.as_mut(), &mut |_| {}, None)
}

/// A run's duration must be positive and finite.
fn check_duration(opts: &SimOptions) -> Result<(), SimError> {
    if opts.duration_s.is_finite() && opts.duration_s > 0.0 {
        Ok(())
    } else {
        Err(SimError::BadDuration {
            duration_s: opts.duration_s,
        })
    }
}

/// Runs the simulation with the default perception (the camera pipeline) and IK.
///
/// The cell's tool is switched to `opts.gripper` first ([`cell_with_gripper`]).
pub fn simulate(cell: &Cell, opts: &SimOptions) -> Result<SimRun, SimError> {
    let cell = cell_with_gripper(cell, opts.gripper);
    let mut p = super::default_perception(&cell)?;
    simulate_with(&cell, opts, p.as_mut(), &mut |_| {})
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::GripperKind;
    use crate::spec::{default_cell, parse_cell};

    #[test]
    fn sim_section_is_validated() {
        let text = format!(
            "{}\n[sim]\ntime_step = 0.5\n",
            crate::spec::DEFAULT_CELL_TOML
        );
        let e = parse_cell(&text, "t.toml", None).unwrap_err().to_string();
        assert!(e.contains("sim.time_step"), "{e}");
        let text = format!(
            "{}\n[sim]\nkd = [1, 1, 1, 1, 1, -1]\n",
            crate::spec::DEFAULT_CELL_TOML
        );
        let e = parse_cell(&text, "t.toml", None).unwrap_err().to_string();
        assert!(e.contains("sim.kd"), "{e}");
        let text = format!(
            "{}\n[sim]\nretries = 5\nduration = 60\n",
            crate::spec::DEFAULT_CELL_TOML
        );
        let c = parse_cell(&text, "t.toml", None).unwrap();
        assert_eq!((c.sim.retries, c.sim.duration_s), (5, 60.0));
    }

    #[test]
    fn switching_the_gripper_uses_its_tool() {
        let cell = default_cell();
        let rg2 = cell_with_gripper(&cell, GripperKind::Rg2);
        assert_eq!(rg2.tool.gripper.kind, GripperKind::Rg2);
        assert!((rg2.tool.flange_from_tcp.translation.vector.z - 0.20).abs() < 1e-12);
        assert_eq!(cell_with_gripper(&cell, GripperKind::Vacuum), cell);
    }

    #[test]
    fn a_bad_duration_is_an_error() {
        let cell = default_cell();
        let mut o = SimOptions::for_cell(&cell);
        o.duration_s = f64::NAN;
        assert!(matches!(
            simulate(&cell, &o),
            Err(SimError::BadDuration { .. })
        ));
    }
}
