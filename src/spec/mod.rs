//! The cell file: serde structs mirroring the TOML, and the loader that validates them
//! into a [`crate::model::Cell`]. See docs/cell-file.md, the cell-file reference.

mod error;
mod load;
mod raw;
mod schema;

pub use error::{CellError, InvalidKey};
pub use load::*;
pub use schema::{cell_schema, cell_schema_json};
