//! The pictures as a reader sees them: every tick label says the value at its
//! position, every marker sits at its CSV value, the report's tables are well
//! formed, and each comparison states its error model before its result.
//! One `reproduce --quick` run serves all tests of this file.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn out() -> &'static Path {
    super::quick_reproduce()
}

fn svgs() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(out())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    v.sort();
    assert!(v.len() >= 18, "{} SVGs", v.len());
    v
}

/// A tick label as a number: plain decimals, "10⁻³", "2×10⁻⁴".
fn parse_label(s: &str) -> Option<f64> {
    let sup = |t: &str| -> Option<i32> {
        let d: String = t
            .chars()
            .map(|c| match c {
                '\u{207b}' => '-',
                '\u{2070}' => '0',
                '\u{00b9}' => '1',
                '\u{00b2}' => '2',
                '\u{00b3}' => '3',
                c if ('\u{2074}'..='\u{2079}').contains(&c) => {
                    char::from_digit(c as u32 - 0x2070, 10).unwrap()
                }
                c => c,
            })
            .collect();
        d.parse().ok()
    };
    if let Some(rest) = s.strip_prefix("10")
        && is_superscript(rest)
    {
        return Some(10f64.powi(sup(rest)?));
    }
    if let Some((m, e)) = s.split_once("\u{00d7}10") {
        return Some(m.parse::<f64>().ok()? * 10f64.powi(sup(e)?));
    }
    s.parse().ok()
}

/// Whether a label tail is a superscript exponent ("⁻³").
fn is_superscript(t: &str) -> bool {
    !t.is_empty() && t.chars().all(|c| !c.is_ascii_digit() && c != '.')
}

/// Half a unit of the last printed digit of a label (of the mantissa, for scientific notation).
fn resolution(s: &str, v: f64) -> f64 {
    let scientific = s.contains('\u{00d7}') || s.strip_prefix("10").is_some_and(is_superscript);
    if scientific {
        return 0.5 * 10f64.powi(v.abs().log10().floor() as i32);
    }
    let decimals = s.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    0.5 * 10f64.powi(-decimals)
}

struct Axis {
    name: String,
    scale: String,
    lo: f64,
    hi: f64,
    px_lo: f64,
    px_hi: f64,
    exponent: i32,
}

impl Axis {
    fn value_at(&self, px: f64) -> f64 {
        let t = self.lo + (px - self.px_lo) / (self.px_hi - self.px_lo) * (self.hi - self.lo);
        if self.scale == "log" {
            10f64.powf(t)
        } else {
            t
        }
    }
}

fn axes(doc: &roxmltree::Document) -> Vec<(Axis, Vec<(String, f64)>)> {
    doc.descendants()
        .filter(|n| n.attribute("class") == Some("axis"))
        .map(|g| {
            let f = |k: &str| g.attribute(k).unwrap().parse::<f64>().unwrap();
            let axis = Axis {
                name: g.attribute("data-axis").unwrap().into(),
                scale: g.attribute("data-scale").unwrap().into(),
                lo: f("data-lo"),
                hi: f("data-hi"),
                px_lo: f("data-px-lo"),
                px_hi: f("data-px-hi"),
                exponent: g
                    .attribute("data-exponent")
                    .map_or(0, |e| e.parse().unwrap()),
            };
            let ticks = g
                .descendants()
                .filter(|n| n.attribute("class") == Some("tick"))
                .map(|t| {
                    (
                        t.attribute("data-text").unwrap_or_default().to_string(),
                        t.attribute("data-pos").unwrap().parse::<f64>().unwrap(),
                    )
                })
                .collect();
            (axis, ticks)
        })
        .collect()
}

