//! `flyby check-roll`: roll stability of a scene's camera, a pose file or
//! a rendered frame sequence.

use super::frame_files;
use super::{ConventionFlag, load_scene};
use anyhow::{Context, bail};
use flyby::image_roll::{BUNDLE_REACH, Beside, GrayFrame, Prepared, SpinMethod, TurnEstimate};
use flyby::path::OrientationMode;
use flyby::poses::file::read as read_pose_file;
use flyby::poses::frame_samples_of;
use flyby::roll::{self, FrameRoll, Inconclusive, PoseSample, Promise, RollSummary, Thresholds, Violation};
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct CheckRollArgs {
    /// A scene (.toml), a pose file (.csv or .json; layouts in docs/interchange.md) or
    /// a folder of rendered PNG or EXR frames (read in natural file-name order).
    input: PathBuf,
    /// Largest spin about the view axis allowed between consecutive frames,
    /// degrees: "does my camera twist?" [default for pose files and images
    /// without a render's manifest: 0.1; for a scene or a render's frames
    /// not checked unless given]
    #[arg(long)]
    max_spin_deg: Option<f64>,
    /// A scene whose path promises the least spin (orientation rmdf,
    /// rmdf-closed, zero-spin), or the frames of any scene's render: the
    /// largest spin per frame allowed beyond what the path means to turn
    /// between them, degrees [default for a scene: 0.01; for a render's
    /// frames: 0.1]
    #[arg(long)]
    max_extra_spin_deg: Option<f64>,
    /// Largest horizon tilt allowed, degrees: "does my horizon stay level?"
    /// [default for a scene with orientation = "level": 0.01; otherwise not
    /// checked unless given]
    #[arg(long)]
    max_tilt_deg: Option<f64>,
    /// Largest angle allowed between the view direction and the object, degrees.
    #[arg(long, default_value_t = 0.01)]
    max_aim_deg: f64,
    /// Largest roll of the last frame against the first allowed for a closed
    /// path, degrees: "does my loop close without a jump?" [default for a
    /// scene: 0.01; for pose files not checked unless given]
    #[arg(long)]
    max_net_roll_deg: Option<f64>,
    /// Frames from another renderer: the camera's vertical field of view,
    /// degrees (flyby's own frames carry it in manifest.json).
    #[arg(long, conflicts_with = "fov_x_deg")]
    fov_y_deg: Option<f64>,
    /// Frames from another renderer: the camera's horizontal field of view,
    /// degrees (Blender's "Field of View" with the sensor fit horizontal).
    #[arg(long)]
    fov_x_deg: Option<f64>,
    /// Camera axes of a pose file from another tool.
    #[arg(long, value_enum, default_value_t = ConventionFlag::Gl)]
    convention: ConventionFlag,
    /// Print one JSON document instead of the table.
    #[arg(long)]
    json: bool,
    /// With a scene as input: overrides of its keys.
    #[command(flatten)]
    overrides: super::SceneOverrides,
}

/// A keyframe's miss of its prescribed orientation.
#[derive(Clone, Copy, Serialize)]
struct KeyframeMiss {
    keyframe: usize,
    miss_deg: f64,
}

/// The spin a frame sequence of pose files or images may have by default
/// (degrees per frame): a turn of the image that a viewer hardly notices.
const DEFAULT_MAX_SPIN_DEG: f64 = 0.1;
/// A least-spin scene's tolerance for spin beyond the path's (degrees):
/// far below what shows, far above the rounding of the path's own spin
/// summed along a step (under 1e-6°).
const DEFAULT_MAX_EXTRA_SPIN_DEG: f64 = 0.01;
/// The same for a render's frames: what a viewer hardly notices, as
/// [`DEFAULT_MAX_SPIN_DEG`]; the images measure to about 0.01° with depth
/// and 0.03°–1° without, so the poses' 0.01° would leave them inconclusive.
const DEFAULT_IMAGES_MAX_EXTRA_SPIN_DEG: f64 = DEFAULT_MAX_SPIN_DEG;
/// A level promise's tilt tolerance (degrees): far below what shows, far
/// above the path's rounding.
const LEVEL_TILT_TOL_DEG: f64 = 0.01;
/// A closed scene path's seam tolerance (degrees).
const NET_ROLL_TOL_DEG: f64 = 0.01;
/// How far a prescribed keyframe orientation may be missed (degrees): the
/// solver meets them to rounding.
const KEYFRAME_MISS_TOL_DEG: f64 = 1e-6;

