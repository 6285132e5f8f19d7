//! The walkthrough viewer (`twopass view`): the paper's closing idea made
//! real, "the pre-computed diffuse component ... may be rendered at
//! interactive rates, enabling walk-throughs of static environments. When
//! the viewer lingers at a certain view, refinement of the shading of
//! visible surfaces by the postprocess may commence."
//!
//! The browser draws the baked solution (the glTF of [`crate::output::export`])
//! with WebGL 2; when the camera rests, the page asks `/refine` for the
//! full two-pass image of exactly that view and blends it in.
//!
//! The pieces live in the library, not the binary, so they are unit-tested
//! without a socket: `query` parses and validates `/refine`, `routes` maps
//! a URL onto the fixed table of what is served (traversal cannot name a
//! file: nothing is read from disk), `server` answers requests (one render
//! at a time, stale ones dropped) and runs the tiny_http worker pool. The
//! CLI (`cli/view.rs`) only loads or solves, bakes and binds.

pub mod query;
pub mod routes;
pub mod server;

pub use query::{parse_refine, RefineQuery, MAX_REFINE_SIDE};
pub use server::{serve, Viewer};
