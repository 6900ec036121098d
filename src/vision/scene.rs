//! A renderable scene: shapes with poses and colours, built from a cell or by hand.

use parry3d_f64::shape::SharedShape;

use crate::collision::{CollisionModel, LinkId};
use crate::math::{Iso3, Joints, Point3, Translation3, UnitQuaternion, Vector3, point_to_parry};
use crate::model::{Cell, ObstacleShape, PartColor};

/// Belt surface colour (sRGB).
pub const BELT_RGB: [u8; 3] = [55, 55, 58];
/// Side-rail colour (sRGB).
pub const RAIL_RGB: [u8; 3] = [150, 150, 155];
/// Conveyor frame colour (sRGB).
pub const FRAME_RGB: [u8; 3] = [90, 92, 96];
/// Floor colour (sRGB).
pub const FLOOR_RGB: [u8; 3] = [105, 100, 92];
/// Obstacle colour (sRGB).
pub const OBSTACLE_RGB: [u8; 3] = [120, 120, 120];

/// Robot link tubes and base: UR light grey (sRGB).
pub const ROBOT_GREY_RGB: [u8; 3] = [200, 202, 204];
/// Robot joint housings: UR light blue (sRGB). Its HSV saturation (≈ 93 of 255) stays
/// below the default blue cube range's `s_min` = 100, so the arm in the camera frame
/// occludes cubes without being detected as a blue cube itself.
pub const ROBOT_JOINT_RGB: [u8; 3] = [140, 175, 220];
/// Gripper body (sRGB).
pub const GRIPPER_RGB: [u8; 3] = [62, 62, 66];
/// Gripper tip, cup lip or fingers (sRGB).
pub const TIP_RGB: [u8; 3] = [35, 35, 38];

/// Prefix of the names of the robot's scene items (`robot/upper arm`, …).
pub const ROBOT_ITEM_PREFIX: &str = "robot/";

/// The colour a robot link is drawn in: joint housings (shoulder, elbow, wrists) UR
/// light blue, the base column and the two arm tubes UR light grey, the gripper dark.
pub fn robot_link_rgb(id: LinkId) -> [u8; 3] {
    match id {
        LinkId::Base | LinkId::UpperArm | LinkId::Forearm => ROBOT_GREY_RGB,
        LinkId::Shoulder | LinkId::Elbow | LinkId::Wrist1 | LinkId::Wrist2 | LinkId::Wrist3 => {
            ROBOT_JOINT_RGB
        }
        LinkId::Gripper => GRIPPER_RGB,
        LinkId::Tip => TIP_RGB,
    }
}

/// Thickness of the rendered belt slab below its top surface (m).
const BELT_THICKNESS_M: f64 = 0.03;
/// Thickness of the rendered side rails (m).
const RAIL_THICKNESS_M: f64 = 0.02;
/// Half size of the rendered floor slab (m).
const FLOOR_HALF_SIZE_M: f64 = 10.0;

/// A cube to place in the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubePose {
    /// Its colour.
    pub color: PartColor,
    /// Centre of the cube in the world (m).
    pub center_world: Point3<f64>,
    /// Rotation about the world z axis (rad).
    pub yaw_rad: f64,
}

impl CubePose {
    /// Cubes of the cell's size resting upright on the belt near the stop point: each
    /// `(colour, dx_m, dy_m, yaw_deg)` is a world x/y offset from the stop point and a
    /// yaw about world z. Used by benchmarks and developer tools for a fixed scene.
    pub fn near_stop(cell: &crate::model::Cell, cubes: &[(PartColor, f64, f64, f64)]) -> Vec<Self> {
        let stop = cell.conveyor.stop_point_world();
        let half_m = 0.5 * cell.producer.cube_size_m;
        cubes
            .iter()
            .map(|&(color, dx_m, dy_m, yaw_deg)| Self {
                color,
                center_world: stop + nalgebra::Vector3::new(dx_m, dy_m, half_m),
                yaw_rad: yaw_deg.to_radians(),
            })
            .collect()
    }

