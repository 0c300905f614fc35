//! Plots: an XY chart model (series, shaded regions, notes, categorical or log
//! axes) written as SVG with sub-pixel coordinates and exact ticks, and
//! rasterised to PNG by resvg, so SVG and PNG are the same picture.
//!
//! The SVG is testable: each axis is a `<g class="axis">` carrying its mapping
//! (`data-lo`, `data-hi` in axis coordinates, `data-px-lo`, `data-px-hi`), each
//! tick label a `<text class="tick" data-pos="px">`, each marker a
//! `class="point"` element with its centre in `data-px`, `data-py`.
//!
//! ```
//! use epiflex::plot::{Chart, Series, Style, Mark, svg::Rgb};
//! let mut c = Chart::new("y = x^2", "x", "y");
//! c.series.push(Series::new("data", (0..5).map(|i| (i as f64, (i * i) as f64)).collect(),
//!     Style::Points(Mark::Circle), Rgb(200, 40, 40)));
//! let svg = c.to_svg();
//! assert!(svg.contains("class=\"tick\""));
//! ```

pub mod raster;
pub mod svg;
pub mod text;
pub mod ticks;

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};
use svg::{Anchor, Rgb, Stroke, Svg, TextStyle};

/// How an axis maps data.
#[derive(Debug, Clone, PartialEq)]
pub enum Scale {
    /// Linear.
    Linear,
    /// Base-10 logarithmic (non-positive values are not drawn).
    Log,
    /// Named categories at positions 0, 1, 2, ...
    Category(Vec<String>),
}

/// One axis: its label, scale and optional fixed range (in data units).
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Label, with units.
    pub label: String,
    /// Scale.
    pub scale: Scale,
    /// Fixed range (data units); from the data when None.
    pub range: Option<(f64, f64)>,
}

impl Axis {
    /// A linear axis labelled `label`.
    pub fn linear(label: impl Into<String>) -> Self {
        Axis {
            label: label.into(),
            scale: Scale::Linear,
            range: None,
        }
    }

    fn to_axis(&self, v: f64) -> Option<f64> {
        let t = match self.scale {
            Scale::Log => (v > 0.0).then(|| v.log10())?,
            _ => v,
        };
        t.is_finite().then_some(t)
    }
}

/// Marker shapes, so that overlapping series stay distinguishable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// Filled circle.
    Circle,
    /// Filled square.
    Square,
    /// Filled triangle.
    Triangle,
    /// Filled diamond.
    Diamond,
    /// Open circle.
    Ring,
}

/// The marker of the k-th data series.
pub const MARKS: [Mark; 5] = [
    Mark::Circle,
    Mark::Square,
    Mark::Triangle,
    Mark::Diamond,
    Mark::Ring,
];

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// Markers only (model data).
    Points(Mark),
    /// Solid line (theory).
    Line,
    /// Dashed line (secondary theory, references).
    Dashed,
}

/// One data series.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry; None keeps it out of the legend (e.g. a second branch of a curve).
    pub label: Option<String>,
    /// (x, y) pairs in data units; pairs that cannot be drawn (non-finite, or
    /// non-positive on a log axis) are skipped.
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub style: Style,
    /// Colour.
    pub color: Rgb,
    /// Per-point colours (markers only); empty: all `color`.
    pub point_colors: Vec<Rgb>,
    /// Per-point text labels drawn beside the markers; empty: none.
    pub point_labels: Vec<String>,
}

impl Series {
    /// A series with one colour and no point labels.
    pub fn new(
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        style: Style,
        color: Rgb,
    ) -> Self {
        Series {
            label: Some(label.into()),
            points,
            style,
            color,
            point_colors: Vec::new(),
            point_labels: Vec::new(),
        }
    }
}

/// A shaded region (a polygon in data units; +-infinity reaches the plot's edge).
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// Legend entry.
    pub label: Option<String>,
    /// Vertices in data units.
    pub polygon: Vec<(f64, f64)>,
    /// Fill colour.
    pub color: Rgb,
    /// Fill opacity: [`REGION_OPACITY`] (light, the data drawn over it), 1 for
    /// the cells of a colour map.
    pub opacity: f64,
}

/// The usual fill opacity of a region.
pub const REGION_OPACITY: f64 = 0.22;

