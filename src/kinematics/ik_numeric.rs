//! Numeric IK: quasi-Newton BFGS on the seed project's objective, and damped least
//! squares (Levenberg–Marquardt).
//!
//! ## The seed's objective (Robotics Toolbox `ikunc`)
//! The seed called Peter Corke's Robotics Toolbox (MATLAB) `ikunc`, which hands MATLAB's
//! `fminunc` (quasi-Newton BFGS) the cost
//!
//! `f(q) = sumsqr((T⁻¹ · FK(q) − I) · Ω)`,  `Ω = diag(1, 1, 1, ω)`,  `ω = 3 / reach`,
//!
//! with `reach = Σ|aᵢ| + Σ|dᵢ|` over the DH table (1.683441 m for the UR10, so
//! ω ≈ 1.782 m⁻¹). Multiplying by Ω on the right scales the translation column, so
//! `f = ‖R_Tᵀ·R(q) − I‖²_F + ω²·‖p(q) − p_T‖² = ‖R(q) − R_T‖²_F + ω²·‖p(q) − p_T‖²`.
//! [`ikunc_cost`] evaluates it; [`ik_bfgs`] minimises it with BFGS (inverse-Hessian
//! update, Nocedal–Wright initial scaling, backtracking Armijo line search) using the
//! exact gradient from the geometric Jacobian:
//! `∂f/∂qᵢ = 2·⟨R − R_T, [zᵢ]×R⟩_F + 2ω²·(p − p_T)·J_v,i`.
//! fminunc used finite-difference gradients and a cubic line search; the cost — and so
//! the local minima it can fall into — is the same.
//!
//! Joint values are not wrapped or limited during the search (neither did `ikunc`).

use crate::math::{Iso3, Joints, Matrix3, Matrix6, Vector3, Vector6, pose_error_rt};
use crate::model::RobotModel;

use super::{flange_rt, jacobian_flange_with_pose};

/// Why a numeric solver stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StopReason {
    /// Pose error within the tolerances.
    Converged,
    /// Gradient (BFGS) or step (DLS) vanished but the pose error is above tolerance:
    /// a local minimum of the cost that is not the target.
    LocalMinimum,
    /// The line search (BFGS) or damping increase (DLS) found no decrease of the cost
    /// although the gradient is not small: stopped without converging.
    NoProgress,
    /// Iteration budget used up before the pose error reached tolerance.
    MaxIterations,
}

/// Result of a numeric IK run, with honest residuals at the returned `q`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NumericIkResult {
    /// Final joint values (rad), unwrapped.
    pub q: Joints,
    /// `true` iff `reason == Converged`.
    pub converged: bool,
    /// Iterations used.
    pub iterations: usize,
    /// Flange position error at `q` (m).
    pub pos_err_m: f64,
    /// Flange rotation error at `q` (rad).
    pub rot_err_rad: f64,
    /// Final value of the solver's cost.
    pub cost: f64,
    /// Why it stopped.
    pub reason: StopReason,
}

impl NumericIkResult {
    /// The result at `q`, whose flange pose is `(rot, pos)`, for the target
    /// `(rot_t, pos_t)`: the residuals are measured, never estimated.
    pub(crate) fn at(
        q: Joints,
        (rot, pos): (&Matrix3<f64>, &Vector3<f64>),
        (rot_t, pos_t): (&Matrix3<f64>, &Vector3<f64>),
        iterations: usize,
        cost: f64,
        reason: StopReason,
    ) -> Self {
        let (pos_err_m, rot_err_rad) = pose_error_rt(rot, pos, rot_t, pos_t);
        Self {
            q,
            converged: reason == StopReason::Converged,
            iterations,
            pos_err_m,
            rot_err_rad,
            cost,
            reason,
        }
    }
}

/// Settings for [`ik_bfgs`]. Defaults mirror fminunc's budget (400 iterations).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BfgsSettings {
    /// Iteration budget.
    pub max_iter: usize,
    /// Position tolerance for convergence (m).
    pub tol_m: f64,
    /// Rotation tolerance for convergence (rad).
    pub tol_rad: f64,
    /// Stop as stationary when `‖∇f‖∞` falls below this.
    pub grad_tol: f64,
}

