//! The part producer: colour sequence with a run-length cap, random lateral position and
//! yaw, seeded and deterministic.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::model::{PartColor, Producer};

/// One cube to drop: its colour and where on the belt.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drop {
    /// Colour.
    pub color: PartColor,
    /// Lateral offset from the belt centre line, conveyor y (m).
    pub lateral_m: f64,
    /// Yaw about the belt normal, relative to the conveyor frame (rad).
    pub yaw_rad: f64,
}

/// Draws the producer's cubes: colours uniform among those that do not exceed
/// `max_same_in_row` in a row, lateral offset and yaw uniform within the spreads.
#[derive(Clone, Debug)]
pub struct PartSequence {
    rng: ChaCha8Rng,
    colors: Vec<PartColor>,
    max_same_in_row: u32,
    lateral_spread_m: f64,
    yaw_spread_rad: f64,
    last: Option<PartColor>,
    run: u32,
}

impl PartSequence {
    /// A sequence for the producer, seeded.
    pub fn new(producer: &Producer, seed: u64) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            colors: producer.colors.clone(),
            max_same_in_row: producer.max_same_in_row,
            lateral_spread_m: producer.lateral_spread_m,
            yaw_spread_rad: producer.yaw_spread_rad,
            last: None,
            run: 0,
        }
    }

    /// The next cube.
    pub fn next_drop(&mut self) -> Drop {
        let allowed: Vec<PartColor> = self
            .colors
            .iter()
            .copied()
            .filter(|c| Some(*c) != self.last || self.run < self.max_same_in_row)
            .collect();
        let color = allowed[self.rng.random_range(0..allowed.len())];
        if Some(color) == self.last {
            self.run += 1;
        } else {
            self.last = Some(color);
            self.run = 1;
        }
        let u = |rng: &mut ChaCha8Rng, spread: f64| {
            if spread > 0.0 {
                rng.random_range(-spread..=spread)
            } else {
                0.0
            }
        };
        let lateral_m = u(&mut self.rng, self.lateral_spread_m);
        let yaw_rad = u(&mut self.rng, self.yaw_spread_rad);
        Drop {
            color,
            lateral_m,
            yaw_rad,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::default_cell;

    #[test]
    fn never_more_than_the_cap_in_a_row_and_every_colour_appears() {
        let cell = default_cell();
        let mut seq = PartSequence::new(&cell.producer, 7);
        let drops: Vec<Drop> = (0..3000).map(|_| seq.next_drop()).collect();
        let mut run = 1;
        for w in drops.windows(2) {
            run = if w[0].color == w[1].color { run + 1 } else { 1 };
            assert!(run <= cell.producer.max_same_in_row);
        }
        for c in PartColor::ALL {
            let n = drops.iter().filter(|d| d.color == c).count();
            assert!(n > 800, "{c:?}: {n}");
        }
        assert!(
            drops
                .iter()
                .all(|d| d.lateral_m.abs() <= cell.producer.lateral_spread_m)
        );
        assert!(
            drops
                .iter()
                .all(|d| d.yaw_rad.abs() <= cell.producer.yaw_spread_rad)
        );
        let again: Vec<Drop> = {
            let mut s = PartSequence::new(&cell.producer, 7);
            (0..3000).map(|_| s.next_drop()).collect()
        };
        assert_eq!(drops, again);
    }
}
