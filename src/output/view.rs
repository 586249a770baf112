//! View transforms: how linear light (Rec.709 primaries, D65) becomes the
//! code values of an sRGB display, as Blender names them.
//!
//! - **Standard**: the sRGB encoding of IEC 61966-2-1, clipped to 0 ..= 1.
//! - **AgX**: Blender's default since 4.0 (its OCIO config, view "AgX" of
//!   display "sRGB"): Rec.709 → FilmLight E-Gamut; `lg2` allocation over
//!   [−12.47393, 12.5260688117] (0.18 · 2^−10 to 0.18 · 2^15); a 57³ 3D LUT
//!   with tetrahedral interpolation whose output is power-2.4 encoded; that
//!   decoded and sRGB-encoded. The LUT is Eary Chow's AgX formation
//!   (github.com/EaryChow/AgX_LUT_Gen: `AgXBasesRGB.py`, `AgXBaseRec2020.py`,
//!   the lower guard rails of `luminance_compenstation_*.py`, and Troy
//!   Sobotka's sigmoid after Jed Smith), which flyby evaluates at the same
//!   nodes once per process: in Rec.2020, the lower guard rail, the inset
//!   matrix, log2 over [−10, +6.5] stops about 0.18, the sigmoid (pivot
//!   (10/16.5, 0.18^(1/2.4)), slope 2.4, powers 1.5), power 2.4, 40 % of the
//!   per-channel hue shift kept, the outset matrix; then Rec.709, its lower
//!   guard rail, clipped.
//!
//! Checked against Blender 5.0's own pipeline (OpenColorIO 2.6 with its
//! config): within 0.12/255 on 2000 colours.

use glam::{DMat3, DVec3};
use std::sync::OnceLock;

/// How linear light is shown.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ViewTransform {
    /// sRGB encoding, clipped: highlights above 1 clip to white.
    #[default]
    Standard,
    /// Blender's AgX: highlights roll off and desaturate towards white.
    Agx,
}

impl ViewTransform {
    /// Display code values (0 ..= 1) of linear `rgb`; NaN counts as 0.
    pub fn encode(self, rgb: [f32; 3]) -> [f32; 3] {
        match self {
            ViewTransform::Standard => rgb.map(srgb_encode),
            ViewTransform::Agx => agx(rgb),
        }
    }

    /// 8-bit display code values of linear `rgb`: `⌊255·encode(rgb) + ½⌋`.
    pub fn encode8(self, rgb: [f32; 3]) -> [u8; 3] {
        match self {
            ViewTransform::Standard => rgb.map(srgb8),
            ViewTransform::Agx => agx(rgb).map(|c| (c * 255.0 + 0.5) as u8),
        }
    }
}

/// Linear to sRGB-encoded (IEC 61966-2-1), clamped to 0 ..= 1; NaN is 0.
pub fn srgb_encode(linear: f32) -> f32 {
    let c = if linear.is_nan() { 0.0 } else { linear.clamp(0.0, 1.0) };
    if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Linear to sRGB-encoded 8 bit, clamped: `⌊255·srgb_encode(linear) + ½⌋`.
/// The code is found among the 255 linear values where it steps up, which
/// are that formula's own (see [`srgb8_steps`]), so it is the formula's
/// value without its `powf`.
pub fn srgb8(linear: f32) -> u8 {
    srgb8_steps().partition_point(|&step| step <= linear) as u8
}

/// The formula [`srgb8`] gives the value of.
fn srgb8_formula(linear: f32) -> u8 {
    (srgb_encode(linear) * 255.0 + 0.5) as u8
}

/// Per code `k` in 1 ..= 255, the least linear value whose code is `k` or
/// more: the formula is non-decreasing in its argument, and positive
/// floats order as their bits do, so each is a binary search over bits.
fn srgb8_steps() -> &'static [f32; 255] {
    static STEPS: OnceLock<[f32; 255]> = OnceLock::new();
    STEPS.get_or_init(|| {
        std::array::from_fn(|k| {
            let code = k as u8 + 1;
            let (mut low, mut high) = (0u32, 1.0f32.to_bits());
            while low < high {
                let mid = low + (high - low) / 2;
                if srgb8_formula(f32::from_bits(mid)) >= code {
                    high = mid;
                } else {
                    low = mid + 1;
                }
            }
            f32::from_bits(low)
        })
    })
}