#[test]
fn every_tick_label_is_distinct_and_says_the_value_at_its_position() {
    let mut axes_seen = 0;
    for path in svgs() {
        let text = std::fs::read_to_string(&path).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        for (axis, ticks) in axes(&doc) {
            axes_seen += 1;
            let name = format!("{} {} axis", path.display(), axis.name);
            let labels: Vec<&str> = ticks.iter().map(|t| t.0.as_str()).collect();
            let mut sorted = labels.clone();
            sorted.sort();
            sorted.dedup();
            assert_eq!(
                sorted.len(),
                labels.len(),
                "{name}: repeated labels {labels:?}"
            );
            assert!(ticks.len() >= 2, "{name}: {labels:?}");
            if axis.scale == "category" {
                for (k, (_, px)) in ticks.iter().enumerate() {
                    let at = axis.value_at(*px);
                    assert!((at - k as f64).abs() < 1e-3, "{name}: category {k} at {at}");
                }
                continue;
            }
            // labels of a linear axis share their number of decimals
            if axis.scale == "linear" {
                let dec: Vec<usize> = labels
                    .iter()
                    .map(|l| l.split_once('.').map_or(0, |(_, d)| d.len()))
                    .collect();
                assert!(dec.iter().all(|&d| d == dec[0]), "{name}: {labels:?}");
            }
            for (label, px) in &ticks {
                let shown = parse_label(label)
                    .unwrap_or_else(|| panic!("{name}: label {label:?} is not a number"));
                let value = shown * 10f64.powi(axis.exponent);
                let at = axis.value_at(*px);
                let tol = resolution(label, shown) * 10f64.powi(axis.exponent)
                    + 1e-9 * at.abs().max(1e-300);
                assert!(
                    (at - value).abs() <= tol,
                    "{name}: label {label} (= {value}) at a position worth {at}"
                );
            }
        }
    }
    assert!(axes_seen >= 32, "{axes_seen} axes");
}

fn csv_model_points(id: &str) -> BTreeMap<String, Vec<(f64, f64)>> {
    let text = std::fs::read_to_string(out().join(format!("{id}.csv"))).unwrap();
    let mut m: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for line in text.lines().skip(1) {
        let c: Vec<&str> = line.split(',').collect();
        if c[1] == "model" {
            let (x, y) = (c[2].parse().unwrap(), c[3].parse().unwrap());
            m.entry(c[0].to_string()).or_default().push((x, y));
        }
    }
    m
}

