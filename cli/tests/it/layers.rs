//! The library's layers point down and its modules import no cycle, read from
//! the code itself: every `crate::module` a file names (its `use` lines and its
//! paths, comments left out), against the order of the layers below (a name of
//! the crate root's re-exports, `crate::Model`, hides its layer: refused); and
//! within a module's folder, the files' `super::file` and `crate::module::file`
//! names, which must form no cycle. Tests beside a module obey the same order.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The library's modules, lowest first: a module may name only modules
/// before it (docs/layout.md draws them).
const LAYERS: &[&str] = &[
    "error",
    "numeric",
    "cancel",
    "files",
    "diagnostics",
    "schema",
    "params",
    "modes",
    "geometry",
    "theory",
    "tissue",
    "ring",
    "edges",
    "contact",
    "energy",
    "io",
    "minimize",
    "relax",
    "stability",
    "continuation",
    "branch",
    "plot",
    "render",
    "measure",
    "commands",
    "sweep",
    "infer",
    "figures",
];

/// Every .rs file under `dir`.
fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The code of a file without its comments (doc comments and `//` lines, and
/// the rest of a line after `//` outside a string: a cheap cut that errs toward
/// keeping code).
fn code(text: &str) -> String {
    text.lines()
        .map(|l| {
            let t = l.trim_start();
            if t.starts_with("//") {
                ""
            } else if let Some(i) = l.find(" // ") {
                &l[..i]
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The identifiers that follow `prefix` in `code` (`crate::` -> the module
/// named; `super::` -> the sibling named).
fn after(code: &str, prefix: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut rest = code;
    while let Some(i) = rest.find(prefix) {
        let before = rest[..i].chars().last();
        rest = &rest[i + prefix.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        let id: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        if !id.is_empty() {
            out.insert(id);
        } else if rest.starts_with('{') {
            // use crate::{a, b::c}: the first segment of each item
            let end = rest.find('}').unwrap_or(rest.len());
            for item in rest[1..end].split(',') {
                let first: String = item
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !first.is_empty() {
                    out.insert(first);
                }
            }
        }
    }
    out
}

/// (top-level module, file stem within its folder or None for the module's
/// root file) of a library file.
fn module_of(src: &Path, file: &Path) -> (String, Option<String>) {
    let rel = file.strip_prefix(src).unwrap();
    let parts: Vec<String> = rel
        .iter()
        .map(|s| s.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    match parts.as_slice() {
        [single] => (single.clone(), None),
        [top, rest @ ..] => {
            let stem = rest.join("/");
            (top.clone(), (stem != "mod").then_some(stem))
        }
        [] => unreachable!(),
    }
}

#[test]
fn no_module_names_one_above_it_and_no_folder_has_a_cycle() {
    let src = crate::repo().join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    files.sort();
    let rank = |m: &str| LAYERS.iter().position(|&l| l == m);
    let mut wrong = Vec::new();
    // within each folder: file -> the sibling files it names
    let mut folders: BTreeMap<String, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for f in &files {
        let (top, stem) = module_of(&src, f);
        if top == "lib" {
            continue;
        }
        let Some(r) = rank(&top) else {
            wrong.push(format!("{}: module {top} is not in LAYERS", f.display()));
            continue;
        };
        let text = code(&std::fs::read_to_string(f).unwrap());
        for m in after(&text, "crate::") {
            match rank(&m) {
                Some(rm) if rm > r => wrong.push(format!(
                    "{}: {top} names crate::{m}, a layer above it",
                    f.display()
                )),
                // the crate root's re-exports hide which layer a name is from
                None => wrong.push(format!(
                    "{}: {top} names crate::{m}, not a module: name the module it is from",
                    f.display()
                )),
                _ => {}
            }
        }
        if let Some(stem) = stem {
            let folder = f.parent().unwrap();
            let siblings: BTreeSet<String> = std::fs::read_dir(folder)
                .unwrap()
                .filter_map(|e| {
                    let p = e.unwrap().path();
                    let s = p.file_stem()?.to_string_lossy().to_string();
                    (p.is_dir() || (p.extension()? == "rs" && s != "mod")).then_some(s)
                })
                .collect();
            let named: BTreeSet<String> = after(&text, "super::")
                .into_iter()
                .chain(after(&text, &format!("crate::{top}::")))
                .filter(|s| siblings.contains(s) && *s != stem)
                .collect();
            let key = folder.strip_prefix(&src).unwrap().display().to_string();
            folders.entry(key).or_default().insert(stem, named);
        }
    }
    // a cycle among a folder's files: a path back to where it started
    for (folder, graph) in &folders {
        for start in graph.keys() {
            let mut stack = vec![(start.clone(), vec![start.clone()])];
            let mut seen = BTreeSet::new();
            while let Some((at, path)) = stack.pop() {
                for next in graph.get(&at).into_iter().flatten() {
                    if next == start {
                        wrong.push(format!(
                            "src/{folder}: the files import in a cycle: {} -> {start}",
                            path.join(" -> ")
                        ));
                    } else if seen.insert(next.clone()) {
                        let mut p = path.clone();
                        p.push(next.clone());
                        stack.push((next.clone(), p));
                    }
                }
            }
        }
    }
    wrong.sort();
    wrong.dedup();
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn the_reader_finds_what_a_file_names() {
    let c = code(
        "use crate::{energy::Model, params};\n// crate::figures in a comment\nlet x = crate::relax::solve();\nuse super::cells::cell;",
    );
    assert_eq!(
        after(&c, "crate::").into_iter().collect::<Vec<_>>(),
        ["energy", "params", "relax"]
    );
    assert_eq!(
        after(&c, "super::").into_iter().collect::<Vec<_>>(),
        ["cells"]
    );
}
