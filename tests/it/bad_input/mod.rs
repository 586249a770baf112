//! The bad-input catalogue: every class of bad input the reliability work
//! found, and every error path the docs describe, run as a user runs
//! them. Each case starts in a fresh folder holding a tiny valid scene
//! (`s.toml`, `m.obj`), writes its own files over it, runs the binary there
//! and asserts the exact message on standard error, the exit code, and that
//! no file was created, changed or removed.
//!
//! The README's "Exit codes" section is what these check.

use crate::common;

use std::process::Command;

mod command_line;
mod mesh;
mod scene_structure;
mod scene_values;

struct Case {
    name: &'static str,
    /// Files written over the base scene, relative to the case's folder.
    files: &'static [(&'static str, &'static [u8])],
    /// Base files removed.
    remove: &'static [&'static str],
    args: &'static [&'static str],
    env: &'static [(&'static str, &'static str)],
    code: i32,
    stderr: &'static str,
}

/// The base scene every case starts from: valid as it is.
const SCENE: &str = "[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n";
const OBJ: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

/// The environment variables a shard index may come from, cleared so that
/// the runner's own cannot leak in.
const SHARD_VARS: [&str; 4] = [
    "FLYBY_SHARD_INDEX",
    "FLYBY_SHARD_COUNT",
    "SLURM_ARRAY_TASK_ID",
    "JOB_COMPLETION_INDEX",
];

/// Every case, by topic.
fn cases() -> impl Iterator<Item = &'static Case> {
    scene_values::SCENE_VALUES
        .iter()
        .chain(scene_structure::SCENE_STRUCTURE)
        .chain(mesh::MESH)
        .chain(command_line::COMMAND_LINE)
}

#[test]
fn the_catalogue_covers_at_least_sixty_cases() {
    assert!(cases().count() >= 60, "{}", cases().count());
    let mut names: Vec<&str> = cases().map(|c| c.name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), cases().count(), "case names are unique");
}

#[test]
fn every_bad_input_gets_its_message_and_exit_code_and_writes_nothing() {
    let mut failures = Vec::new();
    for case in cases() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("s.toml"), SCENE).unwrap();
        std::fs::write(dir.path().join("m.obj"), OBJ).unwrap();
        for (name, bytes) in case.files {
            let file = dir.path().join(name);
            std::fs::create_dir_all(file.parent().unwrap()).unwrap();
            std::fs::write(file, bytes).unwrap();
        }
        for name in case.remove {
            std::fs::remove_file(dir.path().join(name)).unwrap();
        }
        let before = common::snapshot(dir.path());
        let mut command = Command::new(env!("CARGO_BIN_EXE_flyby"));
        command.args(case.args).current_dir(dir.path());
        for var in SHARD_VARS {
            command.env_remove(var);
        }
        command.envs(case.env.iter().copied());
        let out = command.output().unwrap();
        let stderr = common::stderr(&out);
        let mut wrong = Vec::new();
        if out.status.code() != Some(case.code) {
            wrong.push(format!("exit {:?}, expected {}", out.status.code(), case.code));
        }
        if stderr != case.stderr {
            wrong.push(format!("stderr:\n{stderr}\nexpected:\n{}", case.stderr));
        }
        if !out.stdout.is_empty() {
            wrong.push(format!("stdout: {}", String::from_utf8_lossy(&out.stdout)));
        }
        let after = common::snapshot(dir.path());
        if after != before {
            let changed: Vec<_> = after
                .keys()
                .chain(before.keys())
                .filter(|k| after.get(*k) != before.get(*k))
                .collect();
            wrong.push(format!("files written or changed: {changed:?}"));
        }
        if !wrong.is_empty() {
            failures.push(format!("{}: {}", case.name, wrong.join("; ")));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases().count(),
        failures.join("\n\n")
    );
}