impl Region {
    /// The half plane y > at (above = true) or y < at, across the whole x range.
    pub fn y_band(label: impl Into<String>, at: f64, above: bool, color: Rgb) -> Self {
        let far = if above {
            f64::INFINITY
        } else {
            f64::NEG_INFINITY
        };
        Region {
            label: Some(label.into()),
            polygon: vec![
                (f64::NEG_INFINITY, at),
                (f64::INFINITY, at),
                (f64::INFINITY, far),
                (f64::NEG_INFINITY, far),
            ],
            color,
            opacity: REGION_OPACITY,
        }
    }
}

/// A colour scale for per-point colours (a colour bar beside the plot).
#[derive(Debug, Clone, PartialEq)]
pub struct ColorBar {
    /// Label of the value.
    pub label: String,
    /// Value range.
    pub range: (f64, f64),
    /// Colours from low to high.
    pub stops: Vec<Rgb>,
}

impl ColorBar {
    /// Colour of a value.
    pub fn color(&self, v: f64) -> Rgb {
        let (lo, hi) = self.range;
        let t = if hi > lo {
            ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let n = self.stops.len().max(1) - 1;
        let f = t * n as f64;
        let k = (f.floor() as usize).min(n.saturating_sub(1));
        if n == 0 {
            return self.stops.first().copied().unwrap_or(svg::BLACK);
        }
        self.stops[k].mix(self.stops[k + 1], f - k as f64)
    }
}

/// An XY chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Caption.
    pub title: String,
    /// x axis.
    pub x: Axis,
    /// y axis.
    pub y: Axis,
    /// Series, lines drawn below markers.
    pub series: Vec<Series>,
    /// Shaded regions, drawn first.
    pub regions: Vec<Region>,
    /// Texts at data coordinates (left-anchored).
    pub notes: Vec<(f64, f64, String)>,
    /// Colour bar for per-point colours.
    pub colorbar: Option<ColorBar>,
    /// Size in px (the legend may add height below when it fits nowhere inside).
    pub size: (f64, f64),
}

/// Default chart size in px.
pub const SIZE: (f64, f64) = (900.0, 640.0);

const TICK_FONT: f64 = 14.0;
const LABEL_FONT: f64 = 16.0;
const TITLE_FONT: f64 = 18.0;
const LEGEND_FONT: f64 = 13.5;
const GRID: Rgb = Rgb(228, 228, 228);
const GRID_MINOR: Rgb = Rgb(243, 243, 243);

/// Plot area and axis mappings in pixels.
struct Frame {
    left: f64,
    top: f64,
    w: f64,
    h: f64,
    x: (f64, f64),
    y: (f64, f64),
}

impl Frame {
    fn px(&self, p: (f64, f64)) -> (f64, f64) {
        let clamp = |v: f64| v.clamp(-1e6, 1e6);
        (
            clamp(self.left + (p.0 - self.x.0) / (self.x.1 - self.x.0) * self.w),
            clamp(self.top + self.h - (p.1 - self.y.0) / (self.y.1 - self.y.0) * self.h),
        )
    }
}

fn axis_range(axis: &Axis, vals: &[f64], pad: f64) -> (f64, f64) {
    if let Scale::Category(names) = &axis.scale {
        return (-0.5, names.len().max(1) as f64 - 0.5);
    }
    if let Some((a, b)) = axis.range
        && let (Some(a), Some(b)) = (axis.to_axis(a), axis.to_axis(b))
        && b > a
    {
        return (a, b);
    }
    let (mut lo, mut hi) = vals
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + lo.abs()) {
        let d = if axis.scale == Scale::Log {
            0.3
        } else {
            0.1 * lo.abs().max(1e-9)
        };
        lo -= d;
        hi += d;
    } else {
        let d = (hi - lo) * pad;
        lo -= d;
        hi += d;
    }
    (lo, hi)
}

fn axis_ticks(axis: &Axis, r: (f64, f64), max_n: usize) -> ticks::Ticks {
    match &axis.scale {
        Scale::Linear => ticks::linear(r.0, r.1, max_n),
        Scale::Log => ticks::log(r.0, r.1, max_n),
        Scale::Category(names) => ticks::Ticks {
            major: names
                .iter()
                .enumerate()
                .map(|(i, n)| ticks::Tick {
                    pos: i as f64,
                    label: n.clone(),
                })
                .collect(),
            minor: Vec::new(),
            exponent: None,
        },
    }
}