#[derive(Serialize)]
struct Report<'a> {
    input: String,
    /// "scene", "poses" or "images".
    source: &'static str,
    /// What a scene's path promises (its orientation mode's), and the
    /// keyframes' misses of their prescribed orientations (degrees).
    #[serde(skip_serializing_if = "Option::is_none")]
    promise: Option<Promise>,
    #[serde(skip_serializing_if = "Option::is_none")]
    orientation: Option<&'static str>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    keyframe_misses: Vec<KeyframeMiss>,
    /// Images: the vertical field of view the frames were measured with,
    /// degrees, and where it came from.
    #[serde(skip_serializing_if = "Option::is_none")]
    fov_y_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    fov_source: Option<String>,
    thresholds: Thresholds,
    ok: bool,
    /// Whether some frame's interval straddles a threshold (and none is
    /// exceeded): exit code 3.
    inconclusive: bool,
    violations: &'a [Violation],
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    inconclusive_frames: &'a [Inconclusive],
    summary: RollSummary,
    frames: &'a [FrameRoll],
}

pub fn run(args: CheckRollArgs) -> anyhow::Result<ExitCode> {
    assess(&args, |report| {
        if args.json {
            println!("{}", serde_json::to_string_pretty(report)?);
        } else {
            print_table(report);
        }
        Ok(if report.ok {
            ExitCode::SUCCESS
        } else if report.inconclusive {
            ExitCode::from(INCONCLUSIVE_EXIT)
        } else {
            ExitCode::from(1)
        })
    })
}

/// The JSON report `check-roll INPUT --json` prints, with the default
/// thresholds, and `overrides` (`KEY=VALUE`) of a scene's keys.
pub fn json_report(input: &Path, overrides: &[String]) -> anyhow::Result<serde_json::Value> {
    #[derive(clap::Parser)]
    struct Command {
        #[command(flatten)]
        args: CheckRollArgs,
    }
    let mut argv = vec!["check-roll".into(), input.as_os_str().to_owned()];
    for o in overrides {
        argv.extend(["--set".into(), o.into()]);
    }
    let command = <Command as clap::Parser>::try_parse_from(argv)?;
    assess(&command.args, |report| Ok(serde_json::to_value(report)?))
}

