//! The reports: `report.md` and a self-contained `report.html` (images inlined).

use super::{Options, PanelRecord};
use crate::error::Result;
use crate::io::write_atomic;
use base64::Engine;
use std::fmt::Write as _;
use std::path::Path;

fn status(c: &super::Check) -> String {
    match (c.passed(), &c.known_disagreement) {
        (true, _) => "within tolerance".into(),
        (false, None) => "EXCEEDS TOLERANCE".into(),
        (false, Some(r)) => format!("EXCEEDS TOLERANCE (known disagreement with the paper: {r})"),
    }
}

/// Writes `report.md` and `report.html` into `dir` for the panels in `records`.
pub fn write_reports(dir: &Path, records: &[PanelRecord], o: Options) -> Result<()> {
    let total: usize = records.iter().map(|r| r.checks.len()).sum();
    let passed: usize = records
        .iter()
        .flat_map(|r| &r.checks)
        .filter(|c| c.passed())
        .count();
    let mode = if o.quick {
        "quick (coarse grids)"
    } else {
        "full"
    };
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# epiflex: reproduction of the paper's figures and Table 1\n"
    );
    let _ = writeln!(
        md,
        "Mode: {mode}. Vertex-model points come from the discrete model only (exact Bloch stability, Newton relaxations); \
         lines are the continuum theory. Deviation = max |model - theory| / max(|theory|, floor) over the panel's points \
         inside the stated regime.\n"
    );
    let _ = writeln!(
        md,
        "**{passed} of {total} comparisons within their stated tolerance.**\n"
    );
    let mut html = String::from(
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>epiflex report</title><style>\
         body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}img{max-width:100%;border:1px solid #ddd}\
         table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #ccc;padding:3px 8px;font-size:14px}\
         .bad{color:#b00;font-weight:bold}.ok{color:#070}</style></head><body>",
    );
    let _ = write!(
        html,
        "<h1>epiflex: reproduction of the paper's figures and Table 1</h1><p>Mode: {mode}. Vertex-model points come from \
         the discrete model only (exact Bloch stability, Newton relaxations); lines are the continuum theory. Deviation = \
         max |model - theory| / max(|theory|, floor) inside the stated regime.</p><p><b>{passed} of {total} comparisons \
         within their stated tolerance.</b></p>"
    );
    for r in records {
        let _ = writeln!(md, "## {} — {}\n", r.id, r.title);
        let _ = write!(
            html,
            "<h2 id=\"{}\">{} — {}</h2>",
            r.id,
            r.id,
            html_escape(&r.title)
        );
        for f in r
            .files
            .iter()
            .filter(|f| f.extension().is_some_and(|e| e == "png"))
        {
            let name = f.file_name().unwrap_or_default().to_string_lossy();
            let _ = writeln!(md, "![{name}]({name})\n");
            let bytes = std::fs::read(f).map_err(|source| crate::Error::Io {
                action: "read",
                path: f.clone(),
                source,
            })?;
            let b64 = base64::engine::general_purpose::STANDARD.encode(bytes);
            let _ = write!(
                html,
                "<p><img alt=\"{name}\" src=\"data:image/png;base64,{b64}\"></p>"
            );
        }
        if let Some(t) = &r.markdown {
            let _ = writeln!(md, "{t}");
            html.push_str(&md_table_to_html(t));
        }
        if !r.checks.is_empty() {
            let _ = writeln!(
                md,
                "| comparison | regime | deviation | tolerance | status |\n|---|---|---|---|---|"
            );
            html.push_str("<table><tr><th>comparison</th><th>regime</th><th>deviation</th><th>tolerance</th><th>status</th></tr>");
            for c in &r.checks {
                let _ = writeln!(
                    md,
                    "| {} | {} | {:.4} | {:.3} | {} |",
                    md_cell(&c.what),
                    md_cell(&c.regime),
                    c.deviation,
                    c.tolerance,
                    md_cell(&status(c))
                );
                let _ = write!(
                    html,
                    "<tr><td>{}</td><td>{}</td><td>{:.4}</td><td>{:.3}</td><td class=\"{}\">{}</td></tr>",
                    html_escape(&c.what),
                    html_escape(&c.regime),
                    c.deviation,
                    c.tolerance,
                    if c.passed() { "ok" } else { "bad" },
                    status(c)
                );
            }
            md.push('\n');
            html.push_str("</table>");
        }
        let names: Vec<String> = r
            .files
            .iter()
            .map(|f| {
                f.file_name()
                    .unwrap_or_default()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        let _ = writeln!(md, "Files: {}\n", names.join(", "));
        let _ = write!(html, "<p>Files: {}</p>", html_escape(&names.join(", ")));
    }
    html.push_str("</body></html>\n");
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    write_atomic(&dir.join("report.html"), html.as_bytes())
}

/// A Markdown table cell: pipes escaped.
fn md_cell(s: &str) -> String {
    s.replace('|', "\\|")
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn md_table_to_html(t: &str) -> String {
    let mut h = String::from("<table>");
    for (i, line) in t.lines().enumerate().filter(|(i, _)| *i != 1) {
        let tag = if i == 0 { "th" } else { "td" };
        h.push_str("<tr>");
        for cell in line.trim().trim_matches('|').split('|') {
            let _ = write!(h, "<{tag}>{}</{tag}>", html_escape(cell.trim()));
        }
        h.push_str("</tr>");
    }
    h.push_str("</table>");
    h
}
