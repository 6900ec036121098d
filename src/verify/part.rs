//! The part in the certificate ([`crate::payload`]): the checks that the gripper takes
//! the part (vacuum seal, RG2 opening), holds it through the certified motion, lets it
//! go into each bin, and that the arm carries it (rated payload, joint torques along
//! every certified trajectory). Values are computed by [`crate::payload`]; this file
//! words them as findings and as the report's `part` section.

use serde::{Deserialize, Serialize};

use crate::model::Cell;
use std::collections::BTreeMap;

use crate::motion::CyclePlan;
use crate::payload::{GraspCheck, ReleaseCheck, TorqueCheck, release_at, torque_along_plan};

use super::{CheckKind, Finding, Outcome, Subject};

/// The report's `part` section: the numbers behind the grasp, hold, release and torque
/// findings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartReport {
    /// Tool and part (kg).
    pub payload_kg: f64,
    /// The arm's rated payload (kg).
    pub rated_payload_kg: f64,
    /// Rated torque per joint (N·m).
    pub rated_torque_nm: [f64; 6],
    /// Peak |torque| per joint over every certified trajectory (N·m).
    pub peak_torque_nm: [f64; 6],
    /// `rated − peak` per joint (N·m).
    pub torque_margin_nm: [f64; 6],
    /// The trajectory of each joint's peak.
    pub peak_torque_move: Vec<String>,
    /// Peak acceleration of the part along the carrying trajectories, gravity excluded
    /// (m/s²).
    pub peak_part_accel_m_s2: f64,
    /// What the gripper holds (N).
    pub hold_capacity_n: f64,
    /// What the part needs, safety factor included (N).
    pub hold_required_n: f64,
    /// Per bin: the release and the capacity.
    pub bins: Vec<BinRelease>,
}

/// One bin's release numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BinRelease {
    /// The bin's id.
    pub bin: String,
    /// The hanging part's bottom above the inner floor at the drop pose (m).
    pub bottom_above_floor_m: f64,
    /// Room between the part and the inner walls, in plan (m).
    pub wall_gap_m: f64,
    /// Parts it holds.
    pub capacity: u64,
    /// Time to fill it at the certified rate (s).
    pub fill_time_s: Option<f64>,
}

/// The grasp and payload findings: known before any motion (the hold's inertial part
/// uses `peak_accel_m_s2`, 0 before the motion is planned).
pub fn grasp_findings(cell: &Cell, peak_accel_m_s2: f64) -> (GraspCheck, Vec<Finding>) {
    let g = GraspCheck::of_cell(cell, peak_accel_m_s2);
    let s_mm = 1e3 * cell.producer.cube_size_m;
    let take = match g.take_failure() {
        Some(why) => Finding::new(
            CheckKind::Grasp,
            Subject::Take,
            Outcome::Fail,
            format!("grasp: {why}"),
        )
        .binding(why),
        None => Finding::new(
            CheckKind::Grasp,
            Subject::Take,
            Outcome::Pass,
            match &g {
                GraspCheck::Vacuum { seal, .. } => format!(
                    "grasp: the {:.0} mm cup's lip seals on the {s_mm:.0} mm face with {:.1} mm to spare on each side",
                    2e3 * seal.cup_radius_m,
                    1e3 * seal.margin_m()
                ),
                GraspCheck::Rg2 { fit, .. } => format!(
                    "grasp: the RG2's {:.0} mm opening passes the {s_mm:.0} mm part with {:.0} mm clearance each side ({:.1} mm to spare)",
                    1e3 * fit.stroke_m,
                    1e3 * fit.clearance_m,
                    1e3 * fit.margin_m()
                ),
            },
        ),
    };
    let h = g.hold();
    let words = g.hold_words();
    let hold = if h.holds() {
        Finding::new(
            CheckKind::Grasp,
            Subject::Hold,
            Outcome::Pass,
            format!("hold: {words}: {:.1} N to spare", h.margin_n()),
        )
    } else {
        Finding::new(
            CheckKind::Grasp,
            Subject::Hold,
            Outcome::Fail,
            format!("hold: {words}"),
        )
        .binding(words)
    };
    (g, vec![take, hold])
}

