//! Collision and visual geometry and inertials of a robot description's bodies.

use std::path::PathBuf;

use crate::math::{Iso3, Matrix3, Point3};
use crate::model::VisualShape;

/// A collision shape as URDF gives it, in its own frame (metres).
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// `<box size>`: full edge lengths, centred.
    Box {
        /// Edge lengths along x, y, z.
        size_m: [f64; 3],
    },
    /// `<cylinder radius length>`: along z, centred.
    Cylinder {
        /// Radius.
        radius_m: f64,
        /// Length along z.
        length_m: f64,
    },
    /// `<sphere radius>`, centred.
    Sphere {
        /// Radius.
        radius_m: f64,
    },
    /// `<mesh filename scale>`: an STL file.
    Mesh(MeshGeometry),
}

/// A collision mesh: where it came from and its vertices.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshGeometry {
    /// The `filename` attribute as written (`package://…`, relative or absolute).
    pub uri: String,
    /// The file it resolved to.
    pub path: PathBuf,
    /// The `scale` attribute (default 1 1 1).
    pub scale: [f64; 3],
    /// Every triangle corner, scaled, in the mesh frame (metres); empty when the
    /// description was loaded with `read_meshes = false`.
    pub vertices_m: Vec<Point3<f64>>,
}

/// One `<collision>` element, placed in its body's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Collision {
    /// The link it belongs to.
    pub link: String,
    /// The element's `name` attribute, if any.
    pub name: Option<String>,
    /// Pose of the shape in the body frame (the moving joint's frame, or the base).
    pub body_from_geometry: Iso3,
    /// The shape.
    pub geometry: Geometry,
}

/// One `<visual>` element, placed in its body's frame. Visuals are drawn, never
/// checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Visual {
    /// The link it belongs to.
    pub link: String,
    /// The element's `name` attribute, if any.
    pub name: Option<String>,
    /// Pose of the shape in the body frame (the link's pose when the element's
    /// `<origin>` could not be read).
    pub body_from_geometry: Iso3,
    /// The shape, or why it is not drawn.
    pub shape: VisualShape,
}

/// One `<inertial>` element, placed in its body's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Pose of the centre-of-mass frame in the body frame.
    pub body_from_com: Iso3,
    /// Inertia tensor about the centre of mass, in the centre-of-mass frame (kg·m²).
    pub inertia_kg_m2: Matrix3<f64>,
}

/// Everything rigidly attached to one moving joint (or to the base): the links joined
/// to it by fixed joints, their collision shapes and inertials in the body frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Body {
    /// The links of the body, its frame's link first.
    pub links: Vec<String>,
    /// Pose of each link of `links` in the body frame, same order.
    pub body_from_link: Vec<Iso3>,
    /// Collision shapes.
    pub collisions: Vec<Collision>,
    /// Visual shapes.
    pub visuals: Vec<Visual>,
    /// Inertials, with the link they belong to.
    pub inertials: Vec<(String, Inertial)>,
}

impl Body {
    /// Total mass of the body's inertials (kg); 0 when the URDF has none.
    pub fn mass_kg(&self) -> f64 {
        self.inertials.iter().map(|(_, i)| i.mass_kg).sum()
    }
}
