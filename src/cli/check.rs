//! `celldesign check [CELL]`: validate a cell file and print a one-screen summary.

use std::io::Write;
use std::path::PathBuf;

use super::Status;
use super::common::{TextOrJson, fmt_f, load_cell};
use crate::model::Cell;

/// Arguments of `check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The cell file (TOML). Without it, the built-in default cell.
    pub cell: Option<PathBuf>,
    /// Output format (text or json).
    #[arg(long, value_enum, default_value_t = TextOrJson::Text)]
    pub format: TextOrJson,
}

/// Runs `check`.
pub fn run(args: &CheckArgs) -> anyhow::Result<Status> {
    let cell = load_cell(args.cell.as_deref())?;
    let mut stdout = std::io::stdout().lock();
    match args.format {
        TextOrJson::Json => writeln!(
            stdout,
            "{}",
            serde_json::to_string_pretty(&summary_json(&cell))?
        )?,
        TextOrJson::Text => write!(stdout, "{}", summary_text(&cell))?,
    }
    Ok(Status::Ok)
}

fn p3(p: &nalgebra::Point3<f64>) -> String {
    format!("({}, {}, {})", fmt_f(p.x, 3), fmt_f(p.y, 3), fmt_f(p.z, 3))
}

/// The joint limits in degrees: `±360°` when every joint has the same symmetric range,
/// else one `[lower, upper]` per joint.
fn limits_text(lower_rad: &[f64; 6], upper_rad: &[f64; 6]) -> String {
    let deg = |x: f64| fmt_f(x.to_degrees(), 0);
    let same = (0..6).all(|i| {
        (upper_rad[i] - upper_rad[0]).abs() < 1e-9 && (lower_rad[i] + upper_rad[0]).abs() < 1e-9
    });
    if same {
        format!("±{}°", deg(upper_rad[0]))
    } else {
        let per: Vec<String> = (0..6)
            .map(|i| format!("[{}, {}]", deg(lower_rad[i]), deg(upper_rad[i])))
            .collect();
        format!("{}°", per.join(" "))
    }
}

/// The one-screen summary.
pub fn summary_text(cell: &Cell) -> String {
    let mut s = String::new();
    let src = cell.source.as_ref().map_or_else(
        || crate::spec::DEFAULT_CELL_NAME.to_string(),
        |p| p.display().to_string(),
    );
    s += &format!("cell `{}` ({src}): valid\n", cell.name);
    let r = &cell.robot;
    let base = r.world_from_base.translation.vector;
    s += &format!(
        "  robot     {} at ({}, {}, {}), reach {} m, limits {}\n",
        r.name(),
        fmt_f(base.x, 3),
        fmt_f(base.y, 3),
        fmt_f(base.z, 3),
        fmt_f(r.arm_reach_m(), 3),
        limits_text(&r.limits.lower_rad, &r.limits.upper_rad)
    );
    if let Some(a) = r.urdf() {
        let class = crate::kinematics::ArmIk::new(r)
            .map_or("no IK (the DH table is not usable)", |ik| {
                ik.class().describe()
            });
        s += &format!(
            "  urdf      {} (robot `{}`, {} → {}, joints {})\n  ik        {class}\n",
            a.file.display(),
            a.robot_name,
            a.base_link,
            a.tip_link,
            a.joint_names.join(", ")
        );
        for n in &a.notes {
            s += &format!("  note      {n}\n");
        }
    }
    let t = cell.tool.flange_from_tcp.translation.vector;
    s += &format!(
        "  tool      {} gripper, TCP {} m from the flange\n",
        cell.tool.gripper.kind.name(),
        fmt_f(t.norm(), 3)
    );
    let c = &cell.conveyor;
    s += &format!(
        "  conveyor  {} × {} m, belt at {} m, {} m/s, stop point {}\n",
        fmt_f(c.length_m, 2),
        fmt_f(c.width_m, 2),
        fmt_f(c.belt_height_m, 3),
        fmt_f(c.speed_m_s, 2),
        p3(&c.stop_point_world())
    );
    let p = &cell.producer;
    s += &format!(
        "  producer  {} every {} s, ≤{} of a colour in a row, cube {} mm, {} kg\n",
        p.colors
            .iter()
            .map(|c| c.name())
            .collect::<Vec<_>>()
            .join("/"),
        fmt_f(p.interval_s, 2),
        p.max_same_in_row,
        fmt_f(p.cube_size_m * 1000.0, 0),
        fmt_f(p.cube_mass_kg, 3)
    );
    let cam = &cell.camera;
    let cp = nalgebra::Point3::from(cam.world_from_camera.translation.vector);
    s += &format!(
        "  camera    {}×{} px, hfov {}°, at {}\n",
        cam.width_px,
        cam.height_px,
        fmt_f(cam.hfov_rad.to_degrees(), 1),
        p3(&cp)
    );
    for b in &cell.bins {
        s += &format!(
            "  bin       `{}` ({}), drop point {}\n",
            b.id,
            b.color.name(),
            p3(&b.drop_point_world())
        );
    }
    s += &format!("  obstacles {}\n", cell.obstacles.len());
    let pick = cell.pick_pose_world().translation.vector;
    s += &format!(
        "  targets   pick TCP ({}, {}, {}), approach +{} m, {} IK seed(s)\n",
        fmt_f(pick.x, 3),
        fmt_f(pick.y, 3),
        fmt_f(pick.z, 3),
        fmt_f(cell.targets.approach_height_m, 3),
        cell.targets.seeds.len()
    );
    s
}

fn summary_json(cell: &Cell) -> serde_json::Value {
    let pick = cell.pick_pose_world().translation.vector;
    serde_json::json!({
        "name": cell.name,
        "source": cell.source.as_ref().map(|p| p.display().to_string()),
        "valid": true,
        "robot": cell.robot.name(),
        "gripper": cell.tool.gripper.kind.name(),
        "pick_tcp_world_m": [pick.x, pick.y, pick.z],
        "bins": cell.bins.iter().map(|b| {
            let d = b.drop_point_world();
            serde_json::json!({"id": b.id, "color": b.color.name(), "drop_point_world_m": [d.x, d.y, d.z]})
        }).collect::<Vec<_>>(),
        "obstacles": cell.obstacles.iter().map(|o| o.id.clone()).collect::<Vec<_>>(),
        "seeds": cell.targets.seeds.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>(),
        "ik": crate::kinematics::ArmIk::new(&cell.robot).ok().map(|ik| ik.class().name()),
        "urdf": cell.robot.urdf().map(|a| serde_json::json!({
            "file": a.file.display().to_string(),
            "robot_name": a.robot_name,
            "base_link": a.base_link,
            "tip_link": a.tip_link,
            "joints": a.joint_names,
            "notes": a.notes,
        })),
    })
}
