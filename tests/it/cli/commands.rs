//! Every subcommand as a user first meets it: its help, its exit codes on
//! a missing argument, and the commands' refusals and quiet exits.

use crate::common::*;
use std::process::{Command, Stdio};

/// Each subcommand and the one line `flyby --help` and its own help give.
const SUBCOMMANDS: [(&str, &str); 11] = [
    (
        "render",
        "Render the frames of a scene into image files (PNG or EXR) with a manifest",
    ),
    (
        "bake",
        "Compute a scene's shading cache once for its whole sequence and write it to a file, for `render --cache FILE` on every shard of a farm",
    ),
    (
        "new",
        "Write a commented scene file for a mesh that renders as it is: a level turntable (the default) or a fly-by, fitted to the mesh's size",
    ),
    ("path", "Write the per-frame camera poses of a scene as CSV and JSON"),
    (
        "export",
        "Export the camera path with the mesh and lights as glTF 2.0 (.glb, .gltf) and OpenUSD (.usda), for Blender, USD tools and three.js",
    ),
    (
        "verify",
        "Check a render's output folder: every frame present, decodable, with the right fingerprint; merge shard manifests",
    ),
    (
        "preview",
        "Make an animated GIF and a contact sheet of a rendered PNG sequence",
    ),
    (
        "plot",
        "Draw SVG plots of a scene's path: the spin of the Euler–Rodrigues frame against the camera's, the horizon tilt, and a three-view drawing with frames",
    ),
    (
        "check-roll",
        "Check roll stability (spin about the view axis, horizon tilt, aim) of a scene, a pose file or rendered frames",
    ),
    (
        "bench",
        "Measure BVH build, ray and frame throughput for 1 and 2 threads (release builds only make sense)",
    ),
    (
        "compare",
        "Compare frames (PNG or EXR) with a reference render, file by file: RMSE, mean, 99th percentile, share over a tolerance in 8-bit levels, and NVIDIA FLIP; exit 1 over a threshold",
    ),
];

/// The argument each subcommand cannot do without (`bench` has none).
fn required(sub: &str) -> Option<&'static str> {
    match sub {
        "render" | "bake" | "path" | "export" | "plot" => Some("<SCENE>"),
        "new" => Some("--mesh <MESH>"),
        "verify" | "preview" => Some("<DIR>"),
        "check-roll" => Some("<INPUT>"),
        "compare" => Some("<REFERENCE>"),
        _ => None,
    }
}

#[test]
fn every_subcommand_has_its_help_and_usage() {
    let top = flyby(&["--help"]);
    assert_eq!(top.status.code(), Some(0));
    let text = String::from_utf8(top.stdout).unwrap();
    for code in [
        "0 success",
        "1 a check failed",
        "2 bad input",
        "3 check-roll of images inconclusive",
        "130 or 143",
    ] {
        assert!(text.contains(code), "flyby --help names exit code {code}: {text}");
    }
    for (sub, about) in SUBCOMMANDS {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{sub} ")))
            .unwrap_or_else(|| panic!("flyby --help lists {sub}"));
        assert_eq!(line.trim_start()[sub.len()..].trim(), about, "flyby --help on {sub}");
        let o = flyby(&[sub, "--help"]);
        assert_eq!(o.status.code(), Some(0), "{sub} --help");
        let help = String::from_utf8(o.stdout.clone()).unwrap();
        assert_eq!(help.lines().next(), Some(about), "flyby {sub} --help");
        assert!(help.contains(&format!("Usage: flyby {sub}")), "{help}");
        assert_eq!(stderr(&o), "", "{sub} --help");
    }
}

#[test]
fn a_missing_argument_or_command_exits_2_with_the_usage() {
    for (sub, _) in SUBCOMMANDS {
        let Some(arg) = required(sub) else { continue };
        let o = flyby(&[sub]);
        assert_eq!(o.status.code(), Some(2), "flyby {sub}");
        assert_eq!(
            stderr(&o).lines().take(2).collect::<Vec<_>>(),
            [
                "error: the following required arguments were not provided:",
                &format!("  {arg}")
            ],
            "flyby {sub}"
        );
        assert!(stderr(&o).contains(&format!("Usage: flyby {sub}")), "{}", stderr(&o));
        assert!(o.stdout.is_empty());
    }
    let o = flyby(&[]);
    assert_eq!(o.status.code(), Some(2));
    let o = flyby(&["renderr", "scenes/bunny.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).starts_with("error: unrecognized subcommand 'renderr'"),
        "{}",
        stderr(&o)
    );
    let o = flyby(&["--version"]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(
        String::from_utf8(o.stdout).unwrap(),
        format!("flyby {}\n", env!("CARGO_PKG_VERSION"))
    );
}

/// Sizes and counts that measure nothing are refused before any work
/// (the median of no frames used to panic; a 0-pixel frame "rendered" at
/// tens of thousands of frames per second).
#[test]
fn bench_refuses_empty_workloads() {
    for (flag, value, range) in [
        ("--frames", "0", "1..=1000"),
        ("--width", "0", "1..=32768"),
        ("--height", "0", "1..=32768"),
        ("--samples", "0", "1..=65536"),
        ("--width", "4294967296", "1..=32768"),
        ("--threads", "2,0", "1..=1024"),
    ] {
        let mesh = bunny();
        let o = flyby(&["bench", "--mesh", mesh.to_str().unwrap(), flag, value]);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {}", stderr(&o));
        let upper = flag.trim_start_matches('-').to_uppercase();
        let bad = value.rsplit(',').next().unwrap();
        let first = stderr(&o).lines().next().unwrap_or_default().to_string();
        assert_eq!(
            first,
            format!("error: invalid value '{bad}' for '{flag} <{upper}>': {bad} is not in {range}"),
            "{flag} {value}"
        );
    }
}

/// A closed pipe ends flyby quietly, by SIGPIPE, as it does `cat` or `seq`.
#[cfg(unix)]
#[test]
fn a_closed_pipe_ends_quietly() {
    use std::os::unix::process::ExitStatusExt;
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "s.toml", &tiny_scene(&bunny(), 2000, "", ""));
    for args in [&["path", "--csv", "-"][..], &["check-roll"]] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_flyby"))
            .args(&args[..1])
            .arg(&scene)
            .args(&args[1..])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take()); // the reader goes away at once
        let o = child.wait_with_output().unwrap();
        assert_eq!(
            o.status.signal(),
            Some(libc::SIGPIPE),
            "{args:?}: {:?} {}",
            o.status,
            stderr(&o)
        );
        assert_eq!(stderr(&o), "", "{args:?}");
    }
}
