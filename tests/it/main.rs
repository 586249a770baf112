//! flyby's integration tests, in one binary (each test binary would link
//! the crate again): the command line as a user runs it, the path solver
//! through the public API, and the checks against outside tools (which say
//! that they skip when the tool is missing). The fuzzer is its own target
//! (`cargo test --test fuzz`); heavy tables are `#[ignore]`d and run with
//! `cargo test --release -- --ignored`.

mod common;

mod bad_input;
mod batch;
mod cache_file;
mod cached_shading;
mod camera_projection;
mod chains;
mod check_roll;
mod cli;
mod dataset;
mod faults;
mod golden;
mod image_roll;
mod interchange;
mod path_cases;
mod path_properties;
mod preview;
mod readme;
mod report;
mod scene_file;
mod shading;
mod thesis_examples;
