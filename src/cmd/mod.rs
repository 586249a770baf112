//! Subcommands.

pub mod bench;
pub mod check_roll;
pub mod export;
pub mod path;
pub mod plot;
pub mod preview;
pub mod render;
pub mod verify;

use anyhow::Context;
use flyby::batch::FingerprintBase;
use flyby::path::CameraPath;
use flyby::render::mesh::{Mesh, MeshError, Placement};
use flyby::scene::{ImageFormat, Scene};
use std::path::Path;

/// Load and validate a scene (errors carry file, line and column).
pub fn load_scene(file: &Path) -> anyhow::Result<(Scene, CameraPath)> {
    Ok(Scene::load(file)?)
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
    let placement = mesh.place(&m.path, m.recenter, m.radius).map_err(|e| {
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

/// How the scene places its mesh; the mesh is read only when the placement
/// depends on it (recentring or scaling).
pub fn scene_placement(scene: &Scene) -> anyhow::Result<Placement> {
    if scene.mesh.recenter || scene.mesh.radius.is_some() {
        Ok(load_mesh(scene)?.1)
    } else {
        Ok(Placement::IDENTITY)
    }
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

/// Create `dir` if needed and check that files can be created in it.
pub fn ensure_writable_dir(dir: &Path, what: &str) -> anyhow::Result<()> {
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
