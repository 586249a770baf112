//! The `[camera]` table: keyframes (two, or a chain) or an orbit, turned
//! into a [`PathSpec`], and path errors placed at the keys they concern.

use super::SceneError;
use super::fields::Ctx;
use super::fields::show;
use super::file::{self, KeyframeTable, OrientationKind};
use crate::path::{
    Distance, Keyframe, KeyframePair, MIN_CLEARANCE_FRACTION, Orbit, Orientation, OrientationMode, PathError, PathSpec,
    Quantity, RawPair,
};
use toml::Spanned;

/// The camera table's path: keyframes (two, or a chain) or an orbit, and
/// the orbit when there is one.
pub(super) fn camera_spec(
    ctx: &Ctx,
    cam: &file::CameraTable,
    mode: OrientationMode,
    fitted: &dyn Fn(f64) -> Result<f64, SceneError>,
) -> Result<(PathSpec, Option<Orbit>), SceneError> {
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
            let orbit = orbit(ctx, o, fitted)?;
            Ok((PathSpec::Chain(orbit.keyframes()), Some(orbit)))
        }
        (Some(keyframes), None) => keyframe_spec(ctx, cam, keyframes, mode).map(|spec| (spec, None)),
    }
}

/// The share of the frame's shorter side that an orbit's fitted distance
/// gives the mesh's bounding sphere (its diameter): the object fills most
/// of the frame with room to turn.
pub const DEFAULT_FIT: f64 = 0.8;
/// The largest `fit`: beyond it even a round object would be cropped.
pub const MAX_FIT: f64 = 1.0;
/// An orbit's elevation when the table gives none (degrees): a view a
/// little from above, as product turntables use.
pub const DEFAULT_ORBIT_ELEVATION_DEG: f64 = 20.0;

