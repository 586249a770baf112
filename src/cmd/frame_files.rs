//! The rendered frames of a folder, in frame order: what `check-roll` and
//! `preview` read.
//!
//! Frame names carry their number in a zero-padded run, but a run shorter
//! than the count's digits (or names from another tool) would sort 0, 1,
//! 10, 11, 2 by plain string order; digit runs are therefore compared as
//! numbers ("natural" order). Hidden files (flyby's temporary `.*.partial`
//! files among them) and flyby's own contact sheet are not frames.

use std::path::{Path, PathBuf};

/// File names in a frame folder that flyby writes but that are not frames.
pub const NOT_FRAMES: &[&str] = &["contact_sheet.png"];

/// The files of `dir` whose extension is one of `extensions` (any case),
/// in natural order.
pub fn list(dir: &Path, extensions: &[&str]) -> std::io::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
            continue;
        };
        let wanted = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| extensions.iter().any(|x| x.eq_ignore_ascii_case(e)));
        if wanted && !name.starts_with('.') && !NOT_FRAMES.contains(&name) && path.is_file() {
            files.push(path);
        }
    }
    alphanumeric_sort::sort_path_slice(&mut files);
    Ok(files)
}

/// The frames' numbers: each file stem's last run of digits, where every
/// file has one and they increase down the list (as `flyby render` names
/// a frame range); else their places in it.
pub fn numbers(files: &[PathBuf]) -> Vec<usize> {
    let number = |f: &PathBuf| {
        let stem = f.file_stem()?.to_str()?;
        let end = stem.rfind(|c: char| c.is_ascii_digit())? + 1;
        let start = stem[..end].rfind(|c: char| !c.is_ascii_digit()).map_or(0, |k| k + 1);
        stem[start..end].parse::<usize>().ok()
    };
    files
        .iter()
        .map(number)
        .collect::<Option<Vec<usize>>>()
        .filter(|n| n.windows(2).all(|w| w[0] < w[1]))
        .unwrap_or_else(|| (0..files.len()).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_sort_by_number_and_skip_what_is_not_a_frame() {
        let dir = tempfile::tempdir().unwrap();
        for name in [
            "f_10.png",
            "f_2.png",
            "f_0.png",
            "f_1.PNG",
            "f_11.png",
            ".f_3.png.partial",
            ".hidden.png",
            "contact_sheet.png",
            "notes.txt",
            "f_5.exr",
        ] {
            std::fs::write(dir.path().join(name), b"").unwrap();
        }
        let names: Vec<String> = list(dir.path(), &["png"])
            .unwrap()
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["f_0.png", "f_1.PNG", "f_2.png", "f_10.png", "f_11.png"]);
        assert_eq!(list(dir.path(), &["png", "exr"]).unwrap().len(), 6);
    }

    #[test]
    fn numbers_come_from_the_names_where_every_name_has_one_in_order() {
        let paths = |names: &[&str]| names.iter().map(PathBuf::from).collect::<Vec<_>>();
        assert_eq!(
            numbers(&paths(&[
                "dir/dragon_0020.png",
                "dir/dragon_0021.exr",
                "dragon_0023.png"
            ])),
            [20, 21, 23]
        );
        assert_eq!(numbers(&paths(&["v2_take_007.png", "v2_take_010.png"])), [7, 10]);
        // A name without a number, or numbers out of order: their places.
        assert_eq!(numbers(&paths(&["a_1.png", "b.png"])), [0, 1]);
        assert_eq!(numbers(&paths(&["a_3.png", "b_3.png"])), [0, 1]);
        assert!(numbers(&[]).is_empty());
    }
}
