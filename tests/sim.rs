//! End-to-end simulation runs: real outcomes of the pick-and-place loop.

use celldesign::model::{GripperKind, PartColor};
use celldesign::sim::{
    CubeEventKind, CycleOutcome, CycleStepKind, FailureKind, SimOptions, SimReport, simulate,
};
use celldesign::spec::default_cell;

fn run(
    cell: &celldesign::model::Cell,
    gripper: GripperKind,
    secs: f64,
    seed: u64,
    yaw_err_deg: f64,
) -> SimReport {
    let mut o = SimOptions::for_cell(cell);
    o.gripper = gripper;
    o.duration_s = secs;
    o.seed = seed;
    o.yaw_error_rad = yaw_err_deg.to_radians();
    simulate(cell, &o)
        .expect("the default cell simulates")
        .report
}

/// The counts of a run, for assertion messages.
fn brief(r: &SimReport) -> String {
    format!(
        "produced {}, picked {}, sorted {}, missorted {}, dropped {}, on belt {}, in gripper {}, in flight {}, rejected {}, success {:?}, failures {:?}, contacts {}, accounting errors {:?}, stall {:?}",
        r.produced,
        r.picked,
        r.sorted_correctly,
        r.missorted,
        r.dropped,
        r.on_belt,
        r.in_gripper,
        r.in_flight,
        r.rejected,
        r.success_rate,
        r.failures,
        r.contacts.events_total,
        r.accounting_errors,
        r.stall
    )
}

fn without_timing(r: &SimReport) -> String {
    let mut v = serde_json::to_value(r).unwrap();
    v.as_object_mut().unwrap().remove("timing");
    serde_json::to_string(&v).unwrap()
}

#[test]
fn sim_vacuum_sorts_every_cube_into_its_bin_and_is_deterministic() {
    let cell = default_cell();
    let r = run(&cell, GripperKind::Vacuum, 60.0, 3, 0.0);
    assert!(r.accounted(), "{}", brief(&r));
    assert!(
        r.sorted_correctly >= 6,
        "only {} sorted in 60 s",
        r.sorted_correctly
    );
    assert_eq!(r.missorted, 0);
    assert_eq!(r.dropped, 0);
    assert_eq!(r.success_rate, Some(1.0));
    assert!(r.failures.given_up.is_empty());
    assert_eq!(
        r.bins.iter().map(|b| b.correct).sum::<usize>(),
        r.sorted_correctly
    );
    assert!(r.bins.iter().all(|b| b.wrong == 0));
    assert!(r.tracking.tcp_max_at_grasp_m < cell.tool.gripper.cup_tolerance_m);
    let again = run(&cell, GripperKind::Vacuum, 60.0, 3, 0.0);
    assert_eq!(without_timing(&r), without_timing(&again));
    let other = run(&cell, GripperKind::Vacuum, 60.0, 4, 0.0);
    assert_ne!(without_timing(&r), without_timing(&other));
}

#[test]
fn sim_wrong_hsv_ranges_are_counted_as_missorts() {
    let mut cell = default_cell();
    // Swap the red and blue ranges: red cubes go to the blue bin and vice versa.
    let red = *cell.vision.range(PartColor::Red).unwrap();
    let blue = *cell.vision.range(PartColor::Blue).unwrap();
    for (c, r) in cell.vision.hsv.iter_mut() {
        match c {
            PartColor::Red => *r = blue,
            PartColor::Blue => *r = red,
            PartColor::Green => {}
        }
    }
    let r = run(&cell, GripperKind::Vacuum, 60.0, 3, 0.0);
    assert!(r.accounted(), "{}", brief(&r));
    assert!(r.missorted >= 2, "{}", brief(&r));
    let wrong: usize = r.bins.iter().map(|b| b.wrong).sum();
    assert_eq!(wrong, r.missorted);
    let green = r.bins.iter().find(|b| b.color == PartColor::Green).unwrap();
    assert_eq!(green.wrong, 0);
    assert_eq!(r.sorted_correctly, green.correct);
    assert!(r.success_rate.unwrap() < 1.0);
}

