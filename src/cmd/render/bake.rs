//! `flyby bake SCENE`: compute a scene's shading cache once, for the
//! frames of the whole sequence, and write it to a file. Every shard of a
//! farm then fills its cache from the file (`flyby render --cache FILE`)
//! instead of baking it again, and renders the same frames it would have
//! rendered without it.

use super::frames::{MAX_THREADS, selection, threads_of};
use super::report::{Progress, json_line, total_rays};
use super::{bake_views, plan_cache, watch_stop_signals};
use crate::cmd::{load_mesh, load_scene};
use anyhow::Context;
use flyby::output::write_bytes_atomically;
use flyby::poses::frame_samples_of;
use flyby::render::{Estimator, Renderer, is_cache_file};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::Ordering;
use std::time::Instant;

/// The cache file's name in the scene's output directory when `--output` is not given.
pub const DEFAULT_FILE: &str = "shading.cache";

#[derive(clap::Args)]
pub struct BakeArgs {
    /// The scene file (TOML).
    scene: PathBuf,
    /// The cache file to write (default: shading.cache in the scene's output directory). A file already there is replaced only if it is a flyby shading cache.
    #[arg(long, short, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Frames whose views to bake, as `render --frames` takes them. Default: all.
    #[arg(long, value_name = "RANGE")]
    frames: Option<String>,
    /// Worker threads (default: RAYON_NUM_THREADS if set, else all cores).
    #[arg(long, short = 'j', value_name = "N", value_parser = clap::value_parser!(u32).range(1..=MAX_THREADS as i64))]
    threads: Option<u32>,
    /// Print nothing but warnings and errors.
    #[arg(long, short)]
    quiet: bool,
    /// Report progress and the summary as JSON, one object per line on standard output.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    overrides: crate::cmd::SceneOverrides,
}

/// Refuse to replace `file` unless it is missing or a cache file.
fn check_target(file: &Path) -> anyhow::Result<()> {
    if file.as_os_str() == "-" {
        anyhow::bail!("--output -: a shading cache is binary; name a file to write");
    }
    if file.is_dir() {
        anyhow::bail!("--output {}: is a folder; name the cache file to write", file.display());
    }
    if file.exists() {
        let mut head = [0u8; 16];
        let n = std::fs::File::open(file)
            .and_then(|mut f| std::io::Read::read(&mut f, &mut head))
            .with_context(|| format!("--output {}: cannot read the file that is there", file.display()))?;
        if !is_cache_file(&head[..n]) {
            anyhow::bail!(
                "--output {}: a file that is not a flyby shading cache is there; not replacing it",
                file.display()
            );
        }
    }
    Ok(())
}

pub fn run(args: BakeArgs) -> anyhow::Result<ExitCode> {
    let stop = watch_stop_signals()?;
    let overrides = args.overrides.list()?;
    let (scene, path) = load_scene(&args.scene, &overrides)?;
    if scene.render.estimator != Estimator::Cached {
        anyhow::bail!(
            "scene {}: render.estimator = \"brute-force\" caches no shading, so there is nothing to bake",
            scene.file.display()
        );
    }
    let frames = selection(args.frames.as_deref(), scene.camera.frames)?;
    let threads = threads_of(args.threads)?;
    if args.output.is_none() {
        // The default file is the folder's, as its frames are.
        super::refuse_another_scenes_folder(&scene.output.directory, &scene.file)?;
    }
    let file = args
        .output
        .clone()
        .unwrap_or_else(|| scene.output.directory.join(DEFAULT_FILE));
    check_target(&file)?;
    crate::cmd::ensure_parent(&file, "--output")?;
    let (mesh, _) = load_mesh(&scene)?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    let range = frames[0]..frames[frames.len() - 1] + 1;
    let samples = frame_samples_of(&scene, &path, range.clone());
    let start = Instant::now();
    let renderer = pool.install(|| Renderer::new(mesh, scene.render.clone()));
    plan_cache(&pool, &renderer, &scene, &path, None)?;
    let progress = Progress::new(frames.len() as u64, args.quiet || args.json);
    let poses = frames.iter().map(|&f| samples[f - range.start].pose);
    bake_views(&pool, &renderer, poses, &progress, &stop, args.json);
    progress.finish();
    let signal = stop.load(Ordering::SeqCst);
    if signal != 0 {
        eprintln!(
            "interrupted: the bake stopped before its end, and {} was not written",
            file.display()
        );
        return Ok(ExitCode::from(u8::try_from(128 + signal).unwrap_or(1)));
    }
    let bytes = renderer
        .cache_file(&scene.file.display().to_string())
        .expect("the cached estimator has a planned cache");
    write_bytes_atomically(&file, &bytes).with_context(|| format!("--output {}", file.display()))?;
    let (rays, points) = renderer.cache_stats().expect("a planned cache");
    let secs = start.elapsed().as_secs_f64();
    if args.json {
        json_line(&serde_json::json!({
            "event": "summary",
            "views": frames.len(),
            "cache_points": points,
            "cache_mrays": total_rays(&rays) / 1e6,
            "bake_s": secs,
            "bytes": bytes.len(),
            "output": file.display().to_string(),
        }));
    } else if !args.quiet {
        eprintln!(
            "baked the shading cache of {} frame{} ({}×{}, {threads} threads) in {secs:.2} s: {points} points, {:.1} Mrays -> {} ({:.1} MiB)",
            frames.len(),
            if frames.len() == 1 { "" } else { "s" },
            scene.render.width,
            scene.render.height,
            total_rays(&rays) / 1e6,
            file.display(),
            bytes.len() as f64 / (1024.0 * 1024.0)
        );
    }
    Ok(ExitCode::SUCCESS)
}
