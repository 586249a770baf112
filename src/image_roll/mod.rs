//! The camera's turn between two frames, from the images alone.
//!
//! - [`direct`] aligns two frames that carry depth through a rigid camera
//!   motion, pixel by pixel: parallax is motion, not turn; and
//!   [`horizon`] finds the ground in a frame's depth, whose normal gives
//!   the horizon's tilt.
//! - [`spectrum`] and [`align`] find the whole picture's turn about the
//!   image centre (log-polar correlation of magnitude spectra, Reddy &
//!   Chatterji 1996; then Gauss–Newton over turn, shift, gain and offset,
//!   Lucas & Kanade 1981): precise, since every pixel counts, and the
//!   camera's own turn when the camera only turns.
//! - [`track`] follows corners from one frame to the next, and [`motion`]
//!   fits a moving camera to them (five-point essential matrix in RANSAC,
//!   then Gauss–Newton on the Sampson distances), in which parallax is not
//!   turn.
//!   With the frames beside the pair, [`bundle`] adjusts all their
//!   cameras at once, where each point's depth is fixed by the wider
//!   baseline and its whole track counts.
//! - [`Prepared::camera_turn_to`] takes the depth's answer where both
//!   frames have depth, else picks by whether the tracks show parallax,
//!   and gives each turn a 95 % interval from its fit.
//!
//! The sign follows [`crate::roll`]: positive when the image content turns
//! clockwise on screen, as it does when the camera rolls right-handed about
//! its +Z.

pub mod align;
pub mod bundle;
pub mod direct;
pub mod horizon;
pub mod motion;
pub mod spectrum;
pub mod track;

use std::path::Path;

/// Frames whose shorter side is smaller than this are refused. On renders
/// turned by 0.05°–10°, with shifts and brightness changes, the worst error
/// was 0.009° at 640×360, 0.047° at 114×64, 0.059° at 85×48 and 0.16° at
/// 57×32 (tests/image_roll.rs prints the table): 64 keeps the promised 0.1°
/// with a margin.
pub const MIN_SIDE: u32 = 64;

/// Why a frame cannot be measured.
#[derive(Debug, thiserror::Error)]
pub enum ImageRollError {
    /// The decoder's message (its source chain repeats it, so only the message is kept).
    #[error("cannot read the image: {0}")]
    Unreadable(String),
    /// A frame too small to measure.
    #[error("{width}×{height} px is too small to measure a turn: the shorter side must be at least {MIN_SIDE} px")]
    TooSmall {
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
    },
}

