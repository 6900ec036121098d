//! Seeing the cell: the glTF scene (`view`), its animations (`simulate --gltf`,
//! `verify --gltf`), the video (`simulate --video`) and the HTML report.
//!
//! glTF files are read back with the `gltf` crate (an independent reader), node poses
//! composed here from the file's numbers, and compared with the library's FK.

use std::collections::BTreeMap;

use celldesign::collision::cell_bodies;
use celldesign::kinematics::{link_frames, world_from_tcp};
use celldesign::math::{Iso3, Joints, Translation3, UnitQuaternion, Vector3};
use celldesign::motion::TargetId;
use celldesign::scene3d::srgb_to_linear;
use nalgebra::Quaternion;

use crate::cli::{run_in, stderr, stdout};

/// A loaded `.glb`: the document, its binary chunk, and each node's parent.
pub struct Loaded {
    pub gltf: gltf::Gltf,
    pub parent: BTreeMap<usize, usize>,
}

impl Loaded {
    pub fn read(path: &std::path::Path) -> Self {
        let bytes = std::fs::read(path).unwrap();
        let gltf = gltf::Gltf::from_slice(&bytes).expect("a valid glTF the gltf crate loads");
        let mut parent = BTreeMap::new();
        for n in gltf.document.nodes() {
            for c in n.children() {
                assert!(
                    parent.insert(c.index(), n.index()).is_none(),
                    "node {} has two parents",
                    c.index()
                );
            }
        }
        Self { gltf, parent }
    }

    pub fn node(&self, name: &str) -> gltf::Node<'_> {
        let mut found = self
            .gltf
            .document
            .nodes()
            .filter(|n| n.name() == Some(name));
        let n = found
            .next()
            .unwrap_or_else(|| panic!("no node named `{name}`"));
        assert!(found.next().is_none(), "two nodes named `{name}`");
        n
    }

    pub fn names(&self) -> Vec<String> {
        self.gltf
            .document
            .nodes()
            .filter_map(|n| n.name().map(String::from))
            .collect()
    }

    pub fn parent_name(&self, name: &str) -> Option<String> {
        let i = self.node(name).index();
        let p = *self.parent.get(&i)?;
        self.gltf
            .document
            .nodes()
            .nth(p)
            .and_then(|n| n.name().map(String::from))
    }

    pub fn blob(&self) -> &[u8] {
        self.gltf.blob.as_deref().expect("a BIN chunk")
    }

    /// A node's own transform, with per-node overrides (animated values).
    fn local(node: &gltf::Node<'_>, overrides: &BTreeMap<usize, Iso3>) -> Iso3 {
        if let Some(x) = overrides.get(&node.index()) {
            return *x;
        }
        let (t, r, s) = node.transform().decomposed();
        assert_eq!(s, [1.0, 1.0, 1.0], "only cubes are scaled");
        iso(t, r)
    }

    /// The pose of a node in glTF's root frame (y up), composed from the file's
    /// numbers (in f64).
    pub fn gltf_from_node(&self, name: &str, overrides: &BTreeMap<usize, Iso3>) -> Iso3 {
        let nodes: Vec<gltf::Node<'_>> = self.gltf.document.nodes().collect();
        let mut i = self.node(name).index();
        let mut pose = Self::local(&nodes[i], overrides);
        while let Some(&p) = self.parent.get(&i) {
            pose = Self::local(&nodes[p], overrides) * pose;
            i = p;
        }
        pose
    }

    /// The pose of a node in the cell's world (z up): the root's y-up conversion undone.
    pub fn world_from_node(&self, name: &str, overrides: &BTreeMap<usize, Iso3>) -> Iso3 {
        let root = self.node("world (z up)");
        let (t, r, _) = root.transform().decomposed();
        iso(t, r).inverse() * self.gltf_from_node(name, overrides)
    }
}

pub fn iso(t: [f32; 3], r: [f32; 4]) -> Iso3 {
    let q = UnitQuaternion::from_quaternion(Quaternion::new(
        r[3] as f64,
        r[0] as f64,
        r[1] as f64,
        r[2] as f64,
    ));
    Iso3::from_parts(Translation3::new(t[0] as f64, t[1] as f64, t[2] as f64), q)
}

/// Where each link's shapes are: (node name, DH frame index), one node per convex
/// piece ("upper arm piece 2") or one per link without pieces, as the scene draws them.
pub fn link_nodes(cell: &celldesign::model::Cell) -> Vec<(String, usize)> {
    let col = celldesign::collision::CollisionModel::new(cell).unwrap();
    let mut out = Vec::new();
    for l in col.links() {
        let n = l.pieces.len().max(1);
        for k in 0..n {
            let name = if n == 1 {
                l.id.name().to_string()
            } else {
                format!("{} piece {}", l.id.name(), k + 1)
            };
            out.push((name, l.frame));
        }
    }
    out
}

/// Largest distance between the link nodes' origins and FK's frames (m), and between
/// the `tcp` node and FK's TCP, for joints `q` with node overrides (animation).
pub fn chain_error_m(
    loaded: &Loaded,
    cell: &celldesign::model::Cell,
    q: &Joints,
    overrides: &BTreeMap<usize, Iso3>,
) -> f64 {
    let frames = link_frames(&cell.robot, q);
    let mut worst: f64 = 0.0;
    for (name, frame) in link_nodes(cell) {
        let got = loaded.world_from_node(&name, overrides);
        let want = cell.robot.world_from_base * frames[frame];
        // Compare the frame's origin and a point 1 m along each axis.
        for p in [Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()] {
            let e = (got * nalgebra::Point3::from(p) - want * nalgebra::Point3::from(p)).norm();
            worst = worst.max(e);
        }
    }
    let tcp = loaded.world_from_node("tcp", overrides);
    let want = world_from_tcp(&cell.robot, q, &cell.tool.flange_from_tcp);
    worst.max((tcp.translation.vector - want.translation.vector).norm())
}

