//! Integration tests: kinematics — FK against Robotics Toolbox, analytic IK round trips,
//! Jacobian, numeric IK on the seed's targets, QP refinement under joint limits.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use celldesign::kinematics::*;
use celldesign::math::{
    Iso3, Joints, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3, iso_from_xyz_rpy,
    pose_error_rt, rotation_log_rad, wrap_pi,
};
use celldesign::model::{JointLimits, RobotModel, RobotPreset};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_q(rng: &mut ChaCha8Rng, range_rad: f64) -> Joints {
    let mut q = [0.0; 6];
    for v in &mut q {
        *v = rng.random_range(-range_rad..range_rad);
    }
    q
}

/// Largest per-joint difference modulo 2π (rad).
fn joint_dist_mod_2pi(a: &Joints, b: &Joints) -> f64 {
    (0..6)
        .map(|i| wrap_pi(a[i] - b[i]).abs())
        .fold(0.0, f64::max)
}

fn pose_err(model: &RobotModel, q: &Joints, rot: &Matrix3<f64>, pos: &Vector3<f64>) -> (f64, f64) {
    let (r, p) = flange_rt(model, q);
    pose_error_rt(&r, &p, rot, pos)
}

// ---------------------------------------------------------------------------------
// FK

#[test]
fn fk_matches_robotics_toolbox_reference_csv_on_all_rows() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/ur10_fk_rtb.csv");
    let text = std::fs::read_to_string(path).unwrap();
    let model = RobotModel::ur10();
    let mut rows = 0;
    let mut worst = 0.0f64;
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let v: Vec<f64> = line.split(',').map(|s| s.trim().parse().unwrap()).collect();
        assert_eq!(v.len(), 18, "row {rows}");
        let q: Joints = v[..6].try_into().unwrap();
        let (r, p) = flange_rt(&model, &q);
        let got = rt_row12(&r, &p);
        let via_iso = pose_row12(&base_from_flange(&model, &q));
        for k in 0..12 {
            worst = worst.max((got[k] - v[6 + k]).abs());
            worst = worst.max((via_iso[k] - v[6 + k]).abs());
        }
        rows += 1;
    }
    assert_eq!(rows, 300);
    assert!(worst <= 1e-12, "worst element difference {worst:e}");
}

// ---------------------------------------------------------------------------------
// Analytic IK

/// Round trip on `n` random configurations: every solution reproduces the pose to
/// 1e-9 m / 1e-9 rad and the generating configuration is among them (mod 2π) unless a
/// solution is flagged degenerate. Returns (total solutions, flagged samples).
fn round_trip(preset: RobotPreset, n: usize, range_rad: f64, seed: u64) -> (usize, usize) {
    let model = RobotModel::from_preset(preset);
    let ik = UrIk::new(&model).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut total = 0;
    let mut flagged = 0;
    let mut worst_p = 0.0f64;
    let mut worst_r = 0.0f64;
    let mut worst_match = 0.0f64;
    for k in 0..n {
        let q = random_q(&mut rng, range_rad);
        let (rot, pos) = flange_rt(&model, &q);
        let sols = ik.solve_rt(&rot, &pos, q[5]);
        assert!(
            !sols.is_empty(),
            "{preset:?} sample {k}: no solution for {q:?}"
        );
        assert!(sols.unreachable.is_none());
        total += sols.len();
        for s in &sols {
            assert!(s.q.iter().all(|v| v.is_finite() && *v > -PI && *v <= PI));
            let (ep, er) = pose_err(&model, &s.q, &rot, &pos);
            worst_p = worst_p.max(ep);
            worst_r = worst_r.max(er);
            assert!(
                ep <= 1e-9 && er <= 1e-9,
                "{preset:?} sample {k} branch {}: {ep:e} m {er:e} rad",
                s.branch
            );
        }
        let best = sols
            .iter()
            .map(|s| joint_dist_mod_2pi(&s.q, &q))
            .fold(f64::INFINITY, f64::min);
        if sols.iter().any(|s| s.degeneracy.any()) {
            flagged += 1;
        } else {
            worst_match = worst_match.max(best);
            assert!(
                best <= 1e-7,
                "{preset:?} sample {k}: generating q not among solutions (best {best:e})"
            );
        }
    }
    eprintln!(
        "{preset:?}: {n} samples, {total} solutions, {flagged} flagged, worst {worst_p:e} m {worst_r:e} rad, worst joint match {worst_match:e}"
    );
    (total, flagged)
}

