//! Subcommands.

mod batch;
pub mod bench;
pub mod check_roll;
pub mod compare;
pub mod export;
mod frame_files;
mod manifest;
pub mod new;
pub mod path;
pub mod plot;
pub mod preview;
pub mod render;
pub mod report;
pub mod verify;

use anyhow::Context;
use batch::FingerprintBase;
use flyby::mesh::{Mesh, MeshError, Placement};
use flyby::output::{ImageFormat, WriteError, write_bytes_atomically};
use flyby::path::CameraPath;
use flyby::scene::{Override, Scene};
use std::io::Write;
use std::path::Path;

/// Scene keys set on the command line, for every command that reads a scene.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct SceneOverrides {
    /// Set a scene key as if the file said so (repeatable): a dotted key and a TOML value, like render.samples=64, output.format=exr or camera.keyframe.1.roll_deg=5.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// The same as --set render.width=N.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    width: Option<String>,
    /// The same as --set render.height=N.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    height: Option<String>,
    /// The same as --set render.samples=N.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    samples: Option<String>,
}

impl SceneOverrides {
    /// The overrides in the order they apply (the shortcuts after every
    /// --set), each labelled with the flag that gave it.
    pub fn list(&self) -> anyhow::Result<Vec<Override>> {
        let mut all = Vec::new();
        for text in &self.set {
            all.push(
                Override::parse(text, format!("--set {text}"))
                    .with_context(|| format!("--set {text}: expected KEY=VALUE, like render.samples=64"))?,
            );
        }
        for (flag, key, value) in [
            ("--width", "render.width", &self.width),
            ("--height", "render.height", &self.height),
            ("--samples", "render.samples", &self.samples),
        ] {
            if let Some(v) = value {
                all.push(Override {
                    key: key.to_string(),
                    value: v.clone(),
                    label: format!("{flag} {v}"),
                });
            }
        }
        Ok(all)
    }
}

/// `key=value` texts of overrides, as a manifest records them.
pub fn override_texts(overrides: &[Override]) -> Vec<String> {
    overrides.iter().map(|o| format!("{}={}", o.key, o.value)).collect()
}

/// Load and validate a scene with command-line overrides (errors carry
/// file, line and column, or the flag).
pub fn load_scene(file: &Path, overrides: &[Override]) -> anyhow::Result<(Scene, CameraPath)> {
    Ok(Scene::load_with(file, overrides)?)
}

/// Load the scene's mesh, placed and coloured as the scene says, and how it
/// was placed; warnings go to stderr.
pub fn load_mesh(scene: &Scene) -> anyhow::Result<(Mesh, Placement)> {
    let m = &scene.mesh;
    let (mut mesh, warnings) =
        Mesh::load(&m.path).with_context(|| format!("scene {}: mesh.path", scene.file.display()))?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    let placement = mesh.place(&m.path, m.up, m.recenter, m.radius).map_err(|e| {
        let hint = match e {
            MeshError::OutOfScale { .. } if m.radius.is_none() => "; set mesh.radius to scale it",
            _ => "",
        };
        anyhow::anyhow!("scene {}: {e}{hint}", scene.file.display())
    })?;
    if let Some(c) = m.color {
        mesh.set_color(c);
    }
    Ok((mesh, placement))
}

/// The path's warnings ([`flyby::warnings`]) for these frames and this mesh.
pub fn mesh_warnings(
    scene: &Scene,
    path: &flyby::path::CameraPath,
    mesh: &Mesh,
    samples: &[flyby::poses::FrameSample],
) -> Vec<String> {
    let vertices: Vec<glam::DVec3> = mesh.positions.iter().map(|p| p.as_dvec3()).collect();
    let facts = flyby::warnings::MeshFacts {
        radius: f64::from(mesh.bounding_radius()),
        ground_y: scene.render.ground.then(|| f64::from(mesh.bounds().0.y)),
        vertices: &vertices,
    };
    flyby::warnings::path_warnings(path, samples, &facts, &scene.intrinsics())
}

/// The fingerprint base of a scene's frames in `format` (reads the mesh file).
pub fn scene_fingerprints(scene: &Scene, format: ImageFormat) -> anyhow::Result<FingerprintBase> {
    let mesh_bytes = std::fs::read(&scene.mesh.path).with_context(|| {
        format!(
            "scene {}: mesh.path {}",
            scene.file.display(),
            scene.mesh.path.display()
        )
    })?;
    Ok(FingerprintBase::new(&scene.text, &mesh_bytes, format.extension()))
}

/// The depth scale of `scene`'s dataset passes: what the render writes and
/// `export` states, from the farthest any frame's camera may see a surface
/// (the mesh, placed, and the ground).
pub fn dataset_depth_scale(scene: &Scene, path: &CameraPath, mesh: &Mesh) -> f64 {
    let reach = f64::from(flyby::render::surface_reach(mesh, &scene.render));
    let farthest = flyby::poses::frame_poses(scene, path)
        .iter()
        .map(|p| p.distance)
        .fold(0.0, f64::max);
    flyby::output::dataset::depth_scale(farthest + reach)
}

