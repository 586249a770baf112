//! Batch rendering: shards of a frame sequence, the fingerprint of what made
//! each frame, and the journal that records finished frames as they land.
//!
//! - A **shard** `I/N` owns the frames `f` with `f mod N = I`: every frame
//!   belongs to exactly one shard, and shard sizes differ by at most one.
//! - A frame's **fingerprint** is the SHA-256 of the flyby version, the scene
//!   file's text, the mesh file's bytes, the image format and the frame
//!   index: any change to what produces a frame changes it.
//! - Every frame file carries its fingerprint ([`flyby::output::FINGERPRINT_KEY`]);
//!   [`check_frame`] decodes a file and compares it, for `verify` and for
//!   `render --resume` alike.
//! - The **journal** (`.flyby-journal.jsonl` in the output folder, or
//!   `.flyby-journal.shard-I-of-N.jsonl` for a shard, so that shards copied
//!   together from separate machines never overwrite each other's) gets one
//!   line per frame once its file has been renamed into place: a log to
//!   watch a run by. What a frame is worth is decided by the file itself
//!   ([`check_frame`]), so a journal may be lost or torn.

use flyby::output::read_fingerprint;
use flyby::output::{ImageFormat, OutputSettings};
use sha2::{Digest, Sha256};
use std::io::Write;
use std::path::Path;
use thiserror::Error;

/// One shard of a frame sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard, from 0.
    pub index: usize,
    /// How many shards share the sequence.
    pub count: usize,
}

impl Shard {
    /// The whole sequence as one shard.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parse `I/N` (`0 ≤ I < N`).
    pub fn parse(text: &str) -> Result<Shard, ShardError> {
        let (i, n) = text.split_once('/').ok_or(ShardError::Syntax)?;
        let (index, count) = (
            i.trim().parse().map_err(|_| ShardError::Syntax)?,
            n.trim().parse().map_err(|_| ShardError::Syntax)?,
        );
        Shard::new(index, count).ok_or(ShardError::Syntax)
    }

    /// Shard `index` of `count`, if `index < count`.
    pub fn new(index: usize, count: usize) -> Option<Shard> {
        (count > 0 && index < count).then_some(Shard { index, count })
    }

    /// Whether `frame` is this shard's.
    pub fn owns(&self, frame: usize) -> bool {
        frame % self.count == self.index
    }
}

/// The shard from the environment of a job array. The index comes from,
/// in this order, `FLYBY_SHARD_INDEX` (a CI matrix or anything else),
/// Slurm's `SLURM_ARRAY_TASK_ID`, or a Kubernetes Indexed Job's
/// `JOB_COMPLETION_INDEX`. The count is a property of the whole sequence,
/// not of one submission, so it is always given explicitly: `count` (the
/// `--shard-count` flag) or else `FLYBY_SHARD_COUNT`. (Slurm's own
/// `SLURM_ARRAY_TASK_COUNT` counts only the current submission's tasks: a
/// stepped array or a resubmitted subset would get it wrong.) A Slurm task
/// id is the shard index itself, so `--array=1,3` resubmits shards 1 and 3.
pub fn shard_from_env(var: impl Fn(&str) -> Option<String>, count: Option<usize>) -> Result<Shard, ShardError> {
    let number = |name: &'static str| -> Result<Option<usize>, ShardError> {
        match var(name) {
            None => Ok(None),
            Some(v) => v
                .trim()
                .parse()
                .map(Some)
                .map_err(|_| ShardError::NotANumber { name, value: v }),
        }
    };
    let Some((name, index)) = SHARD_INDEX_VARIABLES
        .into_iter()
        .map(|name| number(name).map(|v| v.map(|v| (name, v))))
        .find_map(Result::transpose)
        .transpose()?
    else {
        return Err(ShardError::NoIndex);
    };
    let count = match count {
        Some(c) => c,
        None => number("FLYBY_SHARD_COUNT")?.ok_or(ShardError::NoCount { index_from: name })?,
    };
    Shard::new(index, count).ok_or(ShardError::OutOfRange {
        index_from: name,
        index,
        count,
    })
}

/// Where [`shard_from_env`] looks for the shard index, in order.
pub const SHARD_INDEX_VARIABLES: [&str; 3] = ["FLYBY_SHARD_INDEX", "SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"];

