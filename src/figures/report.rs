//! The reports: `report.md` and a self-contained `report.html` (images inlined),
//! of every panel present in the output folder.

use super::output::{Check, PanelRecord};
use crate::error::Result;
use crate::files::write_atomic;
use base64::Engine;
use std::fmt::Write as _;
use std::path::Path;

fn status(c: &Check) -> &'static str {
    match (c.passed(), &c.known_disagreement) {
        (true, _) => "within tolerance",
        (false, Some(_)) => "exceeds tolerance: known disagreement with the paper (see the note)",
        (false, None) if c.theory_fails() => {
            "the closed form fails here: no convergence toward its regime (see the error model)"
        }
        (false, None) => "EXCEEDS TOLERANCE",
    }
}

fn tol_text(c: &Check) -> String {
    c.tolerance
        .map(|t| format!("{t}"))
        .unwrap_or_else(|| "-".into())
}

/// A Markdown table cell: pipes escaped, so |mu_c| does not split the row.
pub fn md_cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn trend_text(c: &Check) -> Option<String> {
    let t = c.trend.as_ref()?;
    let vals: Vec<String> = t.points.iter().map(|(x, _)| format!("{x}")).collect();
    let devs: Vec<String> = t.points.iter().map(|(_, d)| format!("{d:.2e}")).collect();
    Some(format!(
        "toward the regime, {} = {}: deviation {}{}; expected {}",
        t.parameter,
        vals.join(", "),
        devs.join(", "),
        t.slope()
            .map(|s| format!(" (log-log slope {s:.2})"))
            .unwrap_or_default(),
        t.expected
    ))
}

const INTRO: &str = "Vertex-model points come from the discrete model only (exact Bloch stability, Newton relaxations); \
lines are the continuum theory. Deviation = max |model - theory| / max(|theory|, floor) over the panel's points \
inside the stated regime. Each comparison states its error model first: the terms the theory neglects at the \
panel's parameters (the next order of its expansion, the area compliance O(1/kappa_A) of the model's cells, the \
discreteness O((q w)^2) of N cells per wavelength), and where the regime is asymptotic, the deviation along a path \
toward it, which must shrink as the model predicts. A tolerance that this cannot justify is not used: the \
comparison is then reported as a failure of the theory there.";

