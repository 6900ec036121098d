//! Findings: one checked statement about the cell, with its outcome, the binding
//! constraint when it fails, and a suggested fix.

use serde::{Deserialize, Serialize};

use crate::collision::BodyKind;
use crate::motion::{BlendId, MoveId, TargetId};

/// The outcome of one check. Ordered from best to worst for [`Outcome::worst`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// The check passed.
    Pass,
    /// The check ran and did not run to a verdict (e.g. `--no-sim`): not a pass, not a
    /// failure.
    Skipped,
    /// Worth knowing, not a failure.
    Warn,
    /// The check failed: exit 1.
    Fail,
}

impl Outcome {
    /// The worse of two outcomes.
    pub fn worst(self, other: Outcome) -> Outcome {
        self.max(other)
    }

    /// Short upper-case label for tables: `PASS`, `SKIP`, `WARN`, `FAIL`.
    pub fn label(self) -> &'static str {
        match self {
            Self::Pass => "PASS",
            Self::Skipped => "SKIP",
            Self::Warn => "WARN",
            Self::Fail => "FAIL",
        }
    }
}

/// Which check a finding belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CheckKind {
    /// Fixtures do not overlap each other or the robot base.
    Layout,
    /// A target has an IK solution inside the joint limits and free of collision.
    Reach,
    /// A target's margins meet the cell's thresholds.
    Margins,
    /// A cell-given IK seed leads the numeric IK to the right branch.
    Seed,
    /// One IK branch serves pick and every drop without a flip or reconfiguration.
    Branch,
    /// A move of the cycle is collision-free along its whole path.
    Motion,
    /// The cycle time allows the required throughput.
    Cycle,
    /// The camera sees the pick point: inside its field of view, not hidden.
    Camera,
    /// The gripper takes the part (vacuum seal, RG2 opening) and holds it through the
    /// certified motion.
    Grasp,
    /// The part let go at a bin's drop pose clears its floor and walls.
    Release,
    /// The payload and every joint's torque along the certified trajectories are within
    /// the arm's ratings.
    Torque,
    /// Certification by simulation.
    Simulation,
    /// No margin got worse than in the baseline report.
    Baseline,
}

impl CheckKind {
    /// The name used in JSON and JUnit.
    pub fn name(self) -> &'static str {
        match self {
            Self::Layout => "layout",
            Self::Reach => "reach",
            Self::Margins => "margins",
            Self::Seed => "seed",
            Self::Branch => "branch",
            Self::Motion => "motion",
            Self::Cycle => "cycle",
            Self::Camera => "camera",
            Self::Grasp => "grasp",
            Self::Release => "release",
            Self::Torque => "torque",
            Self::Simulation => "simulation",
            Self::Baseline => "baseline",
        }
    }
}

/// What a finding is about. Text form (JSON `subject`): a target id (`bin:red/drop`),
/// a move (`pick -> bin:red/approach`), a blend, `seed '<name>'`, a fixture pair
/// (`bin:red / conveyor`), `fixtures`, `cycle`, `throughput`, `camera/…`,
/// `certification`, `baseline` or `<what>: <margin>` for a baseline margin.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Subject {
    /// Every fixture of the layout (the layout passed).
    Fixtures,
    /// Two cell bodies that overlap.
    Overlap(BodyKind, BodyKind),
    /// A cell body that overlaps the robot's base column.
    BaseOverlap(BodyKind),
    /// The robot's mounting: the closest robot–cell pair no configuration changes (or
    /// hardly, at home).
    RobotMounting,
    /// A target of the cycle.
    Target(TargetId),
    /// An IK seed of `targets.seeds`, by name.
    Seed(String),
    /// The cycle's IK branch.
    Cycle,
    /// A move of the cycle.
    Move(MoveId),
    /// A blend through the pick approach.
    Blend(BlendId),
    /// The cycle time against the required throughput.
    Throughput,
    /// The gripper taking the part at the pick (the cup's seal, the RG2's opening).
    Take,
    /// The gripper holding the part through the certified motion.
    Hold,
    /// Tool and part against the arm's rated payload.
    Payload,
    /// Every joint's torque within its rating (the passing torque check).
    Joints,
    /// One joint's torque over its rating (1-based, as the reports number joints).
    Joint(usize),
    /// The release into a bin (the bin's id).
    Bin(String),
    /// The camera model itself.
    CameraModel,
    /// The camera's field of view over the pick point.
    FieldOfView,
    /// The camera's line of sight to the pick point.
    LineOfSight,
    /// Certification by simulation.
    Certification,
    /// The comparison with the baseline report as a whole.
    Baseline,
    /// One margin compared with the baseline report: what it is of, as the baseline
    /// names it, and the margin's key.
    BaselineMargin {
        /// A target id, a move id or `cycle`, as written in the baseline.
        of: String,
        /// The margin's JSON key (`clearance_m`, `throughput_bound_per_min`).
        key: &'static str,
    },
}

