//! The certificate of a path ([`SegmentCheck`]): clearances, contacts and where along
//! the path they occur.

use crate::collision::{
    AlongNeed, CellPair, CollisionModel, CollisionReport, LinkPair, PathMemo, Scratch,
};
use crate::math::Joints;

/// Where along a certified path something occurs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PathAt {
    /// On segment `index` (0-based) of a polyline, at fraction `s ∈ [0, 1]` of it.
    Segment {
        /// The segment (0 for a single segment).
        index: usize,
        /// Fraction along it.
        s: f64,
    },
    /// At time `t_s` of a timed trajectory.
    Time {
        /// Time from the trajectory's start (s).
        t_s: f64,
    },
}

impl std::fmt::Display for PathAt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Segment { index: 0, s } => write!(f, "at {:.0} % of the move", 100.0 * s),
            Self::Segment { index, s } => {
                write!(f, "at {:.0} % of segment {}", 100.0 * s, index + 1)
            }
            Self::Time { t_s } => write!(f, "at t = {t_s:.3} s"),
        }
    }
}

/// A pair that touches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactPair {
    /// A robot link and a cell body.
    Cell(CellPair),
    /// Two non-adjacent links.
    Links(LinkPair),
}

/// A measured pair and where along the path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Located<P> {
    /// The pair with its clearance.
    pub pair: P,
    /// Where.
    pub at: PathAt,
}

/// A required clearance in words: "0.0100 m required", and where it is more than the
/// threshold because the timed trajectory may leave the checked path by
/// `deviation_m`, what it is made of: "0.1107 m required (0.0100 m + 0.1007 m the timed
/// trajectory may leave the checked path by)".
pub fn required_words(required_m: f64, deviation_m: f64) -> String {
    if deviation_m > 0.0 {
        format!(
            "{required_m:.4} m required ({:.4} m + {deviation_m:.4} m the timed trajectory may leave the checked path by)",
            required_m - deviation_m
        )
    } else {
        format!("{required_m:.4} m required")
    }
}

/// The certificate of a segment, polyline or timed trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentCheck {
    /// Configurations checked.
    pub checks: usize,
    /// Bound on the motion of any robot point between two checks (m), the largest over
    /// the segments.
    pub step_bound_m: f64,
    /// Allowance for leaving the checked path, `D = Σ rᵢ·δᵢ` (m); 0 for the path itself.
    pub deviation_m: f64,
    /// Robot–cell clearance every check needs: `max(threshold, h/2) + D` (m).
    pub required_clearance_m: f64,
    /// Self-clearance every check needs: `max(self threshold, h/2) + D` (m).
    pub required_self_clearance_m: f64,
    /// Smallest robot–cell clearance over the checks, `None` for a cell with no bodies.
    pub min_clearance: Option<Located<CellPair>>,
    /// Smallest self-clearance over the checks.
    pub min_self_clearance: Option<Located<LinkPair>>,
    /// The first contact along the path.
    pub first_contact: Option<Located<ContactPair>>,
    /// Cell bodies (indices into [`CollisionModel::bodies`], sorted, unique) that touch
    /// the robot or are the nearest body under the required clearance at some check.
    pub blocking: Vec<usize>,
    /// Some check has two links touching or under the required self-clearance.
    pub self_blocked: bool,
}

impl SegmentCheck {
    pub(super) fn new(
        step_bound_m: f64,
        deviation_m: f64,
        clearance_m: f64,
        self_clearance_m: f64,
    ) -> Self {
        let half = 0.5 * step_bound_m;
        Self {
            checks: 0,
            step_bound_m,
            deviation_m,
            required_clearance_m: clearance_m.max(half) + deviation_m,
            required_self_clearance_m: self_clearance_m.max(half) + deviation_m,
            min_clearance: None,
            min_self_clearance: None,
            first_contact: None,
            blocking: Vec::new(),
            self_blocked: false,
        }
    }

    /// `true` when no check touches and every clearance meets its requirement: the
    /// continuous path (or, with an allowance, anything within it) is collision-free.
    pub fn passes(&self) -> bool {
        self.first_contact.is_none()
            && self
                .min_clearance
                .is_none_or(|c| c.pair.clearance_m >= self.required_clearance_m)
            && self
                .min_self_clearance
                .is_none_or(|c| c.pair.clearance_m >= self.required_self_clearance_m)
    }

    /// Checks one configuration and files what it finds. `joint_travel_rad` bounds each
    /// joint's total turn since the path's first check; the pairs that cannot
    /// change the certificate (clear of both the requirement and the smallest clearance
    /// found so far by more than that motion) are not measured again
    /// ([`CollisionModel::report_along`]), which leaves every field the same as
    /// measuring all of them.
    pub(super) fn check(
        &mut self,
        col: &CollisionModel,
        q: &Joints,
        at: PathAt,
        joint_travel_rad: &Joints,
        memo: &mut PathMemo,
        scratch: &mut Scratch,
    ) {
        self.checks += 1;
        // A pair at or above both the requirement and the minimum so far can neither
        // be blocking at this check nor become the new (strictly smaller) minimum.
        let below = |req: f64, min: Option<f64>| min.map_or(f64::INFINITY, |m| m.max(req));
        let need = AlongNeed {
            cell_below_m: below(
                self.required_clearance_m,
                self.min_clearance.map(|c| c.pair.clearance_m),
            ),
            self_below_m: below(
                self.required_self_clearance_m,
                self.min_self_clearance.map(|c| c.pair.clearance_m),
            ),
        };
        let rep = col.report_along(q, joint_travel_rad, need, memo, scratch);
        self.file(&rep, at);
    }

