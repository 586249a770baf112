//! The camera's rotations over several frames at once: bundle adjustment
//! of points tracked from a reference frame into the frames beside it.
//!
//! Two frames leave each point's depth free, so only a track's component
//! across its epipolar line tells anything about the motion; on a narrow
//! view of a compact object the turn about the view axis then trades
//! against the tilt and the direction of travel. More frames fix each
//! depth by the wider baseline, and the whole track counts. Each point `q`
//! is the reference frame's viewing ray `r_q = (x̂, ŷ, 1)` at inverse depth
//! `ρ_q`, and each other view `k` a rigid motion `X_k = R_k X + t_k` (OpenCV
//! axes, as in [`super::motion`]). Scaled by `ρ_q`, the point in view `k` is
//! `R_k r_q + ρ_q t_k`, seen at
//!
//! ```text
//! π(X) = (X₁/X₃, X₂/X₃),    residual  e_kq = f · (π(R_k r_q + ρ_q t_k) − y_kq)   (pixels)
//! ```
//!
//! whitened by the point's tracking precision `Λ_q = L_qᵀ L_q`
//! (Lucas–Kanade's inverse position covariance, as
//! `super::track::TrackImage::precision` estimates it), so that a corner
//! placed twice as well counts four times as much: `ẽ_kq = L_q e_kq`.
//! (Triggs et al. 2000, "Bundle adjustment — a modern synthesis"; inverse
//! depth after Civera et al. 2008). Levenberg–Marquardt minimises the
//! Cauchy cost `Σ s²/2 · ln(1 + |e|²/s²)` by reweighting, with
//! `R_k ← exp([ω]ₓ) R_k` and `t_k ← t_k + δt`. Each point has one unknown, so
//! the Schur complement onto the poses is exact and cheap (Triggs §6.1).
//! The scale is free (depths and translations together); the spin does not
//! depend on it, and the pseudo-inverse leaves that direction out. The
//! poses' covariance is `s² S⁺`, `S` the reduced normal matrix and `s²` the
//! weighted residuals' variance.

use super::motion::{MotionError, Pinhole, RigidMotion as ViewMotion};
use glam::DVec3;
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// The adjusted views.
#[derive(Clone, Debug)]
pub struct Adjusted {
    /// Each view's motion from the reference frame.
    pub views: Vec<ViewMotion>,
    /// The covariance of the views' rotation updates `ω` (three per view,
    /// radians²), in view order.
    pub rotation_cov: DMatrix<f64>,
    /// The points that count (weight above one half in some view).
    pub inliers: usize,
}

/// Cauchy's scale is the robust spread of the first residuals
/// (1.4826 × their median), never below this (pixels), so that near-perfect
/// tracks do not make every small deviation an outlier.
const MIN_SCALE_PX: f64 = 0.02;
/// Levenberg–Marquardt steps of one round.
const MAX_STEPS: usize = 50;
/// Rounds of the scale's descent.
const MAX_ROUNDS: usize = 5;
/// The scale has settled when a round lowers it by less than this share.
const SCALE_SETTLED: f64 = 0.95;
/// Eigenvalues of the reduced normal matrix below this share of the
/// largest are directions the data leave flat (the scale).
const FLAT_EIGENVALUE: f64 = 1e-10;
/// A point whose inverse depth is this close to 0 (relative to the median)
/// or that lies behind a camera (its scaled depth there below this) is not
/// used: its ray does not fix its depth.
const MIN_RHO_SHARE: f64 = 1e-3;

