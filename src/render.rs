//! The renderers of a view: the two-pass method's postprocess over a
//! solution ([`postprocess`]) and the reference path tracer it is compared
//! with ([`pathtrace`]).

pub mod pathtrace;
pub mod postprocess;
