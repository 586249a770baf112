//! The numerical searches the path solver uses, each named after its
//! method: golden-section search and a scan before it for global minima in
//! one variable, Nelder–Mead in two, and Newton's method safeguarded by
//! bisection for roots. (Press et al., *Numerical Recipes*, 3rd ed.,
//! §10.2 golden section, §10.5 downhill simplex, §9.4 safeguarded Newton.)

/// Minimum of a unimodal `f` on `[lo, hi]` by golden-section search, to an
/// interval of width `tol`.
pub fn golden_section_min(f: &impl Fn(f64) -> f64, mut lo: f64, mut hi: f64, tol: f64) -> (f64, f64) {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let mut x1 = hi - r * (hi - lo);
    let mut x2 = lo + r * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    while hi - lo > tol {
        if f1 < f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - r * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + r * (hi - lo);
            f2 = f(x2);
        }
    }
    let t = 0.5 * (lo + hi);
    (t, f(t))
}

/// What [`scan_golden_min`] searches over.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Domain {
    /// The interval `[lo, hi]`, both ends included.
    Interval,
    /// A circle of period `hi − lo`: the refinement may run over the ends,
    /// and the argument comes back in `[lo, hi)`.
    Periodic,
}

/// Global minimum `(x, f(x))` of a smooth `f` with few extrema: `samples`
/// equal steps scanned, then [`golden_section_min`] to `tol` within a step
/// either side of the best sample. The steps must be finer than the
/// narrowest basin of `f`.
pub fn scan_golden_min(
    f: impl Fn(f64) -> f64,
    lo: f64,
    hi: f64,
    samples: usize,
    tol: f64,
    domain: Domain,
) -> (f64, f64) {
    let step = (hi - lo) / samples as f64;
    let last = match domain {
        Domain::Interval => samples,
        Domain::Periodic => samples - 1,
    };
    let best = (0..=last)
        .map(|i| lo + i as f64 * step)
        .map(|x| (x, f(x)))
        .fold((lo, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    let (a, b) = match domain {
        Domain::Interval => ((best.0 - step).max(lo), (best.0 + step).min(hi)),
        Domain::Periodic => (best.0 - step, best.0 + step),
    };
    let refined = golden_section_min(&f, a, b, tol);
    let out = if refined.1 < best.1 { refined } else { best };
    match domain {
        Domain::Interval => out,
        Domain::Periodic => (lo + (out.0 - lo).rem_euclid(hi - lo), out.1),
    }
}

/// Minimise `f` over R² from `start` by Nelder–Mead, with an initial
/// simplex of side `h` along the axes, until the simplex is within `tol`
/// in both coordinates (or after 2000 steps).
pub fn nelder_mead(f: impl Fn([f64; 2]) -> f64, start: [f64; 2], h: f64, tol: f64) -> [f64; 2] {
    let mut s: [([f64; 2], f64); 3] = [start, [start[0] + h, start[1]], [start[0], start[1] + h]].map(|x| (x, f(x)));
    for _ in 0..2000 {
        s.sort_by(|a, b| a.1.total_cmp(&b.1));
        let size = (1..3)
            .map(|i| (s[i].0[0] - s[0].0[0]).abs().max((s[i].0[1] - s[0].0[1]).abs()))
            .fold(0.0, f64::max);
        if size < tol {
            break;
        }
        let centre = [(s[0].0[0] + s[1].0[0]) / 2.0, (s[0].0[1] + s[1].0[1]) / 2.0];
        let along = |a: f64| [0, 1].map(|i| centre[i] + a * (s[2].0[i] - centre[i]));
        let r = along(-1.0);
        let fr = f(r);
        if fr < s[0].1 {
            let e = along(-2.0);
            let fe = f(e);
            s[2] = if fe < fr { (e, fe) } else { (r, fr) };
        } else if fr < s[1].1 {
            s[2] = (r, fr);
        } else {
            let c = if fr < s[2].1 { along(-0.5) } else { along(0.5) };
            let fc = f(c);
            if fc < s[2].1.min(fr) {
                s[2] = (c, fc);
            } else {
                let best = s[0].0;
                for v in &mut s[1..] {
                    v.0 = [0, 1].map(|i| best[i] + 0.5 * (v.0[i] - best[i]));
                    v.1 = f(v.0);
                }
            }
        }
    }
    s.sort_by(|a, b| a.1.total_cmp(&b.1));
    s[0].0
}

/// A root of `f` in the bracket `[lo, hi]`, given `f(lo)` (`f(hi)` has the
/// other sign), by Newton's method safeguarded by bisection: each step
/// keeps the half of the bracket where the sign changes (`f(x)` with the
/// sign of `f(lo)`, zero counting as positive, replaces `lo`), then takes
/// the Newton step `x − f(x)/f′(x)` when `df` is given and the step stays
/// inside the bracket, else the bracket's midpoint. From `start`; stops at
/// an `x` with `|f(x)| ≤ tol` when there is a `tol`, else returns the next
/// step after `max_steps`. Without `df` this is plain bisection.
pub fn newton_bisection(
    f: impl Fn(f64) -> f64,
    df: Option<&dyn Fn(f64) -> f64>,
    (mut lo, f_lo): (f64, f64),
    mut hi: f64,
    start: f64,
    tol: Option<f64>,
    max_steps: usize,
) -> f64 {
    let mut x = start;
    for _ in 0..max_steps {
        let fx = f(x);
        if tol.is_some_and(|tol| fx.abs() <= tol) {
            break;
        }
        if fx.signum() == f_lo.signum() {
            lo = x
        } else {
            hi = x
        }
        let newton = df.map(|df| x - fx / df(x)).filter(|n| *n > lo && *n < hi);
        x = newton.unwrap_or(0.5 * (lo + hi));
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scans_find_the_global_minimum_on_intervals_and_circles() {
        // Two basins on [0, 1]; the deeper one at 0.8.
        let f = |x: f64| (x - 0.2).powi(2).min((x - 0.8).powi(2) - 0.01);
        let (x, v) = scan_golden_min(f, 0.0, 1.0, 64, 1e-12, Domain::Interval);
        assert!((x - 0.8).abs() < 1e-6 && (v + 0.01).abs() < 1e-12, "{x} {v}");
        // At an end of an interval.
        let (x, _) = scan_golden_min(|x| x, 0.0, 1.0, 64, 1e-12, Domain::Interval);
        assert_eq!(x, 0.0);
        // Across the seam of a circle: the minimum of cos(x − 0.01 + π) is at
        // x = 0.01 − π ≡ π + 0.01 in [0, 2π).
        let tau = std::f64::consts::TAU;
        let (x, _) = scan_golden_min(|x: f64| (x - 0.01).cos(), 0.0, tau, 72, 1e-11, Domain::Periodic);
        assert!((x - (std::f64::consts::PI + 0.01)).abs() < 1e-5, "{x}");
        let (x, _) = scan_golden_min(|x: f64| -(x + 0.001).cos(), 0.0, tau, 72, 1e-12, Domain::Periodic);
        assert!((x - (tau - 0.001)).abs() < 1e-5 && x < tau, "{x}");
    }

    #[test]
    fn newton_bisection_converges_with_and_without_a_derivative() {
        let f = |x: f64| x * x * x - 2.0;
        let root = 2f64.cbrt();
        let newton = newton_bisection(f, Some(&|x: f64| 3.0 * x * x), (0.0, -2.0), 2.0, 1.0, Some(1e-15), 100);
        assert!((newton - root).abs() < 1e-15, "{newton}");
        let bisection = newton_bisection(f, None, (0.0, -2.0), 2.0, 1.0, None, 80);
        assert!((bisection - root).abs() <= 4.0 * f64::EPSILON, "{bisection}");
        // A decreasing function: the bracket follows the sign of f(lo).
        let g = |x: f64| 1.0 - x;
        assert_eq!(newton_bisection(g, None, (0.0, 1.0), 3.0, 1.5, Some(0.0), 200), 1.0);
    }

    #[test]
    fn nelder_mead_finds_a_kinked_minimum() {
        let x = nelder_mead(
            |x| (x[0] - 1.0).abs() + 3.0 * (x[1] + 0.5).abs(),
            [0.0, 0.0],
            0.17,
            1e-12,
        );
        assert!((x[0] - 1.0).abs() < 1e-9 && (x[1] + 0.5).abs() < 1e-9, "{x:?}");
    }
}