    /// The cube's pose, `world_from_part`.
    pub fn world_from_part(&self) -> Iso3 {
        Iso3::from_parts(
            Translation3::from(self.center_world.coords),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.yaw_rad),
        )
    }
}

/// A cube with its full pose: what the simulation hands the renderer, so a cube that
/// tipped over or leans is drawn as it lies. [`CubePose`] (upright, a yaw) converts
/// into it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartPose {
    /// Its colour.
    pub color: PartColor,
    /// The cube's centre frame in the world.
    pub world_from_part: Iso3,
}

impl From<&CubePose> for PartPose {
    fn from(c: &CubePose) -> Self {
        Self {
            color: c.color,
            world_from_part: c.world_from_part(),
        }
    }
}

/// One renderable object.
#[derive(Clone)]
pub struct SceneItem {
    /// A name for debugging (`belt`, `rail-left`, `cube-0`, a bin id, …).
    pub name: String,
    /// The geometry in the item frame.
    pub shape: SharedShape,
    /// Item frame in the world.
    pub world_from_item: Iso3,
    /// Surface colour (sRGB, 0–255) before shading.
    pub rgb: [u8; 3],
}

impl std::fmt::Debug for SceneItem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SceneItem")
            .field("name", &self.name)
            .field("world_from_item", &self.world_from_item)
            .field("rgb", &self.rgb)
            .finish_non_exhaustive()
    }
}

/// A set of coloured shapes. Robot links or anything else can be added with
/// [`Scene::push`].
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// The objects, in no particular order.
    pub items: Vec<SceneItem>,
    /// Objects that were asked for but have no shape to draw (a mesh parry cannot
    /// index). [`super::render`] refuses a scene with any, naming the first, rather
    /// than drawing the frame without it.
    pub unbuilt: Vec<UnbuiltItem>,
}

/// An object of a [`Scene`] whose shape could not be built.
#[derive(Clone, Debug, PartialEq)]
pub struct UnbuiltItem {
    /// Its name (the obstacle id).
    pub name: String,
    /// Why the shape could not be built.
    pub reason: String,
}

impl Scene {
    /// An empty scene.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds an item.
    pub fn push(
        &mut self,
        name: impl Into<String>,
        shape: SharedShape,
        world_from_item: Iso3,
        rgb: [u8; 3],
    ) {
        self.items.push(SceneItem {
            name: name.into(),
            shape,
            world_from_item,
            rgb,
        });
    }

    /// Adds a box with half extents (m) centred at `world_from_box`.
    pub fn push_box(
        &mut self,
        name: impl Into<String>,
        world_from_box: Iso3,
        half_extents_m: Vector3<f64>,
        rgb: [u8; 3],
    ) {
        let shape = SharedShape::cuboid(half_extents_m.x, half_extents_m.y, half_extents_m.z);
        self.push(name, shape, world_from_box, rgb);
    }

    /// Adds the robot at joints `q` (rad): one item per collision link of `robot`
    /// (capsules and cylinders, the tool included), each at its world pose
    /// [`CollisionModel::robot_shapes`], named `robot/<link>` and coloured by
    /// [`robot_link_rgb`]. The drawing is the collision geometry, so what the camera
    /// sees occluded is what the collision checks treat as solid.
    pub fn push_robot(&mut self, robot: &CollisionModel, q: &Joints) {
        for (id, shape, world_from_shape) in robot.robot_shapes(q) {
            self.push(
                format!("{ROBOT_ITEM_PREFIX}{}", id.name()),
                shape.clone(),
                world_from_shape,
                robot_link_rgb(id),
            );
        }
    }

    /// Moves the robot to joints `q` (rad): removes every `robot/…` item and adds the
    /// robot again with [`Scene::push_robot`]. For a scene rendered frame after frame.
    pub fn set_robot(&mut self, robot: &CollisionModel, q: &Joints) {
        self.remove_robot();
        self.push_robot(robot, q);
    }

