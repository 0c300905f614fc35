//! A minimal SVG writer with sub-pixel coordinates.
//!
//! Written by hand because plotters' SVG backend snaps every coordinate to
//! whole pixels (its backend coordinates are `i32`), picks its own ticks and
//! writes anonymous elements; the figures need exact 1-2-5 ticks, curves
//! placed to 0.01 px, and elements a test can find by class and map back to
//! data through the axis attributes written beside them.

use std::fmt::Write as _;

/// An RGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// `#rrggbb`.
    pub fn hex(&self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }

    /// Linear blend towards `other` by `t` in [0, 1].
    pub fn mix(&self, other: Rgb, t: f64) -> Rgb {
        let t = t.clamp(0.0, 1.0);
        let m = |a: u8, b: u8| (a as f64 + t * (b as f64 - a as f64)).round() as u8;
        Rgb(m(self.0, other.0), m(self.1, other.1), m(self.2, other.2))
    }
}

/// Black.
pub const BLACK: Rgb = Rgb(0, 0, 0);
/// White.
pub const WHITE: Rgb = Rgb(255, 255, 255);

/// A stroke: colour, width, optional dash pattern.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    /// Colour.
    pub color: Rgb,
    /// Width in px.
    pub width: f64,
    /// Dash and gap lengths in px.
    pub dash: Option<(f64, f64)>,
}

impl Stroke {
    /// A solid stroke.
    pub fn solid(color: Rgb, width: f64) -> Self {
        Stroke {
            color,
            width,
            dash: None,
        }
    }

    fn attrs(&self) -> String {
        let mut s = format!(
            " stroke=\"{}\" stroke-width=\"{}\"",
            self.color.hex(),
            num(self.width)
        );
        if let Some((a, b)) = self.dash {
            let _ = write!(s, " stroke-dasharray=\"{} {}\"", num(a), num(b));
        }
        s
    }
}

/// Horizontal text anchor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// Text starts at x.
    Start,
    /// Text is centred on x.
    Middle,
    /// Text ends at x.
    End,
}

/// How a text is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextStyle {
    /// Font size in px.
    pub size: f64,
    /// Horizontal anchor.
    pub anchor: Anchor,
    /// Bold face.
    pub bold: bool,
    /// Colour.
    pub color: Rgb,
    /// Rotated by -90 degrees about its anchor (a y-axis label).
    pub vertical: bool,
}

impl TextStyle {
    /// Regular text of `size` px anchored at `anchor`.
    pub fn new(size: f64, anchor: Anchor) -> Self {
        TextStyle {
            size,
            anchor,
            bold: false,
            color: Rgb(20, 20, 20),
            vertical: false,
        }
    }
}

