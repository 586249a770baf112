//! `flyby plot SCENE`: SVG plots of the camera path.

use super::{ensure_writable_dir, load_scene};
use flyby::output::write_bytes_atomically;
use flyby::plot::{spin_svg, three_view_svg, tilt_svg};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct PlotArgs {
    /// The scene file (TOML).
    scene: PathBuf,
    #[command(flatten)]
    overrides: super::SceneOverrides,
    /// Where to write spin.svg, tilt.svg and path.svg (default: the scene's output.directory).
    #[arg(long, short)]
    output: Option<PathBuf>,
}

pub fn run(args: PlotArgs) -> anyhow::Result<ExitCode> {
    let (scene, path) = load_scene(&args.scene, &args.overrides.list()?)?;
    let dir = args.output.unwrap_or_else(|| scene.output.directory.clone());
    ensure_writable_dir(&dir, "plot folder")?;
    for (name, svg) in [
        ("spin.svg", spin_svg(&path)),
        ("tilt.svg", tilt_svg(&path)),
        ("path.svg", three_view_svg(&path)),
    ] {
        let target = dir.join(name);
        write_bytes_atomically(&target, svg.as_bytes())?;
        eprintln!("wrote {}", target.display());
    }
    Ok(ExitCode::SUCCESS)
}
