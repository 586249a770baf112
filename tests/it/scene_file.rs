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
    assert_eq!((s.camera.frames, s.camera.fps), (10, 24.0));
    assert!((s.render.fov_y - 40f64.to_radians()).abs() < 1e-15);
    assert_eq!(
        (s.camera.spacing, s.camera.ease, s.camera.distance),
        (Spacing::ConstantSpeed, Ease::None, Distance::Smooth)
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
        e.starts_with("scenes/test.toml:6:10: camera.frames = \"ten\": must be a whole number"),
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
    // Whether the frame buffers fit in memory is the renderer's to check
    // (tests/cli.rs), not the scene's: `flyby path` never allocates them.
    let big = parse(&format!("{GOOD}\n[render]\nwidth = 30000\nheight = 30000\n")).unwrap();
    assert_eq!((big.render.width, big.render.height), (30000, 30000));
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
    // Every way the path solve refuses, in the file's words: the keys named
    // and placed (the path's own messages speak of keyframes 0, 1, …).
    let thesis = "[camera]\nframes = 10\nphi_deg = [0, 180, 0]\n[[camera.keyframe]]\nposition = [1, 2, 10]\n[[camera.keyframe]]\nposition = [10, 5, 0]\n";
    let cases = [
        (with("position = [0, 1, 4]", "position = [0, 4, 0]"), "scenes/test.toml:9:12: camera.keyframe[0] is straight above or below the object, where a level horizon is undefined: set orientation = \"free\" for it, or move it off the vertical axis"),
        (with("roll_deg = 5", "orientation = \"free\"").replace("frames = 10", "frames = 10\norientation = \"zero-spin\"\nbranch = \"alternate\""), "scenes/test.toml:10:1: camera.branch = \"alternate\": 0 path(s) meet the orientations of camera.keyframe[0] and camera.keyframe[1] (an end is free, so there is no alternate branch)"),
        (GOOD.replace("[camera]\nframes = 10\n\n[[camera.keyframe]]\nposition = [0, 1, 4]\n\n[[camera.keyframe]]\nposition = [4, 1, 0]\nroll_deg = 5\n", thesis), "scenes/test.toml:8:1: the camera path passes 0.011353 from the object at t = 0.491697 (between camera.keyframe[0] and camera.keyframe[1]), closer than 5% of the nearer keyframe's distance 10.246951; change camera.shape_deg, camera.branch or the keyframes"),
        (with("position = [4, 1, 0]", "position = [4, 1, 1]").replace("frames = 10", "frames = 10\ndistance = \"constant\""), "scenes/test.toml:13:12: camera.distance = \"constant\" needs the keyframes at one distance from the object, but camera.keyframe[0] is at 4.123105625617661 and camera.keyframe[1] at 4.242640687119285"),
        (with("position = [4, 1, 0]", "position = [0, 1, 4]"), "scenes/test.toml:9:12: camera.keyframe[0] is at the same position as camera.keyframe[1]: a segment needs two different places"),
        (with("roll_deg = 5", "").replace("frames = 10", "frames = 10\norientation = \"level\"").replace("[0, 1, 4]", "[0, 1, 0.0000001]").replace("[4, 1, 0]", "[0, 1, -0.0000001]"), "scenes/test.toml:9:1: camera.orientation = \"level\": the path passes straight above or below the object at t = 0.062352, where a level horizon is undefined; use orientation = \"rmdf\" or move the path off the vertical axis"),
        (with("frames = 10", "frames = 10\norientation = \"rmdf-closed\""), "scenes/test.toml:9:1: camera.orientation = \"rmdf-closed\" needs a closed path (the last keyframe at the first one's position, or camera.orbit.sweep_deg = 360), but the path ends 5.656854 away from its start"),
        (with("position = [0, 1, 4]", "position = [0, nan, 4]"), "scenes/test.toml:9:12: camera.keyframe[0].position = [0.0, NaN, 4.0]: every component must be a finite number"),
        (with("roll_deg = 5", "roll_deg = inf"), "scenes/test.toml:13:12: camera.keyframe[1].roll_deg = inf: must be a finite number"),
        (with("frames = 10", "frames = 10\norientation = \"zero-spin\"\nshape_deg = nan"), "scenes/test.toml:8:13: camera.shape_deg = NaN: must be a finite number"),
        (with("frames = 10", "frames = 10\nshape_deg = 30"), "scenes/test.toml:7:13: camera.shape_deg applies to a path of two keyframes with camera.orientation = \"zero-spin\" (where the segment's angles meet both orientations); other orientations plan the path themselves"),
        (with("roll_deg = 5", "").replace("frames = 10", "frames = 10\nphi_deg = [0, nan, 0]"), "scenes/test.toml:7:11: camera.phi_deg = [0.0, NaN, 0.0]: every angle must be a finite number"),
    ];
    for (text, want) in cases {
        let e = parse(&text).map(|_| ()).unwrap_err();
        assert_eq!(e.lines().next().unwrap(), want);
    }
}

#[test]
fn the_bundled_scenes_load() {
    for name in ["bunny.toml", "dragon.toml"] {
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name);
        let (scene, _) = Scene::load(&file).unwrap_or_else(|e| panic!("{e}"));
        assert!(scene.mesh.path.exists(), "{}", scene.mesh.path.display());
    }
}
