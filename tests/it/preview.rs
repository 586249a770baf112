//! `flyby preview`: the GIF, the contact sheet and the MP4 of a rendered sequence.

use crate::common::*;

#[test]
fn previews_of_a_sequence() {
    let dir = tempfile::tempdir().unwrap();
    let text = tiny_scene(&bunny(), 5, "", "").replace("frames = 5\n", "frames = 5\nfps = 30\n");
    let scene = write(dir.path(), "s.toml", &text);
    let out_dir = dir.path().join("out");
    render_ok(&scene, &out_dir, &[]);
    // A PNG the manifest does not list is not a frame of the sequence.
    std::fs::copy(out_dir.join("frame_0002.png"), out_dir.join("notes.png")).unwrap();
    let o = flyby(&["preview", out_dir.to_str().unwrap(), "--width", "32", "--columns", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stderr(&o),
        format!(
            "wrote {0}/preview.gif (5 frames, 32×18, 30 fps) and {0}/contact_sheet.png (5 of 5 frames, every frame)\n",
            out_dir.display()
        )
    );
    let sheet = image::open(out_dir.join("contact_sheet.png")).unwrap().to_rgb8();
    // Five 64×36 thumbnails, two per row: three rows.
    assert_eq!(sheet.dimensions(), (2 * 64, 3 * 36));
    // Each thumbnail is labelled with its frame number, white on a dark box.
    let white = |x0: u32, y0: u32| {
        (0..16)
            .flat_map(|y| (0..16).map(move |x| (x0 + 3 + x, y0 + 3 + y)))
            .filter(|&(x, y)| sheet.get_pixel(x, y).0 == [255; 3])
            .count()
    };
    assert!(white(0, 0) > 20 && white(64, 36 * 2) > 20, "labels 0 and 4");
    let gif = std::fs::read(out_dir.join("preview.gif")).unwrap();
    assert!(gif.starts_with(b"GIF89a"));
    let decoder = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(gif)).unwrap();
    use image::AnimationDecoder;
    let frames = decoder.into_frames().collect_frames().unwrap();
    assert_eq!(frames.len(), 5);
    assert_eq!(frames[0].buffer().dimensions(), (32, 18));
    // The scene's 30 fps in hundredths of a second: 3, 4, 3, 3, 4 (1/6 s for 5 frames).
    let delays: Vec<u32> = frames
        .iter()
        .map(|f| f.delay().numer_denom_ms().0 / f.delay().numer_denom_ms().1)
        .collect();
    assert_eq!(delays, [30, 40, 30, 30, 40]);

    // A chosen step, and the frame rate's bound.
    let o = flyby(&["preview", out_dir.to_str().unwrap(), "--sheet-step", "2"]);
    assert!(
        stderr(&o).contains("(3 of 5 frames, every 2nd frame)"),
        "{}",
        stderr(&o)
    );
    let o = flyby(&["preview", out_dir.to_str().unwrap(), "--fps", "60"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o),
        "error: --fps 60: must be a number of frames per second above 0 and at most 50 (a GIF's limit)\n"
    );

    let o = flyby(&["preview", dir.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o), format!("error: {}: no PNG frames\n", dir.path().display()));
}

#[test]
fn previews_as_mp4_with_ffmpeg() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "s.toml", &tiny_scene(&bunny(), 6, "", ""));
    let out_dir = dir.path().join("out");
    render_ok(&scene, &out_dir, &[]);
    let mp4 = out_dir.join("preview.mp4");
    // Without ffmpeg on the PATH: a clear message, and nothing written.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_flyby"))
        .args(["preview", out_dir.to_str().unwrap(), "--mp4", mp4.to_str().unwrap()])
        .env("PATH", dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o),
        "error: --mp4: ffmpeg is not on the PATH; install it (Debian: apt install ffmpeg) or leave out --mp4\n"
    );
    assert!(!mp4.exists() && !out_dir.join("preview.gif").exists());

    let probe = std::process::Command::new("ffprobe").arg("-version").output();
    if !probe.is_ok_and(|p| p.status.success()) {
        skipped(
            "preview::previews_as_mp4_with_ffmpeg",
            "ffmpeg/ffprobe are not installed (apt install ffmpeg)",
        );
        return;
    }
    let preview_at = |fps: &str| {
        let o = flyby(&[
            "preview",
            out_dir.to_str().unwrap(),
            "--mp4",
            mp4.to_str().unwrap(),
            "--fps",
            fps,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };
    preview_at("12");
    let ffprobe = |entries: &str, format: &str| {
        let p = std::process::Command::new("ffprobe")
            .args(["-v", "error", "-show_entries", entries, "-of", format])
            .arg(&mp4)
            .output()
            .unwrap();
        String::from_utf8_lossy(&p.stdout).into_owned()
    };
    assert_eq!(
        ffprobe(
            "stream=codec_name,pix_fmt,width,height,r_frame_rate,nb_frames",
            "default=noprint_wrappers=1"
        ),
        "codec_name=h264\nwidth=64\nheight=36\npix_fmt=yuv420p\nr_frame_rate=12/1\nnb_frames=6\n"
    );

    // Faster than a GIF can play: the MP4 at the rate asked for, the GIF at its most.
    let said = preview_at("60");
    assert!(
        said.starts_with("warning: the GIF plays at 50 fps, the most a GIF can, not 60\n"),
        "{said}"
    );
    assert_eq!(ffprobe("stream=r_frame_rate", "csv=p=0"), "60/1\n");
}
