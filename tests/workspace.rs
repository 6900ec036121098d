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
        OrientationSet::sphere(directions, rolls),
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

/// A densified sweep's `--format json` report is the same for 1 and 2 threads apart
/// from `timing`. The collision checks at added samples skip voxels another worker has
/// already marked, so their count depends on the schedule (2 threads: 24 526–24 710
/// against 24 430 for one, on this sweep); it used to sit in `gaps` and made the report
/// differ between runs. It is a cost, so it now lives in `timing`.
#[test]
fn cli_sweep_json_is_identical_for_one_and_two_threads_apart_from_timing() {
    let dir = tempfile::tempdir().unwrap();
    let mut reports = Vec::new();
    for threads in ["1", "2"] {
        let stl = format!("d{threads}.stl");
        let o = run_in(
            dir.path(),
            &[
                "workspace",
                "--mode",
                "sweep",
                "--full-step-deg",
                "45",
                "--resolution",
                "0.1",
                "--threads",
                threads,
                "--out",
                &stl,
                "--format",
                "json",
            ],
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let mut v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        let timing = v.as_object_mut().unwrap().remove("timing").unwrap();
        assert!(
            timing["added_collision_checks"].as_u64().unwrap() > 0,
            "{timing}"
        );
        assert!(v["gaps"]["samples_added"].as_u64().unwrap() > 0, "{v}");
        v["meshes"][0]["path"] = serde_json::Value::Null;
        reports.push((v, std::fs::read(dir.path().join(&stl)).unwrap()));
    }
    assert_eq!(
        reports[0].0, reports[1].0,
        "JSON differs between 1 and 2 threads"
    );
    assert_eq!(
        reports[0].1, reports[1].1,
        "STL differs between 1 and 2 threads"
    );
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
        for name in [
            "top",
            "side_xz",
            "side_yz",
            "section_xz",
            "section_yz",
            "slice_pick",
            "slice_drop",
        ] {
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
        (
            vec!["workspace", "--orientation", "tool-down:200"],
            "outside 0–180°",
        ),
        (
            vec!["workspace", "--orientation", "axis:w:10"],
            "unknown axis `w`",
        ),
        (
            vec!["workspace", "--orientation", "sideways"],
            "allowed: any, tool-down:DEG",
        ),
        (
            vec!["workspace", "--compare", "missing.toml"],
            "missing.toml",
        ),
        (
            vec![
                "workspace",
                "--mode",
                "sweep",
                "--full-step-deg",
                "20",
                "--ply",
                "a.ply",
            ],
            "need --mode map",
        ),
    ] {
        let o = run_in(dir.path(), &args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(phrase), "{args:?}: {}", stderr(&o));
    }
}

/// Sweep of joints 1–3 over a full turn at `step_deg` (wrist at home).
fn arm_sweep(step_deg: f64) -> SweepSpec {
    let cell = default_cell();
    let mut spec = SweepSpec::full(step_deg.to_radians(), cell.targets.home);
    spec.joints.truncate(3);
    spec
}

/// Voxels of `a` outside `b`, and of those the ones with no `b` voxel among their 26
/// neighbours.
fn outside(grid: &VoxelGrid, a: &[bool], b: &[bool]) -> (usize, usize) {
    let (mut out, mut far) = (0, 0);
    for idx in 0..grid.len() {
        if !a[idx] || b[idx] {
            continue;
        }
        out += 1;
        let [i, j, k] = grid.coords(idx);
        let mut near = false;
        for dk in -1i64..=1 {
            for dj in -1i64..=1 {
                for di in -1i64..=1 {
                    let (x, y, z) = (i as i64 + di, j as i64 + dj, k as i64 + dk);
                    if x < 0 || y < 0 || z < 0 {
                        continue;
                    }
                    let [x, y, z] = [x as usize, y as usize, z as usize];
                    if x < grid.dims[0] && y < grid.dims[1] && z < grid.dims[2] {
                        near |= b[grid.index(x, y, z)];
                    }
                }
            }
        }
        far += usize::from(!near);
    }
    (out, far)
}

#[test]
fn densified_sweeps_close_their_gaps_and_stay_inside_the_map() {
    let cell = default_cell();
    let collision = CollisionModel::new(&cell).unwrap();
    let voxel_m = 0.15;
    let map = map_for(&collision, voxel_m, 50, 2);
    let map_occ = map.reachable();
    let map_chi = check_mesh(&boundary_mesh(&map.grid, &map_occ, 0).0).euler;
    let mut rows = Vec::new();
    for step_deg in [20.0, 10.0, 5.0] {
        let spec = arm_sweep(step_deg);
        let run = |gap: Option<f64>| {
            sweep_coverage(
                &collision,
                &cell.tool.flange_from_tcp,
                &spec,
                &map.grid,
                gap,
                |_| {},
                |_| {},
            )
        };
        let raw = run(None);
        let dense = run(Some(0.5 * voxel_m));
        // The gap before is the chord between neighbours: at full reach (≈ 1.45 m from
        // the base axis) a step of δ gives 2·r·sin(δ/2).
        let chord = 2.0 * 1.45 * (0.5 * step_deg.to_radians()).sin();
        assert!(
            raw.gaps.max_before_m > 0.7 * chord && raw.gaps.max_before_m < 1.2 * chord,
            "{step_deg}°: largest gap {} m vs chord at full reach {chord} m",
            raw.gaps.max_before_m
        );
        assert_eq!(raw.gaps.max_after_m, raw.gaps.max_before_m);
        assert!(
            dense.gaps.max_after_m < 0.5 * voxel_m,
            "{step_deg}°: {:?}",
            dense.gaps
        );
        assert_eq!(dense.kept, raw.kept);
        // Densification only adds voxels.
        assert!(
            raw.occupied
                .iter()
                .zip(&dense.occupied)
                .all(|(r, d)| !r || *d)
        );
        let n = |o: &[bool]| o.iter().filter(|&&x| x).count();
        let (out, far) = outside(&map.grid, &dense.occupied, &map_occ);
        let chi = check_mesh(&boundary_mesh(&map.grid, &dense.occupied, 0).0).euler;
        rows.push((
            step_deg,
            n(&raw.occupied),
            n(&dense.occupied),
            out,
            far,
            chi,
        ));
        // Inside the map: a sweep voxel the map lacks holds a TCP point off its centre
        // (the map tests centres), so it borders the map's region.
        assert_eq!(far, 0, "{step_deg}°: {far} sweep voxels away from the map");
        assert!(
            out * 20 <= n(&dense.occupied),
            "{step_deg}°: {out} of {} sweep voxels outside the map",
            n(&dense.occupied)
        );
    }
    eprintln!("map: {} voxels, χ = {map_chi}", n_true(&map_occ));
    for r in &rows {
        eprintln!(
            "{}°: raw {} voxels, densified {}, outside map {} (not bordering {}), χ = {}",
            r.0, r.1, r.2, r.3, r.4, r.5
        );
    }
    // A finer step covers at least as much (the coarse grid's values are a subset).
    assert!(rows[1].2 >= rows[0].2 && rows[2].2 >= rows[1].2, "{rows:?}");
}

fn n_true(o: &[bool]) -> usize {
    o.iter().filter(|&&x| x).count()
}

#[test]
fn tool_down_cone_map_lies_between_the_exact_tool_down_region_and_the_any_map() {
    let cell = default_cell();
    let collision = CollisionModel::new(&cell).unwrap();
    let voxel_m = 0.15;
    let any = map_for(&collision, voxel_m, 50, 2);
    let grid = any.grid.clone();
    let cone = |deg: f64| {
        compute_reach_map(
            &collision,
            &cell.tool.flange_from_tcp,
            &cell.targets.world_from_tcp_down,
            grid.clone(),
            OrientationSet {
                directions: 50,
                rolls: 2,
                cone: Some(Cone::tool_down(
                    f64::to_radians(deg),
                    &cell.targets.world_from_tcp_down,
                )),
            },
            &|_| {},
        )
        .unwrap()
    };
    let exact = any.tool_down();
    let c15 = cone(15.0);
    let c15_occ = c15.reachable();
    let c0 = cone(0.0).reachable();
    // The half-angle 0 cone is exactly the tool-down region (same orientations).
    assert_eq!(c0, exact);
    let missing = exact
        .iter()
        .zip(&c15_occ)
        .filter(|(e, c)| **e && !**c)
        .count();
    assert_eq!(missing, 0, "exact tool-down voxels outside the ±15° map");
    let any_occ = any.reachable();
    let (out, far) = outside(&grid, &c15_occ, &any_occ);
    let v = |o: &[bool]| n_true(o) as f64 * grid.voxel_volume_m3();
    eprintln!(
        "tool-down exact {:.3} m³, ±15° {:.3} m³, any {:.3} m³; ±15° voxels outside the any-map {out} (not bordering {far})",
        v(&exact),
        v(&c15_occ),
        v(&any_occ)
    );
    assert_eq!(far, 0);
    assert!(out * 50 <= n_true(&c15_occ), "{out} outside the any-map");
    // Tilting the tool opens reach: strictly more than the exact region, strictly less
    // than any orientation.
    assert!(n_true(&c15_occ) > n_true(&exact));
    assert!(n_true(&c15_occ) < n_true(&any_occ));
    // The reach index is over the task's orientations: 100 of them, so at the pick
    // (reachable tool-down) it is a multiple of 1/100 and positive.
    let pick = c15
        .at(&Point3::from(cell.pick_pose_world().translation.vector))
        .unwrap();
    assert!(pick.reach_index > 0.0);
    assert_eq!(c15.orientations.count(), 100);
    // The best configuration reproduces the voxel centre (FK) and lies in its branch.
    let tcp = cell.tool.flange_from_tcp;
    for (idx, v) in c15.voxels.iter().enumerate() {
        if v.reach_index == 0.0 {
            assert_eq!(v.best_branch, u8::MAX);
            continue;
        }
        let [i, j, k] = grid.coords(idx);
        let c = grid.center(i, j, k);
        let p = celldesign::kinematics::world_from_tcp(&cell.robot, &v.best_q, &tcp);
        assert!(
            (p.translation.vector - c.coords).norm() < 1e-9,
            "voxel {idx}"
        );
        // Its tool axis lies in the cone.
        let axis = p.rotation * Vector3::z();
        assert!(
            axis.dot(&-Vector3::z()) >= f64::to_radians(15.0).cos() - 1e-9,
            "voxel {idx}: tool axis {axis:?}"
        );
        assert!(v.branches & (1 << v.best_branch) != 0);
    }
}

/// The default cell with a fence panel: 0.6 m wide (x −0.9 … −0.3), 2 cm thick at
/// y = −0.6, 1.2 m high, beside the belt on the green bin's side.
fn fence_cell_toml() -> String {
    format!(
        "{}\n[[obstacles]]\nid = \"fence\"\nshape = \"box\"\nposition = [-0.6, -0.6, 0.6]\nsize = [0.6, 0.02, 1.2]\n",
        include_str!("../cells/default.toml")
    )
}

#[derive(Debug, Clone, Copy)]
struct PlyVertex {
    p: [f32; 3],
    rgb: [u8; 3],
    index: Option<f32>,
    class: Option<u8>,
}

impl ply_rs_bw::ply::PropertyAccess for PlyVertex {
    fn new() -> Self {
        PlyVertex {
            p: [f32::NAN; 3],
            rgb: [0; 3],
            index: None,
            class: None,
        }
    }
    fn set_property(
        &mut self,
        key: &str,
        property: ply_rs_bw::ply::Property,
    ) -> ply_rs_bw::ply::PropertyAccessResult {
        use ply_rs_bw::ply::Property;
        match (key, property) {
            ("x", Property::Float(v)) => self.p[0] = v,
            ("y", Property::Float(v)) => self.p[1] = v,
            ("z", Property::Float(v)) => self.p[2] = v,
            ("red", Property::UChar(v)) => self.rgb[0] = v,
            ("green", Property::UChar(v)) => self.rgb[1] = v,
            ("blue", Property::UChar(v)) => self.rgb[2] = v,
            ("reach_index", Property::Float(v)) => self.index = Some(v),
            ("class", Property::UChar(v)) => self.class = Some(v),
            (k, p) => panic!("unexpected PLY property {k}: {p:?}"),
        }
        ply_rs_bw::ply::PropertyAccessResult::Set
    }
}

fn read_ply(path: &std::path::Path) -> (ply_rs_bw::ply::Header, Vec<PlyVertex>) {
    let f = std::fs::File::open(path).unwrap();
    let mut r = ply_rs_bw::parser::Reader::new(std::io::BufReader::new(f));
    let parser = ply_rs_bw::parser::Parser::<PlyVertex>::new();
    let header = parser.read_header(&mut r).unwrap();
    assert_eq!(
        header.encoding,
        ply_rs_bw::ply::Encoding::BinaryLittleEndian
    );
    let def = &header.elements["vertex"];
    let v = parser
        .read_payload_for_element(&mut r, def, &header)
        .unwrap();
    (header, v)
}

#[test]
fn cli_ply_reads_back_with_the_csv_counts_and_viridis_colours() {
    // The published viridis end points (matplotlib: #440154, #fde725), ±1 per channel.
    let near = |a: [u8; 3], b: [u8; 3]| a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= 1);
    assert!(near(celldesign::report::reach_colour(0.0), [68, 1, 84]));
    assert!(near(celldesign::report::reach_colour(1.0), [253, 231, 37]));
    let dir = tempfile::tempdir().unwrap();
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
            "--out",
            "m.stl",
            "--csv",
            "m.csv",
            "--ply",
            "m.ply",
            "--quiet",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let csv = std::fs::read_to_string(dir.path().join("m.csv")).unwrap();
    let mut reachable = std::collections::BTreeMap::new();
    for line in csv.lines().skip(1) {
        let v: Vec<&str> = line.split(',').collect();
        let index: f32 = v[3].parse().unwrap();
        if index > 0.0 {
            let key = [0, 1, 2].map(|i| (v[i].parse::<f64>().unwrap() * 1000.0).round() as i64);
            reachable.insert(key, index);
        }
    }
    let (header, verts) = read_ply(&dir.path().join("m.ply"));
    assert_eq!(header.elements["vertex"].count, reachable.len());
    assert_eq!(verts.len(), reachable.len());
    assert!(stdout(&o).contains(&format!("wrote m.ply: {} points", verts.len())));
    let mut distinct = std::collections::BTreeSet::new();
    for v in &verts {
        let key = v.p.map(|x| (f64::from(x) * 1000.0).round() as i64);
        let index = reachable[&key];
        assert_eq!(v.index, Some(index));
        assert_eq!(v.rgb, celldesign::report::reach_colour(index));
        distinct.insert(v.rgb);
    }
    assert!(
        distinct.len() > 3,
        "a real colour map: {} colours",
        distinct.len()
    );
}

