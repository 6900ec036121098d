//! `celldesign optimize CELL --out NEW.toml`: search placements of the chosen fixtures
//! for the shortest mean cycle with every static check passing, write the edited cell
//! file and a top view of both layouts; or `--evaluate CANDIDATES.jsonl` to score given
//! placements as JSON lines. See [`crate::optimize`].

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::Status;
use super::common::{
    TextOrJson, check_not_an_input, check_outputs, check_work, int_in, numbered_lines, write_atomic,
};
use super::verify::MAX_SAMPLES;
use crate::optimize::{
    Budget, Optimum, Placement, Problem, Region, Score, ToleranceGoal, Vary, optimize, top_view,
};
use crate::tolerance::{ToleranceOptions, ToleranceReport};

/// Arguments of `optimize`.
#[derive(Debug, clap::Args)]
pub struct OptimizeArgs {
    /// The cell file (TOML).
    pub cell: PathBuf,
    /// What may move, comma-separated: `bins` (x, y, yaw each), `robot` (base x, y,
    /// yaw), `camera` (x, y, with its mount).
    #[arg(long, default_value = "bins", value_name = "LIST")]
    pub vary: String,
    /// Floor region the moved fixtures must stay in, `x0,y0,x1,y1` (m). Default: the
    /// layout's bounding box grown by 0.5 m.
    #[arg(long, value_name = "X0,Y0,X1,Y1", allow_hyphen_values = true)]
    pub region: Option<String>,
    /// Where to write the optimised cell file (only the changed keys are edited).
    #[arg(long, value_name = "NEW.toml", required_unless_present = "evaluate")]
    pub out: Option<PathBuf>,
    /// The top view of both layouts (PNG). Default: `--out` with extension `.png`.
    #[arg(long, value_name = "FILE.png", conflicts_with = "evaluate")]
    pub plot: Option<PathBuf>,
    /// Nelder–Mead restarts (the first from the given layout).
    #[arg(long, default_value_t = 4, allow_negative_numbers = true,
          value_parser = int_in(1usize, 1000))]
    pub restarts: usize,
    /// Iterations per restart.
    #[arg(long, default_value_t = 120, allow_negative_numbers = true,
          value_parser = int_in(1u64, 100_000))]
    pub iterations: u64,
    /// Score the placements in this JSON-lines file instead of searching; print one
    /// JSON line per candidate.
    #[arg(long, value_name = "CANDIDATES.jsonl", conflicts_with = "out")]
    pub evaluate: Option<PathBuf>,
    /// Also require `thresholds.pass_probability_min` under installation errors of σ
    /// POS_M (m) per axis and ANGLE_DEG (°) of yaw per part, as `verify --tolerance`.
    #[arg(long, value_name = "POS_M,ANGLE_DEG", allow_hyphen_values = true)]
    pub tolerance: Option<String>,
    /// `--tolerance`: samples of the runs on the input and the final layout.
    #[arg(long, default_value_t = 1000, requires = "tolerance", allow_negative_numbers = true,
          value_parser = int_in(1u64, MAX_SAMPLES))]
    pub samples: u64,
    /// `--tolerance`: samples per candidate during the search (the run's first K, at
    /// most `--samples`).
    #[arg(long, default_value_t = 8, requires = "tolerance", value_name = "K",
          allow_negative_numbers = true, value_parser = int_in(1u64, MAX_SAMPLES))]
    pub search_samples: u64,
    /// `--tolerance`: the seed of the samples.
    #[arg(long, default_value_t = 1, requires = "tolerance", allow_negative_numbers = true,
          value_parser = int_in(0u64, u64::MAX))]
    pub seed: u64,
    /// Refuse to start when the run would take more than this many static
    /// verifications: candidates scored (about (restarts + 1) × (2 × iterations + the
    /// number of varied coordinates + 1), or the lines of `--evaluate`), each with
    /// `--search-samples` more under `--tolerance`, plus the two `--samples` runs. The
    /// default, 20000, is a few minutes on 2 cores; raise it for bigger searches.
    #[arg(long, default_value_t = MAX_WORK_DEFAULT, allow_negative_numbers = true,
          value_parser = int_in(1u64, u64::MAX))]
    pub max_work: u64,
    /// Output format of the search summary (text or json).
    #[arg(long, value_enum, default_value_t = TextOrJson::Text)]
    pub format: TextOrJson,
}