/// Adjusts the views of points `rays` (the reference frame's pixels) seen in
/// each view `k` at `obs[k][q]` (pixels, `None` where not followed), each
/// point's observations weighed by its tracker's `precision` (the inverse
/// of its covariance up to a common factor, `[a, b, c]` = `[[a, b], [b, c]]`),
/// starting from `start`, the motions two-view fits found, whose
/// translations may be of any length and sign. At least `min_points`
/// points seen in two views are needed.
pub fn adjust(
    rays: &[[f64; 2]],
    precision: &[[f64; 3]],
    obs: &[Vec<Option<[f64; 2]>>],
    start: &[ViewMotion],
    camera: &Pinhole,
    min_points: usize,
) -> Result<Adjusted, MotionError> {
    let f = camera.focal_px;
    let n = rays.len();
    debug_assert_eq!(precision.len(), n);
    let v = obs.len();
    let too_few = |found| MotionError::TooFewPoints {
        found,
        needed: min_points,
    };
    let norm = |p: [f64; 2]| [(p[0] - camera.cx) / f, (p[1] - camera.cy) / f];
    let r: Vec<DVec3> = rays
        .iter()
        .map(|p| norm(*p))
        .map(|p| DVec3::new(p[0], p[1], 1.0))
        .collect();
    let y: Vec<Vec<Option<[f64; 2]>>> = obs.iter().map(|o| o.iter().map(|p| p.map(norm)).collect()).collect();
    let mut views = start.to_vec();
    // The first view's translation sets the scale; its sign is the one
    // that puts the points in front of the cameras.
    views[0].t = views[0].t.normalize_or_zero();
    let mut rho = triangulate(&r, &y[..1], &views[..1]);
    if median(rho.iter().flatten().copied().collect()) < 0.0 {
        views[0].t = -views[0].t;
        rho.iter_mut().flatten().for_each(|p| *p = -*p);
    }
    // The other views' translations: their length along the two-view
    // direction that best fits those depths (least squares in one unknown).
    for k in 1..v {
        let dir = views[k].t.normalize_or_zero();
        let (mut num, mut den) = (0.0, 0.0);
        for q in 0..n {
            if let (Some(p), Some(yy)) = (rho[q], y[k][q]) {
                let a = views[k].r * r[q];
                let g = [p * (dir.x - yy[0] * dir.z), p * (dir.y - yy[1] * dir.z)];
                let h = [yy[0] * a.z - a.x, yy[1] * a.z - a.y];
                num += g[0] * h[0] + g[1] * h[1];
                den += g[0] * g[0] + g[1] * g[1];
            }
        }
        views[k].t = if den > 0.0 { dir * (num / den) } else { dir };
    }
    let rho_all = triangulate(&r, &y, &views);
    let typical = median(rho_all.iter().flatten().map(|p| p.abs()).collect());
    let usable: Vec<usize> = (0..n)
        .filter(|&q| rho_all[q].is_some_and(|p| p > MIN_RHO_SHARE * typical))
        // In front of every view that sees it.
        .filter(|&q| {
            views
                .iter()
                .zip(&y)
                .all(|(m, o)| o[q].is_none() || rho_all[q].is_some_and(|p| (m.r * r[q] + p * m.t).z > MIN_RHO_SHARE))
        })
        .filter(|&q| y.iter().any(|o| o[q].is_some()))
        .collect();
    if usable.len() < min_points {
        return Err(too_few(usable.len()));
    }
    let mut rho: Vec<f64> = usable.iter().filter_map(|&q| rho_all[q]).collect();
    let r: Vec<DVec3> = usable.iter().map(|&q| r[q]).collect();
    // The typical point weighs as one whose error is a pixel's: the scale
    // below stays in pixels.
    let typical = median(
        usable
            .iter()
            .map(|&q| 0.5 * (precision[q][0] + precision[q][2]))
            .collect(),
    );
    let l: Vec<[f64; 3]> = usable.iter().map(|&q| whitening(precision[q], typical)).collect();
    let pts = Points { r, l };
    let y: Vec<Vec<Option<[f64; 2]>>> = y.iter().map(|o| usable.iter().map(|&q| o[q]).collect()).collect();

    // Cauchy's scale follows the residuals down: the start's are those of
    // a rough fit, and at that scale mistracked points would weigh in.
    let mut scale = f64::INFINITY;
    for _ in 0..MAX_ROUNDS {
        let now: Vec<f64> = residuals(&views, &pts, &rho, &y, f).into_iter().flatten().collect();
        let next = (1.4826 * median(now)).max(MIN_SCALE_PX);
        if next > SCALE_SETTLED * scale {
            break;
        }
        scale = next;
        (views, rho) = minimise(views, rho, &pts, &y, f, scale);
    }
    let sys = normal_equations(&views, &pts, &rho, &y, f, scale);
    let reduced = reduced(&sys, 0.0);
    let (inverse, flat) = pseudo_inverse(&reduced);
    // The scale is the one direction the data cannot fix; another flat one
    // leaves some turn free, and its variance would read as none.
    if flat > 1 {
        return Err(MotionError::Undetermined { flat });
    }
    let dof = (sys.count as f64 - (6 * v + rho.len()) as f64 + 1.0).max(1.0);
    let s2 = sys.weighted_rss / dof;
    let cov = inverse * s2;
    let rotation_cov = DMatrix::from_fn(3 * v, 3 * v, |i, j| cov[(6 * (i / 3) + i % 3, 6 * (j / 3) + j % 3)]);
    let inliers = (0..rho.len())
        .filter(|&q| {
            (0..v).any(|k| {
                y[k][q].is_some_and(|yy| {
                    let e = residual(&views[k], &pts, q, rho[q], yy, f);
                    e.length_squared() < scale * scale
                })
            })
        })
        .count();
    if inliers < min_points {
        return Err(MotionError::NoMotion {
            points: n,
            needed: min_points,
        });
    }
    Ok(Adjusted {
        views,
        rotation_cov,
        inliers,
    })
}

