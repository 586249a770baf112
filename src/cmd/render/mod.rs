//! `flyby render SCENE`: render every frame (or a range) to image files.
//! This file runs the render: the plan, the frame loop, the writer thread
//! and stopping on a signal; `frames` parses the selection and the thread
//! count, `report` the progress and the run's last line.

pub mod bake;
mod frames;
mod report;

use frames::{MAX_THREADS, selection, threads_of};
use report::{CacheTally, Progress, Tally, json_line, report, start_line, total_rays};

use super::batch::{
    FingerprintBase, FrameState, JournalEntry, Shard, ShardError, check_frame_files, is_journal_name, journal_append,
    shard_from_env,
};
use super::manifest::{FrameRecord, FrameTiming, Manifest, MeshRecord, RunRecord};
use super::{FormatFlag, ensure_writable_dir, load_mesh, load_scene, scene_fingerprints};
use anyhow::Context;
use flyby::mesh::{Mesh, Placement};
use flyby::output::exr_frame::{world_to_camera, world_to_ndc};
use flyby::output::{
    FrameEncoding, FrameFacts, OutputSettings, PngStyle, dataset, read_fingerprint, stale_temporary_files,
    write_bytes_atomically, write_frame,
};
use flyby::path::{CameraPath, CameraPose};
use flyby::poses::{FramePose, FrameSample, frame_samples_of, spread_poses};
use flyby::render::memory::{available_memory, check_frame_memory};
use flyby::render::{CacheFileError, Estimator, FrameImage, RayCounts, Renderer, check_cache_file};
use flyby::scene::{Override, Scene};
use rayon::prelude::*;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, mpsc};
use std::time::Instant;

#[derive(clap::Args)]
pub struct RenderArgs {
    /// The scene file (TOML).
    scene: PathBuf,
    /// Frames to render, counted from 0: N, A..B (B excluded), A..=B, a range with a step (0..100:5), or a comma-separated list of these (0,5,9). Default: all.
    #[arg(long, value_name = "RANGE")]
    frames: Option<String>,
    /// Worker threads (default: RAYON_NUM_THREADS if set, else all cores).
    #[arg(long, short = 'j', value_name = "N", value_parser = clap::value_parser!(u32).range(1..=MAX_THREADS as i64))]
    threads: Option<u32>,
    /// Print nothing but warnings and errors.
    #[arg(long, short)]
    quiet: bool,
    /// Output directory (default: the scene's output.directory).
    #[arg(long, short, value_name = "DIR")]
    output: Option<PathBuf>,
    /// Image format (default: the scene's output.format).
    #[arg(long, value_enum)]
    format: Option<FormatFlag>,
    /// Render only shard INDEX of COUNT (frames f with f mod COUNT = INDEX), within --frames.
    #[arg(
        long,
        value_name = "INDEX/COUNT",
        conflicts_with = "shard_from_env",
        allow_hyphen_values = true
    )]
    shard: Option<String>,
    /// Take the shard index from a job array's environment (FLYBY_SHARD_INDEX, SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX; see docs/farm.md).
    #[arg(long)]
    shard_from_env: bool,
    /// With --shard-from-env: the number of shards of the whole sequence (else FLYBY_SHARD_COUNT).
    #[arg(long, value_name = "N", requires = "shard_from_env", value_parser = clap::value_parser!(u64).range(1..))]
    shard_count: Option<u64>,
    /// Skip frames already in the output folder with the right fingerprint; render the missing, incomplete or stale ones.
    #[arg(long)]
    resume: bool,
    /// Report progress and the summary as JSON, one object per line on standard output.
    #[arg(long)]
    json: bool,
    /// Fill the shading cache from FILE, which `flyby bake` wrote for this scene, instead of baking it again (the frames are identical either way).
    #[arg(long, value_name = "FILE")]
    cache: Option<PathBuf>,
    #[command(flatten)]
    overrides: super::SceneOverrides,
}