/// Nodes per side of the AgX LUT, as in Blender's `AgX_Base_sRGB.cube`.
const LUT_SIDE: usize = 57;
/// The LUT's input range in log2 of linear E-Gamut: OCIO's `lg2` allocation.
const LG2_RANGE: (f64, f64) = (-12.47393, 12.5260688117);

fn agx(rgb: [f32; 3]) -> [f32; 3] {
    let lut = agx_lut();
    let c = DVec3::from(rgb.map(|x| if x.is_nan() { 0.0 } else { f64::from(x) }));
    let e_gamut = rec709_to_e_gamut() * c;
    let (lo, hi) = LG2_RANGE;
    let at = e_gamut
        .to_array()
        .map(|x| ((x.max(lo.exp2()).log2() - lo) / (hi - lo)).clamp(0.0, 1.0));
    let display = tetrahedral(lut, at);
    // The LUT's output is power-2.4 encoded (Rec.1886); the display is sRGB.
    display.map(|x| srgb_encode(x.max(0.0).powf(2.4) as f32))
}

/// Interpolate the `LUT_SIDE`³ table (red fastest) at `at` in 0 ..= 1, as
/// OpenColorIO's tetrahedral interpolation does.
fn tetrahedral(lut: &[[f64; 3]], at: [f64; 3]) -> [f64; 3] {
    let n = LUT_SIDE - 1;
    let scaled = at.map(|x| x * n as f64);
    let base = scaled.map(|x| (x.floor() as usize).min(n - 1));
    let [fr, fg, fb] = [0, 1, 2].map(|a| scaled[a] - base[a] as f64);
    let node = |dr: usize, dg: usize, db: usize| {
        DVec3::from(lut[((base[2] + db) * LUT_SIDE + base[1] + dg) * LUT_SIDE + base[0] + dr])
    };
    let (c000, c111) = (node(0, 0, 0), node(1, 1, 1));
    let v = if fr > fg {
        if fg > fb {
            (1.0 - fr) * c000 + (fr - fg) * node(1, 0, 0) + (fg - fb) * node(1, 1, 0) + fb * c111
        } else if fr > fb {
            (1.0 - fr) * c000 + (fr - fb) * node(1, 0, 0) + (fb - fg) * node(1, 0, 1) + fg * c111
        } else {
            (1.0 - fb) * c000 + (fb - fr) * node(0, 0, 1) + (fr - fg) * node(1, 0, 1) + fg * c111
        }
    } else if fb > fg {
        (1.0 - fb) * c000 + (fb - fg) * node(0, 0, 1) + (fg - fr) * node(0, 1, 1) + fr * c111
    } else if fb > fr {
        (1.0 - fg) * c000 + (fg - fb) * node(0, 1, 0) + (fb - fr) * node(0, 1, 1) + fr * c111
    } else {
        (1.0 - fg) * c000 + (fg - fr) * node(0, 1, 0) + (fr - fb) * node(1, 1, 0) + fb * c111
    };
    v.to_array()
}

/// The AgX LUT, computed on first use (about 0.1 s on two cores).
fn agx_lut() -> &'static [[f64; 3]] {
    static LUT: OnceLock<Vec<[f64; 3]>> = OnceLock::new();
    LUT.get_or_init(|| {
        use rayon::prelude::*;
        let (lo, hi) = LG2_RANGE;
        (0..LUT_SIDE.pow(3))
            .into_par_iter()
            .map(|i| {
                let code = [i % LUT_SIDE, i / LUT_SIDE % LUT_SIDE, i / (LUT_SIDE * LUT_SIDE)]
                    .map(|k| k as f64 / (LUT_SIDE - 1) as f64);
                let e_gamut = DVec3::from(code.map(|x| (lo + x * (hi - lo)).exp2()));
                agx_formation(e_gamut)
                    .to_array()
                    .map(|x| if x.is_finite() { x } else { 0.0 })
            })
            .collect()
    })
}

