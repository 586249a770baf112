//! Scene files: what they accept and the exact messages for what they do not.

use flyby::path::{Distance, Ease, PathSpec, Spacing};
use flyby::scene::Scene;
use std::path::Path;

const GOOD: &str = r#"
[mesh]
path = "meshes/bunny.obj"

[camera]
frames = 10

[[camera.keyframe]]
position = [0, 1, 4]

[[camera.keyframe]]
position = [4, 1, 0]
roll_deg = 5
"#;

fn parse(text: &str) -> Result<Scene, String> {
    Scene::parse(Path::new("scenes/test.toml"), text.to_string())
        .map(|s| s.0)
        .map_err(|e| e.to_string())
}

/// GOOD with `from` replaced by `to`.
fn with(from: &str, to: &str) -> String {
    assert!(GOOD.contains(from), "{from}");
    GOOD.replacen(from, to, 1)
}

#[test]
fn defaults_and_resolved_paths() {
    let s = parse(GOOD).unwrap();
    assert_eq!(s.mesh.path, Path::new("scenes/meshes/bunny.obj"));
    assert_eq!(s.output.directory, Path::new("scenes/out"));
    let up = parse(&format!("{GOOD}\n[output]\ndirectory = \"./../out/./x/..\"\n")).unwrap();
    assert_eq!(up.output.directory, Path::new("out"));
    assert_eq!(s.output.file_name(7), "frame_0007.png");
    assert_eq!((s.camera.frames, s.camera.fps), (10, 30.0));
    assert!((s.camera.fov_y - 40f64.to_radians()).abs() < 1e-15);
    assert_eq!(
        (s.camera.spacing, s.camera.ease, s.camera.distance),
        (Spacing::ConstantSpeed, Ease::None, Distance::Curve)
    );
    assert_eq!((s.render.width, s.render.height, s.render.samples), (640, 360, 16));
    let PathSpec::Keyframes(k) = s.camera.spec else {
        panic!()
    };
    assert_eq!(k.end_orientation, flyby::path::Orientation::Roll(5f64.to_radians()));
}

#[test]
fn unknown_keys_are_rejected_with_line_and_column() {
    let e = parse(&with("frames = 10", "frames = 10\nfov_deg = 30")).unwrap_err();
    assert_eq!(
        e,
        "scenes/test.toml:7:1: unknown field `fov_deg`, expected one of `fov_y_deg`, `frames`, `fps`, `spacing`, `ease`, `distance`, `orientation`, `shape_deg`, `branch`, `phi_deg`, `keyframe`, `orbit`\n  |\n7 | fov_deg = 30\n  | ^^^^^^^"
    );
    let e = parse(&with("position = [0, 1, 4]", "position = [0, 1, 4]\nroll = 3")).unwrap_err();
    assert!(
        e.starts_with(
            "scenes/test.toml:10:1: unknown field `roll`, expected one of `position`, `orientation`, `roll_deg`"
        ),
        "{e}"
    );
    let e = parse(&format!("{GOOD}\n[redner]\nwidth = 3\n")).unwrap_err();
    assert!(e.starts_with("scenes/test.toml:15:2: unknown field `redner`"), "{e}");
}

#[test]
fn wrong_types_and_syntax_name_the_place() {
    let e = parse(&with("frames = 10", "frames = \"ten\"")).unwrap_err();
    assert!(
        e.starts_with("scenes/test.toml:6:10: invalid type: string \"ten\", expected i64"),
        "{e}"
    );
    let e = parse(&with("frames = 10", "frames = ")).unwrap_err();
    assert!(e.starts_with("scenes/test.toml:6:"), "{e}");
    let e = parse(&with("frames = 10", "distance = \"orbit\"\nframes = 10")).unwrap_err();
    assert!(
        e.starts_with(
            "scenes/test.toml:6:12: unknown variant `orbit`, expected one of `curve`, `constant`, `linear`, `eased`"
        ),
        "{e}"
    );
}