fn write_cell_with_obstacles(dir: &std::path::Path) -> std::path::PathBuf {
    // A tetrahedron STL (ASCII, millimetres) and a cylinder, away from the arm.
    let stl = "solid t\n\
        facet normal 0 0 -1\n outer loop\n vertex 0 0 0\n vertex 0 100 0\n vertex 100 0 0\n endloop\nendfacet\n\
        facet normal 0 -1 0\n outer loop\n vertex 0 0 0\n vertex 100 0 0\n vertex 0 0 100\n endloop\nendfacet\n\
        facet normal -1 0 0\n outer loop\n vertex 0 0 0\n vertex 0 0 100\n vertex 0 100 0\n endloop\nendfacet\n\
        facet normal 1 1 1\n outer loop\n vertex 100 0 0\n vertex 0 100 0\n vertex 0 0 100\n endloop\nendfacet\n\
        endsolid t\n";
    std::fs::write(dir.join("tetra.stl"), stl).unwrap();
    let mut toml = crate::cli::default_toml();
    toml.push_str(
        "\n[[obstacles]]\nid = \"guard\"\nshape = \"mesh\"\npath = \"tetra.stl\"\nscale = 0.001\nposition = [1.8, 1.8, 0.0]\n\
         \n[[obstacles]]\nid = \"pillar\"\nshape = \"cylinder\"\nradius = 0.1\nheight = 1.0\nposition = [-1.8, 1.8, 0.5]\n",
    );
    let path = dir.join("cell.toml");
    std::fs::write(&path, toml).unwrap();
    path
}

