//! `flyby export SCENE`: the camera path, mesh and lights as glTF and USD,
//! and the frames as a dataset (`transforms.json`, a COLMAP text model).

use super::manifest::Manifest;
use super::write_named;
use super::{load_mesh, load_scene};
use anyhow::bail;
use flyby::export::transforms::{DatasetFrame, TransformsOptions, to_transforms_json};
use flyby::export::{Shot, colmap, gltf, tracks, usd};
use flyby::mesh::Mesh;
use flyby::path::CameraPath;
use flyby::poses::{FramePose, frame_poses};
use flyby::render::Renderer;
use flyby::scene::Scene;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Points on the mesh in a COLMAP model unless `--points` says otherwise:
/// as many as a structure-from-motion run on such frames finds, enough to
/// start a splatting model from.
const DEFAULT_POINTS: usize = 20_000;

/// Nerfstudio's default depth scale (`depth_unit_scale_factor`), which its
/// parser takes from its own command line.
const NERFSTUDIO_DEPTH_SCALE: f64 = 1e-3;

/// The point cloud written beside transforms.json with `--colmap`: the
/// name Nerfstudio's own `ns-process-data` gives it.
const PLY_NAME: &str = "sparse_pc.ply";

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
    /// Write Nerfstudio's transforms.json (also read by instant-ngp) here, naming the frames as
    /// `flyby render` writes them. Default FILE: transforms.json in the frames' folder.
    #[arg(long, value_name = "FILE")]
    transforms: Option<Option<PathBuf>>,
    /// In transforms.json, hold out every K-th frame (0, K, 2K, …) as Nerfstudio's
    /// val_filenames and test_filenames; the rest are train_filenames.
    #[arg(long, value_name = "K", requires = "transforms")]
    split: Option<usize>,
    /// Write a COLMAP text model (cameras.txt, images.txt, points3D.txt) into this folder.
    /// Default DIR: sparse/0 in the frames' folder.
    #[arg(long, value_name = "DIR")]
    colmap: Option<Option<PathBuf>>,
    /// Points on the mesh in points3D.txt, each with the frames that see it [default: 20000].
    #[arg(long, value_name = "N", requires = "colmap")]
    points: Option<usize>,
    /// The frames' folder, as `flyby render -o` names it (default: the scene's
    /// output.directory). The default file names go there too.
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
    let overrides = args.overrides.list()?;
    let (mut scene, mut path) = load_scene(&args.scene, &overrides)?;
    let dir = args.output.clone().unwrap_or_else(|| scene.output.directory.clone());
    // A dataset describes the frames as rendered: where this scene was
    // rendered into `dir`, the render's overrides and format apply, then
    // the export's own.
    let dataset = args.transforms.is_some() || args.colmap.is_some();
    let mut rendered_here = false;
    if dataset && let Some(render) = render_manifest(&dir, &scene.file)? {
        rendered_here = true;
        let mut said: Vec<String> = render.overrides.iter().map(|o| format!("--set {o}")).collect();
        if render.format != scene.output.format {
            said.push(format!("--format {}", render.format.extension()));
        }
        if !said.is_empty() {
            eprintln!("note: as rendered into {}: {}", dir.display(), said.join(" "));
        }
        let mut all = render.parsed_overrides()?;
        all.extend(overrides.iter().cloned());
        (scene, path) = load_scene(&args.scene, &all)?;
        scene.output.format = render.format;
    }
    let stem = scene
        .file
        .file_stem()
        .map_or_else(|| "flyby".into(), |s| s.to_string_lossy().into_owned());
    let transforms = args
        .transforms
        .as_ref()
        .map(|f| f.clone().unwrap_or_else(|| dir.join("transforms.json")));
    let colmap_dir = args
        .colmap
        .as_ref()
        .map(|d| d.clone().unwrap_or_else(|| dir.join("sparse").join("0")));
    let targets = match (&args.gltf, &args.usd) {
        (None, None) if !dataset => vec![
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
    // A dataset describes the folder's frames, and the default files sit
    // among them: not another scene's.
    if dataset || (args.gltf.is_none() && args.usd.is_none()) {
        super::render::refuse_another_scenes_folder(&dir, &scene.file)?;
    }
    if let Some(k) = args.split
        && k < 2
    {
        bail!("--split {k}: hold out every K-th frame with K at least 2, so that some frames are left to train on");
    }
    if args.split.is_some() && scene.camera.frames < 2 {
        bail!("--split: the scene has one frame, which leaves none to train on once it is held out");
    }
    if args.points == Some(0) {
        bail!("--points 0: a COLMAP model needs at least one point");
    }
    let (mesh, _) = load_mesh(&scene)?;
    let poses = frame_poses(&scene, &path);
    let r = &scene.render;
    // Everything is made before the first file is written, so that a
    // refusal leaves nothing behind.
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    {
        let shot = Shot::new(&stem, &poses, scene.intrinsics(), scene.camera.fps, &mesh, &r.lights);
        for (target, format) in targets {
            let bytes = match format {
                Format::Glb => gltf::to_glb(&shot),
                Format::GltfJson => gltf::to_gltf_json(&shot),
                Format::Usda => usd::to_usda(&shot).into_bytes(),
            };
            files.push((target, bytes));
        }
    }
    // The COLMAP model first: its points also go beside transforms.json.
    let mut ply = None;
    let mesh = match &colmap_dir {
        Some(target) => {
            let ColmapModel {
                files: model,
                points: tracked,
                mesh,
            } = colmap_files(&scene, mesh, &poses, target, args.points.unwrap_or(DEFAULT_POINTS))?;
            files.extend(model);
            if let Some(file) = &transforms {
                let target = file.with_file_name(PLY_NAME);
                if let Ok(old) = std::fs::read(&target)
                    && !tracks::ply_written_by_flyby(&old)
                {
                    bail!(
                        "--transforms {}: a {PLY_NAME} that flyby did not write is beside it; not replacing it (remove it, or name another file)",
                        file.display()
                    );
                }
                ply = Some((target, tracks::points_ply(&tracked).into_bytes()));
            }
            mesh
        }
        None => mesh,
    };
    let mut depth_scale = None;
    if let Some(file) = &transforms {
        check_target(file, "--transforms")?;
        if let Ok(old) = std::fs::read(file) {
            let ours = serde_json::from_slice::<serde_json::Value>(&old).is_ok_and(|v| v.get("flyby").is_some());
            if !ours {
                bail!(
                    "--transforms {}: a file that flyby did not write is there; not replacing it (remove it, or name another file)",
                    file.display()
                );
            }
        }
        let ply_file = ply.as_ref().map(|_| PLY_NAME);
        let target = TransformsTarget {
            frames_dir: &dir,
            file,
            split: args.split,
            ply_file,
        };
        let (bytes, scale) = transforms_file(&scene, &path, &mesh, &poses, target)?;
        depth_scale = scale;
        files.push((file.clone(), bytes));
    }
    files.extend(ply);
    // Every folder first: a target that cannot be made refuses the export
    // before any file is written.
    super::ensure_parents(
        &files.iter().map(|(t, _)| t.as_path()).collect::<Vec<_>>(),
        "export folder",
    )?;
    for (target, bytes) in files {
        write_named(&target, &bytes)?;
        if target.as_os_str() != "-" {
            eprintln!("wrote {}", target.display());
        }
    }
    // Nerfstudio takes the depth scale from its command line, not the file.
    if let Some(s) = depth_scale.filter(|&s| s != NERFSTUDIO_DEPTH_SCALE) {
        eprintln!(
            "note: depth levels are {s} scene units (the scene reaches beyond 65.5 units); pass it to Nerfstudio: nerfstudio-data --depth-unit-scale-factor {s}"
        );
    }
    // After a render, frames it has not made are named all the same.
    if rendered_here {
        // A frame counts as absent when any of its files is: the depth and
        // mask files are named as surely as the frame.
        let absent: Vec<usize> = (0..scene.camera.frames)
            .filter(|&f| scene.output.files_of(f).iter().any(|name| !dir.join(name).is_file()))
            .collect();
        if !absent.is_empty() {
            eprintln!(
                "warning: {} of the {} frames named are not in {}{} (frames {}): render them (flyby render --resume), then export again",
                absent.len(),
                scene.camera.frames,
                dir.display(),
                if scene.output.dataset_passes {
                    ", or their depth or mask files are not"
                } else {
                    ""
                },
                flyby::warnings::compress_ranges(&absent)
            );
        }
    }
    if let Some(file) = transforms.filter(|_| !scene.output.dataset_passes) {
        eprintln!(
            "note: {} names no depth or mask files: set output.dataset_passes = true in the scene, and render, to have them",
            file.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The manifest of a render of `scene` into `dir`, if there is one.
fn render_manifest(dir: &Path, scene: &Path) -> anyhow::Result<Option<Manifest>> {
    let Ok(found) = Manifest::find(dir) else {
        return Ok(None);
    };
    for file in found {
        let m = Manifest::read(&file)?;
        if super::same_file(Path::new(&m.scene_file), scene) {
            return Ok(Some(m));
        }
    }
    Ok(None)
}

/// Refuse a target that is a folder, before anything is made.
fn check_target(file: &Path, flag: &str) -> anyhow::Result<()> {
    if file.is_dir() {
        bail!("{flag} {}: is a folder; name the file to write", file.display());
    }
    Ok(())
}

/// Where a `transforms.json` goes and what it names besides the frames.
struct TransformsTarget<'a> {
    /// The frames' folder.
    frames_dir: &'a Path,
    /// The file to write.
    file: &'a Path,
    /// `--split K`.
    split: Option<usize>,
    /// The point cloud beside it, by name.
    ply_file: Option<&'a str>,
}

/// `transforms.json` for the frames in `frames_dir`, written as `file`,
/// and its depth scale.
fn transforms_file(
    scene: &Scene,
    path: &CameraPath,
    mesh: &Mesh,
    poses: &[FramePose],
    target: TransformsTarget,
) -> anyhow::Result<(Vec<u8>, Option<f64>)> {
    let TransformsTarget {
        frames_dir,
        file,
        split,
        ply_file,
    } = target;
    let base = super::absolute_path(file)?
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let frames = super::absolute_path(frames_dir)?;
    let relative = |name: &str| super::relative_path(&frames.join(name), &base);
    let out = &scene.output;
    let entries: Vec<DatasetFrame> = poses
        .iter()
        .map(|p| DatasetFrame {
            file_path: relative(&out.file_name(p.frame)),
            passes: out.pass_names(p.frame).map(|[d, m]| (relative(&d), relative(&m))),
        })
        .collect();
    let options = TransformsOptions {
        holdout_every: split,
        depth_scale: out
            .dataset_passes
            .then(|| super::dataset_depth_scale(scene, path, mesh)),
        reach: f64::from(flyby::render::surface_reach(mesh, &scene.render)),
        radius: f64::from(mesh.bounding_radius()),
        ply_file: ply_file.map(str::to_owned),
        provenance: serde_json::json!({
            "version": env!("CARGO_PKG_VERSION"),
            "scene": scene.file.display().to_string(),
            "conventions": "transform_matrix: camera-to-world, OpenGL camera axes (+X right, +Y up, looking along -Z); \
                world: +Y up, the object at the origin, scene units; intrinsics in pixels, the first pixel's centre at (0.5, 0.5); \
                depth: distance along the view axis in scene units = level * depth_unit_scale_factor, 0 = none; \
                mask: the mesh's coverage of the pixel, 0 = background",
        }),
    };
    let scale = options.depth_scale;
    Ok((
        to_transforms_json(poses, &scene.intrinsics(), &entries, &options),
        scale,
    ))
}

/// A COLMAP text model's files, its points, and the mesh back.
struct ColmapModel {
    files: Vec<(PathBuf, Vec<u8>)>,
    points: Vec<tracks::TrackedPoint>,
    mesh: Mesh,
}

/// The three files of a COLMAP text model of the frames, in `dir`.
fn colmap_files(
    scene: &Scene,
    mesh: Mesh,
    poses: &[FramePose],
    dir: &Path,
    points: usize,
) -> anyhow::Result<ColmapModel> {
    if dir.exists() && !dir.is_dir() {
        bail!(
            "--colmap {}: is a file; name a folder for cameras.txt, images.txt and points3D.txt",
            dir.display()
        );
    }
    // COLMAP reads a binary model before a text one; a model of another
    // tool (a real reconstruction) is not flyby's to replace.
    if let Some(bin) = ["cameras.bin", "images.bin", "points3D.bin"]
        .iter()
        .find(|b| dir.join(b).exists())
    {
        bail!(
            "--colmap {}: holds a binary COLMAP model ({bin}), which COLMAP would read instead of the text one; remove it, or name another folder",
            dir.display()
        );
    }
    for name in ["cameras.txt", "images.txt", "points3D.txt"] {
        if let Ok(old) = std::fs::read(dir.join(name))
            && !colmap::written_by_flyby(&old)
        {
            bail!(
                "--colmap {}: its {name} was not written by flyby; not replacing it (remove it, or name another folder)",
                dir.display()
            );
        }
    }
    let names: Vec<String> = poses.iter().map(|p| scene.output.file_name(p.frame)).collect();
    if let Some(n) = names.iter().find(|n| n.chars().any(char::is_whitespace)) {
        bail!(
            "--colmap: the frame file name {n:?} holds a space, which COLMAP's images.txt cannot: \
             change output.pattern in {}",
            scene.file.display()
        );
    }
    let intrinsics = scene.intrinsics();
    let renderer = Renderer::new(mesh, scene.render.clone());
    let tracked = tracks::tracked_points(&renderer, poses, &intrinsics, points);
    let (images, points3d) = colmap::images_and_points_txt(poses, &names, &tracked);
    let mut blind = vec![true; poses.len()];
    for p in &tracked {
        for &(k, _) in &p.track {
            blind[k] = false;
        }
    }
    let blind: Vec<usize> = poses
        .iter()
        .zip(&blind)
        .filter(|(_, b)| **b)
        .map(|(p, _)| p.frame)
        .collect();
    if !blind.is_empty() {
        // COLMAP reads an empty observation line; gsplat's reader stops there.
        eprintln!(
            "warning: --colmap: frames {} see none of the {points} points; more --points give them some",
            flyby::warnings::compress_ranges(&blind)
        );
    }
    let files = vec![
        (dir.join("cameras.txt"), colmap::cameras_txt(&intrinsics).into_bytes()),
        (dir.join("images.txt"), images.into_bytes()),
        (dir.join("points3D.txt"), points3d.into_bytes()),
    ];
    Ok(ColmapModel {
        files,
        points: tracked,
        mesh: renderer.into_mesh(),
    })
}