fn parse_vary(s: &str) -> anyhow::Result<Vec<Vary>> {
    s.split(',')
        .map(str::trim)
        .filter(|x| !x.is_empty())
        .map(|x| {
            Vary::from_name(x).with_context(|| {
                format!(
                    "--vary: unknown fixture `{x}`; allowed: bins, robot, camera (comma-separated)"
                )
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()
        .and_then(|v| {
            if v.is_empty() {
                bail!("--vary: give at least one of bins, robot, camera")
            }
            Ok(v)
        })
}

fn parse_region(s: &str) -> anyhow::Result<Region> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--region `{s}`: expected four numbers x0,y0,x1,y1 (m)"))?;
    let [x0, y0, x1, y1] = v.as_slice() else {
        bail!(
            "--region `{s}`: expected four numbers x0,y0,x1,y1 (m), got {}",
            v.len()
        );
    };
    if !v.iter().all(|x| x.is_finite()) || x0 >= x1 || y0 >= y1 {
        bail!("--region `{s}`: x0 < x1 and y0 < y1 required (finite numbers, m)");
    }
    // The loader's world: every position within ±100 m.
    if v.iter().any(|x| x.abs() > 100.0) {
        bail!("--region `{s}`: every corner coordinate must be within -100 … 100 m");
    }
    Ok(Region {
        min_m: [*x0, *y0],
        max_m: [*x1, *y1],
    })
}

/// Default of `--max-work` (static verifications).
pub const MAX_WORK_DEFAULT: u64 = 20_000;

/// Static verifications per scored candidate: one, and the search samples under
/// `--tolerance`.
fn per_candidate(problem: &Problem) -> f64 {
    1.0 + problem
        .tolerance
        .as_ref()
        .map_or(0.0, |g| g.search_samples as f64)
}

/// One line of a candidates file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Candidate {
    id: Option<serde_json::Value>,
    /// bin id → `[x_m, y_m, yaw_deg]`.
    #[serde(default)]
    bins: std::collections::BTreeMap<String, [f64; 3]>,
    robot: Option<[f64; 3]>,
    camera: Option<[f64; 2]>,
}

/// One line of `--evaluate`'s output.
#[derive(Debug, Serialize)]
struct Scored<'a> {
    id: serde_json::Value,
    line: usize,
    placement: &'a Placement,
    #[serde(flatten)]
    score: &'a Score,
}

fn evaluate_file(args: &OptimizeArgs, problem: &Problem, path: &Path) -> anyhow::Result<Status> {
    let mut cands = Vec::new();
    for (n, line) in numbered_lines(path, "the candidates file")? {
        let k = n - 1;
        if line.trim().is_empty() {
            continue;
        }
        let c: Candidate = serde_json::from_str(&line).with_context(|| {
            format!(
                "`{}` line {}: expected {{\"id\": …, \"bins\": {{\"<id>\": [x, y, yaw_deg]}}, \"robot\": [x, y, yaw_deg], \"camera\": [x, y]}}",
                path.display(),
                k + 1
            )
        })?;
        let mut p = Placement::of(&problem.cell, &[]);
        for (id, v) in &c.bins {
            if !problem.cell.bins.iter().any(|b| &b.id == id) {
                bail!(
                    "`{}` line {}: no bin `{id}` in `{}`",
                    path.display(),
                    k + 1,
                    args.cell.display()
                );
            }
            p.bins.push((id.clone(), *v));
        }
        p.robot = c.robot;
        p.camera = c.camera;
        cands.push((k + 1, c.id.unwrap_or(serde_json::Value::from(k + 1)), p));
    }
    check_work(
        cands.len() as f64 * per_candidate(problem),
        args.max_work,
        &format!(
            "--evaluate `{}`: {} candidates",
            path.display(),
            cands.len()
        ),
        "static verifications",
        "--max-work",
    )?;
    let scores: Vec<Score> = cands.par_iter().map(|(_, _, p)| problem.score(p)).collect();
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for ((line, id, p), s) in cands.iter().zip(&scores) {
        let row = Scored {
            id: id.clone(),
            line: *line,
            placement: p,
            score: s,
        };
        writeln!(out, "{}", serde_json::to_string(&row)?)?;
    }
    out.flush()?;
    Ok(Status::Ok)
}

fn fmt_opt(v: Option<f64>, scale: f64, unit: &str, digits: usize) -> String {
    v.map_or_else(|| "—".into(), |x| format!("{:.*}{unit}", digits, x * scale))
}

fn table(
    problem: &Problem,
    before: &Score,
    after: &Score,
    p: &Placement,
    tol: Option<(&ToleranceReport, Option<&ToleranceReport>)>,
) -> String {
    let mut s = String::new();
    let row = |s: &mut String, name: &str, a: String, b: String| {
        *s += &format!("  {name:<14} {a:<26} {b}\n");
    };
    row(&mut s, "", "before".into(), "after".into());
    let start = &problem.start;
    for ((id, a), (_, b)) in start.bins.iter().zip(&p.bins) {
        row(
            &mut s,
            &format!("bin {id}"),
            format!("({:.3}, {:.3}) m {:.1}°", a[0], a[1], a[2]),
            format!("({:.3}, {:.3}) m {:.1}°", b[0], b[1], b[2]),
        );
    }
    if let (Some(a), Some(b)) = (start.robot, p.robot) {
        row(
            &mut s,
            "robot base",
            format!("({:.3}, {:.3}) m {:.1}°", a[0], a[1], a[2]),
            format!("({:.3}, {:.3}) m {:.1}°", b[0], b[1], b[2]),
        );
    }
    if let (Some(a), Some(b)) = (start.camera, p.camera) {
        row(
            &mut s,
            "camera",
            format!("({:.3}, {:.3}) m", a[0], a[1]),
            format!("({:.3}, {:.3}) m", b[0], b[1]),
        );
    }
    for (c, t) in &before.cycles_s {
        let t2 = after
            .cycles_s
            .iter()
            .find(|x| &x.0 == c)
            .map(|x| format!("{:.2} s", x.1))
            .unwrap_or_else(|| "—".into());
        row(&mut s, &format!("cycle {c}"), format!("{t:.2} s"), t2);
    }
    row(
        &mut s,
        "mean cycle",
        fmt_opt(before.mean_cycle_s, 1.0, " s", 2),
        fmt_opt(after.mean_cycle_s, 1.0, " s", 2),
    );
    let ratio = match (before.arm_bound_per_min, after.arm_bound_per_min) {
        (Some(a), Some(b)) if a > 0.0 => format!(" (×{:.2})", b / a),
        _ => String::new(),
    };
    row(
        &mut s,
        "arm bound",
        fmt_opt(before.arm_bound_per_min, 1.0, " cubes/min", 2),
        fmt_opt(after.arm_bound_per_min, 1.0, " cubes/min", 2) + &ratio,
    );
    row(
        &mut s,
        "reach slack",
        fmt_opt(before.worst.reach_slack_m, 1.0, " m", 3),
        fmt_opt(after.worst.reach_slack_m, 1.0, " m", 3),
    );
    row(
        &mut s,
        "clearance",
        fmt_opt(before.worst.clearance_m, 1.0, " m", 3),
        fmt_opt(after.worst.clearance_m, 1.0, " m", 3),
    );
    row(
        &mut s,
        "path clearance",
        fmt_opt(before.worst.path_clearance_m, 1.0, " m", 3),
        fmt_opt(after.worst.path_clearance_m, 1.0, " m", 3),
    );
    row(
        &mut s,
        "joint slack",
        fmt_opt(before.worst.joint_slack_rad, 1f64.to_degrees(), "°", 1),
        fmt_opt(after.worst.joint_slack_rad, 1f64.to_degrees(), "°", 1),
    );
    let verdict = |x: &Score| {
        if x.static_pass() {
            "PASS".to_string()
        } else {
            format!("FAIL ({} failing)", x.failures.len().max(1))
        }
    };
    row(&mut s, "static checks", verdict(before), verdict(after));
    if let Some((b, a)) = tol {
        let pp = |r: &ToleranceReport| {
            let t = &r.tolerance;
            format!(
                "{:.4} [{:.3}, {:.3}] {}",
                t.pass_probability,
                t.ci95[0],
                t.ci95[1],
                if r.outcome == crate::verify::Outcome::Pass {
                    "PASS"
                } else {
                    "FAIL"
                }
            )
        };
        row(
            &mut s,
            "pass prob.",
            pp(b),
            a.map_or_else(|| "— (not run)".into(), pp),
        );
    }
    s
}

/// Runs `optimize`.
pub fn run(args: &OptimizeArgs) -> anyhow::Result<Status> {
    let (problem, file) = problem_of(args)?;
    if let Some(c) = &args.evaluate {
        return evaluate_file(args, &problem, c);
    }
    let out = args.out.clone().context("--out NEW.toml is required")?;
    let plot = args
        .plot
        .clone()
        .unwrap_or_else(|| out.with_extension("png"));
    check_outputs(&[("--out", &out), ("--plot", &plot)])?;
    for (opt, p) in [("--out", &out), ("--plot", &plot)] {
        check_not_an_input(opt, p, &[&args.cell])?;
    }
    let budget = Budget {
        restarts: args.restarts,
        iterations: args.iterations,
    };
    check_search_work(args, &problem, budget)?;
    let t0 = Instant::now();
    let best = optimize(&problem, budget);
    let wall_s = t0.elapsed().as_secs_f64();
    let mut status = Status::Ok;
    let (new_text, new_cell) = problem.final_text(&best.placement)?;
    let verified = static_failures(&new_cell);
    let statically_ok = best.after.static_pass() && verified.is_empty();
    let tol = tolerance_before_after(&problem, &file, &new_cell, &out, statically_ok)?;
    let tol_ok = tol.as_ref().is_none_or(|(_, _, a)| {
        a.as_ref()
            .is_some_and(|a| a.outcome == crate::verify::Outcome::Pass)
    });
    if statically_ok && tol_ok {
        write_atomic(&out, new_text.as_bytes())?;
        let png = top_view(
            &problem.cell,
            &new_cell,
            &format!(
                "{}: before (grey outlines) and after (filled, in colour)",
                problem.cell.name
            ),
        )?;
        write_atomic(&plot, &png)?;
    } else {
        status = Status::Problems;
    }
    let found = Found {
        file,
        budget,
        best,
        wall_s,
        new_text,
        verified,
        statically_ok,
        tol,
        status,
        out,
        plot,
    };
    let mut stdout = std::io::stdout().lock();
    if args.format == TextOrJson::Json {
        print_json(&mut stdout, &problem, &found)?;
    } else {
        print_text(&mut stdout, &problem, &found)?;
    }
    Ok(status)
}

/// The tolerance goal, the input's report and, when the result passed the static
/// checks, the result's.
type ToleranceRuns<'a> = (&'a ToleranceGoal, ToleranceReport, Option<ToleranceReport>);