/// The payload finding: tool and part against the arm's rated payload.
fn payload_finding(cell: &Cell, t: &TorqueCheck) -> Finding {
    let msg = format!(
        "payload: tool {:.2} kg + part {:.2} kg = {:.2} kg, the {}'s rated payload is {:.1} kg",
        t.payload_kg - cell.producer.cube_mass_kg,
        cell.producer.cube_mass_kg,
        t.payload_kg,
        cell.robot.display_name(),
        t.rated_payload_kg
    );
    if t.payload_ok() {
        Finding::new(CheckKind::Torque, Subject::Payload, Outcome::Pass, msg)
    } else {
        let b = format!(
            "{:.2} kg beyond the rated {:.1} kg",
            t.payload_kg - t.rated_payload_kg,
            t.rated_payload_kg
        );
        Finding::new(CheckKind::Torque, Subject::Payload, Outcome::Fail, msg).binding(b)
    }
}

/// The joint-torque findings: one per joint over its rating (naming the joint, the
/// torque, the move and the limit), else one pass with every joint's margin.
fn torque_findings(cell: &Cell, t: &TorqueCheck) -> Vec<Finding> {
    let joint_name = |j: usize| cell.robot.joint_name(j);
    let peaks = t.peaks();
    let over = t.over();
    if over.is_empty() {
        let per: Vec<String> = (0..6)
            .map(|j| format!("{} {:.0}/{:.0}", joint_name(j), peaks[j].0, t.rated_nm[j]))
            .collect();
        let (j, frac) = (0..6)
            .map(|j| (j, peaks[j].0 / t.rated_nm[j]))
            .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        return vec![Finding::new(
            CheckKind::Torque,
            Subject::Joints,
            Outcome::Pass,
            format!(
                "joint torques along every certified trajectory, peak/rated N·m (inverse dynamics, arm inertias: {}): {}; highest {:.0} % of rating at joint {} ({})",
                t.inertia_source,
                per.join(", "),
                100.0 * frac,
                j + 1,
                joint_name(j)
            ),
        )];
    }
    over.iter()
        .map(|&(j, nm, leg)| {
            let mv = &t.legs[leg];
            let why = format!(
                "joint {} ({}) needs {nm:.1} N·m on {}{} at t = {:.3} s, over its rated {:.0} N·m",
                j + 1,
                joint_name(j),
                mv.id,
                if mv.carrying {
                    " carrying the part"
                } else {
                    ""
                },
                mv.peak_at_s[j],
                t.rated_nm[j]
            );
            Finding::new(
                CheckKind::Torque,
                Subject::Joint(j + 1),
                Outcome::Fail,
                format!("torque: {why}"),
            )
            .binding(why)
        })
        .collect()
}

/// The release findings, one per bin; `cells` the release offsets the controller uses
/// per bin ([`crate::sim::release_cells`]); `rate_per_min` the certified throughput
/// (split evenly over the produced colours for each bin's fill time; at the bin's
/// largest share for what the `run_s` certification run can bring it).
fn release_findings(
    cell: &Cell,
    cells: &BTreeMap<String, Vec<[f64; 2]>>,
    rate_per_min: Option<f64>,
    run_s: f64,
) -> (Vec<ReleaseCheck>, Vec<Finding>) {
    let mut checks = Vec::new();
    let mut out = Vec::new();
    let colours = cell.producer.colors.len().max(1) as f64;
    let centre = vec![[0.0, 0.0]];
    for bin in &cell.bins {
        let produced = cell.producer.colors.contains(&bin.color);
        let rate = rate_per_min.filter(|_| produced).map(|r| r / colours);
        let at = cells
            .get(&bin.id)
            .filter(|c| !c.is_empty())
            .unwrap_or(&centre);
        let r = release_at(cell, bin, at, rate, rate_per_min.map(|r| (r, run_s)));
        let subject = Subject::Bin(bin.id.clone());
        let f = match r.failure() {
            Some(why) => Finding::new(
                CheckKind::Release,
                subject,
                Outcome::Fail,
                format!("bin '{}': {why}", bin.id),
            )
            .binding(why)
            .fixture(None)
            .fix(r.fix()),
            None => {
                let fill = match (r.fill_time_s, r.rate_per_min) {
                    (Some(t), Some(rate)) => format!(
                        ", full after {:.1} min at the certified {rate:.1}/min",
                        t / 60.0
                    ),
                    _ => String::new(),
                };
                let run = r.run_parts.map_or(String::new(), |(n, t)| {
                    format!("; the {t:.0} s certification run can bring it {n}")
                });
                Finding::new(
                    CheckKind::Release,
                    subject,
                    Outcome::Pass,
                    format!(
                        "bin '{}': at the drop pose the hanging part is {:.0} mm above the floor ({}), {:.0} mm from the walls in plan; it holds {} parts{fill}{run}",
                        bin.id,
                        1e3 * r.bottom_above_floor_m,
                        if r.bottom_above_walls_m >= 0.0 {
                            format!("{:.0} mm above the walls", 1e3 * r.bottom_above_walls_m)
                        } else {
                            format!("{:.0} mm inside the walls", -1e3 * r.bottom_above_walls_m)
                        },
                        1e3 * r.wall_gap_m,
                        r.capacity
                    ),
                )
            }
        };
        out.push(f);
        checks.push(r);
    }
    (checks, out)
}

