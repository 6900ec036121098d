//! The tolerance summary from the sample records, its text and JUnit renderings.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::stats::{Z95, point_biserial, quantile_sorted, split, wilson};
use super::{RunHeader, SCHEMA, SampleRecord};
use crate::motion::TargetId;
use crate::verify::{MarginKind, Outcome};

/// The static check kinds, in check order: each gets a failure rate.
const CHECKS: [&str; 8] = [
    "layout", "reach", "margins", "seed", "branch", "motion", "cycle", "camera",
];

/// How many failing findings the report lists.
const TOP_FAILURES: usize = 10;

/// A check kind's failure rate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CheckRate {
    /// The check kind.
    pub check: String,
    /// Samples where a finding of this kind failed.
    pub failures: u64,
    /// `failures / samples`.
    pub fail_probability: f64,
}

/// One failing finding's rate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SubjectRate {
    /// The check kind.
    pub check: String,
    /// The finding's subject.
    pub subject: String,
    /// Samples where it failed.
    pub failures: u64,
    /// `failures / samples`.
    pub fail_probability: f64,
}

/// One margin's distribution over the samples.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MarginStats {
    /// The margin ([`MarginKind::ALL`]).
    pub key: MarginKind,
    /// Its threshold, when it has one.
    pub threshold: Option<f64>,
    /// 5th percentile over the samples where it was computed.
    pub p5: Option<f64>,
    /// Median.
    pub median: Option<f64>,
    /// Fraction of the samples where it was computed and below its threshold.
    pub below_threshold: Option<f64>,
}

/// One target's margin distributions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TargetMargins {
    /// The target id.
    pub id: TargetId,
    /// Per margin.
    pub margins: Vec<MarginStats>,
}

/// Three quantiles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quantiles {
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
}

/// How strongly one part's displacement goes with failure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sensitivity {
    /// [`super::Part::key`].
    pub part: String,
    /// Its name in words.
    pub name: String,
    /// Which displacement: `x`, `y`, `yaw` (TCP: `z`), or `distance` (planar).
    pub component: String,
    /// Point-biserial correlation of that displacement with failure.
    pub correlation: f64,
}

/// The summary of a tolerance run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ToleranceSummary {
    /// Samples.
    pub samples: u64,
    /// Samples where every static check passed.
    pub passed: u64,
    /// `passed / samples`.
    pub pass_probability: f64,
    /// Wilson 95 % interval of the pass probability.
    pub ci95: [f64; 2],
    /// The requirement (`thresholds.pass_probability_min`).
    pub pass_probability_min: f64,
    /// The run's seed.
    pub seed: u64,
    /// σ of the position given for every part (m).
    pub position_sigma_m: f64,
    /// σ of the yaw given for every part (rad).
    pub angle_sigma_rad: f64,
    /// Whether the drawn cell passes every static check.
    pub nominal_pass: bool,
    /// Per check kind.
    pub per_check: Vec<CheckRate>,
    /// The most frequent failing findings (at most ten), most frequent first.
    pub failures: Vec<SubjectRate>,
    /// Per target.
    pub targets: Vec<TargetMargins>,
    /// Mean cycle time over the samples where it was timed (s).
    pub cycle_s: Option<Quantiles>,
    /// The part whose displacement correlates most with failure.
    pub most_sensitive: Option<Sensitivity>,
    /// Per part, its most correlated displacement, most sensitive first.
    pub sensitivities: Vec<Sensitivity>,
    /// One sentence.
    pub advice: String,
    /// The parts and their σ.
    pub parts: Vec<super::PartInfo>,
}

/// The tolerance report of one cell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ToleranceReport {
    /// Cell name.
    pub cell: String,
    /// The file.
    pub source: String,
    /// `pass` when the pass probability meets the requirement, else `fail`.
    pub outcome: Outcome,
    /// The numbers.
    pub tolerance: ToleranceSummary,
}

/// A whole `verify --tolerance` run (one report per cell).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ToleranceRun {
    /// [`SCHEMA`].
    pub schema: String,
    /// Worst over the cells.
    pub outcome: Outcome,
    /// Per cell.
    pub cells: Vec<ToleranceReport>,
}

impl ToleranceRun {
    /// Wraps reports.
    pub fn new(cells: Vec<ToleranceReport>) -> Self {
        Self {
            schema: SCHEMA.into(),
            outcome: cells.iter().fold(Outcome::Pass, |o, c| o.worst(c.outcome)),
            cells,
        }
    }

