//! PNG figures with plotters, mirroring the paper's Figures 2.2-2.5 and
//! 3.2-3.7. The font is embedded (DejaVu Sans, see `assets/`) so that no
//! system font library is needed.

use std::path::Path;
use std::sync::Once;

use continuation::{Branch, BranchPoint, PointKind};
use plotters::coord::types::RangedCoordf64;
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

const COLORS: [RGBColor; 9] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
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

type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The chart on `root` with its caption, axes and labels over the ranges.
fn axes<'a, 'b>(
    root: &'a DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>,
    path: &Path,
    title: &str,
    labels: (&str, &str),
    xr: (f64, f64),
    yr: (f64, f64),
) -> Result<Chart<'a, 'b>, PlotError> {
    let mut chart = ChartBuilder::on(root)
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
    Ok(chart)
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
    let mut chart = axes(&root, path, title, labels, xr, yr)?;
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

/// One branch of a bifurcation diagram: `measure` of each point (a norm,
/// a value of the solution) against λ.
pub struct DiagramBranch<'a> {
    /// Legend label.
    pub label: &'a str,
    /// The branch.
    pub branch: &'a Branch,
    /// The quantity on the vertical axis.
    pub measure: &'a dyn Fn(&BranchPoint) -> f64,
}

/// The marker of a special point's kind, and its legend label; None for
/// regular points.
fn marker(kind: PointKind) -> Option<(&'static str, RGBColor)> {
    match kind {
        PointKind::Regular => None,
        PointKind::Fold => Some(("turning point", RGBColor(0, 0, 0))),
        PointKind::Bifurcation => Some(("branch point", RGBColor(214, 39, 40))),
        PointKind::Cusp => Some(("cusp", RGBColor(148, 103, 189))),
        PointKind::Lambda | PointKind::Monitor => Some(("user point", RGBColor(127, 127, 127))),
    }
}

/// A bifurcation diagram in one call: every branch's regular points joined
/// in order, and its special points marked by kind (turning points as
/// triangles, branch points as filled circles, cusps as crosses, λ and
/// monitor points as small circles), with a legend of both.
pub fn bifurcation_diagram(
    path: &Path,
    title: &str,
    labels: (&str, &str),
    branches: &[DiagramBranch<'_>],
) -> Result<(), PlotError> {
    ensure_font();
    let curves: Vec<Vec<(f64, f64)>> = branches
        .iter()
        .map(|b| {
            b.branch
                .points
                .iter()
                .chain(&b.branch.special)
                .map(|p| (p.lambda, (b.measure)(p)))
                .collect()
        })
        .collect();
    let all: Vec<Series<'_>> = curves
        .iter()
        .map(|points| Series { label: "", points })
        .collect();
    let (xr, yr) = (range(&all, |p| p.0), range(&all, |p| p.1));
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| backend_error(path, e))?;
    let mut chart = axes(&root, path, title, labels, xr, yr)?;
    for (k, b) in branches.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        let line: Vec<(f64, f64)> = b
            .branch
            .points
            .iter()
            .map(|p| (p.lambda, (b.measure)(p)))
            .collect();
        chart
            .draw_series(LineSeries::new(line, color.stroke_width(2)))
            .map_err(|e| backend_error(path, e))?
            .label(b.label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    let mut seen: Vec<PointKind> = Vec::new();
    for b in branches {
        for p in &b.branch.special {
            let Some((label, color)) = marker(p.kind) else {
                continue;
            };
            let shape = match p.kind {
                PointKind::Fold => MarkerShape::Triangle,
                PointKind::Cusp => MarkerShape::Cross,
                PointKind::Bifurcation => MarkerShape::Circle,
                _ => MarkerShape::Dot,
            };
            let first = !seen.contains(&p.kind);
            if first {
                seen.push(p.kind);
            }
            let at = (p.lambda, (b.measure)(p));
            draw_marker(&mut chart, path, at, shape, color, first.then_some(label))?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| backend_error(path, e))?;
    root.present().map_err(|e| backend_error(path, e))
}

/// A curve of a [`styled_chart`]: its colour (an index into the palette)
/// and whether it is dashed (unstable solutions, by convention).
pub struct StyledSeries<'a> {
    /// Legend label; an empty label leaves the curve out of the legend.
    pub label: &'a str,
    /// Points, joined in order.
    pub points: &'a [(f64, f64)],
    /// Palette index.
    pub color: usize,
    /// Dashed instead of solid.
    pub dashed: bool,
}

/// The shape of a [`Marker`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MarkerShape {
    /// A filled circle.
    Circle,
    /// A filled triangle.
    Triangle,
    /// A cross.
    Cross,
    /// A small outlined circle.
    Dot,
}

