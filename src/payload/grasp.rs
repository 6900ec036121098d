//! Grasp and hold feasibility: the rules `verify` checks before any motion and the
//! simulation applies when its cup seals or its fingers close.
//!
//! - **Vacuum seal**: the cup's lip must lie on the face all round: the face's
//!   half-side is at least the cup's radius plus the lip's width
//!   ([`seal_fits`]). A lip overhanging the edge leaks and no vacuum builds.
//! - **Vacuum hold**: the cup pulls `|Δp|·A` (`A = π·r²` of the cup's diameter). It
//!   must carry the part's weight plus its inertial load at the certified
//!   trajectory's peak acceleration, times the cell's `thresholds.hold_safety_factor`
//!   ([`vacuum_hold`]).
//! - **RG2 fit**: the fingers open to the stroke; the part's width plus the cell's
//!   clearance on each side must fit ([`rg2_fits`]).
//! - **RG2 hold**: two pads each squeezing with the grip force `F` hold by friction
//!   `2·μ·F` (`μ` the pads' friction, `sim.finger_friction`), against the same load
//!   times the safety factor ([`rg2_hold`]).
//!
//! The load is conservative: the weight and the peak inertial load are added as if
//! they pointed the same way (`m·g + m·|a|max ≥ m·|a − g|` at every instant).

use crate::model::{Cell, GripperKind};

use super::G_M_S2;

/// Radial width of the suction cup's sealing lip beyond its diameter (m): a flat
/// bellows cup's lip (Schmalz SPB1 / Piab BL series, 40 mm: 4 mm).
pub const CUP_LIP_WIDTH_M: f64 = 0.004;

/// The gripper's mass on the flange (kg), the simulation's and the dynamics': the seed's
/// vacuum cup on a stem (0.3 kg), or the RG2 body (OnRobot data sheet: 0.78 kg) without
/// its fingers (0.7 kg; the simulation adds its two 0.04 kg fingers).
pub fn tool_mass_kg(kind: GripperKind) -> f64 {
    match kind {
        GripperKind::Vacuum => 0.3,
        GripperKind::Rg2 => 0.7,
    }
}

/// The vacuum seal rule: the face's half-side against cup radius plus lip width.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SealFit {
    /// The part's face half-side (m).
    pub face_half_m: f64,
    /// The cup's radius (m).
    pub cup_radius_m: f64,
    /// The lip's width (m).
    pub lip_m: f64,
}

impl SealFit {
    /// `face_half − (cup radius + lip)` (m): negative when the lip overhangs.
    pub fn margin_m(&self) -> f64 {
        self.face_half_m - (self.cup_radius_m + self.lip_m)
    }

    /// Whether the lip lies on the face all round.
    pub fn seals(&self) -> bool {
        self.margin_m() >= 0.0
    }
}

/// The seal rule of a cup of `cup_diameter_m` on a face of side `face_side_m`.
pub fn seal_fits(face_side_m: f64, cup_diameter_m: f64) -> SealFit {
    SealFit {
        face_half_m: 0.5 * face_side_m,
        cup_radius_m: 0.5 * cup_diameter_m,
        lip_m: CUP_LIP_WIDTH_M,
    }
}

/// A hold: what the gripper can carry against what the part needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hold {
    /// What the gripper holds (N): `|Δp|·A`, or `2·μ·F`.
    pub capacity_n: f64,
    /// The part's weight (N).
    pub weight_n: f64,
    /// Its inertial load at the peak acceleration (N).
    pub inertial_n: f64,
    /// The safety factor asked for.
    pub safety_factor: f64,
}

impl Hold {
    /// `(weight + inertial) × safety factor` (N).
    pub fn required_n(&self) -> f64 {
        (self.weight_n + self.inertial_n) * self.safety_factor
    }

    /// `capacity − required` (N).
    pub fn margin_n(&self) -> f64 {
        self.capacity_n - self.required_n()
    }

