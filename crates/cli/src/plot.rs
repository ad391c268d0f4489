//! Figures as data, drawn to SVG and PNG with plotters and a bundled font.

use operant_sim::Scenario;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One line of a line chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Palette index.
    pub color: usize,
}

/// A shaded band between two curves (e.g. min and max over trials).
#[derive(Debug, Clone)]
pub struct Band {
    /// Legend label.
    pub label: String,
    /// (x, low, high).
    pub points: Vec<(f64, f64, f64)>,
    /// Palette index.
    pub color: usize,
}

/// A path drawn in an arena.
#[derive(Debug, Clone)]
pub struct Path2 {
    /// Legend label.
    pub label: String,
    /// (x, y) in metres.
    pub points: Vec<(f64, f64)>,
    /// Palette index.
    pub color: usize,
}

/// What to draw.
#[derive(Debug, Clone)]
pub enum Figure {
    /// Lines and bands over shared axes, with optional horizontal reference lines.
    Lines {
        /// Caption.
        title: String,
        /// X axis label.
        x_label: String,
        /// Y axis label.
        y_label: String,
        /// Lines.
        series: Vec<Series>,
        /// Shaded bands.
        bands: Vec<Band>,
        /// Dashed horizontal lines (y, label).
        hlines: Vec<(f64, String)>,
    },
    /// A matrix as coloured cells: `values[row][col]`, diverging around 0.
    Heatmap {
        /// Caption.
        title: String,
        /// X axis (columns) label.
        x_label: String,
        /// Y axis (rows) label.
        y_label: String,
        /// Row-major values.
        values: Vec<Vec<f64>>,
        /// Column tick labels.
        x_ticks: Vec<String>,
        /// Row tick labels.
        y_ticks: Vec<String>,
    },
    /// The arena seen from above with paths and marked points.
    Arena {
        /// Caption.
        title: String,
        /// Walls, obstacles and static lights.
        scenario: Scenario,
        /// Paths.
        paths: Vec<Path2>,
        /// Marked points (x, y, palette index).
        marks: Vec<(f64, f64, usize)>,
    },
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(127, 127, 127),
];

fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let font: &'static [u8] = include_bytes!("../assets/DejaVuSans.ttf");
        // A bundled, valid font: failure here is a build defect, not bad input.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, font);
    });
}

type DrawResult = Result<(), String>;

fn e<T: std::fmt::Debug>(x: T) -> String {
    format!("{x:?}")
}

/// Write `stem.svg` and `stem.png` (each through a temporary file and a rename).
pub fn save(fig: &Figure, stem: &Path) -> Result<(), String> {
    register_font();
    let size = match fig {
        Figure::Arena { .. } => (640, 640),
        _ => SIZE,
    };
    let svg = stem.with_extension("svg");
    let svg_tmp = stem.with_extension("tmp.svg");
    {
        let root = SVGBackend::new(&svg_tmp, size).into_drawing_area();
        draw(fig, &root)?;
        root.present().map_err(e)?;
    }
    std::fs::rename(&svg_tmp, &svg).map_err(|x| format!("{}: {x}", svg.display()))?;
    let png = stem.with_extension("png");
    let png_tmp = stem.with_extension("tmp.png");
    {
        let root = BitMapBackend::new(&png_tmp, size).into_drawing_area();
        draw(fig, &root)?;
        root.present().map_err(e)?;
    }
    std::fs::rename(&png_tmp, &png).map_err(|x| format!("{}: {x}", png.display()))?;
    Ok(())
}

/// Figure size, pixels.
const SIZE: (u32, u32) = (800, 500);
/// The heat map's colour-scale strip, pixels.
const SCALE_WIDTH: u32 = 120;
/// Chart margin, pixels.
const MARGIN: u32 = 12;

