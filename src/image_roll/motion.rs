//! The camera's rotation between two frames of a static scene, from point
//! correspondences, with its uncertainty.
//!
//! With the intrinsics `K` known, a point seen at pixel `x₁` in the first
//! frame and `x₂` in the second satisfies the epipolar constraint
//!
//! ```text
//! x̂₂ᵀ E x̂₁ = 0,    E = [t]ₓ R,    x̂ = K⁻¹ (x, y, 1)ᵀ
//! ```
//!
//! (Hartley & Zisserman 2004, §9.6), where `X₂ = R X₁ + t` maps the first
//! camera's axes to the second's (OpenCV axes: x right, y down, z forward).
//! Parallax lives in `t` and the unknown depths, so it no longer reads as a
//! turn. `E` is found robustly by Nistér's five-point solver in RANSAC
//! (`kornia-3d`), then `(R, t)` is refined on the inliers by Gauss–Newton
//! over the Sampson distance
//!
//! ```text
//! d(x₁, x₂) = f · x̂₂ᵀEx̂₁ / √((Ex̂₁)₁² + (Ex̂₁)₂² + (Eᵀx̂₂)₁² + (Eᵀx̂₂)₂²)    (pixels)
//! ```
//!
//! with `R = exp([ω]ₓ) R₀` and `t` on the unit sphere (five parameters).
//! The covariance of the parameters is `s² H⁺`, `H = JᵀJ` at the optimum
//! and `s²` the residuals' variance (Hartley & Zisserman §5.2); the spin's
//! variance follows from its gradient. Directions the data leave flat (the
//! translation's, when the camera only turns) are left out of `H⁺`: the
//! spin is then measured at the fitted translation, which does not bias it.
//!
//! The spin is the twist about the view axis of the second camera's
//! orientation in the first one's axes ([`crate::roll::twist`]), in
//! flyby's camera axes, so it is the same quantity as a pose file's spin.

use glam::{DMat3, DQuat, DVec3};
use kornia_3d::pose::{RansacParams, decompose_essential, ransac_essential_5pt};
use nalgebra::{SMatrix, SVector, SymmetricEigen};

/// A pinhole camera in pixel coordinates: `x` right, `y` down, the centre
/// of the first pixel at (0, 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pinhole {
    /// Focal length in pixels (square pixels).
    pub focal_px: f64,
    /// Principal point.
    pub cx: f64,
    /// See `cx`.
    pub cy: f64,
}

impl Pinhole {
    /// The camera of a `width × height` frame with vertical field of view
    /// `fov_y` (radians), its principal point at the frame's centre.
    pub fn from_fov_y(fov_y: f64, width: usize, height: usize) -> Pinhole {
        Pinhole {
            focal_px: 0.5 * height as f64 / (0.5 * fov_y).tan(),
            cx: (width as f64 - 1.0) / 2.0,
            cy: (height as f64 - 1.0) / 2.0,
        }
    }

    pub(super) fn normalized(&self, p: [f64; 2]) -> DVec3 {
        DVec3::new((p[0] - self.cx) / self.focal_px, (p[1] - self.cy) / self.focal_px, 1.0)
    }
}

/// A rigid motion of the camera, `X₂ = R X₁ + t` from the first camera's
/// axes to the second's (OpenCV axes: x right, y down, z forward).
#[derive(Clone, Copy, Debug)]
pub struct RigidMotion {
    /// Its rotation.
    pub r: DMat3,
    /// Its translation (of any length where the scale is unknown).
    pub t: DVec3,
}

impl RigidMotion {
    /// The second camera's orientation in the first camera's axes, in
    /// flyby's camera axes: `X₁ = Rᵀ X₂ − Rᵀt`, so `Rᵀ`, conjugated by the
    /// axis change.
    pub fn orientation(&self) -> DQuat {
        DQuat::from_mat3(&(CV_TO_GL * self.r.transpose() * CV_TO_GL)).normalize()
    }
}

/// The camera motion between two frames.
#[derive(Clone, Copy, Debug)]
pub struct CameraTurn {
    /// The motion, its translation of unit length.
    pub motion: RigidMotion,
    /// The second camera's orientation in the first camera's axes, flyby's
    /// camera axes (+X right, +Y up, looking along −Z).
    pub rotation: DQuat,
    /// The twist of `rotation` about the view axis, radians, positive when
    /// the camera turns right-handed about its +Z (the content turns clockwise).
    pub spin: f64,
    /// The standard deviation of `spin` from the fit, radians.
    pub spin_sigma: f64,
    /// The correspondences the fit used.
    pub inliers: usize,
    /// Their root-mean-square Sampson distance, pixels.
    pub residual_px: f64,
    /// The median absolute Sampson distance over all correspondences, pixels.
    pub median_residual_px: f64,
}

