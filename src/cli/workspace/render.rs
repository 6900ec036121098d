//! The summary of a `workspace` run, as text or JSON.

use std::io::Write;
use std::path::PathBuf;

use super::compare::CompareSummary;
use super::files::MeshSummary;
use super::{Mode, WorkspaceArgs};
use crate::cli::common::{TextOrJson, fmt_f};
use crate::workspace::{SweepCoverage, VoxelGrid};

/// What a `workspace` run computed and wrote.
pub(super) struct Summary {
    pub mode: Mode,
    pub compare: Option<CompareSummary>,
    pub ply: Option<(PathBuf, usize)>,
    pub coverage: Option<SweepCoverage>,
    pub orientation_text: String,
    pub tried: u64,
    pub kept: u64,
    pub orientations: usize,
    pub grid: VoxelGrid,
    pub voxels_reachable: usize,
    pub voxels_tool_down: Option<usize>,
    pub meshes: Vec<MeshSummary>,
    pub csv: Option<PathBuf>,
    pub plots: Vec<PathBuf>,
}

fn compare_lines(c: &CompareSummary) -> String {
    let mut out = format!("compare with {} (same grid):\n", c.other.display());
    out += "  class    voxels   volume m³   file\n";
    for (class, mesh) in &c.meshes {
        let n = c.counts[class.index()];
        out += &format!(
            "  {:<7} {:>7}   {:>9}   {}\n",
            class.label(),
            n,
            fmt_f(n as f64 * c.voxel_m3, 3),
            match mesh {
                Some(m) => format!(
                    "{} ({} triangles, {}, χ = {})",
                    m.path.display(),
                    m.triangles,
                    if m.watertight {
                        "watertight"
                    } else {
                        "NOT watertight"
                    },
                    m.euler
                ),
                None => "empty (STL without triangles)".to_string(),
            }
        );
    }
    out += "  target         index A   index B   change\n";
    let mut changed = 0;
    for (name, a, b) in &c.targets {
        let f = |x: &Option<f32>| x.map_or("n/a".to_string(), |v| fmt_f(f64::from(v), 2));
        let delta = match (a, b) {
            (Some(a), Some(b)) if a != b => {
                changed += 1;
                format!("{:+.2}", b - a)
            }
            (Some(_), Some(_)) => "=".to_string(),
            _ => {
                changed += 1;
                "n/a".to_string()
            }
        };
        out += &format!("  {:<14} {:>7}   {:>7}   {}\n", name, f(a), f(b), delta);
    }
    out += &format!(
        "  {changed} of {} targets changed; wrote {}\n",
        c.targets.len(),
        c.ply.display()
    );
    out
}

/// The gap lines of a sweep summary (text), with the warning when the sweep does not
/// cover its grid.
fn gap_lines(c: &SweepCoverage, voxel_m: f64) -> String {
    let g = &c.gaps;
    let half = 0.5 * voxel_m;
    let mut out = format!(
        "TCP gaps between neighbouring configurations: max {} m, mean {} m ({} segments)\n",
        fmt_f(g.max_before_m, 3),
        fmt_f(g.mean_before_m, 3),
        g.segments
    );
    match c.max_gap_m {
        Some(_) => {
            out += &format!(
                "densified: {} samples added ({} collision-checked), gaps now max {} m, mean {} m (< half a voxel, {} m)\n",
                g.samples_added,
                c.added_checked,
                fmt_f(g.max_after_m, 4),
                fmt_f(g.mean_after_m, 4),
                fmt_f(half, 4)
            );
        }
        None if g.max_before_m >= half => {
            out += &format!(
                "warning: the sweep does not cover the {} m grid: the largest TCP gap, {} m (joint {} at {}° steps), is more than half a voxel; a step of {}° on joint {} would close it, or drop --no-densify\n",
                fmt_f(voxel_m, 3),
                fmt_f(g.max_before_m, 3),
                g.worst_joint + 1,
                fmt_f(g.worst_step_rad.to_degrees(), 2),
                fmt_f(g.step_to_close_rad(half).to_degrees(), 2),
                g.worst_joint + 1
            );
        }
        None => {}
    }
    out
}

/// Prints the summary in `--format`.
pub(super) fn print_summary(
    args: &WorkspaceArgs,
    s: &Summary,
    elapsed_s: f64,
) -> anyhow::Result<()> {
    let mut stdout = std::io::stdout().lock();
    match args.format {
        TextOrJson::Json => {
            let v = summary_json(s, elapsed_s);
            writeln!(stdout, "{}", serde_json::to_string_pretty(&v)?)?;
        }
        TextOrJson::Text => write!(stdout, "{}", summary_text(args, s, elapsed_s))?,
    }
    Ok(())
}

