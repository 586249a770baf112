//! Whether a frame's buffers fit in memory, checked before a render starts
//! so that a too-large frame is refused rather than swapped or killed.

/// Bytes of frame buffers per pixel while rendering: the accumulated RGBA and
/// depth (20 B) for the frame being rendered and for the one being written,
/// and the encoded copy.
pub const BYTES_PER_PIXEL_IN_FLIGHT: u64 = 64;
/// The same for frames that carry their passes (56 B more per pixel,
/// twice), copied channel by channel (76 B) for encoding.
pub const BYTES_PER_PASS_PIXEL_IN_FLIGHT: u64 = 256;

/// Bytes in a GiB.
pub const GIB: f64 = (1u64 << 30) as f64;

/// Frame buffers that would not fit in the memory available.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error(
    "needs {:.1} GiB of frame buffers, more than the {:.1} GiB of memory available",
    *.need as f64 / GIB,
    *.available as f64 / GIB
)]
pub struct OutOfMemory {
    /// Bytes the frames in flight need.
    pub need: u64,
    /// Bytes available.
    pub available: u64,
}

/// Check that `width × height` frames (with their passes when `passes`)
/// fit in `available` bytes; `None` (no figure) lets any size through.
pub fn check_frame_memory(width: u32, height: u32, passes: bool, available: Option<u64>) -> Result<(), OutOfMemory> {
    let per_pixel = if passes {
        BYTES_PER_PASS_PIXEL_IN_FLIGHT
    } else {
        BYTES_PER_PIXEL_IN_FLIGHT
    };
    let need = u64::from(width) * u64::from(height) * per_pixel;
    match available {
        Some(available) if need > available => Err(OutOfMemory { need, available }),
        _ => Ok(()),
    }
}

/// `MemAvailable` from /proc/meminfo, where there is one.
pub fn available_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_beyond_the_memory_available_are_refused() {
        let gib = 1u64 << 30;
        assert_eq!(check_frame_memory(1920, 1080, false, Some(gib)), Ok(()));
        assert_eq!(check_frame_memory(32768, 32768, true, None), Ok(()));
        let e = check_frame_memory(32768, 32768, false, Some(gib)).unwrap_err();
        assert_eq!(e.need, 64 * gib);
        assert_eq!(
            e.to_string(),
            "needs 64.0 GiB of frame buffers, more than the 1.0 GiB of memory available"
        );
        assert_eq!(
            check_frame_memory(32768, 32768, true, Some(gib)).unwrap_err().need,
            256 * gib
        );
    }
}
