//! The renderers of a view: the two-pass method's postprocess over a
//! solution ([`postprocess`]) and the reference path tracer it is compared
//! with ([`pathtrace`]); [`direct`], the direct light at a point by shadow
//! rays that the postprocess adds to the solution per pixel.

pub mod direct;
pub mod pathtrace;
pub mod postprocess;