/// The signals that stop a render after its frames in flight: SIGINT
/// (Ctrl-C) and SIGTERM (`kill`, Slurm's `scancel` and time limit,
/// Kubernetes' pod termination). The run then exits with 128 + the signal's
/// Poses along the whole path that plan the shading cache's lattice: its
/// resolution follows the nearest view of each patch, which poses this
/// dense along the path find to a few per cent on any ordinary path.
const CACHE_PLAN_POSES: usize = 512;

/// The signals that stop a render after its frames in flight: SIGINT
/// (Ctrl-C) and SIGTERM (`kill`, Slurm's `scancel` and time limit,
/// Kubernetes' pod termination). The run then exits with 128 + the signal's
/// number (130, 143), as a shell reports a process killed by it. A second
/// such signal ends the process at once, with the same code.
const STOP_SIGNALS: [(i32, &str); 2] = [
    (signal_hook::consts::SIGINT, "SIGINT"),
    (signal_hook::consts::SIGTERM, "SIGTERM"),
];

/// Watch for [`STOP_SIGNALS`]; the returned cell holds the number of the
/// first one that arrived (0 while none has).
fn watch_stop_signals() -> anyhow::Result<Arc<AtomicUsize>> {
    let stop = Arc::new(AtomicUsize::new(0));
    let seen = Arc::new(AtomicBool::new(false));
    for (signal, name) in STOP_SIGNALS {
        // In this order: the first signal finds `seen` false and sets it.
        signal_hook::flag::register_conditional_shutdown(signal, 128 + signal, seen.clone())
            .and_then(|_| signal_hook::flag::register(signal, seen.clone()))
            .and_then(|_| signal_hook::flag::register_usize(signal, stop.clone(), signal as usize))
            .with_context(|| format!("installing the {name} handler"))?;
    }
    Ok(stop)
}

/// What a run is to do, decided from the command line and the scene
/// before the mesh is read.
struct Plan {
    overrides: Vec<Override>,
    scene: Scene,
    path: CameraPath,
    /// The frames asked for, in order.
    selected: Vec<usize>,
    shard: Shard,
    threads: usize,
    /// The scene's output settings with the command line's changes.
    output: OutputSettings,
}

fn plan(args: &RenderArgs) -> anyhow::Result<Plan> {
    let overrides = args.overrides.list()?;
    let (scene, path) = load_scene(&args.scene, &overrides)?;
    let selected = selection(args.frames.as_deref(), scene.camera.frames)?;
    let shard = shard_of(args)?;
    let threads = threads_of(args.threads)?;
    let mut output = scene.output.clone();
    if let Some(dir) = &args.output {
        output.directory = dir.clone();
    }
    if let Some(f) = args.format {
        output.format = f.into();
    }
    let r = &scene.render;
    check_frame_memory(r.width, r.height, keeps_passes(&output), available_memory()).map_err(|e| {
        anyhow::anyhow!(
            "scene {}: render.width × render.height = {} × {} {e}",
            scene.file.display(),
            r.width,
            r.height
        )
    })?;
    Ok(Plan {
        overrides,
        scene,
        path,
        selected,
        shard,
        threads,
        output,
    })
}

