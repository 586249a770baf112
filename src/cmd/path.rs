//! `flyby path SCENE`: export the per-frame camera poses.

use super::write_named;
use super::{ensure_parent, load_mesh, load_scene};
use flyby::poses::{PoseDocument, frame_samples_of, write_csv};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct PathArgs {
    /// The scene file (TOML).
    scene: PathBuf,
    #[command(flatten)]
    overrides: super::SceneOverrides,
    /// Write the CSV here ("-" for standard output). Default: poses.csv in the output directory.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Write the JSON here ("-" for standard output). Default: poses.json in the output directory.
    #[arg(long)]
    json: Option<PathBuf>,
    /// The output directory for the default file names (default: the scene's output.directory).
    #[arg(long, short)]
    output: Option<PathBuf>,
}

pub fn run(args: PathArgs) -> anyhow::Result<ExitCode> {
    let (scene, path) = load_scene(&args.scene, &args.overrides.list()?)?;
    // The mesh places the poses and tells where the path would surprise.
    let (mesh, placement) = load_mesh(&scene)?;
    let samples = frame_samples_of(&scene, &path, 0..scene.camera.frames);
    for w in super::mesh_warnings(&scene, &path, &mesh, &samples) {
        eprintln!("warning: {w}");
    }
    let doc = PoseDocument::new(&scene, &path, placement);
    let mut csv = Vec::new();
    write_csv(&mut csv, &doc.poses)?;
    let json = serde_json::to_vec_pretty(&doc)?;

    let dir = args.output.clone().unwrap_or_else(|| scene.output.directory.clone());
    let targets = match (&args.csv, &args.json) {
        (None, None) => vec![(dir.join("poses.csv"), csv), (dir.join("poses.json"), json)],
        (c, j) => c
            .iter()
            .map(|p| (p.clone(), csv.clone()))
            .chain(j.iter().map(|p| (p.clone(), json.clone())))
            .collect(),
    };
    for (target, bytes) in targets {
        ensure_parent(&target, "pose file folder")?;
        write_named(&target, &bytes)?;
        if target.as_os_str() != "-" {
            eprintln!("wrote {}", target.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}