#[test]
fn sim_rg2_with_a_yaw_error_still_accounts_for_every_cube() {
    // The squeeze turns a cube that is 40° off into the pads (pads at 40 N, μ ≈ 0.9):
    // the fault shows in no failure count, but every cube stays accounted for.
    let cell = default_cell();
    let r = run(&cell, GripperKind::Rg2, 60.0, 3, 40.0);
    assert!(r.accounted(), "{}", brief(&r));
    assert!(r.sorted_correctly >= 6, "{}", brief(&r));
}

#[test]
fn sim_rg2_too_weak_to_lift_fails_grasps_counts_and_rejects() {
    // 0.3 N per pad: friction 2 · 0.9 · 0.3 = 0.54 N cannot carry the 0.98 N cube.
    let mut cell = celldesign::sim::cell_with_gripper(&default_cell(), GripperKind::Rg2);
    cell.tool.gripper.force_n = 0.3;
    let r = run(&cell, GripperKind::Rg2, 60.0, 3, 0.0);
    assert!(r.accounted(), "{:?}", r.accounting_errors);
    assert_eq!(r.sorted_correctly + r.missorted, 0, "{:?}", r.cycles);
    assert!(r.failures.grasp_attempts >= 3, "{:?}", r.failures);
    assert!(r.rejected >= 1, "{:?}", r.failures);
    assert_eq!(r.success_rate, Some(0.0));
    assert_eq!(r.rejected, r.failures.given_up.len());
}

/// A camera that never sees anything: every cycle fails detection.
struct Blind;

impl celldesign::sim::Perception for Blind {
    fn perceive(
        &mut self,
        _cell: &celldesign::model::Cell,
        _cubes: &[celldesign::sim::CubeState],
    ) -> Option<celldesign::sim::PickTarget> {
        None
    }
}

#[test]
fn sim_a_cube_that_cannot_be_picked_is_rejected_and_the_line_goes_on() {
    let cell = default_cell();
    let mut o = SimOptions::for_cell(&cell);
    o.duration_s = 40.0;
    o.seed = 2;
    let r = celldesign::sim::simulate_with(&cell, &o, &mut Blind, &mut |_| {})
        .expect("the default cell simulates")
        .report;
    assert!(r.accounted(), "{}", brief(&r));
    assert_eq!(r.picked, 0);
    assert_eq!(r.sorted_correctly + r.missorted, 0);
    // Each stop-point cube is given up on after 1 + retries detections and rejected;
    // the belt brings the next: several cubes pass through the reject gate.
    assert!(r.rejected >= 4, "{}", brief(&r));
    assert_eq!(r.failures.given_up.len(), r.rejected);
    assert!(
        r.failures
            .given_up
            .iter()
            .all(|g| g.kind == FailureKind::Detection && g.attempts == cell.sim.retries + 1)
    );
    assert_eq!(r.dropped, 0);
}

#[test]
fn sim_certify_judges_the_cells_own_gripper_against_its_thresholds() {
    use celldesign::sim::{SimOptions, simulate};
    use celldesign::verify::judge_simulation;
    let cell = default_cell();
    let opts = SimOptions {
        duration_s: 120.0,
        seed: 1,
        ..SimOptions::for_cell(&cell)
    };
    let r = simulate(&cell, &opts)
        .expect("the default cell simulates")
        .report;
    assert_eq!(r.gripper, GripperKind::Vacuum);
    assert!(r.accounted());
    let reasons = judge_simulation(&cell, &r);
    assert!(r.cubes_per_min >= 10.0, "{reasons:?}");
    assert_eq!(r.success_rate, Some(1.0), "{reasons:?}");
    assert!(reasons.is_empty(), "{reasons:?}");
    let again = simulate(&cell, &opts).unwrap().report;
    assert_eq!(
        (again.cubes_per_min, again.success_rate, &again.bins),
        (r.cubes_per_min, r.success_rate, &r.bins)
    );
    // A stricter throughput threshold than the cell achieves fails, and says so first.
    let mut strict = cell.clone();
    strict.thresholds.throughput_min_per_min = 100.0;
    let s = judge_simulation(&strict, &r);
    assert_eq!(
        s,
        [format!(
            "throughput {:.2} cubes/min < 100.00 required",
            r.cubes_per_min
        )]
    );
}