pub fn run(args: RenderArgs) -> anyhow::Result<ExitCode> {
    // From the start: a signal during the mesh load or the BVH build stops
    // the run before its first frame, with a manifest.
    let stop = watch_stop_signals()?;
    let Plan {
        overrides,
        scene,
        path,
        selected,
        shard,
        threads,
        output,
    } = plan(&args)?;
    refuse_another_scenes_folder(&output.directory, &scene.file)?;
    let cache_file = match &args.cache {
        Some(file) => Some(read_cache_file(file, &scene)?),
        None => None,
    };
    let cam = &scene.camera;
    // The poses are solved over the selection's hull: their cost follows
    // what is rendered.
    let range = selected[0]..selected[selected.len() - 1] + 1;
    let (mesh, placement) = load_mesh(&scene)?;
    if output.directory.exists() && !output.directory.is_dir() {
        // Said before the mesh's BVH is built, as ensure_writable_dir says it.
        ensure_writable_dir(&output.directory, "output directory")?;
    }
    let fingerprints = scene_fingerprints(&scene, output.format)?;
    let mine: Vec<usize> = selected.iter().copied().filter(|&f| shard.owns(f)).collect();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    let todo = if args.resume {
        pool.install(|| not_up_to_date(&mine, &output, &fingerprints))
    } else {
        mine.clone()
    };
    pool.install(|| refuse_foreign_frames(&output, &todo))?;

    let range_samples = frame_samples_of(&scene, &path, range.clone());
    let sample_of = |frame: usize| &range_samples[frame - range.start];
    let chosen: Vec<FrameSample> = selected.iter().map(|&f| *sample_of(f)).collect();
    let line = start_line(&scene, &mesh, &chosen, &output.directory);
    let mut warnings = super::mesh_warnings(&scene, &path, &mesh, &chosen);
    warnings.extend(leftover_frames(&output, cam.frames));
    let facts = mesh_record(&scene, &mesh, placement);
    super::release_free_memory();
    let planning = Instant::now();
    let mut renderer = pool.install(|| Renderer::new(mesh, scene.render.clone()));
    super::release_free_memory();
    renderer.keep_passes(keeps_passes(&output));
    // A cache file baked for something else is refused here, before
    // anything is written.
    let loaded = plan_cache(&pool, &renderer, &scene, &path, cache_file.as_ref())?;
    let planned = planning.elapsed() - renderer.build_time;

    ensure_writable_dir(&output.directory, "output directory")?;
    let pass_dirs: Vec<PathBuf> = if output.dataset_passes {
        [dataset::DEPTH_DIR, dataset::MASK_DIR]
            .map(|d| output.directory.join(d))
            .into()
    } else {
        Vec::new()
    };
    for dir in &pass_dirs {
        ensure_writable_dir(dir, "dataset pass folder")?;
    }
    // Leftovers of killed runs: never complete, never under a final name.
    // Another render may be writing into this folder: keep what is its.
    for dir in std::iter::once(&output.directory).chain(&pass_dirs) {
        for f in stale_temporary_files(dir) {
            let _ = std::fs::remove_file(f);
        }
    }
    if !args.json && !args.quiet {
        eprintln!("{line}");
    }
    for w in warnings {
        eprintln!("warning: {w}");
    }
    let progress = Progress::new(todo.len() as u64, args.quiet || args.json);
    let start = Instant::now();
    let poses = todo.iter().map(|&f| sample_of(f).pose);
    bake_views(&pool, &renderer, poses, &progress, &stop, args.json);
    let baked = start.elapsed();
    let bake = planned + baked;
    let mut rays = RayCounts::default();
    let encoding = FrameEncoding {
        format: output.format,
        png: PngStyle {
            background: scene.output.background,
            view: output.view_transform,
            bits: output.png_bits,
        },
        exr_compression: output.exr_compression,
    };
    let depth_scale = output
        .dataset_passes
        .then(|| super::dataset_depth_scale(&scene, &path, renderer.mesh()));
    let (send, writer) = spawn_writer(output.clone(), fingerprints.clone(), encoding, depth_scale, shard);
    let mut done = Vec::new();
    let mut timings = Vec::new();
    for &frame in &todo {
        if stop.load(Ordering::SeqCst) != 0 {
            break;
        }
        let pose = sample_of(frame).pose;
        let frame_start = Instant::now();
        let (image, counts) = pool.install(|| renderer.render(frame, pose));
        let render_s = frame_start.elapsed().as_secs_f64();
        timings.push(FrameTiming {
            frame,
            render_s,
            mrays_per_s: total_rays(&counts) / render_s.max(1e-9) / 1e6,
        });
        rays += counts;
        if send.send((frame, image, frame_facts(&scene, frame, pose))).is_err() {
            break; // the writer failed; its error is reported below
        }
        done.push(frame);
        let elapsed = start.elapsed();
        let framing = elapsed - baked;
        progress.frame_done(elapsed, framing, &rays);
        if args.json {
            json_line(&serde_json::json!({
                "event": "frame",
                "frame": frame,
                "file": output.file_name(frame),
                "done": done.len(),
                "total": todo.len(),
                "elapsed_s": elapsed.as_secs_f64(),
                "eta_s": report::time_left(framing, done.len() as u64, todo.len() as u64),
                "mrays_per_s": total_rays(&rays) / framing.as_secs_f64().max(1e-9) / 1e6,
            }));
        }
    }
    drop(send);
    writer.join().expect("the writer thread does not panic")?;
    let interrupted = done.len() < todo.len();
    // The manifest lists what is on disk: kept frames and those just written.
    let skipped: std::collections::HashSet<usize> = todo[done.len()..].iter().copied().collect();
    let rendered: Vec<FrameRecord> = mine
        .iter()
        .filter(|f| !skipped.contains(f))
        .map(|&frame| FrameRecord {
            file: output.file_name(frame),
            fingerprint: fingerprints.frame(frame),
            pose: FramePose::new(sample_of(frame), cam.fps),
        })
        .collect();
    let wall = planned + start.elapsed();
    progress.finish();

    let manifest = Manifest::new(
        &scene,
        &path,
        super::override_texts(&overrides),
        output.format,
        facts,
        rendered,
        RunRecord {
            host: gethostname::gethostname().to_string_lossy().into_owned(),
            cpu: RunRecord::cpu_model(),
            threads,
            shard: if shard == Shard::WHOLE {
                "all".into()
            } else {
                format!("{}/{}", shard.index, shard.count)
            },
            wall_s: wall.as_secs_f64(),
            frames: timings,
        },
    );
    write_bytes_atomically(&output.directory.join(Manifest::file_name(shard)), &manifest.to_json())?;
    report(
        &args,
        &scene,
        &Tally {
            rendered: done.len(),
            kept: mine.len() - todo.len(),
            interrupted,
            wall,
            rays,
            build: renderer.build_time,
            threads,
            cache: renderer.cache_stats().map(|(rays, points)| CacheTally {
                points,
                rays,
                bake,
                loaded: cache_file.as_ref().map(|c| (c.path.clone(), loaded)),
            }),
        },
        &output.directory,
    );
    Ok(if interrupted {
        stopped(stop.load(Ordering::SeqCst) as i32, done.len(), todo.len())
    } else {
        ExitCode::SUCCESS
    })
}

