//! The whole cell: every section validated in order, and the checks across sections.

use std::collections::BTreeSet;

use crate::model::*;
use crate::spec::raw::*;

use super::validator::{POSITION_M, R, Validator};

impl Validator<'_> {
    pub(super) fn cell(&self, raw: RawCell) -> R<Cell> {
        let jerk = self.jerk(&raw.robot)?;
        let robot = self.robot(raw.robot)?;
        let tool = self.tool(raw.tool)?;
        let floor_z_m = match (raw.floor.enabled.unwrap_or(true), raw.floor.z) {
            (true, z) => Some(self.num("floor.z", z.unwrap_or(0.0), POSITION_M)?),
            (false, _) => None,
        };
        let conveyor = self.conveyor(raw.conveyor, floor_z_m.unwrap_or(0.0))?;
        let producer = self.producer(raw.producer, &conveyor)?;
        let camera = self.camera(raw.camera, &conveyor)?;
        let bins = self.bins(raw.bins)?;
        for (i, c) in producer.colors.iter().enumerate() {
            if !bins.iter().any(|b| b.color == *c) {
                return self.err(
                    &format!("producer.colors[{i}]"),
                    format!("colour `{}` is produced but no bin takes it", c.name()),
                    format!(
                        "colours that have a bin: {}",
                        bins.iter()
                            .map(|b| b.color.name())
                            .collect::<BTreeSet<_>>()
                            .into_iter()
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                );
            }
        }
        let obstacles = self.obstacles(raw.obstacles)?;
        let targets = self.targets(raw.targets, &robot, &bins)?;
        let vision = self.vision(raw.vision)?;
        let thresholds = self.thresholds(raw.thresholds)?;
        let sim = self.sim(raw.sim, &robot)?;
        let tolerance = self.tolerance(raw.tolerance, &bins, &obstacles)?;
        let faults = self.faults(raw.faults)?;
        let motion = self.motion(raw.motion, jerk)?;
        Ok(Cell {
            name: raw.name.unwrap_or_else(|| "unnamed cell".to_string()),
            source: None,
            robot,
            tool,
            floor_z_m,
            conveyor,
            producer,
            camera,
            bins,
            obstacles,
            targets,
            vision,
            thresholds,
            sim,
            tolerance,
            faults,
            motion,
        })
    }
}
