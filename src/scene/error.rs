//! Scene-file errors: the file, the line and column, the offending line.

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// An error in a scene file, with its place when it has one.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    /// The scene file.
    pub file: PathBuf,
    /// 1-based line and column, and the text of that line.
    pub place: Option<Place>,
    /// The override (see [`super::Override`]) the error is in, by its label.
    pub overridden_by: Option<String>,
    /// What is wrong.
    pub message: String,
}

/// Where in the file an error is.
#[derive(Clone, Debug, PartialEq)]
pub struct Place {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1, in characters.
    pub column: usize,
    /// The line's text.
    pub text: String,
    /// How many characters the error spans.
    pub width: usize,
}

impl Place {
    /// The place of a byte span in `source`.
    pub fn of(source: &str, span: Range<usize>) -> Place {
        let start = span.start.min(source.len());
        let line_start = source[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = source[start..].find('\n').map_or(source.len(), |i| start + i);
        let text = source[line_start..line_end].trim_end_matches('\r').to_string();
        let column = source[line_start..start].chars().count() + 1;
        let width = source[start..span.end.clamp(start, line_end)].chars().count().max(1);
        Place {
            line: source[..start].matches('\n').count() + 1,
            column,
            text,
            width,
        }
    }
}

impl SceneError {
    /// An error at byte range `span` of `source`, the text of `file`.
    pub fn at(file: &Path, source: &str, span: Range<usize>, message: impl Into<String>) -> SceneError {
        SceneError {
            file: file.to_path_buf(),
            place: Some(Place::of(source, span)),
            overridden_by: None,
            message: message.into(),
        }
    }

    /// An error about the file as a whole.
    pub fn whole(file: &Path, message: impl Into<String>) -> SceneError {
        SceneError {
            file: file.to_path_buf(),
            place: None,
            overridden_by: None,
            message: message.into(),
        }
    }

    /// An error in the override labelled `label`, applied to `file`.
    pub fn overridden(file: &Path, label: &str, message: impl Into<String>) -> SceneError {
        SceneError {
            file: file.to_path_buf(),
            place: None,
            overridden_by: Some(label.to_string()),
            message: message.into(),
        }
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(label) = &self.overridden_by {
            return write!(f, "{label}: {}", self.message);
        }
        match &self.place {
            None => write!(f, "{}: {}", self.file.display(), self.message),
            Some(p) => {
                let gutter = p.line.to_string().len();
                write!(
                    f,
                    "{}:{}:{}: {}\n{:gutter$} |\n{} | {}\n{:gutter$} | {}{}",
                    self.file.display(),
                    p.line,
                    p.column,
                    self.message,
                    "",
                    p.line,
                    p.text,
                    "",
                    " ".repeat(p.column - 1),
                    "^".repeat(p.width),
                )
            }
        }
    }
}

impl std::error::Error for SceneError {}