/// A grey frame, row-major, top row first, values about 0 ..= 1 (sRGB-encoded).
#[derive(Clone, Debug)]
pub struct GrayFrame {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width × height` values.
    pub pixels: Vec<f32>,
    /// The frame's depth, where it carries one (an EXR frame's `depth.Z`,
    /// or a depth PNG beside it).
    pub depth: Option<direct::DepthMap>,
}

impl GrayFrame {
    /// The grey levels of an image: luma of the sRGB-encoded colour. Float
    /// images (EXR) hold linear light and are encoded first, so that a frame
    /// reads the same from its PNG and from its EXR.
    pub fn from_image(img: &image::DynamicImage) -> GrayFrame {
        let linear = matches!(
            img,
            image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_)
        );
        let rgb = img.to_rgb32f();
        let encode = |v: f32| if linear { crate::output::srgb_encode(v) } else { v };
        GrayFrame {
            width: rgb.width() as usize,
            height: rgb.height() as usize,
            pixels: rgb
                .pixels()
                .map(|p| 0.2126 * encode(p[0]) + 0.7152 * encode(p[1]) + 0.0722 * encode(p[2]))
                .collect(),
            depth: None,
        }
    }

    /// Read a PNG or EXR frame (any format the `image` crate decodes).
    ///
    /// A PNG frame's depth is read from the depth PNG that flyby's dataset
    /// passes write beside it ([`crate::output::dataset`]), where there is
    /// one of the frame's size.
    pub fn load(file: &Path) -> Result<GrayFrame, ImageRollError> {
        let bytes = std::fs::read(file).map_err(|e| ImageRollError::Unreadable(e.to_string()))?;
        let mut frame = GrayFrame::decode(&bytes, image::ImageFormat::from_path(file).ok())?;
        if frame.depth.is_none()
            && let (Some(dir), Some(name)) = (file.parent(), file.file_name().and_then(|n| n.to_str()))
        {
            let beside = dir
                .join(crate::output::dataset::DEPTH_DIR)
                .join(crate::output::dataset::pass_file_name(name));
            frame.depth = std::fs::File::open(beside)
                .ok()
                .and_then(|f| crate::output::dataset::read_depth_png(std::io::BufReader::new(f)))
                .filter(|(w, h, _)| (*w, *h) == (frame.width, frame.height))
                .map(|(width, height, depth)| direct::DepthMap { width, height, depth });
        }
        Ok(frame)
    }

    /// Decode a frame's bytes, in `format` (else the one its first bytes
    /// say), within the `image` crate's default memory limits, so that a
    /// header claiming a huge image is refused (an EXR's blocks too, which
    /// its decoder allocates before those limits apply).
    pub fn decode(bytes: &[u8], format: Option<image::ImageFormat>) -> Result<GrayFrame, ImageRollError> {
        let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes));
        match format {
            Some(f) => reader.set_format(f),
            None => {
                reader = reader
                    .with_guessed_format()
                    .map_err(|e| ImageRollError::Unreadable(e.to_string()))?
            }
        }
        if reader.format() == Some(image::ImageFormat::OpenExr) {
            crate::output::exr_frame::check_header(std::io::Cursor::new(bytes))
                .map_err(|e| ImageRollError::Unreadable(e.to_string()))?;
        }
        let exr = reader.format() == Some(image::ImageFormat::OpenExr);
        let img = reader.decode().map_err(|e| ImageRollError::Unreadable(e.to_string()))?;
        let mut frame = GrayFrame::from_image(&img);
        if exr {
            frame.depth = exr_depth(bytes).filter(|d| (d.width, d.height) == (frame.width, frame.height));
        }
        Ok(frame)
    }
}

/// The name of the depth channel of flyby's EXR frames.
const EXR_DEPTH_CHANNEL: &str = "depth.Z";

/// An EXR frame's depth channel, `None` where it has none. Read after the
/// `image` crate decoded the file, so its blocks are known to be sound.
fn exr_depth(bytes: &[u8]) -> Option<direct::DepthMap> {
    use exr::prelude::*;
    // That one channel only: a frame's 19 would take 76 bytes a pixel.
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .specific_channels()
        .required(EXR_DEPTH_CHANNEL)
        .collect_pixels(
            |size: Vec2<usize>, _| (size.x(), vec![f32::INFINITY; size.area()]),
            |(width, depth): &mut (usize, Vec<f32>), at: Vec2<usize>, (z,): (f32,)| depth[at.y() * *width + at.x()] = z,
        )
        .first_valid_layer()
        .all_attributes()
        .non_parallel()
        .from_buffered(std::io::Cursor::new(bytes))
        .ok()?;
    let size = image.layer_data.size;
    Some(direct::DepthMap {
        width: size.x(),
        height: size.y(),
        depth: image.layer_data.channel_data.pixels.1,
    })
}

/// A frame made ready for comparison: its spectrum signature, its
/// alignment pyramid, its tracker image and its depth where it has one.
pub struct Prepared {
    /// The frame's own size (the alignment may work on a reduced copy).
    size: (usize, usize),
    coarse: spectrum::Signature,
    fine: align::Pyramid,
    tracker: track::TrackImage,
    /// The frame's depth, where it carries one.
    depth: Option<direct::FrameDepth>,
}

/// The camera's turn between two frames as the images tell it.
#[derive(Clone, Copy, Debug)]
pub struct TurnEstimate {
    /// The spin about the view axis, degrees (sign as in [`crate::roll`]).
    pub spin_deg: f64,
    /// Half the width of its 95 % interval, degrees.
    pub uncertainty_deg: f64,
    /// The second camera's orientation in the first one's axes (flyby's
    /// camera axes).
    pub rotation: glam::DQuat,
    /// How it was measured.
    pub method: SpinMethod,
    /// The point tracks followed (for [`SpinMethod::Camera`], those the fit
    /// kept; with depth, the pixels that took part).
    pub points: usize,
}

/// How a frame's spin was measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpinMethod {
    /// From the frames and their depth by direct alignment of a rigid
    /// camera motion ([`direct`]): every pixel counts, parallax is not turn.
    Depth,
    /// From point tracks by the two-view geometry of a moving camera
    /// ([`motion`]): parallax is not counted as turn.
    Camera,
    /// From the whole frames' alignment ([`align`]): exact for a camera
    /// that only turns, which is what the tracks showed.
    Picture,
    /// The whole frames' turn where the point tracks were too few to show
    /// whether the camera moved, or to measure its turn apart from the
    /// parallax they show: parallax may be part of it, so no verdict can
    /// rest on it alone.
    PictureUnchecked,
}

/// Tracks show parallax when a pure turn of the camera leaves them further
/// than this (pixels, median) from where they went, and more than
/// [`PARALLAX_RATIO`] times further than the moving camera's fit does.
/// Tracks on 16-sample renders scatter by about a tenth of a pixel.
const PARALLAX_TOL_PX: f64 = 0.1;
/// Without parallax the two fits differ by the noise's share along the
/// epipolar lines: a median distance in 2D is about 1.8 times one in 1D.
const PARALLAX_RATIO: f64 = 3.0;

/// The frames beside a pair, with which the camera's turn between them
/// is measured over all of them at once ([`bundle`]).
#[derive(Clone, Copy, Default)]
pub struct Beside<'a> {
    /// Frames before the pair's first, in time order.
    pub before: &'a [&'a Prepared],
    /// Frames after the pair's second, in time order.
    pub after: &'a [&'a Prepared],
}

impl Beside<'_> {
    /// The frame furthest from the pair.
    fn farthest(&self) -> Option<&Prepared> {
        if self.before.len() > self.after.len() {
            self.before.first().copied()
        } else {
            self.after.last().copied()
        }
    }
}

/// How many frames on each side of a pair take part in its adjustment.
/// A longer window sees each point from further apart, which fixes its
/// depth, and with it the camera's turn apart from its travel. On the
/// dragon's PNG fly-by (spin error, rms a frame), with equal weights: one
/// frame 0.088°, three 0.051°; with the tracks' weights, three 0.029° and
/// five 0.028° at twice three's time.
pub const BUNDLE_REACH: usize = 3;

/// A point takes part in the frames' adjustment where tracking it back
/// lands within this of its start (pixels): tighter than the pairs' test,
/// since the adjustment weighs every track's whole error.
const BUNDLE_ROUND_TRIP_PX: f64 = 0.1;

/// Corners for the frames' adjustment must have at least this share of
/// the strongest corner's response: the weakest, on a render's noisy
/// shading, track to a few tenths of a pixel. Each point is weighed by its
/// own precision, so the bar only drops what carries nearly nothing (on the
/// dragon's fly-by 0.001 measured better than 0.005).
const BUNDLE_CORNER_QUALITY: f32 = 0.001;

/// The 95 % interval's half-width in standard deviations of the fit, for
/// spins from frames with depth: the normal quantile 1.96 times a factor
/// for what the fit's noise estimate misses. Calibrated on fly-bys of the
/// bundled scenes and of a mesh of the tests' own, as EXR at 640×360
/// against their poses (`cargo test --release --test it
/// image_spins_against_poses -- --ignored`), rendered clean (the default
/// estimator) and grainy (`FLYBY_TABLE_ESTIMATOR=brute-force`): it covers
/// 98–100 % of each clean fly-by's frames and 93–98 % of each grainy one's.
pub const DEPTH_INTERVAL_SIGMAS: f64 = 1.96 * 2.0;

/// The 95 % interval's half-width in standard deviations of the fit, for
/// spins from point tracks over the frames beside a pair: calibrated on
/// the same fly-bys as PNG (163 such frames; the last run found that
/// ×1.004 would cover 95 %).
pub const BUNDLE_INTERVAL_SIGMAS: f64 = 1.96 * 5.1;

/// The 95 % interval's half-width in standard deviations of the fit, for
/// spins from point tracks: the normal quantile 1.96 times a factor for
/// what the fit's own residuals do not show (tracks of neighbouring corners
/// share pixels, the object's outline moves over it). Calibrated on the
/// bundled scenes' fly-bys at 640×360 against their poses
/// (`cargo test --release --test it image_spins_against_poses --
/// --ignored`): 95 % of those frames' errors are within it.
pub const INTERVAL_SIGMAS: f64 = 1.96 * 6.8;
/// The same for the whole-frame alignment's turn, calibrated on the
/// planted-turn set (`cargo test --release --test it
/// planted_turns_full_table -- --ignored`, which prints the factor that
/// would cover 95 %). Below 1: the set's resampled turns, whose two frames
/// share one pattern of noise, leave residuals that the sandwich counts
/// but that do not move the turn.
pub const PICTURE_INTERVAL_SIGMAS: f64 = 1.96 * 0.9;
/// The interval is never narrower than this, degrees: the resolution of
/// the tracker's sub-pixel positions.
pub const MIN_UNCERTAINTY_DEG: f64 = 0.0005;
/// With depth and no parallax, the picture's turn answers only within this
/// many of its and the depth fit's 95 % intervals (in quadrature) of the
/// depth fit's: the same margin as the depth fit's own test of whether a
/// translation moves the turn, which leaves the planted rolls alone and
/// catches a small, grainy fly-by's picture pulled by parallax.
const PICTURE_DEPTH_INTERVALS: f64 = 2.0;

impl Prepared {
    /// Prepare a frame; refused when it is smaller than [`MIN_SIDE`].
    pub fn new(frame: &GrayFrame) -> Result<Prepared, ImageRollError> {
        if frame.width.min(frame.height) < MIN_SIDE as usize {
            return Err(ImageRollError::TooSmall {
                width: frame.width as u32,
                height: frame.height as u32,
            });
        }
        let fine = align::Pyramid::new(frame);
        let (w, h, pixels) = fine.finest();
        let tracker = track::TrackImage::new(w, h, pixels.to_vec()).ok_or(ImageRollError::TooSmall {
            width: frame.width as u32,
            height: frame.height as u32,
        })?;
        let depth = frame.depth.clone().and_then(|d| direct::FrameDepth::new(&fine, d));
        Ok(Prepared {
            size: (frame.width, frame.height),
            coarse: spectrum::Signature::new(frame),
            fine,
            tracker,
            depth,
        })
    }