impl Default for BfgsSettings {
    fn default() -> Self {
        Self {
            max_iter: 400,
            tol_m: 1e-6,
            tol_rad: 1e-6,
            grad_tol: 1e-12,
        }
    }
}

/// ω of the `ikunc` weighting: `3 / (Σ|aᵢ| + Σ|dᵢ|)` (1/m).
pub fn ikunc_omega_per_m(model: &RobotModel) -> f64 {
    let reach_m: f64 = model.dh.iter().map(|r| r.a_m.abs() + r.d_m.abs()).sum();
    3.0 / reach_m
}

/// The `ikunc` cost `sumsqr((T⁻¹·FK(q) − I)·Ω)` for a flange target (see module docs).
pub fn ikunc_cost(model: &RobotModel, base_from_flange: &Iso3, q: &Joints) -> f64 {
    let rt = base_from_flange.rotation.to_rotation_matrix().into_inner();
    let pt = base_from_flange.translation.vector;
    let (r, p) = flange_rt(model, q);
    let w = ikunc_omega_per_m(model);
    cost_rt(&r, &p, &rt, &pt, w)
}

#[inline]
fn cost_rt(
    r: &Matrix3<f64>,
    p: &Vector3<f64>,
    rt: &Matrix3<f64>,
    pt: &Vector3<f64>,
    w: f64,
) -> f64 {
    (r - rt).norm_squared() + w * w * (p - pt).norm_squared()
}

/// Cost and exact gradient of the ikunc objective.
#[inline]
fn cost_grad(
    model: &RobotModel,
    q: &Joints,
    rt: &Matrix3<f64>,
    pt: &Vector3<f64>,
    w: f64,
) -> (f64, Vector6<f64>, Matrix3<f64>, Vector3<f64>) {
    let (j, r, p) = jacobian_flange_with_pose(model, q);
    let dr = r - rt;
    let dp = p - pt;
    let f = dr.norm_squared() + w * w * dp.norm_squared();
    let mut g = Vector6::zeros();
    for i in 0..6 {
        let z = Vector3::new(j[(3, i)], j[(4, i)], j[(5, i)]);
        let jv = Vector3::new(j[(0, i)], j[(1, i)], j[(2, i)]);
        let mut rot_term = 0.0;
        for c in 0..3 {
            rot_term += dr.column(c).dot(&z.cross(&r.column(c)));
        }
        g[i] = 2.0 * rot_term + 2.0 * w * w * dp.dot(&jv);
    }
    (f, g, r, p)
}

fn add(q: &Joints, d: &Vector6<f64>, alpha: f64) -> Joints {
    let mut out = *q;
    for i in 0..6 {
        out[i] += alpha * d[i];
    }
    out
}

