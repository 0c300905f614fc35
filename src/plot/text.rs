//! Text with the bundled DejaVu Sans: measurement for layout, and glyph
//! outlines, so that pictures carry their text as shapes.
//!
//! Text is drawn as outlines (each glyph defined once per document and placed
//! with `<use>`) rather than SVG `<text>`: the picture then looks the same in
//! every viewer whatever fonts it has, and the rasteriser needs no font
//! shaping stack (resvg's text support is 60 % of a fresh build).

use std::fmt::Write as _;
use std::sync::OnceLock;

struct Faces {
    regular: ttf_parser::Face<'static>,
    bold: ttf_parser::Face<'static>,
}

fn faces() -> &'static Faces {
    static F: OnceLock<Faces> = OnceLock::new();
    F.get_or_init(|| Faces {
        // the bundled fonts are valid TrueType files
        regular: ttf_parser::Face::parse(dejavu::sans::regular(), 0).expect("DejaVu Sans"),
        bold: ttf_parser::Face::parse(dejavu::sans::bold(), 0).expect("DejaVu Sans Bold"),
    })
}

fn face(bold: bool) -> &'static ttf_parser::Face<'static> {
    let f = faces();
    if bold { &f.bold } else { &f.regular }
}

/// Units per em of the bundled faces.
pub fn units_per_em() -> f64 {
    face(false).units_per_em() as f64
}

/// The glyph of a character and its advance in font units (a missing glyph is
/// drawn as DejaVu's notdef box, 0.6 em wide).
pub fn glyph(c: char, bold: bool) -> (u16, f64) {
    let f = face(bold);
    let g = f.glyph_index(c).unwrap_or(ttf_parser::GlyphId(0));
    let adv = f
        .glyph_hor_advance(g)
        .map(|a| a as f64)
        .unwrap_or(0.6 * f.units_per_em() as f64);
    (g.0, adv)
}

/// Advance width in px of `s` at `size` px (no kerning: layout needs only an upper bound).
pub fn width(s: &str, size: f64, bold: bool) -> f64 {
    let units: f64 = s.chars().map(|c| glyph(c, bold).1).sum();
    units / units_per_em() * size
}

/// SVG path data of a glyph's outline in font units, y up (empty for a blank glyph).
pub fn outline(id: u16, bold: bool) -> String {
    struct Path(String);
    impl ttf_parser::OutlineBuilder for Path {
        fn move_to(&mut self, x: f32, y: f32) {
            let _ = write!(self.0, "M{x} {y}");
        }
        fn line_to(&mut self, x: f32, y: f32) {
            let _ = write!(self.0, "L{x} {y}");
        }
        fn quad_to(&mut self, x1: f32, y1: f32, x: f32, y: f32) {
            let _ = write!(self.0, "Q{x1} {y1} {x} {y}");
        }
        fn curve_to(&mut self, x1: f32, y1: f32, x2: f32, y2: f32, x: f32, y: f32) {
            let _ = write!(self.0, "C{x1} {y1} {x2} {y2} {x} {y}");
        }
        fn close(&mut self) {
            self.0.push('Z');
        }
    }
    let mut p = Path(String::new());
    let _ = face(bold).outline_glyph(ttf_parser::GlyphId(id), &mut p);
    p.0
}

#[cfg(test)]
mod tests {
    #[test]
    fn widths_grow_with_text_and_size() {
        let a = super::width("0.001", 15.0, false);
        assert!(a > 20.0 && a < 60.0, "{a}");
        assert!(super::width("0.0015", 15.0, false) > a);
        assert!((super::width("0.001", 30.0, false) - 2.0 * a).abs() < 1e-9);
        assert!(super::width("W", 15.0, true) > super::width("W", 15.0, false));
    }

    #[test]
    fn digits_and_superscripts_have_outlines() {
        for c in ['0', '7', '\u{207b}', '\u{00b3}', '\u{00d7}', 'Δ'] {
            let (g, adv) = super::glyph(c, false);
            assert!(g != 0 && adv > 0.0, "{c}");
            assert!(super::outline(g, false).starts_with('M'), "{c}");
        }
        assert!(super::outline(super::glyph(' ', false).0, false).is_empty());
    }
}
