//! `flyby report DIR | SCENE`: one HTML page with the fly-by's frames, its
//! camera path in 3D, the view through the camera and the roll checks
//! ([`flyby::report`] builds the page; this gathers what goes on it).

use super::batch::{FrameState, check_frame_files};
use super::manifest::Manifest;
use super::{check_roll, load_mesh, load_scene, override_texts, scene_fingerprints, write_named};
use anyhow::{Context, bail};
use flyby::path::CameraPath;
use flyby::poses::{frame_poses, summary};
use flyby::scene::Scene;
use flyby::warnings::compress_ranges;
use rayon::prelude::*;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Points along the camera path drawn as its curve in the 3D view.
const CURVE_POINTS: usize = 512;

#[derive(clap::Args)]
pub struct ReportArgs {
    /// A render's output folder (it has a manifest.json), or a scene (.toml)
    /// for a page without frames, before the render.
    input: PathBuf,
    /// Write the page here. Default: report.html in the render folder, or in
    /// the scene's output directory.
    #[arg(long, short, value_name = "FILE")]
    output: Option<PathBuf>,
    /// With a render folder: the scene it was rendered from (default: the one
    /// its manifest names); refused if the manifest names another.
    #[arg(long, value_name = "SCENE")]
    scene: Option<PathBuf>,
    /// Leave out `check-roll` on the rendered images (it reads every frame:
    /// about 15 s for 72 frames at 960×540 on 2 cores).
    #[arg(long)]
    no_image_check: bool,
    /// With a scene: overrides of its keys. With a render folder the
    /// manifest's own overrides apply.
    #[command(flatten)]
    overrides: super::SceneOverrides,
}

pub fn run(mut args: ReportArgs) -> anyhow::Result<ExitCode> {
    if !args.input.exists() {
        bail!("{}: no such file or folder", args.input.display());
    }
    let mut is_scene = args.input.extension().is_some_and(|e| e == "toml") && !args.input.is_dir();
    // A scene rendered into its own output folder: its page is the render's,
    // which the scene's page would otherwise replace there.
    if is_scene && args.output.is_none() && args.overrides.list()?.is_empty() {
        let (scene, _) = load_scene(&args.input, &[])?;
        let dir = scene.output.directory.clone();
        let rendered = Manifest::find(&dir)
            .unwrap_or_default()
            .iter()
            .any(|m| Manifest::read(m).is_ok_and(|m| super::same_file(Path::new(&m.scene_file), &scene.file)));
        if rendered {
            eprintln!(
                "note: {} holds a render of {}: the page shows its frames",
                dir.display(),
                args.input.display()
            );
            args.scene = Some(args.input.clone());
            args.input = dir;
            is_scene = false;
        }
    }
    let (scene_file, overrides, render_dir, manifests) = if is_scene {
        if let Some(s) = &args.scene {
            bail!(
                "--scene {}: names the scene of a render folder, but {} is a scene",
                s.display(),
                args.input.display()
            );
        }
        (
            args.input.clone(),
            override_texts(&args.overrides.list()?),
            None,
            Vec::new(),
        )
    } else {
        if !args.input.is_dir() {
            bail!(
                "{}: neither a render folder nor a scene file (.toml); give the folder `flyby render` wrote, or the scene",
                args.input.display()
            );
        }
        if let Some(o) = args.overrides.list()?.first() {
            bail!(
                "{}: a render folder's page uses the overrides its manifest records; give the scene to report it with others",
                o.label
            );
        }
        let found =
            Manifest::find(&args.input).with_context(|| format!("{}: cannot list the folder", args.input.display()))?;
        let manifests: Vec<Manifest> = found.iter().map(|p| Manifest::read(p)).collect::<Result<_, _>>()?;
        let Some(first) = manifests.first() else {
            bail!(
                "{}: no manifest.json or manifest.shard-*.json, so not a render folder; give the folder `flyby render` wrote, or the scene",
                args.input.display()
            );
        };
        let rendered_from = PathBuf::from(&first.scene_file);
        let scene_file = match &args.scene {
            Some(s) => {
                if !super::same_file(s, &rendered_from) {
                    bail!(
                        "--scene {}: {} was rendered from {}, another scene",
                        s.display(),
                        args.input.display(),
                        rendered_from.display()
                    );
                }
                s.clone()
            }
            None => rendered_from,
        };
        let overrides = first.overrides.clone();
        (scene_file, overrides, Some(args.input.clone()), manifests)
    };
    let parsed = if let Some(m) = manifests.first() {
        m.parsed_overrides()?
    } else {
        args.overrides.list()?
    };
    let (scene, path) = load_scene(&scene_file, &parsed)?;
    let target = args.output.clone().unwrap_or_else(|| {
        render_dir
            .clone()
            .unwrap_or_else(|| scene.output.directory.clone())
            .join("report.html")
    });
    if target.is_dir() {
        bail!("--output {}: is a folder; name the page's file", target.display());
    }
    if args.output.is_none() && render_dir.is_none() {
        // A scene's page in its output folder, which holds another scene's render.
        super::render::refuse_another_scenes_folder(&scene.output.directory, &scene.file)?;
    }
    let (mesh, _) = load_mesh(&scene)?;
    let mut data = scene_data(&scene, &path, &overrides)?;
    data["mesh"] = flyby::report::mesh_data(&mesh);
    data["checks"] = json!({ "poses": check_roll::json_report(&scene.file, &overrides)? });
    data["frame_files"] = Value::Null;
    data["render"] = Value::Null;
    // The page's hints name the commands that act on what it shows.
    data["texts"] = json!({
        "no_render": format!("none yet: flyby render {}", scene.file.display()),
        "not_verified": "frames missing or stale: flyby render --resume renders them, flyby verify lists them",
    });
    // Said before the images' check, which takes seconds.
    super::ensure_parent(&target, "report folder")?;
    if let Some(dir) = &render_dir {
        let page_dir = super::absolute_path(&target)?
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let (files, render) = render_data(&scene, dir, &page_dir, &manifests)?;
        data["frame_files"] = files;
        data["render"] = render;
        let on_disk = data["render"]["verify"]["ok_frames"].as_u64().unwrap_or(0);
        let complete = data["render"]["verify"]["ok"] == true;
        if args.no_image_check {
            data["checks"]["images_note"] = json!("not run (--no-image-check)");
        } else if on_disk < 2 {
            data["checks"]["images_note"] = json!("needs two frames on disk");
        } else if !complete {
            // The check reads the folder's files in order: across a gap it
            // would measure two frames' turn as one.
            data["checks"]["images_note"] = json!("not run: some frames are missing or stale");
        } else {
            eprintln!("checking roll on the images of {} …", dir.display());
            match check_roll::json_report(dir, &[]) {
                Ok(r) => data["checks"]["images"] = r,
                // A refusal (frames with too little in common) is a finding, not a failure of the page.
                Err(e) => data["checks"]["images_note"] = json!(format!("refused: {e:#}")),
            }
        }
    }
    let title = scene
        .file
        .file_stem()
        .map_or_else(|| "flyby".into(), |s| s.to_string_lossy().into_owned());
    data["title"] = json!(title);
    let html = flyby::report::page(&title, &data);
    write_named(&target, html.as_bytes())?;
    eprintln!("wrote {}", target.display());
    Ok(ExitCode::SUCCESS)
}

