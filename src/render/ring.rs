//! Pictures of rings: the cells as polygons coloured by thickness, the lumen,
//! the basement membrane and, with an environment, its rest circle R_s, at
//! equal scales on both axes (SVG, and PNG through [`crate::plot::save`]).

use super::{BM, STROMA};
use crate::error::Result;
use crate::params::RingParams;
use crate::plot::svg::{Anchor, Rgb, Stroke, Svg, TextStyle};
use crate::plot::{ColorBar, Figure, text};
use crate::ring::Ring;

const LUMEN: Rgb = Rgb(214, 232, 246);
const SIZE: f64 = 760.0;
const BAR: f64 = 150.0;

/// One ring's picture.
///
/// ```
/// use epiflex::params::{Apical, RingParams};
/// use epiflex::plot::Figure;
/// use epiflex::render::ring::RingPicture;
/// use epiflex::ring::Ring;
/// use epiflex::Params;
/// let ring = Ring::stress_free(&RingParams::new(Params::new(20), Apical::Inside)).unwrap();
/// let svg = RingPicture { ring, title: "N = 20".into(), environment: None }.svg();
/// assert_eq!(svg.matches("class=\"cell\"").count(), 20);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RingPicture {
    /// The ring.
    pub ring: Ring,
    /// Caption.
    pub title: String,
    /// The environment's rest circle, drawn dashed with the environment shaded
    /// beyond the basal surface; None without one.
    pub environment: Option<RestCircle>,
}

/// An environment's rest circle: radius R_s about the point it is measured
/// from (the origin for Winkler springs, the basal vertices' mean for an
/// elastic continuum: docs/model.md, "A ring's environment").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestCircle {
    /// Its centre.
    pub centre: [f64; 2],
    /// R_s.
    pub radius: f64,
}

impl RestCircle {
    /// The rest circle of the ring `r` in the state `ring`; None without an environment.
    pub fn of(r: &RingParams, ring: &Ring) -> Result<Option<RestCircle>> {
        if r.environment_stiffness == 0.0 {
            return Ok(None);
        }
        let n = ring.n_cells();
        let centre = if r.elastic_environment() {
            let s = (0..n).fold([0.0, 0.0], |c, i| {
                let b = ring.basal(i);
                [c[0] + b[0], c[1] + b[1]]
            });
            [s[0] / n as f64, s[1] / n as f64]
        } else {
            [0.0, 0.0]
        };
        Ok(Some(RestCircle {
            centre,
            radius: crate::theory::ring::rest_radius(r)?,
        }))
    }
}

/// Each cell's thickness: the mean length of its two lateral edges.
pub fn cell_thickness(r: &Ring) -> Vec<f64> {
    let n = r.n_cells();
    let lateral = |i: usize| {
        let (b, a) = (r.basal(i), r.apical_vertex(i));
        (a[0] - b[0]).hypot(a[1] - b[1])
    };
    (0..n)
        .map(|i| 0.5 * (lateral(i) + lateral((i + 1) % n)))
        .collect()
}

impl RingPicture {
    fn bar(&self) -> ColorBar {
        super::thickness_bar(
            &cell_thickness(&self.ring),
            "cell thickness (mean lateral length) / sqrt(A0)",
        )
    }

    /// The centre and half-width of the square window, in sqrt(A0).
    fn window(&self) -> ([f64; 2], f64) {
        let r = &self.ring;
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        let mut grow = |p: [f64; 2]| {
            x0 = x0.min(p[0]);
            x1 = x1.max(p[0]);
            y0 = y0.min(p[1]);
            y1 = y1.max(p[1]);
        };
        for i in 0..r.n_cells() {
            grow(r.basal(i));
            grow(r.apical_vertex(i));
        }
        if let Some(RestCircle {
            centre: c,
            radius: rs,
        }) = self.environment
        {
            grow([c[0] - rs, c[1] - rs]);
            grow([c[0] + rs, c[1] + rs]);
        }
        let c = [0.5 * (x0 + x1), 0.5 * (y0 + y1)];
        (c, 0.5 * (x1 - x0).max(y1 - y0).max(1e-6) * 1.12)
    }
}

/// Width and height of one ring's picture in px.
const WIDTH: f64 = 20.0 + SIZE + BAR;
const HEIGHT: f64 = 40.0 + SIZE + 50.0;

impl Figure for RingPicture {
    fn svg(&self) -> String {
        let mut s = Svg::new(WIDTH, HEIGHT);
        self.draw(&mut s, 0.0, 0.0);
        s.finish()
    }
}

/// Several rings' pictures in a grid of two columns (a branch's shapes).
pub struct RingGrid(pub Vec<RingPicture>);

