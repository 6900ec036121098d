//! The cycle stage: cycle time per colour, the steady-state cycle from the pick approach
//! back to it: approach → pick → retreat → drop → back to the pick approach, where the
//! next cycle starts (home → pick approach happens once and is not counted). This is
//! the controller's cycle in `crate::sim`, so the bound holds for the simulation. Where
//! both blends of a colour certify, its cycle passes the pick approach without stopping.
//! The arm's bound is `60 / mean cycle`; the throughput bound, the lower of it and the
//! producer's rate, must meet `throughput_min_per_min`.
//!
//! A move of a cycle that found no collision-free path still times the cycle (with the
//! blocked direct move, so the optimiser sees how fast it would be), but the throughput
//! it gives is not certified and the cycle check fails.

use crate::model::{Cell, PartColor};
use crate::motion::{CellIk, CyclePlan, MoveId, MoveKind, TargetId};

use super::super::timing::{controller_time, stop_and_go_controller_time};
use super::super::{CheckKind, CycleTime, Finding, Fixture, MoveCheck, Outcome, Subject};
use super::{Context, Evaluation, Stage};

pub(super) const STAGE: Stage = Stage { name: "cycle", run };

fn run(cx: &mut Context) -> Vec<Finding> {
    let cell = cx.cell;
    let moves = std::mem::take(&mut cx.ev.moves);
    let mut complete = true;
    let mut blocked: Vec<MoveId> = Vec::new();
    let mut cycles = Vec::new();
    let (plan, solver, _) = cx.plan();
    for color in &cell.producer.colors {
        match color_cycle(cell, solver, plan, &moves, *color, &mut blocked) {
            Some(c) => cycles.push(c),
            None => complete = false,
        }
    }
    cx.ev.moves = moves;
    cx.ev.cycles = cycles;
    let f = if complete && !cx.ev.cycles.is_empty() {
        throughput(cell, &mut cx.ev, &blocked)
    } else {
        Finding::new(
            CheckKind::Cycle,
            Subject::Throughput,
            Outcome::Fail,
            "the cycle cannot be timed: a colour has no bin or a move of its cycle could not be planned",
        )
        .binding("incomplete cycle")
    };
    vec![f]
}

/// One colour's cycle time, `None` when the colour has no bin or a move of its cycle
/// is missing. Adds the cycle's blocked moves to `blocked`.
fn color_cycle(
    cell: &Cell,
    solver: &CellIk,
    plan: &CyclePlan,
    checked: &[MoveCheck],
    color: PartColor,
    blocked: &mut Vec<MoveId>,
) -> Option<CycleTime> {
    let bin = cell.bin_for(color)?;
    let act_s = 2.0 * cell.tool.gripper.actuation_time_s;
    let (pa, pick) = (&TargetId::PickApproach, &TargetId::Pick);
    let bd = &TargetId::BinDrop(bin.id.clone());
    let seq = [(pa, pick), (pick, pa), (pa, bd), (bd, pa)];
    let moves: Vec<&MoveCheck> = seq
        .iter()
        .map(|(a, b)| checked.iter().find(|m| &m.from == *a && &m.to == *b))
        .collect::<Option<_>>()?;
    for m in moves.iter().filter(|m| m.method == MoveKind::Blocked) {
        if !blocked.contains(&m.id()) {
            blocked.push(m.id());
        }
    }
    let stop_and_go_s: f64 = moves.iter().map(|m| m.duration_s).sum();
    let bi = cell.bins.iter().position(|b| b.id == bin.id).unwrap_or(0);
    let ctl = |motion_s: f64| controller_time(cell, solver, plan, bi, motion_s).total_s();
    // The stop-and-go cycle as the controller would run it, for the comparison.
    let stop_and_go_cycle_s = stop_and_go_s
        + act_s
        + stop_and_go_controller_time(cell, solver, plan, bi, stop_and_go_s).total_s();
    // The blended cycle where both blends certify: pick → (pick approach) → drop →
    // (pick approach) → next pick, the arm passing the pick approach twice.
    if let (Some(out), Some(back)) = (plan.blend(pick, bd), plan.blend(bd, pick)) {
        let motion_s = out.duration_s() + back.duration_s();
        let slowest = [out, back]
            .into_iter()
            .max_by(|a, b| a.duration_s().total_cmp(&b.duration_s()))
            .map(|b| {
                format!(
                    "{} ({:.2} s, {:.2} s overlap)",
                    b.id(),
                    b.duration_s(),
                    b.overlap_s
                )
            })
            .unwrap_or_default();
        let controller_s = ctl(motion_s);
        return Some(CycleTime {
            color: color.name().into(),
            bin: bin.id.clone(),
            moves: vec![Subject::Blend(out.id()), Subject::Blend(back.id())],
            motion_s,
            actuation_s: act_s,
            controller_s,
            cycle_s: motion_s + act_s + controller_s,
            slowest,
            blended: true,
            stop_and_go_s: stop_and_go_cycle_s,
        });
    }
    let motion_s = stop_and_go_s;
    let slowest = moves
        .iter()
        .max_by(|a, b| a.duration_s.total_cmp(&b.duration_s))
        .map(|m| {
            format!(
                "{} ({:.2} s, joint {} {}-limited)",
                m.id(),
                m.duration_s,
                m.slowest_joint,
                m.limited_by
            )
        })
        .unwrap_or_default();
    let controller_s = ctl(motion_s);
    Some(CycleTime {
        color: color.name().into(),
        bin: bin.id.clone(),
        moves: moves.iter().map(|m| Subject::Move(m.id())).collect(),
        motion_s,
        actuation_s: act_s,
        controller_s,
        cycle_s: motion_s + act_s + controller_s,
        slowest,
        blended: false,
        stop_and_go_s: stop_and_go_cycle_s,
    })
}

