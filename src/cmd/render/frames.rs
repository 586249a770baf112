//! The frames and threads a render is asked for: `--frames` lists and
//! ranges, and the thread count from `--threads` or `RAYON_NUM_THREADS`.

use anyhow::{Context, bail};

/// Parse a frame selection against a scene of `frames` frames: items
/// separated by commas, each `N`, `A..B` (B excluded) or `A..=B`, a range
/// optionally with a step (`0..100:5`). The frames in increasing order,
/// each once.
pub(super) fn parse_frames(text: &str, frames: usize) -> anyhow::Result<Vec<usize>> {
    let outside = || match frames {
        1 => anyhow::anyhow!("--frames {text}: the scene has 1 frame, numbered 0"),
        _ => anyhow::anyhow!(
            "--frames {text}: the scene has {frames} frames, numbered 0 to {} (0..{frames} names them all)",
            frames - 1
        ),
    };
    let mut all = Vec::new();
    for item in text.split(',').map(str::trim) {
        let num = |s: &str| -> anyhow::Result<usize> {
            s.trim().parse().map_err(|_| match s.split_once('-') {
                Some((a, b)) if a.trim().parse::<usize>().is_ok() && b.trim().parse::<usize>().is_ok() => anyhow::anyhow!(
                    "--frames {text}: {s:?} is not a frame number; a range is written {}..{} (end excluded) or {}..={} (end included)",
                    a.trim(),
                    b.trim(),
                    a.trim(),
                    b.trim()
                ),
                _ => anyhow::anyhow!(
                    "--frames {text}: {s:?} is not a frame number (frames are given like 7, 0..10, 0..=9 or 0..100:5)"
                ),
            })
        };
        let (span, step) = match item.split_once(':') {
            Some((span, step)) => {
                let step: usize = step
                    .trim()
                    .parse()
                    .ok()
                    .filter(|&s| s > 0)
                    .with_context(|| format!("--frames {text}: the step {step:?} is not a whole number ≥ 1"))?;
                if !span.contains("..") {
                    bail!("--frames {text}: a step belongs to a range, like 0..100:{step}");
                }
                (span, step)
            }
            None => (item, 1),
        };
        // Inclusive ends are checked before the + 1, which could overflow.
        let range = if let Some((a, b)) = span.split_once("..=") {
            let (a, b) = (num(a)?, num(b)?);
            if b >= frames && b >= a {
                return Err(outside());
            }
            a..b + 1
        } else if let Some((a, b)) = span.split_once("..") {
            num(a)?..num(b)?
        } else {
            let n = num(span)?;
            if n >= frames {
                return Err(outside());
            }
            n..n + 1
        };
        if range.is_empty() {
            match text.contains(',') {
                true => bail!("--frames {text}: the range {span} is empty"),
                false => bail!("--frames {text}: the range is empty"),
            }
        }
        if range.end > frames {
            return Err(outside());
        }
        all.extend(range.step_by(step));
    }
    all.sort_unstable();
    all.dedup();
    Ok(all)
}

/// The most worker threads `--threads` or `RAYON_NUM_THREADS` may ask for.
pub(super) const MAX_THREADS: u32 = 1024;

/// The worker threads of a run: `--threads` if given, else the environment's.
pub(super) fn threads_of(flag: Option<u32>) -> anyhow::Result<usize> {
    match flag {
        Some(n) => Ok(n as usize),
        None => threads_from_env(std::env::var("RAYON_NUM_THREADS").ok().as_deref()),
    }
}

/// The frames `--frames` selects of a sequence of `count` (all without it).
pub(super) fn selection(flag: Option<&str>, count: usize) -> anyhow::Result<Vec<usize>> {
    match flag {
        Some(f) => parse_frames(f, count),
        None => Ok((0..count).collect()),
    }
}

/// The thread count without `--threads`: `RAYON_NUM_THREADS` when set, as
/// rayon reads it (0 or empty: all cores), else all cores. A value that is
/// not a count is an error, where rayon would ignore it.
pub(super) fn threads_from_env(value: Option<&str>) -> anyhow::Result<usize> {
    let max = MAX_THREADS as usize;
    let all = || std::thread::available_parallelism().map_or(1, |n| n.get());
    match value.map(str::trim) {
        None | Some("") => Ok(all()),
        Some(v) => match v.parse::<usize>() {
            Ok(0) => Ok(all()),
            Ok(n) if n <= max => Ok(n),
            _ => bail!("RAYON_NUM_THREADS={v}: expected a number of threads from 1 to {max} (0 or empty: all cores)"),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_ranges() {
        let v = |a: std::ops::Range<usize>| a.collect::<Vec<_>>();
        assert_eq!(parse_frames("3", 10).unwrap(), [3]);
        assert_eq!(parse_frames("2..5", 10).unwrap(), v(2..5));
        assert_eq!(parse_frames("2..=5", 10).unwrap(), v(2..6));
        assert_eq!(parse_frames("0..10", 10).unwrap(), v(0..10));
        assert_eq!(
            parse_frames("5..11", 10).unwrap_err().to_string(),
            "--frames 5..11: the scene has 10 frames, numbered 0 to 9 (0..10 names them all)"
        );
        assert_eq!(
            parse_frames("5..5", 10).unwrap_err().to_string(),
            "--frames 5..5: the range is empty"
        );
        assert_eq!(
            parse_frames("a..5", 10).unwrap_err().to_string(),
            "--frames a..5: \"a\" is not a frame number (frames are given like 7, 0..10, 0..=9 or 0..100:5)"
        );
    }

    #[test]
    fn threads_from_the_environment() {
        let all = std::thread::available_parallelism().map_or(1, |n| n.get());
        assert_eq!(threads_from_env(None).unwrap(), all);
        assert_eq!(threads_from_env(Some("0")).unwrap(), all);
        assert_eq!(threads_from_env(Some("")).unwrap(), all);
        assert_eq!(threads_from_env(Some("3")).unwrap(), 3);
        assert_eq!(
            threads_from_env(Some("two")).unwrap_err().to_string(),
            "RAYON_NUM_THREADS=two: expected a number of threads from 1 to 1024 (0 or empty: all cores)"
        );
    }

    #[test]
    fn frame_lists_and_steps() {
        assert_eq!(parse_frames("0,5,9", 10).unwrap(), [0, 5, 9]);
        assert_eq!(parse_frames("9, 0 ,5,5", 10).unwrap(), [0, 5, 9]);
        assert_eq!(parse_frames("0..100:25", 100).unwrap(), [0, 25, 50, 75]);
        assert_eq!(parse_frames("0..=100:25", 101).unwrap(), [0, 25, 50, 75, 100]);
        assert_eq!(parse_frames("1..7:3,2", 10).unwrap(), [1, 2, 4]);
        for (text, message) in [
            ("0..10:0", "--frames 0..10:0: the step \"0\" is not a whole number ≥ 1"),
            ("0..10:x", "--frames 0..10:x: the step \"x\" is not a whole number ≥ 1"),
            ("4:2", "--frames 4:2: a step belongs to a range, like 0..100:2"),
            (
                "1,,2",
                "--frames 1,,2: \"\" is not a frame number (frames are given like 7, 0..10, 0..=9 or 0..100:5)",
            ),
            (
                "1,12",
                "--frames 1,12: the scene has 10 frames, numbered 0 to 9 (0..10 names them all)",
            ),
            ("1,4..2", "--frames 1,4..2: the range 4..2 is empty"),
        ] {
            assert_eq!(parse_frames(text, 10).unwrap_err().to_string(), message);
        }
    }
}