/// What a search found, and what it wrote.
struct Found<'a> {
    /// The cell file as given.
    file: String,
    budget: Budget,
    best: Optimum,
    wall_s: f64,
    /// The cell file with the best placement.
    new_text: String,
    /// The full verify's failures of the best layout.
    verified: Vec<String>,
    statically_ok: bool,
    tol: Option<ToleranceRuns<'a>>,
    status: Status,
    out: PathBuf,
    plot: PathBuf,
}

/// The problem of `args`: the cell file read, what varies within which region, and the
/// tolerance goal of `--tolerance`; with the file's name.
fn problem_of(args: &OptimizeArgs) -> anyhow::Result<(Problem, String)> {
    let vary = parse_vary(&args.vary)?;
    let region = args.region.as_deref().map(parse_region).transpose()?;
    let text = std::fs::read_to_string(&args.cell)
        .with_context(|| format!("cannot read `{}`", args.cell.display()))?;
    let file = args.cell.display().to_string();
    let dir = args.cell.parent().map(Path::to_path_buf);
    let goal = match &args.tolerance {
        Some(spec) => {
            let (position_m, angle_rad) = super::tolerance::parse_tolerance(spec)?;
            Some(ToleranceGoal {
                opts: ToleranceOptions {
                    position_m,
                    angle_rad,
                    samples: args.samples,
                    seed: args.seed,
                },
                search_samples: args.search_samples.min(args.samples),
            })
        }
        None => None,
    };
    let mut problem = Problem::new(&text, &file, dir.as_deref(), &vary, region)
        .with_context(|| format!("cannot optimise `{file}`"))?;
    if let Some(g) = goal {
        problem = problem
            .with_tolerance(g)
            .with_context(|| format!("cannot optimise `{file}`"))?;
    }
    Ok((problem, file))
}

