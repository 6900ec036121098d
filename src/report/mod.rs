//! Output writers: STL meshes, PLY point clouds, plots, the simulation video, the HTML
//! verify report. CSV tables are written beside the data they hold, each with one
//! `#[derive(Serialize)]` row type and the `csv` crate: the reachability map's
//! ([`crate::workspace::ReachMap::csv`]), the joint sweep's
//! ([`crate::workspace::SweepCsv`]), and the `fk`, `ik` and `vision` rows in `cli/`. [`fmt_f`] formats the numbers of
//! every text report.

mod html;
pub mod labels;
mod plots;
mod ply;
mod stl;
mod video;

pub use crate::text::fmt_f;
pub use html::*;
pub(crate) use labels::Pending;
pub use labels::{LabelBox, PxRect};
pub use plots::*;
pub(crate) use plots::{PlotLabels, render_sized};
pub use ply::*;
pub use stl::*;
pub use video::*;
