//! QP refinement of an IK solution under joint limits, with clarabel.
//!
//! Each step solves the box-constrained least-squares problem
//!
//! `min ‖W·(J·dq − e)‖² + λ‖dq‖²`  s.t.  `lower − q ≤ dq ≤ upper − q`,  `|dqᵢ| ≤ max_step`
//!
//! with the geometric flange Jacobian `J` (base frame), the pose error
//! `e = [p_T − p; log(R_T·Rᵀ)]` and `W = diag(1, 1, 1, w, w, w)`, `w` =
//! [`RefineSettings::rot_weight_m_per_rad`], so the cost is in metres². The step is
//! then backtracked (halved) until the weighted error decreases, and `q + dq` is clamped
//! into the limits, so the iterate never leaves them.
//!
//! **When clarabel runs.** The QP is strictly convex, so whenever the unconstrained
//! minimiser `(JᵀWᵀWJ + λI)⁻¹JᵀWᵀWe` lies inside the box it *is* the QP's solution; the
//! refiner then skips clarabel (counted in [`RefineResult::qp_solves`] = 0 for that
//! step). It also returns at once when the start already meets the tolerances.
//! [`RefineSettings::force_qp`] sends every step through clarabel (for tests and
//! honest benchmarks). The QP is solved in normalised variables `x = dq/σ`,
//! `σ = ‖dq_free‖∞`, so clarabel's absolute tolerances stay meaningful when the
//! residual is 1e-10. clarabel's interior-point answer stops a hair inside the box, so
//! it is polished: constraints whose dual exceeds their slack are taken as active, those
//! variables fixed on their bounds, and the rest solved exactly (kept only if feasible).
//!
//! When the target needs a joint beyond its limit, the iteration converges to the
//! nearest feasible configuration in this weighted sense (a constrained stationary
//! point of the cost): `converged = false`, `reason = Stationary`, with the residual
//! and the joints at their limits reported.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT,
    SolverStatus,
};

use crate::math::{Iso3, Joints, Matrix3, Matrix6, Vector3, Vector6, pose_error_rt};
use crate::model::RobotModel;

use super::{KinematicsError, jacobian_flange_with_pose, pose_error_twist};

/// Settings for [`QpRefiner`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefineSettings {
    /// Position tolerance (m).
    pub tol_m: f64,
    /// Rotation tolerance (rad).
    pub tol_rad: f64,
    /// Iteration budget.
    pub max_iter: usize,
    /// Damping λ (m²/rad²) on ‖dq‖².
    pub damping: f64,
    /// Optional per-step bound `|dqᵢ| ≤ max_step_rad`.
    pub max_step_rad: Option<f64>,
    /// Weight of rotation error against position error (m per rad).
    pub rot_weight_m_per_rad: f64,
    /// Stop as stationary when the accepted step is below this (rad, ∞-norm).
    pub stall_step_rad: f64,
    /// Solve every step with clarabel even when the unconstrained step is feasible.
    pub force_qp: bool,
    /// A joint within this of a limit is reported as at the limit (rad).
    pub at_limit_tol_rad: f64,
}

impl Default for RefineSettings {
    fn default() -> Self {
        Self {
            tol_m: 1e-10,
            tol_rad: 1e-10,
            max_iter: 100,
            damping: 1e-12,
            max_step_rad: Some(0.5),
            rot_weight_m_per_rad: 1.0,
            stall_step_rad: 1e-13,
            force_qp: false,
            at_limit_tol_rad: 1e-9,
        }
    }
}

/// Why the refinement stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RefineStop {
    /// Residual within tolerances.
    Converged,
    /// No further decrease possible inside the limits: the nearest feasible point (or a
    /// local minimum of the weighted pose error).
    Stationary,
    /// Iteration budget used up.
    MaxIterations,
}

/// Result of a refinement, with the residual measured at the returned `q`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefineResult {
    /// Final joint values (rad), always inside the limits.
    pub q: Joints,
    /// `true` iff the residual is within both tolerances.
    pub converged: bool,
    /// Why it stopped.
    pub reason: RefineStop,
    /// Steps taken.
    pub iterations: usize,
    /// Flange position residual (m).
    pub pos_err_m: f64,
    /// Flange rotation residual (rad).
    pub rot_err_rad: f64,
    /// Joints within `at_limit_tol_rad` of a limit.
    pub at_limit: [bool; 6],
    /// Steps that went through clarabel.
    pub qp_solves: usize,
    /// clarabel solves that did not report `Solved`/`AlmostSolved`. Such a step uses the
    /// polished last iterate when that is feasible, else the unconstrained step clipped
    /// to the box; either way the step is still backtracked and clamped.
    pub qp_failures: usize,
}

