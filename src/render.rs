//! Pictures of tissues (SVG and PNG through plotters, font from the `dejavu`
//! crate, so no system font libraries are needed).

use crate::error::{Error, Result};
use crate::tissue::{Phase, Tissue};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// Colour of in-phase cells (the paper's blue).
pub const IN_PHASE: RGBColor = RGBColor(88, 143, 214);
/// Colour of anti-phase cells (the paper's orange).
pub const ANTI_PHASE: RGBColor = RGBColor(240, 150, 60);
/// Colour of cells without a thickness modulation.
pub const NO_PHASE: RGBColor = RGBColor(185, 185, 185);
const STROMA: RGBColor = RGBColor(222, 196, 160);
const BM: RGBColor = RGBColor(120, 40, 30);

/// Registers DejaVu Sans as plotters' "sans-serif" family; call before the first plot.
pub fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for (style, bytes) in [
            (FontStyle::Normal, dejavu::sans::regular()),
            (FontStyle::Bold, dejavu::sans::bold()),
            (FontStyle::Italic, dejavu::sans::oblique()),
            (FontStyle::Oblique, dejavu::sans::oblique()),
        ] {
            // The bundled font is valid; a failure would only lose text, not the plot.
            let _ = plotters::style::register_font("sans-serif", style, bytes);
        }
    });
}

/// Fill colour of a phase.
pub fn phase_color(phase: Phase) -> RGBColor {
    match phase {
        Phase::In => IN_PHASE,
        Phase::Anti => ANTI_PHASE,
        Phase::None => NO_PHASE,
    }
}

fn render_err(path: &Path) -> impl Fn(String) -> Error + '_ {
    move |message| Error::Render {
        path: path.to_path_buf(),
        message,
    }
}

/// Something that can draw itself on any plotters backend.
pub trait Figure {
    /// Draws onto `root`; errors are messages.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String>;
}

/// Draws `fig` into `stem.svg` and `stem.png` (each written atomically);
/// returns the two paths.
pub fn save_both<F: Figure>(stem: &Path, size: (u32, u32), fig: &F) -> Result<Vec<PathBuf>> {
    register_fonts();
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        fig.draw(&root).map_err(render_err(&svg))?;
        root.present()
            .map_err(|e| render_err(&svg)(e.to_string()))?;
    }
    crate::io::write_atomic(&svg, text.as_bytes())?;
    let dir = png.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        action: "write",
        path: png.clone(),
        source,
    })?;
    let tmp = dir.join(format!(
        ".{}.tmp{}.png",
        png.file_stem().unwrap_or_default().to_string_lossy(),
        std::process::id()
    ));
    {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        fig.draw(&root).map_err(render_err(&png))?;
        root.present()
            .map_err(|e| render_err(&png)(e.to_string()))?;
    }
    std::fs::rename(&tmp, &png).map_err(|source| Error::Io {
        action: "write",
        path: png.clone(),
        source,
    })?;
    Ok(vec![svg, png])
}

/// Visible window of a tissue picture: (x range, y range, y of the stroma's bottom).
fn window(t: &Tissue, data_px: f64) -> ((f64, f64), (f64, f64), f64) {
    let n = t.n_cells() as isize;
    let pts: Vec<[f64; 2]> = (0..=n).flat_map(|i| [t.basal(i), t.apical(i)]).collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in &pts {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y0 = y0.min(p[1]);
        y1 = y1.max(p[1]);
    }
    let height = (y1 - y0).max(1e-6);
    let depth = (0.35 * height).max(0.5);
    let pad = 0.1 * height;
    let (xa, xb) = (x0 - pad, x1 + pad);
    let (mut ya, mut yb) = (y0 - depth - pad, y1 + pad);
    // equal scales on both axes; at least 160 px of height
    let scale = data_px / (xb - xa);
    let min_h = 160.0 / scale;
    if yb - ya < min_h {
        let mid = 0.5 * (ya + yb);
        ya = mid - 0.5 * min_h;
        yb = mid + 0.5 * min_h;
    }
    ((xa, xb), (ya, yb), y0 - depth)
}

/// Draws a tissue: cells as polygons filled by `colors` (one per cell), the BM
/// line, the stroma below; axes in units of sqrt(A0).
pub fn draw_tissue<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    t: &Tissue,
    colors: &[RGBColor],
    title: &str,
) -> std::result::Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (w, _) = root.dim_in_pixel();
    let ((xa, xb), (ya, yb), bottom) = window(t, w as f64 - 110.0);
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(58)
        .build_cartesian_2d(xa..xb, ya..yb)
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x / sqrt(A0)")
        .y_desc("y / sqrt(A0)")
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(e)?;
    let n = t.n_cells() as isize;
    let basal: Vec<(f64, f64)> = (0..=n).map(|i| t.basal(i)).map(|p| (p[0], p[1])).collect();
    let mut stroma = basal.clone();
    stroma.push((basal[n as usize].0, bottom));
    stroma.push((basal[0].0, bottom));
    chart
        .draw_series(std::iter::once(Polygon::new(
            stroma,
            STROMA.mix(0.8).filled(),
        )))
        .map_err(e)?;
    for i in 0..n {
        let poly: Vec<(f64, f64)> = [t.basal(i), t.basal(i + 1), t.apical(i + 1), t.apical(i)]
            .iter()
            .map(|p| (p[0], p[1]))
            .collect();
        let c = colors[i as usize % colors.len().max(1)];
        chart
            .draw_series(std::iter::once(Polygon::new(
                poly.clone(),
                c.mix(0.85).filled(),
            )))
            .map_err(e)?;
        let mut outline = poly;
        outline.push(outline[0]);
        chart
            .draw_series(std::iter::once(PathElement::new(
                outline,
                BLACK.stroke_width(1),
            )))
            .map_err(e)?;
    }
    chart
        .draw_series(std::iter::once(PathElement::new(basal, BM.stroke_width(3))))
        .map_err(e)?;
    Ok(())
}

/// A tissue picture as a [`Figure`].
pub struct TissueFigure<'a> {
    /// The tissue.
    pub tissue: &'a Tissue,
    /// Cell colours, cycled.
    pub colors: &'a [RGBColor],
    /// Caption.
    pub title: &'a str,
}

impl Figure for TissueFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        draw_tissue(root, self.tissue, self.colors, self.title)
    }
}

/// Picture size for a tissue: 1200 px wide, height from equal axis scales.
pub fn tissue_size(t: &Tissue) -> (u32, u32) {
    let width = 1200u32;
    let ((xa, xb), (ya, yb), _) = window(t, width as f64 - 110.0);
    let h = ((yb - ya) / (xb - xa) * (width as f64 - 110.0) + 100.0).clamp(260.0, 1600.0);
    (width, h as u32)
}

/// Writes `stem.svg` and `stem.png` of a tissue, cells coloured by the phase of its
/// thickness modulation (in phase blue, anti-phase orange, none grey).
pub fn save_tissue(stem: &Path, t: &Tissue, title: &str) -> Result<Vec<PathBuf>> {
    let colors = [phase_color(t.mode_shape().phase)];
    save_both(
        stem,
        tissue_size(t),
        &TissueFigure {
            tissue: t,
            colors: &colors,
            title,
        },
    )
}
