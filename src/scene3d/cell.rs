//! The cell as a glTF scene: every collision body of the cell (what the checks treat as
//! solid), the camera's view frustum, pick and drop markers, the robot as a chain of
//! joint nodes carrying its collision links, and optionally the reachability map.

use gltf_json as json;
use parry3d_f64::shape::TypedShape;
use plotters::style::colors::colormaps::ViridisRGB;

use super::Scene3dError;
use super::glb::{Glb, Material};
use super::mesh::{LineMesh, TriMesh};
use crate::collision::{BodyKind, BodyPart, CellBody, LinkPrimitive, cell_bodies, robot_links};
use crate::kinematics::dh_transform;
use crate::math::{Iso3, Joints, Point3, Translation3, UnitQuaternion, Vector3, vec_from_parry};
use crate::model::{BodyVisual, Cell, PartColor, VisualShape};
use crate::robot_desc::{MeshLimits, MeshProblem, read_stl_vertices};
use crate::vision::{BELT_RGB, FLOOR_RGB, FRAME_RGB, OBSTACLE_RGB, RAIL_RGB, robot_link_rgb};
use crate::workspace::ReachMap;

/// The root node's rotation: world (z up) → glTF (y up), `x → x, z → y, y → −z`, a
/// −90° turn about x. Every other node is in world coordinates below it (metres).
pub fn gltf_from_world() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2)
}

/// Name of the root node.
pub const ROOT_NODE: &str = "world (z up)";

/// Name of joint `i`'s node (1-based, as in the DH table): its rotation is
/// `Rz(q_i + θ_offset_i)` and nothing else, so the robot is animated by joint rotations.
pub fn joint_node_name(i: usize) -> String {
    format!("joint {i}")
}

/// Name of DH frame `i`'s node (fixed offset `Tz(d)·Tx(a)·Rx(α)` below joint `i`;
/// frame 0 is the robot base, frame 6 the flange).
pub fn frame_node_name(i: usize) -> String {
    match i {
        0 => "robot base".into(),
        6 => "flange".into(),
        i => format!("frame {i}"),
    }
}

/// Name of the TCP node (child of the flange at `flange_from_tcp`).
pub const TCP_NODE: &str = "tcp";

/// Camera body colour (sRGB).
const CAMERA_RGB: [u8; 3] = [28, 28, 30];
/// Camera mount colour, aluminium (sRGB).
const MOUNT_RGB: [u8; 3] = [175, 178, 182];
/// View frustum colour (sRGB).
const FRUSTUM_RGB: [u8; 3] = [250, 200, 40];
/// Pick marker colour (sRGB).
const PICK_RGB: [u8; 3] = [255, 120, 0];
/// Radius of the pick and drop marker spheres (m).
const MARKER_RADIUS_M: f64 = 0.015;
/// Colour of a URDF arm's visual shapes (sRGB): a light grey, apart from the collision
/// pieces' colours.
const VISUAL_RGB: [u8; 3] = [214, 216, 220];
/// The most triangles of all a robot's visual meshes together (each read with the mesh
/// reader's budget set to what is left): a ROS-Industrial arm's visual meshes have tens
/// of thousands each.
pub const VISUAL_MAX_TRIANGLES: u64 = 1_000_000;
/// Margin of the drawn floor beyond the cell's bodies (m).
const FLOOR_MARGIN_M: f64 = 0.5;

/// Handles of the robot's joint nodes, for animation.
#[derive(Clone, Debug)]
pub struct RobotNodes {
    /// Joint nodes 1…6.
    pub joints: [json::Index<json::Node>; 6],
    /// Joint offsets added to the joint values (rad), from the DH table.
    pub theta_offset_rad: [f64; 6],
}

impl RobotNodes {
    /// The rotation of joint node `i` (0-based) for joint value `q_rad`.
    pub fn joint_rotation(&self, i: usize, q_rad: f64) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q_rad + self.theta_offset_rad[i])
    }
}

/// A cell scene being built.
pub struct CellScene {
    /// The document.
    pub glb: Glb,
    /// The root node (world frame, z up, under the y-up conversion).
    pub world: json::Index<json::Node>,
    /// The robot's joint nodes.
    pub robot: RobotNodes,
    /// What the scene left out and why (a URDF visual mesh that is not STL, cannot be
    /// read, or is over the triangle budget), one sentence each; empty for every preset.
    pub notes: Vec<String>,
    cube_size_m: f64,
    cube_meshes: Vec<(PartColor, json::Index<json::Mesh>)>,
}