/// A reusable refiner: one clarabel solver, set up once, whose data is overwritten per
/// step (no re-allocation of the KKT system).
pub struct QpRefiner {
    settings: RefineSettings,
    solver: DefaultSolver<f64>,
    p_vals: Vec<f64>,
    q_vals: Vec<f64>,
    b_vals: Vec<f64>,
    last_failed: bool,
}

impl std::fmt::Debug for QpRefiner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("QpRefiner")
            .field("settings", &self.settings)
            .finish_non_exhaustive()
    }
}

/// Bounds in normalised units never exceed this (they cannot bind: the solution is
/// O(1)); keeps clarabel's data finite.
const BOUND_CAP: f64 = 1e6;

fn clarabel_settings() -> Result<DefaultSettings<f64>, KinematicsError> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .equilibrate_enable(false)
        .tol_gap_abs(1e-9)
        .tol_gap_rel(1e-9)
        .tol_feas(1e-9)
        .max_iter(50)
        .build()
        .map_err(|e| KinematicsError::QpSetup {
            message: e.to_string(),
        })
}

impl QpRefiner {
    /// Sets up the clarabel solver (6 variables, 12 box inequalities).
    pub fn new(settings: RefineSettings) -> Result<Self, KinematicsError> {
        // P: dense upper triangle, column-major.
        let mut colptr = vec![0usize];
        let mut rowval = Vec::with_capacity(21);
        let mut nzval = Vec::with_capacity(21);
        for c in 0..6 {
            for r in 0..=c {
                rowval.push(r);
                nzval.push(if r == c { 1.0 } else { 0.0 });
            }
            colptr.push(rowval.len());
        }
        let p = CscMatrix::new(6, 6, colptr, rowval, nzval.clone());
        // A = [I; −I] (12×6): x + s = hi, −x + s = −lo, s ≥ 0.
        let mut colptr = vec![0usize];
        let mut rowval = Vec::with_capacity(12);
        let mut aval = Vec::with_capacity(12);
        for c in 0..6 {
            rowval.push(c);
            aval.push(1.0);
            rowval.push(6 + c);
            aval.push(-1.0);
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(12, 6, colptr, rowval, aval);
        let q = vec![0.0; 6];
        let b = vec![1.0; 12];
        let solver = DefaultSolver::new(
            &p,
            &q,
            &a,
            &b,
            &[NonnegativeConeT(12)],
            clarabel_settings()?,
        )
        .map_err(|e| KinematicsError::QpSetup {
            message: e.to_string(),
        })?;
        if !solver.is_data_update_allowed() {
            return Err(KinematicsError::QpSetup {
                message: "clarabel does not allow data updates with these settings".into(),
            });
        }
        Ok(Self {
            settings,
            solver,
            p_vals: nzval,
            q_vals: q,
            b_vals: b,
            last_failed: false,
        })
    }

    /// The settings in use.
    pub fn settings(&self) -> &RefineSettings {
        &self.settings
    }

    /// Solves `min ½xᵀHx − gᵀx` s.t. `lo ≤ x ≤ hi`; `None` if clarabel fails.
    fn solve_box_qp(
        &mut self,
        h: &Matrix6<f64>,
        g: &Vector6<f64>,
        lo: &[f64; 6],
        hi: &[f64; 6],
    ) -> Option<Vector6<f64>> {
        let mut k = 0;
        for c in 0..6 {
            for r in 0..=c {
                self.p_vals[k] = h[(r, c)];
                k += 1;
            }
        }
        for i in 0..6 {
            self.q_vals[i] = -g[i];
            self.b_vals[i] = hi[i];
            self.b_vals[6 + i] = -lo[i];
        }
        self.solver.update_P(&self.p_vals).ok()?;
        self.solver.update_q(&self.q_vals).ok()?;
        self.solver.update_b(&self.b_vals).ok()?;
        self.solver.solve();
        let sol = &self.solver.solution;
        let ok = match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => true,
            // The last iterate is still a good guess of the active set; the polish below
            // checks feasibility, and the step is counted as a failure.
            SolverStatus::InsufficientProgress | SolverStatus::MaxIterations => false,
            _ => return None,
        };
        if !ok {
            self.last_failed = true;
        }
        // Active-set polish: clarabel's interior point stops a hair inside the box.
        // Constraints with dual z > slack s are active: fix those variables on their
        // bound and solve the remaining equality-constrained problem exactly.
        let mut m = *h;
        let mut rhs = *g;
        let mut x_ip = Vector6::zeros();
        for i in 0..6 {
            x_ip[i] = sol.x[i].clamp(lo[i], hi[i]);
            let fix = if sol.z[i] > sol.s[i] {
                Some(hi[i])
            } else if sol.z[6 + i] > sol.s[6 + i] {
                Some(lo[i])
            } else {
                None
            };
            if let Some(b) = fix {
                for c in 0..6 {
                    m[(i, c)] = if c == i { 1.0 } else { 0.0 };
                }
                rhs[i] = b;
            }
        }
        let polished = m
            .lu()
            .solve(&rhs)
            .filter(|x| (0..6).all(|i| x[i] >= lo[i] - 1e-12 && x[i] <= hi[i] + 1e-12));
        let mut x = polished.unwrap_or(x_ip);
        for i in 0..6 {
            x[i] = x[i].clamp(lo[i], hi[i]);
        }
        if !ok && polished.is_none() {
            return None;
        }
        Some(x)
    }