/// Quasi-Newton BFGS on the seed's `ikunc` cost from `q0` (see module docs), for a
/// flange target `base_from_flange` (base frame).
pub fn ik_bfgs(
    model: &RobotModel,
    base_from_flange: &Iso3,
    q0: &Joints,
    settings: &BfgsSettings,
) -> NumericIkResult {
    let rt = base_from_flange.rotation.to_rotation_matrix().into_inner();
    let pt = base_from_flange.translation.vector;
    let w = ikunc_omega_per_m(model);
    let mut q = *q0;
    let (mut f, mut g, mut r, mut p) = cost_grad(model, &q, &rt, &pt, w);
    let mut h = Matrix6::<f64>::identity();
    let mut first = true;
    let mut iterations = 0;
    let reason = loop {
        let (ep, er) = pose_error_rt(&r, &p, &rt, &pt);
        if ep <= settings.tol_m && er <= settings.tol_rad {
            break StopReason::Converged;
        }
        if g.amax() <= settings.grad_tol {
            break StopReason::LocalMinimum;
        }
        if iterations >= settings.max_iter {
            break StopReason::MaxIterations;
        }
        iterations += 1;
        let mut d = -(h * g);
        let mut slope = g.dot(&d);
        if slope >= 0.0 {
            // Not a descent direction (H lost positive definiteness): restart.
            h = Matrix6::identity();
            d = -g;
            slope = g.dot(&d);
        }
        // Backtracking Armijo line search.
        let mut alpha = 1.0;
        let mut accepted = None;
        for _ in 0..60 {
            let qn = add(&q, &d, alpha);
            let (rn, pn) = flange_rt(model, &qn);
            let fn_ = cost_rt(&rn, &pn, &rt, &pt, w);
            if fn_ <= f + 1e-4 * alpha * slope {
                accepted = Some(qn);
                break;
            }
            alpha *= 0.5;
        }
        let Some(qn) = accepted else {
            break StopReason::NoProgress;
        };
        let (fn_, gn, rn, pn) = cost_grad(model, &qn, &rt, &pt, w);
        let s = alpha * d;
        let y = gn - g;
        let sy = s.dot(&y);
        if sy > 1e-14 * s.norm() * y.norm() {
            if first {
                h = Matrix6::identity() * (sy / y.norm_squared());
                first = false;
            }
            let rho = 1.0 / sy;
            let i6 = Matrix6::<f64>::identity();
            let a = i6 - rho * s * y.transpose();
            h = a * h * a.transpose() + rho * s * s.transpose();
        }
        q = qn;
        f = fn_;
        g = gn;
        r = rn;
        p = pn;
    };
    NumericIkResult::at(q, (&r, &p), (&rt, &pt), iterations, f, reason)
}

/// Settings for [`ik_dls`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DlsSettings {
    /// Iteration budget (rejected trial steps count too).
    pub max_iter: usize,
    /// Position tolerance for convergence (m).
    pub tol_m: f64,
    /// Rotation tolerance for convergence (rad).
    pub tol_rad: f64,
    /// Initial damping λ (the step solves `(JᵀJ + λ²I)·dq = Jᵀe`).
    pub damping_initial: f64,
    /// Damping never drops below this.
    pub damping_min: f64,
    /// Stop as a local minimum when the accepted step is shorter than this (rad).
    pub step_tol_rad: f64,
}

impl Default for DlsSettings {
    fn default() -> Self {
        Self {
            max_iter: 200,
            tol_m: 1e-10,
            tol_rad: 1e-10,
            damping_initial: 1e-2,
            damping_min: 1e-9,
            step_tol_rad: 1e-14,
        }
    }
}

/// The 6-vector pose error `[p_T − p; θ·axis of R_T·Rᵀ]` (m, rad; base frame) that the
/// Jacobian steps drive to zero.
#[inline]
pub fn pose_error_twist(
    rot: &Matrix3<f64>,
    pos: &Vector3<f64>,
    rot_target: &Matrix3<f64>,
    pos_target: &Vector3<f64>,
) -> Vector6<f64> {
    let dp = pos_target - pos;
    let w = crate::math::rotation_log_rad(&(rot_target * rot.transpose()));
    Vector6::new(dp.x, dp.y, dp.z, w.x, w.y, w.z)
}

/// Damped least squares (Levenberg–Marquardt) IK from `q0` for a flange target
/// `base_from_flange` (base frame): `dq = (JᵀJ + λ²I)⁻¹Jᵀe` with the geometric Jacobian
/// and the error of [`pose_error_twist`]; λ shrinks ×0.5 after an accepted step and
/// grows ×10 after a rejected one.
pub fn ik_dls(
    model: &RobotModel,
    base_from_flange: &Iso3,
    q0: &Joints,
    settings: &DlsSettings,
) -> NumericIkResult {
    dls_with(
        |q| jacobian_flange_with_pose(model, q),
        base_from_flange,
        q0,
        settings,
    )
}

