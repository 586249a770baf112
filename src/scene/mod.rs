//! Scene files: TOML in, validated settings and a solved camera path out.
//!
//! Paths inside a scene file are relative to the scene file. Every table
//! rejects unknown keys, and every error names the file, line and column.

mod error;
mod file;
mod overrides;

pub use error::{Place, SceneError};
pub use file::OrientationKind;
pub use overrides::Override;

use crate::output::{ImageFormat, OutputSettings};
use crate::path::{
    CameraPath, Distance, Ease, Keyframe, KeyframePair, Orbit, Orientation, OrientationMode, PathError, PathSpec,
    RawPair, Spacing,
};
use crate::render::SIZE_LIMITS;
use crate::render::{Background, Light, MAX_IMAGE_SIDE, RenderSettings};
use file::{KeyframeTable, LightTable, SceneFile};
use glam::DVec3;
use serde::Serialize;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// A validated scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The scene file.
    pub file: PathBuf,
    /// Its text, as read (for the manifest and fingerprints).
    pub text: String,
    pub mesh: MeshSettings,
    pub camera: CameraSettings,
    pub render: RenderSettings,
    pub output: OutputSettings,
}

#[derive(Clone, Debug, Serialize)]
pub struct MeshSettings {
    /// The OBJ file, resolved against the scene file's folder.
    pub path: PathBuf,
    /// Move the bounding-box centre to the origin.
    pub recenter: bool,
    /// Scale so that the largest distance of a vertex from the origin is this.
    pub radius: Option<f64>,
    /// Linear RGB albedo for every face, overriding MTL colours.
    pub color: Option<[f32; 3]>,
}

#[derive(Clone, Debug, Serialize)]
pub struct CameraSettings {
    #[serde(skip)]
    pub spec: PathSpec,
    pub distance: Distance,
    pub orientation: OrientationMode,
    /// The orbit preset the keyframes came from, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub orbit: Option<Orbit>,
    pub spacing: Spacing,
    pub ease: Ease,
    pub frames: usize,
    pub fps: f64,
    /// Vertical field of view in radians (degrees in files).
    #[serde(rename = "fov_y_deg", serialize_with = "degrees")]
    pub fov_y: f64,
}

fn degrees<S: serde::Serializer>(radians: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_f64(radians.to_degrees())
}

/// The most samples per pixel accepted.
pub const MAX_SAMPLES: i64 = 65536;
/// The most frames accepted in one scene.
pub const MAX_FRAMES: i64 = 1_000_000;
/// Bytes of frame buffers per pixel while rendering: the accumulated RGBA and
/// depth (20 B) for the frame being rendered and for the one being written,
/// and the encoded copy.
pub const BYTES_PER_PIXEL_IN_FLIGHT: u64 = 64;
/// The same for EXR frames, which carry their passes (56 B more per pixel,
/// twice) and are copied channel by channel (76 B) for encoding.
pub const BYTES_PER_EXR_PIXEL_IN_FLIGHT: u64 = 256;

struct Ctx<'a> {
    file: &'a Path,
    src: &'a str,
}

