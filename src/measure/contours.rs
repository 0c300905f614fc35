//! The apical and basal contours of one cross-section (CSV `surface,x,y`), read
//! and checked: each surface a polyline in order along the tissue, a graph
//! over x (left to right; a contour given right to left is turned round), not
//! crossing itself or the other surface, apical above basal.

use crate::error::{Error, Result};
use std::path::Path;

/// Fewest points a surface must have: a fit of a sinusoid with three harmonics
/// and a tilt has nine coefficients.
pub const MIN_POINTS: usize = 16;

/// The two surfaces, x increasing, in the image's units.
#[derive(Debug, Clone, PartialEq)]
pub struct Contours {
    pub apical: Vec<(f64, f64)>,
    pub basal: Vec<(f64, f64)>,
}

fn bad(path: &Path, message: String) -> Error {
    Error::BadFile {
        path: path.to_path_buf(),
        message,
    }
}

impl Contours {
    /// Reads `surface,x,y` rows (a header line `surface,x,y` first), checks them.
    ///
    /// ```
    /// let mut csv = String::from("surface,x,y\n");
    /// for i in 0..40 {
    ///     let x = i as f64 * 0.5;
    ///     let y = (x * 0.7).sin();
    ///     csv += &format!("basal,{x},{y}\napical,{x},{}\n", y + 2.0);
    /// }
    /// let c = epiflex::measure::Contours::parse(&csv, "inline.csv".as_ref()).unwrap();
    /// assert_eq!(c.basal.len(), 40);
    /// ```
    pub fn parse(text: &str, path: &Path) -> Result<Contours> {
        let (apical, basal) = surfaces(text, path)?;
        Contours::new(apical, basal).map_err(|e| at(e, path))
    }

    /// Reads and checks a contours file.
    pub fn from_file(path: &Path) -> Result<Contours> {
        let text = crate::files::read_to_string(path)?;
        Contours::parse(&text, path)
    }
}

/// An error of the contours named by the file they came from.
pub(crate) fn at(e: Error, path: &Path) -> Error {
    match e {
        Error::BadFile { message, .. } => bad(path, message),
        e => e,
    }
}

/// A surface's points in the image's units.
pub(crate) type Surface = Vec<(f64, f64)>;

/// The apical and basal points of `surface,x,y` rows, in the file's order.
pub(crate) fn surfaces(text: &str, path: &Path) -> Result<(Surface, Surface)> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let header = lines
        .next()
        .map(|(_, l)| l.trim().to_lowercase())
        .unwrap_or_default();
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    if cols != ["surface", "x", "y"] {
        return Err(bad(
            path,
            format!("line 1: header '{header}', expected 'surface,x,y'"),
        ));
    }
    let (mut apical, mut basal) = (Vec::new(), Vec::new());
    for (i, line) in lines {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let row = |msg: String| bad(path, format!("line {}: {msg}", i + 1));
        if f.len() != 3 {
            return Err(row(format!("{} fields, expected 3 (surface,x,y)", f.len())));
        }
        let num = |s: &str, name: &str| -> Result<f64> {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| row(format!("{name} = '{s}' is not a finite number")))
        };
        let p = (num(f[1], "x")?, num(f[2], "y")?);
        match f[0].to_lowercase().as_str() {
            "apical" => apical.push(p),
            "basal" => basal.push(p),
            other => {
                return Err(row(format!("surface '{other}', expected apical or basal")));
            }
        }
    }
    Ok((apical, basal))
}

