//! The bad-input catalogue: every class of bad input the reliability work
//! found, and every error path the README documents, run as a user runs
//! them. Each case starts in a fresh folder holding a tiny valid scene
//! (`s.toml`, `m.obj`), writes its own files over it, runs the binary there
//! and asserts the exact message on standard error, the exit code, and that
//! no file was created, changed or removed.
//!
//! The README's "Exit codes" section links here.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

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

const CASES: &[Case] = &[
    Case {
        name: "mesh radius beyond f32 scale",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1e300\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:3:10: mesh.radius = 1e300: must be within 1e-9 to 1e9 scene units (flyby's f32 ray tracing limits the scale)\n  |\n3 | radius = 1e300\n  |          ^^^^^\n",
    },
    Case {
        name: "mesh radius that overflows f32",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1e38\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:3:10: mesh.radius = 1e38: must be within 1e-9 to 1e9 scene units (flyby's f32 ray tracing limits the scale)\n  |\n3 | radius = 1e38\n  |          ^^^^\n",
    },
    Case {
        name: "mesh radius below the scale",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1e-30\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:3:10: mesh.radius = 1e-30: must be within 1e-9 to 1e9 scene units (flyby's f32 ray tracing limits the scale)\n  |\n3 | radius = 1e-30\n  |          ^^^^^\n",
    },
    Case {
        name: "mesh radius zero",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 0\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:3:10: mesh.radius = 0: must be a positive number\n  |\n3 | radius = 0\n  |          ^\n",
    },
    Case {
        name: "mesh radius negative",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = -1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:3:10: mesh.radius = -1: must be a positive number\n  |\n3 | radius = -1\n  |          ^^\n",
    },
    Case {
        name: "mesh radius nan",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = nan\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:3:10: mesh.radius = NaN: must be a positive number\n  |\n3 | radius = nan\n  |          ^^^\n",
    },
    Case {
        name: "keyframes at 1e300",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-1e300, 0, 1e300]\n[[camera.keyframe]]\nposition = [1e300, 0, 1e300]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:7:12: camera.keyframe[0].position = [-1e300, 0.0, 1e300]: coordinates must be within ±1e9 scene units (flyby's f32 ray tracing limits the scale)\n  |\n7 | position = [-1e300, 0, 1e300]\n  |            ^^^^^^^^^^^^^^^^^^\n",
    },
    Case {
        name: "orbit radius 1e300",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[camera.orbit]\nradius = 1e300\nelevation_deg = 10\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:7:10: camera.orbit.radius = 1e300: must be within 1e-9 to 1e9 scene units (flyby's f32 ray tracing limits the scale)\n  |\n7 | radius = 1e300\n  |          ^^^^^\n",
    },
    Case {
        name: "position with four numbers",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5, 99]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:7:12: camera.keyframe[0].position = [-3.0, 0.7, 2.5, 99.0]: needs three numbers [x, y, z], found 4\n  |\n7 | position = [-3, 0.7, 2.5, 99]\n  |            ^^^^^^^^^^^^^^^^^^\n",
    },
    Case {
        name: "position with two numbers",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:7:12: camera.keyframe[0].position = [-3.0, 0.7]: needs three numbers [x, y, z], found 2\n  |\n7 | position = [-3, 0.7]\n  |            ^^^^^^^^^\n",
    },
    Case {
        name: "light direction with four numbers",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[[render.light]]\ndirection = [0, 1, 0, 1]\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:15:13: render.light[0].direction = [0.0, 1.0, 0.0, 1.0]: needs three numbers [x, y, z], found 4\n   |\n15 | direction = [0, 1, 0, 1]\n   |             ^^^^^^^^^^^^\n",
    },
    Case {
        name: "light colour with four numbers",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[[render.light]]\ndirection = [0, 1, 0]\ncolor = [1, 1, 1, 1]\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:16:9: render.light[0].color = [1.0, 1.0, 1.0, 1.0]: a colour is three numbers (linear RGB), found 4\n   |\n16 | color = [1, 1, 1, 1]\n   |         ^^^^^^^^^^^^\n",
    },
    Case {
        name: "background with four numbers",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\nbackground = [1, 1, 1, 0]\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:14:14: render.background = [1.0, 1.0, 1.0, 0.0]: a colour is three numbers (linear RGB), found 4\n   |\n14 | background = [1, 1, 1, 0]\n   |              ^^^^^^^^^^^^\n",
    },
    Case {
        name: "mesh colour with two numbers",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\ncolor = [0.5, 0.5]\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:4:9: mesh.color = [0.5, 0.5]: a colour is three numbers (linear RGB), found 2\n  |\n4 | color = [0.5, 0.5]\n  |         ^^^^^^^^^^\n",
    },
    Case {
        name: "phi_deg with four angles",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\nphi_deg = [0, 0, 57.3, 1]\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:6:11: camera.phi_deg = [0.0, 0.0, 57.3, 1.0]: needs three angles [φ₀, φ₁, φ₂], found 4\n  |\n6 | phi_deg = [0, 0, 57.3, 1]\n  |           ^^^^^^^^^^^^^^^\n",
    },
    Case {
        name: "light direction zero",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[[render.light]]\ndirection = [0, 0, 0]\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:15:13: render.light[0].direction = [0, 0, 0]: a direction must not be zero\n   |\n15 | direction = [0, 0, 0]\n   |             ^^^^^^^^^\n",
    },
    Case {
        name: "light angle 90",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[[render.light]]\ndirection = [0, 1, 0]\nangle_deg = 90\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:16:13: render.light[0].angle_deg = 90: must be from 0 to below 90 degrees\n   |\n16 | angle_deg = 90\n   |             ^^\n",
    },
    Case {
        name: "light intensity negative",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[[render.light]]\ndirection = [0, 1, 0]\nintensity = -1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:16:13: render.light[0].intensity = -1: must be a number ≥ 0\n   |\n16 | intensity = -1\n   |             ^^\n",
    },
    Case {
        name: "ground colour negative",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\nground_color = [0.5, -0.5, 0.5]\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:14:16: render.ground_color = [0.5, -0.5, 0.5]: a colour is three finite numbers ≥ 0 (linear RGB)\n   |\n14 | ground_color = [0.5, -0.5, 0.5]\n   |                ^^^^^^^^^^^^^^^^\n",
    },
    Case {
        name: "frames zero",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 0\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:5:10: camera.frames = 0: must be from 1 to 1000000\n  |\n5 | frames = 0\n  |          ^\n",
    },
    Case {
        name: "frames beyond the limit",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 1000001\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:5:10: camera.frames = 1000001: must be from 1 to 1000000\n  |\n5 | frames = 1000001\n  |          ^^^^^^^\n",
    },
    Case {
        name: "width zero",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 0\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:11:9: render.width = 0: must be from 1 to 32768\n   |\n11 | width = 0\n   |         ^\n",
    },
    Case {
        name: "width beyond the limit",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 40000\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:11:9: render.width = 40000: must be from 1 to 32768\n   |\n11 | width = 40000\n   |         ^^^^^\n",
    },
    Case {
        name: "samples zero",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 0\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:13:11: render.samples = 0: must be from 1 to 65536\n   |\n13 | samples = 0\n   |           ^\n",
    },
    Case {
        name: "field of view 180",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\nfov_y_deg = 180\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:6:13: camera.fov_y_deg = 180: must be between 0 and 180 degrees\n  |\n6 | fov_y_deg = 180\n  |             ^^^\n",
    },
    Case {
        name: "fps zero",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\nfps = 0\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:6:7: camera.fps = 0: must be a positive number\n  |\n6 | fps = 0\n  |       ^\n",
    },
    Case {
        name: "a typo in a key",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\nframe = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:6:1: unknown field `frame`, expected one of `fov_y_deg`, `frames`, `fps`, `spacing`, `ease`, `distance`, `orientation`, `shape_deg`, `branch`, `phi_deg`, `keyframe`, `orbit`\n  |\n6 | frame = 4\n  | ^^^^^\n",
    },
    Case {
        name: "a string where a number goes",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = \"16\"\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:11:9: invalid type: string \"16\", expected i64\n   |\n11 | width = \"16\"\n   |         ^^^^\n",
    },
    Case {
        name: "TOML syntax error",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:11:9: extra `=`, expected nothing\n   |\n11 | width = = 16\n   |         ^\n",
    },
    Case {
        name: "scene not UTF-8",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1 # caf\xe9\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:13:18: not valid UTF-8 text (byte 0xe9); TOML files are UTF-8\n   |\n13 | samples = 1 # caf�\n   |                  ^\n",
    },
    Case {
        name: "scene file missing",
        files: &[],
        remove: &[],
        args: &["render", "nope.toml"],
        env: &[],
        code: 2,
        stderr: "error: nope.toml: cannot read the scene file: No such file or directory (os error 2)\n",
    },
    Case {
        name: "no camera path",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:1:1: camera: no path; give [[camera.keyframe]] tables (two or more) or a [camera.orbit] table\n  |\n1 | [mesh]\n  | ^\n",
    },
    Case {
        name: "one keyframe",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:6:1: camera.keyframe: a path needs at least two keyframes ([[camera.keyframe]] tables), found 1\n  |\n6 | [[camera.keyframe]]\n  | ^^^^^^^^^^^^^^^^^^^\n",
    },
    Case {
        name: "orbit and keyframes",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[camera.orbit]\nradius = 3\nelevation_deg = 10\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:6:1: camera.orbit cannot be combined with [[camera.keyframe]] tables: an orbit makes its own keyframes\n  |\n6 | [camera.orbit]\n  | ^^^^^^^^^^^^^^\n",
    },
    Case {
        name: "orbit elevation 90",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[camera.orbit]\nradius = 3\nelevation_deg = 90\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:8:17: camera.orbit.elevation_deg = 90: must be between -90 and 90 degrees (the poles have no level horizon to start from)\n  |\n8 | elevation_deg = 90\n  |                 ^^\n",
    },
    Case {
        name: "orbit sweep zero",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[camera.orbit]\nradius = 3\nelevation_deg = 10\nsweep_deg = 0\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:9:13: camera.orbit.sweep_deg = 0: must be from -360 to 360 degrees and not 0\n  |\n9 | sweep_deg = 0\n  |             ^\n",
    },
    Case {
        name: "keyframe at the object",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [0, 0, 0]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:7:12: camera.keyframe[0].position is at the object (the origin): a camera there has no view direction\n  |\n7 | position = [0, 0, 0]\n  |            ^^^^^^^^^\n",
    },
    Case {
        name: "two keyframes at one position",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:7:12: camera.keyframe[0] is at the same position as camera.keyframe[1]: a segment needs two different places\n  |\n7 | position = [3, 0.7, 2.5]\n  |            ^^^^^^^^^^^^^\n",
    },
    Case {
        name: "roll with a level horizon",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\norientation = \"level\"\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\nroll_deg = 10\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:11:12: camera.keyframe[1].roll_deg: with camera.orientation = \"level\" the horizon is level in every frame\n   |\n11 | roll_deg = 10\n   |            ^^\n",
    },
    Case {
        name: "pattern too short for the frames",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 60\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:16:11: output.pattern = \"f_#\": 60 frames need 2 digits, so that the file names sort in frame order: write f_##\n   |\n16 | pattern = \"f_#\"\n   |           ^^^^^\n",
    },
    Case {
        name: "pattern with a NUL byte",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f\\u0000_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:16:11: output.pattern = \"f\\0_#\": a file name must not contain control characters\n   |\n16 | pattern = \"f\\u0000_#\"\n   |           ^^^^^^^^^^^\n",
    },
    Case {
        name: "pattern of 300 characters",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:16:11: output.pattern = \"aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa_#\": the frame files' names would be 306 bytes long, and a file name has at most 255\n   |\n16 | pattern = \"aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa_#\"\n   |           ^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^\n",
    },
    Case {
        name: "pattern without a # run",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"frame\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:16:11: output.pattern = \"frame\": a file stem with one run of # for the frame number (like \"frame_####\"), without folders or an extension\n   |\n16 | pattern = \"frame\"\n   |           ^^^^^^^\n",
    },
    Case {
        name: "pattern with two # runs",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f#_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:16:11: output.pattern = \"f#_#\": a file stem with one run of # for the frame number (like \"frame_####\"), without folders or an extension\n   |\n16 | pattern = \"f#_#\"\n   |           ^^^^^^\n",
    },
    Case {
        name: "pattern with a folder",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"a/f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:16:11: output.pattern = \"a/f_#\": a file stem with one run of # for the frame number (like \"frame_####\"), without folders or an extension\n   |\n16 | pattern = \"a/f_#\"\n   |           ^^^^^^^\n",
    },
    Case {
        name: "mesh file missing",
        files: &[("s.toml", b"[mesh]\npath = \"gone.obj\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &["m.obj"],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: scene s.toml: mesh.path: cannot read mesh gone.obj: No such file or directory (os error 2)\n",
    },
    Case {
        name: "OBJ vertex that is not a number",
        files: &[("m.obj", b"v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: scene s.toml: mesh.path: mesh m.obj: not a valid OBJ file: position parse error (line 2: `v 1 x 0`)\n",
    },
    Case {
        name: "OBJ face index out of bounds",
        files: &[("m.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: scene s.toml: mesh.path: mesh m.obj: not a valid OBJ file: face vertex index out of bounds (line 4: `f 1 2 7`)\n",
    },
    Case {
        name: "OBJ vertex beyond f32",
        files: &[("m.obj", b"v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: scene s.toml: mesh.path: mesh m.obj: a vertex has a coordinate that is not a finite number within f32's range (±3.4e38) (line 2: `v 1e39 0 0`)\n",
    },
    Case {
        name: "OBJ without faces",
        files: &[("m.obj", b"v 0 0 0\nv 1 0 0\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: scene s.toml: mesh.path: mesh m.obj: it has no triangles\n",
    },
    Case {
        name: "OBJ whose triangles have no area",
        files: &[("m.obj", b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 1 2 3\nf 1 2 3\nf 1 2 3\nf 1 2 3\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: scene s.toml: mesh.path: mesh m.obj: every triangle has zero area (5 of them)\n",
    },
    Case {
        name: "OBJ texture index without vt",
        files: &[("m.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1 2/2/2 3/3/3\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: scene s.toml: mesh.path: mesh m.obj: not a valid OBJ file: face corner 1/1/1 refers to texture coordinate 1, but the file has no vt lines (line 4: `f 1/1/1 2/2/2 3/3/3`)\n",
    },
    Case {
        name: "OBJ normal index without vn",
        files: &[("m.obj", b"vt 0 0\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1 2/1/2 3/1/3\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: scene s.toml: mesh.path: mesh m.obj: not a valid OBJ file: face corner 1/1/1 refers to normal 1, but the file has no vn lines (line 5: `f 1/1/1 2/1/2 3/1/3`)\n",
    },
    Case {
        name: "OBJ not UTF-8",
        files: &[("m.obj", b"v 0 0 0\xff\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: scene s.toml: mesh.path: mesh m.obj: not valid UTF-8 text, so not an OBJ file\n",
    },
    Case {
        name: "OBJ.gz that is not gzip",
        files: &[("m.obj.gz", b"not gzip"), ("s.toml", b"[mesh]\npath = \"m.obj.gz\"\nradius = 1\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: scene s.toml: mesh.path: mesh m.obj.gz: not a valid gzip file: unexpected end of file\n",
    },
    Case {
        name: "OBJ at 1e20 without a radius",
        files: &[("m.obj", b"v -1e20 0 0\nv 1e20 0 0\nv 0 1e20 0\nf 1 2 3\n"), ("s.toml", b"[mesh]\npath = \"m.obj\"\n[camera]\nframes = 4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: scene s.toml: mesh m.obj: its bounding radius is 1.118e20, outside the 1e-9 to 1e9 that f32 ray tracing handles; set mesh.radius to scale it\n",
    },
    Case {
        name: "MTL Kd with two numbers",
        files: &[("m.obj", b"mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nusemtl a\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"), ("m.mtl", b"newmtl a\nKd 0.5 0.5\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: scene s.toml: mesh.path: mesh m.obj: material library m.mtl, line 2: Kd needs three numbers (r g b), found `0.5 0.5`\n",
    },
    Case {
        name: "MTL Ka with one number",
        files: &[("m.obj", b"mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"), ("m.mtl", b"newmtl a\nKa 0.5\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: scene s.toml: mesh.path: mesh m.obj: material library m.mtl, line 2: Ka needs three numbers (r g b), found `0.5`\n",
    },
    Case {
        name: "MTL Kd nan",
        files: &[("m.obj", b"mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"), ("m.mtl", b"newmtl a\nKd nan nan nan\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: scene s.toml: mesh.path: mesh m.obj: material library m.mtl, line 2: Kd nan nan nan: a diffuse colour is three finite numbers ≥ 0 (linear RGB)\n",
    },
    Case {
        name: "MTL Kd negative",
        files: &[("m.obj", b"mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"), ("m.mtl", b"newmtl a\nKd -1 0 0\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: scene s.toml: mesh.path: mesh m.obj: material library m.mtl, line 2: Kd -1 0 0: a diffuse colour is three finite numbers ≥ 0 (linear RGB)\n",
    },
    Case {
        name: "MTL newmtl without a name",
        files: &[("m.obj", b"mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"), ("m.mtl", b"newmtl\nKd 1 0 0\n")],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: scene s.toml: mesh.path: mesh m.obj: material library m.mtl, line 1: newmtl needs a name\n",
    },
    Case {
        name: "frames range that overflows",
        files: &[],
        remove: &[],
        args: &["render", "s.toml", "--frames", "0..=18446744073709551615"],
        env: &[],
        code: 2,
        stderr: "error: --frames 0..=18446744073709551615: the scene has 4 frames, numbered 0..4\n",
    },
    Case {
        name: "frames range empty",
        files: &[],
        remove: &[],
        args: &["render", "s.toml", "--frames", "3..2"],
        env: &[],
        code: 2,
        stderr: "error: --frames 3..2: the range is empty\n",
    },
    Case {
        name: "frame beyond the scene",
        files: &[],
        remove: &[],
        args: &["render", "s.toml", "--frames", "9"],
        env: &[],
        code: 2,
        stderr: "error: --frames 9: the scene has 4 frames, numbered 0..4\n",
    },
    Case {
        name: "frames not a number",
        files: &[],
        remove: &[],
        args: &["render", "s.toml", "--frames", "abc"],
        env: &[],
        code: 2,
        stderr: "error: --frames abc: \"abc\" is not a frame number: invalid digit found in string\n",
    },
    Case {
        name: "negative shard index",
        files: &[],
        remove: &[],
        args: &["render", "s.toml", "--shard", "-1/2"],
        env: &[],
        code: 2,
        stderr: "error: --shard -1/2: expected INDEX/COUNT with 0 ≤ INDEX < COUNT, like 0/4\n",
    },
    Case {
        name: "shard index not below the count",
        files: &[],
        remove: &[],
        args: &["render", "s.toml", "--shard", "2/2"],
        env: &[],
        code: 2,
        stderr: "error: --shard 2/2: expected INDEX/COUNT with 0 ≤ INDEX < COUNT, like 0/4\n",
    },
    Case {
        name: "shard from an empty environment",
        files: &[],
        remove: &[],
        args: &["render", "s.toml", "--shard-from-env"],
        env: &[],
        code: 2,
        stderr: "error: --shard-from-env: none of FLYBY_SHARD_INDEX, SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX is set\n",
    },
    Case {
        name: "shard index without a count",
        files: &[],
        remove: &[],
        args: &["render", "s.toml", "--shard-from-env"],
        env: &[("SLURM_ARRAY_TASK_ID", "3")],
        code: 2,
        stderr: "error: --shard-from-env: SLURM_ARRAY_TASK_ID gives the shard index but nothing gives the shard count: pass --shard-count N or set FLYBY_SHARD_COUNT (the number of shards of the whole sequence)\n",
    },
    Case {
        name: "zero threads",
        files: &[],
        remove: &[],
        args: &["render", "s.toml", "--threads", "0"],
        env: &[],
        code: 2,
        stderr: "error: invalid value '0' for '--threads <N>': 0 is not in 1..=1024\n\nFor more information, try '--help'.\n",
    },
    Case {
        name: "unknown flag",
        files: &[],
        remove: &[],
        args: &["render", "s.toml", "--fast"],
        env: &[],
        code: 2,
        stderr: "error: unexpected argument '--fast' found\n\n  tip: to pass '--fast' as a value, use '-- --fast'\n\nUsage: flyby render <SCENE>\n\nFor more information, try '--help'.\n",
    },
    Case {
        name: "output folder is a file",
        files: &[("afile", b"x")],
        remove: &[],
        args: &["render", "s.toml", "-o", "afile"],
        env: &[],
        code: 2,
        stderr: "error: output directory afile: cannot create the directory: File exists (os error 17)\n",
    },
    Case {
        name: "bench with zero frames",
        files: &[],
        remove: &[],
        args: &["bench", "--frames", "0"],
        env: &[],
        code: 2,
        stderr: "error: invalid value '0' for '--frames <FRAMES>': 0 is not in 1..=1000\n\nFor more information, try '--help'.\n",
    },
    Case {
        name: "bench with zero width",
        files: &[],
        remove: &[],
        args: &["bench", "--width", "0"],
        env: &[],
        code: 2,
        stderr: "error: invalid value '0' for '--width <WIDTH>': 0 is not in 1..=32768\n\nFor more information, try '--help'.\n",
    },
    Case {
        name: "bench threads zero",
        files: &[],
        remove: &[],
        args: &["bench", "--threads", "1,0"],
        env: &[],
        code: 2,
        stderr: "error: invalid value '0' for '--threads <THREADS>': 0 is not in 1..=1024\n\nFor more information, try '--help'.\n",
    },
    Case {
        name: "verify a folder without a manifest",
        files: &[("d/x", b"x")],
        remove: &[],
        args: &["verify", "d"],
        env: &[],
        code: 2,
        stderr: "error: d: no manifest.json or manifest.shard-*.json; give the scene with --scene\n",
    },
    Case {
        name: "preview a folder without frames",
        files: &[("d/x", b"x")],
        remove: &[],
        args: &["preview", "d"],
        env: &[],
        code: 2,
        stderr: "error: d: no PNG frames\n",
    },
    Case {
        name: "preview a folder whose manifest is not one",
        files: &[("d/manifest.json", b"{\"frames\": []}")],
        remove: &[],
        args: &["preview", "d"],
        env: &[],
        code: 2,
        stderr: "error: d/manifest.json: not a flyby manifest: missing field `flyby_version` at line 1 column 14\n",
    },
    Case {
        name: "preview both outputs to stdout",
        files: &[("d/x", b"x")],
        remove: &[],
        args: &["preview", "d", "--gif", "-", "--sheet", "-"],
        env: &[],
        code: 2,
        stderr: "error: --gif - and --sheet -: only one of them can go to standard output\n",
    },
    Case {
        name: "preview written over a folder",
        files: &[("d/f_0.png", b"\x89PNG\x0d\n\x1a\n\x00\x00\x00\x0dIHDR\x00\x00\x00\x10\x00\x00\x00\x09\x08\x02\x00\x00\x00\xb4H;e\x00\x00\x01\x01IDATx\x9c\x0d\xcb!\x01D!\x10@\xc1\x8d@\x00\x04\x11\x90\xc8\x1f\x01A\x00\"l\x84\x17\x00A\x04$\x92\x08\x08\x02\x10a#\x10\xe1n\xfc\x88\x08N\x08B\x14>!\x0bUP\x01\xa1\x0bCX\xc2\x16\xae`\xc2\x13D<\xce\x13<\xd1\xf3y\xb2\xa7z\xd4\x83\xa7{\x86gy\xb6\xe7z\xcc\xf3\xfc?$\\\"$b\xe2K\xe4DMh\x82DO\x8c\xc4J\xec\xc4MX\xe2\xa5\x7f(\xb8B(\xc4\xc2W\xc8\x85Z\xd0\x02\x85^\x18\x85U\xd8\x85[\xb0\xc2+\xff\xa08%(Q\xf9\x94\xacTE\x15\x94\xae\x0ce)[\xb9\x8a)O\xff\xa1\xe1\x1a\xa1\x11\x1b_#7jC\x1b4zc4Vc7n\xc3\x1a\xaf\xfd\xc3\xc4M\xc2$N\xbeI\x9e\xd4\x89N\x98\xf4\xc9\x98\xac\xc9\x9e\xdc\x89M\xde\xfc\x87\x83;\x84C<|\x87|\xa8\x07=p\xe8\x87qX\x87}\xb8\x07;\xbc\xf3\x0f\x863\x82\x11\x8d\xcf\xc8F5\xd4\xc0\xe8\xc60\x96\xb1\x8dk\x98\xf1\x8c\x1f\x1a\xa1\xca\x81\xb7\xe7\xc9\x81\x00\x00\x00\x00IEND\xaeB`\x82"), ("d/f_1.png", b"\x89PNG\x0d\n\x1a\n\x00\x00\x00\x0dIHDR\x00\x00\x00\x10\x00\x00\x00\x09\x08\x02\x00\x00\x00\xb4H;e\x00\x00\x01\x01IDATx\x9c\x0d\xcb!\x01D!\x10@\xc1\x8d@\x00\x04\x11\x90\xc8\x1f\x01A\x00\"l\x84\x17\x00A\x04$\x92\x08\x08\x02\x10a#\x10\xe1n\xfc\x88\x08N\x08B\x14>!\x0bUP\x01\xa1\x0bCX\xc2\x16\xae`\xc2\x13D<\xce\x13<\xd1\xf3y\xb2\xa7z\xd4\x83\xa7{\x86gy\xb6\xe7z\xcc\xf3\xfc?$\\\"$b\xe2K\xe4DMh\x82DO\x8c\xc4J\xec\xc4MX\xe2\xa5\x7f(\xb8B(\xc4\xc2W\xc8\x85Z\xd0\x02\x85^\x18\x85U\xd8\x85[\xb0\xc2+\xff\xa08%(Q\xf9\x94\xacTE\x15\x94\xae\x0ce)[\xb9\x8a)O\xff\xa1\xe1\x1a\xa1\x11\x1b_#7jC\x1b4zc4Vc7n\xc3\x1a\xaf\xfd\xc3\xc4M\xc2$N\xbeI\x9e\xd4\x89N\x98\xf4\xc9\x98\xac\xc9\x9e\xdc\x89M\xde\xfc\x87\x83;\x84C<|\x87|\xa8\x07=p\xe8\x87qX\x87}\xb8\x07;\xbc\xf3\x0f\x863\x82\x11\x8d\xcf\xc8F5\xd4\xc0\xe8\xc60\x96\xb1\x8dk\x98\xf1\x8c\x1f\x1a\xa1\xca\x81\xb7\xe7\xc9\x81\x00\x00\x00\x00IEND\xaeB`\x82"), ("g/x", b"x")],
        remove: &[],
        args: &["preview", "d", "--gif", "g"],
        env: &[],
        code: 2,
        stderr: "error: writing g: it is a directory\n",
    },
    Case {
        name: "preview of frames of two sizes",
        files: &[("d/f_0.png", b"\x89PNG\x0d\n\x1a\n\x00\x00\x00\x0dIHDR\x00\x00\x00\x10\x00\x00\x00\x09\x08\x02\x00\x00\x00\xb4H;e\x00\x00\x01\x01IDATx\x9c\x0d\xcb!\x01D!\x10@\xc1\x8d@\x00\x04\x11\x90\xc8\x1f\x01A\x00\"l\x84\x17\x00A\x04$\x92\x08\x08\x02\x10a#\x10\xe1n\xfc\x88\x08N\x08B\x14>!\x0bUP\x01\xa1\x0bCX\xc2\x16\xae`\xc2\x13D<\xce\x13<\xd1\xf3y\xb2\xa7z\xd4\x83\xa7{\x86gy\xb6\xe7z\xcc\xf3\xfc?$\\\"$b\xe2K\xe4DMh\x82DO\x8c\xc4J\xec\xc4MX\xe2\xa5\x7f(\xb8B(\xc4\xc2W\xc8\x85Z\xd0\x02\x85^\x18\x85U\xd8\x85[\xb0\xc2+\xff\xa08%(Q\xf9\x94\xacTE\x15\x94\xae\x0ce)[\xb9\x8a)O\xff\xa1\xe1\x1a\xa1\x11\x1b_#7jC\x1b4zc4Vc7n\xc3\x1a\xaf\xfd\xc3\xc4M\xc2$N\xbeI\x9e\xd4\x89N\x98\xf4\xc9\x98\xac\xc9\x9e\xdc\x89M\xde\xfc\x87\x83;\x84C<|\x87|\xa8\x07=p\xe8\x87qX\x87}\xb8\x07;\xbc\xf3\x0f\x863\x82\x11\x8d\xcf\xc8F5\xd4\xc0\xe8\xc60\x96\xb1\x8dk\x98\xf1\x8c\x1f\x1a\xa1\xca\x81\xb7\xe7\xc9\x81\x00\x00\x00\x00IEND\xaeB`\x82"), ("d/f_1.png", b"\x89PNG\x0d\n\x1a\n\x00\x00\x00\x0dIHDR\x00\x00\x00\x08\x00\x00\x00\x08\x08\x02\x00\x00\x00Km)\xdc\x00\x00\x00\x80IDATx\x9c\x0d\xc91\x01\xc00\x08\x00A$ \x80\x01\x09\x8c\x19\x91\x90\x01\x01H@\xc2\x0b\x88\x90\x08\x89\xb0\xf6\xd6\x13\x11Tp!\x84\x14\xb6\xd0\xc2\x08\"\x86\x1an\x84\x91\xc66\xda\x18\xfbc\xa1\x0b_\xc4\"\x17{\xd1\x8bY\x7f\x14Zx\x11E\x16\xbb\xe8b\xea\x8fA\x07\x1fb\xc8a\x0f=\xcc\xfcq\xd0\x83\x1f\xe2\x90\x87}\xe8\xc3\x9c?.z\xf1K\\\xf2\xb2/}\x99\xfb\xc7C\x1f\xfe\x88G>\xf6\xa3\x1f\xf3\xf8\x00\xa4aF\x817yg\x83\x00\x00\x00\x00IEND\xaeB`\x82")],
        remove: &[],
        args: &["preview", "d"],
        env: &[],
        code: 2,
        stderr: "error: d/f_1.png: 8×8 differs from the first frame's 16×9\n",
    },
    Case {
        name: "pose file written over a folder",
        files: &[("d/x", b"x")],
        remove: &[],
        args: &["path", "s.toml", "--csv", "d"],
        env: &[],
        code: 2,
        stderr: "error: writing d: it is a directory\n",
    },
    Case {
        name: "pose CSV without position columns",
        files: &[("p.csv", b"a,b\n1,2\n")],
        remove: &[],
        args: &["check-roll", "p.csv"],
        env: &[],
        code: 2,
        stderr: "error: p.csv:1: the header has no columns x, y, z (the camera position)\n",
    },
    Case {
        name: "pose CSV with a bad number",
        files: &[("p.csv", b"x,y,z,qw,qx,qy,qz\n0,0,4,1,0,0,0\n0,zz,4,1,0,0,0\n")],
        remove: &[],
        args: &["check-roll", "p.csv"],
        env: &[],
        code: 2,
        stderr: "error: p.csv:3: column y: \"zz\" is not a finite number\n",
    },
    Case {
        name: "pose JSON that is not JSON",
        files: &[("p.json", b"{poses: 1}")],
        remove: &[],
        args: &["check-roll", "p.json"],
        env: &[],
        code: 2,
        stderr: "error: p.json:1: key must be a string at line 1 column 2\n",
    },
    Case {
        name: "pose file of another type",
        files: &[("p.txt", b"1")],
        remove: &[],
        args: &["check-roll", "p.txt"],
        env: &[],
        code: 2,
        stderr: "error: p.txt: a pose file is .csv or .json\n",
    },
    Case {
        name: "plot a bad scene",
        files: &[("s.toml", b"[mesh]\npath = \"m.obj\"\nradius = 1\n[camera]\nframes = -4\n[[camera.keyframe]]\nposition = [-3, 0.7, 2.5]\n[[camera.keyframe]]\nposition = [3, 0.7, 2.5]\n[render]\nwidth = 16\nheight = 9\nsamples = 1\n[output]\ndirectory = \"out\"\npattern = \"f_#\"\n")],
        remove: &[],
        args: &["plot", "s.toml"],
        env: &[],
        code: 2,
        stderr: "error: s.toml:5:10: camera.frames = -4: must be from 1 to 1000000\n  |\n5 | frames = -4\n  |          ^^\n",
    },
    Case {
        name: "preview at a frame rate a GIF cannot show",
        files: &[("d/f_0.png", b"not read before the flags are checked")],
        remove: &[],
        args: &["preview", "d", "--fps", "0"],
        env: &[],
        code: 2,
        stderr: "error: --fps 0: must be a number of frames per second above 0 and at most 50 (a GIF's limit)\n",
    },
    Case {
        name: "preview as MP4 without ffmpeg",
        files: &[("d/f_0.png", b"not read before ffmpeg is found")],
        remove: &[],
        args: &["preview", "d", "--mp4", "d/p.mp4"],
        env: &[("PATH", "/nonexistent")],
        code: 2,
        stderr: "error: --mp4: ffmpeg is not on the PATH; install it (Debian: apt install ffmpeg) or leave out --mp4\n",
    },
    Case {
        name: "PNG bit depth other than 8 or 16",
        files: &[],
        remove: &[],
        args: &["render", "s.toml", "--set", "output.png_bits=12"],
        env: &[],
        code: 2,
        stderr: "error: --set output.png_bits=12: output.png_bits = 12: must be 8 or 16\n",
    },
    Case {
        name: "view transform Blender does not have",
        files: &[],
        remove: &[],
        args: &["render", "s.toml", "--set", "output.view_transform=agxx"],
        env: &[],
        code: 2,
        stderr: "error: --set output.view_transform=agxx: unknown variant `agxx`, expected `standard` or `agx`\n",
    },
    Case {
        name: "EXR compression that is lossy or unknown",
        files: &[],
        remove: &[],
        args: &["render", "s.toml", "--set", "output.exr_compression=dwaa"],
        env: &[],
        code: 2,
        stderr: "error: --set output.exr_compression=dwaa: unknown variant `dwaa`, expected one of `none`, `rle`, `zips`, `zip`, `piz`\n",
    },
    Case {
        name: "background that is neither a colour nor transparent",
        files: &[],
        remove: &[],
        args: &["render", "s.toml", "--set", "render.background=clear"],
        env: &[],
        code: 2,
        stderr: "error: --set render.background=clear: render.background = \"clear\": a colour is three numbers (linear RGB), like [0.9, 0.9, 0.9], or \"transparent\"\n",
    },
    Case {
        name: "override of a misspelt key",
        files: &[],
        remove: &[],
        args: &["render", "s.toml", "--set", "render.sampels=4"],
        env: &[],
        code: 2,
        stderr: "error: --set render.sampels=4: unknown field `sampels`, expected one of `width`, `height`, `samples`, `background`, `sky`, `ambient_occlusion`, `ground`, `ground_color`, `light`\n",
    },
    Case {
        name: "override without a value",
        files: &[],
        remove: &[],
        args: &["render", "s.toml", "--set", "render.samples"],
        env: &[],
        code: 2,
        stderr: "error: --set render.samples: expected KEY=VALUE, like render.samples=64\n",
    },
    Case {
        name: "sample count shortcut out of range",
        files: &[],
        remove: &[],
        args: &["path", "s.toml", "--samples", "0"],
        env: &[],
        code: 2,
        stderr: "error: --samples 0: render.samples = 0: must be from 1 to 65536\n",
    },
    Case {
        name: "override of a scene key for a folder of frames",
        files: &[],
        remove: &[],
        args: &["check-roll", ".", "--width", "64"],
        env: &[],
        code: 2,
        stderr: "error: --width 64: overrides a scene key, but . is not a scene (.toml)\n",
    },
    Case {
        name: "frame step of zero",
        files: &[],
        remove: &[],
        args: &["render", "s.toml", "--frames", "0..4:0"],
        env: &[],
        code: 2,
        stderr: "error: --frames 0..4:0: the step \"0\" is not a whole number ≥ 1\n",
    },
    Case {
        name: "thread count from the environment that is not a number",
        files: &[],
        remove: &[],
        args: &["render", "s.toml"],
        env: &[("RAYON_NUM_THREADS", "all")],
        code: 2,
        stderr: "error: RAYON_NUM_THREADS=all: expected a number of threads from 1 to 1024 (0 or empty: all cores)\n",
    },
];

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut files = BTreeMap::new();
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

#[test]
fn the_catalogue_covers_at_least_sixty_cases() {
    assert!(CASES.len() >= 60, "{}", CASES.len());
    let mut names: Vec<&str> = CASES.iter().map(|c| c.name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), CASES.len(), "case names are unique");
}

#[test]
fn every_bad_input_gets_its_message_and_exit_code_and_writes_nothing() {
    let mut failures = Vec::new();
    for case in CASES {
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
        let before = snapshot(dir.path());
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
        let after = snapshot(dir.path());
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
        CASES.len(),
        failures.join("\n\n")
    );
}
