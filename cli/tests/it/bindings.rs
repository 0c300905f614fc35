//! The Python package's test suite (python/tests, pytest), run by
//! scripts/test-python.sh against this build's extension and CLI:
//! `cargo test --release` is the one command for the Rust and the Python tests
//! (README). The extension is built by this same cargo run (this package
//! dev-depends on epiflex-python, so `lib_epiflex.so` lies beside this test's
//! binary); the venv is made the first time (uv downloads what the tests need,
//! about 15 s), then reused. It runs beside the other integration tests.

use std::process::Command;

#[test]
fn the_python_package_passes_its_tests() {
    let deps = std::env::current_exe()
        .expect("the test binary's path")
        .parent()
        .expect("target/<profile>/deps")
        .to_path_buf();
    let extension = deps.join("lib_epiflex.so");
    assert!(
        extension.exists(),
        "no {} (the Python extension this build should have made)",
        extension.display()
    );
    let root = crate::repo();
    let out = Command::new("bash")
        .arg(root.join("scripts/test-python.sh"))
        .env("EPIFLEX_EXE", env!("CARGO_BIN_EXE_epiflex"))
        .env("EPIFLEX_EXTENSION", &extension)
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