    /// The damped Gauss–Newton step `h·dq = g` inside the box `lo ≤ dq ≤ hi` (rad): the
    /// free solution when it lies inside (and the QP is not forced), else the box QP
    /// in units of the free step's largest component, else the free step clamped into
    /// the box. Counts the QP's solves and failures.
    #[inline]
    fn step(
        &mut self,
        h: &Matrix6<f64>,
        g: &Vector6<f64>,
        lo: &[f64; 6],
        hi: &[f64; 6],
        qp_solves: &mut usize,
        qp_failures: &mut usize,
    ) -> Vector6<f64> {
        let free = h.cholesky().map(|c| c.solve(g));
        let inside = |d: &Vector6<f64>| (0..6).all(|i| d[i] >= lo[i] && d[i] <= hi[i]);
        match free {
            Some(d) if !self.settings.force_qp && inside(&d) => d,
            _ => {
                let sigma = free
                    .map(|d| d.amax())
                    .filter(|v| v.is_finite() && *v > 0.0)
                    .unwrap_or(1.0);
                let mut lo_n = [0.0; 6];
                let mut hi_n = [0.0; 6];
                for i in 0..6 {
                    lo_n[i] = (lo[i] / sigma).clamp(-BOUND_CAP, 0.0);
                    hi_n[i] = (hi[i] / sigma).clamp(0.0, BOUND_CAP);
                }
                *qp_solves += 1;
                self.last_failed = false;
                let x = self.solve_box_qp(h, &(g / sigma), &lo_n, &hi_n);
                if self.last_failed {
                    *qp_failures += 1;
                }
                match x {
                    Some(x) => x * sigma,
                    None => {
                        if !self.last_failed {
                            *qp_failures += 1;
                        }
                        let mut d = free.unwrap_or_else(Vector6::zeros);
                        for i in 0..6 {
                            d[i] = d[i].clamp(lo[i], hi[i]);
                        }
                        d
                    }
                }
            }
        }
    }

    /// Refines `q_start` toward the flange target `base_from_flange` (base frame) inside
    /// `model.limits`. A start outside the limits is first clamped into them.
    pub fn refine(
        &mut self,
        model: &RobotModel,
        base_from_flange: &Iso3,
        q_start: &Joints,
    ) -> RefineResult {
        let rt = base_from_flange.rotation.to_rotation_matrix().into_inner();
        let pt = base_from_flange.translation.vector;
        self.refine_rt(model, &rt, &pt, q_start)
    }

