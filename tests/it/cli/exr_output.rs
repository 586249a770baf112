//! EXR frames as compositors read them: the passes' channels and what they
//! must satisfy together, the camera's standard attributes, compressions;
//! and PNG frames through the AgX view transform. (Blender's own reading of
//! the same files is a documented check: tests/interchange/check_blender_compositor.py.)

use super::common::{bunny, flyby, render_ok, stderr, tiny_scene, write};
use exr::meta::attribute::AttributeValue;
use exr::prelude::*;
use std::collections::HashMap;
use std::path::Path;

/// The channels, in the file's (sorted) order.
const CHANNELS: [&str; 19] = [
    "A",
    "B",
    "G",
    "N.X",
    "N.Y",
    "N.Z",
    "R",
    "albedo.B",
    "albedo.G",
    "albedo.R",
    "depth.Z",
    "id.V",
    "object.B",
    "object.G",
    "object.R",
    "object.alpha",
    "shadow.B",
    "shadow.G",
    "shadow.R",
];

/// `f` lines of scenes/meshes/bunny.obj, all triangles.
const BUNNY_TRIANGLES: u32 = 3674;

/// f32 sums of a pixel's samples, divided: the passes agree to this.
const SUM_TOLERANCE: f32 = 1e-5;

struct Frame {
    width: usize,
    channels: HashMap<String, FlatSamples>,
    attributes: LayerAttributes,
    compression: Compression,
}

impl Frame {
    fn f32s(&self, name: &str) -> Vec<f32> {
        self.channels[name].values_as_f32().collect()
    }
}

fn read(file: &Path) -> Frame {
    let image = read_all_flat_layers_from_file(file).unwrap();
    assert_eq!(image.layer_data.len(), 1, "one part");
    let layer = &image.layer_data[0];
    let names: Vec<String> = layer.channel_data.list.iter().map(|c| c.name.to_string()).collect();
    assert_eq!(names, CHANNELS);
    Frame {
        width: layer.size.x(),
        channels: layer
            .channel_data
            .list
            .iter()
            .map(|c| (c.name.to_string(), c.sample_data.clone()))
            .collect(),
        attributes: layer.attributes.clone(),
        compression: layer.encoding.compression,
    }
}

fn row_vector_times(p: [f64; 3], m: &[f32; 16]) -> [f64; 4] {
    std::array::from_fn(|j| {
        (0..4)
            .map(|i| [p[0], p[1], p[2], 1.0][i] * f64::from(m[4 * i + j]))
            .sum()
    })
}