#[test]
fn ik_round_trip_ur10_10000_random_configurations_in_2pi() {
    let (total, flagged) = round_trip(RobotPreset::Ur10, 10_000, TAU, 1);
    // Every random configuration is reached by its own branch, usually by all eight.
    assert!(total >= 10_000 * 6, "only {total} solutions");
    assert_eq!(flagged, 0, "random samples should not hit a singularity");
}

#[test]
fn ik_round_trip_ur10_5000_random_configurations_in_pi() {
    round_trip(RobotPreset::Ur10, 5_000, PI, 2);
}

#[test]
fn ik_round_trip_ur3_ur5_ur10e() {
    for (i, preset) in [RobotPreset::Ur3, RobotPreset::Ur5, RobotPreset::Ur10e]
        .into_iter()
        .enumerate()
    {
        let (total, _) = round_trip(preset, 3_000, TAU, 10 + i as u64);
        assert!(total >= 3_000 * 6, "{preset:?}: only {total} solutions");
    }
}

#[test]
fn ik_every_branch_label_appears_once_per_target() {
    let model = RobotModel::ur10();
    let ik = UrIk::new(&model).unwrap();
    let q = [0.4, -1.0, 1.2, -1.5, -1.3, 0.2];
    let sols = ik.solve(&base_from_flange(&model, &q), 0.0);
    assert_eq!(sols.len(), 8);
    let labels: Vec<&str> = sols.iter().map(|s| s.branch.label()).collect();
    assert_eq!(
        labels,
        [
            "L-U-N", "L-U-F", "L-D-N", "L-D-F", "R-U-N", "R-U-F", "R-D-N", "R-D-F"
        ]
    );
    // Branch semantics: wrist N ⇔ q5 ≥ 0; elbow U on L ⇔ q3 ≥ 0, on R ⇔ q3 ≤ 0.
    for s in &sols {
        assert_eq!(
            s.branch.wrist == Wrist::NoFlip,
            s.q[4] >= 0.0,
            "{}",
            s.branch
        );
        let up = s.branch.elbow == Elbow::Up;
        match s.branch.shoulder {
            Shoulder::Left => assert_eq!(up, s.q[2] >= 0.0),
            Shoulder::Right => assert_eq!(up, s.q[2] <= 0.0),
        }
    }
}

#[test]
fn ik_wrist_singularity_is_flagged_and_uses_the_q6_hint() {
    let model = RobotModel::ur10();
    let ik = UrIk::new(&model).unwrap();
    let q = [0.4, -1.0, 1.2, -1.5, 0.0, 0.7];
    let (rot, pos) = flange_rt(&model, &q);
    for hint in [0.0, 0.7, -2.0] {
        let sols = ik.solve_rt(&rot, &pos, hint);
        assert_eq!(sols.len(), 8);
        let mut flagged = 0;
        for s in &sols {
            // The wrist is singular on the generating shoulder branch only: the other
            // θ1 puts the joint-2 axis elsewhere, so z6·z1 ≠ ±1 there.
            let same_shoulder = wrap_pi(s.q[0] - q[0]).abs() < 1e-9;
            assert_eq!(s.degeneracy.wrist, same_shoulder, "{}", s.branch);
            if s.degeneracy.wrist {
                flagged += 1;
                assert!((s.q[5] - wrap_pi(hint)).abs() < 1e-15);
            }
            let (ep, er) = pose_err(&model, &s.q, &rot, &pos);
            assert!(ep <= 1e-12 && er <= 1e-12, "{ep:e} {er:e}");
        }
        assert_eq!(flagged, 4);
    }
    // With the generating q6 as hint, the generating configuration is a solution.
    let sols = ik.solve_rt(&rot, &pos, q[5]);
    let best = sols
        .iter()
        .map(|s| joint_dist_mod_2pi(&s.q, &q))
        .fold(f64::INFINITY, f64::min);
    assert!(best < 1e-12, "{best:e}");
}

#[test]
fn ik_elbow_singularity_is_flagged_and_reproduces_the_pose() {
    let model = RobotModel::ur10();
    let ik = UrIk::new(&model).unwrap();
    for q in [
        [0.4, -1.0, 0.0, -1.5, 1.0, 0.7],
        [-2.0, 0.3, 0.0, 0.5, -2.0, 3.0],
    ] {
        let (rot, pos) = flange_rt(&model, &q);
        let sols = ik.solve_rt(&rot, &pos, 0.0);
        assert!(!sols.is_empty());
        let own: Vec<_> = sols
            .iter()
            .filter(|s| joint_dist_mod_2pi(&s.q, &q) < 1e-6)
            .collect();
        assert!(!own.is_empty(), "generating q missing");
        assert!(own.iter().all(|s| s.degeneracy.elbow));
        for s in &sols {
            let (ep, er) = pose_err(&model, &s.q, &rot, &pos);
            assert!(ep <= 1e-9 && er <= 1e-9, "{}: {ep:e} {er:e}", s.branch);
        }
    }
}