/// Check `args.input` as `args` say and hand the report to `then`.
fn assess<T>(args: &CheckRollArgs, then: impl FnOnce(&Report) -> anyhow::Result<T>) -> anyhow::Result<T> {
    for (name, v) in [
        ("--max-spin-deg", args.max_spin_deg),
        ("--max-extra-spin-deg", args.max_extra_spin_deg),
        ("--max-tilt-deg", args.max_tilt_deg),
        ("--max-aim-deg", Some(args.max_aim_deg)),
        ("--max-net-roll-deg", args.max_net_roll_deg),
    ] {
        if let Some(v) = v
            && !(v.is_finite() && v >= 0.0)
        {
            bail!("{name} {v}: a threshold is a number of degrees ≥ 0");
        }
    }
    if !args.input.exists() {
        bail!("{}: no such file or folder", args.input.display());
    }
    let overrides = args.overrides.list()?;
    let is_scene = args.input.extension().is_some_and(|e| e == "toml");
    if let (Some(o), false) = (overrides.first(), is_scene) {
        bail!(
            "{}: overrides a scene key, but {} is not a scene (.toml)",
            o.label,
            args.input.display()
        );
    }
    if !args.input.is_dir()
        && let Some(flag) = [("--fov-y-deg", args.fov_y_deg), ("--fov-x-deg", args.fov_x_deg)]
            .iter()
            .find_map(|(name, v)| v.map(|_| *name))
    {
        bail!(
            "{flag}: gives the field of view of a folder of frames, but {} is not a folder",
            args.input.display()
        );
    }
    let mut promise = None;
    let mut orientation = None;
    let mut keyframe_misses = Vec::new();
    let mut fov = None;
    let (source, frames, net) = if args.input.is_dir() {
        let files = frame_list(&args.input)?;
        let (fov_y, from, record) = field_of_view(args, &files[0])?;
        fov = Some((fov_y, from));
        let mut frames = from_images(&files, fov_y.to_radians())?;
        // The render's own scene says what the path means to turn: the
        // images are judged against that promise, as the poses are.
        if let Some((scene, path)) = record.as_ref().and_then(rendered_scene) {
            let samples = frame_samples_of(&scene, &path, 0..scene.camera.frames);
            let mode = path.mode;
            if frames.iter().all(|f| f.frame < samples.len()) {
                orientation = Some(mode.name());
                // A level path's horizon shows only in the frames' depth;
                // without it, its frames are held only to the turn its
                // poses make. Every frame is held to that turn, so that
                // frames whose ground is out of view are judged too.
                promise = Some(match mode {
                    OrientationMode::Level if frames.iter().any(|f| f.tilt_deg.is_some()) => Promise::Level,
                    OrientationMode::Level => Promise::PathSpin,
                    _ => Promise::LeastSpin,
                });
                let mut before = frames[0].frame;
                for f in &mut frames {
                    f.intended_spin_deg = Some(intended_spin(&path, samples[before].t, samples[f.frame].t));
                    before = f.frame;
                }
            }
        }
        // A level check that cannot be made must not read as passed.
        if let Some(limit) = args.max_tilt_deg
            && frames.iter().all(|f| f.tilt_deg.is_none())
        {
            bail!(
                "--max-tilt-deg {limit}: no frame in {} shows its horizon; the tilt is read off the ground in the frames' \
                 depth (EXR frames, or output.dataset_passes = true), with render.ground = true",
                args.input.display()
            );
        }
        ("images", frames, None)
    } else {
        let (source, poses, intended) = match args.input.extension().and_then(|e| e.to_str()) {
            Some("toml") => {
                let (scene, path) = load_scene(&args.input, &overrides)?;
                let frames = scene.camera.frames;
                let samples = frame_samples_of(&scene, &path, 0..frames);
                let poses: Vec<PoseSample> = samples.iter().map(PoseSample::from).collect();
                let mode = path.mode;
                orientation = Some(mode.name());
                promise = Some(match mode {
                    OrientationMode::Level => Promise::Level,
                    _ => Promise::LeastSpin,
                });
                keyframe_misses = path
                    .keyframe_misses()
                    .into_iter()
                    .map(|(keyframe, m)| KeyframeMiss {
                        keyframe,
                        miss_deg: m.to_degrees(),
                    })
                    .collect();
                let intended: Option<Vec<f64>> = (mode != OrientationMode::Level).then(|| {
                    samples
                        .iter()
                        .enumerate()
                        .map(|(i, s)| intended_spin(&path, samples[i.saturating_sub(1)].t, s.t))
                        .collect()
                });
                ("scene", poses, intended)
            }
            _ => ("poses", read_pose_file(&args.input, args.convention.into())?, None),
        };
        let mut frames = roll::from_poses(&poses);
        if let Some(intended) = intended {
            for (f, i) in frames.iter_mut().zip(intended) {
                f.intended_spin_deg = Some(i);
            }
        }
        (source, frames, roll::net_roll(&poses))
    };
    let scene = source == "scene";
    let thresholds = Thresholds {
        // Without a promise to judge, the spin itself is.
        max_spin_deg: args.max_spin_deg.or(promise.is_none().then_some(DEFAULT_MAX_SPIN_DEG)),
        // A render's frames are held to their path's turn whatever it promises.
        max_extra_spin_deg: (promise == Some(Promise::LeastSpin) || (promise.is_some() && source == "images")).then(
            || {
                args.max_extra_spin_deg.unwrap_or(if source == "images" {
                    DEFAULT_IMAGES_MAX_EXTRA_SPIN_DEG
                } else {
                    DEFAULT_MAX_EXTRA_SPIN_DEG
                })
            },
        ),
        max_tilt_deg: args
            .max_tilt_deg
            .or((promise == Some(Promise::Level)).then_some(LEVEL_TILT_TOL_DEG)),
        // Images carry no aim; the check applies to poses.
        max_aim_deg: (source != "images").then_some(args.max_aim_deg),
        max_net_roll_deg: args.max_net_roll_deg.or(scene.then_some(NET_ROLL_TOL_DEG)),
    };
    let summary = roll::summarize(&frames, net);
    let mut violations = roll::check(&frames, &summary, &thresholds);
    for m in &keyframe_misses {
        if m.miss_deg.abs() > KEYFRAME_MISS_TOL_DEG {
            violations.push(Violation {
                measure: "keyframe orientation",
                value_deg: m.miss_deg.abs(),
                limit_deg: KEYFRAME_MISS_TOL_DEG,
                frame: None,
            });
        }
    }
    let inconclusive = roll::inconclusive(&frames, &thresholds);
    let report = Report {
        input: args.input.display().to_string(),
        source,
        promise,
        orientation,
        keyframe_misses,
        fov_y_deg: fov.as_ref().map(|f| f.0),
        fov_source: fov.map(|f| f.1),
        thresholds,
        ok: violations.is_empty() && inconclusive.is_empty(),
        inconclusive: violations.is_empty() && !inconclusive.is_empty(),
        violations: &violations,
        inconclusive_frames: &inconclusive,
        summary,
        frames: &frames,
    };
    then(&report)
}

