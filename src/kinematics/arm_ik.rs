//! The IK of any arm the cell can hold: the closed form its geometry has, found from
//! its DH table by [`classify_chain`].
//!
//! - UR layout (three parallel axes): [`UrIk`], branches `L/R-U/D-N/F`.
//! - Ortho-parallel with a spherical wrist: [`OpwIk`], all eight branches, named
//!   `F/B-U/D-N/F`.
//! - Anything else: damped least squares from [`SEEDS`] seeds spread over the joint
//!   ranges, one solution kept per branch (the branch read from the solution: the wrist
//!   centre in front of axis 1 or behind it, the signs of the DH angles θ3 and θ5). The
//!   set may be incomplete, and [`ArmIk::is_complete`] says so.
//!
//! Every solver works in the DH frames; the base and flange frames of a URDF arm
//! ([`RobotModel::base_from_dh0`], [`RobotModel::dh6_from_flange`]) are applied around it.

use crate::math::{Iso3, Joints, Matrix3, Vector3, wrap_pi};
use crate::model::RobotModel;

use super::{
    Branch, BranchStyle, Chain, ChainClass, ClassifyTolerances, Degeneracy, DlsSettings, Elbow,
    IkSolution, IkSolutions, KinematicsError, OpwIk, Shoulder, Unreachable, UnreachableCause, UrIk,
    WRIST_SINGULAR_TOL, Wrist, classify_chain, ik_dls, link_frames,
};

/// Seeds of the numeric IK for arms without a closed form.
pub const SEEDS: usize = 64;

/// Which kind of solver an arm has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum IkClass {
    /// The UR closed form.
    Ur,
    /// The OPW closed form.
    Opw,
    /// Numeric, from many seeds.
    Numeric,
}

impl IkClass {
    /// Stable name: `ur`, `opw`, `numeric`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ur => "ur",
            Self::Opw => "opw",
            Self::Numeric => "numeric",
        }
    }

    /// In words, for `check` and the reports.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Ur => "UR layout (three parallel axes): closed form, every branch",
            Self::Opw => "ortho-parallel with a spherical wrist (OPW): closed form, every branch",
            Self::Numeric => {
                "no closed form: numeric IK from 64 seeds, the solution set may be incomplete"
            }
        }
    }
}

#[derive(Clone, Debug)]
enum Solver {
    Ur(UrIk),
    Opw(OpwIk),
    Numeric(Box<NumericArm>),
}

#[derive(Clone, Debug)]
struct NumericArm {
    /// The model with its base and flange on the DH frames.
    dh_model: RobotModel,
    seeds: Vec<Joints>,
}

/// How far the wrist can be from the shoulder by the solver's geometry: what an
/// unreachable target's distance ([`Unreachable::by_m`]) is measured against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WristReach {
    /// UR layout: the frame-4 origin at most `|a2| + |a3|` from the shoulder.
    Ur {
        /// `|a2| + |a3|` (m).
        a2_a3_m: f64,
    },
    /// OPW: the wrist centre between `|c2 − k|` and `c2 + k` from the axis-2 shoulder,
    /// `k = √(c3² + a2²)` (the forearm from axis 3 to the wrist centre).
    Opw {
        /// Nearest the wrist centre comes to the shoulder (m).
        inner_m: f64,
        /// Farthest it reaches (m).
        outer_m: f64,
    },
    /// No closed form: the flange at most the sum of the link steps from the shoulder.
    Numeric {
        /// That bound (m).
        flange_m: f64,
    },
}

impl WristReach {
    /// The solver's reach in words, for the sentence of an unreachable target whose
    /// wrist is `cause`: `arm |a2| + |a3| = 1.184 m` for UR arms, the shoulder-to-wrist-
    /// centre reach (OPW) or the flange's bound (numeric) for the others, with no DH
    /// symbol the arm does not have.
    pub fn describe(&self, cause: UnreachableCause) -> String {
        match (*self, cause) {
            (Self::Ur { a2_a3_m }, _) => format!("arm |a2| + |a3| = {a2_a3_m:.3} m"),
            (Self::Opw { outer_m, .. }, UnreachableCause::BeyondArmReach) => {
                format!("shoulder-to-wrist-centre reach {outer_m:.3} m")
            }
            (Self::Opw { inner_m, .. }, UnreachableCause::InsideArmReach) => {
                format!("the wrist centre comes no nearer than {inner_m:.3} m to the shoulder")
            }
            (Self::Opw { inner_m, outer_m }, _) => {
                format!("shoulder-to-wrist-centre reach {inner_m:.3} to {outer_m:.3} m")
            }
            (Self::Numeric { flange_m }, _) => {
                format!("the flange reaches at most {flange_m:.3} m from the shoulder")
            }
        }
    }
}