// The colour spaces' matrices as the LUT generator gives them (D65 white).
fn e_gamut_to_xyz() -> DMat3 {
    rows([
        [0.7053968501, 0.1640413283, 0.08101774865],
        [0.2801307241, 0.8202066415, -0.1003373656],
        [-0.1037815116, -0.07290725703, 1.265746519],
    ])
}
fn rec2020_to_xyz() -> DMat3 {
    rows([
        [0.636953506785074, 0.1446191846692331, 0.1688558539228734],
        [0.262698338956556, 0.6780087657728165, 0.0592928952706273],
        [0.0, 0.0280731358475570, 1.0608272349505707],
    ])
}
fn xyz_to_rec709() -> DMat3 {
    rows([
        [3.2410032329763587, -1.5373989694887855, -0.4986158819963629],
        [-0.9692242522025164, 1.875929983695176, 0.04155422634008472],
        [0.05563941985197547, -0.20401120612390994, 1.0571489771875333],
    ])
}
fn rec709_to_e_gamut() -> DMat3 {
    e_gamut_to_xyz().inverse() * xyz_to_rec709().inverse()
}
/// The inset (rotate [3, −1, −2], inset [0.4, 0.22, 0.13]) and the inverse
/// of the outset (rotate 0, inset [0.4, 0.22, 0.04]) of Troy Sobotka's
/// SB2383 generator, in Rec.2020.
fn inset() -> DMat3 {
    rows([
        [0.856627153315983, 0.0951212405381588, 0.0482516061458583],
        [0.137318972929847, 0.761241990602591, 0.101439036467562],
        [0.11189821299995, 0.0767994186031903, 0.811302368396859],
    ])
}
fn outset() -> DMat3 {
    rows([
        [0.899796955911611, 0.0871996192028351, 0.013003424885555],
        [0.11142098895748, 0.875575586156966, 0.0130034248855548],
        [0.11142098895748, 0.0871996192028349, 0.801379391839686],
    ])
    .inverse()
}
fn rows(r: [[f64; 3]; 3]) -> DMat3 {
    DMat3::from_cols_array_2d(&r).transpose()
}

/// Rec.2020 luminance weights of the guard rails: the generator's, from
/// CIE 2015 observers (the Rec.2020 rail's older ones, the Rec.709 rail's
/// newer ones, as in the LUT Blender ships).
const LUMA_2020_RAIL: [f64; 3] = [0.2658180370250449, 0.59846986045365, 0.1357121025213052];
const LUMA_709_RAIL: [f64; 3] = [0.2589235355689848, 0.6104985346066525, 0.13057792982436284];

/// The LUT's value for linear E-Gamut `e`: display Rec.709, power-2.4
/// encoded, clipped to 0 ..= 1.
fn agx_formation(e: DVec3) -> DVec3 {
    let rec2020 = rec2020_to_xyz().inverse() * e_gamut_to_xyz() * e;
    let formed = agx_base_rec2020(rec2020);
    let rec709 = xyz_to_rec709() * rec2020_to_xyz() * formed;
    let railed = lower_rail_709(rec709);
    railed.max(DVec3::ZERO).powf(1.0 / 2.4).clamp(DVec3::ZERO, DVec3::ONE)
}

/// The AgX image formation in Rec.2020 (linear in, linear out).
fn agx_base_rec2020(c: DVec3) -> DVec3 {
    const MID_GREY: f64 = 0.18;
    const LOG2_MIN: f64 = -10.0;
    const LOG2_MAX: f64 = 6.5;
    const HUE_SHIFT_KEPT: f64 = 0.4;
    let c = inset() * lower_rail_2020(c);
    let hue_before = rgb_to_hsv(c)[0];
    let log = ((c / MID_GREY).to_array()).map(|x| (x.log2() - LOG2_MIN) / (LOG2_MAX - LOG2_MIN));
    let curve = log.map(sigmoid).map(|y| y.max(0.0).powf(2.4));
    let [h, s, v] = rgb_to_hsv(DVec3::from(curve));
    let hue = hue_before + HUE_SHIFT_KEPT * (h - hue_before);
    outset() * hsv_to_rgb([hue, s, v])
}