#[test]
fn every_marker_sits_at_its_csv_value() {
    let mut checked = 0;
    for id in [
        "1d", "2a", "2b", "2d", "2e", "3b", "4a", "4b", "4c", "4d", "4f",
    ] {
        let text = std::fs::read_to_string(out().join(format!("{id}.svg"))).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        let ax = axes(&doc);
        let x = &ax.iter().find(|a| a.0.name == "x").unwrap().0;
        let y = &ax.iter().find(|a| a.0.name == "y").unwrap().0;
        let csv = csv_model_points(id);
        for (label, pts) in &csv {
            let drawn: Vec<(f64, f64)> = doc
                .descendants()
                .filter(|n| {
                    n.attribute("class") == Some("point")
                        && n.attribute("data-label").map(|l| l.replace(',', ";"))
                            == Some(label.clone())
                })
                .map(|n| {
                    let f = |k: &str| n.attribute(k).unwrap().parse::<f64>().unwrap();
                    (x.value_at(f("data-px")), y.value_at(f("data-py")))
                })
                .collect();
            let finite: Vec<&(f64, f64)> = pts
                .iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite() && (y.scale != "log" || p.1 > 0.0))
                .collect();
            assert_eq!(drawn.len(), finite.len(), "{id} {label}");
            for (d, p) in drawn.iter().zip(finite) {
                // 0.01 px of the coordinates, over the axes' spans
                let rel = |a: f64, b: f64, ax: &Axis| {
                    let (ta, tb) = if ax.scale == "log" {
                        (a.log10(), b.log10())
                    } else {
                        (a, b)
                    };
                    (ta - tb).abs() / (ax.hi - ax.lo).abs()
                };
                assert!(
                    rel(d.0, p.0, x) < 1e-4 && rel(d.1, p.1, y) < 1e-4,
                    "{id} {label}: drawn {d:?}, csv {p:?}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 60, "{checked} markers");
}

#[test]
fn category_axes_and_phase_colours_in_3c_and_table1() {
    let text = std::fs::read_to_string(out().join("3c.svg")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let (x, ticks) = axes(&doc).into_iter().find(|a| a.0.name == "x").unwrap();
    assert_eq!(x.scale, "category");
    assert!(ticks.iter().all(|t| t.0.contains('=')), "{ticks:?}");
    let csv = csv_model_points("3c");
    let pts = csv.values().next().unwrap();
    let fills: Vec<String> = doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("point"))
        .map(|n| n.attribute("fill").unwrap().to_string())
        .collect();
    assert_eq!(fills.len(), pts.len());
    for ((_, tau), fill) in pts.iter().zip(&fills) {
        let want = if *tau > 0.0 { "#588fd6" } else { "#f0963c" };
        assert_eq!(fill, want, "tau {tau}");
    }
    // shaded phase regions and their legend entries
    for id in ["3c", "4a", "4b", "4c", "4d", "2c", "3b"] {
        let text = std::fs::read_to_string(out().join(format!("{id}.svg"))).unwrap();
        assert!(
            text.contains("class=\"region\""),
            "{id} has no shaded region"
        );
    }
    let text = std::fs::read_to_string(out().join("table1.svg")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let (y, ticks) = axes(&doc).into_iter().find(|a| a.0.name == "y").unwrap();
    assert_eq!(y.scale, "category");
    assert_eq!(ticks.len(), 13);
}

#[test]
fn the_stroma_is_drawn_only_where_k_is_positive() {
    let count = |f: &str| {
        std::fs::read_to_string(out().join(f))
            .unwrap()
            .matches("class=\"stroma\"")
            .count()
    };
    assert_eq!(count("1d_shapes.svg"), 0);
    // quick 3c: B = 0.1, Delta = 0.5, K = 0.05 (only the last has a stroma)
    assert_eq!(count("3c_shapes.svg"), 1);
}

#[test]
fn every_markdown_table_row_has_the_header_s_columns() {
    for f in ["report.md", "table1.md"] {
        let text = std::fs::read_to_string(out().join(f)).unwrap();
        let mut header: Option<usize> = None;
        let mut rows = 0;
        for line in text.lines() {
            if !line.starts_with('|') {
                header = None;
                continue;
            }
            let n = epiflex::figures::md_row_cells(line).len();
            match header {
                None => header = Some(n),
                Some(h) => {
                    assert_eq!(n, h, "{f}: {line}");
                    rows += 1;
                }
            }
        }
        assert!(rows >= 13, "{f}: {rows} rows");
    }
    // the cells that used to split a row
    let md = std::fs::read_to_string(out().join("report.md")).unwrap();
    assert!(md.contains("\\|mu_c\\|") && md.contains("\\|eps_c\\|"));
}

#[test]
fn every_comparison_states_its_error_model_before_its_result() {
    let md = std::fs::read_to_string(out().join("report.md")).unwrap();
    let models = md.find("Error models and tolerances").unwrap();
    let results = md.find("| comparison |").unwrap();
    assert!(models < results);
    let mut n = 0;
    for section in md.split("\n## ").skip(1) {
        let id = section.split_whitespace().next().unwrap();
        for line in section.lines().filter(|l| {
            l.starts_with("| ") && !l.starts_with("| comparison") && !l.starts_with("|---")
        }) {
            let cells = epiflex::figures::md_row_cells(line);
            if cells.len() != 5 {
                continue; // Table 1 itself
            }
            n += 1;
            let (dev, tol, status) = (&cells[2], &cells[3], &cells[4]);
            let dev: f64 = dev.parse().unwrap();
            match status.as_str() {
                "within tolerance" => assert!(dev <= tol.parse::<f64>().unwrap(), "{line}"),
                s if s.contains("known disagreement") => {
                    assert!(dev > tol.parse::<f64>().unwrap(), "{line}");
                    assert!(
                        section.contains(&format!("id=\"note-{id}\"")),
                        "{id}: no note"
                    );
                }
                s if s.contains("closed form fails") => assert_eq!(tol, "-", "{line}"),
                s => panic!("{id}: status {s}"),
            }
        }
        // every comparison's error model, and its deviation toward the regime at three points
        let stated = section.matches("\n- ").count();
        assert!(stated >= 1 || !section.contains("| comparison"), "{id}");
    }
    assert!(n >= 40, "{n} comparisons");
    let trends =
        md.matches("toward the regime, ").count() + md.matches("toward the regime) = ").count();
    assert!(trends >= 40, "{trends} trends");
    // the SI's printed q0_D_B explained in 2d
    assert!(md.contains("Why the SI's \"exact\" q0_D_B"));
}

#[test]
fn each_png_is_its_svg_rasterised() {
    for svg in svgs().iter().filter(|p| {
        let n = p.file_name().unwrap().to_string_lossy();
        n.starts_with("4a") || n.starts_with("1d") || n.starts_with("3c_shapes")
    }) {
        let text = std::fs::read_to_string(svg).unwrap();
        let png = std::fs::read(svg.with_extension("png")).unwrap();
        assert!(
            epiflex::plot::raster::png(&text).unwrap() == png,
            "{}",
            svg.display()
        );
    }
}

#[test]
fn axes_hug_their_data_and_legends_have_no_twin_entries() {
    for path in svgs() {
        let text = std::fs::read_to_string(&path).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        let name = path.display().to_string();
        // legend entries are distinct
        if let Some(legend) = doc
            .descendants()
            .find(|n| n.attribute("class") == Some("legend") && n.tag_name().name() == "g")
        {
            let labels: Vec<&str> = legend
                .descendants()
                .filter_map(|n| n.attribute("data-text"))
                .collect();
            let mut sorted = labels.clone();
            sorted.sort();
            sorted.dedup();
            assert_eq!(sorted.len(), labels.len(), "{name}: {labels:?}");
        }
        // the span of every numeric axis is at most 25 % (or 0.3 decades on a log axis) beyond its data
        let id = path.file_stem().unwrap().to_string_lossy().to_string();
        let csv = out().join(format!("{id}.csv"));
        if id.contains("shapes") || id == "table1" || !csv.exists() {
            continue;
        }
        let text_csv = std::fs::read_to_string(csv).unwrap();
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for line in text_csv.lines().skip(1) {
            let c: Vec<&str> = line.split(',').collect();
            if let (Ok(x), Ok(y)) = (c[2].parse::<f64>(), c[3].parse::<f64>()) {
                xs.push(x);
                ys.push(y);
            }
        }
        for (axis, _) in axes(&doc) {
            if axis.scale == "category" {
                continue;
            }
            let vals = if axis.name == "x" { &xs } else { &ys };
            let t: Vec<f64> = vals
                .iter()
                .filter(|v| v.is_finite() && (axis.scale != "log" || **v > 0.0))
                .map(|&v| if axis.scale == "log" { v.log10() } else { v })
                .collect();
            let (lo, hi) = t
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            let waste = (axis.hi - axis.lo) - (hi - lo);
            let allowed = if axis.scale == "log" {
                (0.25 * (hi - lo)).max(0.3)
            } else {
                0.25 * (hi - lo)
            };
            assert!(
                waste <= allowed.max(1e-12),
                "{name} {} axis: {} .. {} for data {lo} .. {hi}",
                axis.name,
                axis.lo,
                axis.hi
            );
        }
    }
}

#[test]
fn shape_titles_cannot_be_misread_and_shapes_have_a_phase_legend() {
    let text = std::fs::read_to_string(out().join("1d_shapes.svg")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let titles: Vec<&str> = doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("title"))
        .filter_map(|n| n.attribute("data-text"))
        .collect();
    assert!(!titles.is_empty());
    for t in &titles {
        assert!(
            t.contains("relaxed at eps = ") && t.contains("x its eps_c = "),
            "{t}"
        );
    }
    assert_eq!(
        doc.descendants()
            .filter(|n| n.attribute("class") == Some("legend"))
            .count(),
        titles.len()
    );
}
