//! Placements of the fixtures `optimize` may move, and writing them into the cell file
//! with `toml_edit` (only the changed keys; comments, order and formatting kept).

use serde::{Deserialize, Serialize};
use toml_edit::{Array, DocumentMut, Item, Value};

use crate::model::Cell;

/// The fixtures `optimize --vary` may move.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Vary {
    /// Every bin: x, y, yaw each.
    Bins,
    /// The robot base: x, y, yaw (the conveyor, and so the pick point, stays).
    Robot,
    /// The camera with its mount: x, y (it keeps looking at its `look_at` point).
    Camera,
}

impl Vary {
    /// Every kind, in variable order.
    pub const ALL: [Vary; 3] = [Vary::Bins, Vary::Robot, Vary::Camera];

    /// The `--vary` name.
    pub fn name(self) -> &'static str {
        match self {
            Vary::Bins => "bins",
            Vary::Robot => "robot",
            Vary::Camera => "camera",
        }
    }

    /// Parses a `--vary` name.
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.name() == s)
    }
}

/// Where the movable fixtures are: absolute floor-plane poses in the world.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Placement {
    /// Per bin id: `[x_m, y_m, yaw_deg]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bins: Vec<(String, [f64; 3])>,
    /// The robot base: `[x_m, y_m, yaw_deg]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<[f64; 3]>,
    /// The camera position in the floor plane: `[x_m, y_m]` (its height, look-at point
    /// and image orientation stay; the mount moves with it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<[f64; 2]>,
}

/// The yaw of an isometry about world z (rad), from its rotation's x axis.
fn yaw_of(iso: &crate::math::Iso3) -> f64 {
    let x = iso.rotation * crate::math::Vector3::x();
    x.y.atan2(x.x)
}

/// Rounds to 0.1 mm (m) or 0.01° (deg): what the edited file holds.
fn round_m(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}
fn round_deg(x: f64) -> f64 {
    // `+ 0.0` turns −0.0 into 0.0, so an unchanged zero angle is written as `0.0`.
    (x * 100.0).round() / 100.0 + 0.0
}

impl Placement {
    /// The cell's current placement of the chosen fixtures.
    pub fn of(cell: &Cell, vary: &[Vary]) -> Self {
        let mut p = Placement {
            bins: Vec::new(),
            robot: None,
            camera: None,
        };
        for v in vary {
            match v {
                Vary::Bins => {
                    p.bins = cell
                        .bins
                        .iter()
                        .map(|b| {
                            let t = b.world_from_bin.translation.vector;
                            (
                                b.id.clone(),
                                [t.x, t.y, yaw_of(&b.world_from_bin).to_degrees()],
                            )
                        })
                        .collect();
                }
                Vary::Robot => {
                    let b = &cell.robot.world_from_base;
                    let t = b.translation.vector;
                    p.robot = Some([t.x, t.y, yaw_of(b).to_degrees()]);
                }
                Vary::Camera => {
                    let t = cell.camera.world_from_camera.translation.vector;
                    p.camera = Some([t.x, t.y]);
                }
            }
        }
        p
    }

    /// As the optimiser's variable vector (m, m, rad per pose; m, m for the camera).
    pub fn to_vec(&self) -> Vec<f64> {
        let mut v = Vec::new();
        for (_, b) in &self.bins {
            v.extend([b[0], b[1], b[2].to_radians()]);
        }
        if let Some(r) = self.robot {
            v.extend([r[0], r[1], r[2].to_radians()]);
        }
        if let Some(c) = self.camera {
            v.extend(c);
        }
        v
    }

    /// The placement with the variables `x` ([`Self::to_vec`]'s layout), rounded to what
    /// the file will hold.
    pub fn with_vec(&self, x: &[f64]) -> Self {
        let mut p = self.clone();
        let mut k = 0;
        for (_, b) in &mut p.bins {
            *b = [
                round_m(x[k]),
                round_m(x[k + 1]),
                round_deg(x[k + 2].to_degrees()),
            ];
            k += 3;
        }
        if let Some(r) = &mut p.robot {
            *r = [
                round_m(x[k]),
                round_m(x[k + 1]),
                round_deg(x[k + 2].to_degrees()),
            ];
            k += 3;
        }
        if let Some(c) = &mut p.camera {
            *c = [round_m(x[k]), round_m(x[k + 1])];
        }
        p
    }
}