    /// JUnit XML (quick-junit): one suite per cell file with one test case, the
    /// tolerance requirement; the file is the case's classname.
    pub fn junit(&self) -> Result<String, quick_junit::SerializeError> {
        use quick_junit::{NonSuccessKind, Report, TestCase, TestCaseStatus, TestSuite};
        let mut report = Report::new("celldesign verify --tolerance");
        for r in &self.cells {
            let msg = r.requirement_line();
            let status = if r.outcome == Outcome::Fail {
                let mut s = TestCaseStatus::non_success(NonSuccessKind::Failure);
                s.set_message(msg.as_str())
                    .set_description(format!("{msg}\nadvice: {}", r.tolerance.advice));
                s
            } else {
                TestCaseStatus::success()
            };
            let mut case = TestCase::new("tolerance:pass_probability", status);
            case.set_classname(r.source.as_str());
            if r.outcome != Outcome::Fail {
                case.set_system_out(msg.as_str());
            }
            let mut suite = TestSuite::new(r.source.as_str());
            suite.add_test_case(case);
            report.add_test_suite(suite);
        }
        report.to_string()
    }
}

fn quantiles(mut v: Vec<f64>) -> Option<Quantiles> {
    v.sort_by(f64::total_cmp);
    Some(Quantiles {
        p5: quantile_sorted(&v, 0.05)?,
        median: quantile_sorted(&v, 0.5)?,
        p95: quantile_sorted(&v, 0.95)?,
    })
}

/// The component names of a part's offset.
fn components(key: &str) -> [&'static str; 3] {
    if key == "tcp" {
        ["x", "y", "z"]
    } else {
        ["x", "y", "yaw"]
    }
}

/// Builds the summary. `records` is complete and in index order.
pub(super) fn summarize(h: &RunHeader, records: &[SampleRecord]) -> ToleranceReport {
    let n = records.len() as u64;
    let n_f = n as f64;
    let passed = records.iter().filter(|r| r.pass).count() as u64;
    let p = passed as f64 / n_f;
    let fail: Vec<bool> = records.iter().map(|r| !r.pass).collect();

    let per_check = per_check_rates(records, n_f);
    let failures = subject_rates(records, n_f);

    let targets = target_margins(h, records);
    let cycle_s = quantiles(records.iter().filter_map(|r| r.cycle_mean_s).collect());

    let sensitivities = sensitivities(h, records, &fail);
    let most = sensitivities.first().cloned();
    let advice = advice(h, records, &fail, most.as_ref(), &targets, p);
    let outcome = if p >= h.thresholds.pass_probability_min {
        Outcome::Pass
    } else {
        Outcome::Fail
    };
    ToleranceReport {
        cell: h.cell.clone(),
        source: h.source.clone(),
        outcome,
        tolerance: ToleranceSummary {
            samples: n,
            passed,
            pass_probability: p,
            ci95: wilson(passed, n, Z95),
            pass_probability_min: h.thresholds.pass_probability_min,
            seed: h.seed,
            position_sigma_m: h.position_m,
            angle_sigma_rad: h.angle_rad,
            nominal_pass: h.nominal_pass,
            per_check,
            failures,
            targets,
            cycle_s,
            most_sensitive: most.map(|m| m.0),
            sensitivities: sensitivities.into_iter().map(|s| s.0).collect(),
            advice,
            parts: h.parts.clone(),
        },
    }
}

/// Per check, how often it failed; an `error` row when some samples could not be
/// verified.
fn per_check_rates(records: &[SampleRecord], n_f: f64) -> Vec<CheckRate> {
    let mut per_check: Vec<CheckRate> = CHECKS
        .iter()
        .map(|c| {
            let k = records
                .iter()
                .filter(|r| r.failed.iter().any(|f| f.check == *c))
                .count() as u64;
            CheckRate {
                check: (*c).into(),
                failures: k,
                fail_probability: k as f64 / n_f,
            }
        })
        .collect();
    let errors = records
        .iter()
        .filter(|r| r.failed.iter().any(|f| f.check == "error"))
        .count() as u64;
    if errors > 0 {
        per_check.push(CheckRate {
            check: "error".into(),
            failures: errors,
            fail_probability: errors as f64 / n_f,
        });
    }
    per_check
}

