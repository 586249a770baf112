//! The `flyby` command line.

mod cmd;
mod huge_pages;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Render camera fly-by frames of a 3D object along exact rotation-minimizing camera paths.
///
/// Exit codes: 0 success, 1 a check failed (check-roll, verify, compare), 2 bad input or any other error,
/// 3 check-roll of images inconclusive (an interval straddles a threshold, none is exceeded),
/// 130 or 143 a render stopped by SIGINT (Ctrl-C) or SIGTERM after finishing the frames in flight.
#[derive(Parser)]
#[command(name = "flyby", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render the frames of a scene into image files (PNG or EXR) with a manifest.
    Render(cmd::render::RenderArgs),
    /// Compute a scene's shading cache once for its whole sequence and write it to a file, for `render --cache FILE` on every shard of a farm.
    Bake(cmd::render::bake::BakeArgs),
    /// Write a commented scene file for a mesh that renders as it is: a level turntable (the default) or a fly-by, fitted to the mesh's size.
    New(cmd::new::NewArgs),
    /// Write the per-frame camera poses of a scene as CSV and JSON.
    Path(cmd::path::PathArgs),
    /// Export the camera path with the mesh and lights as glTF 2.0 (.glb, .gltf) and OpenUSD (.usda), for Blender, USD tools and three.js.
    Export(cmd::export::ExportArgs),
    /// Check a render's output folder: every frame present, decodable, with the right fingerprint; merge shard manifests.
    Verify(cmd::verify::VerifyArgs),
    /// Write one HTML page of a render (or of a scene, before it): the frame player, the camera path in 3D, the view through the camera, the roll checks and the render's facts.
    Report(cmd::report::ReportArgs),
    /// Make an animated GIF and a contact sheet of a rendered PNG sequence.
    Preview(cmd::preview::PreviewArgs),
    /// Draw SVG plots of a scene's path: the spin of the Euler–Rodrigues frame against the camera's, the horizon tilt, and a three-view drawing with frames.
    Plot(cmd::plot::PlotArgs),
    /// Check roll stability (spin about the view axis, horizon tilt, aim) of a scene, a pose file or rendered frames.
    CheckRoll(cmd::check_roll::CheckRollArgs),
    /// Measure BVH build, ray and frame throughput for 1 and 2 threads (release builds only make sense).
    Bench(cmd::bench::BenchArgs),
    /// Compare frames (PNG or EXR) with a reference render, file by file: RMSE, mean, 99th percentile, share over a tolerance in 8-bit levels, and NVIDIA FLIP; exit 1 over a threshold
    Compare(cmd::compare::CompareArgs),
}

#[global_allocator]
static ALLOCATOR: huge_pages::HugePages = huge_pages::HugePages;

fn main() -> ExitCode {
    // Rust ignores SIGPIPE, so a closed pipe (`flyby path S --csv - | head`)
    // would turn every later write into an error or a panic. The default
    // action ends the process quietly, as it does every Unix tool; a render
    // ended so keeps its finished frames, as after any kill. A file-size
    // limit (`ulimit -f`) is the opposite case: ignoring SIGXFSZ makes the
    // write that passes it fail like a full disk, with a message, instead
    // of killing the process.
    // SAFETY: called before any other thread exists; both are valid actions.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
    // FLYBY_SIMD=sse2 runs the baseline builds of the hot loops, so that a
    // test can check that the AVX2 builds give the same bits.
    if std::env::var_os("FLYBY_SIMD").is_some_and(|v| v == "sse2") {
        flyby::render::use_baseline_simd();
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(a) => cmd::render::run(a),
        Command::Bake(a) => cmd::render::bake::run(a),
        Command::New(a) => cmd::new::run(a),
        Command::Path(a) => cmd::path::run(a),
        Command::Export(a) => cmd::export::run(a),
        Command::Verify(a) => cmd::verify::run(a),
        Command::Report(a) => cmd::report::run(a),
        Command::Preview(a) => cmd::preview::run(a),
        Command::Plot(a) => cmd::plot::run(a),
        Command::CheckRoll(a) => cmd::check_roll::run(a),
        Command::Bench(a) => cmd::bench::run(a),
        Command::Compare(a) => cmd::compare::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