fn cell_with(extra_toml: &str) -> celldesign::model::Cell {
    let text = format!("{}\n{extra_toml}\n", celldesign::spec::DEFAULT_CELL_TOML);
    celldesign::spec::parse_cell(&text, "test.toml", None).expect("valid test cell")
}

#[test]
fn sim_a_post_inside_a_bin_is_a_named_contact() {
    // A post standing in the red bin, up to the drop height: the gripper meets it.
    let cell = cell_with(
        "[[obstacles]]\nid = \"post\"\nshape = \"cylinder\"\nposition = [0.9, 0.0, 0.4]\nradius = 0.03\nheight = 0.8\n",
    );
    let r = run(&cell, GripperKind::Vacuum, 45.0, 3, 0.0);
    let post: Vec<_> = r
        .contacts
        .events
        .iter()
        .filter(|e| e.body == "obstacle:post")
        .collect();
    assert!(
        !post.is_empty(),
        "no contact with the post: {:#?}",
        r.contacts
    );
    assert!(post.iter().any(|e| e.max_depth_m > 0.005), "{post:#?}");
    assert!(r.contact_summary().is_some());
    // The drop above the post has no collision-free configuration: the run still goes
    // on, and says which target it executed without a certificate.
    assert!(
        r.uncertified_motion
            .iter()
            .any(|u| u.what == "bin:red/drop"),
        "{:?}",
        r.uncertified_motion
    );
    // Cubes released onto the post do not count as sorted by magic: every cube still
    // has one state.
    assert!(r.accounted(), "{:?}", r.accounting_errors);
}

#[test]
fn sim_a_camera_that_looks_away_fails_detections_and_rejects() {
    // The camera looks at the floor 1 m beside the belt: the pick point is in front of
    // it but outside the image.
    let mut cell = default_cell();
    let cam = celldesign::model::Camera {
        world_from_camera: celldesign::math::Iso3::face_towards(
            &celldesign::math::Point3::new(0.0, -0.8, 1.2),
            &celldesign::math::Point3::new(1.2, -0.8, 0.0),
            &celldesign::math::Vector3::y(),
        ),
        ..cell.camera.clone()
    };
    cell.camera = cam;
    let r = run(&cell, GripperKind::Vacuum, 40.0, 2, 0.0);
    assert!(r.failures.detection_attempts >= 3, "{:?}", r.failures);
    assert!(r.rejected >= 1, "{}", brief(&r));
    assert_eq!(r.sorted_correctly, 0);
    assert_eq!(r.success_rate, Some(0.0), "rejected cubes count against it");
    assert!(r.accounted(), "{:?}", r.accounting_errors);
    assert!(r.cycles.iter().any(|c| {
        c.outcome == CycleOutcome::GivenUp
            && c.steps
                .iter()
                .any(|s| s.what == CycleStepKind::DetectionFailed)
    }));
}

#[test]
fn sim_a_20_kg_cube_breaks_the_vacuum_seal_at_the_lift() {
    // 40 mm cup at −60 kPa holds 75.4 N; a 20 kg cube weighs 196 N.
    let cell = cell_with("").clone();
    let mut cell = cell;
    cell.producer.cube_mass_kg = 20.0;
    assert!((cell.tool.gripper.vacuum_hold_force_n() - 75.398).abs() < 0.01);
    let r = run(&cell, GripperKind::Vacuum, 40.0, 3, 0.0);
    assert_eq!(r.sorted_correctly + r.missorted, 0, "{}", brief(&r));
    assert!(r.failures.grasp_attempts >= 2, "{:?}", r.failures);
    assert!(r.seal_load_n[0] > r.seal_load_n[1], "{:?}", r.seal_load_n);
    assert!(
        r.cube_events
            .iter()
            .any(|e| e.event == CubeEventKind::GripLost),
        "{:?}",
        r.cube_events
    );
    assert!(r.accounted(), "{:?}", r.accounting_errors);
    // The same cube at 0.1 kg is carried.
    let ok = run(&default_cell(), GripperKind::Vacuum, 40.0, 3, 0.0);
    assert!(
        ok.sorted_correctly >= 3 && ok.failures.grasp_attempts == 0,
        "{}",
        brief(&ok)
    );
    assert!(ok.seal_load_n[0] < 5.0, "{:?}", ok.seal_load_n);
}

