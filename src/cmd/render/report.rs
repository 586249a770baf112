//! What a render says while it runs and when it ends: a progress bar on a
//! terminal (plain lines otherwise), JSON events with `--json`, the start
//! line and the summary.

use super::RenderArgs;
use flyby::mesh::Mesh;
use flyby::poses::FrameSample;
use flyby::render::RayCounts;
use flyby::scene::Scene;
use indicatif::{FormattedDuration, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// What a run did, for its report.
pub(super) struct Tally {
    pub(super) rendered: usize,
    pub(super) kept: usize,
    pub(super) interrupted: bool,
    pub(super) wall: Duration,
    pub(super) rays: RayCounts,
    pub(super) build: Duration,
    pub(super) threads: usize,
    /// The shading cache's points, rays and baking time, with the cached estimator.
    pub(super) cache: Option<CacheTally>,
}

/// What the shading cache cost.
pub(super) struct CacheTally {
    pub(super) points: usize,
    pub(super) rays: RayCounts,
    /// The time from the start of the run to the first frame: planning the
    /// cache (its lattices, its 8-wide BVH) and baking what the frames see
    /// through their pixel centres (frames bake what it left, inside their
    /// own time).
    pub(super) bake: Duration,
    /// The cache file it was filled from, and the points that file held.
    pub(super) loaded: Option<(std::path::PathBuf, usize)>,
}

/// The run's last line (or JSON summary event) on the terminal.
pub(super) fn report(args: &RenderArgs, scene: &Scene, t: &Tally, directory: &std::path::Path) {
    let r = &scene.render;
    let samples = t.rendered as f64 * f64::from(r.width) * f64::from(r.height) * f64::from(r.samples);
    let secs = t.wall.as_secs_f64();
    let threads = t.threads;
    if args.json {
        json_line(&serde_json::json!({
            "event": "summary",
            "rendered": t.rendered,
            "kept": t.kept,
            "interrupted": t.interrupted,
            "wall_s": secs,
            "frames_per_s": t.rendered as f64 / secs,
            "m_camera_samples_per_s": samples / secs / 1e6,
            "mrays_per_s": total_rays(&t.rays) / secs / 1e6,
            "bvh_build_ms": t.build.as_secs_f64() * 1e3,
            "cache_points": t.cache.as_ref().map(|c| c.points),
            "cache_mrays": t.cache.as_ref().map(|c| total_rays(&c.rays) / 1e6),
            "bake_s": t.cache.as_ref().map(|c| c.bake.as_secs_f64()),
            "cache_file": t.cache.as_ref().and_then(|c| c.loaded.as_ref()).map(|(f, _)| f.display().to_string()),
            "cache_file_points": t.cache.as_ref().and_then(|c| c.loaded.as_ref()).map(|(_, n)| *n),
            "output": directory.display().to_string(),
        }));
    } else if !args.quiet && t.rendered == 0 && !t.interrupted {
        eprintln!(
            "nothing to render: {} frame{} up to date -> {}",
            t.kept,
            if t.kept == 1 { "" } else { "s" },
            directory.display()
        );
    } else if !args.quiet {
        eprintln!(
            "rendered {} frame{}{} ({}×{}, {} samples/pixel, {threads} threads) in {secs:.2} s: {:.2} frames/s, {:.2} M camera samples/s, {:.2} Mrays/s (BVH build {:.0} ms{}) -> {}",
            t.rendered,
            if t.rendered == 1 { "" } else { "s" },
            match t.kept {
                0 => String::new(),
                kept => format!(" ({kept} up to date, kept)"),
            },
            r.width,
            r.height,
            r.samples,
            t.rendered as f64 / secs,
            samples / secs / 1e6,
            total_rays(&t.rays) / secs / 1e6,
            t.build.as_secs_f64() * 1e3,
            match &t.cache {
                Some(c) => format!(
                    "; shading cache {} points{}, {:.1} Mrays, baked in {:.2} s",
                    c.points,
                    match &c.loaded {
                        Some((file, n)) => format!(" ({n} from {})", file.display()),
                        None => String::new(),
                    },
                    total_rays(&c.rays) / 1e6,
                    c.bake.as_secs_f64()
                ),
                None => String::new(),
            },
            directory.display()
        );
    }
}

/// One JSON object on its own line of standard output, flushed.
pub(super) fn json_line(v: &serde_json::Value) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{v}");
    let _ = out.flush();
}

pub(super) fn total_rays(r: &RayCounts) -> f64 {
    (r.primary + r.shadow + r.sky) as f64
}