impl Subject {
    /// The target it is about, for a target's finding.
    pub fn target(&self) -> Option<&TargetId> {
        match self {
            Self::Target(t) => Some(t),
            _ => None,
        }
    }
}

impl std::fmt::Display for Subject {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Fixtures => f.write_str("fixtures"),
            Self::Overlap(a, b) => write!(f, "{} / {}", a.tag(), b.tag()),
            Self::BaseOverlap(b) => write!(f, "robot base / {}", b.tag()),
            Self::RobotMounting => f.write_str("robot mounting"),
            Self::Target(t) => write!(f, "{t}"),
            Self::Seed(name) => write!(f, "seed '{name}'"),
            Self::Cycle => f.write_str("cycle"),
            Self::Move(m) => write!(f, "{m}"),
            Self::Blend(b) => write!(f, "{b}"),
            Self::Throughput => f.write_str("throughput"),
            Self::Take => f.write_str("take"),
            Self::Hold => f.write_str("hold"),
            Self::Payload => f.write_str("payload"),
            Self::Joints => f.write_str("joints"),
            Self::Joint(j) => write!(f, "joint{j}"),
            Self::Bin(id) => write!(f, "bin:{id}"),
            Self::CameraModel => f.write_str("camera/pick"),
            Self::FieldOfView => f.write_str("camera/field-of-view"),
            Self::LineOfSight => f.write_str("camera/line-of-sight"),
            Self::Certification => f.write_str("certification"),
            Self::Baseline => f.write_str("baseline"),
            Self::BaselineMargin { of, key } => write!(f, "{of}: {key}"),
        }
    }
}

impl Serialize for Subject {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// A finding's identity: its check and subject. Text form `check:subject`
/// (`reach:bin:red/drop`): the JUnit test-case name and the JSON `caused_by`.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct CaseName {
    /// Which check.
    pub check: CheckKind,
    /// About what.
    pub subject: Subject,
}

impl std::fmt::Display for CaseName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}", self.check.name(), self.subject)
    }
}

impl Serialize for CaseName {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// One checked statement.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Finding {
    /// Which check.
    pub check: CheckKind,
    /// What it is about.
    pub subject: Subject,
    /// Pass, warn, skipped or fail.
    pub outcome: Outcome,
    /// One line in words, with the numbers.
    pub message: String,
    /// The binding constraint when the check fails (which joint, which pair, how far).
    pub binding: Option<String>,
    /// The smallest fixture move that makes every geometric check pass, when one was
    /// searched for and found (or the statement that none was found).
    pub fix: Option<String>,
    /// For a failure that follows from another one: the root failure
    /// (`reach:bin:red/drop`); `None` for a cause and for every finding that did not
    /// fail. See [`super::ranking`].
    pub caused_by: Option<CaseName>,
    /// The fixture whose move could fix this finding (internal, for the search).
    #[serde(skip)]
    pub fixture: Option<super::Fixture>,
}

impl Finding {
    /// A finding without binding constraint or fix.
    pub fn new(
        check: CheckKind,
        subject: Subject,
        outcome: Outcome,
        message: impl Into<String>,
    ) -> Self {
        Self {
            check,
            subject,
            outcome,
            message: message.into(),
            binding: None,
            fix: None,
            caused_by: None,
            fixture: None,
        }
    }

    /// With a binding constraint.
    pub fn binding(mut self, binding: impl Into<String>) -> Self {
        self.binding = Some(binding.into());
        self
    }

    /// With a fix of the check's own (not searched: a change no fixture move makes).
    pub fn fix(mut self, fix: Option<String>) -> Self {
        self.fix = fix;
        self
    }

    /// With the fixture whose move could fix it.
    pub fn fixture(mut self, fixture: Option<super::Fixture>) -> Self {
        self.fixture = fixture;
        self
    }

    /// Its identity (the JUnit test-case name `check:subject`).
    pub fn case_name(&self) -> CaseName {
        CaseName {
            check: self.check,
            subject: self.subject.clone(),
        }
    }
}
