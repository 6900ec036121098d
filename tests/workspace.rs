//! Integration tests: workspace sweep, reachability map, STL export.

use celldesign::collision::{CollisionModel, Scratch};
use celldesign::kinematics::flange_rt;
use celldesign::math::{Iso3, Point3, Vector3};
use celldesign::model::{Obstacle, ObstacleShape};
use celldesign::report::{read_stl_mesh, stl_bytes};
use celldesign::spec::default_cell;
use celldesign::workspace::*;

use crate::cli::{run_in, stderr, stdout};

fn map_for(collision: &CollisionModel, voxel_m: f64, directions: usize, rolls: usize) -> ReachMap {
    let cell = default_cell();
    let grid = map_grid(
        collision,
        &cell.tool.flange_from_tcp,
        cell.floor_z_m,
        voxel_m,
    );
    compute_reach_map(
        collision,
        &cell.tool.flange_from_tcp,
        &cell.targets.world_from_tcp_down,
        grid,
        OrientationSet { directions, rolls },
        &|_| {},
    )
    .unwrap()
}

fn robot_alone() -> CollisionModel {
    let cell = default_cell();
    let links = celldesign::collision::robot_links(&cell.robot, &cell.tool).unwrap();
    let floor = celldesign::collision::CellBody::floor(0.0).unwrap();
    CollisionModel::from_parts(&cell.robot, links, vec![floor]).unwrap()
}

fn assert_watertight_stl(grid: &VoxelGrid, occ: &[bool]) {
    let (mesh, stats) = boundary_mesh(grid, occ, 0);
    let bytes = stl_bytes(&mesh).unwrap();
    // Re-read the file: what a CAD tool sees (vertices welded by exact equality).
    let back = read_stl_mesh(&bytes).unwrap();
    let c = check_mesh(&back);
    assert!(c.triangles > 0);
    assert_eq!(
        c.bad_edges, 0,
        "edges not shared by exactly two triangles: {c:?}"
    );
    assert_eq!(c.misoriented_edges, 0, "{c:?}");
    assert!(
        c.volume_m3 > 0.0,
        "outward orientation gives positive volume: {c:?}"
    );
    // Euler characteristic of closed orientable surfaces is even: 2 per sphere-like
    // component minus 2 per handle.
    assert_eq!(c.euler % 2, 0, "{c:?}");
    let voxels = occ.iter().filter(|&&o| o).count();
    let expected = voxels as f64 * grid.voxel_volume_m3();
    let added = stats.voxels_added as f64 * grid.voxel_volume_m3();
    // f32 vertices in the STL: allow a relative 1e-5.
    assert!(
        (c.volume_m3 - expected - added).abs() <= 1e-5 * expected,
        "mesh volume {} vs voxels {expected} + repair {added}",
        c.volume_m3
    );
    assert!(
        added <= 0.02 * expected,
        "repair added {} of {}",
        stats.voxels_added,
        voxels
    );
}

#[test]
fn default_cell_and_robot_alone_give_watertight_stl() {
    let cell = default_cell();
    let full = CollisionModel::new(&cell).unwrap();
    let map = map_for(&full, 0.15, 12, 1);
    assert_watertight_stl(&map.grid, &map.reachable());
    let alone = map_for(&robot_alone(), 0.15, 12, 1);
    assert_watertight_stl(&alone.grid, &alone.reachable());
}

