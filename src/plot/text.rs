//! Text measurement with the bundled DejaVu Sans (the font every picture uses),
//! so that layouts (label margins, legend boxes) fit the text that is drawn.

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

/// Advance width in px of `s` at `size` px (no kerning: layout needs only an upper bound).
pub fn width(s: &str, size: f64, bold: bool) -> f64 {
    let f = faces();
    let face = if bold { &f.bold } else { &f.regular };
    let em = face.units_per_em() as f64;
    let units: f64 = s
        .chars()
        .map(|c| {
            face.glyph_index(c)
                .and_then(|g| face.glyph_hor_advance(g))
                .map(|a| a as f64)
                .unwrap_or(0.6 * em)
        })
        .sum();
    units / em * size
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
}