/// Short steps over which a least-spin path's own spin between two frames
/// is summed. The twist of one long step is not the spin along it: the two
/// differ by a term of third order in the step (on scenes/bunny.toml at 12
/// frames, 0.012° a frame; at 8, 0.048°), which belongs to the frames'
/// spacing, not to the path. Summed over `n` steps it falls as `1/n²`, so
/// sums over 32 and 64 steps extrapolate (Richardson) to well under 1e-6°.
const SPIN_STEPS: u32 = 32;

/// What the path means to turn between its samples at `before` and `t`
/// (degrees), as the twist of those two frames would read were the path
/// exactly what it promises. A level path means the turn its own frames
/// make. A least-spin path means the roll it adds to the RMDF (whose own
/// spin is zero): its frames' twist less whatever spin they make beyond
/// that along the way, summed over short steps.
fn intended_spin(path: &flyby::path::CameraPath, before: f64, t: f64) -> f64 {
    debug_assert!(before <= t, "frames are read in increasing order");
    let orientation = |a: f64| path.pose(a).orientation;
    let whole = roll::twist(orientation(before), orientation(t));
    if path.mode == OrientationMode::Level {
        return whole.to_degrees();
    }
    // Pieces between keyframes, where the spin's rate may change its slope:
    // within each it is smooth, as the extrapolation needs. Each piece's
    // orientations at 2·SPIN_STEPS steps serve both sums.
    let mut cuts = vec![before];
    cuts.extend(path.keyframe_params().iter().copied().filter(|&k| k > before && k < t));
    cuts.push(t);
    let (mut fine, mut coarse) = (0.0, 0.0);
    let n = 2 * SPIN_STEPS;
    for piece in cuts.windows(2) {
        let q: Vec<_> = (0..=n)
            .map(|k| orientation(piece[0] + (piece[1] - piece[0]) * f64::from(k) / f64::from(n)))
            .collect();
        fine += q.windows(2).map(|w| roll::twist(w[0], w[1])).sum::<f64>();
        coarse += q.windows(3).step_by(2).map(|w| roll::twist(w[0], w[2])).sum::<f64>();
    }
    let along = (4.0 * fine - coarse) / 3.0;
    let added = path.added_roll(t) - path.added_roll(before);
    (whole - (along - added)).to_degrees()
}

/// A render folder's manifest, read, and its file.
type Record = (PathBuf, super::manifest::Manifest);

/// The scene a render's manifest records, where it still reads; a warning
/// where it does not.
fn rendered_scene((file, m): &Record) -> Option<(flyby::scene::Scene, flyby::path::CameraPath)> {
    match flyby::scene::Scene::parse(Path::new(&m.scene_file), m.scene_text.clone()) {
        Ok(s) => Some(s),
        Err(e) => {
            eprintln!(
                "warning: {}: its scene does not read ({e}); the frames are judged without the path's intent",
                file.display()
            );
            None
        }
    }
}

