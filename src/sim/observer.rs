//! The certifying observer of the arm's geometry: at every physics step the project's
//! own [`CollisionModel`] is run on the *simulated* joint positions (not the commanded
//! ones), and the physics world's contacts between the arm or tool and the cubes are
//! read. Every touch of the arm or tool with the cell, of two non-adjacent links, or
//! with a cube other than the one being handled is a contact; consecutive steps of the
//! same pair are one [`ContactEvent`].
//!
//! Cost: one boolean query (about 1 µs for the default cell) per step; the full report
//! (every pair with its depth) only on steps where the boolean says "in collision".

use std::collections::BTreeMap;

use serde::Serialize;

use crate::collision::{CollisionModel, Scratch};
use crate::math::Joints;

/// At most this many contact events are kept in the report; the counters go on.
pub const MAX_CONTACT_EVENTS: usize = 200;

/// What the arm touched.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactKind {
    /// A robot link or the tool against a cell body (floor, conveyor, bin, camera,
    /// obstacle).
    Cell,
    /// Two non-adjacent robot links (or the tool and a link).
    SelfContact,
    /// The arm or the tool against a cube it is not handling.
    Cube,
    /// The part the gripper holds against a cell body (the belt it is lifted off left
    /// out).
    Part,
}

/// One contact: a pair touching over consecutive steps.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactEvent {
    /// What kind of pair.
    pub kind: ContactKind,
    /// Simulated time of the first step in contact (s).
    pub start_s: f64,
    /// Simulated time of the last step in contact (s).
    pub end_s: f64,
    /// The robot link or tool part (`forearm`, `gripper`, `suction cup`…).
    pub link: String,
    /// What it touched: a cell body id (`bin:red/wall+x`), a link name or `cube 17`.
    pub body: String,
    /// Deepest penetration over the event (m); 0 for a touch within the contact margin.
    pub max_depth_m: f64,
    /// Steps in contact.
    pub steps: u64,
}

/// The contacts of a run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Contacts {
    /// Steps in which some link or the tool touched the cell.
    pub cell_steps: u64,
    /// Steps in which two non-adjacent links touched.
    pub self_steps: u64,
    /// Steps in which the arm or tool touched a cube it was not handling.
    pub cube_steps: u64,
    /// Steps in which the part the gripper holds touched a cell body.
    pub part_steps: u64,
    /// Number of contact events (pairs touching over consecutive steps).
    pub events_total: usize,
    /// The first [`MAX_CONTACT_EVENTS`] events, in order of their start.
    pub events: Vec<ContactEvent>,
    /// Deepest penetration of any contact (m).
    pub max_depth_m: f64,
    /// Wall time spent in the observer's collision queries (s); varies between runs,
    /// so it is reported under `timing`, not here.
    #[serde(skip)]
    pub query_wall_s: f64,
}

impl Contacts {
    /// Total contact steps of any kind.
    pub fn any(&self) -> bool {
        self.events_total > 0
    }
}

type PairKey = (ContactKind, String, String);

/// The running observer.
pub struct ContactObserver {
    model: CollisionModel,
    scratch: Scratch,
    /// Open events by pair: index into `all`.
    open: BTreeMap<PairKey, usize>,
    /// Every event so far (kept whole while open; trimmed at the end).
    all: Vec<ContactEvent>,
    touched: Vec<PairKey>,
    out: Contacts,
}

impl ContactObserver {
    /// An observer for the cell's collision model.
    pub fn new(model: CollisionModel) -> Self {
        Self {
            model,
            scratch: Scratch::default(),
            open: BTreeMap::new(),
            all: Vec::new(),
            touched: Vec::new(),
            out: Contacts::default(),
        }
    }

    /// The collision model it checks with.
    pub fn model(&self) -> &CollisionModel {
        &self.model
    }