/// A shading cache file as `--cache` names it, read whole.
struct CacheFile {
    path: PathBuf,
    bytes: Vec<u8>,
}

/// Read `--cache FILE` for `scene`, before anything else is done.
fn read_cache_file(path: &std::path::Path, scene: &Scene) -> anyhow::Result<CacheFile> {
    if scene.render.estimator != Estimator::Cached {
        anyhow::bail!(
            "--cache {}: scene {} sets render.estimator = \"brute-force\", which uses no shading cache",
            path.display(),
            scene.file.display()
        );
    }
    let bytes = std::fs::read(path).with_context(|| format!("--cache {}: cannot read the file", path.display()))?;
    // What can be checked before the mesh is read; what it was baked for
    // is checked once the cache is planned.
    check_cache_file(&bytes).map_err(|e| cache_file_error(path, scene, e))?;
    Ok(CacheFile {
        path: path.to_path_buf(),
        bytes,
    })
}

/// Plan the renderer's shading cache from poses spread over the whole path,
/// so that every run of the scene plans the same lattices whichever frames
/// it renders, and fill it from `file`: the number of points it held.
fn plan_cache(
    pool: &rayon::ThreadPool,
    renderer: &Renderer,
    scene: &Scene,
    path: &CameraPath,
    file: Option<&CacheFile>,
) -> anyhow::Result<usize> {
    if !renderer.caches_shading() {
        return Ok(0);
    }
    pool.install(|| renderer.plan_cache(&spread_poses(scene, path, CACHE_PLAN_POSES)));
    let Some(file) = file else { return Ok(0) };
    renderer
        .load_cache_file(&file.bytes)
        .map_err(|e| cache_file_error(&file.path, scene, e))
}

