//! Synthetic camera and the colour-cube detector.