impl Contours {
    /// Checks two surfaces given as points in order along the tissue.
    pub fn new(apical: Vec<(f64, f64)>, basal: Vec<(f64, f64)>) -> Result<Contours> {
        let here = Path::new("contours");
        let mut out = Vec::new();
        for (name, mut s) in [("apical", apical), ("basal", basal)] {
            if s.is_empty() {
                return Err(bad(
                    here,
                    format!("no {name} surface (no rows with surface = {name})"),
                ));
            }
            if s.len() < MIN_POINTS {
                return Err(bad(
                    here,
                    format!(
                        "the {name} surface has {} points; at least {MIN_POINTS} are needed",
                        s.len()
                    ),
                ));
            }
            if s[s.len() - 1].0 < s[0].0 {
                s.reverse();
            }
            if let Some((i, j)) = self_crossing(&s) {
                return Err(bad(
                    here,
                    format!(
                        "the {name} surface crosses itself (segment {i} at ({:.4}, {:.4}) and segment {j} at ({:.4}, {:.4}))",
                        s[i].0, s[i].1, s[j].0, s[j].1
                    ),
                ));
            }
            if let Some(k) = (1..s.len()).find(|&k| s[k].0 <= s[k - 1].0) {
                return Err(bad(
                    here,
                    format!(
                        "the {name} points are not in order along x: point {k} at x = {} after x = {} (each surface must be \
                         a graph over x, its points in order along the tissue)",
                        s[k].0,
                        s[k - 1].0
                    ),
                ));
            }
            out.push(s);
        }
        let basal = out.pop().expect("two");
        let apical = out.pop().expect("two");
        if let Some((i, j)) = crossing(&apical, &basal) {
            return Err(bad(
                here,
                format!(
                    "the surfaces cross (apical segment {i} near x = {:.4}, basal segment {j} near x = {:.4})",
                    apical[i].0, basal[j].0
                ),
            ));
        }
        // apical is up: above basal where both are
        let mid = 0.5
            * (basal[0].0.max(apical[0].0)
                + basal[basal.len() - 1].0.min(apical[apical.len() - 1].0));
        if let (Some(a), Some(b)) = (interpolate(&apical, mid), interpolate(&basal, mid)) {
            if a <= b {
                return Err(bad(
                    here,
                    format!(
                        "the apical surface lies below the basal one (at x = {mid:.4}: apical y = {a:.4}, basal y = {b:.4}); apical is up"
                    ),
                ));
            }
        } else {
            return Err(bad(here, "the surfaces do not overlap in x".into()));
        }
        Ok(Contours { apical, basal })
    }
}

/// y of a graph over x at `x` (linear between points; None outside).
pub fn interpolate(s: &[(f64, f64)], x: f64) -> Option<f64> {
    if s.is_empty() || x < s[0].0 || x > s[s.len() - 1].0 {
        return None;
    }
    let k = s.partition_point(|p| p.0 < x).clamp(1, s.len() - 1);
    let (a, b) = (s[k - 1], s[k]);
    let t = if b.0 > a.0 {
        (x - a.0) / (b.0 - a.0)
    } else {
        0.0
    };
    Some(a.1 + t * (b.1 - a.1))
}

/// Whether segments pq and rs intersect (touching included).
pub(crate) fn segments_meet(p: (f64, f64), q: (f64, f64), r: (f64, f64), s: (f64, f64)) -> bool {
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let (d1, d2) = (cross(r, s, p), cross(r, s, q));
    let (d3, d4) = (cross(p, q, r), cross(p, q, s));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |a: (f64, f64), b: (f64, f64), c: (f64, f64), d: f64| {
        d == 0.0
            && c.0 >= a.0.min(b.0)
            && c.0 <= a.0.max(b.0)
            && c.1 >= a.1.min(b.1)
            && c.1 <= a.1.max(b.1)
    };
    on(r, s, p, d1) || on(r, s, q, d2) || on(p, q, r, d3) || on(p, q, s, d4)
}

/// The first pair of non-adjacent segments of a polyline that meet. Written here:
/// a sweep over segments sorted by their left end keeps it O(n log n + k) for
/// the graph-like contours of images (no crate does this for plain polylines).
fn self_crossing(s: &[(f64, f64)]) -> Option<(usize, usize)> {
    pairs(s, s, true)
}

/// The first apical and basal segments that meet.
fn crossing(a: &[(f64, f64)], b: &[(f64, f64)]) -> Option<(usize, usize)> {
    pairs(a, b, false)
}