/// The exit code when no threshold is exceeded for certain but some
/// frame's interval straddles one.
pub const INCONCLUSIVE_EXIT: u8 = 3;

/// The frame files of a folder (PNG or EXR, one format), in natural order.
fn frame_list(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let files = frame_files::list(dir, &["png", "exr"])
        .with_context(|| format!("{}: cannot list the folder", dir.display()))?;
    let is_exr = |p: &PathBuf| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("exr"));
    if files.iter().any(is_exr) && !files.iter().all(is_exr) {
        bail!(
            "{}: holds both PNG and EXR frames; check one format at a time (move the other to another folder)",
            dir.display()
        );
    }
    if files.len() < 2 {
        bail!(
            "{}: needs at least two PNG or EXR frames to compare, found {}",
            dir.display(),
            files.len()
        );
    }
    Ok(files)
}

/// The vertical field of view of a folder's frames (degrees) and where it
/// came from: the flags, else the folder's render manifest; and that
/// manifest, where it reads.
fn field_of_view(args: &CheckRollArgs, first: &Path) -> anyhow::Result<(f64, String, Option<Record>)> {
    let check = |name: &str, v: f64| -> anyhow::Result<f64> {
        if !(v.is_finite() && v > 0.0 && v < 180.0) {
            bail!("{name} {v}: a field of view is a number of degrees in (0, 180)");
        }
        Ok(v)
    };
    let dir = &args.input;
    let manifest = super::manifest::Manifest::find(dir)
        .unwrap_or_default()
        .into_iter()
        .next();
    let given = if let Some(v) = args.fov_y_deg {
        Some((check("--fov-y-deg", v)?, format!("--fov-y-deg {v}")))
    } else if let Some(v) = args.fov_x_deg {
        let v = check("--fov-x-deg", v)?;
        let (w, h) = image::image_dimensions(first).with_context(|| first.display().to_string())?;
        let half_y = ((0.5 * v).to_radians().tan() * f64::from(h) / f64::from(w)).atan();
        Some(((2.0 * half_y).to_degrees(), format!("--fov-x-deg {v}")))
    } else {
        None
    };
    let Some(file) = manifest else {
        let (v, from) = given.ok_or_else(|| {
            anyhow::anyhow!(
                "{}: no manifest.json to give the camera's field of view; for frames from another renderer pass --fov-y-deg or --fov-x-deg",
                dir.display()
            )
        })?;
        return Ok((v, from, None));
    };
    // A flag needs no readable manifest; it is only compared with one.
    let m = match (super::manifest::Manifest::read(&file), &given) {
        (Ok(m), _) => Some(m),
        (Err(_), Some(_)) => None,
        (Err(e), None) => return Err(e.into()),
    };
    let fov = m
        .as_ref()
        .and_then(|m| m.intrinsics.get("fov_y_deg").and_then(serde_json::Value::as_f64));
    let record = m.map(|m| (file.clone(), m));
    match (given, fov) {
        (Some((v, from)), recorded) => {
            // A flag that contradicts the render's record is most likely a slip.
            if let Some(r) = recorded
                && (r - v).abs() > FOV_AGREE_DEG
            {
                // The record went through radians: shown to a nano-degree.
                let shown = |d: f64| (d * 1e9).round() / 1e9;
                eprintln!(
                    "warning: {from} (a vertical field of view of {}°) overrides the {}° that {} records",
                    shown(v),
                    shown(r),
                    file.display()
                );
            }
            Ok((v, from, record))
        }
        (None, Some(v)) if v.is_finite() && v > 0.0 && v < 180.0 => Ok((v, file.display().to_string(), record)),
        (None, _) => bail!(
            "{}: intrinsics.fov_y_deg is missing or not a field of view; pass --fov-y-deg",
            file.display()
        ),
    }
}

/// A field of view given on the command line agrees with the manifest's
/// within this (degrees): `--fov-x-deg` converts through the aspect.
const FOV_AGREE_DEG: f64 = 1e-6;

