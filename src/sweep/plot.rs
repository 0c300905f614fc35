//! Charts of a sweep's CSV (`epiflex plot`): lines or points of one column
//! against another, grouped or coloured by a third; or a phase diagram over two
//! inputs, each point's cell shaded by a category (regime, phase) or coloured by
//! a value with a colour bar; theory boundaries overlaid. The same charts,
//! ticks and rasteriser as `reproduce`.

use super::Rows;
use crate::error::{Error, Result};
use crate::plot::svg::Rgb;
use crate::plot::{Chart, ColorBar, MARKS, PALETTE, Region, Scale, Series, Style};

/// How the points are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Lines through the points (one per value of the colour column), by x.
    Line,
    /// Markers.
    Scatter,
    /// A phase diagram: each grid point's cell filled.
    Phase,
}

/// A closed-form boundary drawn over the chart.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Boundary {
    /// Delta_c = sqrt(2 (1 + 4B)): buckling / wrinkling (axes delta and bm_rigidity).
    DeltaC,
    /// Delta_i = 2^(-1/3) K^(2/3) / (1 - 4B/3): the inversion of tau (axes delta and
    /// stroma_modulus; B from the bm_rigidity column, else 0).
    DeltaI,
}

impl Boundary {
    /// The CLI's name: "delta-c" or "delta-i".
    pub fn name(&self) -> &'static str {
        match self {
            Boundary::DeltaC => "delta-c",
            Boundary::DeltaI => "delta-i",
        }
    }
}

/// What to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSpec {
    pub x: String,
    pub y: String,
    pub color: Option<String>,
    pub kind: Kind,
    pub log_x: bool,
    pub log_y: bool,
    pub theory: Vec<Boundary>,
    pub title: Option<String>,
}

/// A labelled set of (x, y) points.
pub(crate) type Group = (Option<String>, Vec<(f64, f64)>);

/// Colours of a value scale, low to high (a perceptually ordered ramp).
const RAMP: [Rgb; 5] = [
    Rgb(48, 18, 120),
    Rgb(40, 110, 200),
    Rgb(30, 170, 130),
    Rgb(200, 200, 50),
    Rgb(240, 120, 30),
];

fn column(header: &[String], name: &str) -> Result<usize> {
    header
        .iter()
        .position(|h| h == name)
        .ok_or_else(|| Error::InvalidParameter {
            name: "column",
            value: name.into(),
            range: format!(
                "a column of the file: {}",
                header[1..header.len().saturating_sub(2)].join(", ")
            ),
        })
}

/// Parses a numeric cell; None where it is empty.
fn number(cell: &str, col: &str, point: &str) -> Result<Option<f64>> {
    if cell.is_empty() {
        return Ok(None);
    }
    cell.parse::<f64>()
        .map(Some)
        .map_err(|_| Error::InvalidParameter {
            name: "column",
            value: format!("{col} = '{cell}' at point {point}"),
            range: "a numeric column for the axes (use --color for a category)".into(),
        })
}

/// Half the distance to the neighbouring grid values (the cell of a phase diagram).
fn half_steps(vals: &[f64], log: bool) -> Vec<(f64, f64, f64)> {
    let t = |v: f64| if log { v.log10() } else { v };
    let u = |v: f64| if log { 10f64.powf(v) } else { v };
    let mut s: Vec<f64> = vals.iter().map(|&v| t(v)).collect();
    s.sort_by(f64::total_cmp);
    s.dedup();
    (0..s.len())
        .map(|k| {
            let lo = if k > 0 {
                0.5 * (s[k - 1] + s[k])
            } else if s.len() > 1 {
                s[0] - 0.5 * (s[1] - s[0])
            } else {
                s[0] - 0.5
            };
            let hi = if k + 1 < s.len() {
                0.5 * (s[k] + s[k + 1])
            } else if s.len() > 1 {
                s[k] + 0.5 * (s[k] - s[k - 1])
            } else {
                s[k] + 0.5
            };
            (u(s[k]), u(lo), u(hi))
        })
        .collect()
}