/// [`ik_dls`] for any arm: `jacobian_with_pose(q)` gives the geometric Jacobian at `q`
/// and the pose it is taken at (rotation, position, base frame), `target` the pose that
/// pose must reach.
pub(crate) fn dls_with(
    jacobian_with_pose: impl Fn(&Joints) -> (Matrix6<f64>, Matrix3<f64>, Vector3<f64>),
    target: &Iso3,
    q0: &Joints,
    settings: &DlsSettings,
) -> NumericIkResult {
    let rt = target.rotation.to_rotation_matrix().into_inner();
    let pt = target.translation.vector;
    let mut q = *q0;
    let (mut j, mut r, mut p) = jacobian_with_pose(&q);
    let mut e = pose_error_twist(&r, &p, &rt, &pt);
    let mut cost = e.norm_squared();
    let mut lambda = settings.damping_initial;
    let mut iterations = 0;
    let reason = loop {
        let (ep, er) = pose_error_rt(&r, &p, &rt, &pt);
        if ep <= settings.tol_m && er <= settings.tol_rad {
            break StopReason::Converged;
        }
        if iterations >= settings.max_iter {
            break StopReason::MaxIterations;
        }
        if lambda > 1e8 {
            break StopReason::NoProgress;
        }
        iterations += 1;
        let jt = j.transpose();
        let a = jt * j + Matrix6::identity() * (lambda * lambda);
        let b = jt * e;
        let Some(dq) = a.cholesky().map(|c| c.solve(&b)) else {
            lambda *= 10.0;
            continue;
        };
        let qn = add(&q, &dq, 1.0);
        let (jn, rn, pn) = jacobian_with_pose(&qn);
        let en = pose_error_twist(&rn, &pn, &rt, &pt);
        let cn = en.norm_squared();
        if cn < cost {
            q = qn;
            j = jn;
            r = rn;
            p = pn;
            e = en;
            cost = cn;
            lambda = (lambda * 0.5).max(settings.damping_min);
            if dq.amax() < settings.step_tol_rad {
                let (ep, er) = pose_error_rt(&r, &p, &rt, &pt);
                if ep > settings.tol_m || er > settings.tol_rad {
                    break StopReason::LocalMinimum;
                }
            }
        } else {
            if dq.amax() < settings.step_tol_rad {
                break StopReason::LocalMinimum;
            }
            lambda *= 10.0;
        }
    };
    NumericIkResult::at(q, (&r, &p), (&rt, &pt), iterations, cost, reason)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ikunc_gradient_matches_finite_differences() {
        let m = RobotModel::ur10();
        let target = crate::math::iso_from_xyz_rpy([0.5, -0.4, 0.3], [0.1, 2.9, 0.4]);
        let rt = target.rotation.to_rotation_matrix().into_inner();
        let pt = target.translation.vector;
        let w = ikunc_omega_per_m(&m);
        let q = [0.3, -1.2, 0.9, 2.0, -0.4, 1.1];
        let (f, g, _, _) = cost_grad(&m, &q, &rt, &pt, w);
        assert!((f - ikunc_cost(&m, &target, &q)).abs() < 1e-12);
        let h = 1e-6;
        for i in 0..6 {
            let mut qp = q;
            let mut qm = q;
            qp[i] += h;
            qm[i] -= h;
            let d = (ikunc_cost(&m, &target, &qp) - ikunc_cost(&m, &target, &qm)) / (2.0 * h);
            assert!((d - g[i]).abs() < 1e-7, "joint {i}: fd {d} vs {}", g[i]);
        }
        assert!((w - 3.0 / 1.683441).abs() < 1e-12);
    }

    #[test]
    fn dls_converges_from_a_nearby_start() {
        let m = RobotModel::ur10();
        let q_true = [0.3, -1.2, 0.9, 2.0, -0.4, 1.1];
        let target = super::super::base_from_flange(&m, &q_true);
        let q0 = [0.4, -1.1, 0.8, 2.1, -0.5, 1.0];
        let res = ik_dls(&m, &target, &q0, &DlsSettings::default());
        assert!(res.converged, "{res:?}");
        assert!(res.pos_err_m <= 1e-10 && res.rot_err_rad <= 1e-10);
    }
}
