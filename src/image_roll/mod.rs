//! The camera's turn between two frames, from the images alone.
//!
//! - [`spectrum`] and [`align`] find the whole picture's turn about the
//!   image centre (log-polar correlation of magnitude spectra, Reddy &
//!   Chatterji 1996; then Gauss–Newton over turn, shift, gain and offset,
//!   Lucas & Kanade 1981): precise, since every pixel counts, and the
//!   camera's own turn when the camera only turns.
//! - [`track`] follows corners from one frame to the next, and [`motion`]
//!   fits a moving camera to them (five-point essential matrix in RANSAC,
//!   then Gauss–Newton on the Sampson distances), in which parallax is not
//!   turn.
//! - [`Prepared::camera_turn_to`] picks by whether the tracks show
//!   parallax, and gives each turn a 95 % interval from its fit.
//!
//! The sign follows [`crate::roll`]: positive when the image content turns
//! clockwise on screen, as it does when the camera rolls right-handed about
//! its +Z.

pub mod align;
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
        }
    }

    /// Read a PNG or EXR frame (any format the `image` crate decodes).
    pub fn load(file: &Path) -> Result<GrayFrame, ImageRollError> {
        let bytes = std::fs::read(file).map_err(|e| ImageRollError::Unreadable(e.to_string()))?;
        GrayFrame::decode(&bytes, image::ImageFormat::from_path(file).ok())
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
        let img = reader.decode().map_err(|e| ImageRollError::Unreadable(e.to_string()))?;
        Ok(GrayFrame::from_image(&img))
    }
}

/// A frame made ready for comparison: its spectrum signature, its
/// alignment pyramid and its tracker image.
pub struct Prepared {
    /// The frame's own size (the alignment may work on a reduced copy).
    size: (usize, usize),
    coarse: spectrum::Signature,
    fine: align::Pyramid,
    tracker: track::TrackImage,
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
    /// The point tracks followed (for [`SpinMethod::Camera`], those the fit kept).
    pub points: usize,
}

/// How a frame's spin was measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpinMethod {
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

/// The 95 % interval's half-width in standard deviations of the fit, for
/// spins from point tracks: the normal quantile 1.96 times a factor for
/// what the fit's own residuals do not show (tracks of neighbouring corners
/// share pixels, the object's outline moves over it). Calibrated on the
/// bundled scenes' fly-bys at 640×360 against their poses
/// (`cargo test --release --test image_roll image_spins_against_poses --
/// --ignored`): 95 % of those frames' errors are within it.
pub const INTERVAL_SIGMAS: f64 = 1.96 * 6.8;
/// The same for the whole-frame alignment's turn, calibrated on the
/// planted-turn set (`cargo test --release --test image_roll
/// planted_turns_full_table -- --ignored`): the intervals cover 96 % of
/// its planted turns.
pub const PICTURE_INTERVAL_SIGMAS: f64 = 1.96 * 2.0;
/// The interval is never narrower than this, degrees: the resolution of
/// the tracker's sub-pixel positions.
pub const MIN_UNCERTAINTY_DEG: f64 = 0.0005;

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
        Ok(Prepared {
            size: (frame.width, frame.height),
            coarse: spectrum::Signature::new(frame),
            fine,
            tracker,
        })
    }

    /// The frame's size in pixels.
    pub fn size(&self) -> (usize, usize) {
        self.size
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
    /// Point tracks decide how: when they move as a turning camera's do
    /// (no parallax), the whole-frame alignment's turn is the camera's
    /// ([`SpinMethod::Picture`]: every pixel counts, so it is the more
    /// precise); with parallax the tracks' two-view geometry gives it
    /// ([`SpinMethod::Camera`]); too few to tell, the picture's turn is
    /// reported as [`SpinMethod::PictureUnchecked`].
    pub fn camera_turn_to(&self, next: &Prepared, fov_y: f64) -> Result<TurnEstimate, motion::MotionError> {
        let start = self.picture_start(next);
        let picture = align::refine(&self.fine, &next.fine, start);
        // The whole picture's turn and shift put each track's start near its end.
        let guess = picture.unwrap_or(align::Motion {
            turn: start,
            shift: [0.0, 0.0],
            gain: 1.0,
            offset: 0.0,
            turn_sigma: f64::INFINITY,
        });
        let (w, h, _) = self.fine.finest();
        let pairs = track::track(&self.tracker, &next.tracker, &guess);
        // A frame the alignment reduced keeps its own field of view.
        let camera = motion::Pinhole::from_fov_y(fov_y, w, h);
        let moving = motion::camera_turn(&pairs, &camera, motion::MIN_POINTS_FOR_PARALLAX);
        // Parallax shows as tracks that a pure turn of the camera cannot
        // explain but a moving camera can (a model choice in the manner of
        // Torr's GRIC, by the residuals' medians).
        let parallax = match &moving {
            Ok(t) => motion::rotation_only_median_px(&pairs, &camera)
                .map(|turning| turning > PARALLAX_TOL_PX && turning > PARALLAX_RATIO * t.median_residual_px),
            Err(_) => None,
        };
        // The picture's turn as the answer, measured as `method` says.
        let from_picture = |method| {
            picture.filter(|m| m.turn_sigma.is_finite()).map(|m| TurnEstimate {
                spin_deg: m.turn.to_degrees(),
                uncertainty_deg: (PICTURE_INTERVAL_SIGMAS * m.turn_sigma.to_degrees()).max(MIN_UNCERTAINTY_DEG),
                rotation: glam::DQuat::from_rotation_z(m.turn),
                method,
                points: pairs.len(),
            })
        };
        let method = if parallax.is_some() {
            SpinMethod::Picture
        } else {
            SpinMethod::PictureUnchecked
        };
        if parallax != Some(true)
            && let Some(e) = from_picture(method)
        {
            return Ok(e);
        }
        let turn = moving?;
        if turn.inliers < motion::MIN_POINTS {
            // Parallax shown, but too few tracks to measure the turn apart from it.
            if let Some(e) = from_picture(SpinMethod::PictureUnchecked) {
                return Ok(e);
            }
            return Err(motion::MotionError::TooFewPoints {
                found: turn.inliers,
                needed: motion::MIN_POINTS,
            });
        }
        Ok(TurnEstimate {
            spin_deg: turn.spin.to_degrees(),
            uncertainty_deg: (INTERVAL_SIGMAS * turn.spin_sigma.to_degrees()).max(MIN_UNCERTAINTY_DEG),
            rotation: turn.rotation,
            method: SpinMethod::Camera,
            points: turn.inliers,
        })
    }
}