/// Blue for inhibition (negative), red for excitation, white at 0; `t` in [-1, 1].
fn diverging(t: f64) -> RGBColor {
    let t = t.clamp(-1.0, 1.0);
    let (r, g, b) = if t < 0.0 {
        (1.0 + t, 1.0 + 0.6 * t, 1.0)
    } else {
        (1.0, 1.0 - 0.8 * t, 1.0 - 0.8 * t)
    };
    RGBColor((r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8)
}

/// A heat map's colour scale, -m to +m, labelled.
fn draw_scale<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, m: f64) -> DrawResult {
    let mut chart = ChartBuilder::on(area)
        .margin_top(44)
        .margin_bottom(57)
        .margin_right(8)
        .y_label_area_size(70)
        .build_cartesian_2d(0f64..1.0, -m..m)
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("mean weight zm (eq 7)")
        .y_labels(5)
        .y_label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .y_label_formatter(&|v| format!("{v:+.2}"))
        .draw()
        .map_err(e)?;
    let steps = 64;
    chart
        .draw_series((0..steps).map(|k| {
            let lo = -m + 2.0 * m * k as f64 / steps as f64;
            let hi = -m + 2.0 * m * (k + 1) as f64 / steps as f64;
            Rectangle::new(
                [(0.0, lo), (1.0, hi)],
                diverging(0.5 * (lo + hi) / m).filled(),
            )
        }))
        .map_err(e)?;
    Ok(())
}

/// Whether every value is a whole number (a count axis: integer ticks).
fn integral(mut it: impl Iterator<Item = f64>) -> bool {
    it.all(|v| v.fract() == 0.0)
}

/// A tick label: on a count axis whole numbers with no decimal point (ticks
/// between them left blank); elsewhere up to three decimals, trailing zeros cut.
fn tick_label(v: f64, count: bool) -> String {
    if count {
        if (v - v.round()).abs() < 1e-9 {
            format!("{}", v.round())
        } else {
            String::new()
        }
    } else {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" { "0".into() } else { s.to_string() }
    }
}

fn bounds(it: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = it.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        (0.0, 1.0)
    } else if hi - lo < 1e-12 {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo, hi)
    }
}