/// Segments i of `a` and j of `b` whose x ranges overlap and that meet
/// (adjacent ones skipped when a and b are the same polyline).
fn pairs(a: &[(f64, f64)], b: &[(f64, f64)], same: bool) -> Option<(usize, usize)> {
    let seg = |s: &[(f64, f64)]| -> Vec<(f64, f64, usize)> {
        let mut v: Vec<(f64, f64, usize)> = (0..s.len() - 1)
            .map(|i| (s[i].0.min(s[i + 1].0), s[i].0.max(s[i + 1].0), i))
            .collect();
        v.sort_by(|x, y| x.0.total_cmp(&y.0));
        v
    };
    let (sa, sb) = (seg(a), seg(b));
    let mut start = 0;
    for &(lo, hi, i) in &sa {
        // the segments are taken by increasing left end: one of b that ends left of
        // this one ends left of every later one too
        while start < sb.len() && sb[start].1 < lo {
            start += 1;
        }
        for &(blo, bhi, j) in &sb[start..] {
            if blo > hi {
                break;
            }
            if bhi < lo || (same && (j == i || j + 1 == i || i + 1 == j)) {
                continue;
            }
            if segments_meet(a[i], a[i + 1], b[j], b[j + 1]) {
                return Some(if same { (i.min(j), i.max(j)) } else { (i, j) });
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wave(n: usize, dy: f64) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let x = i as f64 * 0.25;
                (x, (x * 0.8).sin() + dy)
            })
            .collect()
    }

    fn message(a: Vec<(f64, f64)>, b: Vec<(f64, f64)>) -> String {
        Contours::new(a, b).unwrap_err().to_string()
    }

    #[test]
    fn good_contours_pass_and_reversed_ones_are_turned_round() {
        let (a, b) = (wave(60, 2.0), wave(60, 0.0));
        let mut ra = a.clone();
        ra.reverse();
        let c = Contours::new(ra, b.clone()).unwrap();
        assert_eq!(c.apical, a);
    }

    #[test]
    fn each_bad_contour_is_refused_with_its_reason() {
        let (a, b) = (wave(60, 2.0), wave(60, 0.0));
        assert!(message(a.clone(), vec![]).contains("no basal surface"));
        assert!(message(a[..10].to_vec(), b.clone()).contains("has 10 points"));
        // two points swapped: not in order along x
        let mut u = a.clone();
        u.swap(20, 21);
        let m = message(u, b.clone());
        assert!(
            m.contains("crosses itself") || m.contains("not in order"),
            "{m}"
        );
        let mut u = a.clone();
        u.swap(20, 30);
        assert!(message(u, b.clone()).contains("crosses itself"));
        // an overhang (a fold back in x without crossing)
        let mut u = a.clone();
        u[30].0 = u[29].0 - 0.01;
        u[30].1 += 0.5;
        let m = message(u, b.clone());
        assert!(
            m.contains("not in order along x") || m.contains("crosses itself"),
            "{m}"
        );
        // the surfaces cross
        let mut u = a.clone();
        u[40].1 = -1.5;
        assert!(message(u, b.clone()).contains("the surfaces cross"));
        // apical below basal
        assert!(message(wave(60, -2.0), b.clone()).contains("lies below"));
        // a bad file
        let e = Contours::parse("surface,x,y\nbasal,1,nan\n", Path::new("c.csv")).unwrap_err();
        assert!(
            e.to_string().contains("line 2") && e.to_string().contains("c.csv"),
            "{e}"
        );
        let e = Contours::parse("x,y\n", Path::new("c.csv")).unwrap_err();
        assert!(e.to_string().contains("header"), "{e}");
        let e = Contours::parse("surface,x,y\nlateral,1,2\n", Path::new("c.csv")).unwrap_err();
        assert!(e.to_string().contains("lateral"), "{e}");
    }

    #[test]
    fn interpolation_is_linear_between_points() {
        let s = [(0.0, 0.0), (1.0, 2.0), (3.0, 0.0)];
        assert_eq!(interpolate(&s, 0.5), Some(1.0));
        assert_eq!(interpolate(&s, 2.0), Some(1.0));
        assert_eq!(interpolate(&s, 3.5), None);
    }
}