#[test]
fn ik_shoulder_singularity_is_flagged_and_branches_merge() {
    let model = RobotModel::ur10();
    let ik = UrIk::new(&model).unwrap();
    let [_, a2, a3, ..] = model.lengths_m();
    // Wrist centre on the shoulder plane: a2·c2 + a3·c23 + d5·s234 = 0. Pick q3, q4
    // and solve for q2 with s234 = 0 (q4 = −q2 − q3): tan q2 = (a2 + a3·c3)/(a3·s3).
    let q3: f64 = 1.1;
    let q2 = ((a2 + a3 * q3.cos()) / (a3 * q3.sin())).atan();
    let q = [0.3, q2, q3, -q2 - q3, 0.9, -0.4];
    let s = singularity_distances(&model, &q);
    assert!(s.shoulder_m < 1e-15, "{}", s.shoulder_m);
    assert!(manipulability_flange(&model, &q) < 1e-14);
    let (rot, pos) = flange_rt(&model, &q);
    let sols = ik.solve_rt(&rot, &pos, 0.0);
    // Here the wrist-flip branches are out of reach (flipping the wrist moves the
    // frame-4 origin by 2·d5 along x1); the four no-flip ones remain.
    assert_eq!(sols.len(), 4);
    assert!(sols.iter().all(|s| s.degeneracy.shoulder));
    for s in &sols {
        let (ep, er) = pose_err(&model, &s.q, &rot, &pos);
        assert!(ep <= 1e-9 && er <= 1e-9, "{}: {ep:e} {er:e}", s.branch);
    }
    // Left and right shoulder solutions coincide pairwise (to the √ε conditioning of
    // θ1); the elbow names swap, as the wrist centre is on the mirror plane: L-U = R-D.
    for l in sols.iter().filter(|s| s.branch.shoulder == Shoulder::Left) {
        let partner = Branch::new(
            Shoulder::Right,
            match l.branch.elbow {
                Elbow::Up => Elbow::Down,
                Elbow::Down => Elbow::Up,
            },
            l.branch.wrist,
        );
        let r = sols.get(partner).unwrap();
        assert!(
            joint_dist_mod_2pi(&l.q, &r.q) < 1e-6,
            "{} vs {}",
            l.branch,
            r.branch
        );
    }
    assert!(
        sols.iter().any(|s| joint_dist_mod_2pi(&s.q, &q) < 1e-6),
        "generating q missing"
    );
}

#[test]
fn ik_unreachable_beyond_reach_reports_the_distance() {
    let model = RobotModel::ur10();
    let ik = UrIk::new(&model).unwrap();
    let [d1, a2, a3, d4, d5, d6] = model.lengths_m();
    // Tool pointing down, wrist centre at (x, 0, z). Then z4 is horizontal and along
    // ±x1, so the frame-4 origin sits at radial |s| ∓ d5 (s = sqrt(x² − d4²)) and height
    // z − d1 in the arm plane; the closest branch misses by hypot(|s| − d5, z − d1) − reach.
    let rot =
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_axis_angle(&Vector3::x_axis(), PI));
    for (x, z) in [(2.0, 0.5), (1.3, 0.9), (1.0, -0.8)] {
        let target = Iso3::from_parts(Translation3::new(x, 0.0, z - d6), rot);
        let sols = ik.solve(&target, 0.0);
        assert!(sols.is_empty(), "({x}, {z}): {} solutions", sols.len());
        let miss = sols.unreachable.unwrap();
        assert_eq!(miss.cause, UnreachableCause::BeyondArmReach);
        let s = (x * x - d4 * d4).sqrt();
        let expect = (s - d5).hypot(z - d1) - (a2.abs() + a3.abs());
        assert!(
            (miss.by_m - expect).abs() < 1e-12,
            "({x}, {z}): {} vs {expect}",
            miss.by_m
        );
    }
    // Just inside the reach on the best branch: solutions exist.
    let (x, z) = (1.0, 0.5);
    let s = (x * x - d4 * d4).sqrt();
    let scale = 0.999 * (a2.abs() + a3.abs()) / (s - d5).hypot(z - d1);
    let target = Iso3::from_parts(
        Translation3::new(
            ((s - d5) * scale + d5).hypot(d4),
            0.0,
            (z - d1) * scale + d1 - d6,
        ),
        rot,
    );
    let sols = ik.solve(&target, 0.0);
    assert!(!sols.is_empty() && sols.unreachable.is_none());
}