/// The most frequent failing (check, subject) pairs, each counted once per sample.
fn subject_rates(records: &[SampleRecord], n_f: f64) -> Vec<SubjectRate> {
    let mut by_subject: BTreeMap<(String, String), u64> = BTreeMap::new();
    for r in records {
        let mut seen: Vec<(&str, &str)> = Vec::new();
        for f in &r.failed {
            if !seen.contains(&(f.check.as_str(), f.subject.as_str())) {
                seen.push((&f.check, &f.subject));
                *by_subject
                    .entry((f.check.clone(), f.subject.clone()))
                    .or_default() += 1;
            }
        }
    }
    let mut failures: Vec<SubjectRate> = by_subject
        .into_iter()
        .map(|((check, subject), k)| SubjectRate {
            check,
            subject,
            failures: k,
            fail_probability: k as f64 / n_f,
        })
        .collect();
    failures.sort_by_key(|f| std::cmp::Reverse(f.failures));
    failures.truncate(TOP_FAILURES);
    failures
}

/// Per target and margin, the 5 % quantile, the median and the share below threshold.
fn target_margins(h: &RunHeader, records: &[SampleRecord]) -> Vec<TargetMargins> {
    h.targets
        .iter()
        .enumerate()
        .map(|(k, id)| TargetMargins {
            id: id.clone(),
            margins: MarginKind::ALL
                .into_iter()
                .enumerate()
                .map(|(m, kind)| {
                    let mut v: Vec<f64> = records
                        .iter()
                        .filter_map(|r| r.margins.get(k).and_then(|row| row[m]))
                        .collect();
                    v.sort_by(f64::total_cmp);
                    let threshold = kind.threshold(&h.thresholds);
                    MarginStats {
                        key: kind,
                        threshold,
                        p5: quantile_sorted(&v, 0.05),
                        median: quantile_sorted(&v, 0.5),
                        below_threshold: threshold
                            .filter(|_| !v.is_empty())
                            .map(|t| v.iter().filter(|x| **x < t).count() as f64 / v.len() as f64),
                    }
                })
                .collect(),
        })
        .collect()
}

/// Per part, the displacement component most correlated with failure (with the part's
/// and the component's index), the strongest first.
fn sensitivities(
    h: &RunHeader,
    records: &[SampleRecord],
    fail: &[bool],
) -> Vec<(Sensitivity, usize, usize)> {
    let mut sensitivities: Vec<(Sensitivity, usize, usize)> = Vec::new();
    for (k, part) in h.parts.iter().enumerate() {
        let names = components(&part.key);
        let mut best: Option<(f64, usize)> = None;
        for c in 0..4 {
            let x: Vec<f64> = records
                .iter()
                .map(|r| {
                    let d = r.offsets[k];
                    if c < 3 { d[c] } else { d[0].hypot(d[1]) }
                })
                .collect();
            if let Some(r) = point_biserial(&x, fail)
                && best.is_none_or(|b| r.abs() > b.0.abs())
            {
                best = Some((r, c));
            }
        }
        if let Some((r, c)) = best {
            sensitivities.push((
                Sensitivity {
                    part: part.key.clone(),
                    name: part.name.clone(),
                    component: if c < 3 { names[c] } else { "distance" }.into(),
                    correlation: r,
                },
                k,
                c,
            ));
        }
    }
    sensitivities.sort_by(|a, b| b.0.correlation.abs().total_cmp(&a.0.correlation.abs()));
    sensitivities
}

/// Words for a floor-plane direction `u` at `anchor`: `toward the robot`, `away from the
/// robot`, or `along (+0.71, −0.71)`.
fn direction_words(h: &RunHeader, anchor: [f64; 2], u: [f64; 2]) -> String {
    let to = [h.robot_xy_m[0] - anchor[0], h.robot_xy_m[1] - anchor[1]];
    let n = to[0].hypot(to[1]);
    if n > 1e-9 {
        let c = (u[0] * to[0] + u[1] * to[1]) / n;
        if c > 0.9 {
            return "toward the robot".into();
        }
        if c < -0.9 {
            return "away from the robot".into();
        }
    }
    format!("along ({:+.2}, {:+.2})", u[0], u[1])
}

