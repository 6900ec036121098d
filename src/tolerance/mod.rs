//! `verify --tolerance`: will the cell still pass as installed?
//!
//! A Monte-Carlo run over installation errors. Sample `i` displaces every part of the
//! cell ([`Part`]: the robot base, the TCP offset, the conveyor with its pick point, the
//! camera with its mount, each bin, each obstacle) by a random planar offset and yaw
//! ([`perturb`] documents the distributions and pivots) and runs every static check on
//! the displaced cell: [`crate::verify::evaluate`] with nothing left out, i.e. what
//! `verify --no-sim` runs (layout, seeds, reach, margins, branch, motions, cycle,
//! part, camera). A sample's release check stacks each bin's parts over the drawn
//! cell's release cells ([`RunHeader::release_cells`]), in the bin's displaced frame:
//! the cells the controller's corrected moves reach are computed once, not per sample.
//!
//! The run is a pure function of (cell, seed, i) per sample: [`run_samples`] evaluates
//! any subset of indices (a shard, `i ≡ I mod N`) in parallel and returns the records in
//! index order; [`summarize`] turns the complete set into a [`ToleranceReport`], so
//! shards merged ([`merge`]) give exactly the report of one unsharded run.
//!
//! ## What the report says ([`ToleranceSummary`])
//! - the probability that every check passes, with the Wilson 95 % interval;
//! - per check kind and per failing finding (`check`, `subject`), the failure rate;
//! - per target and margin, the 5th percentile and the median over the samples;
//! - the most sensitive part: the one whose displacement (signed x, y, yaw, or planar
//!   distance) has the largest point-biserial correlation with failure, and one sentence
//!   of advice from the threshold that best splits passing from failing samples along
//!   that displacement;
//! - against `thresholds.pass_probability_min` (default 0.99): the point estimate below
//!   it fails the requirement (exit 1).
//!
//! ## JSON (`verify --tolerance … --format json`), `schema = "celldesign.tolerance/1"`
//! The serde form of [`ToleranceRun`]: `{ schema, outcome, cells: [ToleranceReport] }`,
//! each report `{ cell, source, outcome, tolerance: { samples, passed, pass_probability,
//! ci95: [lo, hi], pass_probability_min, per_check: [{check, failures,
//! fail_probability}], failures: [...], targets: [{id, margins: [{key, threshold, p5,
//! median, below_threshold}]}], cycle_s, most_sensitive, sensitivities, advice, parts }}`.
//!
//! ## Shard files (`--shard I/N`), `schema = "celldesign.tolerance-shard/1"`
//! JSON lines: the first line is the [`RunHeader`], every further line one
//! [`SampleRecord`].

use std::sync::Arc;

mod perturb;
mod report;
mod stats;

pub use perturb::{Part, PartInfo, displace, draw, planar_motion};
pub use report::{
    CheckRate, MarginStats, Quantiles, Sensitivity, SubjectRate, TargetMargins, ToleranceReport,
    ToleranceRun, ToleranceSummary,
};
pub use stats::{Z95, point_biserial, quantile_sorted, split, wilson};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::model::{Cell, Thresholds};
use crate::motion::TargetId;
use crate::verify::{
    BinCells, MarginKind, Outcome, ReleaseCells, VerifyError, evaluate, evaluate_with,
};

/// The schema of a shard file's header line.
pub const SHARD_SCHEMA: &str = "celldesign.tolerance-shard/1";
/// The schema of the tolerance report.
pub const SCHEMA: &str = "celldesign.tolerance/1";

/// Why a tolerance run cannot be done.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ToleranceError {
    /// `--samples 0`.
    #[error("the number of samples must be at least 1, got 0")]
    ZeroSamples,
    /// A σ that is negative, not finite or beyond its bound.
    #[error("{what} must be a finite, non-negative number up to {max}, got {value}")]
    BadSigma {
        /// Which value.
        what: &'static str,
        /// The value given.
        value: f64,
        /// The largest σ allowed, with its unit.
        max: &'static str,
    },
    /// `--shard I/N` with `I ≥ N` or `N = 0`.
    #[error("shard {index}/{count}: the index must be in 0..{count} and the count at least 1")]
    BadShard {
        /// I.
        index: u64,
        /// N.
        count: u64,
    },
    /// Shard files that do not belong to one run.
    #[error("the shards are not from one run: {0}")]
    Mismatch(String),
    /// A sample no shard contains.
    #[error("sample {index} of {samples} is in none of the shard files")]
    Missing {
        /// Its index.
        index: u64,
        /// The run's sample count.
        samples: u64,
    },
    /// A sample in two shard files.
    #[error("sample {0} is in more than one shard file")]
    Duplicate(u64),
    /// A shard file whose header or records do not fit together (edited or from
    /// another version).
    #[error("{0}")]
    Malformed(String),
    /// The nominal cell cannot be evaluated.
    #[error(transparent)]
    Verify(#[from] VerifyError),
}

