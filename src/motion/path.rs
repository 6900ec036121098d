//! (work in progress: see the module list in `crate::motion`)
