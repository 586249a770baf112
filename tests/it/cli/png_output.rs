//! PNG frames as viewers and compositors read them: colour-space chunks,
//! 16-bit channels, and transparent frames that composite back to the
//! opaque ones.

use super::common::{bunny, render_ok, tiny_scene, write};
use std::path::Path;

/// The header facts a reader acts on.
struct PngFacts {
    color: png::ColorType,
    depth: png::BitDepth,
    srgb: Option<png::SrgbRenderingIntent>,
    gamma: Option<u32>,
    white_and_red: Option<[u32; 4]>,
    pixels: Vec<u8>,
}

fn read(file: &Path) -> PngFacts {
    let mut reader = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(file).unwrap()))
        .read_info()
        .unwrap();
    let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
    reader.next_frame(&mut pixels).unwrap();
    let info = reader.info();
    PngFacts {
        color: info.color_type,
        depth: info.bit_depth,
        srgb: info.srgb,
        gamma: info.gamma().map(|g| g.into_scaled()),
        white_and_red: info
            .chromaticities()
            .map(|c| [c.white.0, c.white.1, c.red.0, c.red.1].map(|v| v.into_scaled())),
        pixels,
    }
}

/// sRGB-encoded (0 ..= 1) to linear.
fn linear(s: f64) -> f64 {
    if s <= 0.04045 {
        s / 12.92
    } else {
        ((s + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear (0 ..= 1) to sRGB-encoded.
fn encoded(l: f64) -> f64 {
    if l <= 0.0031308 {
        12.92 * l
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

#[test]
fn pngs_are_tagged_srgb_and_come_in_8_or_16_bits_opaque_or_transparent() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(
        d,
        "s.toml",
        &tiny_scene(&bunny(), 2, "background = [0.2, 0.4, 0.9]", "pattern = \"f_#\""),
    );
    let (opaque, deep, clear) = (d.join("opaque"), d.join("deep"), d.join("clear"));
    render_ok(&scene, &opaque, &["--frames", "1"]);
    render_ok(&scene, &deep, &["--frames", "1", "--set", "output.png_bits=16"]);
    render_ok(
        &scene,
        &clear,
        &["--frames", "1", "--set", "render.background=\"transparent\""],
    );
    let [o, h, t] = [&opaque, &deep, &clear].map(|dir| read(&dir.join("f_1.png")));

    for (facts, color, depth) in [
        (&o, png::ColorType::Rgb, png::BitDepth::Eight),
        (&h, png::ColorType::Rgb, png::BitDepth::Sixteen),
        (&t, png::ColorType::Rgba, png::BitDepth::Eight),
    ] {
        assert_eq!((facts.color, facts.depth), (color, depth));
        assert_eq!(facts.srgb, Some(png::SrgbRenderingIntent::Perceptual));
        // PNG 3 §11.3.2.5: the gAMA and cHRM that stand for sRGB.
        assert_eq!(facts.gamma, Some(45455));
        assert_eq!(facts.white_and_red, Some([31270, 32900, 64000, 33000]));
    }

    // 16 bits: the 8-bit values, finer (the same encoding, rounded to 65535).
    let mut worst16 = 0;
    for (i, &v8) in o.pixels.iter().enumerate() {
        let v16 = u16::from_be_bytes([h.pixels[2 * i], h.pixels[2 * i + 1]]);
        worst16 = worst16.max((i32::from(v16) - i32::from(v8) * 257).abs());
    }
    assert!(worst16 <= 129, "16-bit values within half an 8-bit step: {worst16}");
    assert!(
        h.pixels.chunks(2).any(|c| u16::from_be_bytes([c[0], c[1]]) % 257 != 0),
        "16-bit values use the extra precision"
    );

    // Transparent, composited over the background in linear light (straight
    // alpha), gives the opaque frame back to within the two frames'
    // roundings.
    let bg = [0.2, 0.4, 0.9];
    let (mut worst, mut partial, mut clipped) = (0.0f64, 0, 0);
    for (rgba, rgb) in t.pixels.chunks(4).zip(o.pixels.chunks(3)) {
        let a = f64::from(rgba[3]) / 255.0;
        if a > 0.0 && a < 1.0 {
            partial += 1;
        }
        for c in 0..3 {
            let over = linear(f64::from(rgba[c]) / 255.0) * a + bg[c] * (1.0 - a);
            if rgba[c] == 255 && a < 1.0 {
                // A bright edge whose straight colour exceeds 1: a PNG
                // clips it (the opaque frame adds the background first).
                clipped += 1;
                continue;
            }
            worst = worst.max((encoded(over) * 255.0 - f64::from(rgb[c])).abs());
        }
    }
    assert!(
        partial > 100,
        "the ground's fade and the edges are partly covered: {partial}"
    );
    assert!(worst <= 2.0, "composited back within 2/255: {worst}");
    assert!(
        clipped * 100 < t.pixels.len(),
        "few clipped edge channels (under 1 %): {clipped}"
    );
    let corner = &t.pixels[..4];
    assert_eq!(corner, [0, 0, 0, 0], "nothing behind the top corner");
}
