//! Raw TOML → validated [`Cell`]: every number checked, every default documented.

//!
//! One file per section of the cell file, each an `impl Validator` method that turns
//! the raw section ([`super::raw`]) into its model type; [`validator`] holds the
//! shared number, angle, colour and id checks, [`spans`] locates a key in the file.

mod bins;
mod camera;
mod cell;
mod conveyor;
mod faults;
mod motion;
mod obstacles;
mod producer;
mod robot;
mod sim;
mod spans;
mod targets;
mod thresholds;
mod tolerance;
mod tool;
mod validator;
mod vision;

use std::path::Path;

use toml::de::DeTable;

use super::error::{CellError, line_col};
use super::raw::*;
use crate::model::*;

pub use targets::{DEFAULT_HOME_RAD, TOOL_DOWN_ZYX_RAD};
pub use vision::DEFAULT_HSV;

use spans::{Spans, structure_error, syntax_error};
use validator::Validator;

/// The built-in default cell (the seed's layout), embedded in the binary.
pub const DEFAULT_CELL_TOML: &str = include_str!("../../../cells/default.toml");

/// Name used for the embedded default cell in messages.
pub const DEFAULT_CELL_NAME: &str = "<built-in default cell>";

/// The built-in default cell.
///
/// # Panics
/// Never in a released binary: the embedded file is checked by the test suite.
pub fn default_cell() -> Cell {
    parse_cell(DEFAULT_CELL_TOML, DEFAULT_CELL_NAME, None)
        .unwrap_or_else(|e| panic!("the embedded default cell is invalid: {e}"))
}

/// Reads and validates a cell file. Mesh paths are relative to the file's directory.
/// A cell with `[robot] urdf` needs a URDF reader: [`load_cell_file_with`].
pub fn load_cell_file(path: &Path) -> Result<Cell, CellError> {
    load_cell_file_with(path, None)
}

/// [`load_cell_file`] with the reader for `[robot] urdf`.
pub fn load_cell_file_with(path: &Path, urdf: Option<UrdfLoader<'_>>) -> Result<Cell, CellError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| CellError::Io {
        file: file.clone(),
        source,
    })?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut cell = parse_cell_bytes_with(&bytes, &file, Some(&dir), urdf)?;
    cell.source = Some(path.to_path_buf());
    Ok(cell)
}

/// Like [`parse_cell`], for raw bytes: text that is not UTF-8 is a syntax error at the
/// line and column of the first bad byte.
pub fn parse_cell_bytes(bytes: &[u8], file: &str, dir: Option<&Path>) -> Result<Cell, CellError> {
    parse_cell_bytes_with(bytes, file, dir, None)
}

/// [`parse_cell_bytes`] with the reader for `[robot] urdf`.
pub fn parse_cell_bytes_with(
    bytes: &[u8],
    file: &str,
    dir: Option<&Path>,
    urdf: Option<UrdfLoader<'_>>,
) -> Result<Cell, CellError> {
    match std::str::from_utf8(bytes) {
        Ok(text) => parse_cell_with(text, file, dir, urdf),
        Err(e) => {
            let good = e.valid_up_to();
            // The prefix up to `good` is valid UTF-8 by definition.
            let before = std::str::from_utf8(&bytes[..good]).unwrap_or("");
            let (line, column) = line_col(before, good);
            Err(CellError::Syntax {
                file: file.to_string(),
                line,
                column,
                message: format!(
                    "invalid UTF-8 (byte 0x{:02x}); a cell file must be UTF-8 text",
                    bytes[good]
                ),
            })
        }
    }
}

/// Parses and validates cell TOML text. `file` names it in errors; `dir` is where
/// relative mesh paths start (`None`: the current directory).
pub fn parse_cell(text: &str, file: &str, dir: Option<&Path>) -> Result<Cell, CellError> {
    parse_cell_with(text, file, dir, None)
}

/// [`parse_cell`] with the reader for `[robot] urdf`.
pub fn parse_cell_with(
    text: &str,
    file: &str,
    dir: Option<&Path>,
    urdf: Option<UrdfLoader<'_>>,
) -> Result<Cell, CellError> {
    let root = DeTable::parse(text).map_err(|e| syntax_error(text, file, &e))?;
    let spans = Spans {
        text,
        root: root.clone(),
    };
    let de = toml::de::Deserializer::from(root);
    let raw: RawCell = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        structure_error(&spans, file, &path, &inner)
    })?;
    let v = Validator {
        file: file.to_string(),
        spans,
        dir: dir.map(Path::to_path_buf).unwrap_or_default(),
        urdf,
    };
    v.cell(raw)
}