/// What the run is about to do: the mesh's size and the camera's distances,
/// which a fitted orbit or a guessed keyframe makes worth seeing first.
pub(super) fn start_line(scene: &Scene, mesh: &Mesh, samples: &[FrameSample], out: &std::path::Path) -> String {
    let (lo, hi) = mesh.bounds();
    let size = hi - lo;
    let (near, far) = samples.iter().fold((f64::INFINITY, 0.0f64), |(n, f), s| {
        let d = s.pose.position.length();
        (n.min(d), f.max(d))
    });
    let r = &scene.render;
    format!(
        "render {}: {} triangles, {:.3} × {:.3} × {:.3} (bounding radius {:.3}); camera {:.3}–{:.3} from the object; {} frame{} at {}×{}, {} samples/pixel -> {}",
        scene.file.display(),
        mesh.indices.len(),
        size.x,
        size.y,
        size.z,
        mesh.bounding_radius(),
        near,
        far,
        samples.len(),
        if samples.len() == 1 { "" } else { "s" },
        r.width,
        r.height,
        r.samples,
        out.display()
    )
}

/// The seconds left for `total − done` frames at the pace of the `done`
/// frames that took `framing`.
pub(super) fn time_left(framing: Duration, done: u64, total: u64) -> f64 {
    framing.as_secs_f64() / done.max(1) as f64 * total.saturating_sub(done) as f64
}

/// A progress bar on a terminal; plain lines at most once a second otherwise.
pub(super) struct Progress {
    bar: Option<ProgressBar>,
    total: u64,
    done: std::cell::Cell<u64>,
    last_line: std::cell::Cell<Option<Instant>>,
    quiet: bool,
}

impl Progress {
    pub(super) fn new(total: u64, quiet: bool) -> Progress {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let b = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            b.set_style(
                // The text is the message, cut to the terminal's width as it
                // is drawn, so the bar never wraps onto a second line.
                ProgressStyle::with_template("{bar:16} {wide_msg}").expect("valid template"),
            );
            b
        });
        Progress {
            bar,
            total,
            done: 0.into(),
            last_line: None.into(),
            quiet,
        }
    }

    /// A frame is done, `elapsed` since the run's start and `framing` since
    /// its first frame began: the time left is the frames' own pace, the
    /// bake before them being done once.
    pub(super) fn frame_done(&self, elapsed: Duration, framing: Duration, rays: &RayCounts) {
        let done = self.done.get() + 1;
        self.done.set(done);
        // The frames' rays over the frames' time.
        let rate = total_rays(rays) / framing.as_secs_f64().max(1e-9) / 1e6;
        let eta = time_left(framing, done, self.total);
        if let Some(bar) = &self.bar {
            bar.set_message(format!(
                "{done}/{} frames, {} elapsed, ETA {}, {rate:.1} Mrays/s",
                self.total,
                FormattedDuration(elapsed),
                FormattedDuration(Duration::from_secs_f64(eta))
            ));
            bar.set_position(done);
            return;
        }
        if self.line_due(done == self.total) {
            eprintln!(
                "frame {done}/{} done, {:.1} s elapsed, ETA {eta:.1} s, {rate:.1} Mrays/s",
                self.total,
                elapsed.as_secs_f64()
            );
        }
    }

    /// The shading cache's bake has seen `done` of `total` views.
    pub(super) fn view_baked(&self, done: usize, total: usize, elapsed: Duration, json: bool) {
        if json {
            json_line(&serde_json::json!({
                "event": "bake",
                "done": done,
                "total": total,
                "elapsed_s": elapsed.as_secs_f64(),
            }));
        }
        if let Some(bar) = &self.bar {
            bar.set_message(format!(
                "baking the shading cache: {done}/{total} views, {} elapsed",
                FormattedDuration(elapsed)
            ));
            return;
        }
        if self.line_due(done == total) {
            eprintln!(
                "baking the shading cache: {done}/{total} views, {:.1} s elapsed",
                elapsed.as_secs_f64()
            );
        }
    }

    /// Whether a plain progress line is due: not quiet, and a second since
    /// the last one or the `last` step.
    fn line_due(&self, last: bool) -> bool {
        if self.quiet {
            return false;
        }
        let now = Instant::now();
        let due = last || self.last_line.get().is_none_or(|t| now - t >= Duration::from_secs(1));
        if due {
            self.last_line.set(Some(now));
        }
        due
    }

    pub(super) fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Five of 60 frames done in 2 s after a 10 s bake leave 22 s: the
    /// frames' pace, not the run's (which would say 12 / 5 · 55 = 132 s).
    #[test]
    fn the_time_left_follows_the_frames_pace() {
        assert_eq!(time_left(Duration::from_secs(2), 5, 60), 22.0);
        assert_eq!(time_left(Duration::from_secs(2), 60, 60), 0.0);
    }
}
