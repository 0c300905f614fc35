//! XY plots for the figure panels: model points against theory curves, with
//! optional log axes (drawn as log10 of the data on linear axes, labelled in
//! the data's own units).

use crate::render::Figure;
use plotters::coord::Shift;
use plotters::prelude::*;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// Markers only (vertex-model data).
    Points,
    /// Solid line (theory).
    Line,
    /// Dashed line (secondary theory, references).
    Dashed,
}

/// One data series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend entry.
    pub label: String,
    /// (x, y) pairs; non-finite pairs (and non-positive ones on log axes) are skipped.
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub style: Style,
    /// Colour.
    pub color: RGBColor,
}

impl Series {
    /// A series of model points.
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Series {
            label: label.into(),
            points,
            style: Style::Points,
            color,
        }
    }
    /// A theory line.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Series {
            label: label.into(),
            points,
            style: Style::Line,
            color,
        }
    }
    /// A dashed reference line.
    pub fn dashed(label: impl Into<String>, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Series {
            label: label.into(),
            points,
            style: Style::Dashed,
            color,
        }
    }
}

/// A labelled XY plot.
#[derive(Debug, Clone)]
pub struct Plot {
    /// Caption.
    pub title: String,
    /// x axis label (with units).
    pub x_label: String,
    /// y axis label (with units).
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// The series, drawn in order.
    pub series: Vec<Series>,
    /// Text placed at data coordinates.
    pub notes: Vec<(f64, f64, String)>,
}

/// Palette: model points and their theory share a colour.
pub const COLORS: [RGBColor; 6] = [
    RGBColor(20, 20, 20),
    RGBColor(200, 40, 40),
    RGBColor(40, 110, 200),
    RGBColor(30, 150, 70),
    RGBColor(150, 60, 170),
    RGBColor(230, 140, 20),
];

/// Plot size in pixels.
pub const SIZE: (u32, u32) = (900, 640);

impl Plot {
    /// An empty plot.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Plot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            log_x: false,
            log_y: false,
            series: Vec::new(),
            notes: Vec::new(),
        }
    }

    fn map(&self, (x, y): (f64, f64)) -> Option<(f64, f64)> {
        let tx = if self.log_x {
            (x > 0.0).then(|| x.log10())
        } else {
            Some(x)
        }?;
        let ty = if self.log_y {
            (y > 0.0).then(|| y.log10())
        } else {
            Some(y)
        }?;
        (tx.is_finite() && ty.is_finite()).then_some((tx, ty))
    }

    fn bounds(&self) -> ((f64, f64), (f64, f64)) {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for s in &self.series {
            for p in s.points.iter().filter_map(|&p| self.map(p)) {
                x0 = x0.min(p.0);
                x1 = x1.max(p.0);
                y0 = y0.min(p.1);
                y1 = y1.max(p.1);
            }
        }
        if x0 > x1 {
            return ((0.0, 1.0), (0.0, 1.0));
        }
        let pad = |a: f64, b: f64, f: f64| {
            let d = if b > a {
                (b - a) * f
            } else {
                a.abs().max(1e-12) * 0.1
            };
            (a - d, b + d)
        };
        (pad(x0, x1, 0.04), pad(y0, y1, 0.08))
    }
}

fn fmt_tick(v: f64, log: bool) -> String {
    let x = if log { 10f64.powf(v) } else { v };
    let a = x.abs();
    if a < 1e-12 {
        "0".into()
    } else if !(1e-3..1e4).contains(&a) {
        format!("{x:.1e}")
    } else if a >= 100.0 {
        format!("{x:.0}")
    } else if a >= 1.0 {
        format!("{x:.2}")
    } else {
        format!("{x:.3}")
    }
}

impl Plot {
    /// The corner whose box (45 % x 40 % of the axes) holds the fewest points, and
    /// whether even that one is crowded (then room is made above the data).
    fn legend_corner(&self) -> (SeriesLabelPosition, bool) {
        let ((xa, xb), (ya, yb)) = self.bounds();
        let pts: Vec<(f64, f64)> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter_map(|&p| self.map(p)))
            .map(|(x, y)| ((x - xa) / (xb - xa), (y - ya) / (yb - ya)))
            .collect();
        let count = |left: bool, top: bool| {
            pts.iter()
                .filter(|(x, y)| {
                    (if left { *x < 0.45 } else { *x > 0.55 })
                        && (if top { *y > 0.6 } else { *y < 0.4 })
                })
                .count()
        };
        [
            (SeriesLabelPosition::UpperLeft, count(true, true)),
            (SeriesLabelPosition::UpperRight, count(false, true)),
            (SeriesLabelPosition::LowerLeft, count(true, false)),
            (SeriesLabelPosition::LowerRight, count(false, false)),
        ]
        .into_iter()
        .min_by_key(|c| c.1)
        .map(|c| (c.0, c.1 > 0))
        .unwrap_or((SeriesLabelPosition::UpperLeft, false))
    }
}

impl Figure for Plot {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
        root.fill(&WHITE).map_err(e)?;
        let ((xa, xb), (ya, mut yb)) = self.bounds();
        let (mut corner, crowded) = self.legend_corner();
        if crowded {
            // raise the top so that the legend (about 4.5 % of the height a line) sits above the data
            let lines = self.series.len() as f64;
            let frac = (0.045 * lines + 0.05).min(0.6);
            yb += (yb - ya) * frac / (1.0 - frac);
            corner = SeriesLabelPosition::UpperRight;
        }
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(14)
            .x_label_area_size(48)
            .y_label_area_size(78)
            .build_cartesian_2d(xa..xb, ya..yb)
            .map_err(e)?;
        let (lx, ly) = (self.log_x, self.log_y);
        let xl = format!("{}{}", self.x_label, if lx { "  (log scale)" } else { "" });
        let yl = format!("{}{}", self.y_label, if ly { "  (log scale)" } else { "" });
        chart
            .configure_mesh()
            .light_line_style(RGBColor(235, 235, 235))
            .x_desc(xl)
            .y_desc(yl)
            .x_label_formatter(&|v| fmt_tick(*v, lx))
            .y_label_formatter(&|v| fmt_tick(*v, ly))
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .draw()
            .map_err(e)?;
        for s in &self.series {
            let pts: Vec<(f64, f64)> = s.points.iter().filter_map(|&p| self.map(p)).collect();
            let c = s.color;
            let anno = match s.style {
                Style::Points => chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled())))
                    .map_err(e)?,
                Style::Line => chart
                    .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                    .map_err(e)?,
                Style::Dashed => chart
                    .draw_series(DashedLineSeries::new(pts, 8, 5, c.stroke_width(2)))
                    .map_err(e)?,
            };
            let style = s.style;
            anno.label(&s.label).legend(move |(x, y)| match style {
                Style::Points => Circle::new((x + 10, y), 4, c.filled()).into_dyn(),
                _ => PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)).into_dyn(),
            });
        }
        for (x, y, text) in &self.notes {
            if let Some(p) = self.map((*x, *y)) {
                chart
                    .draw_series(std::iter::once(Text::new(
                        text.clone(),
                        p,
                        ("sans-serif", 16),
                    )))
                    .map_err(e)?;
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font(("sans-serif", 14))
            .position(corner)
            .draw()
            .map_err(e)?;
        Ok(())
    }
}
