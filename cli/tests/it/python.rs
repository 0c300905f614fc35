//! The Python package's test suite (python/tests, pytest), run by
//! scripts/test-python.sh against this build's CLI: `cargo test --release` is
//! the one command for the Rust and the Python tests (README). It builds the
//! package into a venv the first time (pip downloads what it needs; a few
//! minutes), then reuses it.

use std::process::Command;

#[test]
fn the_python_package_passes_its_tests() {
    let root = crate::repo();
    let root = root.display();
    let out = Command::new("bash")
        .arg(format!("{root}/scripts/test-python.sh"))
        .env("EPIFLEX_EXE", env!("CARGO_BIN_EXE_epiflex"))
        .output()
        .expect("bash runs");
    let text = format!(
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "the Python tests failed:\n{text}");
    // pytest's summary line ("42 passed in 6.3s", "40 passed, 2 skipped in ..."),
    // and nothing failed
    let summary = text
        .lines()
        .find(|l| l.contains(" passed") && l.contains(" in "));
    assert!(
        summary.is_some() && !text.contains(" failed") && !text.contains(" error"),
        "{text}"
    );
    eprintln!(
        "{}",
        text.lines()
            .filter(|l| l.contains(" passed"))
            .collect::<Vec<_>>()
            .join("\n")
    );
}
