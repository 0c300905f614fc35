//! The documentation against the code: every relative link of README.md and
//! docs/ resolves (its file, and its anchor to a heading); every citation of
//! the model document in the sources names one of its sections; every
//! `console` block's commands run and print the lines it shows.

use crate::repo;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

/// README.md and every page under docs/.
fn pages() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "md") {
                out.push(p);
            }
        }
    }
    let mut out = vec![repo().join("README.md")];
    walk(&repo().join("docs"), &mut out);
    out.sort();
    out
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The text outside fenced code blocks and inline code spans.
fn prose(text: &str) -> String {
    let mut out = String::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced || line.starts_with("    ") {
            continue;
        }
        // inline code: drop what lies between pairs of backticks
        for (k, piece) in line.split('`').enumerate() {
            if k % 2 == 0 {
                out.push_str(piece);
            }
        }
        out.push('\n');
    }
    out
}

/// A heading's anchor as GitHub makes it: lower case, punctuation but `-` and
/// `_` dropped, spaces as `-`.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The headings of a markdown page (outside code blocks).
fn headings(text: &str) -> Vec<String> {
    let mut fenced = false;
    let mut out = Vec::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        } else if !fenced && line.starts_with('#') {
            out.push(line.trim_start_matches('#').trim().to_string());
        }
    }
    out
}

/// The targets of the page's inline links `[text](target)`.
fn links(text: &str) -> Vec<String> {
    let prose = prose(text);
    let mut out = Vec::new();
    let mut rest = prose.as_str();
    while let Some(i) = rest.find("](") {
        let after = &rest[i + 2..];
        let Some(j) = after.find(')') else { break };
        out.push(after[..j].to_string());
        rest = &after[j..];
    }
    out
}

#[test]
fn every_relative_link_of_the_readme_and_the_docs_resolves() {
    let mut checked = 0;
    let mut bad = Vec::new();
    for page in pages() {
        let text = read(&page);
        for target in links(&text) {
            if target.starts_with("http://") || target.starts_with("https://") {
                continue;
            }
            let (path, anchor) = match target.split_once('#') {
                Some((p, a)) => (p, Some(a)),
                None => (target.as_str(), None),
            };
            let file = if path.is_empty() {
                page.clone()
            } else {
                page.parent().unwrap().join(path)
            };
            checked += 1;
            if !file.exists() {
                bad.push(format!("{}: {target}: no such file", page.display()));
                continue;
            }
            if let Some(anchor) = anchor {
                let slugs: BTreeSet<String> =
                    headings(&read(&file)).iter().map(|h| slug(h)).collect();
                if !slugs.contains(anchor) {
                    bad.push(format!(
                        "{}: {target}: no heading with the anchor {anchor} (has {slugs:?})",
                        page.display()
                    ));
                }
            }
        }
    }
    assert!(bad.is_empty(), "broken links:\n{}", bad.join("\n"));
    assert!(
        checked >= 40,
        "only {checked} links found: is the parser broken?"
    );
}

#[test]
fn the_link_checker_catches_a_missing_file_and_a_missing_anchor() {
    let text = "see [a](x.md#one) and `[b](not-a-link)`\n```\n[c](inside-code)\n```\n";
    assert_eq!(links(text), vec!["x.md#one".to_string()]);
    assert_eq!(
        slug("Stress-free reference and strain"),
        "stress-free-reference-and-strain"
    );
    assert_eq!(
        slug("epiflex sweep, merge, plot"),
        "epiflex-sweep-merge-plot"
    );
    assert_eq!(headings("# A\n```\n# not\n```\n## B c\n"), vec!["A", "B c"]);
}

/// The sections of the model document the sources cite
/// (`docs/model.md, "Section"`), with the file that cites each.
fn citations() -> Vec<(String, String)> {
    let mut files = Vec::new();
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p
                .extension()
                .is_some_and(|x| x == "rs" || x == "py" || x == "toml")
            {
                out.push(p);
            }
        }
    }
    for dir in ["src", "cli/src", "python/src", "figures"] {
        walk(&repo().join(dir), &mut files);
    }
    let mut out = Vec::new();
    for f in files {
        // a citation may run over a comment's line break
        let text: String = read(&f)
            .lines()
            .map(|l| {
                l.trim_start()
                    .trim_start_matches("//!")
                    .trim_start_matches("///")
                    .trim_start_matches("//")
                    .trim_start_matches('#')
                    .trim()
                    .to_string()
            })
            .collect::<Vec<_>>()
            .join(" ");
        let key = "docs/model.md, \"";
        let mut rest = text.as_str();
        while let Some(i) = rest.find(key) {
            let after = &rest[i + key.len()..];
            let end = after.find('"').unwrap_or(after.len());
            out.push((after[..end].to_string(), f.display().to_string()));
            rest = &after[end..];
        }
    }
    out
}

