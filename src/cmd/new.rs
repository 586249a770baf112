//! `flyby new SCENE --mesh MESH`: a commented scene file that renders as it
//! is, a turntable or a fly-by fitted to the mesh.

use super::ensure_parent;
use anyhow::{Context, bail};
use flyby::mesh::{Mesh, UpAxis};
use flyby::output::write_bytes_atomically;
use flyby::scene::{DEFAULT_FIT, fitted_distance};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct NewArgs {
    /// The scene file to write (.toml); an existing one is replaced only with --force.
    scene: PathBuf,
    /// The mesh (OBJ, or OBJ.gz) the scene shows.
    #[arg(long)]
    mesh: PathBuf,
    /// A level turntable orbit (the default).
    #[arg(long, conflicts_with = "flyby")]
    turntable: bool,
    /// A fly-by: three keyframes on an arc in front of the mesh.
    #[arg(long)]
    flyby: bool,
    /// The mesh file's up axis, if it is not Y (Blender and CAD programs write Z up).
    #[arg(long, value_parser = ["x", "-x", "y", "-y", "z", "-z"])]
    up: Option<String>,
    /// Replace SCENE if it exists.
    #[arg(long)]
    force: bool,
}

/// The vertical field of view and aspect the written scene uses (the defaults).
const FOV_Y_DEG: f64 = 40.0;
const ASPECT: f64 = 640.0 / 360.0;

pub fn run(args: NewArgs) -> anyhow::Result<ExitCode> {
    if args.scene.extension().is_none_or(|e| e != "toml") {
        bail!("{}: a scene file's name ends in .toml", args.scene.display());
    }
    if args.scene.exists() && !args.force {
        bail!(
            "{} exists; choose another name, or pass --force to replace it",
            args.scene.display()
        );
    }
    let up: UpAxis = match &args.up {
        Some(u) => serde_json::from_value(serde_json::Value::String(u.clone())).context("--up")?,
        None => UpAxis::Y,
    };
    let (mut mesh, _) = Mesh::load(&args.mesh)?;
    mesh.place(&args.mesh, up, true, None)?;
    let radius = f64::from(mesh.bounding_radius());
    ensure_parent(&args.scene, "scene folder")?;
    let folder = args
        .scene
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mesh_path = relative_to(&args.mesh, folder)?;
    let name = args
        .scene
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let up_line = match &args.up {
        Some(u) if u != "y" => format!("up = \"{u}\"          # the file's up axis, turned to +Y"),
        _ => "# up = \"z\"          # the file's up axis if it is not Y (Blender and CAD write Z up)".into(),
    };
    // The frames go to out/NAME beside where the command runs (as the
    // bundled scenes' do), written relative to the scene's folder, as every
    // path in a scene is.
    let out_dir = relative_to(&Path::new("out").join(&name), folder)?;
    let render = format!("flyby render {}", args.scene.display());
    let text = if args.flyby {
        flyby_scene(&mesh_path, &up_line, &render, &out_dir, radius)
    } else {
        turntable_scene(&mesh_path, &up_line, &render, &out_dir, radius)
    };
    write_bytes_atomically(&args.scene, text.as_bytes())?;
    eprintln!(
        "wrote {} ({}; mesh bounding radius {radius:.4}); render it with: {render} (frames into {})",
        args.scene.display(),
        if args.flyby { "a fly-by" } else { "a turntable" },
        Path::new("out").join(&name).display()
    );
    Ok(ExitCode::SUCCESS)
}

/// `target` as a path from `folder` (absolute where no relative one exists).
fn relative_to(target: &Path, folder: &Path) -> anyhow::Result<String> {
    let abs = |p: &Path| std::path::absolute(p).with_context(|| p.display().to_string());
    let (t, f) = (abs(target)?, abs(folder)?);
    let rel = pathdiff::diff_paths(&t, &f).unwrap_or(t);
    Ok(rel.to_string_lossy().replace('\\', "/"))
}

fn turntable_scene(mesh: &str, up: &str, render: &str, out_dir: &str, radius: f64) -> String {
    format!(
        r#"# A turntable of {mesh}: one level turn at 20° elevation, 120 frames at
# 24 fps, the distance fitted so that the mesh's bounding sphere (radius
# {radius:.4}) fills 80% of the frame's shorter side. Render it:
#   {render}
# Every key below the three that matter is optional; the commented ones show
# their defaults.

[mesh]
path = "{mesh}"
{up}

[camera.orbit]
# radius = "auto"       # or a distance from the object
# fit = {DEFAULT_FIT}             # the bounding sphere's share of the frame's shorter side
# elevation_deg = 20    # degrees above the horizon
# start_azimuth_deg = 0 # 0 looks from +Z, 90 from +X
# sweep_deg = 360       # a whole turn; negative turns the other way

[output]
directory = "{out_dir}"
# format = "png"        # or "exr" (with depth, normal and shadow passes)
"#
    )
}

fn flyby_scene(mesh: &str, up: &str, render: &str, out_dir: &str, radius: f64) -> String {
    let d = fitted_distance(radius, FOV_Y_DEG.to_radians(), ASPECT, DEFAULT_FIT);
    let at = |azimuth: f64, elevation: f64| {
        let (a, e) = (azimuth.to_radians(), elevation.to_radians());
        format!(
            "[{:.4}, {:.4}, {:.4}]",
            d * e.cos() * a.sin(),
            d * e.sin(),
            d * e.cos() * a.cos()
        )
    };
    format!(
        r#"# A fly-by of {mesh}: from the front left, rising over the front, to the
# front right, at {d:.4} from the object (its bounding sphere, radius {radius:.4},
# fills 80% of the frame's shorter side). Render it:
#   {render}
# The camera stays where the keyframes are and looks at the object; the
# horizon is level at the first and last keyframe, and the spin about the
# view axis is the least that allows.

[mesh]
path = "{mesh}"
{up}

[camera]
frames = 96              # 4 s at 24 fps
# fps = 24
ease = "in-out"          # start and stop gently ("none", "in", "out")

[[camera.keyframe]]
position = {k0}

[[camera.keyframe]]
position = {k1}
# roll_deg = 10          # bank into the turn

[[camera.keyframe]]
position = {k2}

[output]
directory = "{out_dir}"
"#,
        k0 = at(-50.0, 10.0),
        k1 = at(0.0, 25.0),
        k2 = at(50.0, 10.0),
    )
}
