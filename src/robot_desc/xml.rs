//! The URDF text → raw links and joints, mirroring the XML (names not yet resolved).
//!
//! `<visual>` elements are read with the same rules, but a malformed one is kept as the
//! reason it cannot be drawn instead of failing the file.
//!
//! Defaults are URDF's own (ROS wiki, "urdf/XML"): a missing `<origin>` is the
//! identity, a missing `<axis>` is `1 0 0`, a missing `lower`/`upper` is 0, a missing
//! mesh `scale` is `1 1 1`. Everything else that is missing or malformed is an error.

use std::path::Path;

use roxmltree::{Document, Node};

use crate::kinematics::iso_from_urdf_origin;
use crate::math::{Iso3, Matrix3, Vector3};

use super::error::{TextLoc, UrdfError};
use super::geometry::{Geometry, Inertial};

/// The most XML nodes a URDF may have (a large arm description has a few thousand).
pub const MAX_XML_NODES: u32 = 1_000_000;

/// A `<collision>` element before its mesh is resolved.
#[derive(Clone, Debug)]
pub(super) struct RawCollision {
    pub name: Option<String>,
    pub at: TextLoc,
    pub link_from_geometry: Iso3,
    pub geometry: RawGeometry,
}

/// A shape, or a mesh still named by its URI.
#[derive(Clone, Debug)]
pub(super) enum RawGeometry {
    Shape(Geometry),
    Mesh { filename: String, scale: [f64; 3] },
}

/// A `<visual>` element: its pose and shape, or why it could not be read (a malformed
/// visual is skipped with that reason, not an error: nothing is checked against it).
#[derive(Clone, Debug)]
pub(super) struct RawVisual {
    pub name: Option<String>,
    pub at: TextLoc,
    pub read: Result<(Iso3, RawGeometry), String>,
}

#[derive(Clone, Debug)]
pub(super) struct RawLink {
    pub name: String,
    pub at: TextLoc,
    pub collisions: Vec<RawCollision>,
    pub visuals: Vec<RawVisual>,
    /// Inertial in the link frame.
    pub inertial: Option<Inertial>,
}

/// URDF joint types.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum JointType {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Floating,
    Planar,
}

#[derive(Clone, Copy, Debug)]
pub(super) struct RawLimit {
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
    pub effort: f64,
}

#[derive(Clone, Debug)]
pub(super) struct RawJoint {
    pub name: String,
    pub at: TextLoc,
    pub kind: JointType,
    pub kind_text: String,
    pub parent: String,
    pub child: String,
    pub origin: Iso3,
    pub axis: Vector3<f64>,
    pub limit: Option<RawLimit>,
    pub mimic: bool,
}

#[derive(Clone, Debug)]
pub(super) struct RawUrdf {
    pub name: String,
    pub links: Vec<RawLink>,
    pub joints: Vec<RawJoint>,
}

struct Ctx<'a, 'input> {
    file: &'a Path,
    doc: &'a Document<'input>,
}

type R<T> = Result<T, UrdfError>;

impl<'a, 'input> Ctx<'a, 'input> {
    fn loc(&self, node: Node) -> TextLoc {
        let p = self.doc.text_pos_at(node.range().start);
        TextLoc {
            line: p.row,
            column: p.col,
        }
    }

