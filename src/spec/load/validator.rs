//! The validator: each number checked against its range, each error located at its
//! key, with what is allowed.

use crate::spec::error::CellError;
use std::collections::HashSet;
use std::path::PathBuf;

use crate::model::*;

use super::spans::{Spans, invalid_at};

/// The physical range a number may take: `lo … hi` in `unit`, `lo` excluded when
/// `lo_open`. Every bound keeps the geometry, the time step counts and the collision
/// library's arithmetic far from overflow: a cell is metres, not 1e308 m.
#[derive(Clone, Copy, Debug)]
pub(super) struct Bound {
    pub(super) lo: f64,
    pub(super) lo_open: bool,
    pub(super) hi: f64,
    pub(super) unit: &'static str,
}

impl Bound {
    /// `lo ≤ x ≤ hi`.
    pub(super) const fn closed(lo: f64, hi: f64, unit: &'static str) -> Self {
        Self {
            lo,
            lo_open: false,
            hi,
            unit,
        }
    }

    /// `lo < x ≤ hi`.
    pub(super) const fn above(lo: f64, hi: f64, unit: &'static str) -> Self {
        Self {
            lo,
            lo_open: true,
            hi,
            unit,
        }
    }

    pub(super) fn contains(&self, x: f64) -> bool {
        // A relative slack of 1e-12 so that 720° passes a ±4π bound after conversion.
        let tol = 1e-12 * self.lo.abs().max(self.hi.abs());
        let above_lo = if self.lo_open {
            x > self.lo
        } else {
            x >= self.lo - tol
        };
        above_lo && x <= self.hi + tol
    }

    pub(super) fn describe(&self) -> String {
        let unit = unit_suffix(self.unit);
        if self.lo_open {
            format!("> {} and <= {}{unit}", show(self.lo), show(self.hi))
        } else {
            format!("{} … {}{unit}", show(self.lo), show(self.hi))
        }
    }

    /// The same range in another unit (`factor` per unit of `self`).
    pub(super) fn scaled(&self, factor: f64, unit: &'static str) -> Self {
        Self {
            lo: self.lo * factor,
            lo_open: self.lo_open,
            hi: self.hi * factor,
            unit,
        }
    }
}

/// A bound for a message: at most 6 decimals, no trailing zeros.
pub(super) fn show(x: f64) -> String {
    let r = (x * 1e6).round() / 1e6;
    if r == 0.0 { "0".into() } else { format!("{r}") }
}

/// A value from the file for a message: as written for ordinary magnitudes, in
/// exponent form for huge or tiny ones (`1e308`, not 309 digits).
pub(super) fn show_value(x: f64) -> String {
    let a = x.abs();
    if x.is_finite() && a != 0.0 && !(1e-4..1e9).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// ` m`, `°` (no space before a degree sign), or nothing.
pub(super) fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else if unit.starts_with('°') {
        unit.to_string()
    } else {
        format!(" {unit}")
    }
}

/// Positions in the world frame (m): a cell fits in a 200 m cube around the robot.
pub(super) const POSITION_M: Bound = Bound::closed(-100.0, 100.0, "m");

/// Sizes and lengths of fixtures (m).
pub(super) const SIZE_M: Bound = Bound::above(0.0, 100.0, "m");

/// Every angle (rad): joint limits, orientations, yaws: within ±4π (±720°).
pub(super) const ANGLE_RAD: Bound = Bound::closed(
    -4.0 * std::f64::consts::PI,
    4.0 * std::f64::consts::PI,
    "rad",
);
/// Joint speeds (rad/s): 0.01 rad/s … 4π rad/s (0.57 … 720 °/s).
pub(super) const JOINT_SPEED_RAD_S: Bound =
    Bound::closed(0.01, 4.0 * std::f64::consts::PI, "rad/s");

/// Joint accelerations (rad/s²): 0.01 … 40π rad/s² (0.57 … 7200 °/s²).
pub(super) const JOINT_ACCEL_RAD_S2: Bound =
    Bound::closed(0.01, 40.0 * std::f64::consts::PI, "rad/s²");

/// Joint jerks (rad/s³): 0.01 … 4000π rad/s³ (0.57 … 720000 °/s³).
pub(super) const JOINT_JERK_RAD_S3: Bound =
    Bound::closed(0.01, 4000.0 * std::f64::consts::PI, "rad/s³");

pub(super) struct Validator<'t> {
    pub(super) file: String,
    pub(super) spans: Spans<'t>,
    pub(super) dir: PathBuf,
    pub(super) urdf: Option<UrdfLoader<'t>>,
}

pub(super) type R<T> = Result<T, CellError>;

