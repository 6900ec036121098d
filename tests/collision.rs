//! Integration tests: collision.