/// Every part finding of a planned cycle, and the report section; `run_s` the
/// certification run's length (s), which every bin must hold the parts of. With
/// `release_cells` each bin's parts are stacked over those cells (the controller's,
/// [`crate::sim::release_cells`]), without over its whole release pattern.
pub fn part_findings(
    cell: &Cell,
    plan: &CyclePlan,
    release_cells: Option<&super::BinCells>,
    rate_per_min: Option<f64>,
    run_s: f64,
) -> (PartReport, Vec<Finding>) {
    let t = torque_along_plan(cell, plan);
    let (g, mut findings) = grasp_findings(cell, t.peak_part_accel_m_s2());
    if t.rated_payload_kg.is_finite() {
        findings.push(payload_finding(cell, &t));
    } else {
        findings.push(Finding::new(
            CheckKind::Torque,
            Subject::Payload,
            Outcome::Warn,
            format!(
                "payload not checked: tool and part {:.2} kg, the cell gives no [robot] rated_payload for the URDF arm",
                t.payload_kg
            ),
        ));
    }
    match t.skipped {
        None => findings.extend(torque_findings(cell, &t)),
        Some(why) => findings.push(Finding::new(
            CheckKind::Torque,
            Subject::Joints,
            Outcome::Warn,
            format!("joint torques not checked: {why}"),
        )),
    }
    let s = cell.producer.cube_size_m;
    let pattern = || -> BTreeMap<String, Vec<[f64; 2]>> {
        cell.bins
            .iter()
            .map(|b| {
                let n = crate::payload::drop_pattern_len(b.inner_size_m, s);
                let v = (0..n)
                    .map(|k| {
                        let o = crate::payload::drop_offset_m(b.inner_size_m, s, k);
                        [o.x, o.y]
                    })
                    .collect();
                (b.id.clone(), v)
            })
            .collect()
    };
    let cells = match release_cells {
        Some(m) => m
            .iter()
            .map(|(b, v)| (b.clone(), v.iter().map(|o| [o.x, o.y]).collect()))
            .collect(),
        None => pattern(),
    };
    let (rel, f) = release_findings(cell, &cells, rate_per_min, run_s);
    findings.extend(f);
    let peaks = t.peaks();
    let report = PartReport {
        payload_kg: t.payload_kg,
        rated_payload_kg: t.rated_payload_kg,
        rated_torque_nm: t.rated_nm,
        peak_torque_nm: peaks.map(|p| p.0),
        torque_margin_nm: t.margins_nm(),
        peak_torque_move: peaks
            .iter()
            .map(|p| t.legs.get(p.1).map_or(String::new(), |l| l.id.clone()))
            .collect(),
        peak_part_accel_m_s2: t.peak_part_accel_m_s2(),
        hold_capacity_n: g.hold().capacity_n,
        hold_required_n: g.hold().required_n(),
        bins: rel
            .into_iter()
            .map(|r| BinRelease {
                bin: r.bin,
                bottom_above_floor_m: r.bottom_above_floor_m,
                wall_gap_m: r.wall_gap_m,
                capacity: r.capacity,
                fill_time_s: r.fill_time_s,
            })
            .collect(),
    };
    (report, findings)
}
