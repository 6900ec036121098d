//! The report of one cell, and of a whole `verify` run, with the text table and the
//! JUnit XML renderings. The JSON is the serde form of [`VerifyReport`] (schema in the
//! module docs of [`super`]).

use serde::{Deserialize, Serialize};

use super::evaluate::TargetRow;
use super::motion::{CycleTime, MoveCheck};
use super::seeds::SeedResult;
use super::simulation::SimSummary;
use super::{Finding, Outcome};

/// The report of one cell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CellReport {
    /// Cell name.
    pub cell: String,
    /// The file, or `<built-in default cell>`.
    pub source: String,
    /// Worst finding.
    pub outcome: Outcome,
    /// The gripper.
    pub gripper: String,
    /// The thresholds the margins were held to (SI), as the cell gives them.
    pub thresholds: crate::model::Thresholds,
    /// The cycle's IK branch, when one serves every target.
    pub branch: Option<String>,
    /// Why that branch.
    pub branch_reason: String,
    /// Lever arms of the path-check bound (m), joints 1–6.
    pub lever_arms_m: [f64; 6],
    /// One row per target.
    pub targets: Vec<TargetRow>,
    /// One entry per move.
    pub moves: Vec<MoveCheck>,
    /// Per colour.
    pub cycles: Vec<CycleTime>,
    /// The arm's bound `60 / mean cycle` (cubes/min).
    pub arm_bound_per_min: Option<f64>,
    /// The lower of the arm's bound and the producer's rate (cubes/min).
    pub throughput_bound_per_min: Option<f64>,
    /// The producer's rate (cubes/min).
    pub producer_rate_per_min: f64,
    /// The IK seeds.
    pub seeds: Vec<SeedResult>,
    /// The simulation's numbers, when it ran.
    pub simulation: Option<SimSummary>,
    /// Every finding, failures first.
    pub findings: Vec<Finding>,
}

/// One section of a run: a report, or why the cell could not be verified.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Section {
    /// The cell was verified.
    Report(Box<CellReport>),
    /// The cell is invalid input (exit 2).
    Error {
        /// The file.
        source: String,
        /// Always `error`.
        outcome: String,
        /// The error with its chain.
        error: String,
    },
}

/// A whole run: one section per cell file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VerifyReport {
    /// Schema id: [`SCHEMA`].
    pub schema: String,
    /// `pass`, `fail` or `error` (the worst section).
    pub outcome: String,
    /// Sections in argument order.
    pub cells: Vec<Section>,
}

/// The JSON schema id.
pub const SCHEMA: &str = "celldesign.verify/2";

fn f_opt(v: Option<f64>, scale: f64, d: usize) -> String {
    v.map_or("—".into(), |x| format!("{:.*}", d, x * scale))
}

