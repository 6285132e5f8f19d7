//! The ground types every other module stands on: colour, geometry, the
//! error type, progress reporting and images.

pub mod color;
pub mod error;
pub mod image;
pub mod math;
pub mod progress;