/// The IK of one arm (module docs).
#[derive(Clone, Debug)]
pub struct ArmIk {
    solver: Solver,
    wrist_reach: WristReach,
    dh0_from_base: Option<Iso3>,
    flange_from_dh6: Option<Iso3>,
}

/// Seeds spread over `[-π, π]⁶`: a Halton sequence (bases 2, 3, 5, 7, 11, 13).
fn halton_seeds(n: usize) -> Vec<Joints> {
    const BASES: [u32; 6] = [2, 3, 5, 7, 11, 13];
    (1..=n)
        .map(|k| {
            std::array::from_fn(|j| {
                let (mut f, mut r, mut i) = (1.0, 0.0, k as u32);
                while i > 0 {
                    f /= f64::from(BASES[j]);
                    r += f * f64::from(i % BASES[j]);
                    i /= BASES[j];
                }
                std::f64::consts::PI * (2.0 * r - 1.0)
            })
        })
        .collect()
}

impl ArmIk {
    /// The solver for `model`'s geometry.
    pub fn new(model: &RobotModel) -> Result<Self, KinematicsError> {
        let dh0_from_base = model.base_from_dh0.map(|b| b.inverse());
        let flange_from_dh6 = model.dh6_from_flange.map(|f| f.inverse());
        let mut dh_model = model.clone();
        dh_model.base_from_dh0 = None;
        dh_model.dh6_from_flange = None;
        let solver = match UrIk::new(&dh_model) {
            Ok(ur) => Solver::Ur(ur),
            Err(_) => {
                match classify_chain(&Chain::from_dh(&model.dh), &ClassifyTolerances::default()) {
                    ChainClass::Opw(fit) => Solver::Opw(fit.ik),
                    ChainClass::UrType | ChainClass::General { .. } => {
                        Solver::Numeric(Box::new(NumericArm {
                            dh_model,
                            seeds: halton_seeds(SEEDS),
                        }))
                    }
                }
            }
        };
        let wrist_reach = match &solver {
            Solver::Ur(_) => WristReach::Ur {
                a2_a3_m: model.dh[1].a_m.abs() + model.dh[2].a_m.abs(),
            },
            Solver::Opw(opw) => {
                let p = opw.params();
                let k_m = p.c3_m.hypot(p.a2_m);
                WristReach::Opw {
                    inner_m: (p.c2_m - k_m).abs(),
                    outer_m: p.c2_m + k_m,
                }
            }
            Solver::Numeric(arm) => WristReach::Numeric {
                flange_m: arm.dh_model.max_reach_m(&Iso3::identity()),
            },
        };
        Ok(Self {
            solver,
            wrist_reach,
            dh0_from_base,
            flange_from_dh6,
        })
    }

    /// How far the wrist can be from the shoulder, by this solver's geometry.
    pub fn wrist_reach(&self) -> WristReach {
        self.wrist_reach
    }

    /// Which solver it is.
    pub fn class(&self) -> IkClass {
        match self.solver {
            Solver::Ur(_) => IkClass::Ur,
            Solver::Opw(_) => IkClass::Opw,
            Solver::Numeric(_) => IkClass::Numeric,
        }
    }

    /// How its branches are named.
    pub fn branch_style(&self) -> BranchStyle {
        match self.solver {
            Solver::Ur(_) => BranchStyle::Ur,
            Solver::Opw(_) | Solver::Numeric(_) => BranchStyle::FrontBack,
        }
    }

    /// The eight branches in index order, named for this arm.
    pub fn branches(&self) -> [Branch; 8] {
        Branch::ALL.map(|b| b.with_style(self.branch_style()))
    }

    /// `false` when the solutions come from seeds and some may be missing.
    pub fn is_complete(&self) -> bool {
        !matches!(self.solver, Solver::Numeric(_))
    }