/// Frames prepared at a time: enough to keep every core busy, few enough
/// that a long sequence does not have to fit in memory at once.
const WINDOW: usize = 32;

/// The frames, by number, whose adjustment measures the pair `(j, j + 1)`
/// of `total` frames: the pair and [`BUNDLE_REACH`] frames on each side,
/// more on one side where the sequence ends on the other.
fn span(j: usize, total: usize) -> std::ops::Range<usize> {
    let len = 2 + 2 * BUNDLE_REACH;
    let lo = j.saturating_sub(BUNDLE_REACH).min(total.saturating_sub(len));
    lo..(lo + len).min(total)
}

/// The pairs, by their first frame, to measure once frames up to `loaded`
/// (exclusive) of `total` are at hand, the pairs before `next` measured
/// already: those whose whole span is loaded.
fn ready_pairs(next: usize, loaded: usize, total: usize) -> std::ops::Range<usize> {
    let end = (next..total.saturating_sub(1))
        .find(|&j| span(j, total).end > loaded)
        .unwrap_or(total.saturating_sub(1));
    next..end.max(next)
}

/// One step of the images' driver: prepare the frames `load`, measure the
/// pairs `pairs` (by their first frame), then keep the frames from `keep` on.
#[derive(Debug)]
struct Step {
    load: std::ops::Range<usize>,
    pairs: std::ops::Range<usize>,
    keep: usize,
}

/// The driver's steps over `total` frames, [`WINDOW`] frames loaded a step.
fn steps(total: usize) -> Vec<Step> {
    let mut next = 0;
    (0..total)
        .step_by(WINDOW)
        .map(|start| {
            let load = start..(start + WINDOW).min(total);
            let pairs = ready_pairs(next, load.end, total);
            next = pairs.end;
            let keep = span(next, total).start.min(next);
            Step { load, pairs, keep }
        })
        .collect()
}

/// Per-frame spins estimated from the images (PNG or EXR) of a camera of
/// vertical field of view `fov_y` (radians).
fn from_images(files: &[PathBuf], fov_y: f64) -> anyhow::Result<Vec<FrameRoll>> {
    let prepare = |f: &PathBuf| -> anyhow::Result<Prepared> {
        let frame = GrayFrame::load(f).with_context(|| f.display().to_string())?;
        Prepared::new(&frame).with_context(|| f.display().to_string())
    };
    let total = files.len();
    let mut turns: Vec<Option<TurnEstimate>> = vec![None];
    let mut tilts: Vec<Option<f64>> = Vec::new();
    // The frames at hand, from number `first` on: those of the pairs not
    // yet measured and of their spans.
    let mut at_hand: Vec<Prepared> = Vec::new();
    let mut first = 0;
    for step in steps(total) {
        let start = step.load.start;
        // Collected whole, then the first error in file order: the same
        // error whatever thread finished first.
        let window = files[step.load]
            .par_iter()
            .map(prepare)
            .collect::<Vec<_>>()
            .into_iter()
            .collect::<anyhow::Result<Vec<_>>>()?;
        let (w, h) = at_hand.first().unwrap_or(&window[0]).size();
        if let Some((k, p)) = window.iter().enumerate().find(|(_, p)| p.size() != (w, h)) {
            let (pw, ph) = p.size();
            bail!(
                "{}: {pw}×{ph} differs from the first frame's {w}×{h}; all frames must have one size",
                files[start + k].display()
            );
        }
        tilts.extend(window.par_iter().map(|p| p.horizon_tilt(fov_y)).collect::<Vec<_>>());
        at_hand.extend(window);
        let measured = step
            .pairs
            .into_par_iter()
            .map(|i| {
                let frame = |k: usize| &at_hand[k - first];
                let s = span(i, total);
                let before: Vec<&Prepared> = (s.start..i).map(frame).collect();
                let after: Vec<&Prepared> = (i + 2..s.end).map(frame).collect();
                let beside = Beside {
                    before: &before,
                    after: &after,
                };
                frame(i)
                    .camera_turn_to(frame(i + 1), beside, fov_y)
                    .map(Some)
                    .with_context(|| {
                        format!(
                            "{} → {}: too little detail in common to measure the camera's turn",
                            files[i].display(),
                            files[i + 1].display()
                        )
                    })
            })
            .collect::<Vec<_>>()
            .into_iter()
            .collect::<anyhow::Result<Vec<_>>>()?;
        turns.extend(measured);
        at_hand.drain(..step.keep - first);
        first = step.keep;
    }
    Ok(turns
        .into_iter()
        .zip(tilts)
        .zip(frame_files::numbers(files))
        .map(|((t, tilt), frame)| FrameRoll {
            frame,
            spin_deg: t.map_or(0.0, |t| t.spin_deg),
            spin_uncertainty_deg: t.map(|t| t.uncertainty_deg),
            spin_method: t.map(|t| match t.method {
                SpinMethod::Depth => "depth",
                SpinMethod::Camera => "camera",
                SpinMethod::Picture => "picture",
                SpinMethod::PictureUnchecked => "picture-unchecked",
            }),
            spin_may_include_parallax: t.is_some_and(|t| t.method == SpinMethod::PictureUnchecked),
            omega1: None,
            tilt_deg: tilt.map(f64::to_degrees),
            aim_error_deg: None,
            intended_spin_deg: None,
        })
        .collect())
}

