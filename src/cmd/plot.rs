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
    let name = scene
        .file
        .file_stem()
        .map_or_else(|| "scene".into(), |s| s.to_string_lossy().into_owned());
    let ts: Vec<f64> = flyby::poses::frame_poses(&scene, &path).iter().map(|p| p.t).collect();
    for (file, svg) in [
        ("spin.svg", spin_svg(&name, &path, &ts)),
        ("tilt.svg", tilt_svg(&name, &path, &ts)),
        ("path.svg", three_view_svg(&name, &path)),
    ] {
        let target = dir.join(file);
        write_bytes_atomically(&target, svg.as_bytes())?;
        eprintln!("wrote {}", target.display());
    }
    Ok(ExitCode::SUCCESS)
}