#[test]
fn values_out_of_range() {
    let cases = [
        (
            "frames = 10",
            "frames = 0",
            "scenes/test.toml:6:10: camera.frames = 0: must be from 1 to 1000000",
        ),
        (
            "frames = 10",
            "frames = 10\nfov_y_deg = 180",
            "scenes/test.toml:7:13: camera.fov_y_deg = 180: must be between 0 and 180 degrees",
        ),
        (
            "frames = 10",
            "frames = 10\nfps = -24",
            "scenes/test.toml:7:7: camera.fps = -24: must be a positive number",
        ),
        (
            "frames = 10",
            "frames = 10\nfps = nan",
            "scenes/test.toml:7:7: camera.fps = NaN: must be a positive number",
        ),
        (
            "path = \"meshes/bunny.obj\"",
            "path = \"meshes/bunny.obj\"\nradius = 0",
            "scenes/test.toml:4:10: mesh.radius = 0: must be a positive number",
        ),
        (
            "position = [0, 1, 4]",
            "position = [0, inf, 4]",
            "scenes/test.toml:9:12: camera.keyframe[0].position = [0.0, inf, 4.0]: every component must be a finite number",
        ),
    ];
    for (from, to, want) in cases {
        let e = parse(&with(from, to)).unwrap_err();
        assert_eq!(e.lines().next().unwrap(), want);
    }
    let e = parse(&format!("{GOOD}\n[render]\nwidth = 0\n")).unwrap_err();
    assert!(
        e.starts_with("scenes/test.toml:16:9: render.width = 0: must be from 1 to 32768"),
        "{e}"
    );
    let e = parse(&format!("{GOOD}\n[render]\nwidth = 30000\nheight = 30000\n")).unwrap_err();
    assert!(e.starts_with("scenes/test.toml:16:9: render.width × render.height = 30000 × 30000 needs 53.6 GiB of frame buffers, more than the "), "{e}");
    let e = parse(&format!("{GOOD}\n[render]\nsamples = 100000\n")).unwrap_err();
    assert!(
        e.starts_with("scenes/test.toml:16:11: render.samples = 100000: must be from 1 to 65536"),
        "{e}"
    );
    let e = parse(&format!("{GOOD}\n[[render.light]]\ndirection = [0, 0, 0]\n")).unwrap_err();
    assert!(
        e.starts_with("scenes/test.toml:16:13: render.light[0].direction = [0, 0, 0]: a direction must not be zero"),
        "{e}"
    );
    let e = parse(&format!("{GOOD}\n[output]\npattern = \"frame.png\"\n")).unwrap_err();
    assert!(
        e.starts_with("scenes/test.toml:16:11: output.pattern = \"frame.png\": a file stem with one run of #"),
        "{e}"
    );
}

#[test]
fn camera_section_consistency() {
    let e = parse(&with("[[camera.keyframe]]\nposition = [4, 1, 0]\nroll_deg = 5\n", "")).unwrap_err();
    assert!(e.starts_with("scenes/test.toml:8:1: camera.keyframe: a path needs at least two keyframes ([[camera.keyframe]] tables), found 1"), "{e}");
    let e = parse(&with("roll_deg = 5", "roll_deg = 5\norientation = \"free\"")).unwrap_err();
    assert!(e.starts_with("scenes/test.toml:13:12: camera.keyframe[1].roll_deg is measured from level, so it cannot go with orientation = \"free\""), "{e}");
    let e = parse(&with("frames = 10", "frames = 10\nphi_deg = [0, 0, 57]")).unwrap_err();
    assert!(
        e.starts_with("scenes/test.toml:14:12: camera.keyframe[1].roll_deg cannot be combined with camera.phi_deg"),
        "{e}"
    );
    let raw = with("roll_deg = 5", "").replace("frames = 10", "frames = 10\nphi_deg = [0, 0, 57.29577951308232]");
    let s = parse(&raw).unwrap();
    let PathSpec::Raw(r) = s.camera.spec else { panic!() };
    assert!((r.phi[2] - 1.0).abs() < 1e-15);
}

#[test]
fn path_errors_point_at_the_keyframe() {
    let e = parse(&with("position = [0, 1, 4]", "position = [0, 0, 0]")).unwrap_err();
    assert_eq!(
        e,
        "scenes/test.toml:9:12: camera.keyframe[0].position is at the object (the origin): a camera there has no view direction\n  |\n9 | position = [0, 0, 0]\n  |            ^^^^^^^^^"
    );
    let e = parse(&with("position = [0, 1, 4]", "position = [0, 4, 0]")).unwrap_err();
    assert!(
        e.starts_with("scenes/test.toml:9:12: camera.keyframe[0] is straight above or below the object"),
        "{e}"
    );
}

#[test]
fn the_bundled_scenes_load() {
    for name in ["bunny.toml", "dragon.toml"] {
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name);
        let (scene, _) = Scene::load(&file).unwrap_or_else(|e| panic!("{e}"));
        assert!(scene.mesh.path.exists(), "{}", scene.mesh.path.display());
    }
}
