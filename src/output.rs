//! What leaves the program besides images: a solution baked for other
//! programs ([`export`]) and the interactive walkthrough viewer ([`view`]).

pub mod annual;
pub mod export;
pub mod falsecolor;
pub mod lightmap;
pub mod view;
