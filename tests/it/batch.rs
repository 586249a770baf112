//! Batch runs as a farm runs them: shards, resume after SIGKILL, verify.

use crate::common;
use common::*;
use std::path::Path;
use std::process::Command;

fn pngs(dir: &Path) -> Vec<String> {
    files(dir).into_iter().filter(|f| f.ends_with(".png")).collect()
}

fn same_frames(a: &Path, b: &Path) {
    assert_eq!(pngs(a), pngs(b));
    for f in pngs(a) {
        assert_eq!(
            std::fs::read(a.join(&f)).unwrap(),
            std::fs::read(b.join(&f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn shards_together_are_the_full_run_and_verify_merges_them() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "s.toml", &tiny_scene(&bunny(), 7, "", ""));
    let (full, farm) = (dir.path().join("full"), dir.path().join("farm"));
    render_ok(&scene, &full, &[]);
    for i in 0..3 {
        let shard = format!("{i}/3");
        render_ok(&scene, &farm, &["--shard", &shard]);
    }
    same_frames(&full, &farm);
    // Each shard keeps its own journal, so shards from separate machines can
    // be copied into one folder.
    assert!(
        files(&farm).contains(&".flyby-journal.shard-2-of-3.jsonl".to_string()),
        "{:?}",
        files(&farm)
    );
    // Repeated runs give the same bits too.
    let again = dir.path().join("again");
    render_ok(&scene, &again, &[]);
    same_frames(&full, &again);
    // Shard 1 of 3 owns frames 1 and 4.
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(farm.join("manifest.shard-1-of-3.json")).unwrap()).unwrap();
    let owned: Vec<u64> = m["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["frame"].as_u64().unwrap())
        .collect();
    assert_eq!(owned, [1, 4]);
    let out = flyby(&["verify", farm.to_str().unwrap(), "--json"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        stderr(&out)
    );
    let merged: serde_json::Value =
        serde_json::from_slice(&std::fs::read(farm.join("manifest.json")).unwrap()).unwrap();
    let all: Vec<u64> = merged["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["frame"].as_u64().unwrap())
        .collect();
    assert_eq!(all, (0..7).collect::<Vec<u64>>());
    let whole: serde_json::Value = serde_json::from_slice(&std::fs::read(full.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(
        merged["frames"], whole["frames"],
        "the merged manifest is the full run's"
    );
    // The environment of a job array picks the same shards.
    let env_dir = dir.path().join("env");
    for i in 0..3 {
        let o = Command::new(env!("CARGO_BIN_EXE_flyby"))
            .args([
                "render",
                scene.to_str().unwrap(),
                "-q",
                "--shard-from-env",
                "--shard-count",
                "3",
                "--output",
                env_dir.to_str().unwrap(),
            ])
            .env("SLURM_ARRAY_TASK_ID", i.to_string())
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
    }
    same_frames(&full, &env_dir);
    // docs/farm.md's Kubernetes Indexed Job command, as the Job runs it.
    let k8s = dir.path().join("k8s");
    for i in 0..3 {
        let o = Command::new(env!("CARGO_BIN_EXE_flyby"))
            .args(["render", scene.to_str().unwrap(), "--shard-from-env", "--resume"])
            .args(["--output", k8s.to_str().unwrap()])
            .env("JOB_COMPLETION_INDEX", i.to_string())
            .env("FLYBY_SHARD_COUNT", "3")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
    }
    same_frames(&full, &k8s);
    // docs/farm.md's GitHub Actions verify step names the scene.
    let o = flyby(&["verify", k8s.to_str().unwrap(), "--scene", scene.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stdout));
    let o = flyby(&["render", scene.to_str().unwrap(), "--shard-from-env"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).starts_with("error: --shard-from-env: none of"),
        "{}",
        stderr(&o)
    );
    let o = flyby(&["render", scene.to_str().unwrap(), "--shard", "3/3"]);
    assert_eq!(
        stderr(&o),
        "error: --shard 3/3: expected INDEX/COUNT with 0 ≤ INDEX < COUNT, like 0/4\n"
    );
}

#[test]
fn verify_lists_missing_stale_and_corrupt_frames() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "s.toml", &tiny_scene(&bunny(), 6, "", ""));
    let out_dir = dir.path().join("out");
    render_ok(&scene, &out_dir, &[]);
    std::fs::remove_file(out_dir.join("frame_0001.png")).unwrap();
    std::fs::write(out_dir.join("frame_0004.png"), b"not a png").unwrap();
    let o = flyby(&["verify", out_dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        format!("{}: 4 of 6 frames ok\nmissing: 1\ncorrupt: 4\n", out_dir.display())
    );
    // Another scene text: every whole frame is stale (the garbage one stays
    // corrupt), and --resume renders them all again.
    let changed = std::fs::read_to_string(&scene)
        .unwrap()
        .replace("samples = 4", "samples = 5");
    std::fs::write(&scene, changed).unwrap();
    let o = flyby(&["verify", out_dir.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(1));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["missing"], serde_json::json!([1]));
    assert_eq!(r["stale"], serde_json::json!([0, 2, 3, 5]));
    assert_eq!(r["corrupt"], serde_json::json!([4]));
    let o = render_ok(&scene, &out_dir, &["--resume"]);
    assert_eq!(stderr(&o), "");
    // A whole unsharded render: verify passes and writes nothing.
    let manifest = out_dir.join("manifest.json");
    let written = std::fs::metadata(&manifest).unwrap().modified().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(20));
    let o = flyby(&["verify", out_dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        format!("{}: 6 of 6 frames ok\n", out_dir.display())
    );
    assert_eq!(std::fs::metadata(&manifest).unwrap().modified().unwrap(), written);
    // Nothing left to do: a resumed run keeps every frame.
    let before = std::fs::metadata(out_dir.join("frame_0002.png"))
        .unwrap()
        .modified()
        .unwrap();
    let o = flyby(&[
        "render",
        scene.to_str().unwrap(),
        "--resume",
        "--output",
        out_dir.to_str().unwrap(),
    ]);
    assert!(
        stderr(&o).contains("nothing to render: 6 frames up to date -> "),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::metadata(out_dir.join("frame_0002.png"))
            .unwrap()
            .modified()
            .unwrap(),
        before
    );
    let o = flyby(&["verify", dir.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "no manifest there");
    // EXR frames are decoded and fingerprinted as EXR.
    let exr = dir.path().join("exr");
    render_ok(&scene, &exr, &["--format", "exr", "--shard", "0/2"]);
    let o = flyby(&["verify", exr.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(1));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["missing"], serde_json::json!([1, 3, 5]));
    render_ok(&scene, &exr, &["--format", "exr", "--shard", "1/2"]);
    assert_eq!(flyby(&["verify", exr.to_str().unwrap()]).status.code(), Some(0));
}

/// Ctrl-C finishes the frames in flight, keeps them, says so and exits 130;
/// a resumed run completes the sequence.
#[cfg(unix)]
#[test]
fn sigint_stops_after_the_frames_in_flight() {
    signal_stops_after_the_frames_in_flight("INT", 130);
}

/// SIGTERM (`kill`, Slurm's `scancel` and time limit, Kubernetes' pod
/// termination) does the same as Ctrl-C and exits 143.
#[cfg(unix)]
#[test]
fn sigterm_stops_after_the_frames_in_flight() {
    signal_stops_after_the_frames_in_flight("TERM", 143);
}

#[cfg(unix)]
fn signal_stops_after_the_frames_in_flight(signal: &str, code: i32) {
    let dir = tempfile::tempdir().unwrap();
    let text = tiny_scene(&bunny(), 12, "", "").replace(
        "width = 64\nheight = 36\nsamples = 4",
        "width = 192\nheight = 108\nsamples = 16",
    );
    let scene = write(dir.path(), "s.toml", &text);
    let out_dir = dir.path().join("out");
    let child = spawn_render(&scene, &out_dir, &[]);
    let journal = out_dir.join(".flyby-journal.jsonl");
    let start = std::time::Instant::now();
    while std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count()) < 1 {
        assert!(start.elapsed().as_secs() < 120, "the render never got going");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let kill = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(code), "{}", stderr(&out));
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let summary = lines.last().unwrap();
    assert_eq!(summary["event"], "summary");
    assert_eq!(summary["interrupted"], true);
    let rendered = summary["rendered"].as_u64().unwrap() as usize;
    assert!((1..12).contains(&rendered), "{summary}");
    assert_eq!(lines.iter().filter(|l| l["event"] == "frame").count(), rendered);
    let first = lines.iter().find(|l| l["event"] == "frame").unwrap();
    assert!(first["eta_s"].as_f64().is_some() && first["total"] == 12);
    // Every frame it reported is complete and in the manifest.
    assert_eq!(pngs(&out_dir).len(), rendered);
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["frames"].as_array().unwrap().len(), rendered);
    assert!(
        stderr(&out).contains(&format!(
            "interrupted by SIG{signal}: {rendered} of 12 frames rendered and kept; --resume renders the rest"
        )),
        "{}",
        stderr(&out)
    );
    render_ok(&scene, &out_dir, &["--resume"]);
    assert_eq!(pngs(&out_dir).len(), 12);
    assert_eq!(flyby(&["verify", out_dir.to_str().unwrap()]).status.code(), Some(0));
}

/// Renders sharing a folder (shards on a farm) leave each other's
/// temporary files alone: a run removes those of ended processes of this
/// host and old ones, never a live writer's.
#[cfg(unix)]
#[test]
fn a_render_removes_only_leftovers_no_live_process_will_finish() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "s.toml", &tiny_scene(&bunny(), 2, "", ""));
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let mut live = Command::new("sleep").arg("60").spawn().unwrap();
    let mut ended = Command::new("true").spawn().unwrap();
    ended.wait().unwrap();
    let frame = out.join("frame_0009.png");
    let name = |pid: u32| flyby::output::temporary_name_of(&frame, pid);
    let (theirs, dead, legacy) = (name(live.id()), name(ended.id()), out.join(".frame_0008.png.partial"));
    let old = out.join(".manifest.json.77@elsewhere.partial");
    for f in [&theirs, &dead, &legacy, &old] {
        std::fs::write(f, b"half a frame").unwrap();
    }
    let hours_ago = std::time::SystemTime::now() - std::time::Duration::from_secs(2 * 3600);
    std::fs::File::options()
        .write(true)
        .open(&old)
        .unwrap()
        .set_modified(hours_ago)
        .unwrap();
    render_ok(&scene, &out, &[]);
    live.kill().unwrap();
    live.wait().unwrap();
    assert!(theirs.exists(), "a live process's temporary file was removed");
    assert!(legacy.exists(), "a recent file of unknown owner was removed");
    assert!(!dead.exists() && !old.exists(), "{:?}", files(&out));
}

/// Two shards rendering into one folder at the same time both finish, and
/// their frames are the single run's.
#[test]
fn concurrent_shards_in_one_folder() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "s.toml", &tiny_scene(&bunny(), 16, "", ""));
    let (single, shared) = (dir.path().join("single"), dir.path().join("shared"));
    render_ok(&scene, &single, &[]);
    let spawn = |shard: &str| {
        Command::new(env!("CARGO_BIN_EXE_flyby"))
            .args([
                "render",
                scene.to_str().unwrap(),
                "-q",
                "--threads",
                "1",
                "--shard",
                shard,
            ])
            .args(["--output", shared.to_str().unwrap()])
            .output()
            .unwrap()
    };
    std::fs::create_dir(&shared).unwrap();
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(|| spawn("0/2"));
        let b = s.spawn(|| spawn("1/2"));
        (a.join().unwrap(), b.join().unwrap())
    });
    assert!(a.status.success() && b.status.success(), "{}{}", stderr(&a), stderr(&b));
    same_frames(&single, &shared);
}