    /// Observes one step at time `t_s`: the simulated joints `q` (rad) against the
    /// cell and themselves, the arm–cube touches `cube_touches` (`(part, cube, depth
    /// m)`) minus those with the cube being handled, and the touches `held_touches`
    /// (`(body index, depth m)`) of the cube the gripper holds, `held`.
    pub fn observe(
        &mut self,
        t_s: f64,
        q: &Joints,
        cube_touches: &[(&'static str, usize, f64)],
        handled: Option<usize>,
        (held, held_touches): (Option<usize>, &[(usize, f64)]),
    ) {
        self.touched.clear();
        let wall = std::time::Instant::now();
        if self.model.in_collision(q, &mut self.scratch) {
            let r = self.model.report(q, &mut self.scratch);
            if !r.cell_contacts.is_empty() {
                self.out.cell_steps += 1;
            }
            if !r.self_contacts.is_empty() {
                self.out.self_steps += 1;
            }
            for c in &r.cell_contacts {
                let key = (
                    ContactKind::Cell,
                    c.link.name().to_string(),
                    self.model.bodies()[c.body].id.clone(),
                );
                self.touch(t_s, key, (-c.clearance_m).max(0.0));
            }
            for p in &r.self_contacts {
                let key = (
                    ContactKind::SelfContact,
                    p.a.name().to_string(),
                    p.b.name().to_string(),
                );
                self.touch(t_s, key, (-p.clearance_m).max(0.0));
            }
        }
        self.out.query_wall_s += wall.elapsed().as_secs_f64();
        let mut any_cube = false;
        for &(part, cube, depth_m) in cube_touches {
            if Some(cube) == handled {
                continue;
            }
            any_cube = true;
            self.touch(
                t_s,
                (ContactKind::Cube, part.to_string(), format!("cube {cube}")),
                depth_m,
            );
        }
        if any_cube {
            self.out.cube_steps += 1;
        }
        if let Some(cube) = held.filter(|_| !held_touches.is_empty()) {
            self.out.part_steps += 1;
            for &(body, depth_m) in held_touches {
                let key = (
                    ContactKind::Part,
                    format!("held cube {cube}"),
                    self.model.bodies()[body].id.clone(),
                );
                self.touch(t_s, key, depth_m);
            }
        }
        // Close the events whose pair no longer touches.
        let touched = &self.touched;
        self.open.retain(|k, _| touched.contains(k));
    }

    fn touch(&mut self, t_s: f64, key: PairKey, depth_m: f64) {
        self.out.max_depth_m = self.out.max_depth_m.max(depth_m);
        if let Some(&i) = self.open.get(&key) {
            let e = &mut self.all[i];
            e.end_s = t_s;
            e.steps += 1;
            e.max_depth_m = e.max_depth_m.max(depth_m);
        } else {
            self.all.push(ContactEvent {
                kind: key.0,
                start_s: t_s,
                end_s: t_s,
                link: key.1.clone(),
                body: key.2.clone(),
                max_depth_m: depth_m,
                steps: 1,
            });
            self.open.insert(key.clone(), self.all.len() - 1);
        }
        self.touched.push(key);
    }

    /// The contacts seen.
    pub fn finish(&mut self) -> Contacts {
        let mut out = std::mem::take(&mut self.out);
        let mut all = std::mem::take(&mut self.all);
        self.open.clear();
        out.events_total = all.len();
        all.truncate(MAX_CONTACT_EVENTS);
        out.events = all;
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::default_cell;

    #[test]
    fn a_configuration_in_the_floor_is_one_event_per_pair_and_step_counts() {
        let cell = default_cell();
        let model = CollisionModel::new(&cell).unwrap();
        let mut o = ContactObserver::new(model);
        let home = cell.targets.home;
        // Shoulder lift down by 90° from home: the arm lies along the floor plane and
        // the wrist sinks into it.
        let mut down = home;
        down[1] += std::f64::consts::FRAC_PI_2;
        let none = (None, &[][..]);
        o.observe(0.0, &home, &[], None, none);
        o.observe(0.1, &down, &[], None, none);
        o.observe(0.2, &down, &[("suction cup", 3, 0.002)], Some(3), none);
        o.observe(0.3, &home, &[("suction cup", 4, 0.001)], Some(3), none);
        // The held cube 3 on a rail for two steps: one event, named by the body.
        o.observe(0.4, &home, &[], Some(3), (Some(3), &[(2, 0.004)]));
        o.observe(0.5, &home, &[], Some(3), (Some(3), &[(2, 0.003)]));
        o.observe(0.6, &home, &[], Some(3), (Some(3), &[]));
        let c = o.finish();
        assert_eq!(c.cell_steps, 2, "{c:#?}");
        assert_eq!(c.cube_steps, 1);
        assert_eq!(c.part_steps, 2);
        let part: Vec<_> = c
            .events
            .iter()
            .filter(|e| e.kind == ContactKind::Part)
            .collect();
        assert_eq!(part.len(), 1, "{c:#?}");
        assert_eq!(part[0].link, "held cube 3");
        assert_eq!(part[0].body, o.model().bodies()[2].id);
        assert!(part[0].steps == 2 && (part[0].max_depth_m - 0.004).abs() < 1e-12);
        let floor: Vec<_> = c
            .events
            .iter()
            .filter(|e| e.kind == ContactKind::Cell && e.body == "floor")
            .collect();
        assert!(!floor.is_empty(), "{c:#?}");
        assert!(
            floor
                .iter()
                .all(|e| e.steps == 2 && e.start_s == 0.1 && e.end_s == 0.2)
        );
        assert!(c.max_depth_m > 0.0);
        let cube: Vec<_> = c
            .events
            .iter()
            .filter(|e| e.kind == ContactKind::Cube)
            .collect();
        assert_eq!(cube.len(), 1);
        assert_eq!(cube[0].body, "cube 4");
    }
}
