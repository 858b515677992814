//! PNG figures with plotters, mirroring the paper's Figures 2.2-2.5 and
//! 3.2-3.7. The font is embedded (DejaVu Sans, see `assets/`) so that no
//! system font library is needed.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

/// Errors of figure drawing.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The backend failed (file, encoding).
    #[error("plotting {path}: {detail}")]
    Backend { path: String, detail: String },
}

static FONT: Once = Once::new();

fn ensure_font() {
    FONT.call_once(|| {
        // An invalid embedded font would only lose the labels, never the
        // data; the bytes are a fixed asset checked by the plot tests.
        let _ = register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../assets/DejaVuSans.ttf"),
        );
    });
}

/// A named curve of (x, y) points.
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Points.
    pub points: &'a [(f64, f64)],
}

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

fn range(series: &[Series<'_>], pick: impl Fn(&(f64, f64)) -> f64) -> (f64, f64) {
    let (lo, hi) = series
        .iter()
        .flat_map(|s| s.points.iter().map(&pick))
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1.0)
    };
    (lo - pad, hi + pad)
}

fn backend_error(path: &Path, e: impl std::fmt::Display) -> PlotError {
    PlotError::Backend {
        path: path.display().to_string(),
        detail: e.to_string(),
    }
}

/// A line chart of several series; `circles` (centre x, centre y, radius)
/// are drawn as outlines (the ball's obstacles), and `equal_aspect` keeps
/// one unit the same length on both axes (paths in the plane).
pub fn line_chart(
    path: &Path,
    title: &str,
    labels: (&str, &str),
    series: &[Series<'_>],
    circles: &[(f64, f64, f64)],
    equal_aspect: bool,
) -> Result<(), PlotError> {
    ensure_font();
    let size = if equal_aspect { (700, 700) } else { (900, 500) };
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| backend_error(path, e))?;
    let (mut xr, mut yr) = (range(series, |p| p.0), range(series, |p| p.1));
    for (cx, cy, r) in circles {
        xr = (xr.0.min(cx - r), xr.1.max(cx + r));
        yr = (yr.0.min(cy - r), yr.1.max(cy + r));
    }
    if equal_aspect {
        let half = 0.5 * (xr.1 - xr.0).max(yr.1 - yr.0);
        let (mx, my) = (0.5 * (xr.0 + xr.1), 0.5 * (yr.0 + yr.1));
        xr = (mx - half, mx + half);
        yr = (my - half, my + half);
    }
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(|e| backend_error(path, e))?;
    chart
        .configure_mesh()
        .x_desc(labels.0)
        .y_desc(labels.1)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| backend_error(path, e))?;
    for (cx, cy, r) in circles {
        let outline: Vec<(f64, f64)> = (0..=200)
            .map(|k| {
                let a = 2.0 * std::f64::consts::PI * k as f64 / 200.0;
                (cx + r * a.cos(), cy + r * a.sin())
            })
            .collect();
        chart
            .draw_series(LineSeries::new(outline, BLACK.stroke_width(2)))
            .map_err(|e| backend_error(path, e))?;
    }
    for (k, s) in series.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                s.points.iter().copied(),
                color.stroke_width(2),
            ))
            .map_err(|e| backend_error(path, e))?
            .label(s.label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    if series.len() > 1 {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| backend_error(path, e))?;
    }
    root.present().map_err(|e| backend_error(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_a_png() {
        let dir = std::env::temp_dir().join(format!("contbvp-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
        let path = dir.join("t.png");
        let pts: Vec<(f64, f64)> = (0..50)
            .map(|k| (k as f64, (k as f64 / 5.0).sin()))
            .collect();
        line_chart(
            &path,
            "test",
            ("t", "y"),
            &[Series {
                label: "sin",
                points: &pts,
            }],
            &[(10.0, 0.0, 2.0)],
            false,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let bytes = std::fs::read(&path).unwrap_or_default();
        assert!(bytes.len() > 1000 && bytes.starts_with(&[0x89, b'P', b'N', b'G']));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
