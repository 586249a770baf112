//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn bunny() -> PathBuf {
    repo().join("scenes/meshes/bunny.obj")
}

/// Run the flyby binary.
pub fn flyby(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flyby"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// `flyby render SCENE -q --output OUT EXTRA…`, which must succeed.
pub fn render_ok(scene: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "render",
        scene.to_str().unwrap(),
        "-q",
        "--output",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = flyby(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    o
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A small render scene around `mesh`, with `extra` TOML appended to the
/// `[render]` table and `output` as the output table body.
pub fn tiny_scene(mesh: &Path, frames: usize, extra_render: &str, output: &str) -> String {
    format!(
        r#"
[mesh]
path = "{mesh}"
radius = 1.0

[camera]
fov_y_deg = 40
frames = {frames}
distance = "constant"

[[camera.keyframe]]
position = [-3.0176, 0.6946, 2.5321]

[[camera.keyframe]]
position = [3.0176, 0.6946, 2.5321]

[render]
width = 64
height = 36
samples = 4
{extra_render}

[output]
{output}
"#,
        mesh = mesh.display()
    )
}

/// Write `text` as `name` in `dir` and return its path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The files in a directory, sorted.
pub fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// Say, where the test log shows it, that part of a test did not run and
/// why. Written to the process's stderr directly, so that the test
/// harness's capture (which takes `eprintln!` of passing tests) lets it
/// through.
pub fn skipped(test: &str, why: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "SKIPPED in {test}: {why}");
}

/// `flyby path SCENE --json FILE`, which must succeed; the document it wrote.
pub fn poses_json(scene: &Path, file: &Path) -> serde_json::Value {
    let o = flyby(&["path", scene.to_str().unwrap(), "--json", file.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&std::fs::read(file).unwrap()).unwrap()
}

/// A JSON array of numbers.
pub fn f64s(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// The Python of `env_var` (else `python3`) when it can import every
/// module of `imports` (comma-separated); else `None`, after saying so as
/// [`skipped`] does, with `install` as the hint.
pub fn python_with(env_var: &str, imports: &str, test: &str, what: &str, install: &str) -> Option<String> {
    let python = std::env::var(env_var).unwrap_or_else(|_| "python3".into());
    let found = Command::new(&python)
        .args(["-c", &format!("import {imports}")])
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        skipped(
            test,
            &format!("{what}: no {imports} for {python} ({install}, or set {env_var})"),
        );
    }
    found.then_some(python)
}

/// `flyby render SCENE --json --threads 1 --output OUT EXTRA…` started with
/// its output piped, for tests that watch or stop a run.
pub fn spawn_render(scene: &Path, out: &Path, extra: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_flyby"))
        .args([
            "render",
            scene.to_str().unwrap(),
            "--json",
            "--threads",
            "1",
            "--output",
        ])
        .arg(out)
        .args(extra)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Every file under `dir` with its bytes.
pub fn snapshot(dir: &Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    let mut files = std::collections::BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                files.insert(p.strip_prefix(dir).unwrap().to_path_buf(), b"<dir>".to_vec());
                todo.push(p);
            } else {
                files.insert(p.strip_prefix(dir).unwrap().to_path_buf(), std::fs::read(&p).unwrap());
            }
        }
    }
    files
}