fn orbit(
    ctx: &Ctx,
    o: &Spanned<file::OrbitTable>,
    fitted: &dyn Fn(f64) -> Result<f64, SceneError>,
) -> Result<Orbit, SceneError> {
    let table = o.span();
    let o = o.get_ref();
    let auto = match &o.radius {
        None => true,
        Some(v) => match v.get_ref() {
            toml::Value::String(s) if s == "auto" => true,
            toml::Value::Float(_) | toml::Value::Integer(_) => false,
            other => {
                return Err(ctx.err(
                    v.span(),
                    format!(
                        "camera.orbit.radius = {other}: must be a distance from the object (a positive number) or \"auto\" (fitted to the mesh)"
                    ),
                ));
            }
        },
    };
    let radius = if auto {
        let fit = match &o.fit {
            Some(f) => ctx.number(
                f,
                "camera.orbit.fit",
                |x| x > 0.0 && x <= MAX_FIT,
                "must be above 0 and at most 1 (the bounding sphere's share of the frame's shorter side)",
            )?,
            None => DEFAULT_FIT,
        };
        fitted(fit)?
    } else {
        if let Some(f) = &o.fit {
            return Err(ctx.err(
                f.span(),
                "camera.orbit.fit fits the distance to the mesh, so it cannot go with a number for camera.orbit.radius; remove one of them",
            ));
        }
        let v = o.radius.as_ref().expect("a number was given");
        let x = match v.get_ref() {
            toml::Value::Float(x) => *x,
            toml::Value::Integer(i) => *i as f64,
            _ => unreachable!("checked above"),
        };
        ctx.size(&Spanned::new(v.span(), x), "camera.orbit.radius")?
    };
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
        (None, None, None) => {
            let e = DEFAULT_ORBIT_ELEVATION_DEG.to_radians();
            (e, e)
        }
        (None, a, b) => {
            let span = a.as_ref().or(b.as_ref()).map(|s| s.span()).unwrap_or(table);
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
    mode: OrientationMode,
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
    if mode != OrientationMode::ZeroSpin && cam.phi_deg.is_none() {
        reject_two_keyframe_keys(
            ctx,
            cam,
            " with camera.orientation = \"zero-spin\" (where the segment's angles meet both orientations); other orientations plan the path themselves",
        )?;
    }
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
        return Ok(PathSpec::Raw(RawPair {
            start: positions[0],
            end: positions[1],
            phi: angles.map(f64::to_radians),
        }));
    }
    let last = keys.len() - 1;
    let orientation = |k: usize, key: &KeyframeTable| -> Result<Orientation, SceneError> {
        let kind = key.orientation.as_ref().map(|o| *o.get_ref());
        if mode == OrientationMode::Level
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
            (_, Some(r)) => Ok(Orientation::Roll(r.get_ref().to_radians())),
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
    let shape = cam.shape_deg.as_ref().map(|s| s.get_ref().to_radians());
    Ok(PathSpec::Keyframes(KeyframePair {
        start: positions[0],
        end: positions[1],
        start_orientation: orientations[0],
        end_orientation: orientations[1],
        shape,
        branch: cam.branch.as_ref().map(|b| *b.get_ref()).unwrap_or_default(),
    }))
}

/// A path error in the file's words: the keys it concerns named, and
/// placed at the keyframe it names or at the camera's path (the keyframe
/// list or the orbit table).
pub(super) fn path_error(ctx: &Ctx, cam: &file::CameraTable, e: PathError) -> SceneError {
    let whole = match (&cam.keyframe, &cam.orbit) {
        (Some(k), _) => k.span(),
        (None, Some(o)) => o.span(),
        (None, None) => 0..0,
    };
    let table = |k: usize| cam.keyframe.as_ref().and_then(|keys| keys.get_ref().get(k));
    let at_keyframe = |k: usize| table(k).map_or(whole.clone(), |key| key.position.span());
    let key = |k: usize| format!("camera.keyframe[{k}]");
    let (span, message) = match e {
        PathError::AtObject { keyframe: k } => (
            at_keyframe(k),
            format!(
                "{}.position is at the object (the origin): a camera there has no view direction",
                key(k)
            ),
        ),
        PathError::LevelUndefined { keyframe: k } => (
            at_keyframe(k),
            format!(
                "{} is straight above or below the object, where a level horizon is undefined: \
                 set orientation = \"free\" for it, or move it off the vertical axis",
                key(k)
            ),
        ),
        PathError::NoBranch {
            keyframe: k,
            branch,
            found,
        } => (
            whole,
            format!(
                "camera.branch = \"{}\": {found} path(s) meet the orientations of {} and {}{}",
                branch.name(),
                key(k),
                key(k + 1),
                if found == 0 {
                    " (an end is free, so there is no alternate branch)"
                } else {
                    ""
                }
            ),
        ),
        PathError::TooClose {
            keyframe: k,
            t,
            distance,
            reference,
        } => (
            whole,
            format!(
                "the camera path passes {distance:.6} from the object at t = {t:.6} (between {} and {}), \
                 closer than {:.0}% of the nearer keyframe's distance {reference:.6}; \
                 change camera.shape_deg, camera.branch or the keyframes",
                key(k),
                key(k + 1),
                MIN_CLEARANCE_FRACTION * 100.0
            ),
        ),
        PathError::DistanceMismatch { keyframe: k, r0, r1 } => (
            at_keyframe(k + 1),
            format!(
                "camera.distance = \"constant\" needs the keyframes at one distance from the object, \
                 but {} is at {r0} and {} at {r1}",
                key(k),
                key(k + 1)
            ),
        ),
        PathError::Repeated { keyframe: k } => (
            at_keyframe(k),
            format!(
                "{} is at the same position as {}: a segment needs two different places",
                key(k),
                key(k + 1)
            ),
        ),
        PathError::LevelPole { t } => (
            whole,
            format!(
                "camera.orientation = \"level\": the path passes straight above or below the object at t = {t:.6}, \
                 where a level horizon is undefined; use orientation = \"rmdf\" or move the path off the vertical axis"
            ),
        ),
        PathError::NotClosed { gap } => (
            whole,
            format!(
                "camera.orientation = \"rmdf-closed\" needs a closed path (the last keyframe at the first one's position, \
                 or camera.orbit.sweep_deg = 360), but the path ends {gap:.6} away from its start"
            ),
        ),
        PathError::NonFinite { quantity } => {
            let found = match quantity {
                Quantity::Position(k) => table(k).map(|t| {
                    let v = &t.position;
                    (
                        v.span(),
                        format!(
                            "{}.position = {:?}: every component must be a finite number",
                            key(k),
                            v.get_ref()
                        ),
                    )
                }),
                Quantity::Roll(k) => table(k).and_then(|t| t.roll_deg.as_ref()).map(|r| {
                    (
                        r.span(),
                        format!("{}.roll_deg = {}: must be a finite number", key(k), show(*r.get_ref())),
                    )
                }),
                Quantity::Shape => cam.shape_deg.as_ref().map(|s| {
                    (
                        s.span(),
                        format!("camera.shape_deg = {}: must be a finite number", show(*s.get_ref())),
                    )
                }),
                Quantity::Phi(_) => cam.phi_deg.as_ref().map(|p| {
                    (
                        p.span(),
                        format!(
                            "camera.phi_deg = {:?}: every angle must be a finite number",
                            p.get_ref()
                        ),
                    )
                }),
            };
            // An orbit's keyframes are not in the file (its own numbers are checked).
            found.unwrap_or_else(|| (whole, format!("camera: {quantity} is not a finite number")))
        }
    };
    ctx.err(span, message)
}