    /// Files one check's report (one more check): a new smallest clearance, a body
    /// under the requirement or touching, the first contact.
    pub(super) fn file(&mut self, rep: &CollisionReport, at: PathAt) {
        if let Some(p) = rep.min_clearance {
            if self
                .min_clearance
                .is_none_or(|c| p.clearance_m < c.pair.clearance_m)
            {
                self.min_clearance = Some(Located { pair: p, at });
            }
            if p.clearance_m < self.required_clearance_m {
                self.blocking.push(p.body);
            }
        }
        if let Some(p) = rep.min_self_clearance {
            if self
                .min_self_clearance
                .is_none_or(|c| p.clearance_m < c.pair.clearance_m)
            {
                self.min_self_clearance = Some(Located { pair: p, at });
            }
            if p.clearance_m < self.required_self_clearance_m {
                self.self_blocked = true;
            }
        }
        self.blocking
            .extend(rep.cell_contacts.iter().map(|c| c.body));
        if self.first_contact.is_none() {
            let pair = rep
                .cell_contacts
                .first()
                .map(|c| ContactPair::Cell(*c))
                .or_else(|| rep.self_contacts.first().map(|p| ContactPair::Links(*p)));
            self.first_contact = pair.map(|pair| Located { pair, at });
        }
        // Keep the list short as it grows (most checks add the same few bodies).
        if self.blocking.len() > 64 {
            self.tidy();
        }
    }

    pub(super) fn tidy(&mut self) {
        self.blocking.sort_unstable();
        self.blocking.dedup();
    }

    /// Two certificates of one motion (parts of it, or two models of it) as one, which
    /// passes exactly when both pass: the checks add up, and each minimum is the one
    /// nearer its own requirement, with that requirement.
    pub fn and(mut self, other: SegmentCheck) -> SegmentCheck {
        self.checks += other.checks;
        self.step_bound_m = self.step_bound_m.max(other.step_bound_m);
        self.deviation_m = self.deviation_m.max(other.deviation_m);
        let spare = |c: f64, req: f64| c - req;
        if let Some(o) = other.min_clearance {
            let theirs = spare(o.pair.clearance_m, other.required_clearance_m);
            if self
                .min_clearance
                .is_none_or(|m| theirs < spare(m.pair.clearance_m, self.required_clearance_m))
            {
                self.min_clearance = Some(o);
                self.required_clearance_m = other.required_clearance_m;
            }
        }
        if let Some(o) = other.min_self_clearance {
            let theirs = spare(o.pair.clearance_m, other.required_self_clearance_m);
            if self
                .min_self_clearance
                .is_none_or(|m| theirs < spare(m.pair.clearance_m, self.required_self_clearance_m))
            {
                self.min_self_clearance = Some(o);
                self.required_self_clearance_m = other.required_self_clearance_m;
            }
        }
        if self.first_contact.is_none() {
            self.first_contact = other.first_contact;
        }
        self.blocking.extend(other.blocking);
        self.self_blocked |= other.self_blocked;
        self.tidy();
        self
    }

    /// The certificate with its times moved by `dt_s`: for a timed check that started
    /// `dt_s` into the trajectory.
    pub fn delayed(mut self, dt_s: f64) -> SegmentCheck {
        let shift = |at: &mut PathAt| {
            if let PathAt::Time { t_s } = at {
                *t_s += dt_s;
            }
        };
        if let Some(c) = &mut self.min_clearance {
            shift(&mut c.at);
        }
        if let Some(c) = &mut self.min_self_clearance {
            shift(&mut c.at);
        }
        if let Some(c) = &mut self.first_contact {
            shift(&mut c.at);
        }
        self
    }

    /// One line for a report: the first contact, else the binding clearance shortfall,
    /// else "collision-free" with the margins and the check density.
    pub fn describe(&self, col: &CollisionModel) -> String {
        let cell = |p: &CellPair| col.describe(p);
        let links = |p: &LinkPair| col.describe_self_clearance(p);
        if let Some(c) = &self.first_contact {
            let what = match &c.pair {
                ContactPair::Cell(p) => cell(p),
                ContactPair::Links(p) => col.describe_links(p),
            };
            return format!("collision: {what} {}", c.at);
        }
        if let Some(c) = &self.min_clearance
            && c.pair.clearance_m < self.required_clearance_m
        {
            return format!(
                "clearance {:.4} m < {}: {} {}",
                c.pair.clearance_m,
                required_words(self.required_clearance_m, self.deviation_m),
                cell(&c.pair),
                c.at
            );
        }
        if let Some(c) = &self.min_self_clearance
            && c.pair.clearance_m < self.required_self_clearance_m
        {
            return format!(
                "self-clearance {:.4} m < {}: {} {}",
                c.pair.clearance_m,
                required_words(self.required_self_clearance_m, self.deviation_m),
                links(&c.pair),
                c.at
            );
        }
        let min = self
            .min_clearance
            .map_or(f64::INFINITY, |c| c.pair.clearance_m);
        format!(
            "collision-free, clearance ≥ {min:.3} m; {} checks ≤ {:.4} m apart",
            self.checks, self.step_bound_m
        )
    }
}

#[cfg(test)]
mod tests {
    use super::required_words;

    #[test]
    fn a_requirement_above_the_threshold_says_what_it_is_made_of() {
        assert_eq!(required_words(0.05, 0.0), "0.0500 m required");
        assert_eq!(
            required_words(0.1107, 0.1007),
            "0.1107 m required (0.0100 m + 0.1007 m the timed trajectory may leave the checked path by)"
        );
    }
}