/// How a tolerance run samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToleranceOptions {
    /// σ of every part's planar offset per axis (m), unless `[tolerance]` says otherwise.
    pub position_m: f64,
    /// σ of every part's yaw (rad), unless `[tolerance]` says otherwise.
    pub angle_rad: f64,
    /// Samples in the whole run.
    pub samples: u64,
    /// The run's seed.
    pub seed: u64,
}

/// Which samples a shard evaluates: indices `i` with `i mod count == index`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// I (0-based).
    pub index: u64,
    /// N.
    pub count: u64,
}

impl Shard {
    /// Checks `index < count`.
    pub fn new(index: u64, count: u64) -> Result<Self, ToleranceError> {
        if count == 0 || index >= count {
            return Err(ToleranceError::BadShard { index, count });
        }
        Ok(Self { index, count })
    }
}

/// Everything a summary needs besides the samples; the first line of a shard file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunHeader {
    /// [`SHARD_SCHEMA`].
    pub schema: String,
    /// Cell name.
    pub cell: String,
    /// The file, or `<built-in default cell>`.
    pub source: String,
    /// FNV-1a hash of the validated cell (without its file path): shards of one run
    /// agree on it.
    pub fingerprint: String,
    /// The run's seed.
    pub seed: u64,
    /// Samples in the whole run.
    pub samples: u64,
    /// σ of the position given on the command line (m).
    pub position_m: f64,
    /// σ of the yaw given on the command line (rad).
    pub angle_rad: f64,
    /// The shard this file holds (`None`: every sample).
    pub shard: Option<Shard>,
    /// The parts, in draw order, with their σ.
    pub parts: Vec<PartInfo>,
    /// The robot base in the floor plane (m), for "toward the robot".
    pub robot_xy_m: [f64; 2],
    /// The targets, in report order: [`SampleRecord::margins`] follows it.
    pub targets: Vec<TargetId>,
    /// The cell's thresholds.
    pub thresholds: Thresholds,
    /// Whether the drawn (undisplaced) cell passes every static check.
    pub nominal_pass: bool,
    /// The drawn cell's release cells ([`crate::sim::release_cells`]), which every
    /// sample's release check stacks its bins' parts over
    /// ([`ReleaseCells::Given`]): not in a shard file, each shard's process computes
    /// them with its header.
    #[serde(skip)]
    pub release_cells: Option<Arc<BinCells>>,
}

/// One failed finding of a sample.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FailedCheck {
    /// The check kind (`reach`, `margins`, …; `error` when the sample could not be
    /// evaluated).
    pub check: String,
    /// The finding's subject.
    pub subject: String,
}

/// One sample's result: a line of a shard file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SampleRecord {
    /// The sample index.
    pub index: u64,
    /// Every static check passed.
    pub pass: bool,
    /// The failed findings.
    pub failed: Vec<FailedCheck>,
    /// Per part (header order): `[dx_m, dy_m, yaw_rad]` (TCP: `[dx_m, dy_m, dz_m]`).
    pub offsets: Vec<[f64; 3]>,
    /// Per target (header order), per margin of [`MarginKind::ALL`]: the target's worst
    /// margin, `null` when not computed.
    pub margins: Vec<Vec<Option<f64>>>,
    /// Mean cycle time over the producer's colours (s), when every cycle was timed.
    pub cycle_mean_s: Option<f64>,
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The bounds of a σ, defined with the cell model the loader validates against.
pub use crate::model::{MAX_ANGLE_SIGMA_RAD, MAX_POSITION_SIGMA_M};

fn check_sigma(
    what: &'static str,
    value: f64,
    max_value: f64,
    max: &'static str,
) -> Result<(), ToleranceError> {
    if value.is_finite() && value >= 0.0 && value <= max_value * (1.0 + 1e-12) {
        Ok(())
    } else {
        Err(ToleranceError::BadSigma { what, value, max })
    }
}