impl Ctx<'_> {
    fn err(&self, span: Range<usize>, msg: impl Into<String>) -> SceneError {
        SceneError::at(self.file, self.src, span, msg)
    }

    fn number(&self, v: &Spanned<f64>, field: &str, ok: impl Fn(f64) -> bool, wanted: &str) -> Result<f64, SceneError> {
        let x = *v.get_ref();
        if !x.is_finite() || !ok(x) {
            return Err(self.err(v.span(), format!("{field} = {}: {wanted}", show(x))));
        }
        Ok(x)
    }

    fn integer(&self, v: &Spanned<i64>, field: &str, lo: i64, hi: i64) -> Result<i64, SceneError> {
        let x = *v.get_ref();
        if x < lo || x > hi {
            return Err(self.err(v.span(), format!("{field} = {x}: must be from {lo} to {hi}")));
        }
        Ok(x)
    }

    /// Three numbers; `what` says what they are, as in "three angles".
    fn three(&self, v: &Spanned<Vec<f64>>, field: &str, what: &str) -> Result<[f64; 3], SceneError> {
        let a = v.get_ref();
        <[f64; 3]>::try_from(a.as_slice())
            .map_err(|_| self.err(v.span(), format!("{field} = {a:?}: {what}, found {}", a.len())))
    }

    fn vector(&self, v: &Spanned<Vec<f64>>, field: &str) -> Result<DVec3, SceneError> {
        let a = self.three(v, field, "needs three numbers [x, y, z]")?;
        if a.iter().any(|x| !x.is_finite()) {
            return Err(self.err(
                v.span(),
                format!("{field} = {a:?}: every component must be a finite number"),
            ));
        }
        Ok(DVec3::from_array(a))
    }

    /// A camera position: a vector within the sizes the ray tracer handles.
    fn position(&self, v: &Spanned<Vec<f64>>, field: &str) -> Result<DVec3, SceneError> {
        let p = self.vector(v, field)?;
        if p.abs().max_element() > SIZE_LIMITS.1 {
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

    fn color(&self, v: &Spanned<Vec<f64>>, field: &str) -> Result<[f32; 3], SceneError> {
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
    fn size(&self, v: &Spanned<f64>, field: &str) -> Result<f64, SceneError> {
        self.number(v, field, |x| x > 0.0, "must be a positive number")?;
        self.number(
            v,
            field,
            |x| (SIZE_LIMITS.0..=SIZE_LIMITS.1).contains(&x),
            &size_range(),
        )
    }
}

impl Scene {
    /// Read and validate a scene file, solving its camera path.
    pub fn load(file: &Path) -> Result<(Scene, CameraPath), SceneError> {
        let bytes =
            std::fs::read(file).map_err(|e| SceneError::whole(file, format!("cannot read the scene file: {e}")))?;
        let text = String::from_utf8(bytes).map_err(|e| {
            let at = e.utf8_error().valid_up_to();
            let lossy = String::from_utf8_lossy(e.as_bytes());
            SceneError::at(
                file,
                &lossy,
                at..at + char::REPLACEMENT_CHARACTER.len_utf8(),
                format!(
                    "not valid UTF-8 text (byte 0x{:02x}); TOML files are UTF-8",
                    e.as_bytes()[at]
                ),
            )
        })?;
        Scene::parse(file, text)
    }

    /// [`Scene::load`] with `overrides` written into the file's text first:
    /// validated as if the file said so. The scene's `text` is the edited
    /// text, so manifests and fingerprints follow the overrides.
    pub fn load_with(file: &Path, overrides: &[Override]) -> Result<(Scene, CameraPath), SceneError> {
        if overrides.is_empty() {
            return Scene::load(file);
        }
        let text = std::fs::read_to_string(file).ok();
        match text.map(|t| overrides::apply(file, &t, overrides)).transpose()? {
            Some(Some(edited)) => Scene::parse(file, edited.text.clone()).map_err(|e| edited.relocate(e, overrides)),
            // Unreadable or not TOML: the plain load says what is wrong.
            _ => Scene::load(file),
        }
    }

    /// Validate scene text; `file` names it in errors and anchors relative paths.
    pub fn parse(file: &Path, text: String) -> Result<(Scene, CameraPath), SceneError> {
        let ctx = Ctx { file, src: &text };
        let raw: SceneFile = toml::from_str(&text).map_err(|e| match e.span() {
            Some(span) => ctx.err(span, e.message().trim_end().to_string()),
            None => SceneError::whole(file, e.message().trim_end().to_string()),
        })?;
        let base = file.parent().unwrap_or(Path::new("."));

        let mesh = MeshSettings {
            path: lexically_clean(&base.join(raw.mesh.path.get_ref())),
            recenter: raw.mesh.recenter,
            radius: raw
                .mesh
                .radius
                .as_ref()
                .map(|r| ctx.size(r, "mesh.radius"))
                .transpose()?,
            color: raw
                .mesh
                .color
                .as_ref()
                .map(|c| ctx.color(c, "mesh.color"))
                .transpose()?,
        };

        let cam = &raw.camera;
        let fov = ctx.number(
            &cam.fov_y_deg,
            "camera.fov_y_deg",
            |x| x > 0.0 && x < 180.0,
            "must be between 0 and 180 degrees",
        )?;
        let frames = ctx.integer(&cam.frames, "camera.frames", 1, MAX_FRAMES)? as usize;
        let fps = ctx.number(&cam.fps, "camera.fps", |x| x > 0.0, "must be a positive number")?;
        let (spec, orbit) = camera_spec(&ctx, cam)?;
        let is_chain = matches!(spec, PathSpec::Chain(_));
        let camera = CameraSettings {
            spec,
            distance: match (&orbit, &cam.distance, is_chain) {
                (Some(_), _, _) => Distance::Constant,
                (None, Some(d), _) => *d.get_ref(),
                // On the P-curve's own distance a chain kinks at every
                // keyframe (|p| cannot keep growing through one), so chains
                // ease the distance between keyframes instead.
                (None, None, true) => Distance::Eased,
                (None, None, false) => Distance::Curve,
            },
            orientation: cam.orientation,
            orbit,
            spacing: cam.spacing,
            ease: cam.ease,
            frames,
            fps,
            fov_y: fov.to_radians(),
        };
        // The cheap checks first: the path solve can take seconds.
        let render = render_settings(&ctx, &raw.render, raw.output.format)?;
        let output = output_settings(&ctx, &raw.output, base, frames)?;
        let path = CameraPath::with_mode(&camera.spec, camera.distance, camera.orientation)
            .map_err(|e| path_error(&ctx, cam, e))?;
        let scene = Scene {
            file: file.to_path_buf(),
            text: text.clone(),
            mesh,
            camera,
            render,
            output,
        };
        Ok((scene, path))
    }
}

/// `render.background`: a colour, or "transparent".
fn background(ctx: &Ctx, v: &Spanned<toml::Value>) -> Result<Background, SceneError> {
    let wrong = |shown: &dyn std::fmt::Display| {
        ctx.err(
            v.span(),
            format!("render.background = {shown}: a colour is three numbers (linear RGB), like [0.9, 0.9, 0.9], or \"transparent\""),
        )
    };
    match v.get_ref() {
        toml::Value::String(s) if s == "transparent" => Ok(Background::Transparent),
        toml::Value::Array(items) => {
            let numbers = items
                .iter()
                .map(|x| match x {
                    toml::Value::Float(f) => Some(*f),
                    toml::Value::Integer(i) => Some(*i as f64),
                    _ => None,
                })
                .collect::<Option<Vec<f64>>>()
                .ok_or_else(|| wrong(v.get_ref()))?;
            let color = ctx.color(&Spanned::new(v.span(), numbers), "render.background")?;
            Ok(Background::Color(color))
        }
        other => Err(wrong(other)),
    }
}

/// The camera table's path: keyframes (two, or a chain) or an orbit, and
/// the orbit when there is one.
fn camera_spec(ctx: &Ctx, cam: &file::CameraTable) -> Result<(PathSpec, Option<Orbit>), SceneError> {
    match (&cam.keyframe, &cam.orbit) {
        (Some(_), Some(o)) => Err(ctx.err(
            o.span(),
            "camera.orbit cannot be combined with [[camera.keyframe]] tables: an orbit makes its own keyframes",
        )),
        (None, None) => Err(ctx.err(
            0..0,
            "camera: no path; give [[camera.keyframe]] tables (two or more) or a [camera.orbit] table",
        )),
        (None, Some(o)) => {
            reject_two_keyframe_keys(ctx, cam, ", not to camera.orbit")?;
            if let Some(d) = &cam.distance
                && *d.get_ref() != Distance::Constant
            {
                return Err(ctx.err(
                    d.span(),
                    "camera.distance: an orbit keeps the camera at camera.orbit.radius (distance = \"constant\"); remove camera.distance",
                ));
            }
            let orbit = orbit(ctx, o.get_ref())?;
            Ok((PathSpec::Chain(orbit.keyframes()), Some(orbit)))
        }
        (Some(keyframes), None) => keyframe_spec(ctx, cam, keyframes).map(|spec| (spec, None)),
    }
}

fn orbit(ctx: &Ctx, o: &file::OrbitTable) -> Result<Orbit, SceneError> {
    let radius = ctx.size(&o.radius, "camera.orbit.radius")?;
    let elevation = |v: &Spanned<f64>, field: &str| {
        ctx.number(
            v,
            field,
            |x| x > -90.0 && x < 90.0,
            "must be between -90 and 90 degrees (the poles have no level horizon to start from)",
        )
        .map(f64::to_radians)
    };
    let (start_elevation, end_elevation) = match (&o.elevation_deg, &o.start_elevation_deg, &o.end_elevation_deg) {
        (Some(e), None, None) => {
            let e = elevation(e, "camera.orbit.elevation_deg")?;
            (e, e)
        }
        (None, Some(a), Some(b)) => (
            elevation(a, "camera.orbit.start_elevation_deg")?,
            elevation(b, "camera.orbit.end_elevation_deg")?,
        ),
        (Some(e), _, _) => {
            return Err(ctx.err(
                e.span(),
                "camera.orbit.elevation_deg cannot be combined with start_elevation_deg or end_elevation_deg",
            ));
        }
        (None, a, b) => {
            let span = a.as_ref().or(b.as_ref()).map(|s| s.span()).unwrap_or(o.radius.span());
            return Err(ctx.err(
                span,
                "camera.orbit: give elevation_deg, or both start_elevation_deg and end_elevation_deg",
            ));
        }
    };
    let sweep = ctx.number(
        &o.sweep_deg,
        "camera.orbit.sweep_deg",
        |x| x != 0.0 && x.abs() <= 360.0,
        "must be from -360 to 360 degrees and not 0",
    )?;
    let mut orbit = Orbit {
        radius,
        start_elevation,
        end_elevation,
        start_azimuth: ctx
            .number(
                &o.start_azimuth_deg,
                "camera.orbit.start_azimuth_deg",
                |_| true,
                "must be a finite number",
            )?
            .to_radians(),
        sweep: sweep.to_radians(),
        keyframes: 0,
    };
    let least = if orbit.is_closed() { 3 } else { 2 };
    orbit.keyframes = ctx.integer(&o.keyframes, "camera.orbit.keyframes", least, MAX_ORBIT_KEYFRAMES)? as usize;
    Ok(orbit)
}

/// `shape_deg`, `branch` and `phi_deg` shape a single segment; elsewhere
/// they are an error, its message ending in `reason`.
fn reject_two_keyframe_keys(ctx: &Ctx, cam: &file::CameraTable, reason: &str) -> Result<(), SceneError> {
    let given = [
        (cam.shape_deg.as_ref().map(|s| s.span()), "camera.shape_deg"),
        (cam.branch.as_ref().map(|s| s.span()), "camera.branch"),
        (cam.phi_deg.as_ref().map(|s| s.span()), "camera.phi_deg"),
    ];
    match given.into_iter().find_map(|(span, name)| span.map(|s| (s, name))) {
        Some((span, name)) => Err(ctx.err(span, format!("{name} applies to a path of two keyframes{reason}"))),
        None => Ok(()),
    }
}

/// The most keyframes an orbit may have: far beyond where its deviation
/// stops mattering (it falls as the fourth power of the count).
pub const MAX_ORBIT_KEYFRAMES: i64 = 1000;

fn keyframe_spec(
    ctx: &Ctx,
    cam: &file::CameraTable,
    keyframes: &Spanned<Vec<KeyframeTable>>,
) -> Result<PathSpec, SceneError> {
    let keys = keyframes.get_ref();
    if keys.len() < 2 {
        return Err(ctx.err(
            keyframes.span(),
            format!(
                "camera.keyframe: a path needs at least two keyframes ([[camera.keyframe]] tables), found {}",
                keys.len()
            ),
        ));
    }
    let positions = keys
        .iter()
        .enumerate()
        .map(|(k, key)| ctx.position(&key.position, &format!("camera.keyframe[{k}].position")))
        .collect::<Result<Vec<_>, _>>()?;
    if keys.len() > 2 {
        let why = format!(
            "; with {} keyframes each segment's angles are chosen for a continuous direction of motion",
            keys.len()
        );
        reject_two_keyframe_keys(ctx, cam, &why)?;
    }
    if let Some(phi) = &cam.phi_deg {
        // The thesis' raw form: the angles fix everything, so nothing else may.
        for (k, key) in keys.iter().enumerate() {
            if let Some(o) = &key.orientation {
                return Err(ctx.err(o.span(), format!("camera.keyframe[{k}].orientation cannot be combined with camera.phi_deg, which fixes the orientations")));
            }
            if let Some(r) = &key.roll_deg {
                return Err(ctx.err(r.span(), format!("camera.keyframe[{k}].roll_deg cannot be combined with camera.phi_deg, which fixes the orientations")));
            }
        }
        if let Some(s) = &cam.shape_deg {
            return Err(ctx.err(
                s.span(),
                "camera.shape_deg cannot be combined with camera.phi_deg, whose middle angle is the shape",
            ));
        }
        let angles = ctx.three(phi, "camera.phi_deg", "needs three angles [φ₀, φ₁, φ₂]")?;
        if angles.iter().any(|x| !x.is_finite()) {
            return Err(ctx.err(
                phi.span(),
                format!("camera.phi_deg = {angles:?}: every angle must be a finite number"),
            ));
        }
        return Ok(PathSpec::Raw(RawPair {
            start: positions[0],
            end: positions[1],
            phi: angles.map(f64::to_radians),
        }));
    }
    let last = keys.len() - 1;
    let orientation = |k: usize, key: &KeyframeTable| -> Result<Orientation, SceneError> {
        let kind = key.orientation.as_ref().map(|o| *o.get_ref());
        if cam.orientation == OrientationMode::Level
            && let Some(span) = key.roll_deg.as_ref().map(|r| r.span())
        {
            return Err(ctx.err(
                span,
                format!("camera.keyframe[{k}].roll_deg: with camera.orientation = \"level\" the horizon is level in every frame"),
            ));
        }
        match (kind, &key.roll_deg) {
            (Some(OrientationKind::Free), Some(r)) => Err(ctx.err(
                r.span(),
                format!(
                    "camera.keyframe[{k}].roll_deg is measured from level, so it cannot go with orientation = \"free\""
                ),
            )),
            (Some(OrientationKind::Free), None) => Ok(Orientation::Free),
            (_, Some(r)) => Ok(Orientation::Roll(
                ctx.number(
                    r,
                    &format!("camera.keyframe[{k}].roll_deg"),
                    |_| true,
                    "must be a finite number",
                )?
                .to_radians(),
            )),
            (Some(OrientationKind::Level), None) => Ok(Orientation::LEVEL),
            // The ends of a keyframe path are level unless they say
            // otherwise; keyframes between them let the frame run on.
            (None, None) if k == 0 || k == last => Ok(Orientation::LEVEL),
            (None, None) => Ok(Orientation::Free),
        }
    };
    let orientations = keys
        .iter()
        .enumerate()
        .map(|(k, key)| orientation(k, key))
        .collect::<Result<Vec<_>, _>>()?;
    if keys.len() > 2 {
        return Ok(PathSpec::Chain(
            positions
                .into_iter()
                .zip(orientations)
                .map(|(position, orientation)| Keyframe { position, orientation })
                .collect(),
        ));
    }
    let shape = cam
        .shape_deg
        .as_ref()
        .map(|s| {
            ctx.number(s, "camera.shape_deg", |_| true, "must be a finite number")
                .map(f64::to_radians)
        })
        .transpose()?;
    Ok(PathSpec::Keyframes(KeyframePair {
        start: positions[0],
        end: positions[1],
        start_orientation: orientations[0],
        end_orientation: orientations[1],
        shape,
        branch: cam.branch.as_ref().map(|b| *b.get_ref()).unwrap_or_default(),
    }))
}

/// A path error placed at the keyframe it names, or at the camera's path
/// (the keyframe list or the orbit table).
fn path_error(ctx: &Ctx, cam: &file::CameraTable, e: PathError) -> SceneError {
    let whole = match (&cam.keyframe, &cam.orbit) {
        (Some(k), _) => k.span(),
        (None, Some(o)) => o.span(),
        (None, None) => 0..0,
    };
    let keyframe = |k: usize| match &cam.keyframe {
        Some(keys) => keys.get_ref()[k].position.span(),
        None => whole.clone(),
    };
    let span = match &e {
        PathError::AtObject { keyframe: k }
        | PathError::LevelUndefined { keyframe: k }
        | PathError::Repeated { keyframe: k } => keyframe(*k),
        PathError::DistanceMismatch { keyframe: k, .. } => keyframe(*k + 1),
        _ => whole,
    };
    ctx.err(span, e.to_string())
}

fn render_settings(ctx: &Ctx, r: &file::RenderTable, format: ImageFormat) -> Result<RenderSettings, SceneError> {
    let width = ctx.integer(&r.width, "render.width", 1, MAX_IMAGE_SIDE)? as u32;
    let height = ctx.integer(&r.height, "render.height", 1, MAX_IMAGE_SIDE)? as u32;
    let per_pixel = match format {
        ImageFormat::Png => BYTES_PER_PIXEL_IN_FLIGHT,
        ImageFormat::Exr => BYTES_PER_EXR_PIXEL_IN_FLIGHT,
    };
    let need = u64::from(width) * u64::from(height) * per_pixel;
    if let Some(available) = available_memory()
        && need > available
    {
        return Err(ctx.err(
            r.width.span().start..r.height.span().end.max(r.width.span().end),
            format!(
                "render.width × render.height = {width} × {height} needs {:.1} GiB of frame buffers, more than the {:.1} GiB of memory available",
                need as f64 / GIB,
                available as f64 / GIB
            ),
        ));
    }
    let lights = r
        .light
        .iter()
        .enumerate()
        .map(|(i, l)| light(ctx, i, l))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(RenderSettings {
        width,
        height,
        samples: ctx.integer(&r.samples, "render.samples", 1, MAX_SAMPLES)? as u32,
        background: background(ctx, &r.background)?,
        sky: ctx.color(&r.sky, "render.sky")?,
        ambient_occlusion: r.ambient_occlusion,
        ground: r.ground,
        ground_color: ctx.color(&r.ground_color, "render.ground_color")?,
        lights,
    })
}

/// `a/./b/../c` as `a/c`, without touching the file system (so a path that
/// does not exist yet is fine). A leading `..` is kept.
fn lexically_clean(path: &Path) -> PathBuf {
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
fn show(x: f64) -> String {
    if x != 0.0 && !(1e-4..1e16).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// What [`SIZE_LIMITS`] means for a field's message.
fn size_range() -> String {
    format!(
        "must be within {:e} to {:e} scene units (flyby's f32 ray tracing limits the scale)",
        SIZE_LIMITS.0, SIZE_LIMITS.1
    )
}

/// Bytes in a GiB.
pub const GIB: f64 = (1u64 << 30) as f64;

/// `MemAvailable` from /proc/meminfo, where there is one.
pub fn available_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

fn light(ctx: &Ctx, i: usize, l: &LightTable) -> Result<Light, SceneError> {
    let field = |name: &str| format!("render.light[{i}].{name}");
    let dir = ctx.vector(&l.direction, &field("direction"))?;
    if dir == DVec3::ZERO {
        return Err(ctx.err(
            l.direction.span(),
            format!("{} = [0, 0, 0]: a direction must not be zero", field("direction")),
        ));
    }
    // Divided by its largest component first, so that squaring cannot overflow.
    let dir = dir / dir.abs().max_element();
    let intensity = ctx.number(&l.intensity, &field("intensity"), |x| x >= 0.0, "must be a number ≥ 0")?;
    let color = ctx.color(&l.color, &field("color"))?;
    let angle = ctx.number(
        &l.angle_deg,
        &field("angle_deg"),
        |x| (0.0..90.0).contains(&x),
        "must be from 0 to below 90 degrees",
    )?;
    Ok(Light {
        direction: dir.normalize().as_vec3().to_array(),
        irradiance: color.map(|c| c * intensity as f32),
        angular_radius: (0.5 * angle).to_radians() as f32,
    })
}

/// The longest file name most file systems take (Linux's `NAME_MAX`), in bytes.
pub const MAX_FILE_NAME: usize = 255;

fn output_settings(ctx: &Ctx, o: &file::OutputTable, base: &Path, frames: usize) -> Result<OutputSettings, SceneError> {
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
        pattern: pattern.clone(),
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