#[test]
fn every_section_of_the_model_document_the_code_cites_exists() {
    let sections: BTreeSet<String> = headings(&read(&repo().join("docs/model.md")))
        .into_iter()
        .collect();
    let cites = citations();
    let missing: Vec<_> = cites
        .iter()
        .filter(|(s, _)| !sections.contains(s))
        .collect();
    assert!(
        missing.is_empty(),
        "cited sections not in docs/model.md: {missing:?}"
    );
    assert!(cites.len() >= 20, "only {} citations found", cites.len());
}

/// A `console` block: commands (`$ ...`), each with the lines it must print
/// and its exit code (`[exit N]`, else 0).
struct Example {
    command: String,
    expected: Vec<String>,
    exit: i32,
}

fn examples(text: &str) -> Vec<Example> {
    let mut out: Vec<Example> = Vec::new();
    let mut inside = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            inside = !inside && line.trim() == "```console";
            continue;
        }
        if !inside {
            continue;
        }
        if let Some(cmd) = line.strip_prefix("$ ") {
            out.push(Example {
                command: cmd.to_string(),
                expected: Vec::new(),
                exit: 0,
            });
        } else if let Some(e) = out.last_mut() {
            if let Some(code) = line
                .strip_prefix("[exit ")
                .and_then(|c| c.strip_suffix(']'))
            {
                e.exit = code.parse().unwrap();
            } else if line.trim() != "..." && !line.trim().is_empty() {
                e.expected.push(line.trim_end().to_string());
            }
        }
    }
    out
}

/// Whether an output line matches a shown line, whose `...` stand for any text.
fn matches(shown: &str, actual: &str) -> bool {
    let parts: Vec<&str> = shown.split("...").collect();
    if parts.len() == 1 {
        return shown == actual;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !actual.starts_with(first)
        || !actual.ends_with(last)
        || actual.len() < first.len() + last.len()
    {
        return false;
    }
    let mut rest = &actual[first.len()..actual.len() - last.len()];
    for p in &parts[1..parts.len() - 1] {
        match rest.find(p) {
            Some(i) => rest = &rest[i + p.len()..],
            None => return false,
        }
    }
    true
}

#[test]
fn the_example_matcher_takes_lines_in_order_and_dots_as_any_text() {
    assert!(matches("a ... b", "a 1.2e-3 b"));
    assert!(!matches("a ... b", "a 1.2e-3 c"));
    assert!(matches("x", "x") && !matches("x", "x "));
    let ex = examples(
        "```console\n$ epiflex a\nline\n...\n[exit 2]\n$ epiflex b\n```\n```\n$ not run\n```\n",
    );
    assert_eq!(ex.len(), 2);
    assert_eq!(
        (ex[0].expected.clone(), ex[0].exit),
        (vec!["line".to_string()], 2)
    );
}

#[test]
fn the_console_examples_of_the_readme_and_the_docs_run_and_print_what_they_show() {
    let bin = Path::new(env!("CARGO_BIN_EXE_epiflex"))
        .parent()
        .unwrap()
        .to_path_buf();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut ran = 0;
    let mut bad = Vec::new();
    for page in pages() {
        let exs = examples(&read(&page));
        if exs.is_empty() {
            continue;
        }
        // each page in its own folder, with the repository's example inputs
        let dir = tempfile::tempdir().unwrap();
        for shared in ["figures", "examples"] {
            std::os::unix::fs::symlink(repo().join(shared), dir.path().join(shared)).unwrap();
        }
        for ex in exs {
            let o = Command::new("sh")
                .arg("-c")
                .arg(&ex.command)
                .current_dir(dir.path())
                .env("PATH", &path)
                .output()
                .unwrap();
            ran += 1;
            let text = format!(
                "{}{}",
                String::from_utf8_lossy(&o.stdout),
                String::from_utf8_lossy(&o.stderr)
            );
            let lines: Vec<&str> = text.lines().map(|l| l.trim_end()).collect();
            let mut at = 0;
            let mut missing = None;
            for shown in &ex.expected {
                match lines[at..].iter().position(|l| matches(shown, l)) {
                    Some(k) => at += k + 1,
                    None => {
                        missing = Some(shown.clone());
                        break;
                    }
                }
            }
            let code = o.status.code().unwrap_or(-1);
            if code != ex.exit || missing.is_some() {
                bad.push(format!(
                    "{}: $ {}\n  exit {code} (shown {}); {}\n  printed:\n{text}",
                    page.display(),
                    ex.command,
                    ex.exit,
                    missing.map_or("every shown line printed".into(), |m| format!(
                        "not printed (in order): {m}"
                    )),
                ));
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
    assert!(ran >= 15, "only {ran} examples ran");
}
