//! Feature unification between the root and the Python workspaces: see
//! this crate's `Cargo.toml`. It has no items.