    fn attr(
        &self,
        node: Node<'a, 'input>,
        element: &str,
        attribute: &'static str,
        allowed: &'static str,
    ) -> R<&'a str> {
        node.attribute(attribute)
            .ok_or_else(|| UrdfError::MissingAttribute {
                file: self.file.to_path_buf(),
                at: self.loc(node),
                element: element.to_string(),
                attribute,
                allowed,
            })
    }

    fn bad(
        &self,
        node: Node,
        element: &str,
        attribute: &'static str,
        value: &str,
        allowed: &'static str,
    ) -> UrdfError {
        UrdfError::BadValue {
            file: self.file.to_path_buf(),
            at: self.loc(node),
            element: element.to_string(),
            attribute,
            value: value.chars().take(80).collect(),
            allowed,
        }
    }

    /// `n` finite numbers separated by whitespace.
    fn numbers<const N: usize>(
        &self,
        node: Node,
        element: &str,
        attribute: &'static str,
        text: &str,
        allowed: &'static str,
    ) -> R<[f64; N]> {
        let mut out = [0.0; N];
        let mut it = text.split_whitespace();
        for slot in out.iter_mut() {
            match it.next().map(str::parse::<f64>) {
                Some(Ok(v)) if v.is_finite() => *slot = v,
                _ => return Err(self.bad(node, element, attribute, text, allowed)),
            }
        }
        if it.next().is_some() {
            return Err(self.bad(node, element, attribute, text, allowed));
        }
        Ok(out)
    }

    fn number(
        &self,
        node: Node<'a, 'input>,
        element: &str,
        attribute: &'static str,
        allowed: &'static str,
    ) -> R<f64> {
        let text = self.attr(node, element, attribute, allowed)?;
        let [v] = self.numbers::<1>(node, element, attribute, text, allowed)?;
        Ok(v)
    }

    fn non_negative(
        &self,
        node: Node<'a, 'input>,
        element: &str,
        attribute: &'static str,
        allowed: &'static str,
    ) -> R<f64> {
        let v = self.number(node, element, attribute, allowed)?;
        if v < 0.0 {
            let text = node.attribute(attribute).unwrap_or_default();
            return Err(self.bad(node, element, attribute, text, allowed));
        }
        Ok(v)
    }

    /// The `<origin>` child of `node` (identity when absent).
    fn origin(&self, node: Node<'a, 'input>, element: &str) -> R<Iso3> {
        let Some(o) = child(node, "origin") else {
            return Ok(Iso3::identity());
        };
        let xyz = match o.attribute("xyz") {
            Some(t) => self.numbers::<3>(o, element, "xyz", t, "three numbers (m)")?,
            None => [0.0; 3],
        };
        let rpy = match o.attribute("rpy") {
            Some(t) => self.numbers::<3>(o, element, "rpy", t, "three numbers (rad)")?,
            None => [0.0; 3],
        };
        Ok(iso_from_urdf_origin(xyz, rpy))
    }

    fn geometry(&self, node: Node<'a, 'input>, element: &str) -> R<RawGeometry> {
        const ALLOWED: &str =
            "one of <box size>, <cylinder radius length>, <sphere radius>, <mesh filename>";
        let Some(g) = child(node, "geometry") else {
            return Err(UrdfError::MissingElement {
                file: self.file.to_path_buf(),
                at: self.loc(node),
                element: element.to_string(),
                child: "geometry",
                allowed: ALLOWED,
            });
        };
        let Some(shape) = g.children().find(Node::is_element) else {
            return Err(UrdfError::MissingElement {
                file: self.file.to_path_buf(),
                at: self.loc(g),
                element: element.to_string(),
                child: "box/cylinder/sphere/mesh",
                allowed: ALLOWED,
            });
        };
        let dims = "a non-negative number (m)";
        Ok(match shape.tag_name().name() {
            "box" => {
                let t = self.attr(shape, element, "size", "three non-negative numbers (m)")?;
                let size_m =
                    self.numbers::<3>(shape, element, "size", t, "three non-negative numbers (m)")?;
                if size_m.iter().any(|&v| v < 0.0) {
                    return Err(self.bad(
                        shape,
                        element,
                        "size",
                        t,
                        "three non-negative numbers (m)",
                    ));
                }
                RawGeometry::Shape(Geometry::Box { size_m })
            }
            "cylinder" => RawGeometry::Shape(Geometry::Cylinder {
                radius_m: self.non_negative(shape, element, "radius", dims)?,
                length_m: self.non_negative(shape, element, "length", dims)?,
            }),
            "sphere" => RawGeometry::Shape(Geometry::Sphere {
                radius_m: self.non_negative(shape, element, "radius", dims)?,
            }),
            "mesh" => {
                let filename = self
                    .attr(shape, element, "filename", "a mesh file: package://NAME/path, a path relative to the URDF, or absolute")?
                    .to_string();
                let scale = match shape.attribute("scale") {
                    Some(t) => self.numbers::<3>(shape, element, "scale", t, "three numbers")?,
                    None => [1.0; 3],
                };
                RawGeometry::Mesh { filename, scale }
            }
            other => {
                return Err(self.bad(shape, element, "geometry", other, ALLOWED));
            }
        })
    }

    fn inertial(&self, node: Node<'a, 'input>, element: &str) -> R<Inertial> {
        let mass = child(node, "mass").ok_or_else(|| UrdfError::MissingElement {
            file: self.file.to_path_buf(),
            at: self.loc(node),
            element: element.to_string(),
            child: "mass",
            allowed: "an <inertial> has <mass value> and <inertia ixx ixy ixz iyy iyz izz>",
        })?;
        let mass_kg = self.non_negative(mass, element, "value", "a non-negative mass (kg)")?;
        let inertia = child(node, "inertia").ok_or_else(|| UrdfError::MissingElement {
            file: self.file.to_path_buf(),
            at: self.loc(node),
            element: element.to_string(),
            child: "inertia",
            allowed: "an <inertial> has <mass value> and <inertia ixx ixy ixz iyy iyz izz>",
        })?;
        let allowed = "a number (kg·m²)";
        let [ixx, ixy, ixz, iyy, iyz, izz] = [
            self.number(inertia, element, "ixx", allowed)?,
            self.number(inertia, element, "ixy", allowed)?,
            self.number(inertia, element, "ixz", allowed)?,
            self.number(inertia, element, "iyy", allowed)?,
            self.number(inertia, element, "iyz", allowed)?,
            self.number(inertia, element, "izz", allowed)?,
        ];
        Ok(Inertial {
            mass_kg,
            body_from_com: self.origin(node, element)?,
            inertia_kg_m2: Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
        })
    }

    fn link(&self, node: Node<'a, 'input>) -> R<RawLink> {
        let name = self.attr(node, "<link>", "name", "every link has a unique name")?;
        let element = format!("link `{name}`");
        let mut collisions = Vec::new();
        for c in node.children().filter(|c| c.has_tag_name("collision")) {
            let el = format!("{element} <collision>");
            collisions.push(RawCollision {
                name: c.attribute("name").map(str::to_string),
                at: self.loc(c),
                link_from_geometry: self.origin(c, &el)?,
                geometry: self.geometry(c, &el)?,
            });
        }
        let visuals = node
            .children()
            .filter(|c| c.has_tag_name("visual"))
            .map(|v| {
                let el = format!("{element} <visual>");
                RawVisual {
                    name: v.attribute("name").map(str::to_string),
                    at: self.loc(v),
                    read: self
                        .origin(v, &el)
                        .and_then(|o| Ok((o, self.geometry(v, &el)?)))
                        .map_err(|e| e.to_string()),
                }
            })
            .collect();
        let inertial = match child(node, "inertial") {
            Some(i) => Some(self.inertial(i, &format!("{element} <inertial>"))?),
            None => None,
        };
        Ok(RawLink {
            name: name.to_string(),
            at: self.loc(node),
            collisions,
            visuals,
            inertial,
        })
    }

    fn joint(&self, node: Node<'a, 'input>) -> R<RawJoint> {
        let name = self.attr(node, "<joint>", "name", "every joint has a unique name")?;
        let element = format!("joint `{name}`");
        const TYPES: &str = "revolute, continuous, prismatic, fixed, floating, planar";
        let kind_text = self.attr(node, &element, "type", TYPES)?;
        let kind = match kind_text {
            "revolute" => JointType::Revolute,
            "continuous" => JointType::Continuous,
            "prismatic" => JointType::Prismatic,
            "fixed" => JointType::Fixed,
            "floating" => JointType::Floating,
            "planar" => JointType::Planar,
            other => return Err(self.bad(node, &element, "type", other, TYPES)),
        };
        let link_of = |tag: &'static str| -> R<String> {
            let c = child(node, tag).ok_or_else(|| UrdfError::MissingElement {
                file: self.file.to_path_buf(),
                at: self.loc(node),
                element: element.clone(),
                child: if tag == "parent" { "parent" } else { "child" },
                allowed: "a joint has <parent link> and <child link>",
            })?;
            Ok(self
                .attr(c, &element, "link", "the name of a link of this URDF")?
                .to_string())
        };
        let parent = link_of("parent")?;
        let child_link = link_of("child")?;
        let axis = match child(node, "axis") {
            Some(a) => {
                let t = a.attribute("xyz").unwrap_or("1 0 0");
                let v = self.numbers::<3>(a, &element, "xyz", t, "a non-zero vector")?;
                let v = Vector3::from(v);
                if v.norm() < 1e-9 {
                    return Err(self.bad(a, &element, "xyz", t, "a non-zero vector"));
                }
                v.normalize()
            }
            None => Vector3::x(),
        };
        let limit = match child(node, "limit") {
            Some(l) => Some({
                let el = format!("{element} <limit>");
                let opt = |attr: &'static str, allowed| -> R<f64> {
                    match l.attribute(attr) {
                        Some(t) => {
                            let [v] = self.numbers::<1>(l, &el, attr, t, allowed)?;
                            Ok(v)
                        }
                        None => Ok(0.0),
                    }
                };
                let lower = opt("lower", "a number (rad)")?;
                let upper = opt("upper", "a number (rad)")?;
                if lower > upper {
                    let t = l.attribute("lower").unwrap_or_default();
                    return Err(self.bad(l, &el, "lower", t, "lower ≤ upper"));
                }
                RawLimit {
                    lower,
                    upper,
                    velocity: self.non_negative(
                        l,
                        &el,
                        "velocity",
                        "a non-negative speed (rad/s)",
                    )?,
                    effort: self.non_negative(l, &el, "effort", "a non-negative torque (N·m)")?,
                }
            }),
            None => None,
        };
        if kind == JointType::Revolute && limit.is_none() {
            return Err(UrdfError::MissingElement {
                file: self.file.to_path_buf(),
                at: self.loc(node),
                element,
                child: "limit",
                allowed: "a revolute joint has <limit lower upper velocity effort>",
            });
        }
        Ok(RawJoint {
            name: name.to_string(),
            at: self.loc(node),
            kind,
            kind_text: kind_text.to_string(),
            parent,
            child: child_link,
            origin: self.origin(node, &element)?,
            axis,
            limit,
            mimic: child(node, "mimic").is_some(),
        })
    }
}