/// Jed Smith's tunable sigmoid as the AgX generator sets it: no linear
/// section, pivot (10/16.5, 0.18^(1/2.4)), slope 2.4, toe and shoulder
/// powers 1.5, through (0, 0) and (1, 1).
fn sigmoid(x: f64) -> f64 {
    const SLOPE: f64 = 2.4;
    const POWER: f64 = 1.5;
    let (px, py) = (10.0 / 16.5, 0.18f64.powf(1.0 / 2.4));
    // The scale that takes the curve from the pivot through (limit_x, limit_y).
    let scale = |limit_x: f64, limit_y: f64, tx: f64, ty: f64| {
        let a = (SLOPE * (limit_x - tx)).powf(-POWER);
        let b = (SLOPE * (limit_x - tx) / (limit_y - ty)).powf(POWER) - 1.0;
        (a * b).powf(-1.0 / POWER)
    };
    let s = if x < px {
        -scale(1.0, 1.0, 1.0 - px, 1.0 - py)
    } else if x > px {
        scale(1.0, 1.0, px, py)
    } else {
        return py;
    };
    let t = SLOPE * (x - px) / s;
    s * (t / (1.0 + t.powf(POWER)).powf(1.0 / POWER)) + py
}

/// The Rec.2020 lower guard rail: a colour with a negative component is
/// offset to none and scaled back to its luminance (compensated for the
/// opponent colour's); nothing else changes.
fn lower_rail_2020(rgb: DVec3) -> DVec3 {
    let luma = |c: DVec3| c.dot(DVec3::from(LUMA_2020_RAIL));
    let compensated = |c: DVec3| {
        let inverse = DVec3::splat(c.max_element()) - c;
        inverse.max_element() - luma(inverse) + luma(c)
    };
    let wanted = compensated(rgb);
    let offset = rgb + DVec3::splat((-rgb.min_element()).max(0.0));
    let got = compensated(offset);
    if got > wanted { offset * (wanted / got) } else { offset }
}

/// The Rec.709 lower guard rail of the sRGB LUT: as the Rec.2020 one, with
/// luminance taken in Rec.2020 and the opponent compensation faded out as
/// luminance^0.08 grows.
fn lower_rail_709(rgb: DVec3) -> DVec3 {
    let to_2020 = rec2020_to_xyz().inverse() * xyz_to_rec709().inverse();
    let luma = |c: DVec3| (to_2020 * c).dot(DVec3::from(LUMA_709_RAIL));
    let blended = |c: DVec3| {
        let y = luma(c);
        let inverse = DVec3::splat(c.max_element()) - c;
        let compensated = inverse.max_element() - luma(inverse) + y;
        let fade = if y > 0.0 { y.powf(0.08).clamp(0.0, 1.0) } else { 0.0 };
        compensated + fade * (y - compensated)
    };
    let wanted = blended(rgb);
    let offset = rgb + DVec3::splat((-rgb.min_element()).max(0.0));
    let got = blended(offset);
    if got > wanted {
        offset * (wanted / got.max(1e-100))
    } else {
        offset
    }
}

/// Hexcone HSV, hue in 0 .. 1 (as Python's `colorsys`).
fn rgb_to_hsv(c: DVec3) -> [f64; 3] {
    let (max, min) = (c.max_element(), c.min_element());
    if max == min {
        return [0.0, 0.0, max];
    }
    let s = (max - min) / max;
    let [rc, gc, bc] = [c.x, c.y, c.z].map(|x| (max - x) / (max - min));
    let h = if c.x == max {
        bc - gc
    } else if c.y == max {
        2.0 + rc - bc
    } else {
        4.0 + gc - rc
    };
    [(h / 6.0).rem_euclid(1.0), s, max]
}

