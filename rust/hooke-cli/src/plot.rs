//! Log-log SVG plots for the studies, written by hand (no plotting dependency).

use std::fmt::Write;

/// One curve (or scatter) of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    /// (x, y); non-positive or non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    pub color: &'static str,
    /// Dashed line (f32 curves).
    pub dashed: bool,
    /// Draw the line through the points (false: markers only).
    pub line: bool,
    /// Marker shape: "circle", "square" or "none".
    pub marker: &'static str,
    /// Points to ring in black (the Pareto front), by index into `points`.
    pub rings: Vec<bool>,
}

impl Series {
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, color: &'static str) -> Self {
        Self { label: label.into(), points, color, dashed: false, line: true, marker: "circle", rings: Vec::new() }
    }
}

/// One log-log panel.
#[derive(Clone, Debug)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Extra legend lines (e.g. what a ring means).
    pub notes: Vec<String>,
    /// Vertical reference lines at these x values, with a label (e.g. 1x real time).
    pub v_lines: Vec<(f64, String)>,
}

/// Colours for integrators, in `IntegratorKind::ALL` order, then more for variants.
pub const COLORS: [&str; 12] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f",
    "#393b79", "#637939",
];

const PANEL_W: f64 = 520.0;
const PANEL_H: f64 = 400.0;
const MARGIN_L: f64 = 70.0;
const MARGIN_R: f64 = 20.0;
const MARGIN_T: f64 = 40.0;
const MARGIN_B: f64 = 55.0;
const LEGEND_H: f64 = 18.0;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The decade range `[10^lo, 10^hi]` that holds every value (at least one decade).
fn decades(values: impl Iterator<Item = f64>) -> (i32, i32) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v.log10());
        hi = hi.max(v.log10());
    }
    if !lo.is_finite() {
        return (0, 1);
    }
    let (a, mut b) = (lo.floor() as i32, hi.ceil() as i32);
    if b <= a {
        b = a + 1;
    }
    (a, b)
}

