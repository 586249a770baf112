//! The `[output]` table: where frames go and how they are written.

use super::SceneError;
use super::fields::{Ctx, lexically_clean};
use super::file;
use crate::output::{Background, ImageFormat, OutputSettings};
use std::path::Path;

/// The longest file name most file systems take (Linux's `NAME_MAX`), in bytes.
pub const MAX_FILE_NAME: usize = 255;

pub(super) fn output_settings(
    ctx: &Ctx,
    o: &file::OutputTable,
    base: &Path,
    frames: usize,
    background: Background,
) -> Result<OutputSettings, SceneError> {
    let pattern = o.pattern.get_ref();
    let fail = |why: String| Err(ctx.err(o.pattern.span(), format!("output.pattern = {pattern:?}: {why}")));
    let runs = pattern.split(|c| c != '#').filter(|s| !s.is_empty()).count();
    if runs != 1 || pattern.contains(['/', '\\']) || pattern.contains('.') {
        return fail(
            "a file stem with one run of # for the frame number (like \"frame_####\"), without folders or an extension"
                .into(),
        );
    }
    if pattern.chars().any(char::is_control) {
        return fail("a file name must not contain control characters".into());
    }
    let run = pattern.chars().filter(|&c| c == '#').count();
    let digits = (frames - 1).to_string().len();
    if run < digits {
        return fail(format!(
            "{frames} frames need {digits} digits, so that the file names sort in frame order: write {}",
            pattern.replace(&"#".repeat(run), &"#".repeat(digits))
        ));
    }
    let png_bits = match *o.png_bits.get_ref() {
        8 => 8,
        16 => 16,
        n => {
            return Err(ctx.err(o.png_bits.span(), format!("output.png_bits = {n}: must be 8 or 16")));
        }
    };
    let settings = OutputSettings {
        directory: lexically_clean(&base.join(o.directory.get_ref())),
        format: o.format,
        png_bits,
        view_transform: o.view_transform,
        exr_compression: o.exr_compression,
        dataset_passes: o.dataset_passes,
        pattern: pattern.clone(),
        background,
    };
    let longest = [ImageFormat::Png, ImageFormat::Exr]
        .map(|format| {
            OutputSettings {
                format,
                ..settings.clone()
            }
            .file_name(0)
            .len()
        })
        .into_iter()
        .max()
        .unwrap_or_default();
    if longest > MAX_FILE_NAME {
        return fail(format!(
            "the frame files' names would be {longest} bytes long, and a file name has at most {MAX_FILE_NAME}"
        ));
    }
    Ok(settings)
}