impl CellScene {
    /// The static cell with the robot at joints `q` (rad).
    pub fn new(cell: &Cell, q: &Joints) -> Result<Self, Scene3dError> {
        let mut glb = Glb::new();
        let world = glb.node(
            ROOT_NODE,
            &Iso3::from_parts(Translation3::identity(), gltf_from_world()),
            None,
            None,
        );
        let bodies = cell_bodies(cell)?;
        add_bodies(&mut glb, world, cell, &bodies);
        add_camera(&mut glb, world, cell);
        add_markers(&mut glb, world, cell);
        let mut notes = Vec::new();
        let robot = add_robot(&mut glb, world, cell, q, &mut notes)?;
        Ok(Self {
            glb,
            world,
            robot,
            notes,
            cube_size_m: cell.producer.cube_size_m,
            cube_meshes: Vec::new(),
        })
    }

    /// Adds the reachability map as one vertex-coloured mesh named `reachability`: the
    /// boundary faces of the reachable voxels (index > 0), each coloured by its voxel's
    /// reachability index through the plots' colour map (viridis), half transparent.
    /// Returns the number of voxels drawn on the boundary.
    pub fn add_reach_map(&mut self, map: &ReachMap) -> usize {
        let (mesh, voxels) = reach_boundary_mesh(map);
        if mesh.is_empty() {
            return 0;
        }
        let mat = self.glb.material(
            "reachability",
            Material {
                rgba: [1.0, 1.0, 1.0, 0.45],
                metallic: 0.0,
                roughness: 0.9,
            },
        );
        let m = self.glb.mesh("reachability", &mesh, mat);
        self.glb
            .node("reachability", &Iso3::identity(), Some(m), Some(self.world));
        voxels
    }

    /// A cube node (edge `producer.cube_size_m`, its colour), a child of the world, at
    /// `world_from_cube`. The mesh is shared by every cube of that colour.
    pub fn add_cube(
        &mut self,
        name: &str,
        color: PartColor,
        world_from_cube: &Iso3,
    ) -> json::Index<json::Node> {
        let mesh = match self.cube_meshes.iter().find(|(c, _)| *c == color) {
            Some((_, m)) => *m,
            None => {
                let mat = self.glb.material(
                    &format!("cube {}", color.name()),
                    Material::srgb(color.rgb(), 0.5),
                );
                let h = 0.5 * self.cube_size_m;
                let m = self.glb.mesh(
                    &format!("cube {}", color.name()),
                    &TriMesh::cuboid(&Vector3::new(h, h, h)),
                    mat,
                );
                self.cube_meshes.push((color, m));
                m
            }
        };
        self.glb
            .node(name, world_from_cube, Some(mesh), Some(self.world))
    }

    /// The GLB bytes.
    pub fn to_glb(self) -> Vec<u8> {
        self.glb.to_bytes()
    }
}

/// The colour and roughness of a cell body, by what it is.
fn body_material(cell: &Cell, body: &CellBody) -> (String, Material) {
    match &body.kind {
        BodyKind::Floor => ("floor".into(), Material::srgb(FLOOR_RGB, 0.95)),
        BodyKind::Conveyor if body.part == BodyPart::Belt => {
            ("belt".into(), Material::srgb(BELT_RGB, 0.85))
        }
        BodyKind::Conveyor if matches!(body.part, BodyPart::Rail { .. }) => {
            ("rail".into(), Material::metal(RAIL_RGB))
        }
        BodyKind::Conveyor => ("conveyor frame".into(), Material::metal(FRAME_RGB)),
        BodyKind::Bin(id) => {
            let rgb = cell
                .bins
                .iter()
                .find(|b| &b.id == id)
                .map_or(OBSTACLE_RGB, |b| b.color.rgb());
            (format!("bin {id}"), Material::srgb(rgb, 0.6))
        }
        BodyKind::Camera if body.part == BodyPart::CameraMount => {
            ("camera mount".into(), Material::metal(MOUNT_RGB))
        }
        BodyKind::Camera => ("camera body".into(), Material::srgb(CAMERA_RGB, 0.4)),
        BodyKind::Obstacle(_) => ("obstacle".into(), Material::srgb(OBSTACLE_RGB, 0.7)),
    }
}