    /// Removes the robot's items (those named `robot/…`).
    pub fn remove_robot(&mut self) {
        self.items
            .retain(|item| !item.name.starts_with(ROBOT_ITEM_PREFIX));
    }

    /// Adds an upright cube of edge `size_m` coloured by its [`PartColor::rgb`].
    pub fn push_cube(&mut self, cube: &CubePose, size_m: f64) {
        self.push_part(&PartPose::from(cube), size_m);
    }

    /// Adds a cube of edge `size_m` in any orientation, coloured by its
    /// [`PartColor::rgb`].
    pub fn push_part(&mut self, part: &PartPose, size_m: f64) {
        let name = format!("cube-{}-{}", part.color.name(), self.items.len());
        let h = 0.5 * size_m;
        self.push_box(
            name,
            part.world_from_part,
            Vector3::new(h, h, h),
            part.color.rgb(),
        );
    }

    /// The cell as the camera sees it: floor, conveyor (belt, frame, side rails), bins,
    /// box/cylinder/mesh obstacles, and the given cubes (edge `producer.cube_size_m`).
    /// The camera mount is left out: the camera sits inside it.
    pub fn from_cell(cell: &Cell, cubes: &[CubePose]) -> Scene {
        let parts: Vec<PartPose> = cubes.iter().map(PartPose::from).collect();
        Self::from_cell_with_parts(cell, &parts)
    }

    /// [`Scene::from_cell`] with cubes in any orientation.
    pub fn from_cell_with_parts(cell: &Cell, cubes: &[PartPose]) -> Scene {
        let mut scene = Scene::new();
        if let Some(floor_z_m) = cell.floor_z_m {
            scene.push_box(
                "floor",
                Iso3::translation(0.0, 0.0, floor_z_m - 0.005),
                Vector3::new(FLOOR_HALF_SIZE_M, FLOOR_HALF_SIZE_M, 0.005),
                FLOOR_RGB,
            );
        }
        let conv = &cell.conveyor;
        let w_from_c = conv.world_from_conveyor;
        let half_len_m = 0.5 * conv.length_m;
        let half_w_m = 0.5 * conv.width_m;
        scene.push_box(
            "belt",
            w_from_c * Iso3::translation(half_len_m, 0.0, -0.5 * BELT_THICKNESS_M),
            Vector3::new(half_len_m, half_w_m, 0.5 * BELT_THICKNESS_M),
            BELT_RGB,
        );
        let frame_h_m = (conv.belt_height_m - BELT_THICKNESS_M).max(0.0);
        if frame_h_m > 0.0 {
            scene.push_box(
                "conveyor-frame",
                w_from_c * Iso3::translation(half_len_m, 0.0, -BELT_THICKNESS_M - 0.5 * frame_h_m),
                Vector3::new(half_len_m, 0.8 * half_w_m, 0.5 * frame_h_m),
                FRAME_RGB,
            );
        }
        let rail_half_h_m = 0.5 * (conv.rail_height_m + BELT_THICKNESS_M);
        let rail_zc_m = conv.rail_height_m - rail_half_h_m;
        for (name, side) in [("rail-left", 1.0), ("rail-right", -1.0)] {
            scene.push_box(
                name,
                w_from_c
                    * Iso3::translation(
                        half_len_m,
                        side * (half_w_m + 0.5 * RAIL_THICKNESS_M),
                        rail_zc_m,
                    ),
                Vector3::new(half_len_m, 0.5 * RAIL_THICKNESS_M, rail_half_h_m),
                RAIL_RGB,
            );
        }
        for bin in &cell.bins {
            push_bin(&mut scene, bin);
        }
        for obstacle in &cell.obstacles {
            let (shape, item_from_shape) = match &obstacle.shape {
                ObstacleShape::Box { half_extents_m } => (
                    SharedShape::cuboid(half_extents_m.x, half_extents_m.y, half_extents_m.z),
                    Iso3::identity(),
                ),
                // parry's cylinder axis is its local y; the cell's is z.
                ObstacleShape::Cylinder {
                    radius_m,
                    half_height_m,
                } => (
                    SharedShape::cylinder(*half_height_m, *radius_m),
                    Iso3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2),
                ),
                ObstacleShape::Mesh {
                    vertices_m,
                    triangles,
                    ..
                } => {
                    let vertices = vertices_m.iter().map(point_to_parry).collect();
                    match SharedShape::trimesh(vertices, triangles.clone()) {
                        Ok(shape) => (shape, Iso3::identity()),
                        // Recorded, so that rendering fails naming it instead of
                        // silently drawing the cell without it.
                        Err(e) => {
                            scene.unbuilt.push(UnbuiltItem {
                                name: obstacle.id.clone(),
                                reason: e.to_string(),
                            });
                            continue;
                        }
                    }
                }
            };
            scene.push(
                obstacle.id.clone(),
                shape,
                obstacle.world_from_obstacle * item_from_shape,
                OBSTACLE_RGB,
            );
        }
        for cube in cubes {
            scene.push_part(cube, cell.producer.cube_size_m);
        }
        scene
    }
}