/// The throughput finding of a complete cycle; sets the arm's and the throughput bound.
fn throughput(cell: &Cell, ev: &mut Evaluation, blocked: &[MoveId]) -> Finding {
    let t = &cell.thresholds;
    let mean_s = ev.cycles.iter().map(|c| c.cycle_s).sum::<f64>() / ev.cycles.len() as f64;
    let arm = 60.0 / mean_s;
    let producer = ev.producer_rate_per_min;
    let bound = arm.min(producer);
    ev.arm_bound_per_min = Some(arm);
    ev.throughput_bound_per_min = Some(bound);
    let per: Vec<String> = ev
        .cycles
        .iter()
        .map(|c| format!("{} {:.2} s", c.color, c.cycle_s))
        .collect();
    let limiter = if producer < arm {
        "the producer"
    } else {
        "the arm"
    };
    let ctl_mean_s = ev.cycles.iter().map(|c| c.controller_s).sum::<f64>() / ev.cycles.len() as f64;
    let mut msg = format!(
        "cycle time {} (mean {mean_s:.2} s incl. 2 × {:.2} s gripper actuation and {ctl_mean_s:.2} s the controller adds: settle waits, perception, its corrections to the cube and the drop cell): the arm moves at most {arm:.1} cubes/min, the producer supplies {producer:.1}/min; throughput bound {bound:.1}/min (set by {limiter}; required {:.1}/min)",
        per.join(", "),
        cell.tool.gripper.actuation_time_s,
        t.throughput_min_per_min
    );
    // Within 5 % of each other the two rates queue cubes on the belt whenever a
    // cycle runs long (the colours' cycles differ): expected, not a fault.
    let gap = (arm - producer).abs() / producer;
    if gap < 0.05 {
        msg += &format!(
            "; the arm's bound and the producer's rate are within {:.1} %: cubes queue on the belt when a cycle runs longer than one every {:.2} s",
            100.0 * gap,
            cell.producer.interval_s
        );
    }
    if !blocked.is_empty() {
        let names: Vec<String> = blocked.iter().map(ToString::to_string).collect();
        msg += &format!(
            "; not certified: timed with the straight move of {}, for which no collision-free path was found",
            names.join(", ")
        );
    }
    let outcome = if bound < t.throughput_min_per_min || !blocked.is_empty() {
        Outcome::Fail
    } else {
        Outcome::Pass
    };
    let f = Finding::new(CheckKind::Cycle, Subject::Throughput, outcome, msg);
    if let Some(first) = blocked.first() {
        f.binding(format!(
            "{first}: no collision-free path, the cycle cannot run as timed"
        ))
    } else if outcome != Outcome::Fail {
        f
    } else if producer < arm {
        // No fixture move changes the producer's rate: the fix is the producer's.
        f.binding(format!(
            "the producer supplies {producer:.1}/min (one cube every {:.2} s)",
            cell.producer.interval_s
        ))
        .fix(Some(format!(
            "raise the producer's rate: one cube every {:.2} s or less (producer.interval) gives the required {:.1}/min; no fixture move changes it",
            60.0 / t.throughput_min_per_min,
            t.throughput_min_per_min
        )))
    } else {
        let slowest = ev
            .cycles
            .iter()
            .max_by(|a, b| a.cycle_s.total_cmp(&b.cycle_s));
        let words = slowest.map(|c| c.slowest.clone()).unwrap_or_default();
        // The slowest colour's bin is the fixture whose move shortens the mean cycle
        // most directly: the fix search moves it (toward the robot, mostly) until the
        // bound meets the requirement, re-verified like every fix.
        let bin = slowest.and_then(|c| cell.bins.iter().position(|b| b.id == c.bin));
        f.binding(format!(
            "slowest move: {words} ({} cycle {:.2} s)",
            slowest.map_or("", |c| c.color.as_str()),
            slowest.map_or(0.0, |c| c.cycle_s)
        ))
        .fixture(bin.map(Fixture::Bin))
    }
}
