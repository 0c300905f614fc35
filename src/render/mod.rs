//! Pictures of tissues: cells as polygons, the basement membrane, and the
//! stroma (drawn only when the model has one, K > 0), at equal scales on both
//! axes, as SVG (and PNG through [`crate::plot::save`]).

use crate::modes::Phase;
use crate::plot::svg::{Anchor, Rgb, Stroke, Svg, TextStyle};
use crate::plot::{ColorBar, Figure, text, ticks};
use crate::tissue::Tissue;

/// Colour of in-phase cells (the paper's blue).
pub const IN_PHASE: Rgb = Rgb(88, 143, 214);
/// Colour of anti-phase cells (the paper's orange).
pub const ANTI_PHASE: Rgb = Rgb(240, 150, 60);
/// Colour of cells without a thickness modulation.
pub const NO_PHASE: Rgb = Rgb(185, 185, 185);
pub mod ring;

const STROMA: Rgb = Rgb(222, 196, 160);
const BM: Rgb = Rgb(120, 40, 30);
/// Light (thin) to dark (thick) cells when coloured by thickness.
pub const THICKNESS_STOPS: [Rgb; 3] = [Rgb(255, 240, 190), Rgb(235, 140, 70), Rgb(150, 30, 30)];

/// Fill colour of a phase.
pub fn phase_color(phase: Phase) -> Rgb {
    match phase {
        Phase::In => IN_PHASE,
        Phase::Anti => ANTI_PHASE,
        Phase::None => NO_PHASE,
    }
}

/// Legend text of a phase.
pub fn phase_label(phase: Phase) -> &'static str {
    match phase {
        Phase::In => "in phase (tau > 0): thicker at the crests",
        Phase::Anti => "anti-phase (tau < 0): thicker in the grooves",
        Phase::None => "no thickness modulation",
    }
}

/// The colour bar's label of cells coloured by their thickness normal to the
/// mid-line ([`crate::tissue::Tissue::cell_thickness`]): the same in every
/// picture, the CLI's and the Python notebook's.
pub const THICKNESS_LABEL: &str = "thickness normal to mid-line / sqrt(A0)";

/// The colour bar of cell thicknesses `th` (widened to 2e-6 where they are all
/// equal, so that a uniform tissue has one colour, not a division by zero).
pub fn thickness_bar(th: &[f64], label: &str) -> ColorBar {
    let (lo, hi) = th
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    let (lo, hi) = if hi - lo > 1e-9 * hi.abs() {
        (lo, hi)
    } else {
        (lo - 1e-6, hi + 1e-6)
    };
    ColorBar {
        label: label.into(),
        range: (lo, hi),
        stops: THICKNESS_STOPS.to_vec(),
    }
}

/// How cells are coloured.
#[derive(Debug, Clone, PartialEq)]
pub enum Coloring {
    /// Every cell by the phase of the shape's thickness modulation, with a legend.
    Phase,
    /// Each cell by its thickness normal to the mid-line, with a colour bar.
    Thickness,
}

/// One tissue picture.
#[derive(Debug, Clone, PartialEq)]
pub struct TissuePicture {
    /// The tissue.
    pub tissue: Tissue,
    /// Caption.
    pub title: String,
    /// Draw the stroma below the basement membrane (only when K > 0).
    pub stroma: bool,
    /// Cell colours.
    pub coloring: Coloring,
}

const WIDTH: f64 = 1200.0;
const LEFT: f64 = 64.0;
const RIGHT: f64 = 24.0;

struct Window {
    x: (f64, f64),
    y: (f64, f64),
    scale: f64,
    stroma_bottom: f64,
}

impl TissuePicture {
    fn right(&self) -> f64 {
        RIGHT
            + self
                .cell_colors()
                .1
                .map_or(0.0, |bar| crate::plot::colorbar_width(&bar) + 20.0)
    }

    fn window(&self) -> Window {
        let t = &self.tissue;
        let n = t.n_cells() as isize;
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in (0..=n).flat_map(|i| [t.basal(i), t.apical(i)]) {
            x0 = x0.min(p[0]);
            x1 = x1.max(p[0]);
            y0 = y0.min(p[1]);
            y1 = y1.max(p[1]);
        }
        let height = (y1 - y0).max(1e-6);
        let depth = if self.stroma {
            (0.35 * height).max(0.5)
        } else {
            0.0
        };
        let pad = 0.08 * height;
        let x = (x0 - pad, x1 + pad);
        let mut y = (y0 - depth - pad, y1 + pad);
        let scale = (WIDTH - LEFT - self.right()) / (x.1 - x.0);
        let min_h = 150.0 / scale;
        if y.1 - y.0 < min_h {
            let mid = 0.5 * (y.0 + y.1);
            y = (mid - 0.5 * min_h, mid + 0.5 * min_h);
        }
        Window {
            x,
            y,
            scale,
            stroma_bottom: y0 - depth,
        }
    }

    /// Height in px of this picture (width 1200 px).
    pub fn height(&self) -> f64 {
        let w = self.window();
        ((w.y.1 - w.y.0) * w.scale).min(1400.0) + 40.0 + 44.0 + self.legend_h()
    }

    fn legend_h(&self) -> f64 {
        if self.coloring == Coloring::Phase {
            26.0
        } else {
            0.0
        }
    }