fn print_table(r: &Report) {
    let show = |v: Option<f64>, digits: usize| v.map_or("-".to_string(), |x| format!("{x:.digits$}"));
    println!("check-roll {} ({})", r.input, r.source);
    if let (Some(p), Some(o)) = (r.promise, r.orientation) {
        println!("promise of orientation = \"{o}\": {}", p.describe());
    }
    if let (Some(fov), Some(from)) = (r.fov_y_deg, &r.fov_source) {
        println!(
            "camera: vertical field of view {fov}° ({from}); spin = the camera's turn about its view axis, \
             from the frames and their depth (\"depth\"), point tracks (\"camera\") or, where they show \
             no parallax, the whole frames (\"picture\"); tilt from the ground the depth shows"
        );
    }
    println!(
        "{:>6} {:>12} {:>10} {:>17} {:>12} {:>14} {:>10} {:>10}",
        "frame", "spin °", "± °", "from", "intended °", "ω₁ rad/t", "tilt °", "aim °"
    );
    for f in r.frames {
        println!(
            "{:>6} {:>12.6} {:>10} {:>17} {:>12} {:>14} {:>10} {:>10}",
            f.frame,
            f.spin_deg,
            show(f.spin_uncertainty_deg, 4),
            f.spin_method.unwrap_or("-"),
            show(f.intended_spin_deg, 6),
            show(f.omega1, 9),
            show(f.tilt_deg, 4),
            show(f.aim_error_deg, 6)
        );
    }
    let s = &r.summary;
    let unchecked = r.frames.iter().filter(|f| f.spin_may_include_parallax).count();
    println!(
        "summary: {} frames; spin per frame max {:.6}°, mean {:.6}°, total {:.4}°{}; tilt max {}°, mean {}°; aim error max {}°; {}",
        s.frames,
        s.max_abs_spin_deg,
        s.mean_abs_spin_deg,
        s.total_spin_deg,
        // The intervals of the picture's turns do not count the parallax they may hold.
        s.total_spin_uncertainty_deg
            .map(|u| match unchecked {
                0 => format!(" ± {u:.4}°"),
                n => format!(" ± {u:.4}° (parallax aside: {n} of its spins may include it)"),
            })
            .unwrap_or_default(),
        show(s.max_abs_tilt_deg, 4),
        show(s.mean_abs_tilt_deg, 4),
        show(s.max_aim_error_deg, 6),
        match s.net_roll_deg {
            Some(n) => format!("closed path, net roll {n:.4}°"),
            None => "not a closed path".into(),
        }
    );
    for m in &r.keyframe_misses {
        println!(
            "keyframe {}: {:.9}° from its prescribed orientation",
            m.keyframe, m.miss_deg
        );
    }
    if r.ok {
        match r.promise {
            Some(_) => println!("ok: the camera keeps its promise"),
            None => println!("ok: within the thresholds"),
        }
    }
    if unchecked > 0 {
        println!(
            "note: {unchecked} frames are \"picture-unchecked\": too few point tracks to tell the camera's turn from parallax; \
             their spin is the whole picture's turn and decides no failure (frames with depth, more detail, larger or closer frames help)"
        );
    }
    let tracked = r.frames.iter().filter(|f| f.spin_method == Some("camera")).count();
    if tracked > 0 {
        println!(
            "note: {tracked} frames are from point tracks, which on a moving camera read to hundredths of a degree \
             over detailed surfaces and to tenths or worse over smooth ones; \
             frames with depth (EXR, or output.dataset_passes) read to about 0.01°"
        );
    }
    if r.source == "images" {
        let gaps: Vec<String> = r
            .frames
            .windows(2)
            .filter(|w| w[1].frame > w[0].frame + 1)
            .map(|w| match (w[0].frame + 1, w[1].frame - 1) {
                (a, b) if a == b => a.to_string(),
                (a, b) => format!("{a}–{b}"),
            })
            .collect();
        if !gaps.is_empty() {
            println!(
                "note: the frame numbers skip {} (not in the folder); the spin of the frame after a gap is the turn over it",
                gaps.join(", ")
            );
        }
    }
    for i in r.inconclusive_frames {
        let frame = r.frames.iter().find(|f| f.frame == i.frame);
        let (verb, why) = if frame.is_some_and(|f| f.spin_may_include_parallax) {
            // Wholly past the limit or across it, the picture's turn cannot fail a frame.
            if i.value_deg.abs() - i.uncertainty_deg > i.limit_deg {
                ("is wholly past", "but may include parallax")
            } else {
                ("reaches past", "but may include parallax")
            }
        } else if frame.is_some_and(|f| f.spin_method == Some("depth")) {
            ("straddles", "render more samples or larger frames to narrow it")
        } else {
            (
                "straddles",
                "render more samples, larger frames or frames with depth to narrow it",
            )
        };
        println!(
            "INCONCLUSIVE: frame {} {} {:.4}° ± {:.4}° {verb} {:.4}° ({why})",
            i.frame,
            i.measure,
            i.value_deg,
            i.uncertainty_deg,
            // The limit on the value's side: the end of it the interval reaches.
            i.limit_deg.copysign(i.value_deg)
        );
    }
    for v in r.violations {
        println!(
            "FAIL: {} {:.6}° exceeds {:.6}°{}",
            v.measure,
            v.value_deg,
            v.limit_deg,
            v.frame.map(|f| format!(" (worst at frame {f})")).unwrap_or_default()
        );
    }
}