fn compare_run(dir: &std::path::Path, other: &str, threads: &str) -> serde_json::Value {
    let o = run_in(
        dir,
        &[
            "workspace",
            "--resolution",
            "0.1",
            "--directions",
            "12",
            "--rolls",
            "1",
            "--out",
            &format!("c{threads}/ws.stl"),
            "--compare",
            other,
            "--threads",
            threads,
            "--format",
            "json",
            "--quiet",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    serde_json::from_str(&stdout(&o)).unwrap()
}

#[test]
fn cli_compare_with_itself_is_empty_and_a_fence_loses_reach_behind_it() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("default.toml"),
        include_str!("../cells/default.toml"),
    )
    .unwrap();
    std::fs::write(dir.path().join("fence.toml"), fence_cell_toml()).unwrap();
    let same = compare_run(dir.path(), "default.toml", "2");
    let c = &same["compare"];
    assert_eq!(c["voxels"]["lost"], 0, "{c}");
    assert_eq!(c["voxels"]["gained"], 0, "{c}");
    assert_eq!(c["voxels"]["kept"], same["voxels_reachable"]);
    for t in c["targets"].as_array().unwrap() {
        assert_eq!(t["index_a"], t["index_b"], "{t}");
    }
    let mut bytes = Vec::new();
    for threads in ["1", "2"] {
        let fence = compare_run(dir.path(), "fence.toml", threads);
        let c = &fence["compare"];
        let lost = c["voxels"]["lost"].as_u64().unwrap();
        assert_eq!(c["voxels"]["gained"], 0, "a fence never adds reach: {c}");
        assert!(lost > 0, "{c}");
        let d = dir.path().join(format!("c{threads}"));
        let (_, verts) = read_ply(&d.join("ws_compare.ply"));
        let lost_pts: Vec<_> = verts.iter().filter(|v| v.class == Some(0)).collect();
        assert_eq!(lost_pts.len() as u64, lost);
        for v in &verts {
            let class = v.class.unwrap() as usize;
            assert_eq!(v.rgb, celldesign::report::CLASS_COLOURS[class]);
        }
        // Near the panel: the lost voxels lie on its side of the robot, within half a
        // metre of the panel or in its shadow seen from the base (y < −0.6).
        let mut near = 0;
        for v in &lost_pts {
            let (x, y) = (f64::from(v.p[0]), f64::from(v.p[1]));
            let dx = (x - -0.6).abs() - 0.3;
            let dy = (y - -0.6).abs();
            if x < 0.0 && ((dx.max(0.0).hypot(dy)) < 0.5 || y < -0.6) {
                near += 1;
            }
        }
        assert!(
            near as f64 >= 0.95 * lost_pts.len() as f64,
            "{near} of {} lost voxels near the panel",
            lost_pts.len()
        );
        // The lost STL encloses the lost volume.
        let stl = std::fs::read(d.join("ws_lost.stl")).unwrap();
        let check = check_mesh(&read_stl_mesh(&stl).unwrap());
        let lost_m3 = c["volume_m3"]["lost"].as_f64().unwrap();
        assert!(check.is_watertight());
        assert!(
            check.volume_m3 >= lost_m3 * (1.0 - 1e-5),
            "{check:?} vs {lost_m3}"
        );
        assert!(d.join("compare_change_top.png").exists());
        eprintln!("fence: {lost} voxels lost, {lost_m3:.3} m³");
        bytes.push(
            [
                "ws.stl",
                "ws_lost.stl",
                "ws_kept.stl",
                "ws_compare.ply",
                "compare_pick.png",
            ]
            .map(|f| std::fs::read(d.join(f)).unwrap()),
        );
    }
    assert!(
        bytes[0] == bytes[1],
        "compare outputs differ between 1 and 2 threads"
    );
}

