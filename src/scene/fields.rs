//! Reading the scene file's fields: numbers in range, vectors, colours,
//! paths, each error placed at the field's span.

use super::SceneError;
use crate::mesh::SIZE_LIMITS;
use glam::DVec3;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// The file being read: it names errors and places them.
pub(super) struct Ctx<'a> {
    pub file: &'a Path,
    pub src: &'a str,
}

impl Ctx<'_> {
    pub fn err(&self, span: Range<usize>, msg: impl Into<String>) -> SceneError {
        SceneError::at(self.file, self.src, span, msg)
    }

    pub fn number(
        &self,
        v: &Spanned<f64>,
        field: &str,
        ok: impl Fn(f64) -> bool,
        wanted: &str,
    ) -> Result<f64, SceneError> {
        let x = *v.get_ref();
        if !x.is_finite() || !ok(x) {
            return Err(self.err(v.span(), format!("{field} = {}: {wanted}", show(x))));
        }
        Ok(x)
    }

    pub fn integer(&self, v: &Spanned<i64>, field: &str, lo: i64, hi: i64) -> Result<i64, SceneError> {
        let x = *v.get_ref();
        if x < lo || x > hi {
            return Err(self.err(v.span(), format!("{field} = {x}: must be from {lo} to {hi}")));
        }
        Ok(x)
    }

    /// Three numbers; `what` says what they are, as in "three angles".
    pub fn three(&self, v: &Spanned<Vec<f64>>, field: &str, what: &str) -> Result<[f64; 3], SceneError> {
        let a = v.get_ref();
        <[f64; 3]>::try_from(a.as_slice())
            .map_err(|_| self.err(v.span(), format!("{field} = {a:?}: {what}, found {}", a.len())))
    }

    pub fn vector(&self, v: &Spanned<Vec<f64>>, field: &str) -> Result<DVec3, SceneError> {
        let a = self.three(v, field, "needs three numbers [x, y, z]")?;
        if a.iter().any(|x| !x.is_finite()) {
            return Err(self.err(
                v.span(),
                format!("{field} = {a:?}: every component must be a finite number"),
            ));
        }
        Ok(DVec3::from_array(a))
    }

    /// A camera position: three numbers within the sizes the ray tracer
    /// handles. Whether they are finite is the path's to check.
    pub fn position(&self, v: &Spanned<Vec<f64>>, field: &str) -> Result<DVec3, SceneError> {
        let p = DVec3::from_array(self.three(v, field, "needs three numbers [x, y, z]")?);
        if p.is_finite() && p.abs().max_element() > SIZE_LIMITS.1 {
            return Err(self.err(
                v.span(),
                format!(
                    "{field} = {:?}: coordinates must be within ±{:e} scene units (flyby's f32 ray tracing limits the scale)",
                    p.to_array(),
                    SIZE_LIMITS.1
                ),
            ));
        }
        Ok(p)
    }

    pub fn color(&self, v: &Spanned<Vec<f64>>, field: &str) -> Result<[f32; 3], SceneError> {
        let a = self.three(v, field, "a colour is three numbers (linear RGB)")?;
        if a.iter().any(|x| !x.is_finite() || *x < 0.0) {
            return Err(self.err(
                v.span(),
                format!("{field} = {a:?}: a colour is three finite numbers ≥ 0 (linear RGB)"),
            ));
        }
        Ok(a.map(|x| x as f32))
    }

    /// A length within [`SIZE_LIMITS`].
    pub fn size(&self, v: &Spanned<f64>, field: &str) -> Result<f64, SceneError> {
        self.number(v, field, |x| x > 0.0, "must be a positive number")?;
        self.number(
            v,
            field,
            |x| (SIZE_LIMITS.0..=SIZE_LIMITS.1).contains(&x),
            &size_range(),
        )
    }
}

/// `a/./b/../c` as `a/c`, without touching the file system (so a path that
/// does not exist yet is fine). A leading `..` is kept.
pub fn lexically_clean(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir if matches!(out.components().next_back(), Some(Component::Normal(_))) => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    if out.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        out
    }
}

/// A number as a message shows it: in exponent form where the plain one
/// would run to many digits.
pub(super) fn show(x: f64) -> String {
    if x != 0.0 && !(1e-4..1e16).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// What [`SIZE_LIMITS`] means for a field's message.
pub(super) fn size_range() -> String {
    format!(
        "must be within {:e} to {:e} scene units (flyby's f32 ray tracing limits the scale)",
        SIZE_LIMITS.0, SIZE_LIMITS.1
    )
}

/// serde's type errors in the file's words: `invalid type: string "48",
/// expected i64` at `frames = "48"` becomes `frames = "48" is text, but it
/// must be a whole number: write frames = 48 (no quotes)`. Other messages
/// pass unchanged.
pub(super) fn plain_type_error(src: &str, span: Range<usize>, message: &str) -> String {
    let Some(rest) = message.strip_prefix("invalid type: ") else {
        return message.to_string();
    };
    let Some((found, expected)) = rest.split_once(", expected ") else {
        return message.to_string();
    };
    let want = match expected {
        "i64" | "u32" | "u64" | "usize" => "a whole number",
        "f64" | "f32" => "a number",
        "a boolean" => "true or false",
        "a sequence" => "a list like [1, 2, 3]",
        "a string" => "text in quotes",
        other => other,
    };
    // The key: what stands before `=` on the value's line.
    let line_start = src[..span.start.min(src.len())].rfind('\n').map_or(0, |i| i + 1);
    let bare = src[line_start..span.start.min(src.len())]
        .trim_end()
        .trim_end_matches('=')
        .trim();
    // Under the last table header before it: `[camera]` makes `camera.frames`.
    let table = src[..line_start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    let key = match table {
        Some(t) if !bare.is_empty() => format!("{t}.{bare}"),
        _ => bare.to_string(),
    };
    let inner_key = bare;
    let value = src.get(span.clone()).unwrap_or("").trim();
    match found.strip_prefix("string ") {
        Some(quoted) => {
            let inner = quoted.trim_matches('"');
            let unquoted_fits = match want {
                "a whole number" => inner.parse::<i64>().is_ok(),
                "a number" => inner.parse::<f64>().is_ok(),
                "true or false" => inner == "true" || inner == "false",
                _ => false,
            };
            if unquoted_fits && !key.is_empty() {
                format!("{key} = {value} is text, but it must be {want}: write {inner_key} = {inner} (no quotes)")
            } else if !key.is_empty() {
                format!("{key} = {value}: must be {want}")
            } else {
                format!("{value}: must be {want}")
            }
        }
        None if !key.is_empty() => format!("{key} = {value}: must be {want}"),
        None => message.to_string(),
    }
}
