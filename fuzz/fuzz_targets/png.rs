//! `cargo +nightly fuzz run png`: see fuzz/README.md. The body is
//! [`celldesign::fuzz::png`], which `cargo test` also runs over `fuzz/corpus/png/`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    celldesign::fuzz::png(data);
});