/// The message for a cache file that cannot be used, in the scene's words.
fn cache_file_error(file: &std::path::Path, scene: &Scene, e: CacheFileError) -> anyhow::Error {
    let again = format!(
        "bake it again: flyby bake {} --output {}",
        scene.file.display(),
        file.display()
    );
    let why = match e {
        CacheFileError::Mismatch {
            baked_from,
            mut differs,
        } => {
            // The plan follows the mesh and the lights too: it names the
            // camera only when nothing else differs.
            if differs.len() > 1 {
                differs.retain(|d| *d != "plan");
            }
            let what: Vec<&str> = differs
                .iter()
                .map(|d| match *d {
                    "geometry" => "another mesh (mesh.path, mesh.radius, its placement)",
                    "shading" => "other shading (render.sky, render.ambient_occlusion, render.ground, render.ground_color, render.seed, [[render.light]])",
                    _ => "another camera path or frame (the camera's keys, camera.fov_y_deg, render.width, render.height)",
                })
                .collect();
            format!("it was baked from {baked_from} for {}", what.join("; "))
        }
        CacheFileError::NotACache => {
            return anyhow::anyhow!(
                "--cache {}: it is not a flyby shading cache; `flyby bake {}` writes one",
                file.display(),
                scene.file.display()
            );
        }
        e => e.to_string(),
    };
    anyhow::anyhow!("--cache {}: {why}; {again}", file.display())
}

/// Refuse a folder whose manifest is another scene's: its frames, its
/// manifest and its shading cache would be replaced by this scene's (two
/// scenes left to the default `out`, say). The scene counts as the same by
/// its file's name, so that an edited scene renders over its own frames
/// and farm nodes that mount the scene at different paths share a folder.
pub(super) fn refuse_another_scenes_folder(dir: &std::path::Path, scene_file: &std::path::Path) -> anyhow::Result<()> {
    for file in Manifest::find(dir).unwrap_or_default() {
        let Ok(m) = Manifest::read(&file) else {
            continue;
        };
        let theirs = std::path::Path::new(&m.scene_file);
        // The name after the last separator of either kind: a manifest
        // written on Windows names its scene with backslashes.
        let their_name = m.scene_file.rsplit(['/', '\\']).next().map(std::ffi::OsStr::new);
        if their_name != scene_file.file_name() && !super::same_file(theirs, scene_file) {
            anyhow::bail!(
                "output directory {}: it holds a render of {} ({}); give {} a folder of its own \
                 (output.directory in the scene, or --output), or remove that render first",
                dir.display(),
                m.scene_file,
                file.display(),
                scene_file.display()
            );
        }
    }
    Ok(())
}

