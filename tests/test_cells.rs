//! Every cell file under tests/data/ has a stated verdict; the ones meant to pass are
//! verified in full, the simulation included, so a static pass the simulation
//! contradicts (as short_pole's did on the capsule cover) fails here.

use std::path::Path;

use crate::cli::{repo, run, stdout};

/// Cells meant to pass `verify` (static checks and the simulation).
pub(crate) const PASSING: &[&str] = &[
    "motion/guard_wall.toml",
    "motion/robot_on_plate.toml",
    "motion/short_pole.toml",
    "part/heavy_block_big_cup.toml",
    "part/rail.toml",
    "part/rail_low.toml",
    "part/rated_payload.toml",
    "part/small_cube_small_cup.toml",
    "part/torque_within.toml",
    "part/tote.toml",
    "part/tray.toml",
    "tolerance/near_reach.toml",
];

/// Cells meant to fail (exit 1) or be refused (exit 2); their own tests say why.
const NOT_PASSING: &[&str] = &[
    "motion/walled_off.toml",
    "optimize/robot_back.toml",
    "part/heavy_block.toml",
    "part/bin_full.toml",
    "part/over_payload.toml",
    "part/rail_no_detour.toml",
    "part/small_cube.toml",
    "part/torque_over.toml",
    "part/tote_no_detour.toml",
    "part/tray_low_drop.toml",
    "part/tray_small.toml",
    "tolerance/failing.toml",
    "verify/bin_on_conveyor.toml",
    "verify/bin_out_of_reach.toml",
    "verify/camera_mount_in_way.toml",
    "verify/invalid_toml.toml",
    "verify/joint1_limited.toml",
    "verify/matlab_seeds.toml",
    "verify/obstacle_in_path.toml",
    "verify/throughput_arm.toml",
    "verify/throughput_producer.toml",
];

fn cell_files(dir: &Path, out: &mut Vec<String>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            cell_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "toml") {
            let rel = p.strip_prefix(repo("tests/data")).unwrap();
            out.push(rel.to_string_lossy().replace('\\', "/"));
        }
    }
}

#[test]
fn every_test_cell_has_a_stated_verdict() {
    let mut files = Vec::new();
    cell_files(&repo("tests/data"), &mut files);
    files.sort();
    let mut stated: Vec<String> = PASSING
        .iter()
        .chain(NOT_PASSING)
        .map(|s| s.to_string())
        .collect();
    stated.sort();
    assert_eq!(
        files, stated,
        "a cell under tests/data/ without a stated verdict"
    );
}

#[test]
fn every_test_cell_meant_to_pass_passes_verify_with_its_simulation() {
    for rel in PASSING {
        let path = repo(&format!("tests/data/{rel}"));
        let o = run(&["verify", path.to_str().unwrap()]);
        let out = stdout(&o);
        assert_eq!(o.status.code(), Some(0), "{rel}:\n{out}");
        assert!(
            out.lines()
                .any(|l| l.starts_with("  PASS") && l.contains(" s simulated (")),
            "{rel}: no simulation ran:\n{out}"
        );
    }
}

/// The certificate predicts the simulation: a cell meant to fail fails its static checks
/// already (exit 1 or 2 with `--no-sim`), so no failure is one only the simulation
/// finds.
#[test]
fn every_test_cell_meant_to_fail_fails_without_the_simulation() {
    for rel in NOT_PASSING {
        let path = repo(&format!("tests/data/{rel}"));
        let o = run(&["verify", "--no-sim", "--no-fix", path.to_str().unwrap()]);
        assert!(
            matches!(o.status.code(), Some(1 | 2)),
            "{rel}: {:?}\n{}",
            o.status.code(),
            stdout(&o)
        );
    }
}