fn draw<DB: DrawingBackend>(fig: &Figure, root: &DrawingArea<DB, Shift>) -> DrawResult {
    root.fill(&WHITE).map_err(e)?;
    match fig {
        Figure::Lines {
            title,
            x_label,
            y_label,
            series,
            bands,
            hlines,
        } => {
            let xs = series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.0))
                .chain(bands.iter().flat_map(|b| b.points.iter().map(|p| p.0)));
            let ys = series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.1))
                .chain(
                    bands
                        .iter()
                        .flat_map(|b| b.points.iter().flat_map(|p| [p.1, p.2])),
                )
                .chain(hlines.iter().map(|h| h.0));
            let xs: Vec<f64> = xs.collect();
            let ys: Vec<f64> = ys.collect();
            let x_count = integral(xs.iter().copied());
            let y_count = integral(ys.iter().copied());
            let (x0, x1) = bounds(xs.into_iter());
            let (y0, y1) = bounds(ys.into_iter());
            let pad = 0.05 * (y1 - y0);
            let mut chart = ChartBuilder::on(root)
                .caption(title, ("sans-serif", 20))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .x_label_formatter(&|v| tick_label(*v, x_count))
                .y_label_formatter(&|v| tick_label(*v, y_count))
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(e)?;
            for b in bands {
                let c = color(b.color);
                let mut poly: Vec<(f64, f64)> = b.points.iter().map(|p| (p.0, p.2)).collect();
                poly.extend(b.points.iter().rev().map(|p| (p.0, p.1)));
                chart
                    .draw_series(std::iter::once(Polygon::new(poly, c.mix(0.2).filled())))
                    .map_err(e)?
                    .label(&b.label)
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 16, y + 5)], c.mix(0.2).filled())
                    });
            }
            for (y, label) in hlines {
                let pts: Vec<(f64, f64)> = (0..=40)
                    .filter(|k| k % 2 == 0)
                    .flat_map(|k| {
                        let a = x0 + (x1 - x0) * k as f64 / 40.0;
                        let b = x0 + (x1 - x0) * (k + 1) as f64 / 40.0;
                        [(a, *y), (b.min(x1), *y)]
                    })
                    .collect();
                chart
                    .draw_series(
                        pts.chunks(2)
                            .map(|s| PathElement::new(s.to_vec(), BLACK.mix(0.6))),
                    )
                    .map_err(e)?
                    .label(label)
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLACK.mix(0.6)));
            }
            for s in series {
                let c = color(s.color);
                chart
                    .draw_series(LineSeries::new(s.points.clone(), c.stroke_width(2)))
                    .map_err(e)?
                    .label(&s.label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2))
                    });
                if s.points.len() <= 100 {
                    chart
                        .draw_series(s.points.iter().map(|&p| Circle::new(p, 2, c.filled())))
                        .map_err(e)?;
                }
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK.mix(0.3))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(e)?;
        }
        Figure::Heatmap {
            title,
            x_label,
            y_label,
            values,
            x_ticks,
            y_ticks,
        } => {
            let rows = values.len();
            let cols = values.first().map_or(0, Vec::len);
            let m = values
                .iter()
                .flatten()
                .fold(1e-12f64, |a, v| a.max(v.abs()));
            // The map on the left, its colour scale in a strip on the right.
            let (w, _) = root.dim_in_pixel();
            let (map, scale) = root.split_horizontally(w.saturating_sub(SCALE_WIDTH));
            let (nc, nr) = (cols as i32, rows as i32);
            // A segmented range 0..n has n + 1 segments; 0..n-1 has exactly n.
            let mut chart = ChartBuilder::on(&map)
                .caption(title, ("sans-serif", 20))
                .margin(MARGIN)
                .x_label_area_size(45)
                .y_label_area_size(70)
                .build_cartesian_2d(
                    (0..(nc - 1).max(0)).into_segmented(),
                    (0..(nr - 1).max(0)).into_segmented(),
                )
                .map_err(e)?;
            let tick = |ticks: &[String], v: &SegmentValue<i32>| match v {
                SegmentValue::CenterOf(k) => ticks.get(*k as usize).cloned().unwrap_or_default(),
                _ => String::new(),
            };
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .x_labels(cols)
                .y_labels(rows)
                .x_label_formatter(&|v| tick(x_ticks, v))
                .y_label_formatter(&|v| tick(y_ticks, v))
                .draw()
                .map_err(e)?;
            let cells = values.iter().enumerate().flat_map(|(r, row)| {
                row.iter().enumerate().map(move |(c, &v)| {
                    let (c, r) = (c as i32, r as i32);
                    Rectangle::new(
                        [
                            (SegmentValue::Exact(c), SegmentValue::Exact(r)),
                            (SegmentValue::Exact(c + 1), SegmentValue::Exact(r + 1)),
                        ],
                        diverging(v / m).filled(),
                    )
                })
            });
            chart.draw_series(cells).map_err(e)?;
            draw_scale(&scale, m)?;
        }
        Figure::Arena {
            title,
            scenario,
            paths,
            marks,
        } => {
            let (w, h) = (scenario.width, scenario.height);
            let s = w.max(h);
            let mut chart = ChartBuilder::on(root)
                .caption(title, ("sans-serif", 20))
                .margin(12)
                .x_label_area_size(35)
                .y_label_area_size(45)
                .build_cartesian_2d(0f64..s, 0f64..s)
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc("x (m)")
                .y_desc("y (m)")
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(e)?;
            let grey = RGBColor(90, 90, 90);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(0.0, 0.0), (w, 0.0), (w, h), (0.0, h), (0.0, 0.0)],
                    grey.stroke_width(3),
                )))
                .map_err(e)?;
            chart
                .draw_series(scenario.circles.iter().map(|c| {
                    let pts: Vec<(f64, f64)> = (0..32)
                        .map(|k| {
                            let a = k as f64 / 32.0 * std::f64::consts::TAU;
                            (c.x + c.r * a.cos(), c.y + c.r * a.sin())
                        })
                        .collect();
                    Polygon::new(pts, grey.mix(0.7).filled())
                }))
                .map_err(e)?;
            chart
                .draw_series(scenario.polygons.iter().map(|p| {
                    Polygon::new(
                        p.points.iter().map(|q| (q[0], q[1])).collect::<Vec<_>>(),
                        grey.mix(0.7).filled(),
                    )
                }))
                .map_err(e)?;
            let gold = RGBColor(230, 170, 0);
            chart
                .draw_series(
                    scenario
                        .lights
                        .iter()
                        .filter(|l| l.path.len() < 2)
                        .map(|l| Circle::new((l.x, l.y), 7, gold.filled())),
                )
                .map_err(e)?;
            for p in paths {
                let c = color(p.color);
                chart
                    .draw_series(LineSeries::new(p.points.clone(), c.stroke_width(2)))
                    .map_err(e)?
                    .label(&p.label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2))
                    });
            }
            chart
                .draw_series(
                    marks
                        .iter()
                        .map(|&(x, y, c)| Cross::new((x, y), 6, color(c).stroke_width(2))),
                )
                .map_err(e)?;
            if !paths.is_empty() {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK.mix(0.3))
                    .draw()
                    .map_err(e)?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn count_axes_tick_whole_numbers_and_others_trim_zeros() {
        assert!(integral([0.0, 10.0, 80.0].into_iter()));
        assert!(!integral([0.0, 2.5].into_iter()));
        assert_eq!(tick_label(10.0, true), "10");
        assert_eq!(tick_label(2.5, true), "", "no half ticks on a count axis");
        assert_eq!(tick_label(0.25, false), "0.25");
        assert_eq!(tick_label(-0.0001, false), "0");
        assert_eq!(tick_label(3.0, false), "3");
    }

    #[test]
    fn the_diverging_scale_is_white_at_zero_blue_below_red_above() {
        assert_eq!(diverging(0.0), RGBColor(255, 255, 255));
        let (b, r) = (diverging(-1.0), diverging(1.0));
        assert!(b.2 == 255 && b.0 < 50, "{b:?}");
        assert!(r.0 == 255 && r.2 < 60, "{r:?}");
        assert_eq!(diverging(-5.0), diverging(-1.0), "clamped");
    }

    #[test]
    fn a_heat_map_has_one_column_and_row_per_value_and_no_extra() {
        let fig = Figure::Heatmap {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            values: vec![vec![-1.0, 0.5, 1.0], vec![0.0, -0.5, 0.25]],
            x_ticks: vec!["a".into(), "b".into(), "c".into()],
            y_ticks: vec!["p".into(), "q".into()],
        };
        let dir = tempfile::tempdir().unwrap();
        save(&fig, &dir.path().join("h")).unwrap();
        let svg = std::fs::read_to_string(dir.path().join("h.svg")).unwrap();
        // The cells fill the map exactly: the last column ends at the plot
        // area's right edge and the top row at its top, so no empty column
        // or row is left over (the old map's bug).
        let cells: Vec<(f64, f64, f64, f64)> = svg
            .match_indices("<rect ")
            .filter_map(|(i, _)| {
                let tag = &svg[i..i + svg[i..].find("/>")?];
                let num = |k: &str| -> Option<f64> {
                    let s = &tag[tag.find(&format!(" {k}=\""))? + k.len() + 3..];
                    s[..s.find('"')?].parse().ok()
                };
                Some((num("x")?, num("y")?, num("width")?, num("height")?))
            })
            .filter(|c| c.2 > 100.0 && c.2 < 400.0)
            .collect();
        assert_eq!(cells.len(), 6, "2 x 3 cells: {cells:?}");
        let right = cells.iter().map(|c| c.0 + c.2).fold(0.0, f64::max);
        let top = cells.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
        let plot_right = (SIZE.0 - SCALE_WIDTH - MARGIN) as f64;
        assert!(
            (right - plot_right).abs() <= 2.0,
            "cells end at {right}, the plot at {plot_right}"
        );
        assert!(
            top <= (MARGIN + 40) as f64,
            "the top row starts under the caption: {top}"
        );
    }
}
