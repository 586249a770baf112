//! The render manifest, `manifest.json` (or `manifest.shard-I-of-N.json`
//! for a shard): what a render writes beside its frames, and what `verify`
//! (to find the scene, check the frames and merge shards) and `preview`
//! (for the frames' order and rate) read back.
//!
//! The fields flyby acts on are typed; the records of what produced the
//! frames (conventions, intrinsics, mesh, camera and render settings, path
//! summary) are written from their types and carried through a merge as
//! JSON, for people and other tools, with their numbers as first written
//! (an f32 as its shortest form) and their keys in order.

use super::batch::Shard;
use anyhow::Context;
use flyby::mesh::Placement;
use flyby::output::ImageFormat;
use flyby::path::CameraPath;
use flyby::poses::{CONVENTIONS, FramePose, summary};
use flyby::scene::Scene;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A render's manifest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The flyby version that rendered.
    pub flyby_version: String,
    /// The scene file, absolute where it could be resolved (a name that is
    /// not UTF-8 is written lossily, as JSON text must be).
    pub scene_file: String,
    /// The scene's text with the overrides written in.
    pub scene_text: String,
    /// The command line's overrides of scene keys, `key=value`, in the
    /// order they apply.
    #[serde(default)]
    pub overrides: Vec<String>,
    /// The conventions of the numbers ([`flyby::poses::Conventions`]).
    pub conventions: Value,
    /// The pinhole ([`flyby::render::camera::Intrinsics`]).
    pub intrinsics: Value,
    /// The mesh as rendered ([`MeshRecord`]).
    pub mesh: Value,
    /// The camera settings ([`flyby::scene::CameraRecord`]); see [`Manifest::fps`].
    pub camera: Value,
    /// The render settings ([`flyby::render::RenderSettings`]) and the PNG background.
    pub render: Value,
    /// The frames' file format.
    pub format: ImageFormat,
    /// Facts about the path ([`flyby::poses::PathSummary`]).
    pub path: Value,
    /// The frames on disk, in frame order.
    pub frames: Vec<FrameRecord>,
    /// How the run (or, merged, each shard's run) went; none in manifests
    /// of older versions.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub runs: Vec<RunRecord>,
}

/// One render run: where it ran and how long its frames took.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The host's name.
    pub host: String,
    /// The CPU's model name, where the system says it.
    pub cpu: Option<String>,
    /// Render threads.
    pub threads: usize,
    /// The shard, `I/N`, or `all`.
    pub shard: String,
    /// Wall time of the run, seconds, from the mesh's BVH to the last frame.
    pub wall_s: f64,
    /// The frames this run rendered (not those `--resume` kept).
    pub frames: Vec<FrameTiming>,
}

/// How long one frame took.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameTiming {
    /// The frame.
    pub frame: usize,
    /// Seconds to render it.
    pub render_s: f64,
    /// Its rays per second, millions.
    pub mrays_per_s: f64,
}

impl RunRecord {
    /// The CPU's model name from `/proc/cpuinfo`, where there is one.
    pub fn cpu_model() -> Option<String> {
        let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
        info.lines().find_map(|l| {
            l.strip_prefix("model name")?
                .split_once(':')
                .map(|(_, v)| v.trim().to_owned())
        })
    }
}

/// One frame of a manifest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameRecord {
    /// The frame's file name in the output folder.
    pub file: String,
    /// What produced the frame (see [`super::batch`]).
    pub fingerprint: String,
    /// Its camera.
    #[serde(flatten)]
    pub pose: FramePose,
}

/// The mesh as rendered.
#[derive(Clone, Debug, Serialize)]
pub struct MeshRecord {
    /// The OBJ file.
    pub file: String,
    /// Triangles rendered.
    pub triangles: usize,
    /// The largest distance of a vertex from the origin, after placement.
    pub bounding_radius: f32,
    /// Whether normals came from the file or were computed.
    pub normals: &'static str,
    /// How the OBJ file's coordinates map to the world.
    pub placement: Placement,
}

/// Why a manifest cannot be read. The causes are part of the message, not
/// a `source`, so that a chain of errors does not print them twice.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    /// The file cannot be read.
    #[error("{}: cannot read: {cause}", file.display())]
    Read {
        /// The manifest.
        file: PathBuf,
        /// Why.
        cause: std::io::Error,
    },
    /// The file is not a manifest.
    #[error("{}: not a flyby manifest: {cause}", file.display())]
    Parse {
        /// The manifest.
        file: PathBuf,
        /// Why.
        cause: serde_json::Error,
    },
}