#[test]
fn ik_wrist_centre_on_the_base_axis_is_unreachable_by_d4() {
    let model = RobotModel::ur10();
    let ik = UrIk::new(&model).unwrap();
    let [_, _, _, d4, _, d6] = model.lengths_m();
    // Tool pointing down (z6 = −z), wrist centre at (0, 0, 0.5).
    let rot =
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_axis_angle(&Vector3::x_axis(), PI));
    let target = Iso3::from_parts(Translation3::new(0.0, 0.0, 0.5 - d6), rot);
    let sols = ik.solve(&target, 0.0);
    assert!(sols.is_empty());
    let miss = sols.unreachable.unwrap();
    assert_eq!(miss.cause, UnreachableCause::InsideShoulderCylinder);
    assert!((miss.by_m - d4).abs() < 1e-12, "{}", miss.by_m);
    // 1 mm off the axis: still inside the cylinder, by d4 − 1 mm.
    let target = Iso3::from_parts(Translation3::new(0.001, 0.0, 0.5 - d6), rot);
    let miss = ik.solve(&target, 0.0).unreachable.unwrap();
    assert!((miss.by_m - (d4 - 0.001)).abs() < 1e-12);
}

#[test]
fn ik_rejects_a_non_ur_dh_table_with_a_typed_error() {
    let mut model = RobotModel::ur10();
    model.dh[3].alpha_rad = 0.0;
    let err = UrIk::new(&model).unwrap_err();
    assert!(matches!(
        err,
        KinematicsError::NotUrLayout {
            joint: 4,
            field: "alpha_rad",
            ..
        }
    ));
}

#[test]
fn ik_tcp_target_round_trips() {
    let model = RobotModel::ur10();
    let flange_from_tcp = iso_from_xyz_rpy([0.0, 0.02, 0.18], [0.0, 0.1, 0.3]);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..500 {
        let q = random_q(&mut rng, PI);
        let base_from_tcp = base_from_tcp(&model, &q, &flange_from_tcp);
        let sols = ik_analytic_tcp(&model, &base_from_tcp, &flange_from_tcp, 0.0).unwrap();
        assert!(!sols.is_empty());
        for s in &sols {
            let got = celldesign::kinematics::base_from_tcp(&model, &s.q, &flange_from_tcp);
            let (ep, er) = pose_error_rt(
                got.rotation.to_rotation_matrix().matrix(),
                &got.translation.vector,
                base_from_tcp.rotation.to_rotation_matrix().matrix(),
                &base_from_tcp.translation.vector,
            );
            assert!(ep <= 1e-9 && er <= 1e-9, "{ep:e} {er:e}");
        }
    }
}

#[test]
fn limit_mapping_gives_every_equivalent_inside_the_limits() {
    let model = RobotModel::ur10();
    let ik = UrIk::new(&model).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut out = Vec::new();
    for _ in 0..200 {
        let q = random_q(&mut rng, PI);
        let (rot, pos) = flange_rt(&model, &q);
        let sols = ik.solve_rt(&rot, &pos, 0.0);
        out.clear();
        let n = push_limit_equivalents(&sols, &model.limits, &mut out);
        // ±360° joints: every principal value q ∈ (−π, π] has exactly two equivalents in
        // [−2π, 2π] (q and q ∓ 2π; q = 0 would have three, which random draws never hit),
        // so 2⁶ = 64 per solution.
        assert_eq!(n, 64 * sols.len());
        assert!(n > 8);
        for (qq, _) in &out {
            assert!(model.limits.contains(qq));
            let (ep, er) = pose_err(&model, qq, &rot, &pos);
            assert!(ep <= 1e-9 && er <= 1e-9);
        }
    }
    // Tight limits: only what fits.
    let mut lim = model.limits;
    lim.lower_rad = [-1.0, -3.0, -3.0, -3.0, -3.0, -3.0];
    lim.upper_rad = [1.0, 3.0, 3.0, 3.0, 3.0, 3.0];
    let q = [0.5, -0.5, 0.5, -0.5, 0.5, -0.5];
    assert_eq!(limit_equivalents(&q, &lim).count(), 1);
    lim.upper_rad[5] = 6.0;
    let v: Vec<_> = limit_equivalents(&q, &lim).collect();
    assert_eq!(v.len(), 2);
    assert!((v[1][5] - (-0.5 + TAU)).abs() < 1e-15);
}

