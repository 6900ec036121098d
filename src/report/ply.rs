//! Binary PLY point clouds (ply-rs-bw): one vertex per point with its position
//! (`float x, y, z`, metres, world frame), its colour (`uchar red, green, blue`) and one
//! value: the reachability index (`float reach_index`, 0 … 1, coloured with the plots'
//! colour map, [`reach_colour`]) or a class (`uchar class`, coloured per class).
//! MeshLab, CloudCompare, Open3D and Blender read the per-vertex colour directly.

use ply_rs_bw::ply::{
    Addable, ElementDef, Encoding, Ply, PropertyAccess, PropertyDef, PropertyType, ScalarType,
};
use ply_rs_bw::writer::Writer;

use crate::math::Point3;

/// One point of a PLY cloud.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlyPoint {
    /// Position (m, world).
    pub p_world: Point3<f64>,
    /// Colour.
    pub rgb: [u8; 3],
    /// The value written as `reach_index` (float) or `class` (uchar), see [`PlyValue`].
    pub value: f32,
}

/// Which per-vertex value a cloud carries besides the colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlyValue {
    /// `float reach_index`.
    ReachIndex,
    /// `uchar class` (the value's integer part).
    Class,
}

/// A PLY encoding failure.
#[derive(Debug, thiserror::Error)]
#[error("cannot encode the PLY file: {0}")]
pub struct PlyError(#[from] std::io::Error);

#[derive(Clone, Copy)]
struct Vertex(PlyPoint);

impl PropertyAccess for Vertex {
    fn new() -> Self {
        Vertex(PlyPoint {
            p_world: Point3::origin(),
            rgb: [0; 3],
            value: 0.0,
        })
    }
    fn get_float(&self, name: &str) -> Option<f32> {
        match name {
            "x" => Some(self.0.p_world.x as f32),
            "y" => Some(self.0.p_world.y as f32),
            "z" => Some(self.0.p_world.z as f32),
            "reach_index" => Some(self.0.value),
            _ => None,
        }
    }
    fn get_uchar(&self, name: &str) -> Option<u8> {
        match name {
            "red" => Some(self.0.rgb[0]),
            "green" => Some(self.0.rgb[1]),
            "blue" => Some(self.0.rgb[2]),
            "class" => Some(self.0.value as u8),
            _ => None,
        }
    }
}

/// The bytes of a binary little-endian PLY with `points` as `vertex` elements;
/// `comments` go into the header.
pub fn ply_points_bytes(
    points: &[PlyPoint],
    value: PlyValue,
    comments: &[String],
) -> Result<Vec<u8>, PlyError> {
    let mut ply = Ply::<Vertex>::new();
    ply.header.encoding = Encoding::BinaryLittleEndian;
    ply.header.comments.extend(comments.iter().cloned());
    let mut vertex = ElementDef::new("vertex".to_string());
    let scalar = |name: &str, t: ScalarType| PropertyDef::new(name.into(), PropertyType::Scalar(t));
    for name in ["x", "y", "z"] {
        vertex.properties.add(scalar(name, ScalarType::Float));
    }
    for name in ["red", "green", "blue"] {
        vertex.properties.add(scalar(name, ScalarType::UChar));
    }
    match value {
        PlyValue::ReachIndex => vertex
            .properties
            .add(scalar("reach_index", ScalarType::Float)),
        PlyValue::Class => vertex.properties.add(scalar("class", ScalarType::UChar)),
    }
    ply.header.elements.add(vertex);
    ply.payload.insert(
        "vertex".to_string(),
        points.iter().copied().map(Vertex).collect(),
    );
    let mut out = Vec::with_capacity(300 + points.len() * 17);
    Writer::new().write_ply(&mut out, &mut ply)?;
    Ok(out)
}