impl Manifest {
    /// The manifest of a render of `scene` along `path`, listing `frames`.
    pub fn new(
        scene: &Scene,
        path: &CameraPath,
        overrides: Vec<String>,
        format: ImageFormat,
        mesh: MeshRecord,
        frames: Vec<FrameRecord>,
        run: RunRecord,
    ) -> Manifest {
        Manifest {
            flyby_version: env!("CARGO_PKG_VERSION").to_string(),
            // Absolute, so that `verify` finds it from any folder.
            scene_file: std::fs::canonicalize(&scene.file)
                .unwrap_or_else(|_| scene.file.clone())
                .display()
                .to_string(),
            scene_text: scene.text.clone(),
            overrides,
            conventions: record(&CONVENTIONS),
            intrinsics: record(&scene.intrinsics()),
            mesh: record(&mesh),
            camera: record(&scene.camera_record()),
            render: record(&RenderRecord::of(scene)),
            format,
            path: record(&summary(scene, path)),
            frames,
            runs: vec![run],
        }
    }

    /// The render's overrides, parsed: what `verify` and `export` apply
    /// when their command line gives none.
    pub fn parsed_overrides(&self) -> anyhow::Result<Vec<flyby::scene::Override>> {
        self.overrides
            .iter()
            .map(|text| {
                flyby::scene::Override::parse(text, format!("the manifest's override {text}"))
                    .with_context(|| format!("the manifest's override {text:?} is not KEY=VALUE"))
            })
            .collect()
    }

    /// The camera's frames per second.
    pub fn fps(&self) -> Option<f64> {
        self.camera.get("fps").and_then(Value::as_f64)
    }

    /// The manifest's file name for a shard of a render.
    pub fn file_name(shard: Shard) -> String {
        if shard == Shard::WHOLE {
            "manifest.json".to_string()
        } else {
            format!("manifest.shard-{}-of-{}.json", shard.index, shard.count)
        }
    }

    /// Whether `name` is a manifest's file name (the whole run's or a shard's).
    pub fn is_file_name(name: &str) -> bool {
        name == "manifest.json" || (name.starts_with("manifest.shard-") && name.ends_with(".json"))
    }

    /// Read a manifest.
    pub fn read(file: &Path) -> Result<Manifest, ManifestError> {
        let bytes = std::fs::read(file).map_err(|cause| ManifestError::Read {
            file: file.to_path_buf(),
            cause,
        })?;
        serde_json::from_slice(&bytes).map_err(|cause| ManifestError::Parse {
            file: file.to_path_buf(),
            cause,
        })
    }

    /// The manifests in `dir` (the whole run's and the shards'), by name.
    pub fn find(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
        let mut found: Vec<PathBuf> = std::fs::read_dir(dir)?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(Manifest::is_file_name)
            })
            .collect();
        found.sort();
        Ok(found)
    }

    /// The JSON text, as written.
    pub fn to_json(&self) -> Vec<u8> {
        serde_json::to_vec_pretty(self).expect("a manifest serialises")
    }

    /// `self` with the frames of `others` too: one entry per frame, in frame
    /// order (the first listed wins).
    pub fn merged<'a>(&self, others: impl IntoIterator<Item = &'a Manifest>) -> Manifest {
        let mut frames: Vec<FrameRecord> = self.frames.clone();
        let mut runs = self.runs.clone();
        for m in others {
            frames.extend(m.frames.iter().cloned());
            // A merged manifest already holds its shards' runs: keep each once.
            for run in &m.runs {
                if !runs.contains(run) {
                    runs.push(run.clone());
                }
            }
        }
        frames.sort_by_key(|f| f.pose.frame);
        frames.dedup_by_key(|f| f.pose.frame);
        Manifest {
            frames,
            runs,
            ..self.clone()
        }
    }
}

/// The manifest's `render` record: the render settings, with the PNG
/// background (an output setting) in its place among them, as the scene
/// file's `[render]` table has it.
#[derive(Serialize)]
struct RenderRecord<'a> {
    width: u32,
    height: u32,
    samples: u32,
    #[serde(skip_serializing_if = "is_zero")]
    seed: u32,
    estimator: flyby::render::Estimator,
    background: flyby::output::Background,
    sky: [f32; 3],
    ambient_occlusion: bool,
    ground: bool,
    ground_color: [f32; 3],
    lights: &'a [flyby::render::Light],
}

fn is_zero(v: &u32) -> bool {
    *v == 0
}