/// Why a shard cannot be had.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum ShardError {
    /// Not `INDEX/COUNT`.
    #[error("expected INDEX/COUNT with 0 ≤ INDEX < COUNT, like 0/4")]
    Syntax,
    /// An environment variable that is not a whole number.
    #[error("{name}={value:?} is not a whole number")]
    NotANumber {
        /// The variable.
        name: &'static str,
        /// Its value.
        value: String,
    },
    /// No variable gives the shard index.
    #[error("none of FLYBY_SHARD_INDEX, SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX is set")]
    NoIndex,
    /// The index is known, the count given neither by the caller nor by
    /// `FLYBY_SHARD_COUNT`.
    #[error("{index_from} gives the shard index but nothing gives the shard count")]
    NoCount {
        /// What gave the index.
        index_from: &'static str,
    },
    /// An index not below the count.
    #[error("{index_from}={index} with a shard count of {count}: shard indices run from 0 to {}", count.saturating_sub(1))]
    OutOfRange {
        /// What gave the index.
        index_from: &'static str,
        /// The index.
        index: usize,
        /// The count.
        count: usize,
    },
}

/// What every frame of one scene's run shares in its fingerprint.
#[derive(Clone)]
pub struct FingerprintBase(Sha256);

impl FingerprintBase {
    /// From the scene text, the mesh file's bytes and the format's name.
    pub fn new(scene_text: &str, mesh_bytes: &[u8], format: &str) -> FingerprintBase {
        let mut h = Sha256::new();
        for part in [
            env!("CARGO_PKG_VERSION").as_bytes(),
            scene_text.as_bytes(),
            mesh_bytes,
            format.as_bytes(),
        ] {
            // Length-prefixed, so that no two inputs run together alike.
            h.update((part.len() as u64).to_le_bytes());
            h.update(part);
        }
        FingerprintBase(h)
    }

    /// The fingerprint of frame `frame`, as lowercase hex.
    pub fn frame(&self, frame: usize) -> String {
        let mut h = self.0.clone();
        h.update((frame as u64).to_le_bytes());
        h.finalize().iter().map(|b| format!("{b:02x}")).collect()
    }
}

/// What a frame file is worth to a run: what `verify` reports and what
/// `render --resume` keeps (only [`FrameState::Ok`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FrameState {
    /// No file under the frame's name.
    Missing,
    /// The file does not decode (truncated, overwritten, not an image).
    Corrupt,
    /// It decodes but carries another fingerprint or none: another frame,
    /// another scene or flyby version, or an image flyby did not write.
    Stale,
    /// It carries its fingerprint: the frame is up to date.
    Ok,
}

/// Check the frame file `file` against the fingerprint it must carry. It is
/// decoded whole, so a frame that passes is one a reader can open.
pub fn check_frame(file: &Path, format: ImageFormat, fingerprint: &str) -> FrameState {
    if !file.is_file() {
        return FrameState::Missing;
    }
    match read_fingerprint(file, format) {
        Err(_) => FrameState::Corrupt,
        Ok(Some(f)) if f == fingerprint => FrameState::Ok,
        Ok(_) => FrameState::Stale,
    }
}

/// Check every file of frame `frame` in `dir` (the frame and, when the
/// scene writes them, its dataset passes, PNGs that carry the same
/// fingerprint): the first that is not [`FrameState::Ok`] says the state.
pub fn check_frame_files(dir: &Path, output: &OutputSettings, frame: usize, fingerprint: &str) -> FrameState {
    output
        .files_with_formats(frame)
        .into_iter()
        .map(|(name, format)| check_frame(&dir.join(name), format, fingerprint))
        .find(|&s| s != FrameState::Ok)
        .unwrap_or(FrameState::Ok)
}

/// The journal's file name for a shard.
pub fn journal_name(shard: Shard) -> String {
    if shard == Shard::WHOLE {
        ".flyby-journal.jsonl".into()
    } else {
        format!(".flyby-journal.shard-{}-of-{}.jsonl", shard.index, shard.count)
    }
}

/// Whether `name` is a journal's file name, of the whole run or of a shard.
pub fn is_journal_name(name: &str) -> bool {
    name.starts_with(".flyby-journal.") && name.ends_with(".jsonl")
}

/// One journal line.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct JournalEntry {
    /// The frame written.
    pub frame: usize,
    /// Its file name.
    pub file: String,
    /// The fingerprint it carries.
    pub fingerprint: String,
}