/// A body's mesh in its own frame, or `None` for shapes with no finite surface.
fn body_mesh(body: &CellBody, floor_half_m: f64) -> Option<TriMesh> {
    match body.shape.as_typed_shape() {
        TypedShape::Cuboid(c) => Some(TriMesh::cuboid(&vec_from_parry(c.half_extents))),
        TypedShape::Cylinder(c) => {
            // parry's cylinder runs along y; the mesh is built on z and turned z → y.
            let mut m = TriMesh::default();
            m.append(
                &TriMesh::cylinder_centered(c.radius, c.half_height),
                &Iso3::rotation(Vector3::x() * -std::f64::consts::FRAC_PI_2),
            );
            Some(m)
        }
        TypedShape::TriMesh(t) => {
            let vertices: Vec<Point3<f64>> = t
                .vertices()
                .iter()
                .map(|v| Point3::from(vec_from_parry(*v)))
                .collect();
            Some(TriMesh::flat(&vertices, t.indices()))
        }
        TypedShape::HalfSpace(_) => {
            // The floor plane, drawn as a thin slab under z = 0 of its frame.
            let mut m = TriMesh::default();
            m.append(
                &TriMesh::cuboid(&Vector3::new(floor_half_m, floor_half_m, 0.005)),
                &Iso3::translation(0.0, 0.0, -0.005),
            );
            Some(m)
        }
        _ => None,
    }
}

/// Groups of bodies: `conveyor`, `bin:<id>`, `camera`, `obstacle:<id>`, `floor`.
fn add_bodies(glb: &mut Glb, world: json::Index<json::Node>, cell: &Cell, bodies: &[CellBody]) {
    // The floor spans the finite bodies plus a margin, centred under them.
    let (mut lo, mut hi) = (Vector3::repeat(f64::MAX), Vector3::repeat(f64::MIN));
    for b in bodies.iter().filter(|b| b.kind != BodyKind::Floor) {
        let (l, h) = b.aabb_world();
        lo = lo.inf(&l.coords);
        hi = hi.sup(&h.coords);
    }
    let base = cell.robot.world_from_base.translation.vector;
    lo = lo.inf(&base);
    hi = hi.sup(&base);
    let centre = 0.5 * (lo + hi);
    let floor_half_m = 0.5 * (hi - lo).xy().amax() + FLOOR_MARGIN_M;
    let mut groups: Vec<(String, json::Index<json::Node>)> = Vec::new();
    for body in bodies {
        let Some(mesh) = body_mesh(body, floor_half_m) else {
            continue;
        };
        let (mat_name, mat) = body_material(cell, body);
        let material = glb.material(&mat_name, mat);
        let m = glb.mesh(&body.id, &mesh, material);
        // Compound fixtures (conveyor, each bin, the camera) get a group node named by
        // their tag; the floor and obstacles (one body each, named by the tag) do not.
        let group_name = body.kind.tag();
        let parent = if matches!(body.kind, BodyKind::Floor | BodyKind::Obstacle(_)) {
            world
        } else {
            match groups.iter().find(|(g, _)| *g == group_name) {
                Some((_, n)) => *n,
                None => {
                    let n = glb.node(&group_name, &Iso3::identity(), None, Some(world));
                    groups.push((group_name, n));
                    n
                }
            }
        };
        let mut pose = body.world_from_body;
        if body.kind == BodyKind::Floor {
            pose.translation.vector.x = centre.x;
            pose.translation.vector.y = centre.y;
        }
        glb.node(&body.id, &pose, Some(m), Some(parent));
    }
}

