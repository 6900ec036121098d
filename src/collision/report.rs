//! What a full collision query returns.

use super::robot_links::LinkId;

/// A robot link and a cell body with their clearance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellPair {
    /// The robot link.
    pub link: LinkId,
    /// Index of the body in [`super::CollisionModel::bodies`].
    pub body: usize,
    /// Clearance (m): positive = gap, ≤ 0 = in collision (negative values are
    /// penetration depths).
    pub clearance_m: f64,
}

/// Two non-adjacent robot links with their clearance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkPair {
    /// The earlier link in kinematic order.
    pub a: LinkId,
    /// The later link.
    pub b: LinkId,
    /// Clearance (m): positive = gap, ≤ 0 = in collision.
    pub clearance_m: f64,
}

/// The full result for one configuration.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CollisionReport {
    /// `true` when any robot–cell or non-adjacent link–link pair has clearance ≤ 0.
    pub in_collision: bool,
    /// Every robot–cell pair in collision, in (link, body) order.
    pub cell_contacts: Vec<CellPair>,
    /// Every non-adjacent link pair in collision, in (a, b) order.
    pub self_contacts: Vec<LinkPair>,
    /// The smallest clearance between a moving link and any cell body, `None` for a
    /// cell with no bodies. The base column is static and reported once by
    /// [`super::CollisionModel::base_clearance`], not here.
    pub min_clearance: Option<CellPair>,
    /// The smallest clearance between two non-adjacent links.
    pub min_self_clearance: Option<LinkPair>,
}

impl CollisionReport {
    /// Whether a given link touches any body of the given tag (`"floor"`, `"bin:red"`…).
    pub fn hits(&self, model: &super::CollisionModel, link: LinkId, tag: &str) -> bool {
        self.cell_contacts
            .iter()
            .any(|c| c.link == link && model.bodies()[c.body].kind.tag() == tag)
    }

    /// Whether the two links collide with each other (either order).
    pub fn self_hits(&self, a: LinkId, b: LinkId) -> bool {
        self.self_contacts
            .iter()
            .any(|p| (p.a == a && p.b == b) || (p.a == b && p.b == a))
    }
}

/// A penetration depth in words: `touching` under half a millimetre, else in mm.
pub fn depth_words(depth_m: f64) -> String {
    let mm = 1e3 * depth_m.abs();
    if mm < 0.5 {
        "touching".into()
    } else if mm < 10.0 {
        format!("{mm:.1} mm deep")
    } else {
        format!("{mm:.0} mm deep")
    }
}