/// Why no motion was found.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum MotionError {
    /// Too few points were followed from one frame to the other.
    #[error("only {found} points could be followed from one frame to the other, {needed} are needed")]
    TooFewPoints {
        /// How many were.
        found: usize,
        /// How many are needed.
        needed: usize,
    },
    /// No motion of a rigid camera explains enough of them.
    #[error("no camera motion explains {needed} of the {points} points followed")]
    NoMotion {
        /// How many points were followed.
        points: usize,
        /// How many are needed.
        needed: usize,
    },
    /// The points leave more of the motion free than its scale.
    #[error("the points leave {flat} directions of the cameras' motion undetermined")]
    Undetermined {
        /// How many directions the fit found flat.
        flat: usize,
    },
}

/// Fewer correspondences than this give no reliable measure of the turn
/// (and no reliable estimate of its uncertainty).
pub const MIN_POINTS: usize = 40;
/// Fewer than this cannot show whether there is parallax at all.
pub const MIN_POINTS_FOR_PARALLAX: usize = 12;
/// RANSAC's inlier threshold on the Sampson distance, pixels: tracks on
/// renders are good to a tenth of a pixel; a mistracked point is off by
/// several.
const RANSAC_THRESHOLD_PX: f64 = 1.0;
/// After the first refinement, inliers are the points within this many
/// robust standard deviations (1.4826 × the median absolute residual).
const INLIER_SIGMAS: f64 = 3.0;
/// The robust standard deviation is not taken below this (pixels), so that
/// near-perfect tracks do not make every small deviation an outlier.
const MIN_SIGMA_PX: f64 = 0.02;
/// Eigenvalues of `H` below this share of the largest are directions the
/// data leave flat.
const FLAT_EIGENVALUE: f64 = 1e-9;
/// Gauss–Newton steps of a refinement.
const MAX_STEPS: usize = 30;
/// Finite-difference step of the Jacobian (radians, and unit-sphere steps of `t`).
const JACOBIAN_STEP: f64 = 1e-6;

/// The motion of the pinhole `camera` from correspondences `(in the first
/// frame, in the second)`, from at least `min_points` of them (at least 8).
pub fn camera_turn(
    pairs: &[([f64; 2], [f64; 2])],
    camera: &Pinhole,
    min_points: usize,
) -> Result<CameraTurn, MotionError> {
    let min_points = min_points.max(8);
    if pairs.len() < min_points {
        return Err(MotionError::TooFewPoints {
            found: pairs.len(),
            needed: min_points,
        });
    }
    let no_motion = MotionError::NoMotion {
        points: pairs.len(),
        needed: min_points,
    };
    let x1: Vec<_> = pairs
        .iter()
        .map(|(a, _)| kornia_algebra::Vec2F64::new(a[0], a[1]))
        .collect();
    let x2: Vec<_> = pairs
        .iter()
        .map(|(_, b)| kornia_algebra::Vec2F64::new(b[0], b[1]))
        .collect();
    let k = kornia_algebra::Mat3F64::from_cols_array(&[
        camera.focal_px,
        0.0,
        0.0,
        0.0,
        camera.focal_px,
        0.0,
        camera.cx,
        camera.cy,
        1.0,
    ]);
    let params = RansacParams {
        max_iterations: 1000,
        threshold: RANSAC_THRESHOLD_PX,
        min_inliers: min_points,
        random_seed: Some(0),
        refit: false,
    };
    let fit = ransac_essential_5pt(&x1, &x2, &k, &k, &params).map_err(|_| no_motion)?;
    let candidates = decompose_essential(&fit.model).ok_or(no_motion)?;
    // Of the two rotations E allows, a camera between consecutive frames
    // turns by the smaller (the other is turned by half a turn about t).
    let (r0, t0) = candidates
        .iter()
        .map(|(r, t)| {
            (
                DMat3::from_cols_array(&r.to_cols_array()),
                DVec3::from_array(t.to_array()),
            )
        })
        .min_by(|a, b| angle_of(&a.0).total_cmp(&angle_of(&b.0)))
        .ok_or(no_motion)?;
    let points: Vec<(DVec3, DVec3)> = pairs
        .iter()
        .map(|(a, b)| (camera.normalized(*a), camera.normalized(*b)))
        .collect();
    let mut model = Model {
        r: r0,
        t: t0.normalize(),
    };
    let mut inliers: Vec<(DVec3, DVec3)> = points
        .iter()
        .zip(&fit.inliers)
        .filter(|(_, k)| **k)
        .map(|(p, _)| *p)
        .collect();
    model = refine(model, &inliers, camera.focal_px);
    let residuals: Vec<f64> = points.iter().map(|p| model.sampson(p, camera.focal_px)).collect();
    let sigma = (1.4826 * median(residuals.iter().map(|r| r.abs()).collect())).max(MIN_SIGMA_PX);
    inliers = points
        .iter()
        .zip(&residuals)
        .filter(|(_, r)| r.abs() <= INLIER_SIGMAS * sigma)
        .map(|(p, _)| *p)
        .collect();
    if inliers.len() < min_points {
        return Err(no_motion);
    }
    model = refine(model, &inliers, camera.focal_px);
    let (jtj, _, rss) = normal_equations(&model, &inliers, camera.focal_px);
    let n = inliers.len();
    let s2 = rss / (n - 5) as f64;
    let cov = pseudo_inverse(&jtj) * s2;
    let grad = SVector::<f64, 5>::from_fn(|i, _| {
        let mut p = [0.0; 5];
        p[i] = JACOBIAN_STEP;
        let plus = model.moved(&p).spin();
        p[i] = -JACOBIAN_STEP;
        let minus = model.moved(&p).spin();
        (plus - minus) / (2.0 * JACOBIAN_STEP)
    });
    let var = (grad.transpose() * cov * grad)[(0, 0)];
    let median_residual_px = median(points.iter().map(|p| model.sampson(p, camera.focal_px).abs()).collect());
    Ok(CameraTurn {
        motion: RigidMotion { r: model.r, t: model.t },
        rotation: model.orientation(),
        spin: model.spin(),
        spin_sigma: var.max(0.0).sqrt(),
        inliers: n,
        residual_px: (rss / n as f64).sqrt(),
        median_residual_px,
    })
}