#[test]
fn robot_alone_on_the_floor_has_the_ur10_shape() {
    let cell = default_cell();
    let collision = robot_alone();
    let map = map_for(&collision, 0.1, 20, 1);
    let shoulder = Point3::new(0.0, 0.0, cell.robot.dh[0].d_m);
    let tcp_m = cell.tool.flange_from_tcp.translation.vector.norm();
    let mut outer = 0.0f64;
    let mut lowest = f64::INFINITY;
    for (idx, v) in map.voxels.iter().enumerate() {
        if v.reach_index > 0.0 {
            let [i, j, k] = map.grid.coords(idx);
            let c = map.grid.center(i, j, k);
            outer = outer.max((c - shoulder).norm());
            lowest = lowest.min(c.z);
        }
    }
    // UR10: 1.30 m reach (data sheet) to the flange; our TCP is `tcp_m` further out.
    // Voxel centres within half a diagonal of the true boundary.
    let half_diag = 0.5 * 0.1 * 3f64.sqrt();
    assert!(
        (outer - tcp_m - 1.3).abs() < 0.1 + half_diag,
        "outer radius about the shoulder {outer:.3} m (TCP {tcp_m} m beyond the flange)"
    );
    assert!(
        lowest > 0.0,
        "nothing below the floor: lowest voxel centre {lowest}"
    );
    // The void around the base axis. The wrist-2 centre can never come closer to the
    // axis than d4 (the shoulder offset: the first condition of the analytic IK), so
    // with the tool pointing down the TCP cannot be within d4 of the axis; for other
    // orientations the column is reachable but poorly (few orientations).
    let d4 = cell.robot.dh[3].d_m;
    let (mut column, mut column_down, mut column_index, mut ring, mut ring_index) =
        (0, 0, 0.0, 0, 0.0);
    for (idx, v) in map.voxels.iter().enumerate() {
        let [i, j, k] = map.grid.coords(idx);
        let c = map.grid.center(i, j, k);
        let r = (c.x * c.x + c.y * c.y).sqrt();
        if !(c.z > 0.2 && c.z < 0.9) {
            continue;
        }
        if r < d4 - 0.02 {
            column += 1;
            column_down += usize::from(v.tool_down);
            column_index += f64::from(v.reach_index);
        } else if (0.45..0.65).contains(&r) {
            ring += 1;
            ring_index += f64::from(v.reach_index);
        }
    }
    assert!(column > 0 && ring > 0);
    assert_eq!(
        column_down, 0,
        "tool-down voxels within d4 = {d4} m of the base axis"
    );
    let (column_mean, ring_mean) = (column_index / column as f64, ring_index / ring as f64);
    assert!(
        column_mean < 0.8 * ring_mean,
        "reach index near the axis {column_mean:.3} vs at r ≈ 0.55 m {ring_mean:.3}"
    );
}

#[test]
fn an_obstacle_strictly_shrinks_the_reachable_set() {
    let cell = default_cell();
    let base = CollisionModel::new(&cell).unwrap();
    let obstacle = Obstacle {
        id: "pillar".into(),
        world_from_obstacle: Iso3::translation(0.6, 0.6, 0.5),
        shape: ObstacleShape::Box {
            half_extents_m: Vector3::new(0.15, 0.15, 0.5),
        },
    };
    let with = base.with_extra_obstacle(&obstacle).unwrap();
    let a = map_for(&base, 0.15, 12, 1).reachable();
    let b = map_for(&with, 0.15, 12, 1).reachable();
    let (na, nb) = (
        a.iter().filter(|&&x| x).count(),
        b.iter().filter(|&&x| x).count(),
    );
    assert!(nb < na, "{nb} voxels with the obstacle vs {na} without");
    assert!(
        a.iter().zip(&b).all(|(x, y)| *x || !*y),
        "the obstacle never adds reach"
    );
}

#[test]
fn sweep_samples_reproduce_fk_and_are_collision_free() {
    let cell = default_cell();
    let collision = CollisionModel::new(&cell).unwrap();
    let spec = SweepSpec {
        joints: vec![
            JointSweep {
                joint: 1,
                start_rad: -std::f64::consts::PI,
                end_rad: 0.0,
                steps: 40,
            },
            JointSweep {
                joint: 2,
                start_rad: -std::f64::consts::PI,
                end_rad: std::f64::consts::PI,
                steps: 40,
            },
        ],
        hold_rad: cell.targets.home,
    };
    let mut samples = Vec::new();
    let (tried, kept) = run_sweep(
        &collision,
        &cell.tool.flange_from_tcp,
        &spec,
        |s| samples.extend_from_slice(s),
        |_| {},
    );
    assert_eq!(tried, 1600);
    assert_eq!(kept as usize, samples.len());
    assert!(kept > 100 && kept < 1600, "kept {kept}");
    let mut scratch = Scratch::default();
    let t = cell.tool.flange_from_tcp.translation.vector;
    for (n, s) in samples.iter().enumerate() {
        let (rot, pos) = flange_rt(&cell.robot, &s.q);
        let p = cell.robot.world_from_base * Point3::from(pos + rot * t);
        assert!((p - s.p_world).norm() < 1e-12, "sample {n}");
        if n % 7 == 0 {
            assert!(
                !collision.report(&s.q, &mut scratch).in_collision,
                "sample {n} collides"
            );
        }
    }
}