/// The advice when every sample passed, naming the tightest margin relative to its
/// threshold at the 5th percentile.
fn all_passed_advice(targets: &[TargetMargins]) -> String {
    // The tightest margin relative to its threshold, at the 5th percentile.
    let mut tight: Option<(f64, String)> = None;
    for t in targets {
        for m in &t.margins {
            if let (Some(p5), Some(th)) = (m.p5, m.threshold) {
                let slack = p5 - th;
                let rel = if th > 0.0 { slack / th } else { slack };
                if tight.as_ref().is_none_or(|x| rel < x.0) {
                    tight = Some((
                        rel,
                        format!(
                            "{} {} {p5:.4} against {th:.4} at the 5th percentile",
                            t.id, m.key
                        ),
                    ));
                }
            }
        }
    }
    format!(
        "every sample passed: the layout tolerates these installation errors (tightest margin: {})",
        tight.map_or_else(|| "none computed".into(), |t| t.1)
    )
}

fn advice(
    h: &RunHeader,
    records: &[SampleRecord],
    fail: &[bool],
    most: Option<&(Sensitivity, usize, usize)>,
    targets: &[TargetMargins],
    p: f64,
) -> String {
    let n_fail = fail.iter().filter(|f| **f).count();
    if n_fail == 0 {
        return all_passed_advice(targets);
    }
    if !h.nominal_pass {
        return "the cell fails as drawn: fix the layout first (`celldesign verify` without --tolerance), then certify its tolerance".into();
    }
    let Some((s, k, c)) = most else {
        return format!("{n_fail} samples failed, and no part's displacement explains it");
    };
    let part = &h.parts[*k];
    let k = *k;
    if part.key == "tcp" || *c == 2 {
        let (what, unit, scale, sigma) = if part.key == "tcp" {
            ("the TCP offset", "mm", 1e3, part.sigma_position_m)
        } else {
            ("the yaw of", "°", 1f64.to_degrees(), part.sigma_yaw_rad)
        };
        let x: Vec<f64> = records
            .iter()
            .map(|r| {
                let d = r.offsets[k];
                if part.key == "tcp" {
                    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
                } else {
                    d[2].abs()
                }
            })
            .collect();
        let t = split(&x, fail).unwrap_or(0.0).max(0.0);
        let subject = if part.key == "tcp" {
            what.to_string()
        } else {
            format!("{what} {}", part.name)
        };
        return format!(
            "{} is the most sensitive (r = {:.2}): keep {subject} within {:.1} {unit} of the drawing (failures start there; 3σ = {:.1} {unit}), or add margin where it binds",
            part.name,
            s.correlation,
            t * scale,
            3.0 * sigma * scale
        );
    }
    // Position: the direction in which displacing the part makes failure likelier.
    let xs: Vec<f64> = records.iter().map(|r| r.offsets[k][0]).collect();
    let ys: Vec<f64> = records.iter().map(|r| r.offsets[k][1]).collect();
    let rx = point_biserial(&xs, fail).unwrap_or(0.0);
    let ry = point_biserial(&ys, fail).unwrap_or(0.0);
    let sigma = part.sigma_position_m;
    if *c == 3 || rx.hypot(ry) < 1e-9 {
        let d: Vec<f64> = records
            .iter()
            .map(|r| r.offsets[k][0].hypot(r.offsets[k][1]))
            .collect();
        let t = split(&d, fail).unwrap_or(0.0).max(0.0);
        return format!(
            "{} is the most sensitive (r = {:.2}): keep it within {:.0} mm of its drawn position in any direction (3σ = {:.0} mm), or give it more room",
            part.name,
            s.correlation,
            t * 1e3,
            3.0 * sigma * 1e3
        );
    }
    let norm = rx.hypot(ry);
    let u = [rx / norm, ry / norm];
    let proj: Vec<f64> = records
        .iter()
        .map(|r| r.offsets[k][0] * u[0] + r.offsets[k][1] * u[1])
        .collect();
    let t = split(&proj, fail).unwrap_or(0.0);
    // Moving it by 3σ·√2 − t against u keeps a 3σ error (per axis) on the passing side.
    let shift_m = ((3.0 * sigma * std::f64::consts::SQRT_2 - t) * 1e3).ceil() / 1e3;
    let toward = direction_words(h, part.anchor_xy_m, u);
    let away = direction_words(h, part.anchor_xy_m, [-u[0], -u[1]]);
    let keep = if t > 0.0 {
        format!(
            "keep {} within {:.0} mm ({toward}) of its drawn position",
            part.name,
            t * 1e3
        )
    } else {
        format!("{} fails already when off by a few mm {toward}", part.name)
    };
    let p_words = if p < h.thresholds.pass_probability_min {
        "below the requirement"
    } else {
        "within the requirement"
    };
    format!(
        "{keep}, or move it {:.1} cm {away} (pass probability {p:.3}, {p_words}; r = {:.2})",
        shift_m.max(0.001) * 100.0,
        s.correlation
    )
}