/// Append an entry to the shard's journal (one line, flushed to disk).
pub fn journal_append(dir: &Path, shard: Shard, entry: &JournalEntry) -> std::io::Result<()> {
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(dir.join(journal_name(shard)))?;
    let mut line = serde_json::to_string(entry).expect("entries serialise");
    line.push('\n');
    f.write_all(line.as_bytes())?;
    f.sync_data()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_journals_name_is_known_as_one() {
        for shard in [Shard::WHOLE, Shard::new(2, 5).unwrap()] {
            assert!(is_journal_name(&journal_name(shard)), "{}", journal_name(shard));
        }
        assert!(!is_journal_name("manifest.json") && !is_journal_name(".flyby-journal.jsonl.partial"));
    }

    #[test]
    fn shards_cover_every_frame_once_and_balance() {
        for count in 1..7 {
            let mut sizes = vec![0; count];
            for frame in 0..23 {
                let owners: Vec<usize> = (0..count)
                    .filter(|&i| Shard::new(i, count).unwrap().owns(frame))
                    .collect();
                assert_eq!(owners.len(), 1);
                sizes[owners[0]] += 1;
            }
            assert!(
                sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1,
                "{sizes:?}"
            );
        }
        assert_eq!(Shard::parse("2/4"), Ok(Shard { index: 2, count: 4 }));
        assert!(Shard::parse("4/4").is_err() && Shard::parse("1").is_err() && Shard::parse("0/0").is_err());
    }

    #[test]
    fn job_array_environments() {
        let env = |pairs: &[(&str, &str)], count: Option<usize>| {
            let map: std::collections::HashMap<String, String> =
                pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
            shard_from_env(move |k| map.get(k).cloned(), count)
        };
        assert_eq!(
            env(&[("FLYBY_SHARD_INDEX", "1"), ("FLYBY_SHARD_COUNT", "3")], None),
            Ok(Shard { index: 1, count: 3 })
        );
        // Slurm's own task count and minimum are ignored: a stepped array
        // (--array=0-6:2 has 4 tasks) and a resubmitted subset keep their ids.
        let stepped = [
            ("SLURM_ARRAY_TASK_ID", "6"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(env(&stepped, Some(7)), Ok(Shard { index: 6, count: 7 }));
        let subset = [
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
            ("FLYBY_SHARD_COUNT", "4"),
        ];
        assert_eq!(env(&subset, None), Ok(Shard { index: 3, count: 4 }));
        // The flag wins over the variable.
        assert_eq!(env(&subset, Some(5)), Ok(Shard { index: 3, count: 5 }));
        assert_eq!(
            env(&stepped, None).unwrap_err(),
            ShardError::NoCount {
                index_from: "SLURM_ARRAY_TASK_ID"
            }
        );
        assert_eq!(
            env(&stepped, Some(6)).unwrap_err().to_string(),
            "SLURM_ARRAY_TASK_ID=6 with a shard count of 6: shard indices run from 0 to 5"
        );
        assert_eq!(
            env(&[("JOB_COMPLETION_INDEX", "0"), ("FLYBY_SHARD_COUNT", "2")], None),
            Ok(Shard { index: 0, count: 2 })
        );
        assert_eq!(
            env(&[("SLURM_ARRAY_TASK_ID", "x")], Some(2)).unwrap_err().to_string(),
            "SLURM_ARRAY_TASK_ID=\"x\" is not a whole number"
        );
        assert_eq!(env(&[], Some(3)), Err(ShardError::NoIndex));
        assert!(env(&[("FLYBY_SHARD_INDEX", "0")], Some(0)).is_err());
    }

    #[test]
    fn fingerprints_change_with_every_input() {
        let base = FingerprintBase::new("scene", b"mesh", "png");
        let f = base.frame(3);
        assert_eq!(f.len(), 64);
        assert_eq!(f, FingerprintBase::new("scene", b"mesh", "png").frame(3));
        for other in [
            base.frame(4),
            FingerprintBase::new("scene ", b"mesh", "png").frame(3),
            FingerprintBase::new("scene", b"mesh2", "png").frame(3),
            FingerprintBase::new("scene", b"mesh", "exr").frame(3),
        ] {
            assert_ne!(f, other);
        }
    }
}
