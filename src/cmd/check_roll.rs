//! `flyby check-roll`: roll stability of a scene's camera, a pose file or
//! a rendered frame sequence.

use super::frame_files;
use super::{ConventionFlag, load_scene};
use anyhow::{Context, bail};
use flyby::image_roll::{GrayFrame, Prepared};
use flyby::path::OrientationMode;
use flyby::poses::file::read as read_pose_file;
use flyby::poses::frame_samples_of;
use flyby::roll::{self, FrameRoll, PoseSample, Promise, RollSummary, Thresholds, Violation};
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct CheckRollArgs {
    /// A scene (.toml), a pose file (.csv or .json; layouts in the README) or
    /// a folder of rendered PNG or EXR frames (read in natural file-name order).
    input: PathBuf,
    /// Largest spin about the view axis allowed between consecutive frames,
    /// degrees: "does my camera twist?" [default for pose files and images: 0.1;
    /// for a scene not checked unless given]
    #[arg(long)]
    max_spin_deg: Option<f64>,
    /// A scene whose path promises the least spin (orientation rmdf,
    /// rmdf-closed, zero-spin): the largest spin per frame allowed beyond what
    /// the path means to turn, degrees (a finite step of a rotation-minimizing
    /// motion twists by about 0.001° at 5° of view turn per frame).
    #[arg(long, default_value_t = 0.01)]
    max_extra_spin_deg: f64,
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
    thresholds: Thresholds,
    ok: bool,
    violations: &'a [Violation],
    summary: RollSummary,
    frames: &'a [FrameRoll],
}

pub fn run(args: CheckRollArgs) -> anyhow::Result<ExitCode> {
    for (name, v) in [
        ("--max-spin-deg", args.max_spin_deg),
        ("--max-extra-spin-deg", Some(args.max_extra_spin_deg)),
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
    let overrides = args.overrides.list()?;
    let is_scene = args.input.extension().is_some_and(|e| e == "toml");
    if let (Some(o), false) = (overrides.first(), is_scene) {
        bail!(
            "{}: overrides a scene key, but {} is not a scene (.toml)",
            o.label,
            args.input.display()
        );
    }
    let mut promise = None;
    let mut orientation = None;
    let mut keyframe_misses = Vec::new();
    let (source, frames, net) = if args.input.is_dir() {
        let frames = from_images(&args.input)?;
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
                // What the path means to turn between frames: the roll it
                // adds to the RMDF (whose own spin is zero) over each step.
                let intended: Option<Vec<f64>> = (mode != OrientationMode::Level).then(|| {
                    samples
                        .iter()
                        .enumerate()
                        .map(|(i, s)| {
                            let before = if i == 0 { s.t } else { samples[i - 1].t };
                            (path.added_roll(s.t) - path.added_roll(before)).to_degrees()
                        })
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
        max_spin_deg: args.max_spin_deg.or((!scene).then_some(DEFAULT_MAX_SPIN_DEG)),
        max_extra_spin_deg: (promise == Some(Promise::LeastSpin)).then_some(args.max_extra_spin_deg),
        max_tilt_deg: args
            .max_tilt_deg
            .or((promise == Some(Promise::Level)).then_some(LEVEL_TILT_TOL_DEG)),
        // Images carry no aim; the check applies to poses.
        max_aim_deg: Some(args.max_aim_deg),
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
    let report = Report {
        input: args.input.display().to_string(),
        source,
        promise,
        orientation,
        keyframe_misses,
        thresholds,
        ok: violations.is_empty(),
        violations: &violations,
        summary,
        frames: &frames,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
    }
    Ok(if report.ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// Frames prepared at a time: enough to keep every core busy, few enough
/// that a long sequence does not have to fit in memory at once.
const WINDOW: usize = 32;

/// Per-frame spins estimated from the images of a folder (PNG or EXR).
fn from_images(dir: &Path) -> anyhow::Result<Vec<FrameRoll>> {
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
    let prepare = |f: &PathBuf| -> anyhow::Result<Prepared> {
        let frame = GrayFrame::load(f).with_context(|| f.display().to_string())?;
        Prepared::new(&frame).with_context(|| f.display().to_string())
    };
    let mut spins = vec![0.0];
    let mut previous: Option<(usize, Prepared)> = None;
    for start in (0..files.len()).step_by(WINDOW) {
        let end = (start + WINDOW).min(files.len());
        // Collected whole, then the first error in file order: the same
        // error whatever thread finished first.
        let window = files[start..end]
            .par_iter()
            .map(prepare)
            .collect::<Vec<_>>()
            .into_iter()
            .collect::<anyhow::Result<Vec<_>>>()?;
        let (w, h) = previous.as_ref().map_or(window[0].size(), |(_, p)| p.size());
        if let Some((k, p)) = window.iter().enumerate().find(|(_, p)| p.size() != (w, h)) {
            let (pw, ph) = p.size();
            bail!(
                "{}: {pw}×{ph} differs from the first frame's {w}×{h}; all frames must have one size",
                files[start + k].display()
            );
        }
        let pairs: Vec<(usize, &Prepared, &Prepared)> = previous
            .iter()
            .map(|(i, p)| (*i, p, &window[0]))
            .chain(window.windows(2).enumerate().map(|(k, w)| (start + k, &w[0], &w[1])))
            .collect();
        let turns = pairs
            .par_iter()
            .map(|(i, a, b)| {
                a.rotation_to(b).with_context(|| {
                    format!(
                        "{} → {}: too little detail in common to measure a turn",
                        files[*i].display(),
                        files[*i + 1].display()
                    )
                })
            })
            .collect::<Vec<_>>()
            .into_iter()
            .collect::<anyhow::Result<Vec<f64>>>()?;
        spins.extend(turns);
        previous = window.into_iter().next_back().map(|p| (end - 1, p));
    }
    Ok(spins
        .into_iter()
        .enumerate()
        .map(|(i, spin_deg)| FrameRoll {
            frame: i,
            spin_deg,
            omega1: None,
            tilt_deg: None,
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
    println!(
        "{:>6} {:>12} {:>12} {:>14} {:>10} {:>10}",
        "frame", "spin °", "intended °", "ω₁ rad/t", "tilt °", "aim °"
    );
    for f in r.frames {
        println!(
            "{:>6} {:>12.6} {:>12} {:>14} {:>10} {:>10}",
            f.frame,
            f.spin_deg,
            show(f.intended_spin_deg, 6),
            show(f.omega1, 9),
            show(f.tilt_deg, 4),
            show(f.aim_error_deg, 6)
        );
    }
    let s = &r.summary;
    println!(
        "summary: {} frames; spin per frame max {:.6}°, mean {:.6}°, total {:.4}°; tilt max {}°, mean {}°; aim error max {}°; {}",
        s.frames,
        s.max_abs_spin_deg,
        s.mean_abs_spin_deg,
        s.total_spin_deg,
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