    /// Every solution for a flange target `base_from_flange` (principal values, limits
    /// not applied). `q6_hint_rad` resolves the wrist singularity.
    pub fn solve(&self, base_from_flange: &Iso3, q6_hint_rad: f64) -> IkSolutions {
        let target = match (&self.dh0_from_base, &self.flange_from_dh6) {
            (None, None) => *base_from_flange,
            (b, f) => {
                b.unwrap_or_else(Iso3::identity)
                    * base_from_flange
                    * f.unwrap_or_else(Iso3::identity)
            }
        };
        match &self.solver {
            Solver::Ur(ur) => ur.solve(&target, q6_hint_rad),
            Solver::Opw(opw) => {
                let mut out = IkSolutions::empty();
                let sols = opw.solve(&target, q6_hint_rad);
                for s in sols.as_slice() {
                    let shoulder = match s.branch.shoulder {
                        super::OpwShoulder::Front => Shoulder::Left,
                        super::OpwShoulder::Back => Shoulder::Right,
                    };
                    out.push(IkSolution {
                        q: s.q,
                        branch: Branch::new(shoulder, s.branch.elbow, s.branch.wrist)
                            .with_style(BranchStyle::FrontBack),
                        degeneracy: s.degeneracy,
                    });
                }
                out.unreachable = sols.unreachable;
                out
            }
            Solver::Numeric(n) => n.solve(&target),
        }
    }

    /// Every solution for a TCP target: `base_from_flange = base_from_tcp · tcp_from_flange`.
    pub fn solve_tcp(
        &self,
        base_from_tcp: &Iso3,
        flange_from_tcp: &Iso3,
        q6_hint_rad: f64,
    ) -> IkSolutions {
        self.solve(&(base_from_tcp * flange_from_tcp.inverse()), q6_hint_rad)
    }

    /// [`Self::solve`] for a target given as rotation matrix and position.
    pub fn solve_rt(
        &self,
        rot: &Matrix3<f64>,
        pos: &Vector3<f64>,
        q6_hint_rad: f64,
    ) -> IkSolutions {
        match (&self.solver, &self.dh0_from_base, &self.flange_from_dh6) {
            (Solver::Ur(ur), None, None) => ur.solve_rt(rot, pos, q6_hint_rad),
            _ => self.solve(&super::iso_from_rt(rot, pos), q6_hint_rad),
        }
    }
}

impl NumericArm {
    fn branch_of(&self, q: &Joints) -> Branch {
        let f = link_frames(&self.dh_model, q);
        let x1 = f[1].rotation * Vector3::x();
        let wrist = f[4].translation.vector - f[1].translation.vector;
        let dh = &self.dh_model.dh;
        let shoulder = if wrist.dot(&x1) >= 0.0 {
            Shoulder::Left
        } else {
            Shoulder::Right
        };
        let elbow = if (q[2] + dh[2].theta_offset_rad).sin() >= 0.0 {
            Elbow::Up
        } else {
            Elbow::Down
        };
        let wrist = if (q[4] + dh[4].theta_offset_rad).sin() >= 0.0 {
            Wrist::NoFlip
        } else {
            Wrist::Flip
        };
        Branch::new(shoulder, elbow, wrist).with_style(BranchStyle::FrontBack)
    }

    fn solve(&self, target: &Iso3) -> IkSolutions {
        let settings = DlsSettings {
            max_iter: 200,
            ..DlsSettings::default()
        };
        let mut best: [Option<(f64, Joints)>; 8] = [None; 8];
        for seed in &self.seeds {
            let r = ik_dls(&self.dh_model, target, seed, &settings);
            if !r.converged {
                continue;
            }
            let q = r.q.map(wrap_pi);
            let b = self.branch_of(&q).index();
            let err = r.pos_err_m + r.rot_err_rad;
            if best[b].is_none_or(|(e, _)| err < e) {
                best[b] = Some((err, q));
            }
        }
        let mut out = IkSolutions::empty();
        for (i, slot) in best.iter().enumerate() {
            if let Some((_, q)) = slot {
                let dh = &self.dh_model.dh;
                out.push(IkSolution {
                    q: *q,
                    branch: Branch::ALL[i].with_style(BranchStyle::FrontBack),
                    degeneracy: Degeneracy {
                        wrist: (q[4] + dh[4].theta_offset_rad).sin().abs() < WRIST_SINGULAR_TOL,
                        ..Degeneracy::default()
                    },
                });
            }
        }
        if out.is_empty() {
            let reach = self.dh_model.max_reach_m(&Iso3::identity());
            let shoulder = crate::math::Point3::from(self.dh_model.shoulder_base_m());
            let beyond = (target.translation.vector - shoulder.coords).norm() - reach;
            out.unreachable = Some(Unreachable {
                by_m: beyond.max(0.0),
                cause: UnreachableCause::NoSeedConverged,
            });
        }
        out
    }
}
