//! A binary glTF 2.0 (GLB) writer over the `gltf-json` document types: meshes,
//! materials, nodes and animations go into one `json::Root`, their bytes into one
//! binary buffer; [`Glb::to_bytes`] wraps both in the GLB container (12-byte header,
//! JSON chunk padded with spaces, BIN chunk padded with zeros; glTF 2.0 §4.4).

use std::collections::BTreeMap;

use gltf_json as json;
use json::validation::Checked::Valid;
use json::validation::USize64;

use super::mesh::{LineMesh, TriMesh};
use crate::math::{Iso3, UnitQuaternion};

/// A material: base colour (linear RGBA in [0, 1]), metallic and roughness factors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Linear-light RGBA.
    pub rgba: [f32; 4],
    /// Metallic factor in [0, 1].
    pub metallic: f32,
    /// Roughness factor in [0, 1].
    pub roughness: f32,
}

impl Material {
    /// A dielectric surface of the sRGB colour `rgb` (converted to linear light, as
    /// glTF's `baseColorFactor` is linear), with the given roughness.
    pub fn srgb(rgb: [u8; 3], roughness: f32) -> Self {
        let [r, g, b] = rgb.map(srgb_to_linear);
        Self {
            rgba: [r, g, b, 1.0],
            metallic: 0.0,
            roughness,
        }
    }

    /// A brushed-metal surface of the sRGB colour `rgb`.
    pub fn metal(rgb: [u8; 3]) -> Self {
        Self {
            metallic: 0.8,
            roughness: 0.4,
            ..Self::srgb(rgb, 0.4)
        }
    }

    /// The same colour with opacity `alpha` (blended).
    pub fn with_alpha(mut self, alpha: f32) -> Self {
        self.rgba[3] = alpha;
        self
    }
}

/// sRGB 8-bit value → linear light in [0, 1] (the sRGB transfer function).
pub fn srgb_to_linear(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// What an animation channel drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    /// Node translation (VEC3).
    Translation,
    /// Node rotation (unit quaternion, VEC4 `x, y, z, w`).
    Rotation,
    /// Node scale (VEC3).
    Scale,
}

/// One sampler + channel: keyframe times and values for one node property.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// The node it drives.
    pub node: json::Index<json::Node>,
    /// The property.
    pub channel: Channel,
    /// Index of the keyframe-time list in [`Animation::times_s`].
    pub times: usize,
    /// `STEP` (hold each key until the next) instead of `LINEAR`.
    pub step: bool,
    /// Flattened values: 3 or 4 per keyframe.
    pub values: Vec<f32>,
}

/// An animation: shared keyframe-time lists and the tracks that use them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Animation {
    /// The animation's name.
    pub name: String,
    /// Keyframe-time lists (s), each strictly increasing; tracks refer to them by index
    /// so that many tracks share one accessor.
    pub times_s: Vec<Vec<f32>>,
    /// The tracks.
    pub tracks: Vec<Track>,
}

/// A glTF document being built.
pub struct Glb {
    root: json::Root,
    bin: Vec<u8>,
    materials: BTreeMap<String, json::Index<json::Material>>,
    children: BTreeMap<u32, Vec<json::Index<json::Node>>>,
    scene_nodes: Vec<json::Index<json::Node>>,
}

impl Default for Glb {
    fn default() -> Self {
        Self::new()
    }
}

impl Glb {
    /// An empty document (asset version 2.0, generator `celldesign`).
    pub fn new() -> Self {
        let root = json::Root {
            asset: json::Asset {
                generator: Some(format!("celldesign {}", env!("CARGO_PKG_VERSION"))),
                version: "2.0".into(),
                ..Default::default()
            },
            ..Default::default()
        };
        Self {
            root,
            bin: Vec::new(),
            materials: BTreeMap::new(),
            children: BTreeMap::new(),
            scene_nodes: Vec::new(),
        }
    }