#[test]
fn sim_rg2_yaw_error_of_30_degrees_is_in_every_grasp_record() {
    let cell = cell_with("[faults]\nrg2_yaw_error_deg = 30.0\n");
    let r = run(&cell, GripperKind::Rg2, 60.0, 3, 0.0);
    assert!(r.accounted(), "{:?}", r.accounting_errors);
    // Every grasp record shows the commanded yaw 30° off the cube's.
    assert!(r.grasps.len() >= 3, "{:?}", r.grasps);
    for g in &r.grasps {
        assert!(
            (g.yaw_error_rad.abs().to_degrees() - 30.0).abs() < 3.0,
            "{g:?}"
        );
    }
    let clean = run(&default_cell(), GripperKind::Rg2, 60.0, 3, 0.0);
    assert!(
        clean.grasp_offsets.max_yaw_rad.to_degrees() < 3.0,
        "{:?}",
        clean.grasp_offsets
    );
    // A carried cube is booked grasped once per pick: no flicker at the release.
    let grasped = r
        .cube_events
        .iter()
        .filter(|e| e.event == CubeEventKind::Grasped)
        .count();
    assert_eq!(grasped, r.picked, "{:?}", r.cube_events);
}

#[test]
fn sim_pixel_noise_and_a_5_mm_calibration_error_show_in_the_grasp_offsets() {
    let cell =
        cell_with("[faults]\npixel_noise = 10.0\ncamera_position_error = [0.005, 0.0, 0.0]\n");
    let r = run(&cell, GripperKind::Vacuum, 45.0, 3, 0.0);
    let clean = run(&default_cell(), GripperKind::Vacuum, 45.0, 3, 0.0);
    assert!(r.grasp_offsets.n >= 3, "{}", brief(&r));
    assert!(
        clean.grasp_offsets.max_m < 0.002,
        "{:?}",
        clean.grasp_offsets
    );
    // The camera believed 5 mm off along its own x: every pick is off by about that.
    assert!(
        r.grasp_offsets.rms_m > 0.003 && r.grasp_offsets.rms_m < 0.008,
        "{:?}",
        r.grasp_offsets
    );
    let offsets: Vec<f64> = r.grasps.iter().map(|g| g.offset_m).collect();
    let spread =
        offsets.iter().copied().fold(0.0, f64::max) - offsets.iter().copied().fold(1.0, f64::min);
    assert!(spread > 0.0, "{offsets:?}");
}

#[test]
fn sim_a_slow_belt_keeps_producing_for_300_s() {
    let mut cell = default_cell();
    cell.conveyor.speed_m_s = 0.05;
    let r = run(&cell, GripperKind::Vacuum, 300.0, 1, 0.0);
    assert!(r.stall.is_none(), "{:?}", r.stall);
    // 1.65 m from the drop to the stop point at 0.05 m/s: 33 s; then one cube per
    // producer interval or per cycle.
    assert!(r.produced >= 40, "{}", brief(&r));
    assert!(r.sorted_correctly >= 20, "{}", brief(&r));
    assert!(r.accounted(), "{:?}", r.accounting_errors);
}