    /// [`Self::refine`] for a target given as rotation matrix and position (base frame).
    pub fn refine_rt(
        &mut self,
        model: &RobotModel,
        rot_target: &Matrix3<f64>,
        pos_target: &Vector3<f64>,
        q_start: &Joints,
    ) -> RefineResult {
        let s = self.settings;
        let lim = &model.limits;
        let mut q = *q_start;
        for i in 0..6 {
            q[i] = q[i].clamp(lim.lower_rad[i], lim.upper_rad[i]);
        }
        let w = s.rot_weight_m_per_rad;
        let weigh = |e: &Vector6<f64>| Vector6::new(e[0], e[1], e[2], w * e[3], w * e[4], w * e[5]);
        let (mut j, mut r, mut p) = jacobian_flange_with_pose(model, &q);
        let mut e = weigh(&pose_error_twist(&r, &p, rot_target, pos_target));
        let mut cost = e.norm_squared();
        let mut iterations = 0;
        let mut qp_solves = 0;
        let mut qp_failures = 0;
        let reason = loop {
            let (ep, er) = pose_error_rt(&r, &p, rot_target, pos_target);
            if ep <= s.tol_m && er <= s.tol_rad {
                break RefineStop::Converged;
            }
            if iterations >= s.max_iter {
                break RefineStop::MaxIterations;
            }
            iterations += 1;
            for row in 3..6 {
                for c in 0..6 {
                    j[(row, c)] *= w;
                }
            }
            let jt = j.transpose();
            let h = jt * j + Matrix6::identity() * s.damping;
            let g = jt * e;
            let mut lo = [0.0; 6];
            let mut hi = [0.0; 6];
            for i in 0..6 {
                lo[i] = lim.lower_rad[i] - q[i];
                hi[i] = lim.upper_rad[i] - q[i];
                if let Some(m) = s.max_step_rad {
                    lo[i] = lo[i].max(-m);
                    hi[i] = hi[i].min(m);
                }
            }
            let dq = self.step(&h, &g, &lo, &hi, &mut qp_solves, &mut qp_failures);
            // Backtrack until the weighted error decreases; the box contains 0 and is
            // convex, so every scaled step stays feasible.
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..30 {
                let mut qn = q;
                for i in 0..6 {
                    qn[i] = (q[i] + alpha * dq[i]).clamp(lim.lower_rad[i], lim.upper_rad[i]);
                }
                let (jn, rn, pn) = jacobian_flange_with_pose(model, &qn);
                let en = weigh(&pose_error_twist(&rn, &pn, rot_target, pos_target));
                let cn = en.norm_squared();
                if cn < cost {
                    let step = (0..6).map(|i| (qn[i] - q[i]).abs()).fold(0.0, f64::max);
                    q = qn;
                    j = jn;
                    r = rn;
                    p = pn;
                    e = en;
                    cost = cn;
                    accepted = step >= s.stall_step_rad;
                    break;
                }
                alpha *= 0.5;
            }
            if !accepted {
                let (ep, er) = pose_error_rt(&r, &p, rot_target, pos_target);
                if ep <= s.tol_m && er <= s.tol_rad {
                    break RefineStop::Converged;
                }
                break RefineStop::Stationary;
            }
        };
        let (pos_err_m, rot_err_rad) = pose_error_rt(&r, &p, rot_target, pos_target);
        let mut at_limit = [false; 6];
        for i in 0..6 {
            at_limit[i] = q[i] - lim.lower_rad[i] <= s.at_limit_tol_rad
                || lim.upper_rad[i] - q[i] <= s.at_limit_tol_rad;
        }
        RefineResult {
            q,
            converged: reason == RefineStop::Converged,
            reason,
            iterations,
            pos_err_m,
            rot_err_rad,
            at_limit,
            qp_solves,
            qp_failures,
        }
    }
}

/// One-shot refinement: builds a [`QpRefiner`] and runs it. Reuse a refiner in loops.
pub fn refine_ik(
    model: &RobotModel,
    base_from_flange: &Iso3,
    q_start: &Joints,
    settings: &RefineSettings,
) -> Result<RefineResult, KinematicsError> {
    Ok(QpRefiner::new(*settings)?.refine(model, base_from_flange, q_start))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::base_from_flange;

    #[test]
    fn forced_qp_polishes_a_perturbed_start_to_1e_10() {
        let m = RobotModel::ur10();
        let q_true = [0.3, -1.2, 0.9, 2.0, -0.4, 1.1];
        let target = base_from_flange(&m, &q_true);
        let settings = RefineSettings {
            force_qp: true,
            ..RefineSettings::default()
        };
        let mut refiner = QpRefiner::new(settings).unwrap();
        let q0 = [0.31, -1.19, 0.88, 2.02, -0.41, 1.12];
        let res = refiner.refine(&m, &target, &q0);
        assert!(res.converged, "{res:?}");
        assert!(res.pos_err_m <= 1e-10 && res.rot_err_rad <= 1e-10);
        assert_eq!(res.qp_failures, 0);
        assert!(res.qp_solves >= 1 && res.qp_solves == res.iterations);
    }
}
