//! `flyby verify DIR`: after a farm run, check that every frame of the scene
//! is there, decodes and carries the right fingerprint; merge the shards'
//! manifests into one.

use super::batch::{FrameState, check_frame_files};
use super::manifest::Manifest;
use super::{load_scene, scene_fingerprints};
use anyhow::{Context, bail};
use flyby::output::write_bytes_atomically;
use flyby::warnings::compress_ranges;
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct VerifyArgs {
    /// The output folder of a render (or of all shards of one).
    dir: PathBuf,
    /// The scene (default: the one the manifests name).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Print one JSON document instead of the summary.
    #[arg(long)]
    json: bool,
    /// Overrides of the scene's keys, as given to the render (default: those the manifest records).
    #[command(flatten)]
    overrides: super::SceneOverrides,
}

#[derive(Serialize)]
struct Report {
    dir: String,
    frames: usize,
    ok: bool,
    /// Frames with no file.
    missing: Vec<usize>,
    /// Frames whose file carries another fingerprint than the scene's frame's, or none.
    stale: Vec<usize>,
    /// Frames whose file does not decode.
    corrupt: Vec<usize>,
    /// The manifest written by merging the shards', when everything
    /// checked out and `manifest.json` did not already hold them all.
    #[serde(skip_serializing_if = "Option::is_none")]
    merged_manifest: Option<String>,
}

/// The manifests in `dir`: `manifest.json` and the shards'.
fn manifests(dir: &Path) -> anyhow::Result<Vec<Manifest>> {
    let found = Manifest::find(dir).with_context(|| format!("{}: cannot list the folder", dir.display()))?;
    Ok(found.iter().map(|p| Manifest::read(p)).collect::<Result<_, _>>()?)
}

pub fn run(args: VerifyArgs) -> anyhow::Result<ExitCode> {
    let found = manifests(&args.dir)?;
    let first = found.first();
    let scene_file = match (&args.scene, first) {
        (Some(s), _) => s.clone(),
        (None, Some(m)) => PathBuf::from(&m.scene_file),
        (None, None) => bail!(
            "{}: no manifest.json or manifest.shard-*.json; give the scene with --scene",
            args.dir.display()
        ),
    };
    let mut overrides = args.overrides.list()?;
    if overrides.is_empty()
        && let Some(m) = first
    {
        overrides = m.parsed_overrides()?;
    }
    let (scene, _) = load_scene(&scene_file, &overrides)?;
    let format = first.map_or(scene.output.format, |m| m.format);
    let mut output = scene.output.clone();
    output.format = format;
    let fingerprints = scene_fingerprints(&scene, format)?;

    let status: Vec<(usize, FrameState)> = (0..scene.camera.frames)
        .into_par_iter()
        .map(|frame| {
            (
                frame,
                check_frame_files(&args.dir, &output, frame, &fingerprints.frame(frame)),
            )
        })
        .collect();
    let of = |s: FrameState| status.iter().filter(|x| x.1 == s).map(|x| x.0).collect::<Vec<_>>();
    let (missing, stale, corrupt) = (of(FrameState::Missing), of(FrameState::Stale), of(FrameState::Corrupt));
    let ok = missing.is_empty() && stale.is_empty() && corrupt.is_empty();

    // Every frame is there: merge the manifests' frame lists into
    // manifest.json, unless it already holds them (a check writes nothing
    // it need not).
    let merged_manifest = match found.split_first() {
        Some((head, rest)) if ok => {
            let target = args.dir.join("manifest.json");
            let merged = head.merged(rest).to_json();
            if std::fs::read(&target).ok().as_deref() == Some(merged.as_slice()) {
                None
            } else {
                write_bytes_atomically(&target, &merged)?;
                Some(target.display().to_string())
            }
        }
        _ => None,
    };
    let report = Report {
        dir: args.dir.display().to_string(),
        frames: scene.camera.frames,
        ok,
        missing,
        stale,
        corrupt,
        merged_manifest,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "{}: {} of {} frames ok",
            report.dir,
            scene.camera.frames - report.missing.len() - report.stale.len() - report.corrupt.len(),
            scene.camera.frames
        );
        for (what, list) in [
            ("missing", &report.missing),
            ("stale", &report.stale),
            ("corrupt", &report.corrupt),
        ] {
            if !list.is_empty() {
                println!("{what}: {}", compress_ranges(list));
            }
        }
        if let Some(m) = &report.merged_manifest {
            println!("merged the manifests into {m}");
        }
    }
    Ok(if ok { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