/// The camera's view frustum (from the optical centre to the image corners at the
/// depth of the stop point) and a lens barrel, under a `camera` node at the optical
/// frame.
fn add_camera(glb: &mut Glb, world: json::Index<json::Node>, cell: &Cell) {
    let cam = &cell.camera;
    let node = glb.node(
        "camera optical frame",
        &cam.world_from_camera,
        None,
        Some(world),
    );
    let depth_m = (cam.world_from_camera.inverse() * cell.conveyor.stop_point_world())
        .z
        .max(0.1);
    let f = cam.focal_px();
    let (u, v) = (
        0.5 * cam.width_px as f64 / f * depth_m,
        0.5 * cam.height_px as f64 / f * depth_m,
    );
    let lines = LineMesh {
        positions: vec![
            Point3::origin(),
            Point3::new(-u, -v, depth_m),
            Point3::new(u, -v, depth_m),
            Point3::new(u, v, depth_m),
            Point3::new(-u, v, depth_m),
        ],
        segments: vec![
            [0, 1],
            [0, 2],
            [0, 3],
            [0, 4],
            [1, 2],
            [2, 3],
            [3, 4],
            [4, 1],
        ],
    };
    let mat = glb.material("view frustum", Material::srgb(FRUSTUM_RGB, 1.0));
    let m = glb.lines("view frustum", &lines, mat);
    glb.node("view frustum", &Iso3::identity(), Some(m), Some(node));
    let lens = TriMesh::cylinder_z(0.02, 0.0, 0.025);
    let mat = glb.material("camera lens", Material::srgb([12, 12, 14], 0.2));
    let m = glb.mesh("camera lens", &lens, mat);
    glb.node("camera lens", &Iso3::identity(), Some(m), Some(node));
}

/// A sphere at the pick pose and one per bin at its drop point, with a thin line up to
/// the approach height above each.
fn add_markers(glb: &mut Glb, world: json::Index<json::Node>, cell: &Cell) {
    let group = glb.node("targets", &Iso3::identity(), None, Some(world));
    let sphere = TriMesh::sphere(MARKER_RADIUS_M);
    let approach = TriMesh::cylinder_z(0.002, 0.0, cell.targets.approach_height_m.max(0.0));
    let marker = |glb: &mut Glb, name: &str, rgb: [u8; 3], p: Point3<f64>| {
        let mat = glb.material(&format!("marker {name}"), Material::srgb(rgb, 0.3));
        let mut m = sphere.clone();
        m.append(&approach, &Iso3::identity());
        let mesh = glb.mesh(&format!("marker {name}"), &m, mat);
        glb.node(
            name,
            &Iso3::translation(p.x, p.y, p.z),
            Some(mesh),
            Some(group),
        );
    };
    marker(
        glb,
        "pick",
        PICK_RGB,
        Point3::from(cell.pick_pose_world().translation.vector),
    );
    for bin in &cell.bins {
        let rgb = bin
            .color
            .rgb()
            .map(|c| (c as u16 + (255 - c as u16) / 2) as u8);
        marker(
            glb,
            &format!("drop {}", bin.id),
            rgb,
            bin.drop_point_world(),
        );
    }
}

/// The robot: base node at `world_from_base`, then per joint a rotation node and a
/// fixed DH-offset node, each link's collision primitive under the frame it is fixed
/// in, a URDF arm's visuals ([`add_visuals`]), and the TCP under the flange.
fn add_robot(
    glb: &mut Glb,
    world: json::Index<json::Node>,
    cell: &Cell,
    q: &Joints,
    notes: &mut Vec<String>,
) -> Result<RobotNodes, Scene3dError> {
    let links = robot_links(&cell.robot, &cell.tool)?;
    let mut frames = Vec::with_capacity(7);
    let world_from_frame0 = match &cell.robot.base_from_dh0 {
        None => cell.robot.world_from_base,
        Some(b) => cell.robot.world_from_base * b,
    };
    frames.push(glb.node(&frame_node_name(0), &world_from_frame0, None, Some(world)));
    let mut joints = Vec::with_capacity(6);
    let theta_offset_rad = cell.robot.dh.map(|r| r.theta_offset_rad);
    for i in 0..6 {
        let row = &cell.robot.dh[i];
        let rot = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[i] + row.theta_offset_rad);
        let joint = glb.node(
            &joint_node_name(i + 1),
            &Iso3::from_parts(Translation3::identity(), rot),
            None,
            Some(frames[i]),
        );
        // dh_transform(row, −θ_offset) is the fixed part Tz(d)·Tx(a)·Rx(α).
        let fixed = match (i, &cell.robot.dh6_from_flange) {
            (5, Some(f)) => dh_transform(row, -row.theta_offset_rad) * f,
            _ => dh_transform(row, -row.theta_offset_rad),
        };
        frames.push(glb.node(&frame_node_name(i + 1), &fixed, None, Some(joint)));
        joints.push(joint);
    }
    for link in &links {
        let meshes: Vec<TriMesh> = if link.pieces.is_empty() {
            vec![match link.primitive {
                LinkPrimitive::Capsule {
                    a_frame,
                    b_frame,
                    radius_m,
                } => TriMesh::capsule(&a_frame, &b_frame, radius_m),
                LinkPrimitive::Cylinder {
                    z0_m,
                    z1_m,
                    radius_m,
                } => TriMesh::cylinder_z(radius_m, z0_m, z1_m),
            }]
        } else {
            link.pieces
                .iter()
                .map(|p| {
                    let (v, t) = p.triangles();
                    TriMesh::flat(&v, &t)
                })
                .collect()
        };
        let rgb = robot_link_rgb(link.id);
        let mat_name = match rgb {
            crate::vision::ROBOT_GREY_RGB => "robot grey",
            crate::vision::ROBOT_JOINT_RGB => "robot joint blue",
            crate::vision::GRIPPER_RGB => "gripper",
            _ => "gripper tip",
        };
        let material = glb.material(mat_name, Material::srgb(rgb, 0.45));
        let n = meshes.len();
        for (k, mesh) in meshes.iter().enumerate() {
            let name = if n == 1 {
                link.id.name().to_string()
            } else {
                format!("{} piece {}", link.id.name(), k + 1)
            };
            let m = glb.mesh(&name, mesh, material);
            glb.node(&name, &Iso3::identity(), Some(m), Some(frames[link.frame]));
        }
    }
    if let Some(arm) = cell.robot.urdf() {
        add_visuals(glb, &frames, &arm.visuals, notes);
    }
    glb.node(TCP_NODE, &cell.tool.flange_from_tcp, None, Some(frames[6]));
    let joints: [json::Index<json::Node>; 6] = std::array::from_fn(|i| joints[i]);
    Ok(RobotNodes {
        joints,
        theta_offset_rad,
    })
}

