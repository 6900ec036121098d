//! Raw links and joints → the checked kinematic tree → the 6R chain and its bodies.

use std::collections::HashMap;
use std::path::Path;

use crate::kinematics::{Chain, ChainJoint};
use crate::math::{Iso3, Unit};

use super::error::UrdfError;
use super::geometry::{Body, Collision, Geometry, MeshGeometry};
use super::mesh::read_stl_vertices;
use super::paths::resolve_mesh_uri;
use super::xml::{JointType, RawGeometry, RawUrdf};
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
    let path = tree
        .path(base, tip)
        .ok_or_else(|| UrdfError::TipNotBelowBase {
            file: file.to_path_buf(),
            base: raw.links[base].name.clone(),
            tip: raw.links[tip].name.clone(),
        })?;
    let mut moving = Vec::new();
    for &j in &path {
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
    // Fold fixed joints into the next moving joint's origin (or the tip).
    let mut acc = Iso3::identity();
    let mut chain_joints = [ChainJoint {
        parent_from_joint_zero: Iso3::identity(),
        axis: crate::math::Vector3::z_axis(),
    }; 6];
    let mut k = 0;
    for &j in &path {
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
    let chain = Chain::new(chain_joints, acc).map_err(|source| UrdfError::Chain {
        file: file.to_path_buf(),
        source,
    })?;
    let joints: [ArmJoint; 6] = std::array::from_fn(|i| {
        let joint = &raw.joints[moving[i]];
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
    });
    let body_roots: [usize; 7] = std::array::from_fn(|b| {
        if b == 0 {
            base
        } else {
            tree.ends[moving[b - 1]].1
        }
    });
    let urdf_dir = file.parent().unwrap_or(Path::new("."));
    let mut in_body = vec![false; raw.links.len()];
    let mut bodies: [Body; 7] = Default::default();
    for (body, &root) in bodies.iter_mut().zip(&body_roots) {
        let group = tree.rigid_group(root);
        for (l, body_from_link) in group {
            in_body[l] = true;
            let link = &raw.links[l];
            body.links.push(link.name.clone());
            body.body_from_link.push(body_from_link);
            if let Some(i) = link.inertial {
                let mut i = i;
                i.body_from_com = body_from_link * i.body_from_com;
                body.inertials.push((link.name.clone(), i));
            }
            for c in &link.collisions {
                let geometry = match &c.geometry {
                    RawGeometry::Shape(g) => g.clone(),
                    RawGeometry::Mesh { filename, scale } => {
                        let path = resolve_mesh_uri(filename, urdf_dir, &options.package_dirs)
                            .map_err(|_| UrdfError::Package {
                                file: file.to_path_buf(),
                                at: c.at,
                                link: link.name.clone(),
                                uri: filename.clone(),
                                searched: options.package_dirs.clone(),
                            })?;
                        let vertices_m = if options.read_meshes {
                            read_stl_vertices(&path, *scale, &options.mesh_limits).map_err(
                                |problem| UrdfError::Mesh {
                                    file: file.to_path_buf(),
                                    at: c.at,
                                    link: link.name.clone(),
                                    mesh: path.clone(),
                                    problem,
                                },
                            )?
                        } else {
                            Vec::new()
                        };
                        Geometry::Mesh(MeshGeometry {
                            uri: filename.clone(),
                            path,
                            scale: *scale,
                            vertices_m,
                        })
                    }
                };
                body.collisions.push(Collision {
                    link: link.name.clone(),
                    name: c.name.clone(),
                    body_from_geometry: body_from_link * c.link_from_geometry,
                    geometry,
                });
            }
        }
    }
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
