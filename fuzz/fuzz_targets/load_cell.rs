//! `cargo +nightly fuzz run load_cell`: see fuzz/README.md. The body is
//! [`celldesign::fuzz::load_cell`], which `cargo test` also runs over `fuzz/corpus/load_cell/`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    celldesign::fuzz::load_cell(data);
});
