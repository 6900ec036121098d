//! OPW IK tests: round trips on published and odd parameter sets, and the degenerate
//! cases (wrist, shoulder, elbow singular; out of reach).

use super::*;
use crate::math::{pose_error, wrap_pi};
use rand::{Rng, SeedableRng};

fn check_round_trip(params: OpwParameters, seed: u64) -> (f64, usize) {
    let ik = OpwIk::new(params, Iso3::identity(), Iso3::identity());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut worst: f64 = 0.0;
    let mut count = 0;
    for _ in 0..500 {
        let q: Joints = std::array::from_fn(|_| rng.random_range(-PI..PI));
        let target = ik.base_from_tip(&q);
        let sols = ik.solve(&target, q[5]);
        assert!(!sols.is_empty(), "q {q:?}");
        let mut found = false;
        for s in sols.as_slice() {
            let (ep, er) = pose_error(&ik.base_from_tip(&s.q), &target);
            worst = worst.max(ep).max(er);
            count += 1;
            let d = (0..6)
                .map(|i| wrap_pi(s.q[i] - q[i]).abs())
                .fold(0.0, f64::max);
            found |= d < 1e-7;
        }
        assert!(found, "q {q:?} not among {:?}", sols.as_slice());
    }
    (worst, count)
}

#[test]
fn kr6_round_trip_every_branch() {
    let (worst, count) = check_round_trip(opw_kuka_kr6_r700_sixx(), 1);
    assert!(worst < 1e-9, "worst {worst}");
    assert!(count >= 500 * 4, "{count}");
}

#[test]
fn lateral_offset_and_negative_lengths_round_trip() {
    let p = OpwParameters {
        a1_m: -0.1,
        a2_m: 0.07,
        b_m: 0.05,
        c1_m: 0.5,
        c2_m: 0.6,
        c3_m: 0.55,
        c4_m: -0.1,
        offsets_rad: [0.1, -0.2, 0.3, -0.4, 0.5, -0.6],
        signs: [1.0, -1.0, 1.0, -1.0, -1.0, 1.0],
    };
    let (worst, _) = check_round_trip(p, 2);
    assert!(worst < 1e-9, "worst {worst}");
}

#[test]
fn wrist_singular_target_uses_the_hint_and_stays_exact() {
    let params = opw_kuka_kr6_r700_sixx();
    let ik = OpwIk::new(params, Iso3::identity(), Iso3::identity());
    // Internal θ5 = 0: q5 = offset5 / sign5 = 0.
    let q = [0.3, -1.2, 0.8, 0.4, 0.0, -0.2];
    let target = ik.base_from_tip(&q);
    let sols = ik.solve(&target, 0.7);
    assert_eq!(sols.len(), 8);
    for s in sols.as_slice() {
        let (ep, er) = pose_error(&ik.base_from_tip(&s.q), &target);
        assert!(ep < 1e-9 && er < 1e-9, "{s:?}: {ep} {er}");
        if s.degeneracy.wrist {
            assert!((s.q[5] - 0.7).abs() < 1e-12, "{s:?}");
        }
    }
    assert!(sols.as_slice().iter().any(|s| s.degeneracy.wrist));
}

#[test]
fn a_far_target_is_unreachable_by_its_distance() {
    let ik = OpwIk::new(opw_kuka_kr6_r700_sixx(), Iso3::identity(), Iso3::identity());
    let target = crate::math::iso_from_xyz_rpy([3.0, 0.0, 0.4], [0.0, 0.0, 0.0]);
    let sols = ik.solve(&target, 0.0);
    assert!(sols.is_empty());
    let u = sols.unreachable.unwrap();
    assert_eq!(u.cause, UnreachableCause::BeyondArmReach);
    assert!(u.by_m > 2.0 && u.by_m < 3.0, "{u:?}");
}

#[test]
fn wrist_centre_on_axis_1_is_shoulder_singular_and_exact() {
    let ik = OpwIk::new(opw_kuka_kr6_r700_sixx(), Iso3::identity(), Iso3::identity());
    let target = crate::math::iso_from_xyz_rpy([0.0, 0.0, 0.9], [0.0, 0.0, 0.0]);
    let sols = ik.solve(&target, 0.0);
    assert_eq!(sols.len(), 8, "{sols:?}");
    for s in sols.as_slice() {
        assert!(s.degeneracy.shoulder, "{s:?}");
        let (ep, er) = pose_error(&ik.base_from_tip(&s.q), &target);
        assert!(ep < 1e-12 && er < 1e-9, "{s:?}: {ep} {er}");
    }
}

#[test]
fn a_stretched_elbow_is_flagged_and_still_reaches() {
    let p = opw_kuka_kr6_r700_sixx();
    let ik = OpwIk::new(p, Iso3::identity(), Iso3::identity());
    let psi3 = p.a2_m.atan2(p.c3_m);
    let q = [0.2, 0.1, -psi3, 0.3, 0.5, 0.1];
    let target = ik.base_from_tip(&q);
    let sols = ik.solve(&target, q[5]);
    assert!(sols.len() >= 4, "{sols:?}");
    let flagged = sols
        .as_slice()
        .iter()
        .filter(|s| s.degeneracy.elbow)
        .count();
    assert!(flagged >= 4, "{sols:?}");
    for s in sols.as_slice() {
        let (ep, er) = pose_error(&ik.base_from_tip(&s.q), &target);
        assert!(ep < 1e-7 && er < 1e-9, "{s:?}: {ep} {er}");
    }
}