fn number_array(xs: &[f64]) -> Array {
    let mut a = Array::new();
    for x in xs {
        a.push(*x);
    }
    a
}

/// Replaces `table[key]` keeping the old value's decoration (its trailing comment), or
/// inserts it.
fn set(table: &mut toml_edit::Table, key: &str, value: Value) {
    let mut value = value;
    if let Some(old) = table.get(key).and_then(Item::as_value) {
        *value.decor_mut() = old.decor().clone();
    } else {
        value.decor_mut().set_prefix(" ");
    }
    table.insert(key, Item::Value(value));
}

fn array_of(table: &toml_edit::Table, key: &str) -> Option<Vec<f64>> {
    let a = table.get(key)?.as_array()?;
    a.iter()
        .map(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
        .collect()
}

/// Why a placement cannot be written into the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EditError {
    /// The key the edit needs is not a table in the file.
    #[error("the cell file has no `{0}` table to edit")]
    NoTable(String),
    /// A bin id the placement names is not in the file.
    #[error("no bin `{id}` in the cell file (bins: {known})")]
    UnknownBin {
        /// The id.
        id: String,
        /// The file's bin ids.
        known: String,
    },
}

/// Writes `p` into the document: `bins[i].position` (and `yaw_deg`, or `yaw` when the
/// file gives radians), `robot.position` and `robot.rpy_deg`/`rpy`, `camera.position`
/// and `camera.mount.position` (moved by the same offset). `cell` is the file's
/// validated cell (for heights and the values not in the file).
pub fn apply(doc: &mut DocumentMut, cell: &Cell, p: &Placement) -> Result<(), EditError> {
    if !p.bins.is_empty() {
        let bins = doc
            .get_mut("bins")
            .and_then(Item::as_array_of_tables_mut)
            .ok_or_else(|| EditError::NoTable("[[bins]]".into()))?;
        for (id, [x, y, yaw_deg]) in &p.bins {
            let Some(t) = bins
                .iter_mut()
                .find(|t| t.get("id").and_then(Item::as_str) == Some(id))
            else {
                return Err(EditError::UnknownBin {
                    id: id.clone(),
                    known: cell
                        .bins
                        .iter()
                        .map(|b| b.id.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                });
            };
            let bin = cell.bins.iter().find(|b| &b.id == id);
            let z = bin.map_or(0.0, |b| b.world_from_bin.translation.vector.z);
            set(t, "position", Value::Array(number_array(&[*x, *y, z])));
            if t.contains_key("yaw") {
                set(t, "yaw", Value::from(round_deg(*yaw_deg).to_radians()));
            } else if t.contains_key("yaw_deg") || yaw_deg.abs() >= 0.005 {
                set(t, "yaw_deg", Value::from(*yaw_deg));
            }
        }
    }
    if let Some([x, y, yaw_deg]) = p.robot {
        let t = doc
            .get_mut("robot")
            .and_then(Item::as_table_mut)
            .ok_or_else(|| EditError::NoTable("[robot]".into()))?;
        let b = &cell.robot.world_from_base;
        let z = b.translation.vector.z;
        let (roll, pitch, _) = b.rotation.euler_angles();
        set(t, "position", Value::Array(number_array(&[x, y, z])));
        if t.contains_key("rpy") {
            set(
                t,
                "rpy",
                Value::Array(number_array(&[roll, pitch, yaw_deg.to_radians()])),
            );
        } else {
            set(
                t,
                "rpy_deg",
                Value::Array(number_array(&[
                    round_deg(roll.to_degrees()),
                    round_deg(pitch.to_degrees()),
                    yaw_deg,
                ])),
            );
        }
    }
    if let Some([x, y]) = p.camera {
        let t = doc
            .get_mut("camera")
            .and_then(Item::as_table_mut)
            .ok_or_else(|| EditError::NoTable("[camera]".into()))?;
        let c = cell.camera.world_from_camera.translation.vector;
        let (dx, dy) = (x - c.x, y - c.y);
        set(t, "position", Value::Array(number_array(&[x, y, c.z])));
        if let Some(m) = t.get_mut("mount").and_then(Item::as_table_mut)
            && let Some(old) = array_of(m, "position")
            && old.len() == 3
        {
            set(
                m,
                "position",
                Value::Array(number_array(&[
                    round_m(old[0] + dx),
                    round_m(old[1] + dy),
                    old[2],
                ])),
            );
        }
    }
    Ok(())
}

/// Rewrites the IK seeds `[targets.seeds]` (or `seeds_deg`) named in `seeds` (rad),
/// rounded to 0.01 rad (0.1° for `seeds_deg`), as the default cell's comment describes.
pub fn apply_seeds(doc: &mut DocumentMut, seeds: &[(String, [f64; 6])]) -> Result<(), EditError> {
    let targets = doc
        .get_mut("targets")
        .and_then(Item::as_table_mut)
        .ok_or_else(|| EditError::NoTable("[targets]".into()))?;
    let (key, deg) = if targets.contains_key("seeds") {
        ("seeds", false)
    } else {
        ("seeds_deg", true)
    };
    let Some(t) = targets.get_mut(key).and_then(Item::as_table_like_mut) else {
        return Err(EditError::NoTable(format!("[targets.{key}]")));
    };
    for (name, q) in seeds {
        if !t.contains_key(name) {
            continue;
        }
        let vals: Vec<f64> = q
            .iter()
            .map(|x| {
                if deg {
                    (x.to_degrees() * 10.0).round() / 10.0
                } else {
                    (x * 100.0).round() / 100.0
                }
            })
            .collect();
        let mut value = Value::Array(number_array(&vals));
        if let Some(old) = t.get(name).and_then(Item::as_value) {
            *value.decor_mut() = old.decor().clone();
        }
        t.insert(name, Item::Value(value));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::{DEFAULT_CELL_TOML, default_cell, parse_cell};

    #[test]
    fn edits_only_the_changed_keys_and_keeps_comments() {
        let cell = default_cell();
        let mut doc: DocumentMut = DEFAULT_CELL_TOML.parse().unwrap();
        let mut p = Placement::of(&cell, &[Vary::Bins, Vary::Robot]);
        p.bins[0].1 = [0.7, -0.3, 30.0];
        p.robot = Some([0.1, 0.0, 5.0]);
        apply(&mut doc, &cell, &p).unwrap();
        let text = doc.to_string();
        assert!(text.contains("position = [0.7, -0.3, 0.0]"), "{text}");
        assert!(text.contains("yaw_deg = 30.0"));
        assert!(text.contains("drop_height = 0.65       # drop TCP at (0.9, 0, 0.65)"));
        assert!(
            text.contains("rpy_deg = [0.0, 0.0, 5.0]"),
            "{}",
            text.lines()
                .filter(|l| l.contains("rpy"))
                .collect::<Vec<_>>()
                .join("\n")
        );
        // Unchanged bins keep their lines (no yaw key added for yaw 0).
        assert_eq!(text.matches("yaw_deg = ").count(), 2, "conveyor, red");
        let old: Vec<&str> = DEFAULT_CELL_TOML.lines().collect();
        let new: Vec<&str> = text.lines().collect();
        let changed = new.iter().filter(|l| !old.contains(l)).count();
        assert_eq!(changed, 4, "red position + yaw, robot position + rpy");
        let c = parse_cell(&text, "t", None).unwrap();
        let b = c.bins[0].world_from_bin;
        assert!((b.translation.vector.x - 0.7).abs() < 1e-12);
        assert!((yaw_of(&b).to_degrees() - 30.0).abs() < 1e-9);
        assert!((yaw_of(&c.robot.world_from_base).to_degrees() - 5.0).abs() < 1e-9);
        let back = Placement::of(&c, &[Vary::Bins, Vary::Robot]);
        let again = back.with_vec(&back.to_vec());
        assert_eq!(again.bins[0].1, [0.7, -0.3, 30.0]);
    }

    #[test]
    fn camera_moves_with_its_mount() {
        let cell = default_cell();
        let mut doc: DocumentMut = DEFAULT_CELL_TOML.parse().unwrap();
        let p = Placement {
            bins: vec![],
            robot: None,
            camera: Some([0.0, -1.0]),
        };
        apply(&mut doc, &cell, &p).unwrap();
        let c = parse_cell(&doc.to_string(), "t", None).unwrap();
        let m = c.camera.mount.unwrap().world_from_box.translation.vector;
        assert!(
            (m.y + 1.0).abs() < 1e-12 && (m.z - 1.25).abs() < 1e-12,
            "{m}"
        );
    }
}