impl RenderRecord<'_> {
    fn of(scene: &Scene) -> RenderRecord<'_> {
        let r = &scene.render;
        RenderRecord {
            width: r.width,
            height: r.height,
            samples: r.samples,
            seed: r.seed,
            estimator: r.estimator,
            background: scene.output.background,
            sky: r.sky,
            ambient_occlusion: r.ambient_occlusion,
            ground: r.ground,
            ground_color: r.ground_color,
            lights: &r.lights,
        }
    }
}

/// A record as JSON, through its text: `to_value` would widen an f32 to
/// its f64 digits (0.9 as 0.8999999761581421), the text keeps what a
/// direct serialisation writes.
fn record(v: &impl Serialize) -> Value {
    let text = serde_json::to_string(v).expect("manifest records serialise");
    serde_json::from_str(&text).expect("serde_json reads what it writes")
}

#[cfg(test)]
mod tests {
    use super::*;
    use flyby::poses::frame_poses_of;

    fn manifest(frames: &[usize]) -> Manifest {
        let text = "[mesh]\npath = \"m.obj\"\n[camera]\nframes = 6\nfps = 12\n[[camera.keyframe]]\nposition = [4, 1, 0]\n[[camera.keyframe]]\nposition = [0, 1, 4]\n";
        let (scene, path) = Scene::parse(Path::new("s.toml"), text.to_string()).unwrap();
        let poses = frame_poses_of(&scene, &path, 0..6);
        let mesh = MeshRecord {
            file: "m.obj".into(),
            triangles: 4,
            bounding_radius: 1.0,
            normals: "computed (area-weighted)",
            placement: Placement::IDENTITY,
        };
        let records = frames
            .iter()
            .map(|&f| FrameRecord {
                file: format!("f_{f}.png"),
                fingerprint: format!("fp{f}"),
                pose: poses[f].clone(),
            })
            .collect();
        Manifest::new(
            &scene,
            &path,
            vec!["render.samples=2".into()],
            ImageFormat::Png,
            mesh,
            records,
            RunRecord {
                host: "h".into(),
                cpu: None,
                threads: 2,
                shard: "all".into(),
                wall_s: 1.5,
                frames: frames
                    .iter()
                    .map(|&frame| FrameTiming {
                        frame,
                        render_s: 0.25,
                        mrays_per_s: 10.0,
                    })
                    .collect(),
            },
        )
    }

    #[test]
    fn a_manifest_reads_back_as_written() {
        let m = manifest(&[0, 2, 4]);
        let text = m.to_json();
        let back: Manifest = serde_json::from_slice(&text).unwrap();
        assert_eq!(back, m);
        assert_eq!(back.fps(), Some(12.0));
        assert_eq!(back.camera["frames"], 6);
        // An f32 as first written, and the keys in their order.
        assert!(
            std::str::from_utf8(&text)
                .unwrap()
                .contains("\"bounding_radius\": 1.0,")
        );
        let render = serde_json::to_string(&back.render).unwrap();
        assert!(render.starts_with("{\"width\":640,\"height\":360,"), "{render}");
        assert!(render.contains("\"background\":[0.85,0.87,0.9]"), "{render}");
        let v: Value = serde_json::from_slice(&text).unwrap();
        for key in [
            "conventions",
            "intrinsics",
            "mesh",
            "render",
            "path",
            "camera",
            "format",
            "frames",
        ] {
            assert!(v.get(key).is_some(), "{key}");
        }
        assert_eq!(v["frames"][1]["frame"], 2);
        assert_eq!(v["frames"][1]["file"], "f_2.png");
    }

    #[test]
    fn shards_merge_into_one_list_in_frame_order() {
        let (a, b) = (manifest(&[0, 3]), manifest(&[1, 3, 5]));
        let merged = a.merged([&b]);
        let frames: Vec<usize> = merged.frames.iter().map(|f| f.pose.frame).collect();
        assert_eq!(frames, [0, 1, 3, 5]);
        // Every shard's run once, also when a merged manifest is merged again.
        assert_eq!(merged.runs, [a.runs[0].clone(), b.runs[0].clone()]);
        assert_eq!(merged.merged([&a, &b]).runs, merged.runs);
        assert_eq!(
            Manifest {
                frames: vec![],
                runs: vec![],
                ..merged
            },
            Manifest {
                frames: vec![],
                runs: vec![],
                ..a
            }
        );
        assert_eq!(Manifest::file_name(Shard::WHOLE), "manifest.json");
        let shard = Shard { index: 2, count: 4 };
        assert_eq!(Manifest::file_name(shard), "manifest.shard-2-of-4.json");
        assert!(Manifest::is_file_name(&Manifest::file_name(shard)));
        assert!(!Manifest::is_file_name("poses.json"));
    }
}