#[test]
fn exr_frames_carry_the_passes_and_the_camera() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let text = tiny_scene(&bunny(), 12, "", "format = \"exr\"\npattern = \"f_##\"");
    let scene = write(d, "s.toml", &text.replace("samples = 4", "samples = 9"));
    render_ok(&scene, &d.join("ground"), &["--frames", "7"]);
    render_ok(
        &scene,
        &d.join("bare"),
        &["--frames", "7", "--set", "render.ground=false"],
    );
    let f = read(&d.join("ground/f_07.exr"));
    let n = f.width * 36;
    let [r, g, b, a] = ["R", "G", "B", "A"].map(|c| f.f32s(c));
    let [or, og, ob, oa] = ["object.R", "object.G", "object.B", "object.alpha"].map(|c| f.f32s(c));
    let shadow = ["shadow.R", "shadow.G", "shadow.B"].map(|c| f.f32s(c));
    let normal = ["N.X", "N.Y", "N.Z"].map(|c| f.f32s(c));
    let depth = f.f32s("depth.Z");
    let FlatSamples::U32(id) = &f.channels["id.V"] else {
        panic!("id.V is not u32: {:?}", f.channels["id.V"]);
    };
    assert_eq!(f.compression, Compression::ZIP16, "ZIP by default");

    let (mut object_pixels, mut shadowed, mut ground_only) = (0, 0, 0);
    for i in 0..n {
        // The object is part of the beauty: its coverage at most the
        // beauty's, and where it covers the whole pixel it is the beauty.
        assert!(
            oa[i] <= a[i] + SUM_TOLERANCE,
            "pixel {i}: object alpha {} > alpha {}",
            oa[i],
            a[i]
        );
        if oa[i] == 1.0 {
            assert_eq!([or[i], og[i], ob[i]], [r[i], g[i], b[i]], "pixel {i}");
        }
        // Depth is finite exactly where something covers the pixel, and a
        // triangle is named exactly where the mesh does.
        assert_eq!(
            a[i] > 0.0,
            depth[i].is_finite(),
            "pixel {i}: alpha {}, depth {}",
            a[i],
            depth[i]
        );
        assert_eq!(
            oa[i] > 0.0,
            id[i] > 0,
            "pixel {i}: object alpha {}, id {}",
            oa[i],
            id[i]
        );
        assert!(
            id[i] <= BUNNY_TRIANGLES,
            "pixel {i}: id {} beyond the bunny's triangles",
            id[i]
        );
        for s in &shadow {
            assert!((0.0..=1.0).contains(&s[i]), "pixel {i}: shadow {}", s[i]);
        }
        let len = (normal[0][i].powi(2) + normal[1][i].powi(2) + normal[2][i].powi(2)).sqrt();
        assert!(
            len <= 1.0 + SUM_TOLERANCE && (a[i] == 0.0) == (len == 0.0),
            "pixel {i}: |N| = {len}"
        );
        object_pixels += usize::from(oa[i] > 0.0);
        shadowed += usize::from(oa[i] == 0.0 && shadow[0][i] < 0.9);
        ground_only += usize::from(oa[i] == 0.0 && a[i] > 0.0 && normal[1][i] > 0.999);
    }
    assert!(object_pixels > 200, "the bunny covers {object_pixels} pixels");
    assert!(
        shadowed > 5,
        "the ground under the bunny is shadowed in {shadowed} pixels"
    );
    assert!(ground_only > 200, "the ground (normal +Y) covers {ground_only} pixels");
    let ids: std::collections::HashSet<u32> = id.iter().copied().collect();
    assert!(ids.len() > 100, "{} triangles named", ids.len());

    // Without a ground the beauty is the object, and nothing is shadowed.
    let bare = read(&d.join("bare/f_07.exr"));
    for (beauty, object) in [("R", "object.R"), ("A", "object.alpha")] {
        let (x, y) = (bare.f32s(beauty), bare.f32s(object));
        assert!(
            x.iter().zip(&y).all(|(x, y)| (x - y).abs() <= SUM_TOLERANCE),
            "{beauty} vs {object}"
        );
    }
    assert!(bare.f32s("shadow.G").iter().all(|&s| s == 1.0));

    // The camera, in OpenEXR's standard attributes: the camera looks at
    // the object's centre (the origin) from distance 4 ("distance =
    // constant" from the first keyframe), so the origin is at camera-space
    // (0, 0, 4) and in the middle of the image.
    let at = &f.attributes;
    let w2c = at.world_to_camera.expect("worldToCamera");
    let origin = row_vector_times([0.0; 3], &w2c);
    let distance = (3.0176f64.powi(2) + 0.6946f64.powi(2) + 2.5321f64.powi(2)).sqrt();
    assert!(origin[0].abs() < 1e-5 && origin[1].abs() < 1e-5, "{origin:?}");
    assert!(
        (origin[2] - distance).abs() < 1e-5 && origin[3] == 1.0,
        "{origin:?} vs {distance}"
    );
    let ndc = row_vector_times([0.0; 3], &at.world_to_normalized_device.expect("worldToNDC"));
    assert!(
        (ndc[0] / ndc[3] - 0.5).abs() < 1e-6 && (ndc[1] / ndc[3] - 0.5).abs() < 1e-6,
        "{ndc:?}"
    );
    // A point one unit up in camera space lands tan(20°)·4 … above the centre.
    let up = [w2c[1], w2c[5], w2c[9]].map(f64::from);
    let p = row_vector_times(up, &at.world_to_normalized_device.unwrap());
    let want = 0.5 - 0.5 / (distance * 20f64.to_radians().tan());
    assert!((p[1] / p[3] - want).abs() < 1e-5, "{} vs {want}", p[1] / p[3]);
    assert_eq!(at.vertical_field_of_view, Some(40.0));
    let fov_x = 2.0 * (20f64.to_radians().tan() * 64.0 / 36.0).atan();
    assert!((f64::from(at.horizontal_field_of_view.unwrap()) - fov_x.to_degrees()).abs() < 1e-4);
    assert_eq!(at.frames_per_second, Some((24, 1)), "the default 24 fps");
    assert!(matches!(
        at.other.get(&Text::from("imageCounter")),
        Some(AttributeValue::I32(7))
    ));
}

