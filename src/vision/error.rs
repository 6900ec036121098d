//! Errors of the vision module: inputs that cannot be computed with. "No cube found"
//! is not an error but an empty detection list.

/// Why a vision computation could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VisionError {
    /// The image or camera has a zero dimension.
    #[error("image size {width_px}×{height_px} px: both sides must be at least 1 px")]
    BadImageSize {
        /// Width (px).
        width_px: u32,
        /// Height (px).
        height_px: u32,
    },
    /// The horizontal field of view is outside (0, π).
    #[error("horizontal field of view {hfov_rad} rad: must be in (0, π)")]
    BadFov {
        /// The value given (rad).
        hfov_rad: f64,
    },
    /// A render option is out of range.
    #[error("render option `{name}` = {value}: allowed {allowed}")]
    BadRenderOption {
        /// Option name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A detector setting is out of range.
    #[error("detector setting `{name}` = {value}: allowed {allowed}")]
    BadDetectorConfig {
        /// Setting name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A scene item has no shape to draw (e.g. a mesh obstacle parry cannot index),
    /// so a frame rendered without it would be wrong.
    #[error("scene item `{name}` cannot be rendered: {reason}")]
    UnrenderableItem {
        /// The item's name (the obstacle id for cell obstacles).
        name: String,
        /// Why its shape could not be built.
        reason: String,
    },
    /// The cube's top-face plane is not in front of the camera, so pixels cannot be
    /// mapped to the belt.
    #[error("the belt plane (cube top face at {top_z_m} m) is not in front of the camera")]
    PlaneNotVisible {
        /// World z of the top-face plane at the pick point (m).
        top_z_m: f64,
    },
}
