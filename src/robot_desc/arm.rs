//! Raw links and joints → the checked kinematic tree → the 6R chain and its bodies.

use std::collections::HashMap;
use std::path::Path;

use crate::kinematics::{Chain, ChainJoint};
use crate::math::{Iso3, Unit};
use crate::model::VisualShape;

use super::error::UrdfError;
use super::geometry::{Body, Collision, Geometry, MeshGeometry, Visual};
use super::mesh::read_stl_vertices;
use super::paths::resolve_mesh_uri;
use super::xml::{JointType, RawCollision, RawGeometry, RawJoint, RawUrdf, RawVisual};
use super::{ArmJoint, ArmJointKind, LoadOptions, RobotDescription};

type R<T> = Result<T, UrdfError>;

/// The checked tree: name lookups, each link's parent joint and child joints.
struct Tree<'a> {
    raw: &'a RawUrdf,
    link_index: HashMap<&'a str, usize>,
    parent_joint: Vec<Option<usize>>,
    child_joints: Vec<Vec<usize>>,
    /// Per joint: (parent link, child link).
    ends: Vec<(usize, usize)>,
}

fn suggestion<'a>(name: &str, names: impl Iterator<Item = &'a str>) -> Option<String> {
    names
        .map(|o| (strsim::jaro_winkler(name, o), o))
        .filter(|(s, _)| *s > 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, o)| o.to_string())
}

fn known_links(raw: &RawUrdf) -> String {
    let mut s: Vec<&str> = raw.links.iter().map(|l| l.name.as_str()).take(12).collect();
    if raw.links.len() > 12 {
        s.push("…");
    }
    s.join(", ")
}

impl<'a> Tree<'a> {
    fn new(raw: &'a RawUrdf, file: &Path) -> R<Self> {
        let mut link_index = HashMap::new();
        for (i, l) in raw.links.iter().enumerate() {
            if let Some(&first) = link_index.get(l.name.as_str()) {
                let first: usize = first;
                return Err(UrdfError::Duplicate {
                    file: file.to_path_buf(),
                    at: l.at,
                    kind: "link",
                    name: l.name.clone(),
                    first_line: raw.links[first].at.line,
                });
            }
            link_index.insert(l.name.as_str(), i);
        }
        let mut joint_index: HashMap<&str, usize> = HashMap::new();
        let n = raw.links.len();
        let mut parent_joint = vec![None; n];
        let mut child_joints = vec![Vec::new(); n];
        let mut ends = Vec::with_capacity(raw.joints.len());
        for (j, joint) in raw.joints.iter().enumerate() {
            if let Some(&first) = joint_index.get(joint.name.as_str()) {
                return Err(UrdfError::Duplicate {
                    file: file.to_path_buf(),
                    at: joint.at,
                    kind: "joint",
                    name: joint.name.clone(),
                    first_line: raw.joints[first].at.line,
                });
            }
            joint_index.insert(joint.name.as_str(), j);
            let find = |role: &'static str, link: &str| {
                link_index
                    .get(link)
                    .copied()
                    .ok_or_else(|| UrdfError::UnknownLink {
                        file: file.to_path_buf(),
                        at: joint.at,
                        joint: joint.name.clone(),
                        role,
                        link: link.to_string(),
                        suggestion: suggestion(link, raw.links.iter().map(|l| l.name.as_str())),
                    })
            };
            let p = find("parent", &joint.parent)?;
            let c = find("child", &joint.child)?;
            if let Some(other) = parent_joint[c] {
                let other: usize = other;
                return Err(UrdfError::TwoParents {
                    file: file.to_path_buf(),
                    at: joint.at,
                    link: joint.child.clone(),
                    joint: joint.name.clone(),
                    other_joint: raw.joints[other].name.clone(),
                });
            }
            parent_joint[c] = Some(j);
            child_joints[p].push(j);
            ends.push((p, c));
        }
        let tree = Self {
            raw,
            link_index,
            parent_joint,
            child_joints,
            ends,
        };
        tree.check_rooted(file)?;
        Ok(tree)
    }

    /// Exactly one root and every link reachable from it (no cycles).
    fn check_rooted(&self, file: &Path) -> R<()> {
        let roots: Vec<usize> = (0..self.raw.links.len())
            .filter(|&i| self.parent_joint[i].is_none())
            .collect();
        if roots.len() > 1 {
            return Err(UrdfError::Roots {
                file: file.to_path_buf(),
                roots: roots
                    .iter()
                    .map(|&i| self.raw.links[i].name.clone())
                    .collect(),
            });
        }
        let mut seen = vec![false; self.raw.links.len()];
        let mut stack = roots.clone();
        while let Some(l) = stack.pop() {
            seen[l] = true;
            stack.extend(self.child_joints[l].iter().map(|&j| self.ends[j].1));
        }
        match seen.iter().position(|s| !s) {
            Some(l) => Err(UrdfError::Cycle {
                file: file.to_path_buf(),
                link: self.raw.links[l].name.clone(),
            }),
            None if roots.is_empty() => Err(UrdfError::Roots {
                file: file.to_path_buf(),
                roots: Vec::new(),
            }),
            None => Ok(()),
        }
    }

    fn root(&self) -> usize {
        (0..self.raw.links.len())
            .find(|&i| self.parent_joint[i].is_none())
            .unwrap_or(0)
    }

    fn lookup(&self, file: &Path, option: &'static str, name: &str) -> R<usize> {
        self.link_index
            .get(name)
            .copied()
            .ok_or_else(|| UrdfError::UnknownOptionLink {
                file: file.to_path_buf(),
                option,
                link: name.to_string(),
                known: known_links(self.raw),
            })
    }

    /// Joints from `base` down to `tip`, base first; `None` when `tip` is not below.
    fn path(&self, base: usize, tip: usize) -> Option<Vec<usize>> {
        let mut joints = Vec::new();
        let mut link = tip;
        while link != base {
            let j = self.parent_joint[link]?;
            joints.push(j);
            link = self.ends[j].0;
        }
        joints.reverse();
        Some(joints)
    }

    fn subtree_leaves(&self, base: usize) -> Vec<usize> {
        let mut leaves = Vec::new();
        let mut stack = vec![base];
        while let Some(l) = stack.pop() {
            if self.child_joints[l].is_empty() {
                leaves.push(l);
            }
            stack.extend(self.child_joints[l].iter().map(|&j| self.ends[j].1));
        }
        leaves.sort_unstable();
        leaves
    }

    /// The links joined to `start` by fixed joints, with their poses in `start`'s frame.
    fn rigid_group(&self, start: usize) -> Vec<(usize, Iso3)> {
        let mut out = vec![(start, Iso3::identity())];
        let mut k = 0;
        while k < out.len() {
            let (l, body_from_l) = out[k];
            for &j in &self.child_joints[l] {
                if self.raw.joints[j].kind == JointType::Fixed {
                    out.push((self.ends[j].1, body_from_l * self.raw.joints[j].origin));
                }
            }
            k += 1;
        }
        out
    }
}