/// Renders panels side by side into one SVG document.
pub fn render(title: &str, panels: &[Panel]) -> String {
    let legend_rows = panels.iter().map(|p| p.series.len() + p.notes.len()).max().unwrap_or(0) as f64;
    let width = PANEL_W * panels.len() as f64;
    let height = 30.0 + PANEL_H + legend_rows * LEGEND_H + 10.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ =
        writeln!(s, r#"<text x="{}" y="20" text-anchor="middle" font-size="15">{}</text>"#, width / 2.0, esc(title));
    for (i, p) in panels.iter().enumerate() {
        panel(&mut s, PANEL_W * i as f64, 30.0, p);
    }
    s.push_str("</svg>\n");
    s
}

fn panel(s: &mut String, ox: f64, oy: f64, p: &Panel) {
    let pts = || p.series.iter().flat_map(|se| se.points.iter().copied());
    let (xa, xb) = decades(pts().map(|q| q.0).chain(p.v_lines.iter().map(|l| l.0)));
    let (ya, yb) = decades(pts().map(|q| q.1));
    let (x0, x1) = (ox + MARGIN_L, ox + PANEL_W - MARGIN_R);
    let (y0, y1) = (oy + MARGIN_T, oy + PANEL_H - MARGIN_B);
    let sx = |x: f64| x0 + (x.log10() - xa as f64) / (xb - xa) as f64 * (x1 - x0);
    let sy = |y: f64| y1 - (y.log10() - ya as f64) / (yb - ya) as f64 * (y1 - y0);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle" font-size="13">{}</text>"#,
        (x0 + x1) / 2.0,
        oy + 22.0,
        esc(&p.title)
    );
    let _ = writeln!(
        s,
        r##"<rect x="{x0}" y="{y0}" width="{}" height="{}" fill="none" stroke="#444"/>"##,
        x1 - x0,
        y1 - y0
    );
    // Decade grid and labels.
    for d in xa..=xb {
        let x = sx(10f64.powi(d));
        let _ = writeln!(s, r##"<line x1="{x}" y1="{y0}" x2="{x}" y2="{y1}" stroke="#ddd"/>"##);
        let _ = writeln!(s, r#"<text x="{x}" y="{}" text-anchor="middle">1e{d}</text>"#, y1 + 16.0);
    }
    for d in ya..=yb {
        let y = sy(10f64.powi(d));
        let _ = writeln!(s, r##"<line x1="{x0}" y1="{y}" x2="{x1}" y2="{y}" stroke="#ddd"/>"##);
        let _ = writeln!(s, r#"<text x="{}" y="{}" text-anchor="end">1e{d}</text>"#, x0 - 5.0, y + 4.0);
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
        (x0 + x1) / 2.0,
        y1 + 36.0,
        esc(&p.x_label)
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle" transform="rotate(-90 {} {})">{}</text>"#,
        ox + 16.0,
        (y0 + y1) / 2.0,
        ox + 16.0,
        (y0 + y1) / 2.0,
        esc(&p.y_label)
    );
    for (x, label) in &p.v_lines {
        if x.is_finite() && *x > 0.0 {
            let x = sx(*x);
            let _ =
                writeln!(s, r##"<line x1="{x}" y1="{y0}" x2="{x}" y2="{y1}" stroke="#000" stroke-dasharray="3 3"/>"##);
            let _ = writeln!(s, r#"<text x="{}" y="{}" font-size="11">{}</text>"#, x + 4.0, y0 + 14.0, esc(label));
        }
    }
    let ok = |q: &(f64, f64)| q.0.is_finite() && q.1.is_finite() && q.0 > 0.0 && q.1 > 0.0;
    for se in &p.series {
        let good: Vec<(usize, (f64, f64))> = se.points.iter().copied().enumerate().filter(|(_, q)| ok(q)).collect();
        if se.line && good.len() > 1 {
            let path: Vec<String> = good.iter().map(|(_, q)| format!("{:.1},{:.1}", sx(q.0), sy(q.1))).collect();
            let dash = if se.dashed { r#" stroke-dasharray="6 4""# } else { "" };
            let _ = writeln!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="1.6"{dash}/>"#,
                path.join(" "),
                se.color
            );
        }
        for (i, q) in &good {
            let (x, y) = (sx(q.0), sy(q.1));
            match se.marker {
                "square" => {
                    let _ = writeln!(
                        s,
                        r#"<rect x="{:.1}" y="{:.1}" width="7" height="7" fill="white" stroke="{}" stroke-width="1.5"/>"#,
                        x - 3.5,
                        y - 3.5,
                        se.color
                    );
                }
                "none" => {}
                _ => {
                    let fill = if se.dashed { "white" } else { se.color };
                    let _ = writeln!(
                        s,
                        r#"<circle cx="{x:.1}" cy="{y:.1}" r="3" fill="{fill}" stroke="{}" stroke-width="1.2"/>"#,
                        se.color
                    );
                }
            }
            if se.rings.get(*i).copied().unwrap_or(false) {
                let _ = writeln!(
                    s,
                    r#"<circle cx="{x:.1}" cy="{y:.1}" r="6.5" fill="none" stroke="black" stroke-width="1.2"/>"#
                );
            }
        }
    }
    // Legend below the panel.
    let mut ly = oy + PANEL_H + 4.0;
    for se in &p.series {
        let dash = if se.dashed { r#" stroke-dasharray="6 4""# } else { "" };
        let _ = writeln!(
            s,
            r#"<line x1="{}" y1="{ly}" x2="{}" y2="{ly}" stroke="{}" stroke-width="2"{dash}/>"#,
            x0,
            x0 + 26.0,
            se.color
        );
        let _ = writeln!(s, r#"<text x="{}" y="{}">{}</text>"#, x0 + 32.0, ly + 4.0, esc(&se.label));
        ly += LEGEND_H;
    }
    for n in &p.notes {
        let _ = writeln!(s, r#"<text x="{x0}" y="{}">{}</text>"#, ly + 4.0, esc(n));
        ly += LEGEND_H;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_a_wellformed_document_and_skips_bad_points() {
        let mut se = Series::new("a <b>", vec![(1e-3, 1e-6), (2e-3, f64::NAN), (4e-3, 1e-4)], COLORS[0]);
        se.rings = vec![true, false, false];
        let svg = render(
            "t",
            &[Panel {
                title: "p".into(),
                x_label: "x".into(),
                y_label: "y".into(),
                series: vec![se],
                notes: vec!["ring".into()],
                v_lines: vec![(2e-3, "mark".into())],
            }],
        );
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("a &lt;b&gt;"));
        assert_eq!(svg.matches("<circle").count(), 3, "two markers and one ring");
        assert!(!svg.contains("NaN"));
        assert!(svg.contains(">mark</text>"), "the reference line is labelled");
    }

    #[test]
    fn decades_cover_the_data() {
        assert_eq!(decades([3e-5, 2e-2].into_iter()), (-5, -1));
        assert_eq!(decades([f64::NAN].into_iter()), (0, 1));
    }
}
