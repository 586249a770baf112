//! Scene keys set from outside the file: `key=value`, a dotted key path
//! (`render.samples`, `camera.keyframe.1.roll_deg`: a number picks a table
//! of an array of tables) and a TOML value (`64`, `[1, 2, 3]`, `"a b"`; a
//! bare word that is not TOML, like `exr`, is taken as a string).
//!
//! Overrides are written into the file's text with `toml_edit`, which keeps
//! every other line as it is, and the edited text is then validated exactly
//! as a file is. Errors on lines the file has keep the file's line numbers;
//! errors on an override's line name the override instead.

use super::error::SceneError;
use std::path::Path;
use toml_edit::{DocumentMut, Item, Table, TableLike, Value};

/// One override, and how to name it in errors (the caller's words for it,
/// such as the flag that gave it).
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The dotted key.
    pub key: String,
    /// The value, as TOML.
    pub value: String,
    /// How errors name it: the flag as given.
    pub label: String,
}

impl Override {
    /// Split `key=value` at its first `=`; `None` without one or without a key.
    pub fn parse(text: &str, label: impl Into<String>) -> Option<Override> {
        let (key, value) = text.split_once('=')?;
        let key = key.trim();
        (!key.is_empty()).then(|| Override {
            key: key.to_string(),
            value: value.trim().to_string(),
            label: label.into(),
        })
    }
}

/// Where a line of the edited text came from.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Origin {
    /// The file's line (1-based).
    File(usize),
    /// Override `k`.
    Override(usize),
}

/// The scene text with the overrides written in.
pub(super) struct Edited {
    pub text: String,
    origins: Vec<Origin>,
}

/// A comment that tags override `k`'s line while the lines are matched up.
fn marker(k: usize) -> String {
    // Closed by `.`, so that no marker is a prefix of another (1 of 10).
    format!("# flyby-override-{k}.")
}

/// Write `overrides` into `text`. `Ok(None)` when `text` is not TOML: the
/// plain parse then reports that, as for any file.
pub(super) fn apply(file: &Path, text: &str, overrides: &[Override]) -> Result<Option<Edited>, SceneError> {
    let Ok(mut doc) = text.parse::<DocumentMut>() else {
        return Ok(None);
    };
    for (k, o) in overrides.iter().enumerate() {
        set(&mut doc, o, &marker(k)).map_err(|m| SceneError::overridden(file, &o.label, m))?;
    }
    let marked = doc.to_string();
    let origins = line_origins(text, &marked, overrides.len());
    let mut clean = marked;
    for k in 0..overrides.len() {
        clean = clean.replace(&format!(" {}", marker(k)), "");
    }
    Ok(Some(Edited { text: clean, origins }))
}