    /// The frame's size in pixels.
    pub fn size(&self) -> (usize, usize) {
        self.size
    }

    /// The horizon's tilt (radians, as [`crate::roll::tilt`]) of a frame
    /// with depth from the ground plane it shows ([`horizon`]), for a camera
    /// of vertical field of view `fov_y` (radians); `None` without depth or
    /// without a ground.
    pub fn horizon_tilt(&self, fov_y: f64) -> Option<f64> {
        let d = &self.depth.as_ref()?.map;
        horizon::ground_up(d, &motion::Pinhole::from_fov_y(fov_y, d.width, d.height)).and_then(horizon::tilt)
    }

    /// The turn of the picture from this frame to `next` about the image
    /// centre, degrees, in (−90, 90]; `None` when the frames have too little
    /// detail in common to measure one. Both frames must have the same size.
    /// On a moving camera this includes parallax; [`Prepared::camera_turn_to`]
    /// measures the camera.
    pub fn rotation_to(&self, next: &Prepared) -> Option<f64> {
        self.picture_motion(next).map(|m| m.turn.to_degrees())
    }

    fn picture_motion(&self, next: &Prepared) -> Option<align::Motion> {
        align::refine(&self.fine, &next.fine, self.picture_start(next))
    }

    /// The spectra's first estimate of the picture's turn, radians.
    fn picture_start(&self, next: &Prepared) -> f64 {
        self.coarse.rotation_to(&next.coarse).to_radians()
    }