/// Levenberg–Marquardt on the Cauchy cost at `scale`.
fn minimise(
    mut views: Vec<ViewMotion>,
    mut rho: Vec<f64>,
    r: &Points,
    y: &[Vec<Option<[f64; 2]>>],
    f: f64,
    scale: f64,
) -> (Vec<ViewMotion>, Vec<f64>) {
    let mut cost = robust_cost(&views, r, &rho, y, f, scale);
    let mut lambda = 1e-4;
    for _ in 0..MAX_STEPS {
        let sys = normal_equations(&views, r, &rho, y, f, scale);
        let Some((dpose, drho)) = solve(&sys, lambda) else {
            break;
        };
        let trial_views: Vec<ViewMotion> = views
            .iter()
            .enumerate()
            .map(|(k, m)| {
                let w = DVec3::new(dpose[6 * k], dpose[6 * k + 1], dpose[6 * k + 2]);
                ViewMotion {
                    r: super::motion::turned(w, m.r),
                    t: m.t + DVec3::new(dpose[6 * k + 3], dpose[6 * k + 4], dpose[6 * k + 5]),
                }
            })
            .collect();
        let trial_rho: Vec<f64> = rho.iter().zip(&drho).map(|(p, d)| p + d).collect();
        let trial_cost = robust_cost(&trial_views, r, &trial_rho, y, f, scale);
        if trial_cost <= cost {
            let gain = cost - trial_cost;
            (views, rho, cost) = (trial_views, trial_rho, trial_cost);
            lambda = (lambda * 0.3).max(1e-12);
            if gain <= 1e-12 * cost.max(1e-30) {
                break;
            }
        } else {
            lambda *= 10.0;
            if lambda > 1e8 {
                break;
            }
        }
    }
    (views, rho)
}

/// Each point's inverse depth from the views given (least squares of the
/// projections' cross form, which is linear in it), `None` where unseen or
/// undetermined.
fn triangulate(r: &[DVec3], y: &[Vec<Option<[f64; 2]>>], views: &[ViewMotion]) -> Vec<Option<f64>> {
    (0..r.len())
        .map(|q| {
            let (mut num, mut den) = (0.0, 0.0);
            for (m, o) in views.iter().zip(y) {
                if let Some(yy) = o[q] {
                    let a = m.r * r[q];
                    let g = [m.t.x - yy[0] * m.t.z, m.t.y - yy[1] * m.t.z];
                    let h = [yy[0] * a.z - a.x, yy[1] * a.z - a.y];
                    num += g[0] * h[0] + g[1] * h[1];
                    den += g[0] * g[0] + g[1] * g[1];
                }
            }
            (den > 0.0).then(|| num / den)
        })
        .collect()
}

/// `e_kq`, pixels, as a 2-vector in `x, y`, whitened by the point's precision.
fn residual(m: &ViewMotion, p: &Points, q: usize, rho: f64, y: [f64; 2], f: f64) -> glam::DVec2 {
    let x = m.r * p.r[q] + rho * m.t;
    // A step that puts a point behind the camera costs as a far outlier.
    if x.z <= 0.0 {
        return glam::DVec2::splat(1e6);
    }
    let [e0, e1] = whiten(p.l[q], [f * (x.x / x.z - y[0]), f * (x.y / x.z - y[1])]);
    glam::DVec2::new(e0, e1)
}