/// Builds the description from the parsed URDF (see [`super::parse_urdf`]).
pub(super) fn build(raw: &RawUrdf, file: &Path, options: &LoadOptions) -> R<RobotDescription> {
    let tree = Tree::new(raw, file)?;
    let (base, tip) = chain_ends(&tree, file, options)?;
    let path = tree
        .path(base, tip)
        .ok_or_else(|| UrdfError::TipNotBelowBase {
            file: file.to_path_buf(),
            base: raw.links[base].name.clone(),
            tip: raw.links[tip].name.clone(),
        })?;
    let moving = moving_joints(raw, &path, file, base, tip)?;
    let chain = fold_chain(raw, &path, file)?;
    let joints: [ArmJoint; 6] = std::array::from_fn(|i| arm_joint(&raw.joints[moving[i]]));
    let body_roots: [usize; 7] = std::array::from_fn(|b| {
        if b == 0 {
            base
        } else {
            tree.ends[moving[b - 1]].1
        }
    });
    let (bodies, in_body) = collect_bodies(&tree, &body_roots, file, options)?;
    let ignored_links = raw
        .links
        .iter()
        .zip(&in_body)
        .filter(|(_, in_body)| !**in_body)
        .map(|(l, _)| l.name.clone())
        .collect();
    Ok(RobotDescription {
        file: file.to_path_buf(),
        robot_name: raw.name.clone(),
        base_link: raw.links[base].name.clone(),
        tip_link: raw.links[tip].name.clone(),
        chain,
        joints,
        bodies,
        ignored_links,
    })
}

