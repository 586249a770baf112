//! Camera paths: P-curve segments, end orientations, distance and timing.
mod segment;
pub use segment::{Segment, SegmentError};
pub(crate) use segment::{golden_section_min, minimize_on_unit_interval};