impl Validator<'_> {
    pub(super) fn err<T>(
        &self,
        key: &str,
        message: impl Into<String>,
        allowed: impl Into<String>,
    ) -> R<T> {
        self.err_at(key, None, message, allowed)
    }

    /// An error about element `elem` of the array at `key` (located at the element).
    pub(super) fn err_at<T>(
        &self,
        key: &str,
        elem: Option<usize>,
        message: impl Into<String>,
        allowed: impl Into<String>,
    ) -> R<T> {
        Err(invalid_at(
            &self.file,
            self.spans.locate(key, elem),
            key.to_string(),
            message.into(),
            allowed.into(),
        ))
    }

    /// Finite numbers within a generous ±1e6 (for keys with their own range checks).
    pub(super) fn finite_n<const N: usize>(&self, key: &str, xs: [f64; N]) -> R<[f64; N]> {
        self.num_n(key, xs, Bound::closed(-1e6, 1e6, ""))
    }

    /// A positive number up to a generous 1e6.
    pub(super) fn positive(&self, key: &str, x: f64) -> R<f64> {
        self.num(key, x, Bound::above(0.0, 1e6, ""))
    }

    /// A non-negative number up to a generous 1e6.
    pub(super) fn non_negative(&self, key: &str, x: f64) -> R<f64> {
        self.num(key, x, Bound::closed(0.0, 1e6, ""))
    }

    /// A number within `b`.
    pub(super) fn num(&self, key: &str, x: f64, b: Bound) -> R<f64> {
        self.num_at(key, None, x, b)
    }

    pub(super) fn num_at(&self, key: &str, elem: Option<usize>, x: f64, b: Bound) -> R<f64> {
        let what = match elem {
            Some(i) => format!("element {i} "),
            None => String::new(),
        };
        if !x.is_finite() {
            return self.err_at(
                key,
                elem,
                format!("{what}must be a finite number, got {x}"),
                b.describe(),
            );
        }
        if !b.contains(x) {
            let unit = unit_suffix(b.unit);
            return self.err_at(
                key,
                elem,
                format!("{what}{}{unit} is out of range", show_value(x)),
                b.describe(),
            );
        }
        Ok(x)
    }

    /// Every element within `b`.
    pub(super) fn num_n<const N: usize>(&self, key: &str, xs: [f64; N], b: Bound) -> R<[f64; N]> {
        for (i, x) in xs.iter().enumerate() {
            self.num_at(key, Some(i), *x, b)?;
        }
        Ok(xs)
    }

    /// An angle given in the key's unit (`deg`: degrees) checked against `b` (radians).
    pub(super) fn angle_in(
        &self,
        key: &str,
        elem: Option<usize>,
        x: f64,
        deg: bool,
        b: Bound,
    ) -> R<f64> {
        if deg {
            let unit = match b.unit {
                "rad/s" => "°/s",
                "rad/s²" => "°/s²",
                "rad/s³" => "°/s³",
                _ => "°",
            };
            let d = self.num_at(key, elem, x, b.scaled(180.0 / std::f64::consts::PI, unit))?;
            Ok(d.to_radians())
        } else {
            self.num_at(key, elem, x, b)
        }
    }

    /// A scalar angle given as `key` (rad) or `key_deg`, within ±4π.
    pub(super) fn angle(
        &self,
        prefix: &str,
        name: &str,
        rad: Option<f64>,
        deg: Option<f64>,
        default: f64,
    ) -> R<f64> {
        match (rad, deg) {
            (Some(_), Some(_)) => self.err(
                &format!("{prefix}{name}_deg"),
                format!("both `{name}` and `{name}_deg` are given"),
                format!("one of `{name}` (rad) or `{name}_deg` (degrees)"),
            ),
            (Some(r), None) => self.angle_in(&format!("{prefix}{name}"), None, r, false, ANGLE_RAD),
            (None, Some(d)) => {
                self.angle_in(&format!("{prefix}{name}_deg"), None, d, true, ANGLE_RAD)
            }
            (None, None) => Ok(default),
        }
    }

    /// An angle array given as `key` (rad) or `key_deg` (the `_deg_s`, `_deg_s2` forms
    /// use `deg_suffix`), every element within `b` (in radians).
    pub(super) fn angles<const N: usize>(
        &self,
        prefix: &str,
        name: &str,
        deg_suffix: &str,
        rad: Option<[f64; N]>,
        deg: Option<[f64; N]>,
        default: [f64; N],
        b: Bound,
    ) -> R<[f64; N]> {
        let (key, xs, is_deg) = match (rad, deg) {
            (Some(_), Some(_)) => {
                return self.err(
                    &format!("{prefix}{name}{deg_suffix}"),
                    format!("both `{name}` and `{name}{deg_suffix}` are given"),
                    format!("one of `{name}` (radians) or `{name}{deg_suffix}` (degrees)"),
                );
            }
            (Some(r), None) => (format!("{prefix}{name}"), r, false),
            (None, Some(d)) => (format!("{prefix}{name}{deg_suffix}"), d, true),
            (None, None) => return Ok(default),
        };
        let mut out = [0.0; N];
        for (i, x) in xs.iter().enumerate() {
            out[i] = self.angle_in(&key, Some(i), *x, is_deg, b)?;
        }
        Ok(out)
    }

    pub(super) fn color(&self, key: &str, s: &str) -> R<PartColor> {
        PartColor::from_name(s).map_or_else(
            || {
                self.err(
                    key,
                    format!("unknown colour `{s}`"),
                    PartColor::ALL.map(PartColor::name).join(", "),
                )
            },
            Ok,
        )
    }

    pub(super) fn id(
        &self,
        key: &str,
        id: Option<&String>,
        seen: &mut HashSet<String>,
    ) -> R<String> {
        let Some(id) = id else {
            return self.err(key, "missing", "a non-empty, unique string");
        };
        if id.trim().is_empty() {
            return self.err(key, "must not be empty", "a non-empty, unique string");
        }
        if !seen.insert(id.clone()) {
            return self.err(
                key,
                format!("duplicate id `{id}`"),
                "ids unique within the section",
            );
        }
        Ok(id.clone())
    }
}