/// The chart of `rows` (the failed points left out).
pub fn chart(header: &[String], rows: &Rows, spec: &PlotSpec) -> Result<Chart> {
    let (ix, iy) = (column(header, &spec.x)?, column(header, &spec.y)?);
    let ic = spec
        .color
        .as_deref()
        .map(|c| column(header, c))
        .transpose()?;
    let status = header.len() - 2;
    let mut pts: Vec<(f64, f64, Option<String>)> = Vec::new();
    for r in rows.values().filter(|r| r[status] == "ok") {
        let (Some(x), Some(y)) = (
            number(&r[ix], &spec.x, &r[0])?,
            number(&r[iy], &spec.y, &r[0])?,
        ) else {
            continue;
        };
        pts.push((x, y, ic.map(|c| r[c].clone())));
    }
    if pts.is_empty() {
        return Err(Error::InvalidParameter {
            name: "rows",
            value: "none".into(),
            range: format!(
                "points with status ok and values of {} and {}",
                spec.x, spec.y
            ),
        });
    }
    let title = spec.title.clone().unwrap_or_else(|| match &spec.color {
        Some(c) => format!("{} vs {} ({})", spec.y, spec.x, c),
        None => format!("{} vs {}", spec.y, spec.x),
    });
    let mut ch = Chart::new(title, spec.x.clone(), spec.y.clone());
    if spec.log_x {
        ch.x.scale = Scale::Log;
    }
    if spec.log_y {
        ch.y.scale = Scale::Log;
    }
    // the colour column: a value scale when every cell is a number, else categories
    let colors: Option<Vec<String>> = ic.map(|_| {
        pts.iter()
            .map(|p| p.2.clone().unwrap_or_default())
            .collect()
    });
    let numeric: Option<Vec<f64>> = colors.as_ref().and_then(|c| {
        c.iter()
            .map(|s| s.parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect()
    });
    let mut cats: Vec<String> = Vec::new();
    if let (Some(c), None) = (&colors, &numeric) {
        for s in c {
            if !cats.contains(s) {
                cats.push(s.clone());
            }
        }
        cats.sort();
    }
    let cat_color = |s: &str| -> Rgb {
        match s {
            "buckling" | "in" => crate::render::IN_PHASE,
            "wrinkling" | "anti" => crate::render::ANTI_PHASE,
            "none" | "" => crate::render::NO_PHASE,
            _ => PALETTE[1 + cats.iter().position(|c| c == s).unwrap_or(0) % (PALETTE.len() - 1)],
        }
    };
    let bar = numeric.as_ref().map(|v| {
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        ColorBar {
            label: spec.color.clone().unwrap_or_default(),
            range: (lo, hi),
            stops: RAMP.to_vec(),
        }
    });
    match spec.kind {
        Kind::Phase => {
            let xs = half_steps(&pts.iter().map(|p| p.0).collect::<Vec<_>>(), spec.log_x);
            let ys = half_steps(&pts.iter().map(|p| p.1).collect::<Vec<_>>(), spec.log_y);
            let cell = |v: f64, s: &[(f64, f64, f64)]| {
                s.iter()
                    .min_by(|a, b| (a.0 - v).abs().total_cmp(&(b.0 - v).abs()))
                    .map(|c| (c.1, c.2))
                    .expect("non-empty")
            };
            let mut labelled: Vec<String> = Vec::new();
            for (k, (x, y, c)) in pts.iter().enumerate() {
                let ((x0, x1), (y0, y1)) = (cell(*x, &xs), cell(*y, &ys));
                let (color, label, opacity) = match (&bar, c) {
                    (Some(b), _) => (b.color(numeric.as_ref().expect("numeric")[k]), None, 1.0),
                    (None, Some(c)) => {
                        let first = !labelled.contains(c);
                        if first {
                            labelled.push(c.clone());
                        }
                        let label = first.then(|| {
                            if c.is_empty() {
                                "(none)".into()
                            } else {
                                c.clone()
                            }
                        });
                        (cat_color(c), label, 0.6)
                    }
                    (None, None) => (PALETTE[2], None, 0.6),
                };
                ch.regions.push(Region {
                    label,
                    polygon: vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1)],
                    color,
                    opacity,
                });
            }
            // the data's own range, not the cells' outer edges past it
            ch.x.range = Some((xs[0].1, xs[xs.len() - 1].2));
            ch.y.range = Some((ys[0].1, ys[ys.len() - 1].2));
        }
        Kind::Line | Kind::Scatter => {
            let groups: Vec<Group> = match (&colors, &numeric, spec.kind) {
                (Some(c), _, Kind::Line) => {
                    let mut keys: Vec<String> = Vec::new();
                    for s in c {
                        if !keys.contains(s) {
                            keys.push(s.clone());
                        }
                    }
                    keys.into_iter()
                        .map(|key| {
                            let mut v: Vec<(f64, f64)> = pts
                                .iter()
                                .filter(|p| p.2.as_deref() == Some(&key))
                                .map(|p| (p.0, p.1))
                                .collect();
                            v.sort_by(|a, b| a.0.total_cmp(&b.0));
                            (
                                Some(format!("{} = {key}", spec.color.as_deref().unwrap_or(""))),
                                v,
                            )
                        })
                        .collect()
                }
                (Some(_), None, _) => cats
                    .iter()
                    .map(|key| {
                        (
                            Some(key.clone()),
                            pts.iter()
                                .filter(|p| p.2.as_deref() == Some(key))
                                .map(|p| (p.0, p.1))
                                .collect(),
                        )
                    })
                    .collect(),
                _ => {
                    let mut v: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1)).collect();
                    if spec.kind == Kind::Line {
                        v.sort_by(|a, b| a.0.total_cmp(&b.0));
                    }
                    vec![(None, v)]
                }
            };
            for (k, (label, v)) in groups.into_iter().enumerate() {
                let style = match spec.kind {
                    Kind::Line => Style::Line,
                    _ => Style::Points(MARKS[k % MARKS.len()]),
                };
                // a line of a numeric group takes the colour bar's colour of its value
                let value = label
                    .as_deref()
                    .and_then(|l| l.rsplit(" = ").next())
                    .and_then(|v| v.parse::<f64>().ok());
                let color = match (&label, &bar, value) {
                    (Some(_), Some(b), Some(v)) if spec.kind == Kind::Line => b.color(v),
                    (Some(l), _, _) if spec.kind == Kind::Scatter => cat_color(l),
                    _ => PALETTE[k % PALETTE.len()],
                };
                let mut s = Series::new(label.clone().unwrap_or_default(), v, style, color);
                s.label = label;
                if let (Some(b), Kind::Scatter) = (&bar, spec.kind) {
                    s.point_colors = numeric
                        .as_ref()
                        .expect("numeric")
                        .iter()
                        .map(|&x| b.color(x))
                        .collect();
                }
                ch.series.push(s);
            }
        }
    }
    ch.colorbar = bar;
    let b_col = header.iter().position(|h| h == "bm_rigidity");
    let b_fixed = b_col
        .and_then(|i| rows.values().next().and_then(|r| r[i].parse::<f64>().ok()))
        .unwrap_or(0.0);
    let (xlo, xhi) = range(pts.iter().map(|p| p.0));
    let (ylo, yhi) = range(pts.iter().map(|p| p.1));
    for (k, t) in spec.theory.iter().enumerate() {
        let color = PALETTE[(k + 1) % PALETTE.len()];
        let axes = (spec.x.as_str(), spec.y.as_str());
        let curve: Vec<(f64, f64)> = match (t, axes) {
            (Boundary::DeltaC, ("delta", "bm_rigidity")) => sample(ylo, yhi)
                .map(|b| (crate::theory::delta_c(b), b))
                .collect(),
            (Boundary::DeltaC, ("bm_rigidity", "delta")) => sample(xlo, xhi)
                .map(|b| (b, crate::theory::delta_c(b)))
                .collect(),
            (Boundary::DeltaI, ("delta", "stroma_modulus")) => {
                sample(ylo, yhi).map(|k| (delta_i(k, b_fixed), k)).collect()
            }
            (Boundary::DeltaI, ("stroma_modulus", "delta")) => {
                sample(xlo, xhi).map(|k| (k, delta_i(k, b_fixed))).collect()
            }
            (b, _) => {
                return Err(Error::InvalidParameter {
                    name: "theory",
                    value: format!("{} on axes {} and {}", b.name(), spec.x, spec.y),
                    range: "delta-c with axes delta and bm_rigidity; delta-i with axes delta and stroma_modulus".into(),
                });
            }
        };
        let label = match t {
            Boundary::DeltaC => "theory Delta_c = sqrt(2 (1 + 4B))".to_string(),
            Boundary::DeltaI => {
                format!("theory Delta_i = 2^(-1/3) K^(2/3) / (1 - 4B/3), B = {b_fixed}")
            }
        };
        ch.series
            .push(Series::new(label, curve, Style::Line, color));
    }
    Ok(ch)
}

fn delta_i(k: f64, b: f64) -> f64 {
    crate::theory::Theory {
        gamma: 4.0,
        delta: 0.0,
        b,
        k,
        a: 1.0,
    }
    .delta_i()
}

fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    })
}

/// 200 points over [lo, hi] (geometric where both are positive and far apart).
fn sample(lo: f64, hi: f64) -> impl Iterator<Item = f64> {
    let geometric = lo > 0.0 && hi / lo > 50.0;
    (0..200).map(move |k| {
        let t = k as f64 / 199.0;
        if geometric {
            lo * (hi / lo).powf(t)
        } else {
            lo + (hi - lo) * t
        }
    })
}