/// The chain's base and tip links: the options', else the root and `tool0` (when below
/// the base) or the base's single leaf.
fn chain_ends(tree: &Tree, file: &Path, options: &LoadOptions) -> R<(usize, usize)> {
    let raw = tree.raw;
    let base = match &options.base_link {
        Some(name) => tree.lookup(file, "base_link", name)?,
        None => tree.root(),
    };
    let tip = match &options.tip_link {
        Some(name) => tree.lookup(file, "tip_link", name)?,
        None => match tree.link_index.get("tool0") {
            Some(&t) if tree.path(base, t).is_some() => t,
            _ => {
                let leaves = tree.subtree_leaves(base);
                if leaves.len() != 1 {
                    return Err(UrdfError::AmbiguousTip {
                        file: file.to_path_buf(),
                        base: raw.links[base].name.clone(),
                        leaves: leaves.iter().map(|&l| raw.links[l].name.clone()).collect(),
                    });
                }
                leaves[0]
            }
        },
    };
    Ok((base, tip))
}

/// The moving joints of `path` (base first): exactly six, each revolute or continuous
/// and not a mimic.
fn moving_joints(
    raw: &RawUrdf,
    path: &[usize],
    file: &Path,
    base: usize,
    tip: usize,
) -> R<Vec<usize>> {
    let mut moving = Vec::new();
    for &j in path {
        let joint = &raw.joints[j];
        match joint.kind {
            JointType::Fixed => {}
            JointType::Revolute | JointType::Continuous => {
                if joint.mimic {
                    return Err(UrdfError::Mimic {
                        file: file.to_path_buf(),
                        at: joint.at,
                        joint: joint.name.clone(),
                    });
                }
                moving.push(j);
            }
            JointType::Prismatic | JointType::Floating | JointType::Planar => {
                return Err(UrdfError::UnsupportedJoint {
                    file: file.to_path_buf(),
                    at: joint.at,
                    joint: joint.name.clone(),
                    kind: joint.kind_text.clone(),
                });
            }
        }
    }
    if moving.len() != 6 {
        return Err(UrdfError::JointCount {
            file: file.to_path_buf(),
            base: raw.links[base].name.clone(),
            tip: raw.links[tip].name.clone(),
            joints: moving.iter().map(|&j| raw.joints[j].name.clone()).collect(),
        });
    }
    Ok(moving)
}

/// The chain of `path` (six moving joints, checked by [`moving_joints`]), each fixed
/// joint folded into the next moving joint's origin or into the tip.
fn fold_chain(raw: &RawUrdf, path: &[usize], file: &Path) -> R<Chain> {
    let mut acc = Iso3::identity();
    let mut chain_joints = [ChainJoint {
        parent_from_joint_zero: Iso3::identity(),
        axis: crate::math::Vector3::z_axis(),
    }; 6];
    let mut k = 0;
    for &j in path {
        let joint = &raw.joints[j];
        acc *= joint.origin;
        if joint.kind != JointType::Fixed {
            chain_joints[k] = ChainJoint {
                parent_from_joint_zero: acc,
                axis: Unit::new_normalize(joint.axis),
            };
            acc = Iso3::identity();
            k += 1;
        }
    }
    Chain::new(chain_joints, acc).map_err(|source| UrdfError::Chain {
        file: file.to_path_buf(),
        source,
    })
}

/// A moving joint's type and limits (a continuous joint gets ±2π).
fn arm_joint(joint: &RawJoint) -> ArmJoint {
    let (kind, lower_rad, upper_rad) = match joint.kind {
        JointType::Continuous => (
            ArmJointKind::Continuous,
            -std::f64::consts::TAU,
            std::f64::consts::TAU,
        ),
        _ => (
            ArmJointKind::Revolute,
            joint.limit.map_or(0.0, |l| l.lower),
            joint.limit.map_or(0.0, |l| l.upper),
        ),
    };
    ArmJoint {
        name: joint.name.clone(),
        kind,
        lower_rad,
        upper_rad,
        velocity_rad_s: joint.limit.map_or(0.0, |l| l.velocity),
        effort_nm: joint.limit.map_or(0.0, |l| l.effort),
    }
}