impl CellReport {
    /// The human table: header, one row per target (failures first), then the findings
    /// (failures first) with binding constraints and fixes, the cycle and the verdict.
    pub fn text(&self) -> String {
        let mut s = format!("cell `{}` ({})\n", self.cell, self.source);
        s += &format!(
            "  {:<4}  {:<22} {:<6} {:>9} {:>12} {:>9} {:>9} {:>7} {:>12}\n",
            "",
            "target",
            "branch",
            "reach m",
            "joint ° (j)",
            "clear m",
            "self m",
            "manip",
            "sing (which)"
        );
        let mut rows: Vec<&TargetRow> = self.targets.iter().collect();
        rows.sort_by_key(|r| std::cmp::Reverse(r.outcome));
        for r in rows {
            let m = &r.margins;
            s += &format!(
                "  {:<4}  {:<22} {:<6} {:>9} {:>12} {:>9} {:>9} {:>7} {:>12}\n",
                r.outcome.label(),
                r.label,
                r.branch.as_deref().unwrap_or("—"),
                f_opt(m.reach_slack_m, 1.0, 3),
                format!(
                    "{} ({})",
                    f_opt(m.joint_slack_rad, 180.0 / std::f64::consts::PI, 1),
                    m.joint_slack_joint.map_or("—".into(), |j| j.to_string())
                ),
                f_opt(m.clearance_m, 1.0, 3),
                f_opt(m.self_clearance_m, 1.0, 3),
                f_opt(m.manipulability, 1.0, 3),
                format!(
                    "{} ({})",
                    f_opt(m.singularity, 1.0, 2),
                    m.singularity_binding.as_deref().unwrap_or("—")
                ),
            );
        }
        let mut findings: Vec<&Finding> = self.findings.iter().collect();
        findings.sort_by_key(|f| std::cmp::Reverse(f.outcome));
        s += "  checks\n";
        for f in findings {
            s += &format!("  {:<4}  {}\n", f.outcome.label(), f.message);
            if f.outcome == Outcome::Fail {
                if let Some(b) = &f.binding {
                    s += &format!("        binding: {b}\n");
                }
                if let Some(x) = &f.fix {
                    s += &format!("        fix: {x}\n");
                }
            }
        }
        if let (Some(b), Some(arm)) = (self.throughput_bound_per_min, self.arm_bound_per_min) {
            s += &format!(
                "  cycle   {}; arm {arm:.1}/min, producer {:.1}/min: throughput bound {b:.1} cubes/min\n",
                self.cycles
                    .iter()
                    .map(|c| format!("{} {:.2} s", c.color, c.cycle_s))
                    .collect::<Vec<_>>()
                    .join(", "),
                self.producer_rate_per_min
            );
        }
        let fails = self
            .findings
            .iter()
            .filter(|f| f.outcome == Outcome::Fail)
            .count();
        s += &format!(
            "  result  {}: {} checks, {} failed\n",
            if fails == 0 { "PASS" } else { "FAIL" },
            self.findings.len(),
            fails
        );
        s
    }
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

impl VerifyReport {
    /// JUnit XML: one `<testsuite>` per cell, one `<testcase>` per finding (check);
    /// failures as `<failure>`, skipped checks as `<skipped>`, invalid cells as one
    /// `<error>` case.
    pub fn junit(&self) -> String {
        let mut s = String::from(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"celldesign verify\">\n",
        );
        for sec in &self.cells {
            match sec {
                Section::Report(r) => {
                    let fails = r
                        .findings
                        .iter()
                        .filter(|f| f.outcome == Outcome::Fail)
                        .count();
                    let skipped = r
                        .findings
                        .iter()
                        .filter(|f| f.outcome == Outcome::Skipped)
                        .count();
                    s += &format!(
                        "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{fails}\" errors=\"0\" skipped=\"{skipped}\">\n",
                        xml_escape(&r.source),
                        r.findings.len()
                    );
                    for f in &r.findings {
                        let name = xml_escape(&f.case_name());
                        let class = xml_escape(&format!("{}.{}", r.cell, f.check.name()));
                        match f.outcome {
                            Outcome::Fail => {
                                let mut body = f.message.clone();
                                if let Some(b) = &f.binding {
                                    body += &format!("\nbinding: {b}");
                                }
                                if let Some(x) = &f.fix {
                                    body += &format!("\nfix: {x}");
                                }
                                s += &format!(
                                    "    <testcase name=\"{name}\" classname=\"{class}\">\n      <failure message=\"{}\">{}</failure>\n    </testcase>\n",
                                    xml_escape(&f.message),
                                    xml_escape(&body)
                                );
                            }
                            Outcome::Skipped => {
                                s += &format!(
                                    "    <testcase name=\"{name}\" classname=\"{class}\">\n      <skipped message=\"{}\"/>\n    </testcase>\n",
                                    xml_escape(&f.message)
                                );
                            }
                            _ => {
                                s += &format!(
                                    "    <testcase name=\"{name}\" classname=\"{class}\">\n      <system-out>{}</system-out>\n    </testcase>\n",
                                    xml_escape(&f.message)
                                );
                            }
                        }
                    }
                    s += "  </testsuite>\n";
                }
                Section::Error { source, error, .. } => {
                    s += &format!(
                        "  <testsuite name=\"{}\" tests=\"1\" failures=\"0\" errors=\"1\" skipped=\"0\">\n    <testcase name=\"cell:valid\" classname=\"cell\">\n      <error message=\"{}\"/>\n    </testcase>\n  </testsuite>\n",
                        xml_escape(source),
                        xml_escape(error)
                    );
                }
            }
        }
        s += "</testsuites>\n";
        s
    }
}