/// Refuses a search whose static verifications exceed `--max-work`.
fn check_search_work(args: &OptimizeArgs, problem: &Problem, budget: Budget) -> anyhow::Result<()> {
    let dims = problem.start.to_vec().len() as f64;
    let candidates = (budget.restarts as f64 + 1.0) * (2.0 * budget.iterations as f64 + dims + 1.0);
    let full_runs = problem
        .tolerance
        .as_ref()
        .map_or(0.0, |g| 2.0 * g.opts.samples as f64);
    check_work(
        candidates * per_candidate(problem) + full_runs,
        args.max_work,
        &format!(
            "a search of --restarts {} × --iterations {}{}",
            budget.restarts,
            budget.iterations,
            problem
                .tolerance
                .as_ref()
                .map_or(String::new(), |g| format!(
                    " with --search-samples {} and --samples {}",
                    g.search_samples, g.opts.samples
                ))
        ),
        "static verifications",
        "--max-work",
    )?;
    Ok(())
}

/// The failure messages of a full static verify of `cell` (or why it could not run).
fn static_failures(cell: &crate::model::Cell) -> Vec<String> {
    crate::verify::evaluate(cell, false)
        .map(|ev| {
            ev.findings
                .iter()
                .filter(|f| f.outcome == crate::verify::Outcome::Fail)
                .map(|f| f.message.clone())
                .collect::<Vec<_>>()
        })
        .unwrap_or_else(|e| vec![e.to_string()])
}