#[test]
fn view_writes_the_cell_and_the_robot_chain_as_gltf() {
    let dir = tempfile::tempdir().unwrap();
    let cell_path = write_cell_with_obstacles(dir.path());
    let o = run_in(
        dir.path(),
        &["view", "--cell", "cell.toml", "--out", "out/cell.glb"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("out/cell.glb"), "{}", stdout(&o));
    let loaded = Loaded::read(&dir.path().join("out/cell.glb"));
    let cell = celldesign::spec::load_cell_file(&cell_path).unwrap();

    // Every collision body is a node named by its id, with a mesh.
    let bodies = cell_bodies(&cell).unwrap();
    let names = loaded.names();
    for b in &bodies {
        let n = loaded.node(&b.id);
        assert!(n.mesh().is_some(), "{} has no mesh", b.id);
    }
    for want in [
        "conveyor/belt",
        "conveyor/rail_left",
        "conveyor/rail_right",
        "camera/body",
        "obstacle:guard",
        "obstacle:pillar",
        "view frustum",
        "pick",
        "robot base",
        "flange",
        "tcp",
    ] {
        assert!(
            names.iter().any(|n| n == want),
            "no node `{want}` in {names:?}"
        );
    }
    for bin in &cell.bins {
        loaded.node(&format!("bin:{}/floor", bin.id));
        loaded.node(&format!("drop {}", bin.id));
    }
    // One mesh per body, per link piece, per marker, plus frustum and lens.
    let meshes = loaded.gltf.document.meshes().count();
    assert_eq!(
        meshes,
        bodies.len() + link_nodes(&cell).len() + 1 + cell.bins.len() + 2
    );
    // The STL obstacle keeps its four triangles.
    let guard = loaded.node("obstacle:guard").mesh().unwrap();
    let prim = guard.primitives().next().unwrap();
    assert_eq!(prim.indices().unwrap().count(), 12);

    // The robot is a chain: joint i under frame i−1, frame i under joint i, each link
    // under the frame it is fixed in.
    for i in 1..=6 {
        let prev = if i == 1 {
            "robot base".to_string()
        } else {
            format!("frame {}", i - 1)
        };
        assert_eq!(loaded.parent_name(&format!("joint {i}")), Some(prev));
        let frame = if i == 6 {
            "flange".to_string()
        } else {
            format!("frame {i}")
        };
        assert_eq!(loaded.parent_name(&frame), Some(format!("joint {i}")));
    }
    for (name, frame) in link_nodes(&cell) {
        let want = match frame {
            0 => "robot base".to_string(),
            6 => "flange".to_string(),
            f => format!("frame {f}"),
        };
        assert_eq!(loaded.parent_name(&name), Some(want), "{name}");
    }
    // At home, the chain composed from the file is FK (f32 storage: ≤ 1e-6 m).
    let e = chain_error_m(&loaded, &cell, &cell.targets.home, &BTreeMap::new());
    assert!(e < 1e-6, "chain vs FK at home: {e} m");
    // A world point shows at glTF (x, z, −y): the stop point marker.
    let pick = loaded.gltf_from_node("pick", &BTreeMap::new());
    let p = cell.pick_pose_world().translation.vector;
    let g = pick.translation.vector;
    assert!(
        (g - Vector3::new(p.x, p.z, -p.y)).norm() < 1e-6,
        "{g} vs {p}"
    );

    // Materials: bins in their colour, belt dark grey, robot grey with blue joints.
    let color_of = |node: &str| {
        let m = loaded.node(node).mesh().unwrap();
        let prim = m.primitives().next().unwrap();
        let mat = prim.material();
        (
            mat.name().unwrap_or("").to_string(),
            mat.pbr_metallic_roughness().base_color_factor(),
        )
    };
    for bin in &cell.bins {
        let (name, c) = color_of(&format!("bin:{}/wall+x", bin.id));
        assert_eq!(name, format!("bin {}", bin.id));
        let want = bin.color.rgb().map(srgb_to_linear);
        assert_eq!([c[0], c[1], c[2]], want, "{name}");
    }
    let (name, belt) = color_of("conveyor/belt");
    assert_eq!(name, "belt");
    assert!(belt[..3].iter().all(|&c| c < 0.05), "belt {belt:?}");
    let (name, grey) = color_of("upper arm piece 1");
    assert_eq!(name, "robot grey");
    assert!(grey[..3].iter().all(|&c| c > 0.5), "robot grey {grey:?}");
    let (name, blue) = color_of("elbow");
    assert_eq!(name, "robot joint blue");
    assert!(blue[2] > blue[0] + 0.2, "joint blue {blue:?}");
}

#[test]
fn view_workspace_adds_the_reachable_voxels_coloured_by_index() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(
        dir.path(),
        &[
            "view",
            "--workspace",
            "--resolution",
            "0.15",
            "--directions",
            "8",
            "--out",
            "ws.glb",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("boundary voxels"), "{}", stdout(&o));
    let loaded = Loaded::read(&dir.path().join("ws.glb"));
    let cell = celldesign::spec::default_cell();
    let mesh = loaded.node("reachability").mesh().unwrap();
    let prim = mesh.primitives().next().unwrap();
    let reader = prim.reader(|_| Some(loaded.blob()));
    let positions: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
    let colors: Vec<[f32; 3]> = reader.read_colors(0).unwrap().into_rgb_f32().collect();
    assert!(positions.len() > 1000, "{} vertices", positions.len());
    assert_eq!(colors.len(), positions.len());
    // Voxel corners lie within the arm's reach of the shoulder (plus a voxel diagonal).
    let shoulder = cell.robot.world_from_base
        * nalgebra::Point3::from(Vector3::from(cell.robot.shoulder_base_m()));
    let reach = cell.robot.max_reach_m(&cell.tool.flange_from_tcp);
    for p in &positions {
        let d = (nalgebra::Point3::new(p[0] as f64, p[1] as f64, p[2] as f64) - shoulder).norm();
        assert!(
            d <= reach + 0.15 * 3f64.sqrt(),
            "vertex {p:?} {d} m from the shoulder"
        );
    }
    // The colour varies with the index: not one colour for all.
    let distinct: std::collections::BTreeSet<[u32; 3]> =
        colors.iter().map(|c| c.map(f32::to_bits)).collect();
    assert!(distinct.len() >= 3, "{} distinct colours", distinct.len());

    let bad = run_in(dir.path(), &["view", "--workspace", "--resolution", "0"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("--resolution"), "{}", stderr(&bad));
}

/// One animation channel as read back: node index, property, key times and values.
pub struct ReadChannel {
    pub node: usize,
    pub property: gltf::animation::Property,
    pub times: Vec<f32>,
    pub values: Vec<Vec<f32>>,
    pub step: bool,
}

pub fn channels(loaded: &Loaded, anim: &gltf::Animation<'_>) -> Vec<ReadChannel> {
    use gltf::animation::util::ReadOutputs;
    anim.channels()
        .map(|ch| {
            let reader = ch.reader(|_| Some(loaded.blob()));
            let times: Vec<f32> = reader.read_inputs().unwrap().collect();
            let values: Vec<Vec<f32>> = match reader.read_outputs().unwrap() {
                ReadOutputs::Translations(t) => t.map(|v| v.to_vec()).collect(),
                ReadOutputs::Rotations(r) => r.into_f32().map(|v| v.to_vec()).collect(),
                ReadOutputs::Scales(s) => s.map(|v| v.to_vec()).collect(),
                ReadOutputs::MorphTargetWeights(_) => panic!("no morph targets"),
            };
            assert_eq!(times.len(), values.len());
            ReadChannel {
                node: ch.target().node().index(),
                property: ch.target().property(),
                step: ch.sampler().interpolation() == gltf::animation::Interpolation::Step,
                times,
                values,
            }
        })
        .collect()
}

/// The joint nodes' rotation channels, joint 1 first.
fn joint_channels<'a>(loaded: &Loaded, chans: &'a [ReadChannel]) -> Vec<&'a ReadChannel> {
    (1..=6)
        .map(|i| {
            let node = loaded.node(&format!("joint {i}")).index();
            chans
                .iter()
                .find(|c| c.node == node && c.property == gltf::animation::Property::Rotation)
                .unwrap_or_else(|| panic!("joint {i} has no rotation channel"))
        })
        .collect()
}

/// Node overrides for key `k` of the joint channels; with `mix` in (0, 1), slerp
/// between keys `k` and `k + 1` (what glTF's LINEAR means for rotations).
fn joint_overrides(
    loaded: &Loaded,
    joints: &[&ReadChannel],
    k: usize,
    mix: f64,
) -> BTreeMap<usize, Iso3> {
    let mut o = BTreeMap::new();
    for (i, ch) in joints.iter().enumerate() {
        let q = |k: usize| {
            let v = &ch.values[k];
            iso([0.0; 3], [v[0], v[1], v[2], v[3]]).rotation
        };
        let r = if mix > 0.0 {
            q(k).slerp(&q(k + 1), mix)
        } else {
            q(k)
        };
        let node = loaded.node(&format!("joint {}", i + 1)).index();
        o.insert(node, Iso3::from_parts(Translation3::identity(), r));
    }
    o
}