impl ToleranceOptions {
    /// Checks the sample count (at least 1) and the σ (finite, non-negative, at most
    /// [`MAX_POSITION_SIGMA_M`] and [`MAX_ANGLE_SIGMA_RAD`]).
    pub fn validate(&self) -> Result<(), ToleranceError> {
        if self.samples == 0 {
            return Err(ToleranceError::ZeroSamples);
        }
        check_sigma(
            "the position tolerance",
            self.position_m,
            MAX_POSITION_SIGMA_M,
            "1 m",
        )?;
        check_sigma(
            "the angle tolerance",
            self.angle_rad,
            MAX_ANGLE_SIGMA_RAD,
            "π rad (180°)",
        )
    }
}

impl RunHeader {
    /// Why `other` is not a shard of the same run as `self`, or `None` when it is.
    /// Shards may run in different checkouts: the cell is identified by its
    /// fingerprint, not by its path.
    pub fn differs_from(&self, other: &RunHeader) -> Option<String> {
        let mut a = self.clone();
        a.shard = None;
        let mut b = other.clone();
        b.shard = None;
        b.source.clone_from(&a.source);
        if a == b {
            return None;
        }
        let what = if b.fingerprint != a.fingerprint {
            "different cells"
        } else if b.seed != a.seed {
            "different seeds"
        } else if b.samples != a.samples {
            "different sample counts"
        } else {
            "different tolerances or sources"
        };
        Some(format!(
            "{what} (`{}` seed {} samples {} vs `{}` seed {} samples {})",
            self.source, self.seed, self.samples, other.source, other.seed, other.samples
        ))
    }

    /// Checks what a summary relies on in a header read from a shard file: a sample
    /// count of at least 1, a shard `I < N`, σ within their bounds, a requirement in
    /// 0 … 1.
    pub fn validate(&self) -> Result<(), ToleranceError> {
        if self.samples == 0 {
            return Err(ToleranceError::Malformed(
                "the header's sample count is 0 (at least 1)".into(),
            ));
        }
        if let Some(s) = self.shard {
            Shard::new(s.index, s.count)?;
        }
        ToleranceOptions {
            position_m: self.position_m,
            angle_rad: self.angle_rad,
            samples: self.samples,
            seed: self.seed,
        }
        .validate()?;
        for p in &self.parts {
            check_sigma(
                "a part's position σ",
                p.sigma_position_m,
                MAX_POSITION_SIGMA_M,
                "1 m",
            )?;
            check_sigma(
                "a part's angle σ",
                p.sigma_yaw_rad,
                MAX_ANGLE_SIGMA_RAD,
                "π rad (180°)",
            )?;
        }
        let p_min = self.thresholds.pass_probability_min;
        if !(0.0..=1.0).contains(&p_min) {
            return Err(ToleranceError::Malformed(format!(
                "the header's pass_probability_min {p_min} is not in 0 … 1"
            )));
        }
        Ok(())
    }

    /// Checks that `r` is a record of this run (and of this header's shard): its index
    /// in `0..samples` (and ≡ I mod N), one offset per part within 3σ, one margin row
    /// per target with one entry per margin, finite numbers.
    pub fn check_record(&self, r: &SampleRecord) -> Result<(), ToleranceError> {
        let bad = |what: String| Err(ToleranceError::Malformed(what));
        if r.index >= self.samples {
            return bad(format!(
                "sample {} is beyond the run's {} samples",
                r.index, self.samples
            ));
        }
        if let Some(s) = self.shard
            && r.index % s.count != s.index
        {
            return bad(format!(
                "sample {} is not in shard {}/{} (i ≡ {} mod {})",
                r.index, s.index, s.count, s.index, s.count
            ));
        }
        if r.offsets.len() != self.parts.len() {
            return bad(format!(
                "sample {} has {} part offsets, the header lists {} parts",
                r.index,
                r.offsets.len(),
                self.parts.len()
            ));
        }
        for (p, d) in self.parts.iter().zip(&r.offsets) {
            // The TCP's third component is a position (σ the position's); the others' a yaw.
            let third = if p.key == "tcp" {
                p.sigma_position_m
            } else {
                p.sigma_yaw_rad
            };
            for (x, s) in d
                .iter()
                .zip([p.sigma_position_m, p.sigma_position_m, third])
            {
                if !(x.is_finite() && x.abs() <= 3.0 * s * (1.0 + 1e-9)) {
                    return bad(format!(
                        "sample {}: offset {x} of {} is beyond 3σ ({})",
                        r.index,
                        p.key,
                        3.0 * s
                    ));
                }
            }
        }
        if r.margins.len() != self.targets.len()
            || r.margins
                .iter()
                .any(|row| row.len() != MarginKind::ALL.len())
        {
            return bad(format!(
                "sample {} has margins for {} targets, the header lists {} targets of {} margins each",
                r.index,
                r.margins.len(),
                self.targets.len(),
                MarginKind::ALL.len()
            ));
        }
        let finite = |x: &Option<f64>| x.is_none_or(f64::is_finite);
        if !r.margins.iter().flatten().all(finite) || !finite(&r.cycle_mean_s) {
            return bad(format!(
                "sample {}: a margin or cycle time is not finite",
                r.index
            ));
        }
        if r.cycle_mean_s.is_some_and(|c| c < 0.0) {
            return bad(format!("sample {}: a negative cycle time", r.index));
        }
        Ok(())
    }
}