fn axis_title(axis: &Axis, t: &ticks::Ticks) -> String {
    let mut s = axis.label.clone();
    if let Some(e) = t.exponent {
        s.push_str(&format!("  (\u{00d7} 10{})", ticks::superscript(e)));
    }
    if axis.scale == Scale::Log {
        s.push_str("  (log scale)");
    }
    s
}

/// One legend row.
enum Swatch {
    Mark(Mark, Rgb),
    Line(Stroke),
    Fill(Rgb),
}

fn draw_mark(s: &mut Svg, m: Mark, c: (f64, f64), color: Rgb, r: f64, extra: svg::Attrs) {
    let edge = Some(Stroke::solid(color.mix(svg::BLACK, 0.35), 0.8));
    let (x, y) = c;
    let poly: Vec<(f64, f64)> = match m {
        Mark::Circle => return s.circle(c, r, Some(color), edge, extra),
        Mark::Ring => {
            return s.circle(
                c,
                r,
                Some(svg::WHITE),
                Some(Stroke::solid(color, 2.0)),
                extra,
            );
        }
        Mark::Square => {
            let d = 0.9 * r;
            vec![
                (x - d, y - d),
                (x + d, y - d),
                (x + d, y + d),
                (x - d, y + d),
            ]
        }
        Mark::Triangle => {
            let d = 1.2 * r;
            vec![
                (x, y - d),
                (x + 0.87 * d, y + 0.5 * d),
                (x - 0.87 * d, y + 0.5 * d),
            ]
        }
        Mark::Diamond => {
            let d = 1.25 * r;
            vec![(x, y - d), (x + d, y), (x, y + d), (x - d, y)]
        }
    };
    s.polygon(&poly, color, 1.0, edge, extra)
}

fn line_stroke(style: Style, color: Rgb) -> Stroke {
    Stroke {
        color,
        width: 2.2,
        dash: matches!(style, Style::Dashed).then_some((9.0, 5.0)),
    }
}