#[test]
fn sim_a_blocked_belt_stalls_and_says_what_waits() {
    let cell = cell_with(
        "[[obstacles]]\nid = \"block\"\nshape = \"box\"\nposition = [0.0, -1.9, 0.395]\nsize = [0.6, 0.05, 0.1]\n\n[sim]\nstall_timeout = 10.0\n",
    );
    let r = run(&cell, GripperKind::Vacuum, 120.0, 1, 0.0);
    let s = r.stall.as_ref().expect("the watchdog fires");
    assert!(s.time_s < 60.0, "{s:?}");
    assert!(
        s.waiting.contains("waits for a cube at the stop sensor"),
        "{s:?}"
    );
    assert!(s.waiting.contains("the producer waits for cube"), "{s:?}");
    assert!(r.sim_time_s < 60.0);
    assert!(!r.problems().is_empty());
}

#[test]
fn sim_same_seed_gives_the_same_json_with_one_or_two_threads() {
    let cell = default_cell();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| run(&cell, GripperKind::Rg2, 30.0, 5, 0.0));
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(|| run(&cell, GripperKind::Rg2, 30.0, 5, 0.0));
    assert_eq!(without_timing(&one), without_timing(&two));
}

#[test]
fn sim_every_pre_grasp_configuration_is_on_the_certified_branch() {
    // Issue 9 item 7: the simulation executes the motion `verify` certified. Before,
    // its controller solved IK nearest the current joints and hopped between branches
    // (seven shoulder angles at the pre-grasp in one run). Each commanded pre-grasp and
    // grasp configuration is checked here against the analytic IK of its own FK pose:
    // exactly the certified branch, and the equivalent nearest the certified pick
    // approach (no 2π hop).
    use celldesign::motion::{CellIk, CyclePlan, joint_dist_rad};
    for gripper in [GripperKind::Vacuum, GripperKind::Rg2] {
        let cell = celldesign::sim::cell_with_gripper(&default_cell(), gripper);
        let ik = CellIk::new(&cell).unwrap();
        let mut scratch = celldesign::collision::Scratch::default();
        let plan = CyclePlan::for_cell(&ik, &mut scratch);
        let pa = plan.configs.pick_approach.unwrap();
        let pick = plan.configs.pick.unwrap();
        let mut o = SimOptions::for_cell(&cell);
        o.gripper = gripper;
        o.duration_s = 40.0;
        o.seed = 2;
        let run = simulate(&cell, &o).expect("the default cell simulates");
        assert_eq!(run.motion.branch, plan.configs.branch);
        assert!(run.motion.pre_grasp.len() >= 4, "{}", brief(&run.report));
        for (pre, grasp) in &run.motion.pre_grasp {
            for (q, certified) in [(pre, pa), (grasp, pick)] {
                let branch = certified
                    .branch
                    .expect("a certified configuration has a branch");
                let pose = celldesign::kinematics::world_from_tcp(
                    &cell.robot,
                    q,
                    &cell.tool.flange_from_tcp,
                );
                let on: Vec<_> = ik
                    .solve(&pose, q[5])
                    .iter()
                    .filter(|s| {
                        (0..6).all(|i| celldesign::math::wrap_pi(s.q[i] - q[i]).abs() < 1e-6)
                    })
                    .map(|s| s.branch)
                    .collect();
                assert_eq!(on, vec![branch], "{gripper:?} {q:?}");
                assert!(
                    joint_dist_rad(q, &certified.q) < 1.0,
                    "{gripper:?} {q:?} vs {:?}",
                    certified.q
                );
            }
        }
        assert!(
            run.report.uncertified_motion.is_empty(),
            "{:?}",
            run.report.uncertified_motion
        );
        assert!(run.motion.certified_moves + run.motion.corrected_moves > 0);
        // The vacuum runs the certified blends through the pick approach (what
        // `simulate --gltf` and `--video` then show), at least the lift's every cycle;
        // the RG2 has none to run.
        match gripper {
            GripperKind::Vacuum => assert!(
                run.motion.blended_moves >= run.motion.pre_grasp.len() - 1,
                "{} blends in {} cycles",
                run.motion.blended_moves,
                run.motion.pre_grasp.len()
            ),
            GripperKind::Rg2 => assert_eq!(run.motion.blended_moves, 0),
        }
    }
}