/// The tolerance requirement on the full sample count: the input as given, and the
/// result as it would be written when it passes the static checks.
fn tolerance_before_after<'a>(
    problem: &'a Problem,
    file: &str,
    new_cell: &crate::model::Cell,
    out: &Path,
    statically_ok: bool,
) -> anyhow::Result<Option<ToleranceRuns<'a>>> {
    Ok(match &problem.tolerance {
        Some(g) => {
            let before = crate::tolerance::run(&problem.cell, file, &g.opts)
                .with_context(|| format!("cannot run the tolerance analysis of `{file}`"))?;
            let after = if statically_ok {
                let name = out.display().to_string();
                Some(
                    crate::tolerance::run(new_cell, &name, &g.opts).with_context(|| {
                        format!("cannot run the tolerance analysis of `{name}`")
                    })?,
                )
            } else {
                None
            };
            Some((g, before, after))
        }
        None => None,
    })
}

/// The result as JSON.
fn print_json(stdout: &mut impl Write, problem: &Problem, found: &Found) -> anyhow::Result<()> {
    let Found {
        file,
        best,
        wall_s,
        tol,
        status,
        out,
        ..
    } = found;
    let (wall_s, status) = (*wall_s, *status);
    let names: Vec<&str> = problem.vary.iter().map(|v| v.name()).collect();
    let r = &problem.region;
    let mut v = serde_json::json!({
        "schema": "celldesign.optimize/1",
        "cell": problem.cell.name,
        "source": file,
        "vary": names,
        "region_m": [r.min_m[0], r.min_m[1], r.max_m[0], r.max_m[1]],
        "evaluations": best.evaluations,
        // Like every report's: what depends on the machine sits in `timing`, so
        // the rest is the same bytes for any thread count.
        "timing": { "wall_s": wall_s },
        "before": { "placement": problem.start, "score": best.before },
        "after": { "placement": best.placement, "score": best.after },
        "written": (status == Status::Ok).then(|| out.display().to_string()),
    });
    if let Some((g, before, after)) = &tol {
        let run = |r: &ToleranceReport| {
            let t = &r.tolerance;
            serde_json::json!({
                "outcome": r.outcome,
                "samples": t.samples,
                "passed": t.passed,
                "pass_probability": t.pass_probability,
                "ci95": t.ci95,
            })
        };
        v["tolerance"] = serde_json::json!({
            "position_m": g.opts.position_m,
            "angle_deg": g.opts.angle_rad.to_degrees(),
            "seed": g.opts.seed,
            "samples": g.opts.samples,
            "search_samples": g.search_samples,
            "pass_probability_min": problem.cell.thresholds.pass_probability_min,
            "before": run(before),
            "after": after.as_ref().map(run),
        });
    }
    writeln!(stdout, "{}", serde_json::to_string_pretty(&v)?)?;
    Ok(())
}