/// Refuse to write over a file under one of `frames`' names (a frame or
/// its dataset passes) in a folder that is not a flyby render's (no
/// manifest, no journal): a file flyby did not write there is the user's.
/// In a render's folder every frame name is flyby's, and a frame that does
/// not decode or carries no fingerprint is rendered again (`--resume`).
fn refuse_foreign_frames(output: &OutputSettings, frames: &[usize]) -> anyhow::Result<()> {
    let dir = &output.directory;
    let journals = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .any(|e| is_journal_name(&e.file_name().to_string_lossy()));
    if journals || !Manifest::find(dir).unwrap_or_default().is_empty() {
        return Ok(());
    }
    let foreign = frames.par_iter().find_map_first(|&frame| {
        output.files_with_formats(frame).into_iter().find_map(|(name, format)| {
            let file = dir.join(name);
            let why = if file.is_dir() {
                "it is a folder"
            } else if !file.exists() {
                return None;
            } else {
                match read_fingerprint(&file, format) {
                    Ok(Some(_)) => return None,
                    Ok(None) => "it carries no flyby fingerprint",
                    Err(_) => "it does not decode as the frame's format",
                }
            };
            Some((file, why))
        })
    });
    match foreign {
        Some((file, why)) => anyhow::bail!(
            "output directory {}: {} is not a frame that flyby wrote ({why}), and this render would \
             replace it; move it away, or render into a folder of its own (--output DIR)",
            dir.display(),
            file.display()
        ),
        None => Ok(()),
    }
}

/// The warning for frame files in the folder, named by the scene's
/// pattern (in either format), that are not this sequence's: an earlier
/// render's of a longer sequence, or in another format. They stay, as
/// frames outside a render's range always do, but a video made of the
/// folder would take them in.
fn leftover_frames(output: &OutputSettings, frames: usize) -> Option<String> {
    let mut left: Vec<String> = std::fs::read_dir(&output.directory)
        .ok()?
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|name| {
            output
                .frame_index_of(name)
                .is_some_and(|i| i >= frames || *name != output.file_name(i))
                && output.directory.join(name).is_file()
        })
        .collect();
    left.sort();
    let (first, last) = (left.first()?, left.last()?);
    Some(format!(
        "{} holds {} frame file{} that are not this sequence's (beyond its {frames} frames, or in another format: {}); \
         remove {} before making a video of the folder",
        output.directory.display(),
        left.len(),
        if left.len() == 1 { "" } else { "s" },
        if left.len() == 1 {
            first.clone()
        } else {
            format!("{first} … {last}")
        },
        if left.len() == 1 { "it" } else { "them" },
    ))
}

/// Bake what the pixel centres of each of `poses` see into the shading
/// cache, with progress, until a stop signal.
fn bake_views(
    pool: &rayon::ThreadPool,
    renderer: &Renderer,
    poses: impl ExactSizeIterator<Item = CameraPose>,
    progress: &Progress,
    stop: &AtomicUsize,
    json: bool,
) {
    if !renderer.caches_shading() {
        return;
    }
    let (total, start) = (poses.len(), Instant::now());
    let poses: Vec<CameraPose> = poses.collect();
    // The views in parallel as well as each view's rows: one view at a
    // time left a core idle at the end of each. The values do not depend
    // on the order (each point is seeded by itself). Progress is reported
    // here, as the views finish.
    let (send, finished) = mpsc::channel::<()>();
    std::thread::scope(|scope| {
        scope.spawn(move || {
            pool.install(|| {
                poses.par_iter().for_each_with(send, |send, &pose| {
                    if stop.load(Ordering::SeqCst) == 0 {
                        renderer.bake(pose);
                        let _ = send.send(());
                    }
                })
            })
        });
        for (k, ()) in finished.iter().enumerate() {
            progress.view_baked(k + 1, total, start.elapsed(), json);
        }
    });
}

/// Of `frames`, those whose file does not pass the check `verify` makes:
/// what `--resume` renders again.
fn not_up_to_date(frames: &[usize], output: &OutputSettings, fingerprints: &FingerprintBase) -> Vec<usize> {
    frames
        .par_iter()
        .copied()
        .filter(|&f| check_frame_files(&output.directory, output, f, &fingerprints.frame(f)) != FrameState::Ok)
        .collect()
}

/// The manifest's record of the mesh as placed.
fn mesh_record(scene: &Scene, mesh: &Mesh, placement: Placement) -> MeshRecord {
    MeshRecord {
        file: scene.mesh.path.display().to_string(),
        triangles: mesh.indices.len(),
        bounding_radius: mesh.bounding_radius(),
        normals: if mesh.file_normals {
            "from the file"
        } else {
            "computed (area-weighted)"
        },
        placement,
    }
}