/// A URDF arm's `<visual>` shapes, each a node `visual/<link>` (`visual/<link> <k>`
/// when the link has several) under the frame of its body, with the material
/// `visual/<link>`, so a viewer can hide them and see the collision pieces the checks
/// use. STL meshes are read here within [`VISUAL_MAX_TRIANGLES`] for all of them; a
/// visual that is skipped or cannot be read is a note, never an error.
fn add_visuals(
    glb: &mut Glb,
    frames: &[json::Index<json::Node>],
    visuals: &[BodyVisual],
    notes: &mut Vec<String>,
) {
    let mut budget = VISUAL_MAX_TRIANGLES;
    for (k, v) in visuals.iter().enumerate() {
        let on_link = visuals.iter().filter(|o| o.link == v.link).count();
        let name = if on_link == 1 {
            format!("visual/{}", v.link)
        } else {
            let nth = visuals[..=k].iter().filter(|o| o.link == v.link).count();
            format!("visual/{} {nth}", v.link)
        };
        let mesh = match visual_mesh(&v.shape, budget) {
            Ok(mesh) => mesh,
            Err(reason) => {
                notes.push(format!("{name} not drawn: {reason}"));
                continue;
            }
        };
        budget = budget.saturating_sub(mesh.triangles.len() as u64);
        let Some(&frame) = frames.get(v.body) else {
            continue;
        };
        let material = glb.material(
            &format!("visual/{}", v.link),
            Material::srgb(VISUAL_RGB, 0.5),
        );
        let m = glb.mesh(&name, &mesh, material);
        glb.node(&name, &v.frame_from_visual, Some(m), Some(frame));
    }
}

/// The triangles of a visual shape in its frame, at most `max_triangles` of them for a
/// mesh; `Err` says why it is not drawn.
fn visual_mesh(shape: &VisualShape, max_triangles: u64) -> Result<TriMesh, String> {
    Ok(match shape {
        VisualShape::Box { size_m } => TriMesh::cuboid(&(Vector3::from(*size_m) * 0.5)),
        VisualShape::Cylinder { radius_m, length_m } => {
            TriMesh::cylinder_centered(*radius_m, 0.5 * length_m)
        }
        VisualShape::Sphere { radius_m } => TriMesh::sphere(*radius_m),
        VisualShape::Mesh { path, scale } => {
            let limits = MeshLimits {
                max_triangles,
                ..MeshLimits::default()
            };
            let vertices_m = read_stl_vertices(path, *scale, &limits).map_err(|problem| {
                let shared = match problem {
                    MeshProblem::TooManyTriangles { .. } => format!(
                        " (the robot's visual meshes share {VISUAL_MAX_TRIANGLES} triangles)"
                    ),
                    _ => String::new(),
                };
                format!("{} {problem}{shared}", path.display())
            })?;
            let triangles: Vec<[u32; 3]> = (0..vertices_m.len() as u32 / 3)
                .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
                .collect();
            TriMesh::flat(&vertices_m, &triangles)
        }
        VisualShape::Skipped { reason } => return Err(reason.clone()),
    })
}

