//! The coarse stage: log-polar correlation of windowed magnitude spectra
//! (Reddy & Chatterji 1996).
//!
//! The magnitude of an image's Fourier transform does not change when the
//! image shifts, and turns with the image. Resampled on a log-polar grid, a
//! turn becomes a shift along the angle axis, which phase correlation finds
//! to a fraction of a bin (the correlation is band-limited, so it is
//! evaluated exactly between bins). Every frame's central square is
//! resampled to [`WORK`]² grey levels, whatever its size, and windowed (a
//! round Hann window) so that its borders do not dominate the spectrum.
//! Spectra repeat every 180°, so turns are reported in (−90°, 90°].
//!
//! This stage only has to land inside the fine stage's reach
//! ([`super::align`]), which a few tenths of a degree does by far.

use super::GrayFrame;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

/// Side of the square every frame's centre is resampled to: one size, so
/// that the spectrum's layout never depends on the frame's.
pub const WORK: usize = 256;
/// Angle bins over 180°: 0.35° each, refined to a fraction by the peak fit.
const ANGLES: usize = 512;
/// Log-radius bins.
const RADII: usize = 64;
/// The radii of the spectrum used, as fractions of the square's side. Near
/// the centre the frequency grid is too coarse to turn smoothly; above the
/// highest the pixel grid's aliasing dominates.
const R_MIN: f64 = 0.09375;
const R_MAX: f64 = 0.45;

/// A frame's log-polar magnitude spectrum, ready for correlation.
pub struct Signature {
    /// The 2-D FFT of the windowed log-polar spectrum (`ANGLES × RADII`).
    fft: Vec<Complex<f32>>,
}

/// The central square of a frame, resampled to [`WORK`]².
fn central_square(frame: &GrayFrame) -> Vec<f32> {
    let side = frame.width.min(frame.height) as u32;
    let img = image::ImageBuffer::<image::Luma<f32>, _>::from_raw(
        frame.width as u32,
        frame.height as u32,
        frame.pixels.clone(),
    )
    .expect("GrayFrame holds width × height pixels");
    let x0 = (frame.width as u32 - side) / 2;
    let y0 = (frame.height as u32 - side) / 2;
    let crop = image::imageops::crop_imm(&img, x0, y0, side, side).to_image();
    image::imageops::resize(&crop, WORK as u32, WORK as u32, image::imageops::FilterType::Triangle).into_raw()
}

fn hann(i: usize, n: usize) -> f32 {
    let x = (i as f64 + 0.5) / n as f64;
    (0.5 - 0.5 * (std::f64::consts::TAU * x).cos()) as f32
}

/// A round Hann window over the square: unlike a separable one, its own
/// spectrum is the same in every direction, so it leaves no fixed pattern
/// that would pull the estimate towards zero rotation.
fn radial_window(i: usize, side: usize) -> f32 {
    let mid = (side as f64 - 1.0) / 2.0;
    let (x, y) = ((i % side) as f64 - mid, (i / side) as f64 - mid);
    let r = (x * x + y * y).sqrt() / (side as f64 / 2.0);
    if r >= 1.0 {
        0.0
    } else {
        (0.5 + 0.5 * (std::f64::consts::PI * r).cos()) as f32
    }
}

/// In-place 2-D FFT of a row-major `rows × cols` array.
fn fft2(data: &mut [Complex<f32>], rows: usize, cols: usize, inverse: bool) {
    let mut planner = FftPlanner::new();
    let (row_fft, col_fft) = if inverse {
        (planner.plan_fft_inverse(cols), planner.plan_fft_inverse(rows))
    } else {
        (planner.plan_fft_forward(cols), planner.plan_fft_forward(rows))
    };
    row_fft.process(data);
    let mut column = vec![Complex::default(); rows];
    for c in 0..cols {
        for r in 0..rows {
            column[r] = data[r * cols + c];
        }
        col_fft.process(&mut column);
        for r in 0..rows {
            data[r * cols + c] = column[r];
        }
    }
}