/// The reference frame's points: their rays and their residuals' whitening.
struct Points {
    r: Vec<DVec3>,
    /// `L` with `LᵀL` the point's precision, `[l₁₁, l₁₂, l₂₂]` (upper triangular).
    l: Vec<[f64; 3]>,
}

/// A point's precision is raised by this share of its trace in every
/// direction, so that an edge's (nearly rank one) still has a Cholesky
/// factor, and weighs next to nothing along the edge.
const PRECISION_FLOOR: f64 = 1e-6;

/// The Cholesky factor `[l₁₁, l₁₂, l₂₂]` of `precision / typical`; the
/// identity where the precision is not positive semi-definite.
fn whitening(precision: [f64; 3], typical: f64) -> [f64; 3] {
    let [a, b, c] = precision.map(|v| v / typical);
    let floor = PRECISION_FLOOR * (a + c);
    let (a, c) = (a + floor, c + floor);
    let l11 = a.sqrt();
    let l12 = b / l11;
    let l22 = (c - l12 * l12).sqrt();
    let l = [l11, l12, l22];
    if typical > 0.0 && a > 0.0 && l.iter().all(|v| v.is_finite()) && l22 > 0.0 {
        l
    } else {
        [1.0, 0.0, 1.0]
    }
}

/// `L v` for the upper-triangular `l`.
fn whiten(l: [f64; 3], v: [f64; 2]) -> [f64; 2] {
    [l[0] * v[0] + l[1] * v[1], l[2] * v[1]]
}

/// Every residual's length, view by view.
fn residuals(views: &[ViewMotion], r: &Points, rho: &[f64], y: &[Vec<Option<[f64; 2]>>], f: f64) -> Vec<Vec<f64>> {
    views
        .iter()
        .zip(y)
        .map(|(m, o)| {
            (0..r.r.len())
                .filter_map(|q| o[q].map(|yy| residual(m, r, q, rho[q], yy, f).length()))
                .collect()
        })
        .collect()
}

fn robust_cost(views: &[ViewMotion], r: &Points, rho: &[f64], y: &[Vec<Option<[f64; 2]>>], f: f64, s: f64) -> f64 {
    residuals(views, r, rho, y, f)
        .into_iter()
        .flatten()
        .map(|e| 0.5 * s * s * (e * e / (s * s)).ln_1p())
        .sum()
}

/// The weighted normal equations, split into the poses' block `a`, the
/// pose–point blocks `b` (one column per point) and the points' diagonal `d`.
struct Normal {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    d: Vec<f64>,
    ga: DVector<f64>,
    gd: Vec<f64>,
    weighted_rss: f64,
    count: usize,
}

fn normal_equations(
    views: &[ViewMotion],
    p: &Points,
    rho: &[f64],
    y: &[Vec<Option<[f64; 2]>>],
    f: f64,
    s: f64,
) -> Normal {
    let (v, n) = (views.len(), p.r.len());
    let mut sys = Normal {
        a: DMatrix::zeros(6 * v, 6 * v),
        b: DMatrix::zeros(6 * v, n),
        d: vec![0.0; n],
        ga: DVector::zeros(6 * v),
        gd: vec![0.0; n],
        weighted_rss: 0.0,
        count: 0,
    };
    for (k, (m, o)) in views.iter().zip(y).enumerate() {
        for q in 0..n {
            let Some(yy) = o[q] else { continue };
            let rr = m.r * p.r[q];
            let x = rr + rho[q] * m.t;
            if x.z <= 0.0 {
                continue;
            }
            let raw = [f * (x.x / x.z - yy[0]), f * (x.y / x.z - yy[1])];
            let e = whiten(p.l[q], raw);
            let e = glam::DVec2::new(e[0], e[1]);
            // Cauchy's weight (iteratively reweighted least squares).
            let w = 1.0 / (1.0 + e.length_squared() / (s * s));
            // dπ/dX, scaled by f.
            let (iz, fx, fy) = (1.0 / x.z, x.x / x.z, x.y / x.z);
            let dp = [[f * iz, 0.0, -f * fx * iz], [0.0, f * iz, -f * fy * iz]];
            // dX/dω = −[R r]ₓ, dX/dt = ρ I, dX/dρ = t.
            let cross = [[0.0, rr.z, -rr.y], [-rr.z, 0.0, rr.x], [rr.y, -rr.x, 0.0]];
            // The raw rows (pose, then depth), then whitened as the residual.
            let mut rows = [[0.0; 7]; 2];
            for (row, out) in rows.iter_mut().enumerate() {
                for c in 0..3 {
                    out[c] = (0..3).map(|i| dp[row][i] * cross[i][c]).sum();
                    out[3 + c] = dp[row][c] * rho[q];
                }
                out[6] = dp[row][0] * m.t.x + dp[row][1] * m.t.y + dp[row][2] * m.t.z;
            }
            let columns: [[f64; 2]; 7] = std::array::from_fn(|c| whiten(p.l[q], [rows[0][c], rows[1][c]]));
            let rows: [[f64; 7]; 2] = std::array::from_fn(|row| std::array::from_fn(|c| columns[c][row]));
            for (jrow, ej) in rows.iter().zip([e.x, e.y]) {
                let (jp, jr) = (&jrow[..6], jrow[6]);
                for i in 0..6 {
                    for j in 0..6 {
                        sys.a[(6 * k + i, 6 * k + j)] += w * jp[i] * jp[j];
                    }
                    sys.b[(6 * k + i, q)] += w * jp[i] * jr;
                    sys.ga[6 * k + i] += w * jp[i] * ej;
                }
                sys.d[q] += w * jr * jr;
                sys.gd[q] += w * jr * ej;
            }
            sys.weighted_rss += w * e.length_squared();
            sys.count += 2;
        }
    }
    sys
}

