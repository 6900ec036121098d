//! Integration tests: URDF import (issue 21) — the test robots of tests/data/robots/
//! against independent references: the UR10 URDF against the built-in DH preset, every
//! robot's FK against Robotics Toolbox's URDF loader, the classification against the
//! published OPW parameters, and the OPW IK against the numeric IK from many seeds.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use celldesign::kinematics::*;
use celldesign::math::{Iso3, Joints, pose_error_rt, wrap_pi};
use celldesign::model::RobotModel;
use celldesign::robot_desc::{LoadOptions, RobotDescription, load_urdf};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn robots_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/robots")
}

fn load(name: &str) -> RobotDescription {
    let options = LoadOptions {
        package_dirs: vec![robots_dir()],
        ..LoadOptions::default()
    };
    load_urdf(&robots_dir().join(format!("{name}.urdf")), &options).unwrap()
}

fn random_q(rng: &mut ChaCha8Rng, range_rad: f64) -> Joints {
    std::array::from_fn(|_| rng.random_range(-range_rad..range_rad))
}

fn dist_mod_2pi(a: &Joints, b: &Joints) -> f64 {
    (0..6)
        .map(|i| wrap_pi(a[i] - b[i]).abs())
        .fold(0.0, f64::max)
}

#[test]
fn urdf_ur10_matches_the_built_in_preset_on_random_q() {
    let d = load("ur10");
    let model = RobotModel::ur10();
    let mut rng = ChaCha8Rng::seed_from_u64(2101);
    let mut worst = 0.0f64;
    for _ in 0..2000 {
        let q = random_q(&mut rng, 2.0 * PI);
        let (r0, p0) = flange_rt(&model, &q);
        let (r1, p1) = chain_rt(&d.chain, &q);
        worst = worst.max((r0 - r1).amax()).max((p0 - p1).amax());
    }
    println!("ur10.urdf vs the ur10 preset: worst element difference {worst:e}");
    assert!(worst < 1e-12, "worst {worst:e}");
}

#[test]
fn urdf_fk_matches_robotics_toolbox_on_every_row() {
    let text = std::fs::read_to_string(robots_dir().join("urdf_fk_rtb.csv")).unwrap();
    let robots: Vec<(&str, RobotDescription)> = ["ur10", "kr6_r700", "offset_wrist"]
        .into_iter()
        .map(|n| (n, load(n)))
        .collect();
    let mut rows = [0usize; 3];
    let mut worst = [0.0f64; 3];
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let mut cells = line.split(',');
        let name = cells.next().unwrap();
        let v: Vec<f64> = cells.map(|s| s.parse().unwrap()).collect();
        assert_eq!(v.len(), 18, "{line}");
        let k = robots.iter().position(|(n, _)| *n == name).unwrap();
        let q: Joints = v[..6].try_into().unwrap();
        let (r, p) = chain_rt(&robots[k].1.chain, &q);
        let got = rt_row12(&r, &p);
        for i in 0..12 {
            worst[k] = worst[k].max((got[i] - v[6 + i]).abs());
        }
        rows[k] += 1;
    }
    println!(
        "FK vs Robotics Toolbox (ur10, kr6_r700, offset_wrist): worst {:e}, {:e}, {:e}",
        worst[0], worst[1], worst[2]
    );
    assert_eq!(rows, [100; 3]);
    for w in worst {
        assert!(w <= 1e-12, "worst element difference {w:e}");
    }
}

#[test]
fn urdf_classes_follow_the_geometry() {
    let tol = ClassifyTolerances::default();
    assert_eq!(
        classify_chain(&load("ur10").chain, &tol),
        ChainClass::UrType
    );
    let class = classify_chain(&load("offset_wrist").chain, &tol);
    let ChainClass::General { opw, ur } = class else {
        panic!("{class:?}");
    };
    assert_eq!(opw.condition, AxisCondition::Intersect(4, 5));
    assert!((opw.value - 0.03).abs() < 1e-12, "{opw}");
    // The KR6-like shoulder is offset (a1 = 0.025 m): not the UR layout either.
    assert_eq!(ur.condition, AxisCondition::Intersect(1, 2));
    assert!((ur.value - 0.025).abs() < 1e-12, "{ur}");
    assert_eq!(class.name(), "general");
}

#[test]
fn urdf_kr6_gives_back_the_published_opw_parameters() {
    let class = classify_chain(&load("kr6_r700").chain, &ClassifyTolerances::default());
    let ChainClass::Opw(fit) = class else {
        panic!("{class:?}");
    };
    let got = fit.ik.params();
    let want = opw_kuka_kr6_r700_sixx();
    let lengths = |p: &OpwParameters| [p.a1_m, p.a2_m, p.b_m, p.c1_m, p.c2_m, p.c3_m, p.c4_m];
    for (a, b) in lengths(got).into_iter().zip(lengths(&want)) {
        assert!((a - b).abs() < 1e-12, "{got:?}");
    }
    assert_eq!(got.signs, want.signs);
    for i in 0..6 {
        assert!(
            (got.offsets_rad[i] - want.offsets_rad[i]).abs() < 1e-12,
            "{got:?}"
        );
    }
    // tool0 is the OPW flange and the base frame the OPW frame.
    let (p, r) = celldesign::math::pose_error(fit.ik.flange_from_tip(), &Iso3::identity());
    assert!(p < 1e-12 && r < 1e-7, "{:?}", fit.ik.flange_from_tip());
    println!(
        "kr6_r700 OPW fit: {:e} m, {:e} rad",
        fit.max_pos_err_m, fit.max_rot_err_rad
    );
    assert!(fit.max_pos_err_m < 1e-12 && fit.max_rot_err_rad < 1e-12);
}

