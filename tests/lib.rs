//! Shared helpers for stride's cross-crate integration tests.