#[test]
fn sim_pictures_are_taken_only_with_the_arm_out_of_the_cameras_view() {
    // The arm waits at the certified pick approach, 0.1 m over the pick point under the
    // camera: its wrist hides the cube there. The controller moves out of view along a
    // certified segment (or takes the picture on its way back from a bin) and never
    // processes a frame with the arm over the pick point.
    let cell = default_cell();
    let r = run(&cell, GripperKind::Vacuum, 40.0, 1, 0.0);
    assert!(r.failures.occluded_views >= 1, "{}", brief(&r));
    assert!(r.failures.occluded_pictures.is_empty(), "{}", brief(&r));
    assert!(r.sorted_correctly >= 5, "{}", brief(&r));
    assert_eq!(r.contacts.events_total, 0, "{}", brief(&r));
    assert!(
        r.uncertified_motion.is_empty(),
        "{:?}",
        r.uncertified_motion
    );
    assert!(
        r.cycles
            .iter()
            .any(|c| c.steps.iter().any(|s| s.what == CycleStepKind::Occluded)),
        "no cycle logs the occlusion"
    );
}

#[test]
fn sim_a_forced_stall_exits_1_with_the_cause() {
    // The binary, not only the report: a belt blocked before the stop point stalls the
    // run, `simulate` prints what waits and exits 1 (ran fine, found a problem).
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "{}\n[[obstacles]]\nid = \"block\"\nshape = \"box\"\nposition = [0.0, -1.9, 0.395]\nsize = [0.6, 0.05, 0.1]\n\n[sim]\nstall_timeout = 10.0\n",
        crate::cli::default_toml()
    );
    std::fs::write(dir.path().join("cell.toml"), text).unwrap();
    let o = crate::cli::run_in(
        dir.path(),
        &["simulate", "--cell", "cell.toml", "--duration", "60"],
    );
    let out = crate::cli::stdout(&o);
    assert_eq!(o.status.code(), Some(1), "{out}{}", crate::cli::stderr(&o));
    assert!(out.contains("STALLED"), "{out}");
    assert!(out.contains("waits for a cube at the stop sensor"), "{out}");
}

#[test]
fn sim_runs_summary_gives_each_grippers_means_beside_the_seeds() {
    // `simulate --runs`: the per-gripper means are the means of the runs (success over
    // the runs where it is defined), beside the seed project's published means
    // (docs/seed.md, Tables 2–4: vacuum 3.12 cubes/min at 100 %, RG2 1.04 at 92 %); a
    // gripper without runs has no success rate, not 100 %.
    use celldesign::sim::{RunsSummary, SeedTable};
    let cell = default_cell();
    let a = run(&cell, GripperKind::Vacuum, 20.0, 1, 0.0);
    let b = run(&cell, GripperKind::Vacuum, 20.0, 2, 0.0);
    let reports = [&a, &b];
    let s = RunsSummary::new(&reports, &[GripperKind::Vacuum, GripperKind::Rg2], 1.5);
    let (v, r) = (&s.summary[0], &s.summary[1]);
    assert_eq!((v.gripper, v.runs), (GripperKind::Vacuum, 2));
    assert_eq!(
        v.mean_cubes_per_min,
        (a.cubes_per_min + b.cubes_per_min) / 2.0
    );
    let rates: Vec<f64> = [a.success_rate, b.success_rate]
        .into_iter()
        .flatten()
        .collect();
    assert_eq!(
        v.mean_success_rate,
        (!rates.is_empty()).then(|| rates.iter().sum::<f64>() / rates.len() as f64)
    );
    assert!((v.seed_mean_cubes_per_min - 3.12).abs() < 1e-12);
    assert!((v.seed_mean_success_rate - 1.0).abs() < 1e-12);
    assert_eq!(
        (r.gripper, r.runs, r.mean_success_rate),
        (GripperKind::Rg2, 0, None)
    );
    assert!((r.seed_mean_cubes_per_min - 1.04).abs() < 1e-12);
    assert!((r.seed_mean_success_rate - 0.92).abs() < 1e-12);
    assert_eq!(SeedTable::of(GripperKind::Rg2).success_pct[3], 75.0);
    // The tables: one row per run with its seed, the mean row, the seed's columns.
    let text = s.text();
    assert!(
        text.contains("vacuum gripper\n") && text.contains("rg2 gripper\n"),
        "{text}"
    );
    let mean_rows: Vec<&str> = text
        .lines()
        .filter(|l| l.trim_start().starts_with("mean"))
        .collect();
    assert_eq!(mean_rows.len(), 2, "{text}");
    assert!(
        mean_rows[0].contains(&format!("{:.2}", v.mean_cubes_per_min)),
        "{text}"
    );
    assert!(
        mean_rows[0].contains("3.12") && mean_rows[1].contains("1.04"),
        "{text}"
    );
    assert!(mean_rows[1].contains("n/a"), "{text}");
    assert!(text.ends_with("wall time 1.50 s\n"), "{text}");
    // The JSON document: runs, summary, timing, in that order.
    let json = serde_json::to_string(&s).unwrap();
    let (i, j, k) = (
        json.find("\"runs\":[").unwrap(),
        json.find("\"summary\":[").unwrap(),
        json.find("\"timing\":{\"wall_s\":1.5}").unwrap(),
    );
    assert!(i < j && j < k, "{json}");
    assert!(
        json.contains(
            "\"gripper\":\"rg2\",\"runs\":0,\"mean_cubes_per_min\":0.0,\"mean_success_rate\":null"
        ),
        "{json}"
    );
}