    /// A named material, created on first use (same name → same material).
    pub fn material(&mut self, name: &str, m: Material) -> json::Index<json::Material> {
        if let Some(&i) = self.materials.get(name) {
            return i;
        }
        let blend = m.rgba[3] < 1.0;
        let i = self.root.push(json::Material {
            name: Some(name.into()),
            alpha_mode: Valid(if blend {
                json::material::AlphaMode::Blend
            } else {
                json::material::AlphaMode::Opaque
            }),
            double_sided: blend,
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor(m.rgba),
                metallic_factor: json::material::StrengthFactor(m.metallic),
                roughness_factor: json::material::StrengthFactor(m.roughness),
                ..Default::default()
            },
            ..Default::default()
        });
        self.materials.insert(name.into(), i);
        i
    }

    /// Appends bytes to the binary buffer (4-byte aligned) as one buffer view.
    fn view(
        &mut self,
        bytes: &[u8],
        target: Option<json::buffer::Target>,
    ) -> json::Index<json::buffer::View> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64::from(bytes.len()),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            extensions: None,
            extras: Default::default(),
            name: None,
            target: target.map(Valid),
        })
    }

    /// An accessor over `f32` values (`n` components each), with min/max when asked
    /// (required for positions and animation inputs).
    fn accessor_f32(
        &mut self,
        values: &[f32],
        type_: json::accessor::Type,
        target: Option<json::buffer::Target>,
        bounds: bool,
    ) -> json::Index<json::Accessor> {
        let n = type_.multiplicity();
        let count = values.len() / n;
        let (min, max) = if bounds {
            let mut lo = vec![f32::MAX; n];
            let mut hi = vec![f32::MIN; n];
            for v in values.chunks_exact(n) {
                for k in 0..n {
                    lo[k] = lo[k].min(v[k]);
                    hi[k] = hi[k].max(v[k]);
                }
            }
            (Some(json::Value::from(lo)), Some(json::Value::from(hi)))
        } else {
            (None, None)
        };
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes, target);
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: Some(USize64(0)),
            count: USize64::from(count),
            component_type: Valid(json::accessor::GenericComponentType(
                json::accessor::ComponentType::F32,
            )),
            extensions: None,
            extras: Default::default(),
            type_: Valid(type_),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    fn indices(&mut self, indices: &[u32]) -> json::Index<json::Accessor> {
        let bytes: Vec<u8> = indices.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes, Some(json::buffer::Target::ElementArrayBuffer));
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: Some(USize64(0)),
            count: USize64::from(indices.len()),
            component_type: Valid(json::accessor::GenericComponentType(
                json::accessor::ComponentType::U32,
            )),
            extensions: None,
            extras: Default::default(),
            type_: Valid(json::accessor::Type::Scalar),
            min: None,
            max: None,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    /// A triangle mesh (positions, normals, vertex colours when the mesh has them)
    /// with one material.
    pub fn mesh(
        &mut self,
        name: &str,
        mesh: &TriMesh,
        material: json::Index<json::Material>,
    ) -> json::Index<json::Mesh> {
        let pos: Vec<f32> = mesh
            .positions
            .iter()
            .flat_map(|p| [p.x as f32, p.y as f32, p.z as f32])
            .collect();
        let nrm: Vec<f32> = mesh
            .normals
            .iter()
            .flat_map(|n| {
                let n = n.normalize();
                [n.x as f32, n.y as f32, n.z as f32]
            })
            .collect();
        let array = Some(json::buffer::Target::ArrayBuffer);
        let positions = self.accessor_f32(&pos, json::accessor::Type::Vec3, array, true);
        let normals = self.accessor_f32(&nrm, json::accessor::Type::Vec3, array, false);
        let mut attributes = BTreeMap::new();
        attributes.insert(Valid(json::mesh::Semantic::Positions), positions);
        attributes.insert(Valid(json::mesh::Semantic::Normals), normals);
        if mesh.colors.len() == mesh.positions.len() && !mesh.colors.is_empty() {
            let col: Vec<f32> = mesh.colors.iter().flatten().copied().collect();
            let colors = self.accessor_f32(&col, json::accessor::Type::Vec3, array, false);
            attributes.insert(Valid(json::mesh::Semantic::Colors(0)), colors);
        }
        let idx: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
        let indices = self.indices(&idx);
        self.root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some(name.into()),
            primitives: vec![json::mesh::Primitive {
                attributes,
                extensions: None,
                extras: Default::default(),
                indices: Some(indices),
                material: Some(material),
                mode: Valid(json::mesh::Mode::Triangles),
                targets: None,
            }],
            weights: None,
        })
    }

    /// A line mesh (mode `LINES`) with one material.
    pub fn lines(
        &mut self,
        name: &str,
        lines: &LineMesh,
        material: json::Index<json::Material>,
    ) -> json::Index<json::Mesh> {
        let pos: Vec<f32> = lines
            .positions
            .iter()
            .flat_map(|p| [p.x as f32, p.y as f32, p.z as f32])
            .collect();
        let positions = self.accessor_f32(
            &pos,
            json::accessor::Type::Vec3,
            Some(json::buffer::Target::ArrayBuffer),
            true,
        );
        let idx: Vec<u32> = lines.segments.iter().flatten().copied().collect();
        let indices = self.indices(&idx);
        let mut attributes = BTreeMap::new();
        attributes.insert(Valid(json::mesh::Semantic::Positions), positions);
        self.root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some(name.into()),
            primitives: vec![json::mesh::Primitive {
                attributes,
                extensions: None,
                extras: Default::default(),
                indices: Some(indices),
                material: Some(material),
                mode: Valid(json::mesh::Mode::Lines),
                targets: None,
            }],
            weights: None,
        })
    }

    /// A node with a name, a pose relative to its parent, and optionally a mesh; a
    /// child of `parent`, or a root of the scene when `parent` is `None`.
    pub fn node(
        &mut self,
        name: &str,
        parent_from_node: &Iso3,
        mesh: Option<json::Index<json::Mesh>>,
        parent: Option<json::Index<json::Node>>,
    ) -> json::Index<json::Node> {
        let t = parent_from_node.translation.vector;
        let translation = (t.norm() > 0.0).then(|| [t.x as f32, t.y as f32, t.z as f32]);
        let rotation = (parent_from_node.rotation.angle() > 0.0)
            .then(|| json::scene::UnitQuaternion(quat_xyzw(&parent_from_node.rotation)));
        let i = self.root.push(json::Node {
            name: Some(name.into()),
            mesh,
            translation,
            rotation,
            ..Default::default()
        });
        match parent {
            Some(p) => self.children.entry(p.value() as u32).or_default().push(i),
            None => self.scene_nodes.push(i),
        }
        i
    }

    /// Sets a node's static scale (what a viewer shows when no animation plays).
    pub fn set_scale(&mut self, node: json::Index<json::Node>, scale: [f32; 3]) {
        if let Some(n) = self.root.nodes.get_mut(node.value()) {
            n.scale = Some(scale);
        }
    }

    /// Adds an animation: one accessor per time list, one sampler and channel per track.
    /// Tracks with no keyframe are left out; an animation with no track is not added.
    pub fn animation(&mut self, anim: &Animation) {
        let times: Vec<Option<json::Index<json::Accessor>>> = anim
            .times_s
            .iter()
            .map(|t| {
                (!t.is_empty())
                    .then(|| self.accessor_f32(t, json::accessor::Type::Scalar, None, true))
            })
            .collect();
        let mut samplers = Vec::new();
        let mut channels = Vec::new();
        for track in &anim.tracks {
            let Some(Some(input)) = times.get(track.times).copied() else {
                continue;
            };
            let (type_, path) = match track.channel {
                Channel::Translation => (
                    json::accessor::Type::Vec3,
                    json::animation::Property::Translation,
                ),
                Channel::Rotation => (
                    json::accessor::Type::Vec4,
                    json::animation::Property::Rotation,
                ),
                Channel::Scale => (json::accessor::Type::Vec3, json::animation::Property::Scale),
            };
            let output = self.accessor_f32(&track.values, type_, None, false);
            let sampler = json::Index::new(samplers.len() as u32);
            samplers.push(json::animation::Sampler {
                extensions: None,
                extras: Default::default(),
                input,
                interpolation: Valid(if track.step {
                    json::animation::Interpolation::Step
                } else {
                    json::animation::Interpolation::Linear
                }),
                output,
            });
            channels.push(json::animation::Channel {
                sampler,
                target: json::animation::Target {
                    extensions: None,
                    extras: Default::default(),
                    node: track.node,
                    path: Valid(path),
                },
                extensions: None,
                extras: Default::default(),
            });
        }
        if channels.is_empty() {
            return;
        }
        self.root.push(json::Animation {
            extensions: None,
            extras: Default::default(),
            channels,
            name: Some(anim.name.clone()),
            samplers,
        });
    }

    /// The GLB bytes: header, JSON chunk, BIN chunk.
    pub fn to_bytes(mut self) -> Vec<u8> {
        for (parent, kids) in std::mem::take(&mut self.children) {
            self.root.nodes[parent as usize].children = Some(kids);
        }
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        if !self.bin.is_empty() {
            self.root.buffers = vec![json::Buffer {
                byte_length: USize64::from(self.bin.len()),
                extensions: None,
                extras: Default::default(),
                name: None,
                uri: None,
            }];
        }
        let scene = self.root.push(json::Scene {
            extensions: None,
            extras: Default::default(),
            name: Some("cell".into()),
            nodes: std::mem::take(&mut self.scene_nodes),
        });
        self.root.scene = Some(scene);
        // Serialising the document types cannot fail (no maps with non-string keys).
        let mut js = json::serialize::to_vec(&self.root).unwrap_or_default();
        while !js.len().is_multiple_of(4) {
            js.push(b' ');
        }
        let total = 12
            + 8
            + js.len()
            + if self.bin.is_empty() {
                0
            } else {
                8 + self.bin.len()
            };
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(js.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&js);
        if !self.bin.is_empty() {
            out.extend_from_slice(&(self.bin.len() as u32).to_le_bytes());
            out.extend_from_slice(b"BIN\0");
            out.extend_from_slice(&self.bin);
        }
        out
    }
}

/// A quaternion as glTF stores it, `[x, y, z, w]`.
pub fn quat_xyzw(q: &UnitQuaternion<f64>) -> [f32; 4] {
    let c = q.coords;
    [c.x as f32, c.y as f32, c.z as f32, c.w as f32]
}