/// One special point's marker on `chart`, and its legend entry (a filled
/// circle of its colour) when `label` is given.
fn draw_marker(
    chart: &mut Chart<'_, '_>,
    path: &Path,
    at: (f64, f64),
    shape: MarkerShape,
    color: RGBColor,
    label: Option<&str>,
) -> Result<(), PlotError> {
    let style = color.filled();
    let drawn = match shape {
        MarkerShape::Circle => {
            chart.draw_series(std::iter::once(Circle::new(at, 6, style).into_dyn()))
        }
        MarkerShape::Triangle => chart.draw_series(std::iter::once(
            TriangleMarker::new(at, 7, style).into_dyn(),
        )),
        MarkerShape::Cross => chart.draw_series(std::iter::once(
            Cross::new(at, 7, color.stroke_width(3)).into_dyn(),
        )),
        MarkerShape::Dot => chart.draw_series(std::iter::once(
            Circle::new(at, 3, color.stroke_width(1)).into_dyn(),
        )),
    }
    .map_err(|e| backend_error(path, e))?;
    if let Some(label) = label {
        drawn
            .label(label)
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, color.filled()));
    }
    Ok(())
}

/// A labelled special point of a [`styled_chart`].
pub struct Marker<'a> {
    /// Legend label (one legend entry per distinct label).
    pub label: &'a str,
    /// Where.
    pub at: (f64, f64),
    /// Shape.
    pub shape: MarkerShape,
    /// Palette index.
    pub color: usize,
}

/// A line chart whose curves are solid or dashed, with marked points (a
/// bifurcation diagram with stable solid, unstable dashed, and its special
/// points).
pub fn styled_chart(
    path: &Path,
    title: &str,
    labels: (&str, &str),
    series: &[StyledSeries<'_>],
    markers: &[Marker<'_>],
) -> Result<(), PlotError> {
    ensure_font();
    let all: Vec<Series<'_>> = series
        .iter()
        .map(|s| Series {
            label: s.label,
            points: s.points,
        })
        .collect();
    let root = BitMapBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| backend_error(path, e))?;
    let (mut xr, mut yr) = (range(&all, |p| p.0), range(&all, |p| p.1));
    for m in markers {
        if m.at.0.is_finite() && m.at.1.is_finite() {
            xr = (xr.0.min(m.at.0), xr.1.max(m.at.0));
            yr = (yr.0.min(m.at.1), yr.1.max(m.at.1));
        }
    }
    let mut chart = axes(&root, path, title, labels, xr, yr)?;
    for s in series {
        let color = COLORS[s.color % COLORS.len()];
        let style = color.stroke_width(2);
        let points = s
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        let drawn = if s.dashed {
            chart.draw_series(DashedLineSeries::new(points, 8, 5, style))
        } else {
            chart.draw_series(LineSeries::new(points, style))
        }
        .map_err(|e| backend_error(path, e))?;
        if !s.label.is_empty() {
            let dashed = s.dashed;
            drawn.label(s.label).legend(move |(x, y)| {
                let end = if dashed { x + 8 } else { x + 20 };
                PathElement::new(vec![(x, y), (end, y)], color.stroke_width(2))
            });
        }
    }
    let mut seen: Vec<&str> = Vec::new();
    for m in markers {
        let first = !seen.contains(&m.label);
        if first {
            seen.push(m.label);
        }
        let color = COLORS[m.color % COLORS.len()];
        draw_marker(
            &mut chart,
            path,
            m.at,
            m.shape,
            color,
            first.then_some(m.label),
        )?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| backend_error(path, e))?;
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
