//! flyby: placeholder
pub mod math;
pub mod path;