/// Set `o.key` to `o.value` in `doc`, creating missing tables.
fn set(doc: &mut DocumentMut, o: &Override, marker: &str) -> Result<(), String> {
    let parts: Vec<&str> = o.key.split('.').map(str::trim).collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!("{:?} is not a key: a part between dots is empty", o.key));
    }
    let mut value: Value = o.value.parse().unwrap_or_else(|_| Value::from(o.value.as_str()));
    value.decor_mut().set_prefix(" ");

    let (last, parents) = parts.split_last().expect("split gives one part at least");
    let mut table: &mut dyn TableLike = doc.as_table_mut();
    let mut walked = String::new();
    let mut i = 0;
    while i < parents.len() {
        let part = parents[i];
        let name = if walked.is_empty() {
            part.to_string()
        } else {
            format!("{walked}.{part}")
        };
        if table.get(part).is_none() {
            let mut t = Table::new();
            t.set_implicit(true);
            table.insert(part, Item::Table(t));
        }
        let item = table.get_mut(part).expect("inserted above");
        if let Item::ArrayOfTables(array) = item {
            let n = array.len();
            let Some(index) = parents.get(i + 1).and_then(|p| p.parse::<usize>().ok()) else {
                return Err(format!(
                    "{name} is an array of {n} tables: say which, like {name}.0.{last}"
                ));
            };
            let Some(t) = array.get_mut(index) else {
                let numbered = match n {
                    1 => "1 table, numbered 0".to_string(),
                    n => format!("{n} tables, numbered 0 to {}", n - 1),
                };
                return Err(format!("{name} has {numbered}; there is no {name}.{index}"));
            };
            walked = format!("{name}.{index}");
            table = t;
            i += 2;
            continue;
        }
        let Some(t) = item.as_table_like_mut() else {
            return Err(format!("{name} is a value, not a table: it has no key {last}"));
        };
        walked = name;
        table = t;
        i += 1;
    }
    if let Some(Item::Table(_) | Item::ArrayOfTables(_)) = table.get(last) {
        let name = if walked.is_empty() {
            last.to_string()
        } else {
            format!("{walked}.{last}")
        };
        return Err(format!("{name} is a table: set one of its keys, like {name}.KEY=VALUE"));
    }
    // The marker goes before what followed the old value (a comment, the
    // space before an inline table's `}`), which stays when it is removed.
    let after = table
        .get(last)
        .and_then(Item::as_value)
        .and_then(|v| v.decor().suffix())
        .and_then(|s| s.as_str())
        .unwrap_or("")
        .to_string();
    value.decor_mut().set_suffix(format!(" {marker}{after}"));
    table.insert(last, Item::Value(value));
    Ok(())
}

/// For each line of `edited`, the file line or the override it came from.
/// Lines the file has are matched by a line diff; the lines an override
/// added (its key, and a table header written for it) belong to the next
/// marked line.
fn line_origins(original: &str, edited: &str, overrides: usize) -> Vec<Origin> {
    let markers: Vec<String> = (0..overrides).map(marker).collect();
    let diff = similar::TextDiff::from_lines(original, edited);
    let mut origins = vec![None; edited.lines().count().max(1)];
    for op in diff.ops() {
        if let similar::DiffOp::Equal {
            old_index,
            new_index,
            len,
        } = *op
        {
            for j in 0..len {
                if let Some(o) = origins.get_mut(new_index + j) {
                    *o = Some(Origin::File(old_index + j + 1));
                }
            }
        }
    }
    let lines: Vec<&str> = edited.lines().collect();
    let mut next = None;
    for i in (0..origins.len()).rev() {
        let line = lines.get(i).copied().unwrap_or("");
        // Inside an inline table the marker is mid-line, before the `}`.
        if let Some(k) = markers.iter().position(|m| line.contains(m.as_str())) {
            next = Some(Origin::Override(k));
            origins[i] = next;
        } else if origins[i].is_none() {
            origins[i] = next;
        }
    }
    // A line neither the file's nor an override's cannot occur; the file's
    // last line is the least wrong guess.
    let last = original.lines().count().max(1);
    origins.into_iter().map(|o| o.unwrap_or(Origin::File(last))).collect()
}