/// The result as text.
fn print_text(stdout: &mut impl Write, problem: &Problem, found: &Found) -> anyhow::Result<()> {
    let Found {
        file,
        budget,
        best,
        wall_s,
        new_text,
        verified,
        statically_ok,
        tol,
        status,
        out,
        plot,
    } = found;
    let (wall_s, status, statically_ok) = (*wall_s, *status, *statically_ok);
    let names: Vec<&str> = problem.vary.iter().map(|v| v.name()).collect();
    let r = &problem.region;
    writeln!(
        stdout,
        "optimize {} ({file}): vary {}; region x [{:.2}, {:.2}] m, y [{:.2}, {:.2}] m",
        problem.cell.name,
        names.join(", "),
        r.min_m[0],
        r.max_m[0],
        r.min_m[1],
        r.max_m[1]
    )?;
    writeln!(
        stdout,
        "  search         Nelder–Mead from {} starts + a polish: {} candidates scored in {wall_s:.1} s",
        budget.restarts, best.evaluations
    )?;
    if let Some((g, _, _)) = &tol {
        writeln!(
            stdout,
            "  tolerance      σ {:.1} mm and {:.2}° per part, seed {}: {} samples per candidate in the search, {} for before and after; required P ≥ {:.3}",
            1e3 * g.opts.position_m,
            g.opts.angle_rad.to_degrees(),
            g.opts.seed,
            g.search_samples,
            g.opts.samples,
            problem.cell.thresholds.pass_probability_min
        )?;
    }
    let tol_rows = tol.as_ref().map(|(_, b, a)| (b, a.as_ref()));
    write!(
        stdout,
        "{}",
        table(
            problem,
            &best.before,
            &best.after,
            &best.placement,
            tol_rows
        )
    )?;
    if status == Status::Ok {
        let old: std::collections::HashSet<&str> = problem.text.lines().collect();
        let changed = new_text.lines().filter(|l| !old.contains(l)).count();
        writeln!(
            stdout,
            "  wrote          {} ({changed} lines changed), top view {}",
            out.display(),
            plot.display()
        )?;
    } else {
        match &tol {
            Some((_, _, Some(a))) if statically_ok => writeln!(
                stdout,
                "  result         the best layout passes every static check but its pass probability {:.4} on {} samples is below the required {:.3}; nothing written (more --search-samples make the search stricter)",
                a.tolerance.pass_probability, a.tolerance.samples, a.tolerance.pass_probability_min
            )?,
            _ => writeln!(
                stdout,
                "  result         no layout found where every static check passes; nothing written"
            )?,
        }
        for f in best.after.failures.iter().chain(verified.iter()).take(6) {
            writeln!(stdout, "    {f}")?;
        }
    }
    Ok(())
}
