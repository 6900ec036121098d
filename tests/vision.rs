//! Integration tests: vision.