/// A frame on its way to its file, with what its EXR header records.
type Finished = (usize, FrameImage, FrameFacts);

/// The thread that encodes and writes frames, so that the renderer goes on
/// with the next frame meanwhile; each frame enters the journal once it is
/// complete under its name.
fn spawn_writer(
    output: OutputSettings,
    fingerprints: FingerprintBase,
    encoding: FrameEncoding,
    depth_scale: Option<f64>,
    shard: Shard,
) -> (mpsc::SyncSender<Finished>, std::thread::JoinHandle<anyhow::Result<()>>) {
    let (send, receive) = mpsc::sync_channel::<Finished>(1);
    let writer = std::thread::spawn(move || -> anyhow::Result<()> {
        for (frame, image, facts) in receive {
            let name = output.file_name(frame);
            let file = output.directory.join(&name);
            let fingerprint = fingerprints.frame(frame);
            // The passes first: a frame under its name has its passes.
            if let (Some(names), Some(scale)) = (output.pass_names(frame), depth_scale) {
                let [depth, mask] = names.map(|n| output.directory.join(n));
                dataset::write_passes(&image, scale, &fingerprint, [&depth, &mask])?;
            }
            write_frame(&file, &encoding, &image, &facts, &fingerprint)?;
            let entry = JournalEntry {
                frame,
                file: name,
                fingerprint,
            };
            journal_append(&output.directory, shard, &entry).context("writing the frame journal")?;
        }
        Ok(())
    });
    (send, writer)
}

/// Say that `signal` stopped the run after `done` of `todo` frames; the
/// exit code is the shell's for the signal.
fn stopped(signal: i32, done: usize, todo: usize) -> ExitCode {
    let name = STOP_SIGNALS
        .iter()
        .find(|(s, _)| *s == signal)
        .map_or("a signal", |(_, n)| n);
    eprintln!("interrupted by {name}: {done} of {todo} frames rendered and kept; --resume renders the rest");
    ExitCode::from(u8::try_from(128 + signal).unwrap_or(1))
}

/// The shard the flags ask for: `--shard I/N`, `--shard-from-env`, or the whole sequence.
fn shard_of(args: &RenderArgs) -> anyhow::Result<Shard> {
    Ok(match (&args.shard, args.shard_from_env) {
        (Some(s), _) => Shard::parse(s).map_err(|e| anyhow::anyhow!("--shard {s}: {e}"))?,
        (None, true) => shard_from_env(
            |k| std::env::var(k).ok(),
            args.shard_count.map(|n| usize::try_from(n).unwrap_or(usize::MAX)),
        )
        .map_err(|e| match e {
            ShardError::NoCount { .. } => anyhow::anyhow!(
                "--shard-from-env: {e}: pass --shard-count N or set FLYBY_SHARD_COUNT (the number of shards of the whole sequence)"
            ),
            e => anyhow::anyhow!("--shard-from-env: {e}"),
        })?,
        (None, false) => Shard::WHOLE,
    })
}

/// Whether the renderer keeps the compositing passes: EXR frames carry
/// them, and the dataset passes' mask is one; plain PNG frames need none.
fn keeps_passes(output: &OutputSettings) -> bool {
    output.format.carries_passes() || output.dataset_passes
}

/// What an EXR frame's header records of frame `frame`, seen from `pose`.
fn frame_facts(scene: &Scene, frame: usize, pose: CameraPose) -> FrameFacts {
    let intrinsics = scene.intrinsics();
    let r = &scene.render;
    FrameFacts {
        frame,
        fps: scene.camera.fps,
        world_to_camera: world_to_camera(&pose),
        world_to_ndc: world_to_ndc(&pose, r.fov_y, r.width, r.height),
        fov_deg: [intrinsics.fov_x_deg, intrinsics.fov_y_deg],
    }
}