impl Signature {
    /// The signature of a frame.
    pub fn new(frame: &GrayFrame) -> Signature {
        let (side, px) = (WORK, central_square(frame));
        let mean = px.iter().sum::<f32>() / px.len() as f32;
        let mut spectrum: Vec<Complex<f32>> = (0..side * side)
            .map(|i| Complex::new((px[i] - mean) * radial_window(i, side), 0.0))
            .collect();
        fft2(&mut spectrum, side, side, false);
        // log(1 + |F|) at the signed frequency (u, v).
        let magnitude = |u: isize, v: isize| {
            let (r, c) = (
                v.rem_euclid(side as isize) as usize,
                u.rem_euclid(side as isize) as usize,
            );
            spectrum[r * side + c].norm().ln_1p()
        };
        let bilinear = |x: f64, y: f64| {
            let (x0, y0) = (x.floor(), y.floor());
            let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
            let (x0, y0) = (x0 as isize, y0 as isize);
            let m = |dx, dy| magnitude(x0 + dx, y0 + dy);
            (m(0, 0) * (1.0 - fx) + m(1, 0) * fx) * (1.0 - fy) + (m(0, 1) * (1.0 - fx) + m(1, 1) * fx) * fy
        };
        let (r_min, r_max) = (R_MIN * side as f64, R_MAX * side as f64);
        let growth = (r_max / r_min).ln() / (RADII - 1) as f64;
        let mut polar = vec![Complex::default(); ANGLES * RADII];
        for a in 0..ANGLES {
            // Image rows grow downwards, so growing angles turn clockwise on screen.
            let theta = std::f64::consts::PI * a as f64 / ANGLES as f64;
            let (s, c) = theta.sin_cos();
            for r in 0..RADII {
                let rho = r_min * (growth * r as f64).exp();
                let value = bilinear(rho * c, rho * s);
                polar[a * RADII + r] = Complex::new(value * hann(r, RADII), 0.0);
            }
        }
        fft2(&mut polar, ANGLES, RADII, false);
        Signature { fft: polar }
    }

    /// The rotation from this frame to `next`, degrees in (−90, 90].
    pub fn rotation_to(&self, next: &Signature) -> f64 {
        // The cross-correlation at zero log-radius shift as a function of
        // the angle shift s has the spectrum G[k] = Σ over radial
        // frequencies of B·Ā; it is band-limited, so it is evaluated
        // exactly at fractional shifts: first at every bin, then refined.
        let g: Vec<Complex<f64>> = (0..ANGLES)
            .map(|ka| {
                (0..RADII)
                    .map(|kr| {
                        let i = ka * RADII + kr;
                        let c = next.fft[i] * self.fft[i].conj();
                        Complex::new(c.re as f64, c.im as f64)
                    })
                    .sum()
            })
            .collect();
        let correlation = |shift: f64| -> f64 {
            g.iter()
                .enumerate()
                .map(|(k, c)| {
                    // Signed frequency, so that the interpolant is the
                    // band-limited one.
                    let f = if k > ANGLES / 2 {
                        k as f64 - ANGLES as f64
                    } else {
                        k as f64
                    };
                    let (s, co) = (std::f64::consts::TAU * f * shift / ANGLES as f64).sin_cos();
                    c.re * co - c.im * s
                })
                .sum()
        };
        let mut profile = g.clone();
        FftPlanner::new().plan_fft_inverse(ANGLES).process(&mut profile);
        let peak = (0..ANGLES).fold(0, |b, i| if profile[i].re > profile[b].re { i } else { b }) as f64;
        let peak = if peak > ANGLES as f64 / 2.0 {
            peak - ANGLES as f64
        } else {
            peak
        };
        let (shift, _) = crate::math::golden_section_min(&|s| -correlation(s), peak - 1.0, peak + 1.0, 1e-6);
        shift * 180.0 / ANGLES as f64
    }
}
