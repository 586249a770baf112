//! The `[render]` table: frame size, samples, background, sky, ground and
//! lights.

use super::fields::Ctx;
use super::file::{self, LightTable};
use super::{MAX_SAMPLES, SceneError};
use crate::output::Background;
use crate::render::{Light, MAX_IMAGE_SIDE, RenderSettings};
use glam::DVec3;
use toml::Spanned;

/// The `[render]` table's settings, with the camera's vertical field of view
/// `fov_y` (radians), and its background, which only PNG frames use.
pub(super) fn render_settings(
    ctx: &Ctx,
    r: &file::RenderTable,
    fov_y: f64,
) -> Result<(RenderSettings, Background), SceneError> {
    let width = ctx.integer(&r.width, "render.width", 1, MAX_IMAGE_SIDE)? as u32;
    let height = ctx.integer(&r.height, "render.height", 1, MAX_IMAGE_SIDE)? as u32;
    let lights = r
        .light
        .iter()
        .enumerate()
        .map(|(i, l)| light(ctx, i, l))
        .collect::<Result<Vec<_>, _>>()?;
    // Checked in the table's order, so that the first fault is reported first.
    let samples = ctx.integer(&r.samples, "render.samples", 1, MAX_SAMPLES)? as u32;
    let seed = match &r.seed {
        Some(s) => ctx.integer(s, "render.seed", 0, i64::from(u32::MAX))? as u32,
        None => 0,
    };
    let background = background(ctx, &r.background)?;
    let settings = RenderSettings {
        width,
        height,
        fov_y,
        samples,
        seed,
        sky: ctx.color(&r.sky, "render.sky")?,
        ambient_occlusion: r.ambient_occlusion,
        ground: r.ground,
        ground_color: ctx.color(&r.ground_color, "render.ground_color")?,
        lights,
        estimator: r.estimator,
    };
    Ok((settings, background))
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