impl Figure for RingGrid {
    fn svg(&self) -> String {
        let rows = self.0.len().div_ceil(2).max(1);
        let cols = self.0.len().clamp(1, 2);
        let mut s = Svg::new(cols as f64 * WIDTH, rows as f64 * HEIGHT);
        for (k, p) in self.0.iter().enumerate() {
            p.draw(&mut s, (k % 2) as f64 * WIDTH, (k / 2) as f64 * HEIGHT);
        }
        s.finish()
    }
}

impl RingPicture {
    /// Draws the picture with its top-left corner at (x0, y0) of `s`.
    pub fn draw(&self, s: &mut Svg, x0: f64, y0: f64) {
        let (top, left) = (y0 + 40.0, x0 + 20.0);
        let width = WIDTH;
        let fit = (width - 20.0) / text::width(&self.title, 16.0, false);
        s.text(
            (x0 + 0.5 * width, y0 + 20.0),
            &self.title,
            TextStyle::new((16.0 * fit.min(1.0)).max(10.0), Anchor::Middle),
            &[("class", "title".into())],
        );
        let (c, half) = self.window();
        let scale = 0.5 * SIZE / half;
        let px = |p: [f64; 2]| {
            (
                left + 0.5 * SIZE + (p[0] - c[0]) * scale,
                top + 0.5 * SIZE - (p[1] - c[1]) * scale,
            )
        };
        let r = &self.ring;
        let n = r.n_cells();
        let basal: Vec<(f64, f64)> = (0..n).map(|i| px(r.basal(i))).collect();
        let apical: Vec<(f64, f64)> = (0..n).map(|i| px(r.apical_vertex(i))).collect();
        let (inner, outer) = match r.apical {
            crate::params::Apical::Inside => (&apical, &basal),
            crate::params::Apical::Outside => (&basal, &apical),
        };
        let env = self.environment.is_some();
        s.open_clipped(left, top, SIZE, SIZE);
        if env && r.apical == crate::params::Apical::Inside {
            // the environment around the basal side: shade the window, then clear the ring
            s.rect((left, top, SIZE, SIZE), Some((STROMA, 0.8)), None, &[]);
            s.polygon(outer, Rgb(255, 255, 255), 1.0, None, &[]);
        }
        let core = if env { STROMA } else { LUMEN };
        let lumen_fill = if r.apical == crate::params::Apical::Outside {
            core
        } else {
            LUMEN
        };
        s.polygon(inner, lumen_fill, 0.9, None, &[("class", "lumen".into())]);
        let bar = self.bar();
        for (i, t) in cell_thickness(r).into_iter().enumerate() {
            let j = (i + 1) % n;
            let poly = [basal[i], basal[j], apical[j], apical[i]];
            s.polygon(
                &poly,
                bar.color(t),
                0.95,
                Some(Stroke::solid(Rgb(30, 30, 30), 0.8)),
                &[("class", "cell".into())],
            );
        }
        let mut closed = basal.clone();
        closed.push(basal[0]);
        s.polyline(&closed, Stroke::solid(BM, 3.0), &[("class", "bm".into())]);
        if let Some(RestCircle { centre, radius: rs }) = self.environment {
            let o = px(centre);
            s.circle(
                o,
                rs * scale,
                None,
                Some(Stroke {
                    dash: Some((6.0, 4.0)),
                    ..Stroke::solid(Rgb(90, 70, 40), 1.5)
                }),
                &[("class", "rest-circle".into())],
            );
        }
        s.close();
        s.rect(
            (left, top, SIZE, SIZE),
            None,
            Some(Stroke::solid(Rgb(120, 120, 120), 1.0)),
            &[],
        );
        // a scale bar of one cell width sqrt(A0)
        let (x, y) = (left + 16.0, top + SIZE - 16.0);
        s.line(
            (x, y),
            (x + scale, y),
            Stroke::solid(Rgb(20, 20, 20), 3.0),
            &[],
        );
        s.text(
            (x + 0.5 * scale, y - 10.0),
            "sqrt(A0)",
            TextStyle::new(12.0, Anchor::Middle),
            &[],
        );
        crate::plot::draw_colorbar(s, &bar, left + SIZE + 20.0, top, SIZE);
        let mut legend = String::from("blue: lumen;  dark red line: basement membrane");
        if env {
            legend.push_str(";  beige: environment, dashed: its rest radius R_s");
        }
        s.text(
            (left, top + SIZE + 24.0),
            &legend,
            TextStyle::new(13.0, Anchor::Start),
            &[("class", "legend".into())],
        );
    }
}