    /// The camera's turn from this frame to `next`, for a camera of vertical
    /// field of view `fov_y` (radians) with its principal point at the
    /// frame's centre. Both frames must have the same size.
    ///
    /// Where both frames carry depth, the rigid motion aligned through it
    /// ([`SpinMethod::Depth`]), or the whole-frame alignment's turn where
    /// that motion shows no parallax. Otherwise point tracks decide how:
    /// when they move as a turning camera's do
    /// (no parallax), the whole-frame alignment's turn is the camera's
    /// ([`SpinMethod::Picture`]: every pixel counts, so it is the more
    /// precise); with parallax the tracks' two-view geometry gives it
    /// ([`SpinMethod::Camera`]); too few to tell, the picture's turn is
    /// reported as [`SpinMethod::PictureUnchecked`].
    ///
    /// With frames `beside` the pair, a moving camera's turn is measured
    /// over all of them at once ([`bundle`]), which is the more precise.
    pub fn camera_turn_to(
        &self,
        next: &Prepared,
        beside: Beside,
        fov_y: f64,
    ) -> Result<TurnEstimate, motion::MotionError> {
        let start = self.picture_start(next);
        let picture = align::refine(&self.fine, &next.fine, start);
        let (w, h, _) = self.fine.finest();
        // A frame the alignment reduced keeps its own field of view.
        let camera = motion::Pinhole::from_fov_y(fov_y, w, h);
        // The picture's turn as the answer, measured as `method` says.
        let from_picture = |method, points| {
            picture.filter(|m| m.turn_sigma.is_finite()).map(|m| TurnEstimate {
                spin_deg: m.turn.to_degrees(),
                uncertainty_deg: (PICTURE_INTERVAL_SIGMAS * m.turn_sigma.to_degrees()).max(MIN_UNCERTAINTY_DEG),
                rotation: glam::DQuat::from_rotation_z(m.turn),
                method,
                points,
            })
        };
        if let (Some(da), Some(db), Some(m)) = (&self.depth, &next.depth, picture) {
            // The picture's turn and shift as a turn of the camera: a point
            // on the view axis moves by (f ω_y, −f ω_x), one beside it turns by ω_z.
            let f = camera.focal_px;
            let w = glam::DVec3::new(-m.shift[1] / f, m.shift[0] / f, m.turn);
            let start = motion::RigidMotion {
                r: glam::DMat3::from_axis_angle(w.normalize_or(glam::DVec3::Z), w.length()),
                t: glam::DVec3::ZERO,
            };
            if let Some(fit) = direct::align((&self.fine, da), (&next.fine, db), &camera, start) {
                let (spin, sigma) = spin_with_sigma(&fit.motion, &fit.rotation_cov);
                let uncertainty = DEPTH_INTERVAL_SIGMAS * sigma.to_degrees();
                // Without parallax the picture's turn is the camera's, and it
                // counts the outline's pixels, which the depth's edges leave
                // out; but not where the two disagree beyond both intervals.
                if !fit.parallax
                    && let Some(e) = from_picture(SpinMethod::Picture, fit.pixels)
                    && (e.spin_deg - spin.to_degrees()).abs()
                        <= PICTURE_DEPTH_INTERVALS * e.uncertainty_deg.hypot(uncertainty)
                {
                    return Ok(e);
                }
                return Ok(TurnEstimate {
                    spin_deg: spin.to_degrees(),
                    uncertainty_deg: uncertainty.max(MIN_UNCERTAINTY_DEG),
                    rotation: fit.motion.orientation(),
                    method: SpinMethod::Depth,
                    points: fit.pixels,
                });
            }
        }
        // The whole picture's turn and shift put each track's start near its end.
        let guess = picture.unwrap_or_else(|| align::Motion::turn_only(start));
        let pairs = track::track(&self.tracker, &next.tracker, &guess);
        let moving = motion::camera_turn(&pairs, &camera, motion::MIN_POINTS_FOR_PARALLAX);
        // Parallax shows as tracks that a pure turn of the camera cannot
        // explain but a moving camera can (a model choice in the manner of
        // Torr's GRIC, by the residuals' medians).
        let shows_parallax = |pairs: &[([f64; 2], [f64; 2])], moving: &Result<motion::CameraTurn, _>| match moving {
            Ok(t) => motion::rotation_only_median_px(pairs, &camera)
                .map(|turning| turning > PARALLAX_TOL_PX && turning > PARALLAX_RATIO * t.median_residual_px),
            Err(_) => None,
        };
        let mut parallax = shows_parallax(&pairs, &moving);
        // The picture's motion to each frame the tracker has been started
        // from, kept for the adjustment.
        let mut guesses = vec![(next, guess)];
        // A slow camera's parallax may be within the tracks' noise from one
        // frame to the next, yet turn the picture: the farthest frame
        // beside the pair shows it.
        if parallax == Some(false)
            && let Some(far) = beside.farthest()
        {
            let far_guess = self.tracking_guess(far);
            guesses.push((far, far_guess));
            let far_pairs = track::track(&self.tracker, &far.tracker, &far_guess);
            let far_moving = motion::camera_turn(&far_pairs, &camera, motion::MIN_POINTS_FOR_PARALLAX);
            if shows_parallax(&far_pairs, &far_moving) == Some(true) {
                parallax = Some(true);
            }
        }
        let method = if parallax.is_some() {
            SpinMethod::Picture
        } else {
            SpinMethod::PictureUnchecked
        };
        if parallax != Some(true)
            && let Some(e) = from_picture(method, pairs.len())
        {
            return Ok(e);
        }
        let turn = moving?;
        if turn.inliers < motion::MIN_POINTS {
            // Parallax shown, but too few tracks to measure the turn apart from it.
            if let Some(e) = from_picture(SpinMethod::PictureUnchecked, pairs.len()) {
                return Ok(e);
            }
            return Err(motion::MotionError::TooFewPoints {
                found: turn.inliers,
                needed: motion::MIN_POINTS,
            });
        }
        if let Some(e) = self.bundle_turn(next, beside, &guesses, &camera) {
            return Ok(e);
        }
        Ok(TurnEstimate {
            spin_deg: turn.spin.to_degrees(),
            uncertainty_deg: (INTERVAL_SIGMAS * turn.spin_sigma.to_degrees()).max(MIN_UNCERTAINTY_DEG),
            rotation: turn.rotation,
            method: SpinMethod::Camera,
            points: turn.inliers,
        })
    }