fn child<'a, 'input>(node: Node<'a, 'input>, tag: &str) -> Option<Node<'a, 'input>> {
    node.children().find(|c| c.has_tag_name(tag))
}

/// Parses URDF text; `file` names it in errors.
pub(super) fn parse(text: &str, file: &Path) -> R<RawUrdf> {
    let opt = roxmltree::ParsingOptions {
        allow_dtd: false,
        nodes_limit: MAX_XML_NODES,
        ..roxmltree::ParsingOptions::default()
    };
    let doc = Document::parse_with_options(text, opt).map_err(|e| {
        let p = e.pos();
        UrdfError::Xml {
            file: file.to_path_buf(),
            at: TextLoc {
                line: p.row,
                column: p.col,
            },
            message: e.to_string(),
        }
    })?;
    let ctx = Ctx { file, doc: &doc };
    let root = doc.root_element();
    if !root.has_tag_name("robot") {
        return Err(UrdfError::NotRobot {
            file: file.to_path_buf(),
            at: ctx.loc(root),
            found: root.tag_name().name().to_string(),
        });
    }
    let mut out = RawUrdf {
        name: root.attribute("name").unwrap_or_default().to_string(),
        links: Vec::new(),
        joints: Vec::new(),
    };
    for node in root.children().filter(Node::is_element) {
        match node.tag_name().name() {
            "link" => out.links.push(ctx.link(node)?),
            "joint" => out.joints.push(ctx.joint(node)?),
            _ => {}
        }
    }
    Ok(out)
}