/// The median distance (pixels) of each second point from where the best
/// pure turn of the camera (no translation) puts its first one: the
/// rotation `R` that best maps the first points' viewing rays onto the
/// second's (Kabsch 1976, by SVD of `Σ b aᵀ`), reprojected.
pub fn rotation_only_median_px(pairs: &[([f64; 2], [f64; 2])], camera: &Pinhole) -> Option<f64> {
    let rays: Vec<(DVec3, DVec3)> = pairs
        .iter()
        .map(|(a, b)| (camera.normalized(*a).normalize(), camera.normalized(*b).normalize()))
        .collect();
    let mut m = nalgebra::Matrix3::<f64>::zeros();
    for (a, b) in &rays {
        m += nalgebra::Vector3::new(b.x, b.y, b.z) * nalgebra::Vector3::new(a.x, a.y, a.z).transpose();
    }
    let svd = m.svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let d = (u * vt).determinant().signum();
    let r = u * nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, d)) * vt;
    let off: Vec<f64> = rays
        .iter()
        .map(|(a, b)| {
            let p = r * nalgebra::Vector3::new(a.x, a.y, a.z);
            let (u1, v1) = (p.x / p.z, p.y / p.z);
            let (u2, v2) = (b.x / b.z, b.y / b.z);
            camera.focal_px * (u1 - u2).hypot(v1 - v2)
        })
        .collect();
    (!off.is_empty()).then(|| median(off))
}