    /// Whether it holds.
    pub fn holds(&self) -> bool {
        self.margin_n() >= 0.0
    }
}

/// The vacuum hold of the cell's cup on its part, at the peak acceleration
/// `peak_accel_m_s2` of the part (without gravity) along the carrying moves.
pub fn vacuum_hold(cell: &Cell, peak_accel_m_s2: f64) -> Hold {
    let m = cell.producer.cube_mass_kg;
    Hold {
        capacity_n: cell.tool.gripper.vacuum_hold_force_n(),
        weight_n: m * G_M_S2,
        inertial_n: m * peak_accel_m_s2,
        safety_factor: cell.thresholds.hold_safety_factor,
    }
}

/// The RG2 hold: friction `2·μ·F` of both pads.
pub fn rg2_hold(cell: &Cell, peak_accel_m_s2: f64) -> Hold {
    let m = cell.producer.cube_mass_kg;
    Hold {
        capacity_n: 2.0 * cell.sim.finger_friction * cell.tool.gripper.force_n,
        weight_n: m * G_M_S2,
        inertial_n: m * peak_accel_m_s2,
        safety_factor: cell.thresholds.hold_safety_factor,
    }
}

/// The RG2 fit rule: the part's width and the clearance each side against the stroke.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FingerFit {
    /// The part's width between the pads (m).
    pub width_m: f64,
    /// The clearance wanted on each side of the open fingers (m).
    pub clearance_m: f64,
    /// The gripper's stroke (largest opening, m).
    pub stroke_m: f64,
}

impl FingerFit {
    /// `stroke − (width + 2·clearance)` (m).
    pub fn margin_m(&self) -> f64 {
        self.stroke_m - (self.width_m + 2.0 * self.clearance_m)
    }

    /// Whether the open fingers pass the part with the clearance.
    pub fn fits(&self) -> bool {
        self.margin_m() >= 0.0
    }
}

/// The RG2 fit of a part of width `width_m` (the cube's side: the RG2 turns to the
/// part's yaw and closes on two faces).
pub fn rg2_fits(width_m: f64, stroke_m: f64, clearance_m: f64) -> FingerFit {
    FingerFit {
        width_m,
        clearance_m,
        stroke_m,
    }
}

/// Everything about holding the cell's part with its gripper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GraspCheck {
    /// Vacuum: the seal and the hold.
    Vacuum {
        /// The lip on the face.
        seal: SealFit,
        /// The pull.
        hold: Hold,
        /// Vacuum level (Pa, negative).
        vacuum_pa: f64,
    },
    /// RG2: the fit and the hold.
    Rg2 {
        /// The opening.
        fit: FingerFit,
        /// The friction grip.
        hold: Hold,
        /// The grip force per pad (N).
        force_n: f64,
        /// The pads' friction coefficient.
        friction: f64,
    },
}

impl GraspCheck {
    /// The check for the cell's gripper and part at the peak part acceleration.
    pub fn of_cell(cell: &Cell, peak_accel_m_s2: f64) -> Self {
        let g = &cell.tool.gripper;
        let s = cell.producer.cube_size_m;
        match g.kind {
            GripperKind::Vacuum => Self::Vacuum {
                seal: seal_fits(s, g.cup_diameter_m),
                hold: vacuum_hold(cell, peak_accel_m_s2),
                vacuum_pa: g.vacuum_pa,
            },
            GripperKind::Rg2 => Self::Rg2 {
                fit: rg2_fits(s, g.stroke_m, cell.thresholds.clearance_m),
                hold: rg2_hold(cell, peak_accel_m_s2),
                force_n: g.force_n,
                friction: cell.sim.finger_friction,
            },
        }
    }

    /// The part can be taken: the seal forms, or the open fingers pass it.
    pub fn takes(&self) -> bool {
        match self {
            Self::Vacuum { seal, .. } => seal.seals(),
            Self::Rg2 { fit, .. } => fit.fits(),
        }
    }