fn hsv_to_rgb([h, s, v]: [f64; 3]) -> DVec3 {
    if s == 0.0 {
        return DVec3::splat(v);
    }
    let i = (h * 6.0).floor();
    let f = h * 6.0 - i;
    let (p, q, t) = (v * (1.0 - s), v * (1.0 - s * f), v * (1.0 - s * (1.0 - f)));
    match (i as i64).rem_euclid(6) {
        0 => DVec3::new(v, t, p),
        1 => DVec3::new(q, v, p),
        2 => DVec3::new(p, v, t),
        3 => DVec3::new(p, q, v),
        4 => DVec3::new(t, p, v),
        _ => DVec3::new(v, p, q),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The steps reproduce the formula: at and just below every step, and
    /// on a sweep of a million values over 0 ..= 1 and past it (every 1024th
    /// float below 1: the formula is non-decreasing there).
    #[test]
    fn srgb8_is_its_formula() {
        for &step in srgb8_steps() {
            let below = f32::from_bits(step.to_bits() - 1);
            assert_eq!(srgb8(step), srgb8_formula(step), "{step}");
            assert_eq!(srgb8(below), srgb8_formula(below), "{below}");
            assert_eq!(srgb8_formula(below) + 1, srgb8_formula(step), "{step}");
        }
        for bits in (0..=1.0f32.to_bits() + (1 << 20)).step_by(1024) {
            let x = f32::from_bits(bits);
            assert_eq!(srgb8(x), srgb8_formula(x), "{x}");
        }
        for x in [f32::NAN, -1.0, -0.0, f32::INFINITY, f32::NEG_INFINITY] {
            assert_eq!(srgb8(x), srgb8_formula(x), "{x}");
        }
    }

    #[test]
    fn srgb_endpoints_and_midpoint() {
        assert_eq!(srgb8(0.0), 0);
        assert_eq!(srgb8(1.0), 255);
        assert_eq!(srgb8(2.0), 255);
        assert_eq!(srgb8(0.214_041_14), 128); // linear 0.21404 is sRGB 0.5
    }

    /// Blender 5.0's AgX (OpenColorIO 2.6 with the config bpy 5.0.1 ships,
    /// `DisplayViewTransform("Linear Rec.709", "sRGB", "AgX")`), ×255.
    #[test]
    fn agx_matches_blender() {
        let cases: [([f32; 3], [f64; 3]); 13] = [
            ([0.0, 0.0, 0.0], [0.0000, 0.0000, 0.0000]),
            ([0.18, 0.18, 0.18], [117.6367, 117.6362, 117.6454]),
            ([1.0, 1.0, 1.0], [196.5944, 196.5942, 196.5998]),
            ([4.0, 4.0, 4.0], [232.9860, 232.9859, 232.9893]),
            ([16.0, 16.0, 16.0], [254.6299, 254.6299, 254.6301]),
            ([0.35, 0.33, 0.3], [152.7553, 149.7058, 145.4684]),
            ([0.8, 0.1, 0.1], [201.3134, 102.2897, 95.7459]),
            ([0.05, 0.3, 0.9], [94.8190, 149.5039, 199.4063]),
            ([2.0, 1.5, 0.2], [220.2680, 205.4286, 161.7281]),
            ([0.0013, 0.158, 0.115], [7.7486, 107.6255, 94.3242]),
            ([0.6, 0.7, 0.9], [177.8692, 184.5099, 193.1017]),
            ([0.02, 0.01, 0.005], [30.9206, 18.0684, 8.3971]),
            ([100.0, 0.0, 0.0], [255.0044, 245.8154, 242.3281]),
        ];
        for (linear, blender) in cases {
            let got = ViewTransform::Agx.encode(linear).map(|x| f64::from(x) * 255.0);
            for c in 0..3 {
                assert!(
                    (got[c] - blender[c]).abs() < AGX_TOLERANCE_255,
                    "{linear:?}: {got:?} vs Blender's {blender:?}"
                );
            }
        }
    }

    /// The transform's deviation from Blender's allowed in the test, in
    /// 8-bit steps: the LUT flyby computes differs from Blender's file by
    /// up to 1.7e-3 (in power-2.4 code values) near the guard rails.
    const AGX_TOLERANCE_255: f64 = 0.5;

    #[test]
    fn agx_is_monotonic_in_grey_and_rolls_off_highlights() {
        let grey = |x: f32| ViewTransform::Agx.encode([x; 3])[0];
        let mut last = -1.0;
        for k in -40..=40 {
            let y = grey(0.18 * 2f32.powf(k as f32 / 4.0));
            assert!(y >= last, "not monotonic at 2^{}", k as f32 / 4.0);
            last = y;
        }
        // Standard clips 1, 2 and 4 to white; AgX keeps them apart.
        assert!(grey(1.0) < grey(2.0) && grey(2.0) < grey(4.0) && grey(4.0) < 1.0);
        assert_eq!(
            ViewTransform::Agx.encode([f32::NAN, 0.0, 0.0]),
            ViewTransform::Agx.encode([0.0; 3])
        );
    }
}