/// The boundary faces of the reachable voxels, coloured by reachability index, and
/// the number of voxels that have at least one boundary face.
pub fn reach_boundary_mesh(map: &ReachMap) -> (TriMesh, usize) {
    let g = &map.grid;
    let [nx, ny, nz] = g.dims;
    let reach = |i: i64, j: i64, k: i64| -> f32 {
        if i < 0 || j < 0 || k < 0 || i >= nx as i64 || j >= ny as i64 || k >= nz as i64 {
            return 0.0;
        }
        map.voxels[g.index(i as usize, j as usize, k as usize)].reach_index
    };
    let h = 0.5 * g.voxel_m;
    let mut mesh = TriMesh::default();
    let mut voxels = 0;
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let r = reach(i as i64, j as i64, k as i64);
                if r <= 0.0 {
                    continue;
                }
                let c = g.center(i, j, k);
                let col = ViridisRGB::get_color(f64::from(r));
                let rgb = [col.0, col.1, col.2].map(super::glb::srgb_to_linear);
                let mut any = false;
                for axis in 0..3 {
                    for sign in [-1i64, 1] {
                        let mut d = [0i64; 3];
                        d[axis] = sign;
                        if reach(i as i64 + d[0], j as i64 + d[1], k as i64 + d[2]) > 0.0 {
                            continue;
                        }
                        any = true;
                        push_face(&mut mesh, &c, axis, sign as f64, h, rgb);
                    }
                }
                voxels += usize::from(any);
            }
        }
    }
    (mesh, voxels)
}

/// One square face of a voxel (centre `c`, half edge `h`), facing `sign` along `axis`.
fn push_face(mesh: &mut TriMesh, c: &Point3<f64>, axis: usize, sign: f64, h: f64, rgb: [f32; 3]) {
    let mut n = Vector3::zeros();
    n[axis] = sign;
    let (ua, va) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut u = Vector3::zeros();
    let mut v = Vector3::zeros();
    u[ua] = h;
    v[va] = h * sign;
    let centre = c + n * h;
    let k = mesh.positions.len() as u32;
    for p in [
        centre - u - v,
        centre + u - v,
        centre + u + v,
        centre - u + v,
    ] {
        mesh.positions.push(p);
        mesh.normals.push(n);
        mesh.colors.push(rgb);
    }
    mesh.triangles.push([k, k + 1, k + 2]);
    mesh.triangles.push([k, k + 2, k + 3]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_visual_mesh_over_the_triangle_budget_is_refused_with_the_shared_budget_named() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("v.stl");
        let mut stl = String::from("solid v\n");
        for k in 0..4 {
            let z = k as f64;
            stl += &format!(
                "facet normal 0 0 1\nouter loop\nvertex 0 0 {z}\nvertex 1 0 {z}\nvertex 0 1 {z}\nendloop\nendfacet\n"
            );
        }
        stl += "endsolid v\n";
        std::fs::write(&path, stl).unwrap();
        let shape = VisualShape::Mesh {
            path: path.clone(),
            scale: [0.001; 3],
        };
        let mesh = visual_mesh(&shape, 4).unwrap();
        assert_eq!(mesh.triangles.len(), 4);
        assert!((mesh.positions[1] - Point3::new(0.001, 0.0, 0.0)).norm() < 1e-15);
        let e = visual_mesh(&shape, 3).unwrap_err();
        assert!(e.contains("at most 3 are read"), "{e}");
        assert!(
            e.contains(&format!("share {VISUAL_MAX_TRIANGLES} triangles")),
            "{e}"
        );
        let e = visual_mesh(
            &VisualShape::Mesh {
                path: dir.path().join("none.stl"),
                scale: [1.0; 3],
            },
            4,
        )
        .unwrap_err();
        assert!(e.contains("cannot be read"), "{e}");
    }
}