/// Issue 20 item 6: the held part touching anything but its gripper is a contact of
/// its own, named by what it hit: in the tray whose drop pose is 20 mm too low the
/// hanging cube is pushed into the tray's floor (and the accounting still closes); the
/// neighbour with the higher drop has no contact at all.
#[test]
fn sim_reports_the_held_cube_pushed_into_a_trays_floor() {
    use celldesign::sim::ContactKind;
    let load = |rel: &str| {
        celldesign::spec::load_cell_file(&crate::cli::repo(rel)).unwrap_or_else(|e| panic!("{e}"))
    };
    let low = load("tests/data/part/tray_low_drop.toml");
    let r = run(&low, GripperKind::Vacuum, 40.0, 1, 0.0);
    assert!(r.contacts.part_steps > 0, "{}", brief(&r));
    let floor_hits: Vec<_> = r
        .contacts
        .events
        .iter()
        .filter(|e| e.kind == ContactKind::Part && e.body.ends_with("/floor"))
        .collect();
    assert!(!floor_hits.is_empty(), "{:?}", r.contacts.events);
    assert!(
        floor_hits.iter().all(|e| e.link.starts_with("held cube")),
        "{:?}",
        floor_hits
    );
    assert!(r.accounted(), "{}", brief(&r));
    let ok = load("tests/data/part/tray.toml");
    let r = run(&ok, GripperKind::Vacuum, 40.0, 1, 0.0);
    assert_eq!(r.contacts.part_steps, 0, "{:?}", r.contacts.events);
    assert!(!r.contacts.any(), "{:?}", r.contacts.events);
}

/// A bin the releases overfill is named by the simulation: bin_full.toml's 100 mm
/// blocks fill a 0.3 m bin after five (the pile `verify` stacks), and the sixth would
/// stand above its rim; rated_payload.toml's 0.5 m bins take the same run.
#[test]
fn sim_names_the_bin_its_releases_fill_and_a_bigger_bin_takes_the_run() {
    let load = |rel: &str| {
        celldesign::spec::load_cell_file(&crate::cli::repo(rel)).unwrap_or_else(|e| panic!("{e}"))
    };
    let full = load("tests/data/part/bin_full.toml");
    let r = run(&full, GripperKind::Vacuum, 120.0, 0, 0.0);
    let f = r
        .bins_filled
        .first()
        .unwrap_or_else(|| panic!("{}", brief(&r)));
    assert_eq!(f.parts, 5, "{f:?}");
    assert!(f.why.contains("50 mm above the rim"), "{f:?}");
    let said = r.problems().join("; ");
    assert!(
        said.contains(&format!("bin '{}' full at ", f.bin)) && said.contains("after 5 parts"),
        "{said}"
    );
    let big = load("tests/data/part/rated_payload.toml");
    let r = run(&big, GripperKind::Vacuum, 120.0, 0, 0.0);
    assert!(r.bins_filled.is_empty(), "{:?}", r.bins_filled);
    assert!(r.problems().is_empty(), "{:?}", r.problems());
}