#[test]
fn nearest_solution_matches_brute_force_and_recovers_the_seed_branch() {
    let model = RobotModel::ur10();
    let ik = UrIk::new(&model).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut out = Vec::new();
    for _ in 0..500 {
        let q = random_q(&mut rng, TAU);
        let (rot, pos) = flange_rt(&model, &q);
        let sols = ik.solve_rt(&rot, &pos, q[5]);
        let mut weights = [0.0; 6];
        for w in &mut weights {
            *w = rng.random_range(0.1..3.0);
        }
        // Seed a little off the generating configuration: the nearest is q itself.
        let mut seed = q;
        for v in &mut seed {
            *v += rng.random_range(-0.05..0.05);
        }
        let near = nearest_solution(&sols, &model.limits, &seed, &weights).unwrap();
        let d_gen = (0..6).map(|i| (near.q[i] - q[i]).abs()).fold(0.0, f64::max);
        assert!(d_gen < 1e-7, "nearest is not the generating q: {d_gen:e}");
        // Brute force over every limit-mapped equivalent.
        out.clear();
        push_limit_equivalents(&sols, &model.limits, &mut out);
        let brute = out
            .iter()
            .map(|(qq, _)| {
                (0..6)
                    .map(|i| weights[i] * (qq[i] - seed[i]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .fold(f64::INFINITY, f64::min);
        assert!((brute - near.distance_rad).abs() < 1e-12);
        // Far seeds too: still the brute-force optimum.
        let far = random_q(&mut rng, TAU);
        let near = nearest_solution(&sols, &model.limits, &far, &weights).unwrap();
        let brute = out
            .iter()
            .map(|(qq, _)| {
                (0..6)
                    .map(|i| weights[i] * (qq[i] - far[i]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .fold(f64::INFINITY, f64::min);
        assert!((brute - near.distance_rad).abs() < 1e-12);
        assert!(model.limits.contains(&near.q));
    }
}

// ---------------------------------------------------------------------------------
// Jacobian and singularities

#[test]
fn jacobian_matches_finite_differences_of_fk() {
    let model = RobotModel::ur10();
    let flange_from_tcp = iso_from_xyz_rpy([0.01, 0.0, 0.2], [0.2, 0.0, -0.3]);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let h = 1e-6;
    for _ in 0..200 {
        let q = random_q(&mut rng, PI);
        for (j, tcp) in [
            (jacobian_flange(&model, &q), Iso3::identity()),
            (jacobian_tcp(&model, &q, &flange_from_tcp), flange_from_tcp),
        ] {
            for i in 0..6 {
                let mut qp = q;
                let mut qm = q;
                qp[i] += h;
                qm[i] -= h;
                let tp = base_from_tcp(&model, &qp, &tcp);
                let tm = base_from_tcp(&model, &qm, &tcp);
                let v = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
                let rp = tp.rotation.to_rotation_matrix().into_inner();
                let rm = tm.rotation.to_rotation_matrix().into_inner();
                let w = rotation_log_rad(&(rp * rm.transpose())) / (2.0 * h);
                let col = j.column(i);
                let lin = Vector3::new(col[0], col[1], col[2]);
                let ang = Vector3::new(col[3], col[4], col[5]);
                assert!(
                    (v - lin).norm() < 1e-8,
                    "lin joint {i}: {}",
                    (v - lin).norm()
                );
                assert!(
                    (w - ang).norm() < 1e-8,
                    "ang joint {i}: {}",
                    (w - ang).norm()
                );
            }
        }
    }
}

#[test]
fn manipulability_vanishes_at_wrist_and_elbow_singularities() {
    let model = RobotModel::ur10();
    let generic = [0.4, -1.0, 1.2, -1.5, 1.0, 0.7];
    let m0 = manipulability_flange(&model, &generic);
    assert!(m0 > 1e-3, "generic manipulability {m0}");
    let mut wrist = generic;
    wrist[4] = 0.0;
    let mut elbow = generic;
    elbow[2] = 0.0;
    let mut folded = generic;
    folded[2] = PI;
    for q in [wrist, elbow, folded] {
        let m = manipulability_flange(&model, &q);
        assert!(m < 1e-15, "{q:?}: {m:e}");
        // And via sqrt(det(J·Jᵀ)) literally.
        let j = jacobian_flange(&model, &q);
        let lit = (j * j.transpose()).determinant().max(0.0).sqrt();
        assert!(lit < 1e-7, "{lit:e}");
    }
    let s = singularity_distances(&model, &wrist);
    assert!(s.wrist == 0.0 && s.elbow > 0.9);
    let s = singularity_distances(&model, &elbow);
    assert!(s.elbow == 0.0 && s.wrist > 0.8);
    // Near the wrist singularity the manipulability is linear in |sin q5|.
    let mut near = generic;
    near[4] = 1e-3;
    let ratio = manipulability_flange(&model, &near) / m0;
    assert!((ratio - 1e-3f64.sin() / 1.0f64.sin()).abs() < 1e-12);
}

// ---------------------------------------------------------------------------------
// Numeric IK on the seed's targets

/// Tool pointing down: ZYX Euler θz = π/2, θy = π, θx = 0, i.e. R = Rz(π/2)·Ry(π).
fn seed_target(xyz: [f64; 3]) -> Iso3 {
    let r = Rotation3::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), PI);
    Iso3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

/// The seed's drop targets and pick poses at z = 0.405 (TCP = flange here). The last
/// three are where BFGS from q0 = 0 really fails: found by running a 9 × 5 grid of pick
/// positions (x ∈ [−0.4, 0.4], y ∈ [−1.0, −0.6], 0.1 m steps); those three are its only
/// failures, all at the far edge y = −1.0.
const SEED_TARGETS: [(&str, [f64; 3]); 9] = [
    ("red drop", [0.9, 0.0, 0.65]),
    ("blue drop", [0.001, 0.9, 0.65]),
    ("green drop", [-0.9, 0.0, 0.65]),
    ("pick centre", [0.0, -0.8, 0.405]),
    ("pick +x", [0.2, -0.7, 0.405]),
    ("pick -x", [-0.2, -0.9, 0.405]),
    ("pick far +x", [0.3, -1.0, 0.405]),
    ("pick far -x", [-0.3, -1.0, 0.405]),
    ("pick far -x2", [-0.4, -1.0, 0.405]),
];

#[test]
fn bfgs_from_zero_fails_where_it_really_does_and_analytic_seeds_fix_it() {
    let model = RobotModel::ur10();
    let settings = BfgsSettings::default();
    let mut failed = Vec::new();
    let mut outside_limits = Vec::new();
    for (name, xyz) in SEED_TARGETS {
        let target = seed_target(xyz);
        let res = ik_bfgs(&model, &target, &[0.0; 6], &settings);
        // Residuals are honest: they are what FK gives at the returned q.
        let (r, p) = flange_rt(&model, &res.q);
        let rt = target.rotation.to_rotation_matrix().into_inner();
        let (ep, er) = pose_error_rt(&r, &p, &rt, &target.translation.vector);
        assert!((ep - res.pos_err_m).abs() < 1e-15 && (er - res.rot_err_rad).abs() < 1e-15);
        if res.converged {
            assert_eq!(res.reason, StopReason::Converged);
            assert!(res.pos_err_m <= 1e-6 && res.rot_err_rad <= 1e-6);
            if !model.limits.contains(&res.q) {
                outside_limits.push(name);
            }
        } else {
            // A real failure: centimetres off, not a tolerance quibble.
            assert!(res.pos_err_m > 1e-2, "{name}: {res:?}");
            failed.push((name, res.reason));
        }
    }
    // Which poses fail is robust; the stop reason at a failure (local minimum, a line
    // search that makes no progress, or the iteration cap) depends on the last bits of
    // the FK rounding, so it is not pinned.
    let names: Vec<&str> = failed.iter().map(|(n, _)| *n).collect();
    assert_eq!(
        names,
        ["pick far +x", "pick far -x", "pick far -x2"],
        "{failed:?}"
    );
    assert!(failed.iter().all(|(_, r)| *r != StopReason::Converged));
    // Unconstrained, it also "succeeds" by winding joints past ±360° on two drops:
    // the seed's "out of its region" symptom.
    assert_eq!(outside_limits, ["red drop", "blue drop"]);

    // Seeded from the analytic branch nearest to q0 = 0, BFGS converges on every target:
    // exactly (0 iterations) from the analytic solution, and from that solution rounded
    // to 0.01 rad (a hand-typed seed) without leaving the branch.
    for (name, xyz) in SEED_TARGETS {
        let target = seed_target(xyz);
        let sols = ik_analytic(&model, &target, 0.0).unwrap();
        let near = nearest_solution(&sols, &model.limits, &[0.0; 6], &[1.0; 6]).unwrap();
        let exact = ik_bfgs(&model, &target, &near.q, &settings);
        assert!(
            exact.converged && exact.iterations == 0,
            "{name}: {exact:?}"
        );
        let mut rounded = near.q;
        for v in &mut rounded {
            *v = (*v * 100.0).round() / 100.0;
        }
        let res = ik_bfgs(&model, &target, &rounded, &settings);
        assert!(res.converged, "{name} from {}: {res:?}", near.branch);
        assert!(res.pos_err_m <= 1e-6 && res.rot_err_rad <= 1e-6);
        let moved = (0..6)
            .map(|i| (res.q[i] - near.q[i]).abs())
            .fold(0.0, f64::max);
        assert!(moved < 0.02, "{name}: left the branch ({moved})");
        // DLS from the same rounded seed reaches 1e-10.
        let dls = ik_dls(&model, &target, &rounded, &DlsSettings::default());
        assert!(dls.converged && dls.pos_err_m <= 1e-10 && dls.rot_err_rad <= 1e-10);
    }
}

// ---------------------------------------------------------------------------------
// QP refinement

fn random_tight_limits(rng: &mut ChaCha8Rng, centre: &Joints) -> JointLimits {
    let mut lim = RobotModel::ur10().limits;
    for (i, c) in centre.iter().enumerate() {
        let below = rng.random_range(0.05..0.5);
        let above = rng.random_range(0.05..0.5);
        lim.lower_rad[i] = c - below;
        lim.upper_rad[i] = c + above;
    }
    lim
}

fn weighted_cost(
    model: &RobotModel,
    q: &Joints,
    rt: &Matrix3<f64>,
    pt: &Vector3<f64>,
    w: f64,
) -> f64 {
    let (r, p) = flange_rt(model, q);
    let e = pose_error_twist(&r, &p, rt, pt);
    (0..3).map(|i| e[i] * e[i]).sum::<f64>() + w * w * (3..6).map(|i| e[i] * e[i]).sum::<f64>()
}

/// First-order optimality (KKT) of the weighted cost inside the box at `q`: free joints
/// have zero gradient, joints at a limit have their gradient pointing outward.
fn assert_kkt(
    model: &RobotModel,
    q: &Joints,
    rt: &Matrix3<f64>,
    pt: &Vector3<f64>,
    w: f64,
    what: &str,
) {
    let h = 1e-7;
    let tol = 1e-7;
    for i in 0..6 {
        let mut qp = *q;
        let mut qm = *q;
        qp[i] += h;
        qm[i] -= h;
        let g = (weighted_cost(model, &qp, rt, pt, w) - weighted_cost(model, &qm, rt, pt, w))
            / (2.0 * h);
        let at_lower = q[i] - model.limits.lower_rad[i] <= 1e-9;
        let at_upper = model.limits.upper_rad[i] - q[i] <= 1e-9;
        if at_lower {
            assert!(g >= -tol, "{what} joint {i} at lower: g = {g:e}");
        } else if at_upper {
            assert!(g <= tol, "{what} joint {i} at upper: g = {g:e}");
        } else {
            assert!(g.abs() <= tol, "{what} joint {i} free: g = {g:e}");
        }
    }
}

/// Refines from `q_true` perturbed by up to `perturb_rad` inside random tight limits
/// (width 0.1–1.0 rad) that contain `q_true`, with and without forcing every step through
/// clarabel. Returns (runs, converged, clarabel solves).
fn refine_feasible(cases: usize, perturb_rad: f64, seed: u64) -> (usize, usize, usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let w = RefineSettings::default().rot_weight_m_per_rad;
    let mut lazy = QpRefiner::new(RefineSettings::default()).unwrap();
    let mut forced = QpRefiner::new(RefineSettings {
        force_qp: true,
        ..RefineSettings::default()
    })
    .unwrap();
    let (mut runs, mut converged, mut qp_solves) = (0, 0, 0);
    for k in 0..cases {
        let q_true = random_q(&mut rng, PI);
        let mut model = RobotModel::ur10();
        model.limits = random_tight_limits(&mut rng, &q_true);
        let mut start = q_true;
        for v in &mut start {
            *v += rng.random_range(-perturb_rad..perturb_rad);
        }
        let (rt, pt) = flange_rt(&model, &q_true);
        for refiner in [&mut lazy, &mut forced] {
            let res = refiner.refine_rt(&model, &rt, &pt, &start);
            runs += 1;
            qp_solves += res.qp_solves;
            assert!(
                model.limits.contains(&res.q),
                "case {k}: left the limits {res:?}"
            );
            assert_eq!(res.qp_failures, 0, "case {k}");
            let (ep, er) = pose_err(&model, &res.q, &rt, &pt);
            assert!((ep - res.pos_err_m).abs() < 1e-16 && (er - res.rot_err_rad).abs() < 1e-16);
            if res.converged {
                converged += 1;
                assert!(res.pos_err_m <= 1e-10 && res.rot_err_rad <= 1e-10);
            } else {
                // Honest failure: a constrained stationary point, not a give-up.
                assert_eq!(res.reason, RefineStop::Stationary, "case {k}: {res:?}");
                assert!(res.at_limit.iter().any(|&a| a), "case {k}: {res:?}");
                assert_kkt(&model, &res.q, &rt, &pt, w, &format!("case {k}"));
            }
        }
    }
    (runs, converged, qp_solves)
}

#[test]
fn qp_refine_stays_in_tight_random_limits_and_reaches_1e_10_when_feasible() {
    // Close starts (±0.05 rad): every run reaches 1e-10.
    let (runs, converged, qp_solves) = refine_feasible(300, 0.05, 11);
    assert_eq!(converged, runs);
    assert!(qp_solves >= 300, "forced refiner must go through clarabel");
    // Far starts (±0.3 rad, comparable to the box widths): a few runs stop at a
    // constrained local minimum on a limit; those are checked to satisfy KKT above.
    let (runs, converged, _) = refine_feasible(300, 0.3, 21);
    eprintln!("far starts: {converged}/{runs} converged");
    assert!(converged * 100 >= runs * 97, "{converged}/{runs}");
}

#[test]
fn qp_refine_returns_the_nearest_feasible_point_when_a_limit_blocks_the_target() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let settings = RefineSettings::default();
    let w = settings.rot_weight_m_per_rad;
    let mut refiner = QpRefiner::new(settings).unwrap();
    for k in 0..100 {
        let q_true = random_q(&mut rng, PI);
        let mut model = RobotModel::ur10();
        model.limits = random_tight_limits(&mut rng, &q_true);
        // Joint j's range stops short of q_true by 0.05..0.2 rad (its 2π equivalents are
        // far outside the tight range too).
        let j = rng.random_range(0..6);
        let gap = rng.random_range(0.05..0.2);
        if rng.random_bool(0.5) {
            model.limits.upper_rad[j] = q_true[j] - gap;
            model.limits.lower_rad[j] = q_true[j] - gap - 0.4;
        } else {
            model.limits.lower_rad[j] = q_true[j] + gap;
            model.limits.upper_rad[j] = q_true[j] + gap + 0.4;
        }
        let (rt, pt) = flange_rt(&model, &q_true);
        let res = refiner.refine_rt(&model, &rt, &pt, &q_true);
        assert!(model.limits.contains(&res.q), "case {k}");
        assert!(
            !res.converged,
            "case {k}: converged through a limit? {res:?}"
        );
        assert_eq!(res.reason, RefineStop::Stationary, "case {k}: {res:?}");
        assert!(
            res.at_limit[j],
            "case {k}: blocking joint {j} not at its limit {res:?}"
        );
        assert!(
            res.pos_err_m + w * res.rot_err_rad > 1e-4,
            "case {k}: {res:?}"
        );
        let (ep, er) = pose_err(&model, &res.q, &rt, &pt);
        assert!((ep - res.pos_err_m).abs() < 1e-16 && (er - res.rot_err_rad).abs() < 1e-16);
        assert_kkt(&model, &res.q, &rt, &pt, w, &format!("case {k}"));
    }
}

#[test]
fn qp_refine_polishes_analytic_solutions_without_iterating() {
    let model = RobotModel::ur10();
    let ik = UrIk::new(&model).unwrap();
    let mut refiner = QpRefiner::new(RefineSettings::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for _ in 0..200 {
        let q = random_q(&mut rng, TAU);
        let (rt, pt) = flange_rt(&model, &q);
        for s in &ik.solve_rt(&rt, &pt, q[5]) {
            let res = refiner.refine_rt(&model, &rt, &pt, &s.q);
            assert!(res.converged && res.iterations == 0 && res.qp_solves == 0);
            assert_eq!(res.q, s.q);
        }
    }
}
