//! SVG plots of a camera path, as in the thesis' figures: the spin `ω₁(t)`
//! of the Euler–Rodrigues frame against the camera's frame, the horizon
//! tilt, and a three-view drawing of the path with its frames.

use crate::path::CameraPath;
use glam::DVec3;
use std::fmt::Write;

/// Samples along the path for the three-view drawing.
const SAMPLES: usize = 400;
/// Frames drawn along the path in the three-view drawing.
const FRAMES_DRAWN: usize = 16;
const W: f64 = 720.0;
const H: f64 = 380.0;
/// The chart's plot area: room on the left for tick labels, on the right
/// for the legend, so that neither sits on a curve.
const PLOT_LEFT: f64 = 78.0;
const PLOT_RIGHT: f64 = W - 190.0;
const PLOT_TOP: f64 = 46.0;
const PLOT_BOTTOM: f64 = H - 52.0;

/// One curve of a chart: its name, colour and `(x, y)` points.
struct Series<'a> {
    name: &'a str,
    colour: &'a str,
    points: Vec<(f64, f64)>,
}

/// Tick positions covering `[lo, hi]` at a step of 1, 2 or 5 × 10ᵏ giving
/// about five ticks, and the decimals the step needs.
fn ticks(lo: f64, hi: f64) -> (Vec<f64>, usize) {
    let raw = (hi - lo) / 5.0;
    let power = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * power)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * power);
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let first = (lo / step).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    ((first..=last).map(|k| k as f64 * step).collect(), decimals)
}