/// The angle of a rotation matrix.
fn angle_of(r: &DMat3) -> f64 {
    ((r.x_axis.x + r.y_axis.y + r.z_axis.z - 1.0) / 2.0)
        .clamp(-1.0, 1.0)
        .acos()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// A rigid motion `X₂ = R X₁ + t` with `|t| = 1`.
#[derive(Clone, Copy)]
struct Model {
    r: DMat3,
    t: DVec3,
}

/// `exp([w]ₓ) r`: `r` turned by the rotation vector `w` (radians), the
/// update every fit here applies to a rotation.
pub(super) fn turned(w: DVec3, r: DMat3) -> DMat3 {
    if w.length() > 0.0 {
        DMat3::from_axis_angle(w.normalize(), w.length()) * r
    } else {
        r
    }
}

/// OpenCV's camera axes to flyby's (and back): `diag(1, −1, −1)`.
const CV_TO_GL: DMat3 = DMat3::from_cols(DVec3::X, DVec3::NEG_Y, DVec3::NEG_Z);

impl Model {
    /// The model moved by `p = (ω, α, β)`: `R ← exp([ω]ₓ) R`, `t ← t + α b₁ + β b₂`
    /// renormalised, `b₁, b₂` completing `t` to an orthonormal basis.
    fn moved(&self, p: &[f64; 5]) -> Model {
        let w = DVec3::new(p[0], p[1], p[2]);
        let (b1, b2) = self.t.any_orthonormal_pair();
        Model {
            r: turned(w, self.r),
            t: (self.t + p[3] * b1 + p[4] * b2).normalize(),
        }
    }

    fn essential(&self) -> DMat3 {
        let t = self.t;
        let cross = DMat3::from_cols(
            DVec3::new(0.0, t.z, -t.y),
            DVec3::new(-t.z, 0.0, t.x),
            DVec3::new(t.y, -t.x, 0.0),
        );
        cross * self.r
    }

    /// The Sampson distance of a correspondence, pixels.
    fn sampson(&self, (a, b): &(DVec3, DVec3), focal: f64) -> f64 {
        let e = self.essential();
        let ea = e * *a;
        let etb = e.transpose() * *b;
        let den = (ea.x * ea.x + ea.y * ea.y + etb.x * etb.x + etb.y * etb.y).sqrt();
        if den > 0.0 { focal * b.dot(ea) / den } else { 0.0 }
    }

    fn orientation(&self) -> DQuat {
        RigidMotion { r: self.r, t: self.t }.orientation()
    }

    fn spin(&self) -> f64 {
        crate::roll::twist(DQuat::IDENTITY, self.orientation())
    }
}

type Mat5 = SMatrix<f64, 5, 5>;
type Vec5 = SVector<f64, 5>;

/// `JᵀJ` and `Jᵀr` of the Sampson residuals at `model`, and the residuals' sum of squares.
fn normal_equations(model: &Model, points: &[(DVec3, DVec3)], focal: f64) -> (Mat5, Vec5, f64) {
    let mut jtj = Mat5::zeros();
    let mut jtr = Vec5::zeros();
    let mut rss = 0.0;
    let shifted: Vec<(Model, Model)> = (0..5)
        .map(|i| {
            let mut p = [0.0; 5];
            p[i] = JACOBIAN_STEP;
            let plus = model.moved(&p);
            p[i] = -JACOBIAN_STEP;
            (plus, model.moved(&p))
        })
        .collect();
    for pt in points {
        let r = model.sampson(pt, focal);
        let j = Vec5::from_fn(|i, _| {
            (shifted[i].0.sampson(pt, focal) - shifted[i].1.sampson(pt, focal)) / (2.0 * JACOBIAN_STEP)
        });
        jtj += j * j.transpose();
        jtr += j * r;
        rss += r * r;
    }
    (jtj, jtr, rss)
}

/// `H⁺`, leaving out the directions the data leave flat.
fn pseudo_inverse(h: &Mat5) -> Mat5 {
    // The eigensolver has no iteration cap: a NaN would keep it turning.
    if !h.iter().all(|v| v.is_finite()) {
        return Mat5::zeros();
    }
    let eig = SymmetricEigen::new(*h);
    let top = eig.eigenvalues.iter().copied().fold(0.0, f64::max);
    let mut inv = Mat5::zeros();
    for (k, &l) in eig.eigenvalues.iter().enumerate() {
        if l > FLAT_EIGENVALUE * top {
            let v = eig.eigenvectors.column(k);
            inv += v * v.transpose() / l;
        }
    }
    inv
}

/// Gauss–Newton (with Levenberg–Marquardt damping) on the Sampson distances.
fn refine(mut model: Model, points: &[(DVec3, DVec3)], focal: f64) -> Model {
    let mut lambda = 1e-6;
    let (mut jtj, mut jtr, mut rss) = normal_equations(&model, points, focal);
    for _ in 0..MAX_STEPS {
        let mut damped = jtj;
        for i in 0..5 {
            damped[(i, i)] += lambda * jtj[(i, i)].max(1e-12);
        }
        let step = pseudo_inverse(&damped) * (-jtr);
        let p = [step[0], step[1], step[2], step[3], step[4]];
        let trial = model.moved(&p);
        let (tj, tr, trss) = normal_equations(&trial, points, focal);
        if trss <= rss {
            let gain = rss - trss;
            (model, jtj, jtr, rss) = (trial, tj, tr, trss);
            lambda = (lambda * 0.3).max(1e-12);
            if gain <= 1e-12 * rss.max(1e-30) || step.norm() < 1e-12 {
                break;
            }
        } else {
            lambda *= 10.0;
            if lambda > 1e6 {
                break;
            }
        }
    }
    model
}