#[cfg(test)]
mod pair_tests {
    use super::*;

    /// Windows of `WINDOW` frames: every pair of a sequence is measured
    /// once, in order, with its whole span at hand, and a span holds the
    /// pair and as many frames as the sequence has up to its full length.
    #[test]
    fn every_pair_once_in_order_with_its_span_at_hand() {
        let len = 2 + 2 * BUNDLE_REACH;
        for n in [
            2,
            3,
            4,
            len,
            len + 1,
            WINDOW,
            WINDOW + 1,
            2 * WINDOW,
            2 * WINDOW + 1,
            2 * WINDOW + 2,
        ] {
            let mut pairs = Vec::new();
            let (mut first, mut loaded) = (0, 0);
            for step in steps(n) {
                assert_eq!(step.load.start, loaded, "{n} frames: {step:?}");
                loaded = step.load.end;
                for j in step.pairs.clone() {
                    let s = span(j, n);
                    assert!(
                        s.start >= first && s.end <= loaded,
                        "{n} frames, pair {j}: {s:?} not at hand"
                    );
                    assert!(s.contains(&j) && s.contains(&(j + 1)), "{n} frames, pair {j}: {s:?}");
                    assert_eq!(s.len(), len.min(n), "{n} frames, pair {j}: {s:?}");
                    pairs.push(j);
                }
                assert!(first <= step.keep && step.keep <= loaded, "{n} frames: {step:?}");
                first = step.keep;
            }
            assert_eq!(loaded, n, "{n} frames");
            assert_eq!(pairs, (0..n - 1).collect::<Vec<_>>(), "{n} frames");
        }
    }
}