/// A bin as an inner-floor slab and four walls, all in the bin's colour.
fn push_bin(scene: &mut Scene, bin: &crate::model::Bin) {
    let [ix_m, iy_m] = bin.inner_size_m;
    let t_m = bin.wall_thickness_m.max(1e-3);
    let h_m = bin.wall_height_m;
    let rgb = bin.color.rgb();
    let w_from_b = bin.world_from_bin;
    let outer_x_m = 0.5 * ix_m + t_m;
    let outer_y_m = 0.5 * iy_m + t_m;
    scene.push_box(
        format!("{}-floor", bin.id),
        w_from_b * Iso3::translation(0.0, 0.0, -0.5 * t_m),
        Vector3::new(outer_x_m, outer_y_m, 0.5 * t_m),
        rgb,
    );
    let zc_m = 0.5 * h_m;
    for (k, (x_m, y_m, hx_m, hy_m)) in [
        (0.5 * ix_m + 0.5 * t_m, 0.0, 0.5 * t_m, outer_y_m),
        (-(0.5 * ix_m + 0.5 * t_m), 0.0, 0.5 * t_m, outer_y_m),
        (0.0, 0.5 * iy_m + 0.5 * t_m, 0.5 * ix_m, 0.5 * t_m),
        (0.0, -(0.5 * iy_m + 0.5 * t_m), 0.5 * ix_m, 0.5 * t_m),
    ]
    .into_iter()
    .enumerate()
    {
        scene.push_box(
            format!("{}-wall-{k}", bin.id),
            w_from_b * Iso3::translation(x_m, y_m, zc_m),
            Vector3::new(hx_m, hy_m, 0.5 * h_m),
            rgb,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Obstacle;
    use crate::spec::default_cell;
    use crate::vision::{PinholeCamera, RenderOptions, VisionError, render};

    #[test]
    fn a_mesh_parry_rejects_is_a_render_error_naming_it() {
        let mut cell = crate::spec::default_cell();
        let stop = cell.conveyor.stop_point_world();
        cell.obstacles.push(Obstacle {
            id: "broken-guard".into(),
            world_from_obstacle: Iso3::translation(stop.x, stop.y, stop.z + 0.1),
            shape: ObstacleShape::Mesh {
                path: "guard.stl".into(),
                vertices_m: vec![Point3::origin(), Point3::new(0.1, 0.0, 0.0)],
                triangles: vec![],
            },
        });
        let scene = Scene::from_cell(&cell, &[]);
        assert_eq!(scene.unbuilt.len(), 1);
        assert_eq!(scene.unbuilt[0].name, "broken-guard");
        let camera = PinholeCamera::from_camera(&cell.camera).unwrap();
        let err = render(&scene, &camera, &RenderOptions::default()).unwrap_err();
        match &err {
            VisionError::UnrenderableItem { name, reason } => {
                assert_eq!(name, "broken-guard");
                assert!(!reason.is_empty());
            }
            other => panic!("expected UnrenderableItem, got {other:?}"),
        }
        assert!(err.to_string().contains("`broken-guard`"), "{err}");
        // A valid mesh in the same place is drawn: the frame differs from the empty cell.
        let mut good = cell.clone();
        good.obstacles.last_mut().unwrap().shape = ObstacleShape::Mesh {
            path: "guard.stl".into(),
            vertices_m: vec![
                Point3::new(-0.05, -0.05, 0.0),
                Point3::new(0.05, -0.05, 0.0),
                Point3::new(0.0, 0.05, 0.0),
            ],
            triangles: vec![[0, 1, 2]],
        };
        let with = render(
            &Scene::from_cell(&good, &[]),
            &camera,
            &RenderOptions::default(),
        );
        cell.obstacles.pop();
        let without = render(
            &Scene::from_cell(&cell, &[]),
            &camera,
            &RenderOptions::default(),
        );
        assert_ne!(with.unwrap().as_raw(), without.unwrap().as_raw());
    }

    /// Pixels of the cube's own colour (red channel dominant).
    fn red_pixels(scene: &Scene, camera: &PinholeCamera) -> usize {
        let img = render(scene, camera, &RenderOptions::default()).unwrap();
        img.pixels()
            .filter(|p| p[0] > 60 && p[0] as u32 > 2 * p[1] as u32 + 20)
            .count()
    }

    #[test]
    fn a_tilted_part_is_drawn_tilted_and_an_upright_one_as_before() {
        let cell = default_cell();
        let camera = PinholeCamera::from_camera(&cell.camera).unwrap();
        let s = cell.producer.cube_size_m;
        let stop = cell.conveyor.stop_point_world();
        let upright = CubePose {
            color: PartColor::Red,
            center_world: stop + Vector3::z() * (0.5 * s),
            yaw_rad: 0.3,
        };
        // CubePose and its PartPose draw the same frame.
        let a = Scene::from_cell(&cell, &[upright]);
        let b = Scene::from_cell_with_parts(&cell, &[PartPose::from(&upright)]);
        let opts = RenderOptions::default();
        assert_eq!(
            render(&a, &camera, &opts).unwrap(),
            render(&b, &camera, &opts).unwrap()
        );
        // Leaning 45° about the world x axis on an edge: the camera sees two faces
        // whose outline is √2 wider across the lean than the upright top face.
        let leaning = PartPose {
            color: PartColor::Red,
            world_from_part: Iso3::from_parts(
                Translation3::from(stop.coords + Vector3::z() * (0.5 * s * 2f64.sqrt())),
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_4),
            ),
        };
        let n_up = red_pixels(&a, &camera) as f64;
        let n_lean = red_pixels(&Scene::from_cell_with_parts(&cell, &[leaning]), &camera) as f64;
        assert!(n_up > 100.0, "{n_up}");
        assert!(
            n_lean > 1.2 * n_up,
            "leaning cube {n_lean} px vs upright {n_up} px"
        );
    }

    /// Joints that put the TCP `height_m` above the top of a cube at the stop point,
    /// tool down, nearest home.
    fn over_stop(cell: &Cell, height_m: f64) -> Joints {
        use crate::kinematics::{ik_analytic_tcp, nearest_solution};
        let stop = cell.conveyor.stop_point_world();
        let top_world = stop + Vector3::z() * (cell.producer.cube_size_m + height_m);
        let world_from_tcp = Iso3::from_parts(
            Translation3::from(top_world.coords),
            cell.targets.world_from_tcp_down,
        );
        let base_from_tcp = cell.robot.world_from_base.inverse() * world_from_tcp;
        let sols =
            ik_analytic_tcp(&cell.robot, &base_from_tcp, &cell.tool.flange_from_tcp, 0.0).unwrap();
        nearest_solution(&sols, &cell.robot.limits, &cell.targets.home, &[1.0; 6])
            .expect("the stop point is reachable in the default cell")
            .q
    }

    #[test]
    fn the_arm_over_the_pick_hides_the_cube_and_at_home_it_does_not() {
        let cell = default_cell();
        let camera = PinholeCamera::from_camera(&cell.camera).unwrap();
        let robot = CollisionModel::new(&cell).unwrap();
        let cube = CubePose {
            color: PartColor::Red,
            center_world: cell.conveyor.stop_point_world()
                + Vector3::z() * (0.5 * cell.producer.cube_size_m),
            yaw_rad: 0.0,
        };
        let mut scene = Scene::from_cell(&cell, &[cube]);
        let alone = red_pixels(&scene, &camera);
        assert!(alone > 100, "the cube alone covers {alone} px");

        // At home the arm stands over its base, out of the camera's view: the cube is
        // seen whole, and the frame is the frame without the robot.
        scene.push_robot(&robot, &cell.targets.home);
        assert_eq!(
            scene.items.len(),
            Scene::from_cell(&cell, &[cube]).items.len() + 10
        );
        assert_eq!(red_pixels(&scene, &camera), alone);

        // The tool 2 cm over the cube, between it and the camera: the gripper and the
        // wrist cover the cube.
        let q = over_stop(&cell, 0.02);
        scene.set_robot(&robot, &q);
        assert_eq!(
            scene.items.len(),
            Scene::from_cell(&cell, &[cube]).items.len() + 10
        );
        let hidden = red_pixels(&scene, &camera);
        assert!(
            hidden * 50 <= alone,
            "with the arm over it the cube still shows {hidden} px of {alone}"
        );
        // Removing the robot restores the cube.
        scene.remove_robot();
        assert_eq!(red_pixels(&scene, &camera), alone);
    }

    #[test]
    fn the_arm_in_view_is_drawn_in_its_colours_and_not_seen_as_a_cube() {
        use crate::vision::{CubeLocator, Detector, DetectorConfig};
        let cell = default_cell();
        let camera = PinholeCamera::from_camera(&cell.camera).unwrap();
        let robot = CollisionModel::new(&cell).unwrap();
        let mut scene = Scene::from_cell(&cell, &[]);
        scene.push_robot(&robot, &over_stop(&cell, 0.15));
        let img = render(&scene, &camera, &RenderOptions::default()).unwrap();
        let near = |p: &image::Rgb<u8>, c: [u8; 3]| {
            // Shading scales the colour: compare chromaticity, not brightness.
            let (s, t) = (
                p.0.iter().map(|&x| x as f64).sum::<f64>(),
                c.iter().map(|&x| x as f64).sum::<f64>(),
            );
            s > 30.0 && (0..3).all(|k| (p[k] as f64 / s - c[k] as f64 / t).abs() < 0.01)
        };
        let joint_px = img.pixels().filter(|p| near(p, ROBOT_JOINT_RGB)).count();
        let grip_px = img.pixels().filter(|p| near(p, GRIPPER_RGB)).count();
        assert!(joint_px > 50, "joint-blue pixels: {joint_px}");
        assert!(grip_px > 50, "gripper pixels: {grip_px}");
        let locator = CubeLocator::from_cell(&cell).unwrap();
        let mut detector = Detector::new(DetectorConfig::from_params(
            &cell.vision,
            locator.expected_top_area_px(),
        ))
        .unwrap();
        let found = detector.detect(&img, &PartColor::ALL).unwrap();
        assert!(found.is_empty(), "the arm was detected as {found:?}");
    }
}