impl Chart {
    /// An empty chart with linear axes.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Chart {
            title: title.into(),
            x: Axis::linear(x_label),
            y: Axis::linear(y_label),
            series: Vec::new(),
            regions: Vec::new(),
            notes: Vec::new(),
            colorbar: None,
            size: SIZE,
        }
    }

    fn mapped(&self, p: (f64, f64)) -> Option<(f64, f64)> {
        Some((self.x.to_axis(p.0)?, self.y.to_axis(p.1)?))
    }

    fn legend_rows(&self) -> Vec<(String, Swatch)> {
        let mut rows = Vec::new();
        for s in &self.series {
            if let Some(l) = &s.label {
                let sw = match s.style {
                    Style::Points(m) => Swatch::Mark(m, s.color),
                    st => Swatch::Line(line_stroke(st, s.color)),
                };
                rows.push((l.clone(), sw));
            }
        }
        for r in &self.regions {
            if let Some(l) = &r.label {
                rows.push((l.clone(), Swatch::Fill(r.color)));
            }
        }
        rows
    }

    /// The chart as an SVG document.
    pub fn to_svg(&self) -> String {
        let (width, height) = self.size;
        let pts: Vec<Vec<(f64, f64)>> = self
            .series
            .iter()
            .map(|s| s.points.iter().filter_map(|&p| self.mapped(p)).collect())
            .collect();
        let xs: Vec<f64> = pts.iter().flatten().map(|p| p.0).collect();
        let ys: Vec<f64> = pts.iter().flatten().map(|p| p.1).collect();
        let xr = axis_range(&self.x, &xs, 0.04);
        let yr = axis_range(&self.y, &ys, 0.06);
        // layout: margins from the labels they hold
        let title_h = if self.title.is_empty() { 12.0 } else { 40.0 };
        let bar_w = self
            .colorbar
            .as_ref()
            .map_or(0.0, |cb| colorbar_width(cb) + 24.0);
        let est_h = height - title_h - 80.0;
        let yt = axis_ticks(&self.y, yr, ((est_h / 55.0) as usize).clamp(3, 10));
        let ytw = yt
            .major
            .iter()
            .map(|t| text::width(&t.label, TICK_FONT, false))
            .fold(0.0, f64::max);
        let left = 16.0 + LABEL_FONT + 12.0 + ytw + 8.0;
        let right = 24.0 + bar_w;
        let plot_w = width - left - right;
        let mut xt = axis_ticks(&self.x, xr, ((plot_w / 70.0) as usize).clamp(3, 12));
        if !matches!(self.x.scale, Scale::Category(_)) {
            let mut n = xt.major.len();
            while n > 2 {
                let widest = xt
                    .major
                    .iter()
                    .map(|t| text::width(&t.label, TICK_FONT, false))
                    .fold(0.0, f64::max);
                if widest * xt.major.len() as f64 * 1.5 <= plot_w {
                    break;
                }
                n -= 1;
                xt = axis_ticks(&self.x, xr, n);
            }
        }
        let bottom = 14.0 + TICK_FONT + 12.0 + LABEL_FONT + 14.0;
        let plot_h = height - title_h - bottom;
        let fr = Frame {
            left,
            top: title_h,
            w: plot_w,
            h: plot_h,
            x: xr,
            y: yr,
        };
        // legend: inside where it covers no data, else below the chart
        let rows = self.legend_rows();
        let row_h = 20.0;
        let entry_w = rows
            .iter()
            .map(|(l, _)| text::width(l, LEGEND_FONT, false))
            .fold(0.0, f64::max)
            + 44.0;
        let box_h = rows.len() as f64 * row_h + 10.0;
        let mut obstacles: Vec<(f64, f64)> = Vec::new();
        for (s, p) in self.series.iter().zip(&pts) {
            let px: Vec<(f64, f64)> = p.iter().map(|&q| fr.px(q)).collect();
            match s.style {
                Style::Points(_) => obstacles.extend(&px),
                _ => {
                    for w in px.windows(2) {
                        let d = ((w[1].0 - w[0].0).hypot(w[1].1 - w[0].1) / 4.0)
                            .ceil()
                            .max(1.0);
                        for k in 0..=(d as usize) {
                            let t = k as f64 / d;
                            obstacles.push((
                                w[0].0 + t * (w[1].0 - w[0].0),
                                w[0].1 + t * (w[1].1 - w[0].1),
                            ));
                        }
                    }
                }
            }
        }
        for (x, y, t) in &self.notes {
            if let Some(p) = self.mapped((*x, *y)) {
                let (a, b) = fr.px(p);
                let w = text::width(t, LEGEND_FONT + 1.0, false);
                for k in 0..=8 {
                    obstacles.push((a + w * k as f64 / 8.0, b));
                }
            }
        }
        let inset = 8.0;
        let candidates = [
            (fr.left + inset, fr.top + inset),
            (fr.left + fr.w - inset - entry_w, fr.top + inset),
            (fr.left + inset, fr.top + fr.h - inset - box_h),
            (
                fr.left + fr.w - inset - entry_w,
                fr.top + fr.h - inset - box_h,
            ),
            (fr.left + 0.5 * (fr.w - entry_w), fr.top + inset),
            (
                fr.left + 0.5 * (fr.w - entry_w),
                fr.top + fr.h - inset - box_h,
            ),
            (fr.left + inset, fr.top + 0.5 * (fr.h - box_h)),
            (
                fr.left + fr.w - inset - entry_w,
                fr.top + 0.5 * (fr.h - box_h),
            ),
        ];
        let hits = |(x, y): (f64, f64)| {
            obstacles
                .iter()
                .filter(|p| {
                    p.0 > x - 6.0
                        && p.0 < x + entry_w + 6.0
                        && p.1 > y - 6.0
                        && p.1 < y + box_h + 6.0
                })
                .count()
        };
        let fits = entry_w < fr.w - 2.0 * inset && box_h < fr.h - 2.0 * inset;
        let inside = if rows.is_empty() || !fits {
            None
        } else {
            candidates.iter().copied().find(|&c| hits(c) == 0)
        };
        let cols = ((plot_w / entry_w).floor() as usize).clamp(1, rows.len().max(1));
        let below_h = if inside.is_none() && !rows.is_empty() {
            rows.len().div_ceil(cols) as f64 * row_h + 16.0
        } else {
            0.0
        };
        let mut s = Svg::new(width, height + below_h);
        // title
        if !self.title.is_empty() {
            // centred on the figure, smaller if it would not fit
            let fit = (width - 20.0) / text::width(&self.title, TITLE_FONT, false);
            let size = (TITLE_FONT * fit.min(1.0)).max(10.0);
            s.text(
                (0.5 * width, 20.0),
                &self.title,
                TextStyle::new(size, Anchor::Middle),
                &[("class", "title".into())],
            );
        }
        // regions, grid
        s.open_clipped(fr.left, fr.top, fr.w, fr.h);
        for r in &self.regions {
            let poly: Vec<(f64, f64)> = r
                .polygon
                .iter()
                .map(|&(x, y)| {
                    let ax = |v: f64, a: &Axis, lo: f64, hi: f64| {
                        if v == f64::INFINITY {
                            hi + (hi - lo)
                        } else if v == f64::NEG_INFINITY {
                            lo - (hi - lo)
                        } else {
                            a.to_axis(v).unwrap_or(lo - (hi - lo))
                        }
                    };
                    fr.px((ax(x, &self.x, xr.0, xr.1), ax(y, &self.y, yr.0, yr.1)))
                })
                .collect();
            s.polygon(
                &poly,
                r.color,
                r.opacity,
                None,
                &[("class", "region".into())],
            );
        }
        // no grid over a colour map (its cells fill the plot)
        if !self.regions.iter().any(|r| r.opacity >= 1.0) {
            let minor_stroke = Stroke::solid(GRID_MINOR, 1.0);
            for &m in &xt.minor {
                let (a, _) = fr.px((m, yr.0));
                s.line((a, fr.top), (a, fr.top + fr.h), minor_stroke, &[]);
            }
            for &m in &yt.minor {
                let (_, b) = fr.px((xr.0, m));
                s.line((fr.left, b), (fr.left + fr.w, b), minor_stroke, &[]);
            }
            let grid = Stroke::solid(GRID, 1.0);
            if !matches!(self.x.scale, Scale::Category(_)) {
                for t in &xt.major {
                    let (a, _) = fr.px((t.pos, yr.0));
                    s.line((a, fr.top), (a, fr.top + fr.h), grid, &[]);
                }
            }
            if !matches!(self.y.scale, Scale::Category(_)) {
                for t in &yt.major {
                    let (_, b) = fr.px((xr.0, t.pos));
                    s.line((fr.left, b), (fr.left + fr.w, b), grid, &[]);
                }
            } else {
                for t in &yt.major {
                    let (_, b) = fr.px((xr.0, t.pos));
                    s.line(
                        (fr.left, b),
                        (fr.left + fr.w, b),
                        Stroke {
                            dash: Some((2.0, 3.0)),
                            ..grid
                        },
                        &[],
                    );
                }
            }
        }
        // lines below markers
        for (k, (ser, p)) in self.series.iter().zip(&pts).enumerate() {
            if matches!(ser.style, Style::Points(_)) {
                continue;
            }
            let px: Vec<(f64, f64)> = p.iter().map(|&q| fr.px(q)).collect();
            s.polyline(
                &px,
                line_stroke(ser.style, ser.color),
                &[("class", "line".into()), ("data-series", k.to_string())],
            );
        }
        for (k, ser) in self.series.iter().enumerate() {
            let Style::Points(m) = ser.style else {
                continue;
            };
            for (i, &p) in ser.points.iter().enumerate() {
                let Some(q) = self.mapped(p) else { continue };
                let c = fr.px(q);
                let color = ser.point_colors.get(i).copied().unwrap_or(ser.color);
                draw_mark(
                    &mut s,
                    m,
                    c,
                    color,
                    4.6,
                    &[
                        ("class", "point".into()),
                        ("data-series", k.to_string()),
                        ("data-label", ser.label.clone().unwrap_or_default()),
                        ("data-px", svg::num(c.0)),
                        ("data-py", svg::num(c.1)),
                    ],
                );
                if let Some(l) = ser.point_labels.get(i).filter(|l| !l.is_empty()) {
                    s.text(
                        (c.0 + 8.0, c.1 - 9.0),
                        l,
                        TextStyle::new(12.0, Anchor::Start),
                        &[("class", "point-label".into())],
                    );
                }
            }
        }
        for (x, y, t) in &self.notes {
            if let Some(p) = self.mapped((*x, *y)) {
                s.text(
                    fr.px(p),
                    t,
                    TextStyle::new(LEGEND_FONT + 1.0, Anchor::Start),
                    &[("class", "note".into())],
                );
            }
        }
        s.close();
        // frame and axes
        s.rect(
            (fr.left, fr.top, fr.w, fr.h),
            None,
            Some(Stroke::solid(Rgb(90, 90, 90), 1.2)),
            &[],
        );
        self.draw_axis(&mut s, &fr, true, &xt);
        self.draw_axis(&mut s, &fr, false, &yt);
        if let Some(cb) = &self.colorbar {
            draw_colorbar(&mut s, cb, fr.left + fr.w + 24.0, fr.top, fr.h);
        }
        // legend
        if !rows.is_empty() {
            let (x0, y0, ncols) = match inside {
                Some((x, y)) => (x, y, 1),
                None => (fr.left, height + 4.0, cols),
            };
            let nrows = rows.len().div_ceil(ncols);
            s.open(&[("class", "legend".into())]);
            s.rect(
                (x0, y0, entry_w * ncols as f64, nrows as f64 * row_h + 10.0),
                Some((svg::WHITE, 0.88)),
                Some(Stroke::solid(Rgb(185, 185, 185), 1.0)),
                &[],
            );
            for (i, (label, sw)) in rows.iter().enumerate() {
                let (cx, cy) = (
                    x0 + (i / nrows) as f64 * entry_w + 10.0,
                    y0 + 5.0 + (i % nrows) as f64 * row_h + 0.5 * row_h,
                );
                match sw {
                    Swatch::Mark(m, c) => draw_mark(&mut s, *m, (cx + 12.0, cy), *c, 4.6, &[]),
                    Swatch::Line(st) => s.line((cx, cy), (cx + 24.0, cy), *st, &[]),
                    Swatch::Fill(c) => {
                        s.rect((cx, cy - 6.0, 24.0, 12.0), Some((*c, 0.35)), None, &[])
                    }
                }
                s.text(
                    (cx + 32.0, cy),
                    label,
                    TextStyle::new(LEGEND_FONT, Anchor::Start),
                    &[],
                );
            }
            s.close();
        }
        s.finish()
    }

    fn draw_axis(&self, s: &mut Svg, fr: &Frame, is_x: bool, t: &ticks::Ticks) {
        let (axis, r) = if is_x {
            (&self.x, fr.x)
        } else {
            (&self.y, fr.y)
        };
        let scale = match axis.scale {
            Scale::Linear => "linear",
            Scale::Log => "log",
            Scale::Category(_) => "category",
        };
        let (plo, phi) = if is_x {
            (fr.left, fr.left + fr.w)
        } else {
            (fr.top + fr.h, fr.top)
        };
        let mut attrs = vec![
            ("class", "axis".to_string()),
            ("data-axis", if is_x { "x" } else { "y" }.to_string()),
            ("data-scale", scale.to_string()),
            ("data-lo", format!("{:e}", r.0)),
            ("data-hi", format!("{:e}", r.1)),
            ("data-px-lo", svg::num(plo)),
            ("data-px-hi", svg::num(phi)),
        ];
        if let Some(e) = t.exponent {
            attrs.push(("data-exponent", e.to_string()));
        }
        s.open(&attrs);
        let tick = Stroke::solid(Rgb(90, 90, 90), 1.2);
        for k in &t.major {
            let style = TextStyle::new(TICK_FONT, if is_x { Anchor::Middle } else { Anchor::End });
            if is_x {
                let (a, _) = fr.px((k.pos, fr.y.0));
                let b = fr.top + fr.h;
                s.line((a, b), (a, b + 5.0), tick, &[]);
                s.text(
                    (a, b + 8.0 + 0.5 * TICK_FONT),
                    &k.label,
                    style,
                    &[("class", "tick".into()), ("data-pos", svg::num(a))],
                );
            } else {
                let (_, b) = fr.px((fr.x.0, k.pos));
                s.line((fr.left - 5.0, b), (fr.left, b), tick, &[]);
                s.text(
                    (fr.left - 8.0, b),
                    &k.label,
                    style,
                    &[("class", "tick".into()), ("data-pos", svg::num(b))],
                );
            }
        }
        let title = axis_title(axis, t);
        let st = TextStyle::new(LABEL_FONT, Anchor::Middle);
        if is_x {
            s.text(
                (
                    fr.left + 0.5 * fr.w,
                    fr.top + fr.h + 14.0 + TICK_FONT + 12.0 + 0.5 * LABEL_FONT,
                ),
                &title,
                st,
                &[("class", "axis-label".into())],
            );
        } else {
            s.text(
                (16.0, fr.top + 0.5 * fr.h),
                &title,
                TextStyle {
                    vertical: true,
                    ..st
                },
                &[("class", "axis-label".into())],
            );
        }
        s.close();
    }
}