/// A Slurm array task renders the shard its task id names, whatever the
/// submission's own task count: a resubmitted subset (`--array=1,3`) or a
/// stepped array renders exactly its shards; without a shard count it
/// refuses.
#[test]
fn slurm_task_ids_are_shard_indices() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "s.toml", &tiny_scene(&bunny(), 8, "", ""));
    let out = dir.path().join("out");
    let task = |id: &str, extra: &[&str], count: Option<&str>| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_flyby"));
        c.args(["render", scene.to_str().unwrap(), "-q", "--shard-from-env"])
            .args(["--output", out.to_str().unwrap()])
            .args(extra)
            .env("SLURM_ARRAY_TASK_ID", id)
            .env("SLURM_ARRAY_TASK_MIN", "1")
            .env("SLURM_ARRAY_TASK_COUNT", "2")
            .env_remove("FLYBY_SHARD_INDEX")
            .env_remove("FLYBY_SHARD_COUNT");
        if let Some(n) = count {
            c.env("FLYBY_SHARD_COUNT", n);
        }
        c.output().unwrap()
    };
    let refused = task("1", &[], None);
    assert_eq!(refused.status.code(), Some(2));
    assert_eq!(
        stderr(&refused).trim(),
        "error: --shard-from-env: SLURM_ARRAY_TASK_ID gives the shard index but nothing gives the shard count: pass --shard-count N or set FLYBY_SHARD_COUNT (the number of shards of the whole sequence)"
    );
    assert!(!out.exists() || pngs(&out).is_empty());
    for (id, extra, count) in [("1", &["--shard-count", "4"][..], None), ("3", &[][..], Some("4"))] {
        let o = task(id, extra, count);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert_eq!(
        pngs(&out),
        ["frame_0001.png", "frame_0003.png", "frame_0005.png", "frame_0007.png"]
    );
    assert!(out.join("manifest.shard-1-of-4.json").is_file() && out.join("manifest.shard-3-of-4.json").is_file());
    let past = task("4", &["--shard-count", "4"], None);
    assert_eq!(past.status.code(), Some(2));
    assert_eq!(
        stderr(&past).trim(),
        "error: --shard-from-env: SLURM_ARRAY_TASK_ID=4 with a shard count of 4: shard indices run from 0 to 3"
    );
}

/// The manifest names the scene by its absolute path, so `verify` from
/// another folder checks against the scene that rendered, not a file of the
/// same relative name there.
#[test]
fn verify_finds_the_scene_from_any_folder() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for d in [&a, &b] {
        std::fs::create_dir_all(d.join("scenes")).unwrap();
    }
    write(
        &a.join("scenes"),
        "s.toml",
        &tiny_scene(&bunny(), 3, "", "directory = \"../out\""),
    );
    // Same relative name in b, another scene.
    write(&b.join("scenes"), "s.toml", &tiny_scene(&bunny(), 5, "", ""));
    let o = Command::new(env!("CARGO_BIN_EXE_flyby"))
        .args(["render", "scenes/s.toml", "-q"])
        .current_dir(&a)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let o = Command::new(env!("CARGO_BIN_EXE_flyby"))
        .args(["verify", a.join("out").to_str().unwrap()])
        .current_dir(&b)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stdout));
}
