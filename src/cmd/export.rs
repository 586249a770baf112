//! `flyby export SCENE`: the camera path, mesh and lights as glTF and USD.

use super::write_named;
use super::{ensure_parent, load_mesh, load_scene};
use anyhow::bail;
use flyby::export::{Shot, gltf, usd};
use flyby::poses::frame_poses;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct ExportArgs {
    /// The scene file (TOML).
    scene: PathBuf,
    #[command(flatten)]
    overrides: super::SceneOverrides,
    /// Write glTF 2.0 here: FILE.glb binary, FILE.gltf JSON with the buffer inline, "-" JSON to
    /// standard output. Default: SCENE_NAME.glb in the output directory.
    #[arg(long, value_name = "FILE")]
    gltf: Option<PathBuf>,
    /// Write OpenUSD text here (FILE.usda, or "-" for standard output). Default: SCENE_NAME.usda
    /// in the output directory.
    #[arg(long, value_name = "FILE")]
    usd: Option<PathBuf>,
    /// The output directory for the default file names (default: the scene's output.directory).
    #[arg(long, short)]
    output: Option<PathBuf>,
}

enum Format {
    Glb,
    GltfJson,
    Usda,
}

/// The format a named file asks for, by its extension.
fn format_of(flag: &str, file: &Path) -> anyhow::Result<Format> {
    let ext = file.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    Ok(match (flag, ext.as_deref()) {
        ("--gltf", _) if file.as_os_str() == "-" => Format::GltfJson,
        ("--gltf", Some("glb")) => Format::Glb,
        ("--gltf", Some("gltf")) => Format::GltfJson,
        ("--gltf", _) => bail!("--gltf {}: name the file .glb (binary) or .gltf (JSON)", file.display()),
        (_, _) if file.as_os_str() == "-" => Format::Usda,
        (_, Some("usda")) => Format::Usda,
        (_, Some("usd" | "usdc" | "usdz")) => bail!(
            "--usd {}: flyby writes USD as text; name the file .usda",
            file.display()
        ),
        (_, _) => bail!("--usd {}: name the file .usda", file.display()),
    })
}

pub fn run(args: ExportArgs) -> anyhow::Result<ExitCode> {
    let (scene, path) = load_scene(&args.scene, &args.overrides.list()?)?;
    let stem = scene
        .file
        .file_stem()
        .map_or_else(|| "flyby".into(), |s| s.to_string_lossy().into_owned());
    let dir = args.output.clone().unwrap_or_else(|| scene.output.directory.clone());
    let targets = match (&args.gltf, &args.usd) {
        (None, None) => vec![
            (dir.join(format!("{stem}.glb")), Format::Glb),
            (dir.join(format!("{stem}.usda")), Format::Usda),
        ],
        (g, u) => {
            let mut t = Vec::new();
            if let Some(g) = g {
                t.push((g.clone(), format_of("--gltf", g)?));
            }
            if let Some(u) = u {
                t.push((u.clone(), format_of("--usd", u)?));
            }
            t
        }
    };
    let (mesh, _) = load_mesh(&scene)?;
    let poses = frame_poses(&scene, &path);
    let r = &scene.render;
    let shot = Shot::new(&stem, &poses, scene.intrinsics(), scene.camera.fps, &mesh, &r.lights);
    for (target, format) in targets {
        let bytes = match format {
            Format::Glb => gltf::to_glb(&shot),
            Format::GltfJson => gltf::to_gltf_json(&shot),
            Format::Usda => usd::to_usda(&shot).into_bytes(),
        };
        ensure_parent(&target, "export folder")?;
        write_named(&target, &bytes)?;
        if target.as_os_str() != "-" {
            eprintln!("wrote {}", target.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}