    fn cell_colors(&self) -> (Vec<Rgb>, Option<ColorBar>) {
        match self.coloring {
            Coloring::Phase => (vec![phase_color(self.tissue.mode_shape().phase)], None),
            Coloring::Thickness => {
                let th = self.tissue.cell_thickness();
                let bar = thickness_bar(&th, THICKNESS_LABEL);
                (th.iter().map(|&v| bar.color(v)).collect(), Some(bar))
            }
        }
    }

    /// Draws the picture with its top-left corner at (0, top) of `s`.
    pub fn draw(&self, s: &mut Svg, top: f64) {
        let w = self.window();
        let plot_h = ((w.y.1 - w.y.0) * w.scale).min(1400.0);
        let (left, ptop) = (LEFT, top + 40.0);
        let px = |p: [f64; 2]| {
            (
                left + (p[0] - w.x.0) * w.scale,
                ptop + plot_h - (p[1] - w.y.0) * w.scale,
            )
        };
        let fit = (WIDTH - 20.0) / text::width(&self.title, 16.0, false);
        s.text(
            (0.5 * WIDTH, top + 20.0),
            &self.title,
            TextStyle::new((16.0 * fit.min(1.0)).max(10.0), Anchor::Middle),
            &[("class", "title".into())],
        );
        let t = &self.tissue;
        let n = t.n_cells() as isize;
        let plot_w = WIDTH - LEFT - self.right();
        s.open_clipped(left, ptop, plot_w, plot_h);
        let basal: Vec<(f64, f64)> = (0..=n).map(|i| px(t.basal(i))).collect();
        if self.stroma {
            let mut poly = basal.clone();
            poly.push(px([t.basal(n)[0], w.stroma_bottom]));
            poly.push(px([t.basal(0)[0], w.stroma_bottom]));
            s.polygon(&poly, STROMA, 0.8, None, &[("class", "stroma".into())]);
        }
        let (colors, bar) = self.cell_colors();
        for i in 0..n {
            let poly: Vec<(f64, f64)> = [t.basal(i), t.basal(i + 1), t.apical(i + 1), t.apical(i)]
                .into_iter()
                .map(px)
                .collect();
            let c = colors[i as usize % colors.len()];
            s.polygon(
                &poly,
                c,
                0.9,
                Some(Stroke::solid(Rgb(30, 30, 30), 0.8)),
                &[("class", "cell".into())],
            );
        }
        s.polyline(&basal, Stroke::solid(BM, 3.0), &[("class", "bm".into())]);
        s.close();
        s.rect(
            (left, ptop, plot_w, plot_h),
            None,
            Some(Stroke::solid(Rgb(120, 120, 120), 1.0)),
            &[],
        );
        // axes in units of sqrt(A0)
        let axis = Stroke::solid(Rgb(90, 90, 90), 1.0);
        let xt = ticks::linear(w.x.0, w.x.1, ((plot_w / 80.0) as usize).clamp(3, 14));
        for k in &xt.major {
            let (a, b) = px([k.pos, w.y.0]);
            s.line((a, b), (a, b + 4.0), axis, &[]);
            s.text(
                (a, b + 13.0),
                &k.label,
                TextStyle::new(12.0, Anchor::Middle),
                &[("class", "tick".into())],
            );
        }
        let yt = ticks::linear(w.y.0, w.y.1, ((plot_h / 45.0) as usize).clamp(2, 10));
        for k in &yt.major {
            let (a, b) = px([w.x.0, k.pos]);
            s.line((a - 4.0, b), (a, b), axis, &[]);
            s.text(
                (a - 6.0, b),
                &k.label,
                TextStyle::new(12.0, Anchor::End),
                &[("class", "tick".into())],
            );
        }
        s.text(
            (left + 0.5 * plot_w, ptop + plot_h + 32.0),
            "x / sqrt(A0)",
            TextStyle::new(13.0, Anchor::Middle),
            &[],
        );
        s.text(
            (8.0, ptop + 0.5 * plot_h),
            "y / sqrt(A0)",
            TextStyle {
                vertical: true,
                ..TextStyle::new(13.0, Anchor::Middle)
            },
            &[],
        );
        if let Some(bar) = bar {
            crate::plot::draw_colorbar(s, &bar, left + plot_w + 20.0, ptop, plot_h);
        }
        if self.coloring == Coloring::Phase {
            let phase = t.mode_shape().phase;
            let y = ptop + plot_h + 52.0;
            s.rect(
                (left, y - 6.0, 22.0, 12.0),
                Some((phase_color(phase), 0.9)),
                Some(Stroke::solid(Rgb(30, 30, 30), 0.8)),
                &[],
            );
            let mut label = phase_label(phase).to_string();
            if self.stroma {
                label.push_str(";  beige: stroma");
            }
            label.push_str(";  dark red line: basement membrane");
            s.text(
                (left + 30.0, y),
                &label,
                TextStyle::new(13.0, Anchor::Start),
                &[("class", "legend".into())],
            );
        }
    }
}

impl Figure for TissuePicture {
    fn svg(&self) -> String {
        let mut s = Svg::new(WIDTH, self.height());
        self.draw(&mut s, 0.0);
        s.finish()
    }
}

/// Several tissue pictures stacked vertically in one figure.
pub struct Stack(pub Vec<TissuePicture>);

impl Figure for Stack {
    fn svg(&self) -> String {
        let total: f64 = self.0.iter().map(|p| p.height()).sum();
        let mut s = Svg::new(WIDTH, total.max(10.0));
        let mut top = 0.0;
        for p in &self.0 {
            p.draw(&mut s, top);
            top += p.height();
        }
        s.finish()
    }
}