fn kr6_ik() -> (RobotDescription, OpwIk) {
    let d = load("kr6_r700");
    let ChainClass::Opw(fit) = classify_chain(&d.chain, &ClassifyTolerances::default()) else {
        panic!("kr6_r700 is not OPW");
    };
    (d, fit.ik)
}

#[test]
fn urdf_kr6_opw_ik_round_trips_every_branch_through_the_chain_fk() {
    let (d, ik) = kr6_ik();
    let mut rng = ChaCha8Rng::seed_from_u64(2102);
    let (mut worst, mut solutions, mut poses) = (0.0f64, 0usize, 0usize);
    for _ in 0..2000 {
        let q = random_q(&mut rng, PI);
        let (rt, pt) = chain_rt(&d.chain, &q);
        let sols = ik.solve_rt(&rt, &pt, q[5]);
        assert!(!sols.is_empty(), "{q:?}");
        let mut found = false;
        for s in sols.as_slice() {
            let (r, p) = chain_rt(&d.chain, &s.q);
            let (ep, er) = pose_error_rt(&r, &p, &rt, &pt);
            worst = worst.max(ep).max(er);
            found |= dist_mod_2pi(&s.q, &q) < 1e-7;
        }
        assert!(found, "{q:?} not among {:?}", sols.as_slice());
        solutions += sols.len();
        poses += 1;
    }
    println!("kr6 OPW IK: {poses} poses, {solutions} solutions, worst pose error {worst:e}");
    assert!(worst < 1e-9, "worst {worst:e}");
    assert!(solutions >= 4 * poses);
}

#[test]
fn urdf_kr6_opw_ik_has_every_solution_the_numeric_ik_finds() {
    let (d, ik) = kr6_ik();
    let mut rng = ChaCha8Rng::seed_from_u64(2103);
    let settings = DlsSettings::default();
    let (mut numeric_distinct, mut opw_total, mut missed, mut converged) = (0, 0, 0, 0);
    for _ in 0..40 {
        let q = random_q(&mut rng, PI);
        let (rt, pt) = chain_rt(&d.chain, &q);
        let target = iso_from_rt(&rt, &pt);
        let sols = ik.solve_rt(&rt, &pt, q[5]);
        opw_total += sols.len();
        let mut seen: Vec<Joints> = Vec::new();
        for _ in 0..100 {
            let q0 = random_q(&mut rng, PI);
            let res = chain_ik_dls(&d.chain, &target, &q0, &settings);
            if !res.converged {
                continue;
            }
            converged += 1;
            if !sols
                .as_slice()
                .iter()
                .any(|s| dist_mod_2pi(&s.q, &res.q) < 1e-6)
            {
                missed += 1;
                eprintln!("numeric {:?} not among {:?}", res.q, sols.as_slice());
            }
            if !seen.iter().any(|s| dist_mod_2pi(s, &res.q) < 1e-6) {
                seen.push(res.q);
            }
        }
        numeric_distinct += seen.len();
    }
    println!(
        "kr6: numeric IK from 100 seeds × 40 poses: {converged} converged runs, \
         {numeric_distinct} distinct solutions (OPW: {opw_total}), {missed} not among OPW's"
    );
    assert_eq!(missed, 0);
    assert!(numeric_distinct > 40 * 4, "{numeric_distinct}");
}

#[test]
fn urdf_offset_wrist_is_solved_numerically() {
    let d = load("offset_wrist");
    let mut rng = ChaCha8Rng::seed_from_u64(2104);
    let q = random_q(&mut rng, PI);
    let (rt, pt) = chain_rt(&d.chain, &q);
    let target = iso_from_rt(&rt, &pt);
    let best = (0..50)
        .map(|_| {
            chain_ik_dls(
                &d.chain,
                &target,
                &random_q(&mut rng, PI),
                &Default::default(),
            )
        })
        .filter(|r| r.converged)
        .count();
    assert!(best > 5, "{best} of 50 seeds converged");
}

#[test]
fn urdf_robots_have_a_dh_form_and_the_ur10_one_is_the_preset() {
    let ur10 = load("ur10");
    let form = dh_from_chain(&ur10.chain);
    let preset = RobotModel::ur10();
    assert_eq!(form.dh, preset.dh, "{form:?}");
    for iso in [form.base_from_dh0, form.flange_from_tip] {
        let (p, r) = celldesign::math::pose_error(&iso, &Iso3::identity());
        assert!(p < 1e-15 && r < 1e-7, "{iso:?}");
    }
    assert!(UrIk::new(&preset).is_ok());
    let mut rng = ChaCha8Rng::seed_from_u64(2105);
    for name in ["kr6_r700", "offset_wrist"] {
        let d = load(name);
        let form = dh_from_chain(&d.chain);
        let mut model = RobotModel::ur10();
        model.dh = form.dh;
        let mut worst = 0.0f64;
        for _ in 0..500 {
            let q = random_q(&mut rng, 2.0 * PI);
            let via_dh = form.base_from_dh0 * base_from_flange(&model, &q) * form.flange_from_tip;
            let (p, r) = celldesign::math::pose_error(&via_dh, &chain_base_from_tip(&d.chain, &q));
            worst = worst.max(p).max(r);
        }
        println!("{name}: DH form vs chain FK, worst {worst:e}");
        assert!(worst < 1e-11, "{name}: {worst:e}");
    }
}