/// The seven bodies (each root link with the links fixed to it: their collisions,
/// visuals and inertials in the body frame), and which links are in one.
fn collect_bodies(
    tree: &Tree,
    body_roots: &[usize; 7],
    file: &Path,
    options: &LoadOptions,
) -> R<([Body; 7], Vec<bool>)> {
    let raw = tree.raw;
    let urdf_dir = file.parent().unwrap_or(Path::new("."));
    let mut in_body = vec![false; raw.links.len()];
    let mut bodies: [Body; 7] = Default::default();
    for (body, &root) in bodies.iter_mut().zip(body_roots) {
        for (l, body_from_link) in tree.rigid_group(root) {
            in_body[l] = true;
            let link = &raw.links[l];
            body.links.push(link.name.clone());
            body.body_from_link.push(body_from_link);
            if let Some(mut i) = link.inertial {
                i.body_from_com = body_from_link * i.body_from_com;
                body.inertials.push((link.name.clone(), i));
            }
            for c in &link.collisions {
                body.collisions.push(Collision {
                    link: link.name.clone(),
                    name: c.name.clone(),
                    body_from_geometry: body_from_link * c.link_from_geometry,
                    geometry: collision_geometry(c, &link.name, file, urdf_dir, options)?,
                });
            }
            for v in &link.visuals {
                let (link_from_geometry, shape) = visual_shape(v, urdf_dir, options);
                body.visuals.push(Visual {
                    link: link.name.clone(),
                    name: v.name.clone(),
                    body_from_geometry: body_from_link * link_from_geometry,
                    shape,
                });
            }
        }
    }
    Ok((bodies, in_body))
}

/// A `<collision>` element's shape, its mesh resolved and (with
/// [`LoadOptions::read_meshes`]) read.
fn collision_geometry(
    c: &RawCollision,
    link: &str,
    file: &Path,
    urdf_dir: &Path,
    options: &LoadOptions,
) -> R<Geometry> {
    let (filename, scale) = match &c.geometry {
        RawGeometry::Shape(g) => return Ok(g.clone()),
        RawGeometry::Mesh { filename, scale } => (filename, *scale),
    };
    let path = resolve_mesh_uri(filename, urdf_dir, &options.package_dirs).map_err(|_| {
        UrdfError::Package {
            file: file.to_path_buf(),
            at: c.at,
            link: link.to_string(),
            uri: filename.clone(),
            searched: options.package_dirs.clone(),
        }
    })?;
    let vertices_m = if options.read_meshes {
        read_stl_vertices(&path, scale, &options.mesh_limits).map_err(|problem| {
            UrdfError::Mesh {
                file: file.to_path_buf(),
                at: c.at,
                link: link.to_string(),
                mesh: path.clone(),
                problem,
            }
        })?
    } else {
        Vec::new()
    };
    Ok(Geometry::Mesh(MeshGeometry {
        uri: filename.clone(),
        path,
        scale,
        vertices_m,
    }))
}

/// A `<visual>` element's pose in its link and what it draws: a mesh is resolved but
/// not read (the scene reads it); a mesh that is not STL, a package no directory has,
/// and a malformed element are [`VisualShape::Skipped`] with the reason.
fn visual_shape(v: &RawVisual, urdf_dir: &Path, options: &LoadOptions) -> (Iso3, VisualShape) {
    let at = v.at;
    let (link_from_geometry, geometry) = match &v.read {
        Ok(read) => read,
        Err(reason) => {
            return (
                Iso3::identity(),
                VisualShape::Skipped {
                    reason: reason.clone(),
                },
            );
        }
    };
    let shape = match geometry {
        RawGeometry::Shape(Geometry::Box { size_m }) => VisualShape::Box { size_m: *size_m },
        RawGeometry::Shape(Geometry::Cylinder { radius_m, length_m }) => VisualShape::Cylinder {
            radius_m: *radius_m,
            length_m: *length_m,
        },
        RawGeometry::Shape(Geometry::Sphere { radius_m }) => VisualShape::Sphere {
            radius_m: *radius_m,
        },
        RawGeometry::Shape(Geometry::Mesh(_)) => VisualShape::Skipped {
            reason: format!("line {at}: a mesh not named by a filename"),
        },
        RawGeometry::Mesh { filename, scale } => {
            let extension = Path::new(filename)
                .extension()
                .map(|e| e.to_string_lossy().to_lowercase())
                .unwrap_or_default();
            match resolve_mesh_uri(filename, urdf_dir, &options.package_dirs) {
                _ if extension != "stl" => VisualShape::Skipped {
                    reason: format!(
                        "`{filename}` (line {at}) is not STL: only STL visual meshes are drawn"
                    ),
                },
                Ok(path) => VisualShape::Mesh {
                    path,
                    scale: *scale,
                },
                Err(rest) => VisualShape::Skipped {
                    reason: format!(
                        "`{filename}` (line {at}): no package_dirs entry has `{}`",
                        rest.display()
                    ),
                },
            }
        }
    };
    (*link_from_geometry, shape)
}