#[test]
fn simulated_run_as_gltf_animation_is_fk_of_the_simulated_joints() {
    use celldesign::scene3d::{CellScene, SceneMotion};
    use celldesign::sim::{self, SimFrame, SimOptions, Watch};
    let cell = celldesign::spec::default_cell();
    let mut opts = SimOptions::for_cell(&cell);
    opts.duration_s = 20.0;
    let mut frames: Vec<SimFrame> = Vec::new();
    let mut push = |f: &SimFrame| frames.push(f.clone());
    let mut watch = Watch {
        every_s: 1.0 / 30.0,
        on_frame: &mut push,
    };
    let mut perception = sim::default_perception(&cell).unwrap();
    let run = sim::simulate_watched(
        &cell,
        &opts,
        perception.as_mut(),
        &mut |_| {},
        Some(&mut watch),
    )
    .unwrap();
    assert!(frames.len() >= 590, "{} frames in 20 s", frames.len());
    let last = frames.last().unwrap();
    assert_eq!(last.produced, run.report.produced);
    assert_eq!(last.sorted, run.report.sorted_correctly);
    assert_eq!(last.in_gripper, run.report.in_gripper);
    assert!(run.report.sorted_correctly >= 1, "{:?}", run.report);

    let motion = SceneMotion::from_sim_frames("simulation", &frames);
    let mut scene = CellScene::new(&cell, &cell.targets.home).unwrap();
    scene.add_motion(&motion).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.glb");
    std::fs::write(&path, scene.to_glb()).unwrap();
    let loaded = Loaded::read(&path);
    let anims: Vec<_> = loaded.gltf.document.animations().collect();
    assert_eq!(anims.len(), 1);
    let chans = channels(&loaded, &anims[0]);
    assert_eq!(chans.len(), 6 + 3 * run.report.produced);
    let joints = joint_channels(&loaded, &chans);
    let times = &joints[0].times;
    assert_eq!(times.len(), frames.len());
    // ≥ 30 keys per second, over the whole run.
    let span_s = (times[times.len() - 1] - times[0]) as f64;
    assert!(
        times.len() as f64 / span_s >= 29.9,
        "{} keys over {span_s} s",
        times.len()
    );
    // At every key, the chain composed from the file is FK of the simulated joints.
    let mut worst: f64 = 0.0;
    for (k, f) in frames.iter().enumerate() {
        assert!((times[k] as f64 - f.time_s).abs() < 1e-5);
        let o = joint_overrides(&loaded, &joints, k, 0.0);
        worst = worst.max(chain_error_m(&loaded, &cell, &f.q, &o));
    }
    assert!(worst < 1e-6, "chain vs FK at the keys: {worst} m");
    // Between keys, slerp of each joint rotation is FK of the linearly interpolated
    // joints.
    let mut worst_mid: f64 = 0.0;
    for k in (0..frames.len() - 1).step_by(7) {
        let o = joint_overrides(&loaded, &joints, k, 0.5);
        let q: Joints = std::array::from_fn(|i| 0.5 * (frames[k].q[i] + frames[k + 1].q[i]));
        worst_mid = worst_mid.max(chain_error_m(&loaded, &cell, &q, &o));
    }
    assert!(worst_mid < 1e-6, "chain vs FK between keys: {worst_mid} m");
    // Cubes: hidden until produced, then shown; the last key is the last pose seen.
    for (id, cube) in motion.cubes.iter().enumerate() {
        let node = loaded.node(&cube.name).index();
        let scale = chans
            .iter()
            .find(|c| c.node == node && c.property == gltf::animation::Property::Scale)
            .unwrap();
        assert!(scale.step);
        if cube.produced_s > 0.0 {
            assert_eq!(scale.values, vec![vec![0.0; 3], vec![1.0; 3]], "cube {id}");
            assert!((scale.times[1] as f64 - cube.produced_s).abs() < 1e-5);
        }
        let tr = chans
            .iter()
            .find(|c| c.node == node && c.property == gltf::animation::Property::Translation)
            .unwrap();
        let want = frames.last().unwrap().cubes[id]
            .world_from_cube
            .translation
            .vector;
        let got = tr.values.last().unwrap();
        let e = (Vector3::new(got[0] as f64, got[1] as f64, got[2] as f64) - want).norm();
        assert!(e < 1e-6, "cube {id} last pose off by {e} m");
    }
}