#[test]
fn cli_task_orientation_map_is_smaller_than_any_and_threads_agree() {
    let dir = tempfile::tempdir().unwrap();
    let mut outs = Vec::new();
    for (orientation, threads) in [("any", "2"), ("tool-down:15", "1"), ("tool-down:15", "2")] {
        let o = run_in(
            dir.path(),
            &[
                "workspace",
                "--resolution",
                "0.2",
                "--directions",
                "10",
                "--rolls",
                "2",
                "--orientation",
                orientation,
                "--threads",
                threads,
                "--out",
                &format!("o{threads}.stl"),
                "--csv",
                &format!("o{threads}.csv"),
                "--ply",
                &format!("o{threads}.ply"),
                "--format",
                "json",
                "--quiet",
            ],
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        let files = ["stl", "csv", "ply"]
            .map(|e| std::fs::read(dir.path().join(format!("o{threads}.{e}"))).unwrap());
        outs.push((v, files));
    }
    let any = outs[0].0["voxels_reachable"].as_u64().unwrap();
    let cone = outs[1].0["voxels_reachable"].as_u64().unwrap();
    assert!(cone < any && cone > 0, "{cone} vs {any}");
    assert_eq!(outs[1].0["orientations_per_voxel"], 20);
    assert!(
        outs[1].0["orientations"]
            .as_str()
            .unwrap()
            .contains("within 15.0° of world −z")
    );
    assert!(outs[1].1 == outs[2].1, "1 and 2 threads differ");
    // The CSV's best configuration reaches its voxel centre with the tool in the cone.
    let cell = default_cell();
    let csv = String::from_utf8(outs[1].1[1].clone()).unwrap();
    let mut rows = 0;
    for line in csv.lines().skip(1) {
        let v: Vec<&str> = line.split(',').collect();
        assert_eq!(v.len(), 14, "{line}");
        if v[7].is_empty() {
            continue;
        }
        let q: [f64; 6] = std::array::from_fn(|i| v[8 + i].parse().unwrap());
        let p = celldesign::kinematics::world_from_tcp(&cell.robot, &q, &cell.tool.flange_from_tcp);
        let c = Vector3::new(
            v[0].parse().unwrap(),
            v[1].parse().unwrap(),
            v[2].parse().unwrap(),
        );
        assert!((p.translation.vector - c).norm() < 1e-9, "{line}");
        let down = (p.rotation * Vector3::z()).dot(&-Vector3::z());
        assert!(down >= f64::to_radians(15.0).cos() - 1e-9, "{line}");
        rows += 1;
    }
    assert_eq!(rows as u64, cone);
}