/// Whether two paths name one existing file.
pub fn same_file(a: &Path, b: &Path) -> bool {
    matches!((std::fs::canonicalize(a), std::fs::canonicalize(b)), (Ok(x), Ok(y)) if x == y)
}

/// `path` made absolute and lexically clean (no `.` or `..`), so that one
/// written file can name another relative to itself.
pub fn absolute_path(path: &Path) -> anyhow::Result<std::path::PathBuf> {
    let abs = std::path::absolute(path).with_context(|| format!("{}: cannot resolve the path", path.display()))?;
    Ok(flyby::scene::lexically_clean(&abs))
}

/// `target` relative to the folder `base` (both from [`absolute_path`]),
/// with `/` between its parts, as pages and dataset files name files.
pub fn relative_path(target: &Path, base: &Path) -> String {
    pathdiff::diff_paths(target, base)
        .unwrap_or_else(|| target.to_path_buf())
        .to_string_lossy()
        .replace('\\', "/")
}

/// Create `dir` if needed and check that files can be created in it.
pub fn ensure_writable_dir(dir: &Path, what: &str) -> anyhow::Result<()> {
    if dir.exists() && !dir.is_dir() {
        anyhow::bail!(
            "{what} {}: is a file, not a folder; choose another folder (output.directory in the scene, or --output)",
            dir.display()
        );
    }
    std::fs::create_dir_all(dir).with_context(|| format!("{what} {}: cannot create the directory", dir.display()))?;
    let probe = dir.join(".flyby-write-test");
    std::fs::write(&probe, b"").with_context(|| format!("{what} {}: the directory is not writable", dir.display()))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

/// Create the folder of an output file the user named, if it is missing
/// (nothing for `-`, standard output).
pub fn ensure_parent(target: &Path, what: &str) -> anyhow::Result<()> {
    match target.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(dir) if target.as_os_str() != "-" && !dir.is_dir() => std::fs::create_dir_all(dir)
            .with_context(|| format!("{what} {}: cannot create the directory", dir.display())),
        _ => Ok(()),
    }
}

/// [`ensure_parent`] for several files at once: when a folder cannot be
/// made, those made so far are removed again, so that a refusal leaves
/// nothing behind.
pub fn ensure_parents(targets: &[&Path], what: &str) -> anyhow::Result<()> {
    let mut made: Vec<std::path::PathBuf> = Vec::new();
    for target in targets.iter().filter(|t| t.as_os_str() != "-") {
        let Some(dir) = target.parent().filter(|p| !p.as_os_str().is_empty()) else {
            continue;
        };
        // The folders this one adds, innermost first.
        let missing: Vec<std::path::PathBuf> = dir
            .ancestors()
            .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
            .map(Path::to_path_buf)
            .collect();
        if let Err(e) = std::fs::create_dir_all(dir) {
            for d in missing.iter().chain(made.iter().rev()) {
                let _ = std::fs::remove_dir(d);
            }
            return Err(anyhow::Error::new(e).context(format!("{what} {}: cannot create the directory", dir.display())));
        }
        made.extend(missing.into_iter().rev());
    }
    Ok(())
}

/// `--format`: the library's [`ImageFormat`] as the command line names it.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum FormatFlag {
    /// sRGB (8 or 16 bits), over the background or with alpha.
    Png,
    /// Linear f32 passes (beauty RGBA, depth, object, shadow, normal, albedo, id).
    Exr,
}

impl From<FormatFlag> for ImageFormat {
    fn from(f: FormatFlag) -> ImageFormat {
        match f {
            FormatFlag::Png => ImageFormat::Png,
            FormatFlag::Exr => ImageFormat::Exr,
        }
    }
}

/// `--convention`: the library's [`flyby::poses::file::Convention`] as the command line names it.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum ConventionFlag {
    /// +X right, +Y up, looking along −Z (flyby, glTF, OpenGL, Blender).
    Gl,
    /// +X right, +Y down, looking along +Z (OpenCV, COLMAP).
    Cv,
}

impl From<ConventionFlag> for flyby::poses::file::Convention {
    fn from(c: ConventionFlag) -> Self {
        match c {
            ConventionFlag::Gl => Self::Gl,
            ConventionFlag::Cv => Self::Cv,
        }
    }
}

/// Write a file the user named: `-` is standard output, anything else is
/// written as [`write_bytes_atomically`] does.
pub fn write_named(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    if path.as_os_str() == "-" {
        let mut out = std::io::stdout().lock();
        out.write_all(bytes).and_then(|()| out.flush()).map_err(|e| WriteError {
            path: path.to_path_buf(),
            cause: e.into(),
        })
    } else {
        write_bytes_atomically(path, bytes)
    }
}

/// Hand the memory freed so far back to the system. The OBJ text, the
/// loader's and the BVH builder's temporaries (about 125 MB on the 871k
/// dragon) lie between blocks that stay, where glibc's allocator keeps them
/// resident; `malloc_trim` releases every free page, not only the heap's
/// top. Elsewhere this does nothing.
pub fn release_free_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns free pages; it is thread-safe.
    unsafe {
        libc::malloc_trim(0);
    }
}