#[test]
fn certified_cycle_as_gltf_animation_plays_the_certified_trajectories() {
    use celldesign::collision::Scratch;
    use celldesign::motion::{CellIk, CyclePlan};
    use celldesign::scene3d::{CellScene, SceneMotion};
    use celldesign::verify::{SimSetting, VerifyOptions, verify_cell};
    let cell = celldesign::spec::default_cell();
    let report = verify_cell(
        &cell,
        "default",
        &VerifyOptions {
            simulation: SimSetting::SKIP,
            suggest_fixes: false,
        },
    )
    .unwrap();
    assert_eq!(report.cycles.len(), cell.bins.len());
    // The default cell blends every cycle through the pick approach: what this test is
    // about.
    assert!(
        report.cycles.iter().all(|c| c.blended),
        "{:?}",
        report.cycles
    );
    let ik = CellIk::new(&cell).unwrap();
    let plan = CyclePlan::for_cell(&ik, &mut Scratch::default());
    let motion = SceneMotion::from_certified_cycles(&cell, &plan).unwrap();
    // The animation lasts the certified cycle times, which are shorter than stopping at
    // the pick approach.
    let total_s: f64 = report
        .cycles
        .iter()
        .map(|c| c.motion_s + c.actuation_s)
        .sum();
    let stop_and_go_s: f64 = report.cycles.iter().map(|c| c.stop_and_go_s).sum();
    let end_s = *motion.robot.times_s.last().unwrap();
    assert!((end_s - total_s).abs() < 1e-9, "{end_s} s vs {total_s} s");
    assert!(stop_and_go_s - total_s > 0.1 * report.cycles.len() as f64);
    let mut scene = CellScene::new(&cell, &cell.targets.home).unwrap();
    scene.add_motion(&motion).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cycle.glb");
    std::fs::write(&path, scene.to_glb()).unwrap();
    let loaded = Loaded::read(&path);
    let anims: Vec<_> = loaded.gltf.document.animations().collect();
    assert_eq!(anims.len(), 1);
    let chans = channels(&loaded, &anims[0]);
    let joints = joint_channels(&loaded, &chans);
    assert_eq!(joints[0].times.len(), motion.robot.times_s.len());
    // The plan verify certifies, built again here (deterministic): each colour's loop
    // starts at the pick with the grip, blends to its drop, releases, blends back. At
    // a few times inside each blend the animated joints are the certified
    // trajectory's, in the samples and in the file; the stop-and-go moves would be
    // elsewhere.
    let act_s = cell.tool.gripper.actuation_time_s;
    let (mut start_s, mut checked, mut off_stop_and_go) = (0.0, 0, 0);
    let mut worst_between_m: f64 = 0.0;
    for cycle in &report.cycles {
        let drop = TargetId::BinDrop(cycle.bin.clone());
        let (pick, pa) = (&TargetId::Pick, &TargetId::PickApproach);
        let out = plan.blend(pick, &drop).unwrap();
        let back = plan.blend(&drop, pick).unwrap();
        let up = plan.find(pick, pa).unwrap();
        let over = plan.find(pa, &drop).unwrap();
        let legs = [
            (start_s + act_s, out),
            (start_s + 2.0 * act_s + out.duration_s(), back),
        ];
        for (leg_s, b) in legs {
            // Between two keys the viewer shows FK of the linearly interpolated joints:
            // within a millimetre of the trajectory at 60 Hz (`KEY_RATE_HZ`).
            worst_between_m =
                worst_between_m.max(tcp_error_between_keys_m(&cell, &motion, leg_s, b));
            for frac in [0.2, 0.5, 0.8] {
                let t = leg_s + frac * b.duration_s();
                let k = motion.robot.times_s.partition_point(|&x| x < t);
                let tk = motion.robot.times_s[k];
                assert!(tk - t < 1.0 / 59.0, "no key near {t} s");
                let want = b.trajectory.sample(tk - leg_s).q;
                let got = motion.robot.q[k];
                let e = (0..6).map(|i| (got[i] - want[i]).abs()).fold(0.0, f64::max);
                assert!(e < 1e-9, "{} at {tk} s: {got:?} vs {want:?}", b.id());
                let o = joint_overrides(&loaded, &joints, k, 0.0);
                let e_m = chain_error_m(&loaded, &cell, &want, &o);
                assert!(e_m < 1e-6, "{} at {tk} s: the file is {e_m} m off", b.id());
                checked += 1;
                // Where the stop-and-go lift and transfer would put the arm then.
                if b.carrying {
                    let u = tk - leg_s;
                    let q_sg = if u < up.duration_s() {
                        up.trajectory.sample(u).q
                    } else {
                        over.trajectory.sample(u - up.duration_s()).q
                    };
                    if (0..6).any(|i| (q_sg[i] - want[i]).abs() > 1e-3) {
                        off_stop_and_go += 1;
                    }
                }
            }
        }
        start_s += cycle.motion_s + cycle.actuation_s;
    }
    assert_eq!(checked, 6 * report.cycles.len());
    assert!(
        off_stop_and_go > 0,
        "the blends sample like the stop-and-go moves"
    );
    assert!(
        worst_between_m < 1e-3,
        "TCP {worst_between_m} m off between keys"
    );
    assert_keys_reach_the_pick_and_cubes_end_in_their_bins(
        &loaded, &cell, &motion, &joints, &report,
    );
}

/// The largest TCP distance (m) between FK of the joints interpolated halfway between
/// two keys and the blend's exact trajectory there, over the keys of blend `b` started
/// at `leg_s`.
fn tcp_error_between_keys_m(
    cell: &celldesign::model::Cell,
    motion: &celldesign::scene3d::SceneMotion,
    leg_s: f64,
    b: &celldesign::motion::CycleBlend,
) -> f64 {
    let mut worst_m: f64 = 0.0;
    let ts = &motion.robot.times_s;
    let (k0, k1) = (
        ts.partition_point(|&x| x < leg_s),
        ts.partition_point(|&x| x <= leg_s + b.duration_s()),
    );
    for k in k0..k1 - 1 {
        let mid_s = 0.5 * (ts[k] + ts[k + 1]);
        let (q0, q1) = (motion.robot.q[k], motion.robot.q[k + 1]);
        let lerp: Joints = std::array::from_fn(|i| 0.5 * (q0[i] + q1[i]));
        let exact = b.trajectory.sample(mid_s - leg_s).q;
        let tcp = |q: &Joints| {
            world_from_tcp(&cell.robot, q, &cell.tool.flange_from_tcp)
                .translation
                .vector
        };
        worst_m = worst_m.max((tcp(&lerp) - tcp(&exact)).norm());
    }
    worst_m
}