/// Every part of `cell` with its σ for a run with `opts`, in draw order.
pub fn part_infos(cell: &Cell, opts: &ToleranceOptions) -> Vec<PartInfo> {
    Part::all(cell)
        .into_iter()
        .map(|p| {
            let (s_pos, s_yaw) = p.sigma(cell, opts.position_m, opts.angle_rad);
            PartInfo {
                key: p.key(cell),
                name: p.noun(cell),
                sigma_position_m: s_pos,
                sigma_yaw_rad: s_yaw,
                anchor_xy_m: p.anchor_xy(cell),
            }
        })
        .collect()
}

/// Sample `index` of a run with `seed`: the offsets drawn for `parts` (in
/// [`Part::all`] order, with their σ) and the cell displaced by them.
pub fn sample_cell(
    cell: &Cell,
    parts: &[PartInfo],
    seed: u64,
    index: u64,
) -> (Cell, Vec<[f64; 3]>) {
    let all = Part::all(cell);
    let tcp = all.iter().position(|p| *p == Part::Tcp);
    let offsets = draw(seed, index, parts, tcp);
    let mut c = cell.clone();
    for (p, d) in all.iter().zip(&offsets) {
        displace(&mut c, *p, *d);
    }
    (c, offsets)
}

/// The run's header: the parts and their σ, the targets, the nominal verdict.
pub fn header(
    cell: &Cell,
    source: &str,
    opts: &ToleranceOptions,
    shard: Option<Shard>,
) -> Result<RunHeader, ToleranceError> {
    opts.validate()?;
    let nominal = evaluate(cell, false)?;
    let parts = part_infos(cell, opts);
    let mut anonymous = cell.clone();
    anonymous.source = None;
    let base = cell.robot.world_from_base.translation.vector;
    Ok(RunHeader {
        schema: SHARD_SCHEMA.into(),
        cell: cell.name.clone(),
        source: source.into(),
        fingerprint: format!("{:016x}", fnv1a(format!("{anonymous:?}").as_bytes())),
        seed: opts.seed,
        samples: opts.samples,
        position_m: opts.position_m,
        angle_rad: opts.angle_rad,
        shard,
        parts,
        robot_xy_m: [base.x, base.y],
        targets: nominal.targets.iter().map(|t| t.id.clone()).collect(),
        thresholds: cell.thresholds.clone(),
        nominal_pass: nominal.findings.iter().all(|f| f.outcome != Outcome::Fail),
        release_cells: nominal.release_cells,
    })
}

/// Evaluates one sample.
pub fn run_sample(cell: &Cell, header: &RunHeader, index: u64) -> SampleRecord {
    let (c, offsets) = sample_cell(cell, &header.parts, header.seed, index);
    let mut rec = SampleRecord {
        index,
        pass: false,
        failed: Vec::new(),
        offsets,
        margins: vec![vec![None; MarginKind::ALL.len()]; header.targets.len()],
        cycle_mean_s: None,
    };
    match evaluate_with(&c, ReleaseCells::from(header.release_cells.clone())) {
        Ok(ev) => {
            rec.failed = ev
                .findings
                .iter()
                .filter(|f| f.outcome == Outcome::Fail)
                .map(|f| FailedCheck {
                    check: f.check.name().into(),
                    subject: f.subject.to_string(),
                })
                .collect();
            rec.pass = rec.failed.is_empty();
            for (k, id) in header.targets.iter().enumerate() {
                if let Some(row) = ev.targets.iter().find(|t| &t.id == id) {
                    for (m, kind) in MarginKind::ALL.into_iter().enumerate() {
                        rec.margins[k][m] = kind.value(&row.margins);
                    }
                }
            }
            if ev.throughput_bound_per_min.is_some() && !ev.cycles.is_empty() {
                rec.cycle_mean_s =
                    Some(ev.cycles.iter().map(|c| c.cycle_s).sum::<f64>() / ev.cycles.len() as f64);
            }
        }
        Err(e) => rec.failed.push(FailedCheck {
            check: "error".into(),
            subject: e.to_string(),
        }),
    }
    rec
}