#[test]
fn cli_sweep_csv_matches_fk_and_threads_give_identical_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let common = [
        "workspace",
        "--mode",
        "sweep",
        "--sweep",
        "2:-180:0:30",
        "--sweep",
        "3:-180:174:30",
        "--resolution",
        "0.1",
        "--quiet",
    ];
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let stl = format!("ws{threads}.stl");
        let csv = format!("ws{threads}.csv");
        let mut args: Vec<&str> = common.to_vec();
        args.extend(["--threads", threads, "--out", &stl, "--csv", &csv]);
        let o = run_in(dir.path(), &args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(
            stdout(&o).contains("900 configurations checked"),
            "{}",
            stdout(&o)
        );
        outs.push((
            std::fs::read(dir.path().join(&stl)).unwrap(),
            std::fs::read_to_string(dir.path().join(&csv)).unwrap(),
        ));
    }
    assert_eq!(outs[0].0, outs[1].0, "STL differs between 1 and 2 threads");
    assert_eq!(outs[0].1, outs[1].1, "CSV differs between 1 and 2 threads");
    let cell = default_cell();
    let t = cell.tool.flange_from_tcp.translation.vector;
    let mut rows = 0;
    for line in outs[0].1.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let q = [v[4], v[5], v[6], v[7], v[8], v[9]];
        let (rot, pos) = flange_rt(&cell.robot, &q);
        let p = pos + rot * t;
        assert!((p - Vector3::new(v[0], v[1], v[2])).norm() < 1e-12);
        rows += 1;
    }
    assert!(rows > 50, "{rows} samples");
}

#[test]
fn cli_map_threads_give_identical_bytes_and_plots_exist() {
    let dir = tempfile::tempdir().unwrap();
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let stl = format!("m{threads}.stl");
        let csv = format!("m{threads}.csv");
        let plots = format!("plots{threads}");
        let o = run_in(
            dir.path(),
            &[
                "workspace",
                "--resolution",
                "0.2",
                "--directions",
                "8",
                "--rolls",
                "1",
                "--threads",
                threads,
                "--out",
                &stl,
                "--csv",
                &csv,
                "--plots",
                &plots,
                "--quiet",
            ],
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(stdout(&o).contains("watertight"), "{}", stdout(&o));
        outs.push((
            std::fs::read(dir.path().join(&stl)).unwrap(),
            std::fs::read(dir.path().join(&csv)).unwrap(),
        ));
        for name in ["top", "side_xz", "side_yz", "slice_pick", "slice_drop"] {
            let png = dir.path().join(&plots).join(format!("{name}.png"));
            let img = image::open(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()));
            assert_eq!((img.width(), img.height()), (900, 760));
            assert!(dir.path().join(&plots).join(format!("{name}.svg")).exists());
        }
    }
    assert_eq!(outs[0], outs[1]);
}

#[test]
fn cli_rejects_bad_workspace_options_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("afile"), "a file, not a directory").unwrap();
    for (args, phrase) in [
        (
            vec!["workspace", "--resolution", "0"],
            "'--resolution <RESOLUTION>': out of range (allowed: 0.005 … 1 m)",
        ),
        (
            vec!["workspace", "--resolution=-0.1"],
            "'--resolution <RESOLUTION>': out of range (allowed: 0.005 … 1 m)",
        ),
        (
            vec!["workspace", "--out", "afile/ws.stl"],
            "cannot create directory `afile`",
        ),
        (
            vec![
                "workspace",
                "--resolution",
                "0.005",
                "--max-work",
                "18446744073709551615",
            ],
            "--max-memory-mb",
        ),
        (vec!["workspace", "--mode", "sweep"], "needs --sweep"),
        (
            vec!["workspace", "--mode", "sweep", "--sweep", "7:0:1:2"],
            "joint must be 1–6",
        ),
    ] {
        let o = run_in(dir.path(), &args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(phrase), "{args:?}: {}", stderr(&o));
    }
}