/// Issue 20 item 5: `verify`'s cycle is the controller's, so its certified throughput
/// bound predicts the simulated rate within 3 % (mean of seeds 1–5, 300 s from an empty
/// belt), on the default cell with either gripper, arm-limited, and on a
/// producer-limited variant of each.
#[test]
fn sim_rate_is_within_3_percent_of_verifys_certified_throughput() {
    use celldesign::verify::{SimSetting, VerifyOptions, verify_cell};
    let opts = VerifyOptions {
        simulation: SimSetting::SKIP,
        suggest_fixes: false,
    };
    for (gripper, interval_s) in [
        (GripperKind::Vacuum, None),
        (GripperKind::Rg2, None),
        (GripperKind::Vacuum, Some(5.0)),
        (GripperKind::Rg2, Some(7.0)),
    ] {
        let text = std::fs::read_to_string(crate::cli::repo("cells/default.toml")).unwrap();
        let mut text = text.replace(
            "gripper = \"vacuum\"",
            &format!("gripper = \"{}\"", gripper.name()),
        );
        if let Some(s) = interval_s {
            text = text.replace("interval = 4.0 ", &format!("interval = {s:.1} "));
        }
        let cell = celldesign::spec::parse_cell(&text, "default variant", None).unwrap();
        assert_eq!(cell.tool.gripper.kind, gripper);
        assert!(interval_s.is_none_or(|s| cell.producer.interval_s == s));
        let report = verify_cell(&cell, "default", &opts).unwrap();
        let bound = report.throughput_bound_per_min.expect("a certified cycle");
        let rates: Vec<f64> = (1..=5)
            .map(|seed| run(&cell, gripper, 300.0, seed, 0.0).cubes_per_min)
            .collect();
        let mean = rates.iter().sum::<f64>() / 5.0;
        let gap = (mean - bound) / bound;
        assert!(
            gap.abs() <= 0.03,
            "{gripper:?}, interval {interval_s:?}: certified {bound:.2}/min, simulated {rates:?} (mean {mean:.2}, {:+.1} %)",
            100.0 * gap
        );
    }
}

/// The controller drops only into cells whose corrected moves pass the certificate
/// `verify` holds its own to (the part on the tool): the default cell uses every cell
/// of each bin's pattern; in `short_pole.toml` the blue bin's corner cells behind the
/// pole are left out, and the run has no contact (its held cube had brushed the pole on
/// the way to one of them).
#[test]
fn sim_drops_only_into_cells_whose_corrected_moves_certify() {
    let mut o = SimOptions::for_cell(&default_cell());
    o.duration_s = 1.0;
    let cell = default_cell();
    let run = simulate(&cell, &o).unwrap();
    for (bin, [used, of]) in &run.motion.drop_cells {
        assert_eq!(used, of, "default cell, bin {bin}");
    }
    let pole =
        celldesign::spec::load_cell_file(&crate::cli::repo("tests/data/motion/short_pole.toml"))
            .unwrap();
    let mut o = SimOptions::for_cell(&pole);
    o.duration_s = 120.0;
    let run = simulate(&pole, &o).unwrap();
    let [used, of] = run.motion.drop_cells["blue"];
    assert!(0 < used && used < of, "blue: {used} of {of}");
    assert!(
        !run.report.contacts.any(),
        "{:?}",
        run.report.contacts.events
    );
}