/// The summary as JSON; what depends on the machine is under `timing`.
fn summary_json(s: &Summary, elapsed_s: f64) -> serde_json::Value {
    let voxel_m3 = s.grid.voxel_volume_m3();
    let volume_m3 = s.voxels_reachable as f64 * voxel_m3;
    let rate = s.tried as f64 / elapsed_s.max(1e-9);
    let mut v = serde_json::json!({
        "mode": match s.mode { Mode::Map => "map", Mode::Sweep => "sweep" },
        "grid": {"dims": s.grid.dims, "voxel_m": s.grid.voxel_m, "origin_m": [s.grid.origin_m.x, s.grid.origin_m.y, s.grid.origin_m.z]},
        "configurations_tried": s.tried,
        "configurations_kept": if s.mode == Mode::Sweep { Some(s.kept) } else { None },
        "gaps": s.coverage.as_ref().map(|c| serde_json::json!({
            "segments": c.gaps.segments,
            "max_before_m": c.gaps.max_before_m,
            "mean_before_m": c.gaps.mean_before_m,
            "max_after_m": c.gaps.max_after_m,
            "mean_after_m": c.gaps.mean_after_m,
            "densified": c.max_gap_m.is_some(),
            "samples_added": c.gaps.samples_added,
            "worst_joint": c.gaps.worst_joint + 1,
            "step_to_close_deg": c.gaps.step_to_close_rad(0.5 * s.grid.voxel_m).to_degrees(),
        })),
        "orientations_per_voxel": if s.mode == Mode::Map { Some(s.orientations) } else { None },
        "orientations": if s.mode == Mode::Map { Some(&s.orientation_text) } else { None },
        "voxels_reachable": s.voxels_reachable,
        "voxels_tool_down": s.voxels_tool_down,
        "reachable_volume_m3": volume_m3,
        "meshes": s.meshes.iter().map(|m| serde_json::json!({
            "path": m.path.display().to_string(), "triangles": m.triangles, "watertight": m.watertight,
            "euler_characteristic": m.euler, "volume_m3": m.volume_m3, "voxels_added_by_repair": m.voxels_added,
        })).collect::<Vec<_>>(),
        "compare": s.compare.as_ref().map(|c| serde_json::json!({
            "other": c.other.display().to_string(),
            "voxels": {"lost": c.counts[0], "kept": c.counts[1], "gained": c.counts[2]},
            "volume_m3": {"lost": c.counts[0] as f64 * c.voxel_m3, "kept": c.counts[1] as f64 * c.voxel_m3, "gained": c.counts[2] as f64 * c.voxel_m3},
            "targets": c.targets.iter().map(|(n, a, b)| serde_json::json!({"target": n, "index_a": a, "index_b": b})).collect::<Vec<_>>(),
            "ply": c.ply.display().to_string(),
        })),
        "ply": s.ply.as_ref().map(|(p, n)| serde_json::json!({"path": p.display().to_string(), "points": n})),
        "csv": s.csv.as_ref().map(|p| p.display().to_string()),
        "plots": s.plots.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        // Everything that depends on the machine or the thread schedule lives
        // here: the collision checks at densified samples skip voxels another
        // worker already marked, so their count changes with the thread count
        // (the marked voxels do not).
        "timing": {
            "wall_s": elapsed_s,
            "configurations_per_s": rate,
        },
    });
    if let Some(c) = &s.coverage {
        v["timing"]["added_collision_checks"] = c.added_checked.into();
    }
    v
}

/// The summary as text.
fn summary_text(args: &WorkspaceArgs, s: &Summary, elapsed_s: f64) -> String {
    let voxel_m3 = s.grid.voxel_volume_m3();
    let volume_m3 = s.voxels_reachable as f64 * voxel_m3;
    let rate = s.tried as f64 / elapsed_s.max(1e-9);
    let mut out = String::new();
    let d = s.grid.dims;
    match s.mode {
        Mode::Sweep => {
            out += &format!(
                "joint sweep: {} configurations checked, {} collision-free ({:.1} %)\n",
                s.tried,
                s.kept,
                100.0 * s.kept as f64 / s.tried.max(1) as f64
            );
            if let Some(c) = &s.coverage {
                out += &gap_lines(c, s.grid.voxel_m);
            }
        }
        Mode::Map => {
            out += &format!(
                "reachability map: {} orientations per voxel ({}), {} IK solutions collision-checked\n",
                s.orientations, s.orientation_text, s.tried
            );
        }
    }
    out += &format!(
        "grid: {}×{}×{} voxels of {} m\n",
        d[0],
        d[1],
        d[2],
        fmt_f(s.grid.voxel_m, 3)
    );
    out += &format!(
        "reachable: {} voxels, {} m³\n",
        s.voxels_reachable,
        fmt_f(volume_m3, 3)
    );
    if let Some(n) = s.voxels_tool_down {
        out += &format!(
            "tool-down reachable: {n} voxels, {} m³\n",
            fmt_f(n as f64 * voxel_m3, 3)
        );
    }
    for m in &s.meshes {
        out += &format!(
            "wrote {}: {} triangles, {}, χ = {}, {} m³{}\n",
            m.path.display(),
            m.triangles,
            if m.watertight {
                "watertight"
            } else {
                "NOT watertight"
            },
            m.euler,
            fmt_f(m.volume_m3, 3),
            if m.voxels_added > 0 {
                format!(" ({} voxels added for a manifold surface)", m.voxels_added)
            } else {
                String::new()
            }
        );
    }
    if let Some(c) = &s.compare {
        out += &compare_lines(c);
    }
    if let Some((p, n)) = &s.ply {
        out += &format!("wrote {}: {n} points\n", p.display());
    }
    if let Some(p) = &s.csv {
        out += &format!("wrote {}\n", p.display());
    }
    if !s.plots.is_empty() {
        out += &format!(
            "wrote {} plots into {}\n",
            s.plots.len(),
            args.plots
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default()
        );
    }
    out += &format!("time: {:.2} s, {:.0} configurations/s\n", elapsed_s, rate);
    out
}
