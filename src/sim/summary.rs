//! The summary of several simulation runs (`simulate --runs`): per gripper the mean
//! throughput and success rate beside the seed project's published numbers, and the
//! text of one run and of the tables.

use serde::Serialize;

use crate::collision::depth_words;
use crate::model::GripperKind;
use crate::text::fmt_f;

use super::SimReport;

/// The seed project's published results for one gripper (its report's Tables 2–4, in docs/seed.md): five
/// runs each.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeedTable {
    /// Cubes per minute, per run.
    pub cubes_per_min: [f64; 5],
    /// Success rate per run (%).
    pub success_pct: [f64; 5],
}

impl SeedTable {
    /// The seed's table of `kind`.
    pub fn of(kind: GripperKind) -> Self {
        let (cubes_per_min, success_pct) = match kind {
            GripperKind::Vacuum => ([3.0, 3.0, 3.2, 3.2, 3.2], [100.0; 5]),
            GripperKind::Rg2 => ([0.8, 1.2, 1.4, 0.6, 1.2], [100.0, 100.0, 100.0, 75.0, 85.0]),
        };
        Self {
            cubes_per_min,
            success_pct,
        }
    }
}

/// One gripper's runs in a few numbers, beside the seed's.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GripperSummary {
    /// The gripper.
    pub gripper: GripperKind,
    /// How many runs.
    pub runs: usize,
    /// Mean over the runs (cubes/min; 0 without runs).
    pub mean_cubes_per_min: f64,
    /// Mean over the runs whose rate is defined (fraction); `None` when none is.
    pub mean_success_rate: Option<f64>,
    /// The seed project's mean (cubes/min).
    pub seed_mean_cubes_per_min: f64,
    /// The seed project's mean success rate (fraction).
    pub seed_mean_success_rate: f64,
}

impl GripperSummary {
    /// The summary of the runs in `reports` that used `gripper`.
    pub fn new(gripper: GripperKind, reports: &[&SimReport]) -> Self {
        let rs: Vec<&SimReport> = reports
            .iter()
            .copied()
            .filter(|r| r.gripper == gripper)
            .collect();
        let seed = SeedTable::of(gripper);
        // An empty sum of floats is −0.0: no runs give 0.
        let mean_cubes_per_min = if rs.is_empty() {
            0.0
        } else {
            rs.iter().map(|r| r.cubes_per_min).sum::<f64>() / rs.len() as f64
        };
        Self {
            gripper,
            runs: rs.len(),
            mean_cubes_per_min,
            mean_success_rate: mean_rate(&rs),
            seed_mean_cubes_per_min: seed.cubes_per_min.iter().sum::<f64>() / 5.0,
            seed_mean_success_rate: seed.success_pct.iter().sum::<f64>() / 500.0,
        }
    }
}

/// Wall-clock time of the whole campaign.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WallTiming {
    /// Seconds, all runs (in parallel).
    pub wall_s: f64,
}

/// The report of several runs (`simulate --runs --format json`): every run, the
/// per-gripper summary, the wall time.
#[derive(Debug, Serialize)]
pub struct RunsSummary<'a> {
    /// Every run's report, grouped by gripper in the order given, seeds ascending.
    pub runs: Vec<&'a SimReport>,
    /// One summary per gripper.
    pub summary: Vec<GripperSummary>,
    /// Wall-clock time.
    pub timing: WallTiming,
}