const BAR_W: f64 = 18.0;
const BAR_TICK_FONT: f64 = 12.0;

/// Width of a colour bar with its tick labels and vertical caption: the caption
/// sits right of the longest label (labels of a narrow range are long).
pub(crate) fn colorbar_width(cb: &ColorBar) -> f64 {
    let t = ticks::linear(cb.range.0, cb.range.1, 6);
    let longest = t
        .major
        .iter()
        .map(|k| text::width(&k.label, BAR_TICK_FONT, false))
        .fold(0.0, f64::max);
    BAR_W + 6.0 + longest + 12.0 + 16.0
}

pub(crate) fn draw_colorbar(s: &mut Svg, cb: &ColorBar, x: f64, top: f64, h: f64) {
    let steps = 64;
    let w = BAR_W;
    for k in 0..steps {
        let t0 = k as f64 / steps as f64;
        let v = cb.range.0 + (t0 + 0.5 / steps as f64) * (cb.range.1 - cb.range.0);
        let y = top + h * (1.0 - (k + 1) as f64 / steps as f64);
        s.rect(
            (x, y, w, h / steps as f64 + 0.6),
            Some((cb.color(v), 1.0)),
            None,
            &[],
        );
    }
    s.rect(
        (x, top, w, h),
        None,
        Some(Stroke::solid(Rgb(90, 90, 90), 1.0)),
        &[],
    );
    let t = ticks::linear(cb.range.0, cb.range.1, 6);
    for k in &t.major {
        let y = top + h * (1.0 - (k.pos - cb.range.0) / (cb.range.1 - cb.range.0));
        s.line(
            (x + w, y),
            (x + w + 4.0, y),
            Stroke::solid(Rgb(90, 90, 90), 1.0),
            &[],
        );
        s.text(
            (x + w + 6.0, y),
            &k.label,
            TextStyle::new(BAR_TICK_FONT, Anchor::Start),
            &[("class", "colorbar-tick".into())],
        );
    }
    let mut label = cb.label.clone();
    if let Some(e) = t.exponent {
        label.push_str(&format!(" (\u{00d7} 10{})", ticks::superscript(e)));
    }
    // the caption runs along the bar: on a short bar, smaller (down to 8 px) so
    // that it is not cut off by the picture's edges
    let size = (13.0 * (h + 30.0) / text::width(&label, 13.0, false).max(1.0)).clamp(8.0, 13.0);
    s.text(
        (x + colorbar_width(cb) - 8.0, top + 0.5 * h),
        &label,
        TextStyle {
            vertical: true,
            ..TextStyle::new(size, Anchor::Middle)
        },
        &[],
    );
}

/// Something drawable as one SVG document.
pub trait Figure {
    /// The SVG document.
    fn svg(&self) -> String;
}

impl Figure for Chart {
    fn svg(&self) -> String {
        self.to_svg()
    }
}

/// Writes `stem.svg` and its rasterisation `stem.png` (each atomically); returns both paths.
pub fn save(stem: &Path, fig: &impl Figure) -> Result<Vec<PathBuf>> {
    let svg_text = fig.svg();
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    let bytes = raster::png(&svg_text).map_err(|message| Error::Render {
        path: png.clone(),
        message,
    })?;
    crate::files::write_atomic(&svg, svg_text.as_bytes())?;
    crate::files::write_atomic(&png, &bytes)?;
    Ok(vec![svg, png])
}

/// Palette: model points and their theory share a colour.
pub const PALETTE: [Rgb; 6] = [
    Rgb(20, 20, 20),
    Rgb(200, 40, 40),
    Rgb(40, 110, 200),
    Rgb(30, 150, 70),
    Rgb(150, 60, 170),
    Rgb(230, 140, 20),
];
