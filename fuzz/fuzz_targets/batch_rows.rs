//! `cargo +nightly fuzz run batch_rows`: see fuzz/README.md. The body is
//! [`celldesign::fuzz::batch_rows`], which `cargo test` also runs over `fuzz/corpus/batch_rows/`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    celldesign::fuzz::batch_rows(data);
});