/// The page's facts of the scene and its path.
fn scene_data(scene: &Scene, path: &CameraPath, overrides: &[String]) -> anyhow::Result<Value> {
    let poses = frame_poses(scene, path);
    let curve: Vec<[f64; 3]> = (0..CURVE_POINTS)
        .map(|i| path.pose(i as f64 / (CURVE_POINTS - 1) as f64).position.to_array())
        .collect();
    let keyframes: Vec<[f64; 3]> = path
        .keyframe_params()
        .iter()
        .map(|&t| path.pose(t).position.to_array())
        .collect();
    let facts = summary(scene, path);
    let r = &scene.render;
    Ok(json!({
        "flyby_version": env!("CARGO_PKG_VERSION"),
        "scene": { "file": scene.file.display().to_string(), "overrides": overrides },
        "fps": scene.camera.fps,
        "intrinsics": scene.intrinsics(),
        "background": scene.output.background,
        "sky": r.sky,
        "lights": r.lights.iter().map(|l| {
            let (intensity, color) = flyby::export::split_irradiance(l.irradiance);
            json!({ "direction": l.direction, "intensity": intensity, "color": color })
        }).collect::<Vec<_>>(),
        "poses": poses.iter().map(|p| json!({
            "frame": p.frame, "t": p.t, "time_s": p.time_s, "position": p.position,
            "orientation": p.orientation, "distance": p.distance,
        })).collect::<Vec<_>>(),
        "path": curve,
        "keyframes": keyframes,
        "path_facts": { "length": facts.length, "closest": facts.closest_approach.distance, "closed": facts.closed },
    }))
}

/// Each frame's file (relative to the page) and state, as `verify` finds
/// it, and the render's facts from its manifests.
fn render_data(scene: &Scene, dir: &Path, page_dir: &Path, manifests: &[Manifest]) -> anyhow::Result<(Value, Value)> {
    let format = manifests[0].format;
    let mut output = scene.output.clone();
    output.format = format;
    let fingerprints = scene_fingerprints(scene, format)?;
    let frames_dir = super::absolute_path(dir)?;
    let states: Vec<FrameState> = (0..scene.camera.frames)
        .into_par_iter()
        .map(|f| check_frame_files(dir, &output, f, &fingerprints.frame(f)))
        .collect();
    let relative = |name: &str| super::relative_path(&frames_dir.join(name), page_dir);
    let files: Vec<Value> = states
        .iter()
        .enumerate()
        .map(|(f, s)| json!({ "frame": f, "file": relative(&output.file_name(f)), "state": s }))
        .collect();
    let of = |want: FrameState| -> Vec<usize> {
        states
            .iter()
            .enumerate()
            .filter(|(_, s)| **s == want)
            .map(|(f, _)| f)
            .collect()
    };
    let (missing, stale, corrupt) = (of(FrameState::Missing), of(FrameState::Stale), of(FrameState::Corrupt));
    let merged = manifests[0].merged(&manifests[1..]);
    let mut shard_names: Vec<&str> = merged.runs.iter().map(|r| r.shard.as_str()).collect();
    shard_names.sort_unstable();
    shard_names.dedup();
    let shards = match shard_names.as_slice() {
        [] => "not recorded".to_string(),
        ["all"] => "one run of the whole sequence".to_string(),
        names => format!("{} runs: shards {}", merged.runs.len(), names.join(", ")),
    };
    let verify = json!({
        "ok": missing.is_empty() && stale.is_empty() && corrupt.is_empty(),
        "ok_frames": of(FrameState::Ok).len(),
        "missing": missing, "missing_text": compress_ranges(&missing),
        "stale": stale, "stale_text": compress_ranges(&stale),
        "corrupt": corrupt, "corrupt_text": compress_ranges(&corrupt),
    });
    let render = json!({
        "settings": merged.render,
        "format": format,
        "runs": merged.runs,
        "fingerprint_frame0": merged.frames.first().map(|f| f.fingerprint.clone()),
        "shards": shards,
        "verify": verify,
    });
    Ok((Value::Array(files), render))
}