/// Coordinates with two decimals: 0.01 px is far below what any renderer shows.
pub fn num(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// Escapes text for XML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Extra attributes of an element: `class` and `data-*`.
pub type Attrs<'a> = &'a [(&'a str, String)];

fn attrs(a: Attrs) -> String {
    let mut s = String::new();
    for (k, v) in a {
        let _ = write!(s, " {k}=\"{}\"", escape(v));
    }
    s
}

/// An SVG document under construction.
#[derive(Debug, Clone)]
pub struct Svg {
    buf: String,
    /// Width in px.
    pub width: f64,
    /// Height in px.
    pub height: f64,
    next_id: usize,
    /// Glyphs used, defined once at the end of the document.
    glyphs: Vec<(u16, bool)>,
}

impl Svg {
    /// A white canvas of `width` x `height` px.
    pub fn new(width: f64, height: f64) -> Self {
        let mut buf = String::new();
        let _ = write!(
            buf,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n\
             <rect width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>\n",
            w = num(width),
            h = num(height)
        );
        Svg {
            buf,
            width,
            height,
            next_id: 0,
            glyphs: Vec::new(),
        }
    }

    /// A straight line.
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), s: Stroke, extra: Attrs) {
        let _ = writeln!(
            self.buf,
            "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\"{}{}/>",
            num(a.0),
            num(a.1),
            num(b.0),
            num(b.1),
            s.attrs(),
            attrs(extra)
        );
    }

    fn points(pts: &[(f64, f64)]) -> String {
        let mut s = String::with_capacity(pts.len() * 14);
        for (i, p) in pts.iter().enumerate() {
            if i > 0 {
                s.push(' ');
            }
            let _ = write!(s, "{},{}", num(p.0), num(p.1));
        }
        s
    }

    /// An open polyline.
    pub fn polyline(&mut self, pts: &[(f64, f64)], s: Stroke, extra: Attrs) {
        if pts.len() < 2 {
            return;
        }
        let _ = writeln!(
            self.buf,
            "<polyline points=\"{}\" fill=\"none\" stroke-linejoin=\"round\" stroke-linecap=\"round\"{}{}/>",
            Self::points(pts),
            s.attrs(),
            attrs(extra)
        );
    }

    /// A closed polygon, filled, optionally outlined.
    pub fn polygon(
        &mut self,
        pts: &[(f64, f64)],
        fill: Rgb,
        opacity: f64,
        stroke: Option<Stroke>,
        extra: Attrs,
    ) {
        let st = stroke.map(|s| s.attrs()).unwrap_or_default();
        let _ = writeln!(
            self.buf,
            "<polygon points=\"{}\" fill=\"{}\" fill-opacity=\"{}\" stroke-linejoin=\"round\"{}{}/>",
            Self::points(pts),
            fill.hex(),
            num(opacity),
            st,
            attrs(extra)
        );
    }

    /// A rectangle.
    pub fn rect(
        &mut self,
        (x, y, w, h): (f64, f64, f64, f64),
        fill: Option<(Rgb, f64)>,
        stroke: Option<Stroke>,
        extra: Attrs,
    ) {
        let f = match fill {
            Some((c, o)) => format!(" fill=\"{}\" fill-opacity=\"{}\"", c.hex(), num(o)),
            None => " fill=\"none\"".into(),
        };
        let st = stroke.map(|s| s.attrs()).unwrap_or_default();
        let _ = writeln!(
            self.buf,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"{f}{st}{}/>",
            num(x),
            num(y),
            num(w.max(0.0)),
            num(h.max(0.0)),
            attrs(extra)
        );
    }

    /// A circle.
    pub fn circle(
        &mut self,
        c: (f64, f64),
        r: f64,
        fill: Option<Rgb>,
        stroke: Option<Stroke>,
        extra: Attrs,
    ) {
        let f = fill.map(|c| c.hex()).unwrap_or_else(|| "none".into());
        let st = stroke.map(|s| s.attrs()).unwrap_or_default();
        let _ = writeln!(
            self.buf,
            "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{f}\"{st}{}/>",
            num(c.0),
            num(c.1),
            num(r),
            attrs(extra)
        );
    }

    /// A text whose anchor point is (x, y), vertically centred on y, drawn as glyph
    /// outlines (see [`super::text`]); the text itself is in the group's `data-text`
    /// and its `<title>`.
    pub fn text(&mut self, pos: (f64, f64), s: &str, st: TextStyle, extra: Attrs) {
        let em = super::text::units_per_em();
        let w = super::text::width(s, st.size, st.bold);
        let start = match st.anchor {
            Anchor::Start => 0.0,
            Anchor::Middle => -0.5 * w,
            Anchor::End => -w,
        };
        // baseline 0.36 em below the centre line: DejaVu's cap height is 0.73 em
        let k = st.size / em;
        let (x, y) = pos;
        let transform = if st.vertical {
            format!(
                "translate({} {}) rotate(-90) translate({} 0) scale({} {})",
                num(x + 0.36 * st.size),
                num(y),
                num(start),
                k,
                -k
            )
        } else {
            format!(
                "translate({} {}) scale({} {})",
                num(x + start),
                num(y + 0.36 * st.size),
                k,
                -k
            )
        };
        let _ = write!(
            self.buf,
            "<g transform=\"{transform}\" fill=\"{}\" data-text=\"{}\"{}><title>{}</title>",
            st.color.hex(),
            escape(s),
            attrs(extra),
            escape(s)
        );
        let mut at = 0.0;
        for c in s.chars() {
            let (g, adv) = super::text::glyph(c, st.bold);
            let key = (g, st.bold);
            if !self.glyphs.contains(&key) {
                self.glyphs.push(key);
            }
            if c != ' ' {
                let _ = write!(
                    self.buf,
                    "<use href=\"#g{}{g}\" x=\"{at}\"/>",
                    if st.bold { "b" } else { "" }
                );
            }
            at += adv;
        }
        self.buf.push_str("</g>\n");
    }

    /// Opens a group with attributes; close it with [`Svg::close`].
    pub fn open(&mut self, extra: Attrs) {
        let _ = writeln!(self.buf, "<g{}>", attrs(extra));
    }

    /// Opens a group translated by (dx, dy).
    pub fn open_translated(&mut self, dx: f64, dy: f64) {
        let _ = writeln!(
            self.buf,
            "<g transform=\"translate({} {})\">",
            num(dx),
            num(dy)
        );
    }

    /// Opens a group clipped to a rectangle.
    pub fn open_clipped(&mut self, x: f64, y: f64, w: f64, h: f64) {
        self.next_id += 1;
        let id = format!("clip{}", self.next_id);
        let _ = writeln!(
            self.buf,
            "<clipPath id=\"{id}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>\n<g clip-path=\"url(#{id})\">",
            num(x),
            num(y),
            num(w),
            num(h)
        );
    }

    /// Closes the innermost group.
    pub fn close(&mut self) {
        self.buf.push_str("</g>\n");
    }

    /// The finished document.
    pub fn finish(mut self) -> String {
        self.buf.push_str("<defs>\n");
        for &(g, bold) in &self.glyphs {
            let _ = writeln!(
                self.buf,
                "<path id=\"g{}{g}\" d=\"{}\"/>",
                if bold { "b" } else { "" },
                super::text::outline(g, bold)
            );
        }
        self.buf.push_str("</defs>\n</svg>\n");
        self.buf
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_escaping_is_xml_safe() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(1.256), "1.26");
        assert_eq!(num(-0.001), "0");
        assert_eq!(escape("a < b & \"c\""), "a &lt; b &amp; &quot;c&quot;");
        let mut s = Svg::new(10.0, 10.0);
        s.text(
            (1.0, 1.0),
            "|tau| < 1",
            TextStyle::new(12.0, Anchor::Start),
            &[],
        );
        let doc = s.finish();
        roxmltree::Document::parse(&doc).unwrap();
    }
}