/// A line chart with ticked, labelled axes, grid lines and the legend
/// beside the plot area.
fn chart(title: &str, x_label: &str, y_label: &str, series: &[Series]) -> String {
    let xs = series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let (x_lo, x_hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let (x_lo, x_hi) = if x_hi - x_lo < 1e-12 {
        (x_lo - 1.0, x_hi + 1.0)
    } else {
        (x_lo, x_hi)
    };
    let ys = series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
    let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    // A flat curve still gets a readable axis: ±1 around it, or around 0
    // when it is (numerically) zero.
    let (lo, hi) = if hi - lo < 1e-9 * (1.0 + hi.abs()) {
        (lo - 1.0, hi + 1.0)
    } else {
        (lo, hi)
    };
    let pad = 0.05 * (hi - lo);
    let (lo, hi) = (lo - pad, hi + pad);
    let x = |v: f64| PLOT_LEFT + (v - x_lo) / (x_hi - x_lo) * (PLOT_RIGHT - PLOT_LEFT);
    let y = |v: f64| PLOT_BOTTOM - (v - lo) / (hi - lo) * (PLOT_BOTTOM - PLOT_TOP);
    let mut s = header(title);
    let (y_ticks, y_dec) = ticks(lo, hi);
    for v in y_ticks {
        let (yy, shown) = (y(v), if v.abs() < 1e-12 { 0.0 } else { v });
        let _ = writeln!(
            s,
            r##"<path d="M{PLOT_LEFT} {yy:.1} H{PLOT_RIGHT}" stroke="{}"/><text x="{}" y="{:.1}" text-anchor="end" font-size="11">{shown:.y_dec$}</text>"##,
            if v.abs() < 1e-12 { "#999" } else { "#e4e4e4" },
            PLOT_LEFT - 5.0,
            yy + 4.0
        );
    }
    let (x_ticks, x_dec) = ticks(x_lo, x_hi);
    for v in x_ticks {
        let xx = x(v);
        let _ = writeln!(
            s,
            r##"<path d="M{xx:.1} {PLOT_BOTTOM} v5" stroke="black"/><text x="{xx:.1}" y="{}" text-anchor="middle" font-size="11">{v:.x_dec$}</text>"##,
            PLOT_BOTTOM + 18.0
        );
    }
    let _ = writeln!(
        s,
        r#"<path d="M{PLOT_LEFT} {PLOT_TOP} V{PLOT_BOTTOM} H{PLOT_RIGHT}" stroke="black" fill="none"/>"#
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle" font-size="12">{x_label}</text>"#,
        (PLOT_LEFT + PLOT_RIGHT) / 2.0,
        H - 14.0
    );
    let mid = (PLOT_TOP + PLOT_BOTTOM) / 2.0;
    let _ = writeln!(
        s,
        r#"<text x="18" y="{mid}" font-size="12" transform="rotate(-90 18 {mid})" text-anchor="middle">{y_label}</text>"#
    );
    for (i, Series { name, colour, points }) in series.iter().enumerate() {
        let d: String = points
            .iter()
            .enumerate()
            .map(|(k, &(t, v))| format!("{}{:.2} {:.2}", if k == 0 { "M" } else { " L" }, x(t), y(v)))
            .collect();
        let _ = writeln!(s, r#"<path d="{d}" stroke="{colour}" stroke-width="1.8" fill="none"/>"#);
        let ly = PLOT_TOP + 10.0 + 20.0 * i as f64;
        let _ = writeln!(
            s,
            r#"<path d="M{} {ly} h22" stroke="{colour}" stroke-width="2.5"/><text x="{}" y="{}" font-size="12">{name}</text>"#,
            PLOT_RIGHT + 14.0,
            PLOT_RIGHT + 42.0,
            ly + 4.0
        );
    }
    s + "</svg>\n"
}

fn header(title: &str) -> String {
    let title = escape(title);
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" viewBox=\"0 0 {W} {H}\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{}\" y=\"26\" text-anchor=\"middle\" font-size=\"15\">{title}</text>\n",
        W / 2.0
    )
}

/// Text made safe inside an SVG element (a scene name may hold `&` or `<`).
fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// Per frame `f`, `g(t_f)·dt/df` in degrees: a rate per unit `t` turned into
/// degrees per frame, with `dt/df` the central difference of the frames'
/// parameters (one-sided at the ends), as the frame timing spaces them.
fn per_frame(frame_ts: &[f64], g: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
    let n = frame_ts.len();
    (0..n)
        .map(|f| {
            let (a, b) = (f.saturating_sub(1), (f + 1).min(n - 1));
            let dt = if b > a {
                (frame_ts[b] - frame_ts[a]) / (b - a) as f64
            } else {
                0.0
            };
            (f as f64, (g(frame_ts[f]) * dt).to_degrees())
        })
        .collect()
}

/// The spin `ω₁` about the view axis of the Euler–Rodrigues frame and of
/// the camera's frame, in degrees per frame (as `check-roll` reports it) at
/// each frame, whose parameters are `frame_ts`; `name` titles the chart.
pub fn spin_svg(name: &str, path: &CameraPath, frame_ts: &[f64]) -> String {
    chart(
        &format!("{name}: spin about the view axis"),
        "frame",
        "spin ω₁ (°/frame)",
        &[
            Series {
                name: "Euler–Rodrigues frame",
                colour: "#d62728",
                points: per_frame(frame_ts, |t| path.erf_spin(t)),
            },
            Series {
                name: "camera frame",
                colour: "#1f77b4",
                points: per_frame(frame_ts, |t| path.spin(t)),
            },
        ],
    )
}

/// The camera's horizon tilt against world up (degrees) at each frame.
pub fn tilt_svg(name: &str, path: &CameraPath, frame_ts: &[f64]) -> String {
    chart(
        &format!("{name}: horizon tilt"),
        "frame",
        "tilt (°)",
        &[Series {
            name: "camera frame",
            colour: "#1f77b4",
            points: frame_ts
                .iter()
                .enumerate()
                .map(|(f, &t)| (f as f64, crate::roll::tilt(path.pose(t).orientation).to_degrees()))
                .collect(),
        }],
    )
}

/// Top, front and side views of the path with the object at the origin and
/// the camera frames (red: image right, green: image up, blue: towards the
/// object) at evenly spaced `t`.
pub fn three_view_svg(name: &str, path: &CameraPath) -> String {
    let points: Vec<DVec3> = (0..=SAMPLES)
        .map(|i| path.position(i as f64 / SAMPLES as f64))
        .collect();
    let extent = points.iter().fold(0.0f64, |m, p| m.max(p.abs().max_element())) * 1.15;
    type Projection = fn(DVec3) -> (f64, f64);
    let views: [(&str, Projection); 3] = [
        ("top (x right, z down)", |p| (p.x, p.z)),
        ("front (x right, y up)", |p| (p.x, -p.y)),
        ("side (z right, y up)", |p| (p.z, -p.y)),
    ];
    let cell = W / 3.0;
    let mut s = header(&format!("{name}: camera path and frames"));
    for (i, (colour, what)) in [
        ("#d62728", "image right"),
        ("#2ca02c", "image up"),
        ("#1f77b4", "view direction"),
    ]
    .into_iter()
    .enumerate()
    {
        let lx = W / 2.0 - 200.0 + 140.0 * i as f64;
        let _ = writeln!(
            s,
            r#"<path d="M{lx} {y} h22" stroke="{colour}" stroke-width="2.5"/><text x="{}" y="{}" font-size="12">{what}</text>"#,
            lx + 28.0,
            H - 18.0 + 4.0,
            y = H - 18.0
        );
    }
    for (v, (name, project)) in views.iter().enumerate() {
        let ox = cell * v as f64 + cell / 2.0;
        let oy = H / 2.0 + 15.0;
        let scale = (cell / 2.0 - 12.0) / extent;
        let map = |p: DVec3| {
            let (a, b) = project(p);
            (ox + a * scale, oy + b * scale)
        };
        let _ = writeln!(
            s,
            r#"<text x="{ox}" y="60" text-anchor="middle" font-size="12">{name}</text>"#
        );
        let _ = writeln!(s, r##"<circle cx="{ox}" cy="{oy}" r="4" fill="#555"/>"##);
        let d: String = points
            .iter()
            .enumerate()
            .map(|(k, &p)| {
                let (a, b) = map(p);
                format!("{}{a:.2} {b:.2}", if k == 0 { "M" } else { " L" })
            })
            .collect();
        let _ = writeln!(s, r#"<path d="{d}" stroke="black" stroke-width="1.2" fill="none"/>"#);
        for i in 0..=FRAMES_DRAWN {
            let pose = path.pose(i as f64 / FRAMES_DRAWN as f64);
            let length = 0.12 * extent;
            for (axis, colour) in [
                (pose.right(), "#d62728"),
                (pose.up(), "#2ca02c"),
                (pose.forward(), "#1f77b4"),
            ] {
                let (a, b) = map(pose.position);
                let (c, d) = map(pose.position + axis * length);
                let _ = writeln!(
                    s,
                    r#"<path d="M{a:.2} {b:.2} L{c:.2} {d:.2}" stroke="{colour}" stroke-width="1.2"/>"#
                );
            }
        }
    }
    s + "</svg>\n"
}