/// Writes `report.md` and `report.html` into `dir` for the panels in `records`.
pub fn write_reports(dir: &Path, records: &[PanelRecord]) -> Result<()> {
    let checks = || records.iter().flat_map(|r| &r.checks);
    let total = checks().count();
    let passed = checks().filter(|c| c.passed()).count();
    let known = checks()
        .filter(|c| !c.passed() && c.known_disagreement.is_some())
        .count();
    let fails = checks()
        .filter(|c| c.theory_fails() && c.known_disagreement.is_none())
        .count();
    let modes: Vec<&str> = {
        let mut m: Vec<&str> = records.iter().map(|r| r.mode.as_str()).collect();
        m.sort();
        m.dedup();
        m
    };
    let mode = match modes.as_slice() {
        [m] => format!("{m} grids"),
        _ => "mixed: each panel says whether it used quick or full grids".into(),
    };
    let summary = format!(
        "{} panels ({mode}). {passed} of {total} comparisons within their stated tolerance{}.",
        records.len(),
        {
            let mut t = String::new();
            if known > 0 {
                t.push_str(&format!(
                    "; {known} beyond it where the discrete model contradicts a claim of the paper (explained in the notes)"
                ));
            }
            if fails > 0 {
                t.push_str(&format!(
                    "; {fails} where a closed form fails, its deviation not shrinking toward its regime"
                ));
            }
            t
        }
    );
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# epiflex: reproduction of the paper's figures and Table 1\n"
    );
    let _ = writeln!(md, "{INTRO}\n\n**{summary}**\n");
    let mut html = String::from(
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>epiflex report</title><style>\
         body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}img{max-width:100%;border:1px solid #ddd}\
         table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #ccc;padding:3px 8px;font-size:14px}\
         .bad{color:#b00;font-weight:bold}.ok{color:#070}.known{color:#a60}.note{background:#fff6e6;padding:0.5em 1em;\
         border-left:4px solid #e90}li{margin:0.3em 0}</style></head><body>",
    );
    let _ = write!(
        html,
        "<h1>epiflex: reproduction of the paper's figures and Table 1</h1><p>{}</p><p><b>{}</b></p>",
        html_escape(INTRO),
        html_escape(&summary)
    );
    for r in records {
        let _ = writeln!(md, "## {} — {}\n\n({} grids)\n", r.id, r.title, r.mode);
        let _ = write!(
            html,
            "<h2 id=\"{}\">{} — {}</h2><p>({} grids)</p>",
            r.id,
            r.id,
            html_escape(&r.title),
            r.mode
        );
        for name in r.files.iter().filter(|f| f.ends_with(".png")) {
            let _ = writeln!(md, "![{name}]({name})\n");
            let path = dir.join(name);
            let bytes = std::fs::read(&path).map_err(|cause| crate::error::Error::Read {
                path: path.clone(),
                cause,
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
                "Error models and tolerances (stated before the results):\n"
            );
            html.push_str("<p>Error models and tolerances (stated before the results):</p><ul>");
            for c in &r.checks {
                let em = if c.error_model.is_empty() {
                    "no error model stated".to_string()
                } else {
                    c.error_model.clone()
                };
                let _ = writeln!(md, "- {} ({}): {}", c.what, c.regime, em);
                let _ = write!(
                    html,
                    "<li><b>{}</b> ({}): {}</li>",
                    html_escape(&c.what),
                    html_escape(&c.regime),
                    html_escape(&em)
                );
            }
            md.push('\n');
            html.push_str("</ul>");
            let _ = writeln!(
                md,
                "| comparison | regime | deviation | tolerance | status |\n|---|---|---|---|---|"
            );
            html.push_str("<table><tr><th>comparison</th><th>regime</th><th>deviation</th><th>tolerance</th><th>status</th></tr>");
            for c in &r.checks {
                let _ = writeln!(
                    md,
                    "| {} | {} | {:.4} | {} | {} |",
                    md_cell(&c.what),
                    md_cell(&c.regime),
                    c.deviation,
                    tol_text(c),
                    status(c)
                );
                let class = match (c.passed(), &c.known_disagreement) {
                    (true, _) => "ok",
                    (false, None) if c.theory_fails() => "known",
                    (false, None) => "bad",
                    (false, Some(_)) => "known",
                };
                let _ = write!(
                    html,
                    "<tr><td>{}</td><td>{}</td><td>{:.4}</td><td>{}</td><td class=\"{class}\">{}</td></tr>",
                    html_escape(&c.what),
                    html_escape(&c.regime),
                    c.deviation,
                    tol_text(c),
                    status(c)
                );
            }
            md.push('\n');
            html.push_str("</table>");
            let trends: Vec<String> = r
                .checks
                .iter()
                .filter_map(|c| trend_text(c).map(|t| format!("{}: {t}", c.what)))
                .collect();
            if !trends.is_empty() {
                let _ = writeln!(md, "Deviation toward each regime:\n");
                html.push_str("<p>Deviation toward each regime:</p><ul>");
                for t in &trends {
                    let _ = writeln!(md, "- {t}");
                    let _ = write!(html, "<li>{}</li>", html_escape(t));
                }
                md.push('\n');
                html.push_str("</ul>");
            }
            for c in r.checks.iter().filter(|c| c.known_disagreement.is_some()) {
                let why = c.known_disagreement.as_deref().unwrap_or_default();
                let _ = writeln!(
                    md,
                    "<a id=\"note-{}\"></a>\n**Note: known disagreement with the paper ({}).** {}\n",
                    r.id, c.what, why
                );
                let _ = write!(
                    html,
                    "<div class=\"note\" id=\"note-{}\"><p><b>Note: known disagreement with the paper ({}).</b> {}</p></div>",
                    r.id,
                    html_escape(&c.what),
                    html_escape(why)
                );
            }
        }
        for n in &r.notes {
            let _ = writeln!(md, "{n}\n");
            let _ = write!(html, "<p class=\"note\">{}</p>", html_escape(n));
        }
        let _ = writeln!(md, "Files: {}\n", r.files.join(", "));
        let _ = write!(html, "<p>Files: {}</p>", html_escape(&r.files.join(", ")));
    }
    html.push_str("</body></html>\n");
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    write_atomic(&dir.join("report.html"), html.as_bytes())
}

/// Cells of a Markdown table row, split on unescaped pipes.
pub fn md_row_cells(line: &str) -> Vec<String> {
    let t = line.trim();
    let t = t.strip_prefix('|').unwrap_or(t);
    let t = t
        .strip_suffix('|')
        .filter(|s| !s.ends_with('\\'))
        .unwrap_or(t);
    let mut cells = vec![String::new()];
    let mut chars = t.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                chars.next();
                cells.last_mut().expect("one cell").push('|');
            }
            '|' => cells.push(String::new()),
            c => cells.last_mut().expect("one cell").push(c),
        }
    }
    cells.into_iter().map(|c| c.trim().to_string()).collect()
}

fn md_table_to_html(t: &str) -> String {
    let mut h = String::from("<table>");
    for (i, line) in t.lines().enumerate().filter(|(i, _)| *i != 1) {
        let tag = if i == 0 { "th" } else { "td" };
        h.push_str("<tr>");
        for cell in md_row_cells(line) {
            let _ = write!(h, "<{tag}>{}</{tag}>", html_escape(&cell));
        }
        h.push_str("</tr>");
    }
    h.push_str("</table>");
    h
}