    /// The hold.
    pub fn hold(&self) -> &Hold {
        match self {
            Self::Vacuum { hold, .. } | Self::Rg2 { hold, .. } => hold,
        }
    }

    /// Why the part cannot be taken, in words with the numbers.
    pub fn take_failure(&self) -> Option<String> {
        match self {
            Self::Vacuum { seal, .. } if !seal.seals() => Some(format!(
                "the {:.0} mm cup's lip ({:.0} mm radius + {:.0} mm lip) overhangs the part's {:.0} mm face by {:.1} mm on each side: no seal forms",
                2e3 * seal.cup_radius_m,
                1e3 * seal.cup_radius_m,
                1e3 * seal.lip_m,
                2e3 * seal.face_half_m,
                -1e3 * seal.margin_m()
            )),
            Self::Rg2 { fit, .. } if !fit.fits() => Some(format!(
                "the RG2 opens {:.0} mm; the {:.0} mm part needs {:.0} mm with {:.0} mm clearance each side",
                1e3 * fit.stroke_m,
                1e3 * fit.width_m,
                1e3 * (fit.width_m + 2.0 * fit.clearance_m),
                1e3 * fit.clearance_m
            )),
            _ => None,
        }
    }

    /// The hold in words: `the cup holds 75.4 N at −60 kPa; the part needs 77.0 N +
    /// 6.1 N inertial (× 1.5 = 124.7 N)`.
    pub fn hold_words(&self) -> String {
        let h = self.hold();
        let holds = match self {
            Self::Vacuum { vacuum_pa, .. } => format!(
                "the cup holds {:.1} N at {:.0} kPa",
                h.capacity_n,
                vacuum_pa / 1e3
            ),
            Self::Rg2 {
                force_n, friction, ..
            } => format!(
                "the RG2 holds {:.1} N (2 pads × {:.0} N × friction {:.2})",
                h.capacity_n, force_n, friction
            ),
        };
        format!(
            "{holds}; the part needs {:.1} N + {:.1} N inertial (× {} safety factor = {:.1} N)",
            h.weight_n,
            h.inertial_n,
            h.safety_factor,
            h.required_n()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_30_mm_cube_under_a_40_mm_cup_does_not_seal_and_a_60_mm_one_does() {
        let small = seal_fits(0.03, 0.04);
        assert!(!small.seals());
        assert!((small.margin_m() - (0.015 - 0.024)).abs() < 1e-15);
        let big = seal_fits(0.06, 0.04);
        assert!(big.seals());
        assert!((big.margin_m() - 0.006).abs() < 1e-15);
    }

    #[test]
    fn a_7_85_kg_block_is_too_heavy_for_the_40_mm_cup_at_60_kpa() {
        let mut cell = crate::spec::default_cell();
        cell.producer.cube_mass_kg = 7.85;
        let g = GraspCheck::of_cell(&cell, 0.78);
        let h = g.hold();
        assert!((h.capacity_n - 75.398).abs() < 1e-3, "{}", h.capacity_n);
        assert!((h.weight_n - 76.98).abs() < 0.01, "{}", h.weight_n);
        assert!(!h.holds());
        let w = g.hold_words();
        assert!(
            w.starts_with(
                "the cup holds 75.4 N at -60 kPa; the part needs 77.0 N + 6.1 N inertial"
            ),
            "{w}"
        );
        // The seed's 0.1 kg cube: 1 N against 75 N.
        cell.producer.cube_mass_kg = 0.1;
        assert!(GraspCheck::of_cell(&cell, 10.0).hold().holds());
    }

    #[test]
    fn the_rg2_fits_a_60_mm_cube_and_not_a_105_mm_one() {
        assert!(rg2_fits(0.06, 0.11, 0.01).fits());
        let f = rg2_fits(0.105, 0.11, 0.01);
        assert!(!f.fits());
        assert!((f.margin_m() + 0.015).abs() < 1e-12);
    }
}