    /// The whole picture's motion from this frame to `other`, as a start
    /// for the tracker.
    fn tracking_guess(&self, other: &Prepared) -> align::Motion {
        let start = self.picture_start(other);
        align::refine(&self.fine, &other.fine, start).unwrap_or_else(|| align::Motion::turn_only(start))
    }

    /// The camera's turn from this frame to `next` by adjusting them and
    /// the frames `beside` them at once: this frame's corners followed into
    /// every other. `guesses` holds the picture's motion from this frame to
    /// some of them, `next` among them. `None` where too few points are
    /// followed or the fit fails.
    fn bundle_turn(
        &self,
        next: &Prepared,
        beside: Beside,
        guesses: &[(&Prepared, align::Motion)],
        camera: &motion::Pinhole,
    ) -> Option<TurnEstimate> {
        if beside.before.is_empty() && beside.after.is_empty() {
            return None;
        }
        let corners = self.tracker.corners_above(BUNDLE_CORNER_QUALITY);
        let others = beside
            .before
            .iter()
            .copied()
            .chain([next])
            .chain(beside.after.iter().copied());
        let mut starts = Vec::new();
        let mut obs = Vec::new();
        let mut moving = None;
        for (k, v) in others.enumerate() {
            let is_next = k == beside.before.len();
            let guess = guesses
                .iter()
                .find(|(p, _)| std::ptr::eq(*p, v))
                .map_or_else(|| self.tracking_guess(v), |(_, g)| *g);
            let ends = track::follow(&self.tracker, &corners, &v.tracker, &guess);
            let pairs: Vec<([f64; 2], [f64; 2])> = ends
                .iter()
                .zip(&corners)
                .filter_map(|(e, a)| {
                    e.filter(|(_, rt)| *rt < track::ROUND_TRIP_TOL_PX)
                        .map(|(b, _)| ([f64::from(a[0]), f64::from(a[1])], b))
                })
                .collect();
            // A frame too far to follow enough points is left out; the pair's
            // own second frame cannot be.
            match motion::camera_turn(&pairs, camera, motion::MIN_POINTS) {
                Ok(t) => starts.push(t.motion),
                Err(_) if !is_next => continue,
                Err(_) => return None,
            }
            if is_next {
                moving = Some(obs.len());
            }
            obs.push(
                ends.iter()
                    .map(|e| e.filter(|(_, rt)| *rt < BUNDLE_ROUND_TRIP_PX).map(|(b, _)| b))
                    .collect::<Vec<_>>(),
            );
        }
        let moving = moving?;
        if obs.len() < 2 {
            return None;
        }
        let rays: Vec<[f64; 2]> = corners.iter().map(|a| [f64::from(a[0]), f64::from(a[1])]).collect();
        let precision: Vec<[f64; 3]> = corners.iter().map(|&c| self.tracker.precision(c)).collect();
        let fit = bundle::adjust(&rays, &precision, &obs, &starts, camera, motion::MIN_POINTS).ok()?;
        let view = fit.views[moving];
        let cov = glam::DMat3::from_cols_array(&std::array::from_fn(|k| {
            fit.rotation_cov[(3 * moving + k % 3, 3 * moving + k / 3)]
        }));
        let (spin, sigma) = spin_with_sigma(&view, &cov);
        if !(spin.is_finite() && sigma.is_finite()) {
            return None;
        }
        Some(TurnEstimate {
            spin_deg: spin.to_degrees(),
            uncertainty_deg: (BUNDLE_INTERVAL_SIGMAS * sigma.to_degrees()).max(MIN_UNCERTAINTY_DEG),
            rotation: view.orientation(),
            method: SpinMethod::Camera,
            points: fit.inliers,
        })
    }
}

/// Finite-difference step of the spin's gradient, radians.
const JACOBIAN_STEP: f64 = 1e-6;

/// The spin about the view axis from a frame to the one `m` takes it to,
/// radians, and its standard deviation given the covariance `cov` of `m`'s
/// rotation update `R ← exp([δω]ₓ) R`.
pub(super) fn spin_with_sigma(m: &motion::RigidMotion, cov: &glam::DMat3) -> (f64, f64) {
    let spin_of =
        |r: glam::DMat3| crate::roll::twist(glam::DQuat::IDENTITY, motion::RigidMotion { r, t: m.t }.orientation());
    let grad = glam::DVec3::from_array(std::array::from_fn(|i| {
        let mut w = glam::DVec3::ZERO;
        w[i] = JACOBIAN_STEP;
        (spin_of(motion::turned(w, m.r)) - spin_of(motion::turned(-w, m.r))) / (2.0 * JACOBIAN_STEP)
    }));
    (spin_of(m.r), grad.dot(*cov * grad).max(0.0).sqrt())
}