/// The poses' reduced normal matrix `S = A − B D⁻¹ Bᵀ`, with `A` and `D`
/// damped by `1 + λ` on their diagonals.
fn reduced(sys: &Normal, lambda: f64) -> DMatrix<f64> {
    let mut s = sys.a.clone();
    for i in 0..s.nrows() {
        s[(i, i)] *= 1.0 + lambda;
    }
    for (q, &d) in sys.d.iter().enumerate() {
        let d = d * (1.0 + lambda);
        if d > 0.0 {
            let col = sys.b.column(q);
            s -= col * col.transpose() / d;
        }
    }
    s
}

/// A damped Gauss–Newton step `(δposes, δρ)`.
fn solve(sys: &Normal, lambda: f64) -> Option<(DVector<f64>, Vec<f64>)> {
    let s = reduced(sys, lambda);
    let mut g = sys.ga.clone();
    for (q, &d) in sys.d.iter().enumerate() {
        let d = d * (1.0 + lambda);
        if d > 0.0 {
            g -= sys.b.column(q) * (sys.gd[q] / d);
        }
    }
    let dpose = -(pseudo_inverse(&s).0 * g);
    let drho = (0..sys.d.len())
        .map(|q| {
            let d = sys.d[q] * (1.0 + lambda);
            if d > 0.0 {
                -(sys.gd[q] + sys.b.column(q).dot(&dpose)) / d
            } else {
                0.0
            }
        })
        .collect();
    dpose.iter().all(|x| x.is_finite()).then_some((dpose, drho))
}

