//! Batch rendering: shards of a frame sequence, the fingerprint of what made
//! each frame, and the journal that records finished frames as they land.
//!
//! - A **shard** `I/N` owns the frames `f` with `f mod N = I`: every frame
//!   belongs to exactly one shard, and shard sizes differ by at most one.
//! - A frame's **fingerprint** is the SHA-256 of the flyby version, the scene
//!   file's text, the mesh file's bytes, the image format and the frame
//!   index: any change to what produces a frame changes it.
//! - The **journal** (`.flyby-journal.jsonl` in the output folder, or
//!   `.flyby-journal.shard-I-of-N.jsonl` for a shard, so that shards copied
//!   together from separate machines never overwrite each other's) gets one
//!   line per frame once its file has been renamed into place. A run killed
//!   at any moment leaves only complete frames under final names, and the
//!   journal lists those it had recorded; a torn last line is ignored.

use sha2::{Digest, Sha256};
use std::io::Write;
use std::path::{Path, PathBuf};

/// One shard of a frame sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parse `I/N` (`0 ≤ I < N`).
    pub fn parse(text: &str) -> Result<Shard, String> {
        let fail = || format!("--shard {text}: expected INDEX/COUNT with 0 ≤ INDEX < COUNT, like 0/4");
        let (i, n) = text.split_once('/').ok_or_else(fail)?;
        let (index, count) = (
            i.trim().parse().map_err(|_| fail())?,
            n.trim().parse().map_err(|_| fail())?,
        );
        Shard::new(index, count).ok_or_else(fail)
    }

    pub fn new(index: usize, count: usize) -> Option<Shard> {
        (count > 0 && index < count).then_some(Shard { index, count })
    }

    /// Whether `frame` is this shard's.
    pub fn owns(&self, frame: usize) -> bool {
        frame % self.count == self.index
    }
}

/// The shard from the environment of a job array, in this order:
/// `FLYBY_SHARD_INDEX` + `FLYBY_SHARD_COUNT` (a CI matrix or anything else);
/// Slurm's `SLURM_ARRAY_TASK_ID` with `SLURM_ARRAY_TASK_COUNT` (and
/// `SLURM_ARRAY_TASK_MIN`, so `--array=1-8` works too); Kubernetes Indexed
/// Jobs' `JOB_COMPLETION_INDEX` with `FLYBY_SHARD_COUNT` (set it to the
/// Job's `completions`).
pub fn shard_from_env(var: impl Fn(&str) -> Option<String>) -> Result<Shard, String> {
    let number = |name: &str| -> Result<Option<usize>, String> {
        match var(name) {
            None => Ok(None),
            Some(v) => v
                .trim()
                .parse()
                .map(Some)
                .map_err(|_| format!("--shard-from-env: {name}={v:?} is not a whole number")),
        }
    };
    let make = |index: usize, count: usize, names: &str| {
        Shard::new(index, count).ok_or(format!(
            "--shard-from-env: {names} give shard {index} of {count}; the index must be below the count"
        ))
    };
    if let Some(index) = number("FLYBY_SHARD_INDEX")? {
        let count = number("FLYBY_SHARD_COUNT")?
            .ok_or("--shard-from-env: FLYBY_SHARD_INDEX is set but FLYBY_SHARD_COUNT is not")?;
        return make(index, count, "FLYBY_SHARD_INDEX and FLYBY_SHARD_COUNT");
    }
    if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
        let count = number("SLURM_ARRAY_TASK_COUNT")?
            .ok_or("--shard-from-env: SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not")?;
        let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let index = id
            .checked_sub(min)
            .ok_or("--shard-from-env: SLURM_ARRAY_TASK_ID is below SLURM_ARRAY_TASK_MIN")?;
        return make(
            index,
            count,
            "SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_COUNT",
        );
    }
    if let Some(index) = number("JOB_COMPLETION_INDEX")? {
        let count = number("FLYBY_SHARD_COUNT")?.ok_or("--shard-from-env: JOB_COMPLETION_INDEX is set but FLYBY_SHARD_COUNT is not (set it to the Job's completions)")?;
        return make(index, count, "JOB_COMPLETION_INDEX and FLYBY_SHARD_COUNT");
    }
    Err("--shard-from-env: none of FLYBY_SHARD_INDEX, SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX is set".into())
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

/// The journal's file name for a shard.
pub fn journal_name(shard: Shard) -> String {
    if shard == Shard::WHOLE {
        ".flyby-journal.jsonl".into()
    } else {
        format!(".flyby-journal.shard-{}-of-{}.jsonl", shard.index, shard.count)
    }
}

/// One journal line.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct JournalEntry {
    pub frame: usize,
    pub file: String,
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

/// The entries of every journal in `dir` (all shards'), latest per frame
/// within a journal; unreadable lines (a torn last line of a killed run) are
/// skipped.
pub fn journal_read(dir: &Path) -> std::collections::BTreeMap<usize, JournalEntry> {
    let mut journals: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(|n| n.starts_with(".flyby-journal") && n.ends_with(".jsonl"))
                })
                .collect()
        })
        .unwrap_or_default();
    journals.sort();
    journals
        .iter()
        .flat_map(|j| {
            std::fs::read_to_string(j)
                .unwrap_or_default()
                .lines()
                .map(str::to_owned)
                .collect::<Vec<_>>()
        })
        .filter_map(|l| serde_json::from_str::<JournalEntry>(&l).ok())
        .map(|e| (e.frame, e))
        .collect()
}

/// The files of `dir` that an earlier, killed run left half-written.
pub fn partial_files(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.file_name().is_some_and(|n| n.to_string_lossy().ends_with(".partial")))
                .collect()
        })
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let env = |pairs: &[(&str, &str)]| {
            let map: std::collections::HashMap<String, String> =
                pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
            shard_from_env(move |k| map.get(k).cloned())
        };
        assert_eq!(
            env(&[("FLYBY_SHARD_INDEX", "1"), ("FLYBY_SHARD_COUNT", "3")]),
            Ok(Shard { index: 1, count: 3 })
        );
        assert_eq!(
            env(&[
                ("SLURM_ARRAY_TASK_ID", "5"),
                ("SLURM_ARRAY_TASK_MIN", "1"),
                ("SLURM_ARRAY_TASK_COUNT", "8")
            ]),
            Ok(Shard { index: 4, count: 8 })
        );
        assert_eq!(
            env(&[("JOB_COMPLETION_INDEX", "0"), ("FLYBY_SHARD_COUNT", "2")]),
            Ok(Shard { index: 0, count: 2 })
        );
        assert_eq!(
            env(&[("JOB_COMPLETION_INDEX", "0")]).unwrap_err(),
            "--shard-from-env: JOB_COMPLETION_INDEX is set but FLYBY_SHARD_COUNT is not (set it to the Job's completions)"
        );
        assert!(env(&[]).unwrap_err().starts_with("--shard-from-env: none of"));
        assert!(env(&[("FLYBY_SHARD_INDEX", "3"), ("FLYBY_SHARD_COUNT", "3")]).is_err());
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