/// Every key of the animated chain is FK of its joints, the TCP reaches the pick in
/// each cycle, keys come at ≥ 30 Hz inside every move, and each cube ends in its bin.
fn assert_keys_reach_the_pick_and_cubes_end_in_their_bins(
    loaded: &Loaded,
    cell: &celldesign::model::Cell,
    motion: &celldesign::scene3d::SceneMotion,
    joints: &[&ReadChannel],
    report: &celldesign::verify::CellReport,
) {
    let mut worst: f64 = 0.0;
    let mut at_pick = 0;
    let pick = cell.pick_pose_world().translation.vector;
    for (k, q) in motion.robot.q.iter().enumerate() {
        let o = joint_overrides(loaded, joints, k, 0.0);
        worst = worst.max(chain_error_m(loaded, cell, q, &o));
        // The TCP from the file reaches the cell's pick pose (an independent number).
        let tcp = loaded.world_from_node("tcp", &o).translation.vector;
        if (tcp - pick).norm() < 1e-5 {
            at_pick += 1;
        }
    }
    assert!(worst < 1e-6, "chain vs FK: {worst} m");
    // Each colour's cycle reaches the pick and dwells there (two keys per visit).
    assert!(
        at_pick >= 2 * report.cycles.len(),
        "{at_pick} keys at the pick"
    );
    // Keys at ≥ 30 Hz inside every move.
    let gaps = joints[0].times.windows(2).map(|w| w[1] - w[0]);
    let act = cell.tool.gripper.actuation_time_s as f32;
    assert!(
        gaps.filter(|g| (g - act).abs() > 1e-4)
            .all(|g| g <= 1.0 / 30.0 + 1e-5)
    );
    // One cube per colour, riding with the tool: at the end it rests in its bin.
    assert_eq!(motion.cubes.len(), report.cycles.len());
    for (cube, cycle) in motion.cubes.iter().zip(&report.cycles) {
        let bin = cell.bins.iter().find(|b| b.id == cycle.bin).unwrap();
        let end = cube.world_from_cube.last().unwrap();
        let in_bin = bin.world_from_bin.inverse() * nalgebra::Point3::from(end.translation.vector);
        assert!(
            in_bin.x.abs() < 0.5 * bin.inner_size_m[0]
                && in_bin.y.abs() < 0.5 * bin.inner_size_m[1]
                && (in_bin.z - 0.5 * cell.producer.cube_size_m).abs() < 1e-9,
            "{} ends at {in_bin} in bin {}",
            cube.name,
            bin.id
        );
    }
}