impl<'a> RunsSummary<'a> {
    /// The summary of `reports` for each of `grippers`; `wall_s` the campaign's wall time.
    pub fn new(reports: &[&'a SimReport], grippers: &[GripperKind], wall_s: f64) -> Self {
        Self {
            runs: reports.to_vec(),
            summary: grippers
                .iter()
                .map(|g| GripperSummary::new(*g, reports))
                .collect(),
            timing: WallTiming { wall_s },
        }
    }

    /// The seed's Tables 2–4 layout: per gripper, per run and mean, beside the seed's
    /// own; then the wall time.
    pub fn text(&self) -> String {
        let mut s = String::new();
        for g in &self.summary {
            let rs: Vec<&&SimReport> = self
                .runs
                .iter()
                .filter(|r| r.gripper == g.gripper)
                .collect();
            let seed = SeedTable::of(g.gripper);
            s += &format!("{} gripper\n", g.gripper.name());
            s += "  run  seed  cubes/min  success %  | seed project: cubes/min  success %\n";
            for (k, r) in rs.iter().enumerate() {
                let (a, b) = if k < 5 {
                    (
                        fmt_f(seed.cubes_per_min[k], 1),
                        fmt_f(seed.success_pct[k], 0),
                    )
                } else {
                    ("-".into(), "-".into())
                };
                s += &format!(
                    "  {:>3}  {:>4}  {:>9}  {:>9}  | {:>23}  {:>9}\n",
                    k + 1,
                    r.seed,
                    fmt_f(r.cubes_per_min, 2),
                    pct(r.success_rate),
                    a,
                    b
                );
            }
            s += &format!(
                "  mean        {:>9}  {:>9}  | {:>23}  {:>9}\n",
                fmt_f(g.mean_cubes_per_min, 2),
                pct(g.mean_success_rate),
                fmt_f(g.seed_mean_cubes_per_min, 2),
                fmt_f(100.0 * g.seed_mean_success_rate, 0),
            );
        }
        s += &format!("wall time {} s\n", fmt_f(self.timing.wall_s, 2));
        s
    }
}

impl SimReport {
    /// The run in words, one line per count and measure (`simulate`'s text output);
    /// `cell_name` heads it.
    pub fn text(&self, cell_name: &str) -> String {
        let r = self;
        let mut s = String::new();
        s += &format!(
            "simulation of `{}`, {} gripper, seed {}\n",
            cell_name,
            r.gripper.name(),
            r.seed
        );
        s += &format!("  produced          {}\n", r.produced);
        s += &format!("  picked            {}\n", r.picked);
        s += &format!("  sorted correctly  {}\n", r.sorted_correctly);
        s += &format!("  mis-sorted        {}\n", r.missorted);
        s += &format!("  dropped           {}\n", r.dropped);
        s += &format!("  still on belt     {}\n", r.on_belt);
        s += &format!("  in the gripper    {}\n", r.in_gripper);
        s += &format!("  in flight         {}\n", r.in_flight);
        s += &format!("  rejected          {}\n", r.rejected);
        s += &format!(
            "  accounted         {}\n",
            if r.accounted() { "yes" } else { "NO" }
        );
        s += &format!("  cubes per minute  {}\n", fmt_f(r.cubes_per_min, 2));
        s += &format!("  mean cycle        {} s\n", fmt_f(r.mean_cycle_s, 2));
        s += &format!(
            "  success rate      {}{}\n",
            pct(r.success_rate),
            if r.success_rate.is_some() { " %" } else { "" }
        );
        for b in &r.bins {
            s += &format!(
                "  bin {:<13} {} correct, {} wrong colour\n",
                b.bin, b.correct, b.wrong
            );
        }
        let f = &r.failures;
        s += &format!(
            "  failed attempts   detection {}, grasp {}, ik {}; given up {}\n",
            f.detection_attempts,
            f.grasp_attempts,
            f.ik_attempts,
            f.given_up.len()
        );
        r.incidents_text(&mut s);
        let g = &r.grasp_offsets;
        s += &format!(
            "  grasp offsets     {} grasps, rms {} mm, max {} mm, max yaw error {}°\n",
            g.n,
            fmt_f(1e3 * g.rms_m, 2),
            fmt_f(1e3 * g.max_m, 2),
            fmt_f(g.max_yaw_rad.to_degrees(), 1)
        );
        let t = &r.tracking;
        s += &format!(
            "  tracking error    joints rms {} mrad, max {} mrad; TCP rms {} mm, max {} mm, carrying {} mm, at grasp {} mm\n",
            fmt_f(1e3 * t.joint_rms_rad, 2),
            fmt_f(1e3 * t.joint_max_rad, 2),
            fmt_f(1e3 * t.tcp_rms_m, 2),
            fmt_f(1e3 * t.tcp_max_m, 2),
            fmt_f(1e3 * t.tcp_max_carrying_m, 2),
            fmt_f(1e3 * t.tcp_max_at_grasp_m, 2),
        );
        s += &format!(
            "  simulated time    {} s\n  wall time         {} s ({}× real time; contact checks {} s)\n",
            fmt_f(r.sim_time_s, 1),
            fmt_f(r.timing.wall_s, 3),
            fmt_f(r.timing.speedup, 0),
            fmt_f(r.timing.contact_check_s, 3)
        );
        s
    }

    /// [`Self::text`]'s contacts and incidents: the contact events (the first 10),
    /// accounting errors, uncertified motion, full bins and a stall.
    fn incidents_text(&self, s: &mut String) {
        let r = self;
        let c = &r.contacts;
        *s += &format!(
            "  contacts          {} (cell {} steps, self {} steps, other cubes {} steps, held part {} steps; deepest {} mm)\n",
            c.events_total,
            c.cell_steps,
            c.self_steps,
            c.cube_steps,
            c.part_steps,
            fmt_f(1e3 * c.max_depth_m, 1)
        );
        for e in c.events.iter().take(10) {
            *s += &format!(
                "    {:>8} s … {:>8} s  {} touches {} ({}, {} steps)\n",
                fmt_f(e.start_s, 2),
                fmt_f(e.end_s, 2),
                e.link,
                e.body,
                depth_words(e.max_depth_m),
                e.steps
            );
        }
        if c.events_total > 10 {
            *s += &format!("    … {} more\n", c.events_total - 10);
        }
        for e in r.accounting_errors.iter().take(10) {
            *s += &format!(
                "  ACCOUNTING ERROR  {} s: {}\n",
                fmt_f(e.time_s, 2),
                e.message
            );
        }
        for u in &r.uncertified_motion {
            *s += &format!("  UNCERTIFIED       {}: {}\n", u.what, u.why);
        }
        for f in &r.bins_filled {
            *s += &format!(
                "  BIN FULL          bin '{}' at {} s after {} parts: {}\n",
                f.bin,
                fmt_f(f.time_s, 1),
                f.parts,
                f.why
            );
        }
        if let Some(st) = &r.stall {
            *s += &format!(
                "  STALLED           at {} s, nothing progressed for {} s: {}\n",
                fmt_f(st.time_s, 1),
                fmt_f(st.idle_s, 1),
                st.waiting
            );
        }
    }
}

/// Mean of the defined success rates; `None` when no run has one.
fn mean_rate(rs: &[&SimReport]) -> Option<f64> {
    let v: Vec<f64> = rs.iter().filter_map(|r| r.success_rate).collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// A rate in per cent, or `n/a`.
fn pct(rate: Option<f64>) -> String {
    rate.map_or("n/a".to_string(), |r| fmt_f(100.0 * r, 1))
}
