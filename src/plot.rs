//! SVG plots of a camera path, as in the thesis' figures: the spin `ω₁(t)`
//! of the Euler–Rodrigues frame against the camera's frame, the horizon
//! tilt, and a three-view drawing of the path with its frames.

use crate::path::CameraPath;
use glam::DVec3;
use std::fmt::Write;

/// Samples along the path for the curves.
const SAMPLES: usize = 400;
/// Frames drawn along the path in the three-view drawing.
const FRAMES_DRAWN: usize = 16;
const W: f64 = 640.0;
const H: f64 = 360.0;
const MARGIN: f64 = 50.0;

/// One curve of a chart: its name, colour and `(t, value)` points.
struct Series<'a> {
    name: &'a str,
    colour: &'a str,
    points: Vec<(f64, f64)>,
}

/// A line chart of named series over `t ∈ [0, 1]`.
fn chart(title: &str, y_label: &str, series: &[Series]) -> String {
    let values = series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let (lo, hi) = if hi - lo < 1e-9 { (lo - 1.0, hi + 1.0) } else { (lo, hi) };
    let x = |t: f64| MARGIN + t * (W - 2.0 * MARGIN);
    let y = |v: f64| H - MARGIN - (v - lo) / (hi - lo) * (H - 2.0 * MARGIN);
    let mut s = header(title);
    // Axes with end labels.
    let _ = writeln!(
        s,
        r#"<path d="M{l} {t} V{b} H{r}" stroke="black" fill="none"/>"#,
        l = MARGIN,
        t = MARGIN,
        b = H - MARGIN,
        r = W - MARGIN
    );
    for (v, label) in [(lo, lo), (hi, hi)] {
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{:.1}" text-anchor="end" font-size="11">{label:.4}</text>"#,
            MARGIN - 4.0,
            y(v) + 4.0
        );
    }
    if lo < 0.0 && hi > 0.0 {
        let _ = writeln!(
            s,
            r##"<path d="M{} {:.1} H{}" stroke="#bbb" stroke-dasharray="4 3"/>"##,
            MARGIN,
            y(0.0),
            W - MARGIN
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle" font-size="12">t</text>"#,
        W / 2.0,
        H - 15.0
    );
    let _ = writeln!(
        s,
        r#"<text x="14" y="{}" font-size="12" transform="rotate(-90 14 {})" text-anchor="middle">{y_label}</text>"#,
        H / 2.0,
        H / 2.0
    );
    for (i, Series { name, colour, points }) in series.iter().enumerate() {
        let d: String = points
            .iter()
            .enumerate()
            .map(|(k, &(t, v))| format!("{}{:.2} {:.2}", if k == 0 { "M" } else { " L" }, x(t), y(v)))
            .collect();
        let _ = writeln!(s, r#"<path d="{d}" stroke="{colour}" stroke-width="1.8" fill="none"/>"#);
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" fill="{colour}" font-size="12">{name}</text>"#,
            W - MARGIN - 180.0,
            MARGIN + 16.0 * i as f64
        );
    }
    s + "</svg>\n"
}

fn header(title: &str) -> String {
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" viewBox=\"0 0 {W} {H}\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{}\" y=\"24\" text-anchor=\"middle\" font-size=\"14\">{title}</text>\n",
        W / 2.0
    )
}

fn samples(f: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
    (0..=SAMPLES)
        .map(|i| i as f64 / SAMPLES as f64)
        .map(|t| (t, f(t)))
        .collect()
}

/// `ω₁(t)` of the ERF and of the camera's frame (radians per unit t).
pub fn spin_svg(path: &CameraPath) -> String {
    chart(
        "Spin about the view axis",
        "ω₁ (rad per unit t)",
        &[
            Series {
                name: "Euler–Rodrigues frame",
                colour: "#d62728",
                points: samples(|t| path.erf_spin(t)),
            },
            Series {
                name: "camera frame",
                colour: "#1f77b4",
                points: samples(|t| path.spin(t)),
            },
        ],
    )
}

/// The camera's horizon tilt against world up (degrees).
pub fn tilt_svg(path: &CameraPath) -> String {
    chart(
        "Horizon tilt",
        "tilt (degrees)",
        &[Series {
            name: "camera frame",
            colour: "#1f77b4",
            points: samples(|t| crate::roll::tilt(path.pose(t).orientation).to_degrees()),
        }],
    )
}

/// Top, front and side views of the path with the object at the origin and
/// the camera frames (red: image right, green: image up, blue: towards the
/// object) at evenly spaced `t`.
pub fn three_view_svg(path: &CameraPath) -> String {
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
    let mut s = header("Camera path and frames");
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