#[test]
fn simulate_and_verify_write_gltf_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(
        dir.path(),
        &[
            "simulate",
            "--duration",
            "10",
            "--quiet",
            "--format",
            "json",
            "--gltf",
            "out/run.glb",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("stdout stays JSON");
    let produced = json["runs"][0]["produced"]
        .as_u64()
        .or(json["produced"].as_u64())
        .unwrap();
    assert!(stderr(&o).contains("out/run.glb"), "{}", stderr(&o));
    let loaded = Loaded::read(&dir.path().join("out/run.glb"));
    let anim = loaded.gltf.document.animations().next().unwrap();
    assert_eq!(anim.channels().count(), 6 + 3 * produced as usize);

    let o = run_in(dir.path(), &["verify", "--no-sim", "--gltf", "cycle.glb"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("certified cycle"), "{}", stderr(&o));
    let loaded = Loaded::read(&dir.path().join("cycle.glb"));
    assert_eq!(loaded.gltf.document.animations().count(), 1);

    // More than one run cannot be recorded.
    let o = run_in(dir.path(), &["simulate", "--runs", "2", "--gltf", "x.glb"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--gltf"), "{}", stderr(&o));
}

/// Decodes every frame of a GIF: (delay in ms, RGB picture).
fn gif_frames(path: &std::path::Path) -> Vec<(u32, image::RgbImage)> {
    use image::AnimationDecoder;
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let dec = image::codecs::gif::GifDecoder::new(file).expect("a GIF image decodes");
    dec.into_frames()
        .map(|f| {
            let f = f.unwrap();
            let (n, d) = f.delay().numer_denom_ms();
            let rgb = image::DynamicImage::ImageRgba8(f.into_buffer()).into_rgb8();
            (n / d.max(1), rgb)
        })
        .collect()
}

/// Mean absolute difference of two pictures over a pixel rectangle (grey levels).
fn mean_diff(a: &image::RgbImage, b: &image::RgbImage, r: [u32; 4]) -> f64 {
    let mut sum = 0u64;
    let mut n = 0u64;
    for y in r[1]..r[3] {
        for x in r[0]..r[2] {
            for (ca, cb) in a.get_pixel(x, y).0.iter().zip(b.get_pixel(x, y).0) {
                sum += u64::from(ca.abs_diff(cb));
                n += 1;
            }
        }
    }
    sum as f64 / n.max(1) as f64
}

#[test]
fn simulate_video_shows_the_robot_moving_and_the_reported_counts() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h, fps, duration) = (320u32, 180u32, 4u32, 30u32);
    let o = run_in(
        dir.path(),
        &[
            "simulate",
            "--duration",
            &duration.to_string(),
            "--quiet",
            "--format",
            "json",
            "--video",
            "run.gif",
            "--video-size",
            &format!("{w}x{h}"),
            "--video-fps",
            &fps.to_string(),
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let report: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("stdout stays JSON");
    let frames = gif_frames(&dir.path().join("run.gif"));
    assert_eq!(frames.len(), (duration * fps) as usize);
    assert!(frames.len() >= 20);
    for (delay_ms, img) in &frames {
        assert_eq!(*delay_ms, 1000 / fps);
        assert_eq!(img.dimensions(), (w, h));
    }
    // The last frame's caption is the report's end state.
    let count = |k: &str| report[k].as_u64().unwrap();
    let expected = format!(
        "t = {duration}.0 s    produced {}    sorted {}    in gripper {}",
        count("produced"),
        count("sorted_correctly"),
        count("in_gripper")
    );
    assert!(count("sorted_correctly") >= 3, "{report}");
    assert!(
        stderr(&o).contains(&format!("last caption `{expected}`")),
        "{}\nexpected `{expected}`",
        stderr(&o)
    );
    // The robot moves: in the picture region of its links at home, some frame differs
    // a lot from the first; the sky in the top left corner stays as it was.
    let cell = celldesign::spec::default_cell();
    let renderer = celldesign::report::VideoRenderer::new(&cell, w, h).unwrap();
    let r = celldesign::report::robot_rect_px(&cell, renderer.camera(), &cell.targets.home)
        .expect("the robot is in view");
    let arm = [
        (r[0] - 5.0).max(0.0) as u32,
        (r[1] - 5.0).max(0.0) as u32,
        ((r[2] + 5.0) as u32).min(w),
        ((r[3] + 5.0) as u32).min(h - renderer.caption_px()),
    ];
    assert!(arm[2] > arm[0] + 5 && arm[3] > arm[1] + 5, "{arm:?}");
    let first = &frames[0].1;
    let moved = frames
        .iter()
        .map(|(_, f)| mean_diff(first, f, arm))
        .fold(0.0, f64::max);
    let sky = frames
        .iter()
        .map(|(_, f)| mean_diff(first, f, [0, 0, 12, 12]))
        .fold(0.0, f64::max);
    assert!(
        moved > 8.0,
        "arm region changes by {moved:.1} grey levels at most"
    );
    assert!(sky < 2.0, "the sky changes by {sky:.1} grey levels");
    // The caption bar changes as time passes (text is drawn).
    let bar = [0, h - renderer.caption_px(), w, h];
    assert!(mean_diff(first, &frames.last().unwrap().1, bar) > 0.5);
}

#[test]
fn simulate_video_bad_input_is_refused_with_the_allowed_values() {
    let dir = tempfile::tempdir().unwrap();
    for (args, says) in [
        (
            &["--video", "v.gif", "--video-size", "0x360"][..],
            "16 … 4096",
        ),
        (
            &["--video", "v.gif", "--video-size", "100000x100"][..],
            "16 … 4096",
        ),
        (
            &["--video", "v.gif", "--video-size", "640"][..],
            "WIDTHxHEIGHT",
        ),
        (&["--video", "v.gif", "--video-fps", "0"][..], "1 … 50"),
        (&["--video", "v.gif", "--video-fps", "51"][..], "1 … 50"),
        (&["--video", "v.mp4"][..], ".gif"),
        (&["--video-fps", "5"][..], "--video"),
        (
            &[
                "--video",
                "v.gif",
                "--duration",
                "86400",
                "--video-size",
                "4096x4096",
            ][..],
            "shorten --duration",
        ),
        (
            &["--video", "v.gif", "--runs", "2"][..],
            "--video records one run",
        ),
    ] {
        let mut all = vec!["simulate", "--quiet"];
        all.extend_from_slice(args);
        let o = run_in(dir.path(), &all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert!(!dir.path().join("v.gif").exists());
    }
}

/// Parses an XHTML-compatible document with quick-xml (unbalanced or unclosed tags,
/// bad entities and bad attributes are errors) and returns, for each `<tr>` of the
/// given class, the unescaped text of its cells.
fn html_rows(html: &str, class: &str) -> Vec<Vec<String>> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(html);
    reader.config_mut().check_end_names = true;
    let mut rows = Vec::new();
    let mut row: Option<Vec<String>> = None;
    let mut cell: Option<String> = None;
    let mut depth = 0i64;
    loop {
        match reader.read_event().expect("well-formed XHTML") {
            Event::Start(e) => {
                depth += 1;
                let name = e.name().as_ref().to_vec();
                if name == b"tr" {
                    let is = e.attributes().any(|a| {
                        let a = a.expect("a well-formed attribute");
                        a.key.as_ref() == b"class" && a.value.as_ref() == class.as_bytes()
                    });
                    row = is.then(Vec::new);
                } else if name == b"td" && row.is_some() {
                    cell = Some(String::new());
                }
            }
            Event::End(e) => {
                depth -= 1;
                if e.name().as_ref() == b"td"
                    && let (Some(r), Some(c)) = (row.as_mut(), cell.take())
                {
                    r.push(c);
                } else if e.name().as_ref() == b"tr"
                    && let Some(r) = row.take()
                {
                    rows.push(r);
                }
            }
            Event::Text(t) => {
                if let Some(c) = cell.as_mut() {
                    c.push_str(&t.xml_content().expect("valid text"));
                }
            }
            Event::GeneralRef(r) => {
                if let Some(c) = cell.as_mut() {
                    let name = r.decode().unwrap().into_owned();
                    let ch = match name.as_str() {
                        "amp" => "&",
                        "lt" => "<",
                        "gt" => ">",
                        "quot" => "\"",
                        "#39" => "'",
                        other => panic!("unexpected entity &{other};"),
                    };
                    c.push_str(ch);
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    assert_eq!(depth, 0, "every element is closed");
    rows
}

/// The unescaped text of every element whose class list holds `class`, children
/// included (the document must be well-formed XHTML).
fn class_texts(html: &str, class: &str) -> Vec<String> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(html);
    reader.config_mut().check_end_names = true;
    let mut out = Vec::new();
    // (depth at which the element opened, its text so far)
    let mut open: Vec<(i64, String)> = Vec::new();
    let mut depth = 0i64;
    let push = |open: &mut Vec<(i64, String)>, t: &str| {
        for (_, s) in open.iter_mut() {
            s.push_str(t);
        }
    };
    loop {
        match reader.read_event().expect("well-formed XHTML") {
            Event::Start(e) => {
                depth += 1;
                let is = e.attributes().any(|a| {
                    let a = a.expect("a well-formed attribute");
                    a.key.as_ref() == b"class"
                        && String::from_utf8_lossy(a.value.as_ref())
                            .split_whitespace()
                            .any(|c| c == class)
                });
                if is {
                    open.push((depth, String::new()));
                }
            }
            Event::End(_) => {
                if open.last().is_some_and(|(d, _)| *d == depth) {
                    out.push(open.pop().unwrap().1);
                }
                depth -= 1;
            }
            Event::Text(t) => push(&mut open, &t.xml_content().expect("valid text")),
            Event::GeneralRef(r) => {
                let name = r.decode().unwrap().into_owned();
                let ch = match name.as_str() {
                    "amp" => "&",
                    "lt" => "<",
                    "gt" => ">",
                    "quot" => "\"",
                    "#39" => "'",
                    other => panic!("unexpected entity &{other};"),
                };
                push(&mut open, ch);
            }
            Event::Eof => break,
            _ => {}
        }
    }
    assert_eq!(depth, 0, "every element is closed");
    out
}

#[test]
fn verify_html_is_well_formed_and_holds_every_finding() {
    let dir = tempfile::tempdir().unwrap();
    // A failing cell whose name needs escaping.
    let src = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/verify/obstacle_in_path.toml"),
    )
    .unwrap();
    let name_line = src
        .lines()
        .find(|l| l.trim_start().starts_with("name"))
        .expect("the cell file has a name");
    let src = src.replacen(name_line, "name = \"pillar <b>&amp; 'wall'\"", 1);
    std::fs::write(dir.path().join("cell.toml"), src).unwrap();
    let o = run_in(
        dir.path(),
        &[
            "verify",
            "cell.toml",
            "--no-sim",
            "--format",
            "json",
            "--html",
            "out/report.html",
            "--gltf",
            "out/cycle.glb",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let html = std::fs::read_to_string(dir.path().join("out/report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(!html.contains("<script"), "no scripts");
    assert!(!html.contains("src=\"http"), "nothing fetched");
    let findings = json["cells"][0]["findings"].as_array().unwrap();
    assert!(findings.iter().any(|f| f["outcome"] == "fail"));
    // Every finding is in the page once, with its binding and fix (failures in the
    // list at the top, the rest in the stage groups).
    let items = class_texts(&html, "finding");
    assert_eq!(items.len(), findings.len());
    for f in findings {
        let s = |k: &str| f[k].as_str().unwrap_or("").to_string();
        let found = items.iter().any(|t| {
            t.contains(&s("message")) && t.contains(&s("binding")) && t.contains(&s("fix"))
        });
        assert!(found, "finding {f} not in the HTML");
    }
    // The failing motion finding carries its fix, in the failures list.
    assert!(
        class_texts(&html, "failure")
            .iter()
            .any(|t| t.contains("fix: ") && t.contains("moving obstacle 'pillar'"))
    );
    // One margins row per target, one cycle row per colour.
    assert_eq!(
        html_rows(&html, "target").len(),
        json["cells"][0]["targets"].as_array().unwrap().len()
    );
    assert_eq!(
        html_rows(&html, "cycle").len(),
        json["cells"][0]["cycles"].as_array().unwrap().len()
    );
    // The name is escaped, the verdict is FAIL, plots and pictures are inline, the
    // glTF is linked relative to the report.
    assert!(html.contains("pillar &lt;b&gt;&amp;amp; &#39;wall&#39;"));
    assert!(html.contains("id=\"verdict\">FAIL<"));
    assert_eq!(html.matches("<svg ").count(), 2);
    // The layout, the reachability section at pick height and the camera frame.
    assert_eq!(html.matches("src=\"data:image/png;base64,").count(), 3);
    assert!(html.contains("href=\"cycle.glb\""));

    // Not an .html name: refused before any work.
    let o = run_in(dir.path(), &["verify", "--no-sim", "--html", "report.pdf"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(".html"), "{}", stderr(&o));
}
