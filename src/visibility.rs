//! Visibility, the two ways to answer "what does this point see": rays cast
//! through a bounding-volume hierarchy ([`accel`]) and polygons drawn into
//! an item buffer ([`raster`]).

pub mod accel;
pub mod raster;