impl ToleranceReport {
    /// `PASS: pass probability 0.995 ≥ 0.990 (95 % CI 0.99–1.00)`.
    pub fn requirement_line(&self) -> String {
        let t = &self.tolerance;
        format!(
            "{}: pass probability {:.4} {} {:.3} required (95 % CI {:.4}–{:.4}, {} of {} samples passed)",
            self.outcome.label(),
            t.pass_probability,
            if self.outcome == Outcome::Pass {
                "≥"
            } else {
                "<"
            },
            t.pass_probability_min,
            t.ci95[0],
            t.ci95[1],
            t.passed,
            t.samples
        )
    }

    /// The text report.
    pub fn text(&self) -> String {
        let t = &self.tolerance;
        let mut s = format!(
            "tolerance {} ({}): {} samples, seed {}, σ {:.1} mm and {:.2}° per part (TCP {:.1} mm), truncated at 3σ\n",
            self.cell,
            self.source,
            t.samples,
            t.seed,
            t.position_sigma_m * 1e3,
            t.angle_sigma_rad.to_degrees(),
            t.parts
                .iter()
                .find(|p| p.key == "tcp")
                .map_or(0.0, |p| p.sigma_position_m * 1e3)
        );
        let overrides: Vec<String> = t
            .parts
            .iter()
            .filter(|p| {
                p.key != "tcp"
                    && (p.sigma_position_m != t.position_sigma_m
                        || p.sigma_yaw_rad != t.angle_sigma_rad)
            })
            .map(|p| {
                format!(
                    "{} {:.1} mm / {:.2}°",
                    p.key,
                    p.sigma_position_m * 1e3,
                    p.sigma_yaw_rad.to_degrees()
                )
            })
            .collect();
        if !overrides.is_empty() {
            s += &format!("  [tolerance] {}\n", overrides.join(", "));
        }
        s += &format!(
            "  nominal    {}\n",
            if t.nominal_pass {
                "PASS (the drawn layout passes every static check)"
            } else {
                "FAIL (the drawn layout fails a static check)"
            }
        );
        s += &format!(
            "  pass       {} of {}: P = {:.4}, 95 % CI [{:.4}, {:.4}]\n",
            t.passed, t.samples, t.pass_probability, t.ci95[0], t.ci95[1]
        );
        let checks: Vec<String> = t
            .per_check
            .iter()
            .map(|c| format!("{} {:.4}", c.check, c.fail_probability))
            .collect();
        s += &format!("  P(fail)    {}\n", checks.join(", "));
        for f in &t.failures {
            s += &format!("    {:.4}  {} {}\n", f.fail_probability, f.check, f.subject);
        }
        s += "  margins    p5 / median over the samples (threshold)\n";
        for tm in &t.targets {
            let mut cols = Vec::new();
            for m in &tm.margins {
                // The margins held to a threshold; the shoulder distance is part of
                // `singularity`.
                if m.threshold.is_none() {
                    continue;
                }
                if let (Some(p5), Some(med)) = (m.p5, m.median) {
                    let ((p5, unit), (med, _)) = (m.key.shown(p5), m.key.shown(med));
                    cols.push(format!("{} {p5:.3}/{med:.3}{unit}", m.key.short()));
                }
            }
            s += &format!("    {:<20} {}\n", tm.id, cols.join("  "));
        }
        if let Some(c) = &t.cycle_s {
            s += &format!(
                "  cycle      mean cycle p5 {:.2} s, median {:.2} s, p95 {:.2} s\n",
                c.p5, c.median, c.p95
            );
        }
        match &t.most_sensitive {
            Some(m) => {
                let rest: Vec<String> = t
                    .sensitivities
                    .iter()
                    .skip(1)
                    .take(3)
                    .map(|x| format!("{} {} {:+.2}", x.part, x.component, x.correlation))
                    .collect();
                s += &format!(
                    "  sensitive  {} ({} displacement, r = {:+.2}); next: {}\n",
                    m.name,
                    m.component,
                    m.correlation,
                    rest.join(", ")
                );
            }
            None => s += "  sensitive  none (no sample failed, or every sample failed)\n",
        }
        s += &format!("  advice     {}\n", t.advice);
        s += &format!("  result     {}\n", self.requirement_line());
        s
    }
}
