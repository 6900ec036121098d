//! Numeric IK on a general [`Chain`]: damped least squares, as [`super::ik_dls`] does it
//! on a DH table, with the chain's geometric Jacobian.

use crate::math::{Iso3, Joints};

use super::ik_numeric::dls_with;
use super::{Chain, DlsSettings, NumericIkResult, chain_jacobian};

/// Damped least squares (Levenberg–Marquardt) IK from `q0` for the tip target
/// `base_from_tip` (base frame): `dq = (JᵀJ + λ²I)⁻¹Jᵀe`; λ shrinks ×0.5 after an accepted
/// step and grows ×10 after a rejected one. Joint values are not wrapped or limited.
pub fn chain_ik_dls(
    chain: &Chain,
    base_from_tip: &Iso3,
    q0: &Joints,
    settings: &DlsSettings,
) -> NumericIkResult {
    dls_with(|q| chain_jacobian(chain, q), base_from_tip, q0, settings)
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