/// Evaluates the samples of `shard` (every sample for `None`) in parallel; the records
/// come back in index order.
pub fn run_samples(cell: &Cell, header: &RunHeader, shard: Option<Shard>) -> Vec<SampleRecord> {
    let indices: Vec<u64> = match shard {
        Some(s) => (s.index..header.samples)
            .step_by(s.count as usize)
            .collect(),
        None => (0..header.samples).collect(),
    };
    indices
        .into_par_iter()
        .map(|i| run_sample(cell, header, i))
        .collect()
}

/// A whole run on one machine: header, samples, summary.
pub fn run(
    cell: &Cell,
    source: &str,
    opts: &ToleranceOptions,
) -> Result<ToleranceReport, ToleranceError> {
    let h = header(cell, source, opts, None)?;
    let records = run_samples(cell, &h, None);
    summarize(&h, records)
}

/// Combines shard files (each a header and its records) into the report of the whole
/// run. Every sample `0..samples` must be present exactly once.
pub fn merge(
    shards: Vec<(RunHeader, Vec<SampleRecord>)>,
) -> Result<ToleranceReport, ToleranceError> {
    let Some((first, _)) = shards.first() else {
        return Err(ToleranceError::Mismatch("no shard files given".into()));
    };
    let mut header = first.clone();
    header.shard = None;
    let mut all = Vec::new();
    for (h, recs) in shards {
        if let Some(why) = header.differs_from(&h) {
            return Err(ToleranceError::Mismatch(why));
        }
        all.extend(recs);
    }
    summarize(&header, all)
}

/// `h` with no shard: a merged run's header takes records of every shard.
fn header_without_shard(h: &RunHeader) -> std::borrow::Cow<'_, RunHeader> {
    if h.shard.is_none() {
        std::borrow::Cow::Borrowed(h)
    } else {
        let mut c = h.clone();
        c.shard = None;
        std::borrow::Cow::Owned(c)
    }
}

/// The report from a complete set of records (any order; duplicates and gaps are errors).
pub fn summarize(
    header: &RunHeader,
    mut records: Vec<SampleRecord>,
) -> Result<ToleranceReport, ToleranceError> {
    header.validate()?;
    let whole = header_without_shard(header);
    for r in &records {
        whole.check_record(r)?;
    }
    records.sort_by_key(|r| r.index);
    for (k, r) in records.iter().enumerate() {
        if r.index < k as u64 {
            return Err(ToleranceError::Duplicate(r.index));
        }
        if r.index > k as u64 || r.index >= header.samples {
            return Err(ToleranceError::Missing {
                index: (k as u64).min(header.samples),
                samples: header.samples,
            });
        }
    }
    if (records.len() as u64) < header.samples {
        return Err(ToleranceError::Missing {
            index: records.len() as u64,
            samples: header.samples,
        });
    }
    Ok(report::summarize(header, &records))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_indices() {
        let cell = crate::spec::default_cell();
        let opts = ToleranceOptions {
            position_m: 0.005,
            angle_rad: 0.01,
            samples: 10,
            seed: 3,
        };
        let h = header(&cell, "x", &opts, None).unwrap();
        let mut idx: Vec<u64> = (0..3)
            .flat_map(|i| {
                let s = Shard::new(i, 3).unwrap();
                (s.index..h.samples).step_by(3).collect::<Vec<_>>()
            })
            .collect();
        idx.sort_unstable();
        assert_eq!(idx, (0..10).collect::<Vec<_>>());
        assert!(Shard::new(3, 3).is_err());
        assert!(matches!(
            header(&cell, "x", &ToleranceOptions { samples: 0, ..opts }, None),
            Err(ToleranceError::ZeroSamples)
        ));
    }
}
