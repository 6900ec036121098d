//! Fuzz-target bodies: the loader, the batch-row reader and the PNG reader on arbitrary
//! bytes. `fuzz/fuzz_targets/*.rs` (cargo-fuzz, nightly) call these; so does a stable
//! test over the checked-in corpus in `fuzz/corpus/`, so they run in `cargo test`.
//!
//! Each body panics exactly when an invariant the program promises is broken: any
//! panic inside, an error without a location, a NaN that got through.

use crate::cli::rows::{check_rotation, parse_line};
use crate::spec::{CellError, parse_cell_bytes};

/// Cell files: the loader never panics, and every error is located — a syntax error
/// at a line and column, an invalid key by its key path (and line:column when the key
/// or a table above it is in the file).
pub fn load_cell(data: &[u8]) {
    match parse_cell_bytes(data, "fuzz.toml", None) {
        Ok(cell) => {
            // A valid cell is physically bounded: no position beyond ±100 m.
            let p = cell.robot.world_from_base.translation.vector;
            assert!(p.iter().all(|c| c.is_finite() && c.abs() <= 100.0));
        }
        Err(CellError::Syntax { line, column, .. }) => assert!(line >= 1 && column >= 1),
        Err(CellError::Invalid(k)) => {
            assert!(!k.key.is_empty(), "an invalid-key error without a key: {k}");
            assert!(!k.message.is_empty(), "{k}");
        }
        Err(CellError::Io { .. }) => unreachable!("no file is read"),
    }
}

/// Batch rows (`fk --batch`, `ik --batch`): no panic; a row is either refused with a
/// location or every value is finite, and a 12-value pose row with a valid rotation
/// really is orthonormal.
pub fn batch_rows(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for widths in [&[6usize, 18][..], &[12, 18][..]] {
        for (i, line) in text.split_inclusive('\n').enumerate() {
            match parse_line(i + 1, line, widths) {
                Ok(Some(v)) => {
                    assert!(widths.contains(&v.len()));
                    assert!(v.iter().all(|x| x.is_finite()));
                    if v.len() == 12 {
                        let row: [f64; 12] = std::array::from_fn(|k| v[k]);
                        if check_rotation(&row).is_ok() {
                            let det = row[0] * (row[5] * row[10] - row[6] * row[9])
                                - row[1] * (row[4] * row[10] - row[6] * row[8])
                                + row[2] * (row[4] * row[9] - row[5] * row[8]);
                            assert!((det - 1.0).abs() < 1e-5, "det {det}");
                        }
                    }
                }
                Ok(None) => {}
                Err(e) => assert!(e.line == i + 1 && e.column >= 1, "{e}"),
            }
        }
    }
}

/// PNG images (`vision`): decoding and detection never panic, and memory is bounded
/// (a header claiming 100000×100000 px is refused, not allocated).
pub fn png(data: &[u8]) {
    let mut reader =
        image::ImageReader::with_format(std::io::Cursor::new(data), image::ImageFormat::Png);
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(64 << 20);
    limits.max_image_width = Some(8192);
    limits.max_image_height = Some(8192);
    reader.limits(limits);
    let Ok(img) = reader.decode() else {
        return;
    };
    let rgb = img.to_rgb8();
    let cell = crate::spec::default_cell();
    let config = crate::vision::DetectorConfig::from_params(&cell.vision, 700.0);
    let Ok(mut detector) = crate::vision::Detector::new(config) else {
        panic!("the default cell's detector must build");
    };
    if let Ok(found) = detector.detect(&rgb, &[]) {
        for d in found {
            assert!(d.centroid_px.iter().all(|c| c.is_finite()));
            assert!(d.area_px.is_finite() && d.area_px > 0.0);
        }
    }
}