/// `S⁺`, leaving out the directions the data leave flat, and how many
/// those are (all of them where `S` is not finite).
fn pseudo_inverse(s: &DMatrix<f64>) -> (DMatrix<f64>, usize) {
    // The eigensolver has no iteration cap: a NaN would keep it turning.
    if !s.iter().all(|v| v.is_finite()) {
        return (DMatrix::zeros(s.nrows(), s.ncols()), s.nrows());
    }
    let eig = SymmetricEigen::new(s.clone());
    let top = eig.eigenvalues.iter().copied().fold(0.0, f64::max);
    let mut inv = DMatrix::zeros(s.nrows(), s.ncols());
    let mut flat = 0;
    for (k, &l) in eig.eigenvalues.iter().enumerate() {
        if l > FLAT_EIGENVALUE * top {
            let c = eig.eigenvectors.column(k);
            inv += c * c.transpose() / l;
        } else {
            flat += 1;
        }
    }
    (inv, flat)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DMat3;

    /// The whitened residual's square length is the residual's Mahalanobis
    /// norm under the precision, relative to the typical point's.
    #[test]
    fn whitening_gives_the_precision_norm() {
        let (precision, typical) = ([4.0, 1.5, 2.0], 2.0);
        let l = whitening(precision, typical);
        for v in [[1.0, 0.0], [0.0, 1.0], [0.3, -0.7]] {
            let w = whiten(l, v);
            let norm =
                (precision[0] * v[0] * v[0] + 2.0 * precision[1] * v[0] * v[1] + precision[2] * v[1] * v[1]) / typical;
            assert!((w[0] * w[0] + w[1] * w[1] - norm).abs() < 1e-5 * norm, "{v:?}");
        }
        // An edge's precision: full weight across it, next to none along it.
        let l = whitening([1.0, 1.0, 1.0], 1.0);
        let (across, along) = (whiten(l, [1.0, 1.0]), whiten(l, [1.0, -1.0]));
        assert!((across[0].hypot(across[1]) - 2.0).abs() < 1e-5, "{across:?}");
        assert!(along[0].hypot(along[1]) < 1e-2, "{along:?}");
        // Not positive definite: the point counts as a typical one.
        assert_eq!(whitening([1.0, 2.0, 1.0], 1.0), [1.0, 0.0, 1.0]);
    }

    /// Points on a bumpy surface seen from three cameras of an orbit, with
    /// tracking noise: the adjusted rotations are the true ones within a
    /// few of their standard deviations, and those are small.
    #[test]
    fn recovers_the_rotations_of_a_synthetic_orbit() {
        let camera = Pinhole {
            focal_px: 550.0,
            cx: 319.5,
            cy: 179.5,
        };
        // Views: X_k = R_k X + t_k, the camera stepping right by 0.2 and
        // turning to keep looking at the point 4 ahead, with a roll.
        let truth: Vec<ViewMotion> = [(-1.0, 0.3), (1.0, -0.5)]
            .iter()
            .map(|&(s, roll_deg): &(f64, f64)| {
                let yaw = (s * 0.2f64 / 4.0).atan();
                let r = DMat3::from_rotation_z(roll_deg.to_radians()) * DMat3::from_rotation_y(-yaw);
                ViewMotion {
                    r,
                    t: -(r * DVec3::new(s * 0.2, 0.0, 0.0)),
                }
            })
            .collect();
        let mut rng = 1u64;
        let mut next = || {
            rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut rays, mut obs) = (Vec::new(), vec![Vec::new(), Vec::new()]);
        for _ in 0..300 {
            let (u, w) = (next() * 500.0 + 70.0, next() * 260.0 + 50.0);
            let depth = 4.0 + 0.5 * (u / 40.0).sin() * (w / 30.0).cos();
            let ray = DVec3::new(
                (u - camera.cx) / camera.focal_px,
                (w - camera.cy) / camera.focal_px,
                1.0,
            );
            rays.push([u, w]);
            for (k, m) in truth.iter().enumerate() {
                let x = m.r * (ray * depth) + m.t;
                let noise = [(next() - 0.5) * 0.2, (next() - 0.5) * 0.2];
                obs[k].push(Some([
                    camera.cx + camera.focal_px * x.x / x.z + noise[0],
                    camera.cy + camera.focal_px * x.y / x.z + noise[1],
                ]));
            }
        }
        // Start off the truth by a few tenths of a degree.
        let start: Vec<ViewMotion> = truth
            .iter()
            .map(|m| ViewMotion {
                r: DMat3::from_rotation_x(0.004) * DMat3::from_rotation_z(-0.003) * m.r,
                t: m.t.normalize() + DVec3::new(0.0, 0.05, 0.0),
            })
            .collect();
        let fit = adjust(&rays, &vec![[1.0, 0.0, 1.0]; rays.len()], &obs, &start, &camera, 40).unwrap();
        for (k, (m, t)) in fit.views.iter().zip(&truth).enumerate() {
            let off = (m.r * t.r.transpose()).to_euler(glam::EulerRot::XYZ);
            let sigma = (0..3)
                .map(|i| fit.rotation_cov[(3 * k + i, 3 * k + i)].sqrt())
                .collect::<Vec<_>>();
            for i in 0..3 {
                let e = [off.0, off.1, off.2][i];
                assert!(
                    e.abs() < 5.0 * sigma[i] + 1e-6,
                    "view {k} axis {i}: off {e}, σ {}",
                    sigma[i]
                );
                assert!(sigma[i] < 2e-4, "view {k} axis {i}: σ {}", sigma[i]);
            }
        }
        assert!(fit.inliers > 250);
    }
}
