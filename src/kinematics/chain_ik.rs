//! Numeric IK on a general [`Chain`]: damped least squares, as [`super::ik_dls`] does it
//! on a DH table, with the chain's geometric Jacobian.

use crate::math::{Iso3, Joints, Matrix6, pose_error_rt};

use super::{Chain, DlsSettings, NumericIkResult, StopReason, chain_jacobian, pose_error_twist};

/// Damped least squares (Levenberg–Marquardt) IK from `q0` for the tip target
/// `base_from_tip` (base frame): `dq = (JᵀJ + λ²I)⁻¹Jᵀe`; λ shrinks ×0.5 after an accepted
/// step and grows ×10 after a rejected one. Joint values are not wrapped or limited.
pub fn chain_ik_dls(
    chain: &Chain,
    base_from_tip: &Iso3,
    q0: &Joints,
    settings: &DlsSettings,
) -> NumericIkResult {
    let rt = base_from_tip.rotation.to_rotation_matrix().into_inner();
    let pt = base_from_tip.translation.vector;
    let mut q = *q0;
    let (mut j, mut r, mut p) = chain_jacobian(chain, &q);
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
        let qn: Joints = std::array::from_fn(|i| q[i] + dq[i]);
        let (jn, rn, pn) = chain_jacobian(chain, &qn);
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
    use crate::kinematics::chain_base_from_tip;
    use crate::model::RobotModel;

    #[test]
    fn converges_on_the_ur10_chain_from_nearby() {
        let chain = Chain::from_dh(&RobotModel::ur10().dh);
        let q_true = [0.3, -1.2, 0.9, 2.0, -0.4, 1.1];
        let target = chain_base_from_tip(&chain, &q_true);
        let q0 = [0.4, -1.1, 0.8, 2.1, -0.5, 1.0];
        let res = chain_ik_dls(&chain, &target, &q0, &DlsSettings::default());
        assert!(res.converged, "{res:?}");
        assert!(res.pos_err_m <= 1e-10 && res.rot_err_rad <= 1e-10);
    }
}