impl Edited {
    /// An error found in the edited text, placed in the file or named by
    /// the override whose line it is on.
    pub(super) fn relocate(&self, mut e: SceneError, overrides: &[Override]) -> SceneError {
        let Some(place) = &mut e.place else { return e };
        match self.origins.get(place.line - 1) {
            Some(Origin::File(line)) => place.line = *line,
            Some(Origin::Override(k)) => return SceneError::overridden(&e.file, &overrides[*k].label, e.message),
            None => {}
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn o(text: &str) -> Override {
        Override::parse(text, format!("--set {text}")).unwrap()
    }

    fn edit(text: &str, overrides: &[Override]) -> Result<String, String> {
        apply(Path::new("s.toml"), text, overrides)
            .map(|e| e.unwrap().text)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn a_dozen_overrides_each_land_on_their_key() {
        let overrides: Vec<Override> = (0..12).map(|k| o(&format!("render.k{k}={k}"))).collect();
        let want: String = (0..12).map(|k| format!("k{k} = {k}\n")).collect();
        assert_eq!(edit("[render]\n", &overrides).unwrap(), format!("[render]\n{want}"));
    }

    #[test]
    fn values_replace_keep_and_add() {
        let text = "[mesh]\npath = \"a.obj\"  # the mesh\n\n[render]\nsamples = 4\n";
        assert_eq!(
            edit(text, &[o("render.samples=64"), o("render.width = 320")]).unwrap(),
            "[mesh]\npath = \"a.obj\"  # the mesh\n\n[render]\nsamples = 64\nwidth = 320\n"
        );
        assert_eq!(
            edit(text, &[o("output.format=exr")]).unwrap(),
            format!("{text}\n[output]\nformat = \"exr\"\n")
        );
        assert_eq!(
            edit(text, &[o("mesh.color=[0.1, 0.2, 0.3]")]).unwrap(),
            "[mesh]\npath = \"a.obj\"  # the mesh\ncolor = [0.1, 0.2, 0.3]\n\n[render]\nsamples = 4\n"
        );
    }

    #[test]
    fn arrays_of_tables_by_index() {
        let text = "[[k]]\nx = 1\n\n[[k]]\nx = 2\n";
        assert_eq!(edit(text, &[o("k.1.x=5")]).unwrap(), "[[k]]\nx = 1\n\n[[k]]\nx = 5\n");
        assert_eq!(
            edit(text, &[o("k.2.x=5")]).unwrap_err(),
            "--set k.2.x=5: k has 2 tables, numbered 0 to 1; there is no k.2"
        );
        assert_eq!(
            edit(text, &[o("k.x=5")]).unwrap_err(),
            "--set k.x=5: k is an array of 2 tables: say which, like k.0.x"
        );
    }

    #[test]
    fn keys_that_cannot_be_set() {
        let text = "[render]\nsamples = 4\n";
        assert_eq!(
            edit(text, &[o("render.samples.x=1")]).unwrap_err(),
            "--set render.samples.x=1: render.samples is a value, not a table: it has no key x"
        );
        assert_eq!(
            edit(text, &[o("render=1")]).unwrap_err(),
            "--set render=1: render is a table: set one of its keys, like render.KEY=VALUE"
        );
        assert_eq!(
            edit(text, &[o("render..x=1")]).unwrap_err(),
            "--set render..x=1: \"render..x\" is not a key: a part between dots is empty"
        );
        assert_eq!(Override::parse("samples", "x"), None);
        assert_eq!(Override::parse("=4", "x"), None);
    }

    #[test]
    fn inline_tables_take_overrides_on_their_line() {
        let text = "[camera]\norbit = { radius = 3 }\nframes = 4\n";
        let overrides = [o("camera.orbit.radius=4"), o("camera.frames=5")];
        let edited = apply(Path::new("s.toml"), text, &overrides).unwrap().unwrap();
        assert_eq!(edited.text, "[camera]\norbit = { radius = 4 }\nframes = 5\n");
        assert_eq!(
            edited.origins,
            [Origin::File(1), Origin::Override(0), Origin::Override(1)]
        );
    }

    #[test]
    fn lines_keep_their_file_numbers() {
        let text = "[render]\nsamples = [\n  1,\n  2,\n]\nwidth = 3\n";
        let overrides = [o("render.samples=8"), o("render.height=9")];
        let edited = apply(Path::new("s.toml"), text, &overrides).unwrap().unwrap();
        assert_eq!(edited.text, "[render]\nsamples = 8\nwidth = 3\nheight = 9\n");
        assert_eq!(
            edited.origins,
            [
                Origin::File(1),
                Origin::Override(0),
                Origin::File(6),
                Origin::Override(1)
            ]
        );
    }
}