#[test]
fn exr_compression_is_chosen_in_the_scene_and_every_kind_reads_back_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(
        d,
        "s.toml",
        &tiny_scene(&bunny(), 1, "", "format = \"exr\"\npattern = \"f_#\""),
    );
    let mut first: Option<Vec<f32>> = None;
    for (key, kind) in [
        ("none", Compression::Uncompressed),
        ("rle", Compression::RLE),
        ("zips", Compression::ZIP1),
        ("piz", Compression::PIZ),
    ] {
        let out = d.join(key);
        render_ok(&scene, &out, &["--set", &format!("output.exr_compression={key}")]);
        let f = read(&out.join("f_0.exr"));
        assert_eq!(f.compression, kind, "{key}");
        let pixels: Vec<f32> = CHANNELS.iter().flat_map(|c| f.f32s(c)).collect();
        match &first {
            None => first = Some(pixels),
            Some(p) => assert!(
                p.iter().zip(&pixels).all(|(x, y)| x.to_bits() == y.to_bits()),
                "{key} is lossless"
            ),
        }
    }
}

/// The same EXR frames from separate processes, byte for byte: their
/// custom header attributes must not follow a hash map's per-process order
/// (with two in one map, each frame had an even chance of differing).
#[test]
fn exr_frames_are_the_same_bytes_from_every_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(
        d,
        "s.toml",
        &tiny_scene(&bunny(), 8, "", "format = \"exr\"\npattern = \"f_#\""),
    );
    let small = ["--width", "8", "--height", "6", "--samples", "1"];
    render_ok(&scene, &d.join("a"), &small);
    render_ok(&scene, &d.join("b"), &[&small[..], &["--threads", "1"]].concat());
    for frame in 0..8 {
        let name = format!("f_{frame}.exr");
        let (a, b) = (
            std::fs::read(d.join("a").join(&name)).unwrap(),
            std::fs::read(d.join("b").join(&name)).unwrap(),
        );
        assert!(a == b, "{name} differs between two runs");
    }
}

#[test]
fn agx_view_keeps_highlights_that_standard_clips() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A light four times too bright: Standard clips most of the lit bunny.
    let scene = write(
        d,
        "s.toml",
        &tiny_scene(
            &bunny(),
            1,
            "light = [{ direction = [0.5, 1.0, 0.7], intensity = 12.0 }]",
            "pattern = \"f_#\"",
        ),
    );
    render_ok(&scene, &d.join("standard"), &[]);
    render_ok(&scene, &d.join("agx"), &["--set", "output.view_transform=\"agx\""]);
    let pixels = |dir: &str| image::open(d.join(dir).join("f_0.png")).unwrap().to_rgb8().into_raw();
    let (standard, agx) = (pixels("standard"), pixels("agx"));
    let white = |p: &[u8]| p.chunks(3).filter(|c| c.iter().all(|&v| v == 255)).count();
    assert!(
        white(&standard) > 50,
        "Standard clips {} pixels to white",
        white(&standard)
    );
    assert_eq!(white(&agx), 0, "AgX rolls them off");
    let o = flyby(&["verify", d.join("agx").to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
}
