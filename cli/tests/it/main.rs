//! The integration tests, one binary of modules (the library and the binary
//! link once): the Python package's suite (`bindings`: the longest, named to
//! sort first, so that the harness starts it before the others), the CLI's
//! outputs, exit codes and messages, the documentation's links and examples,
//! the figures and the report of `reproduce`, the layering of the library,
//! pipes and sweeps.

mod bindings;
mod cli;
mod docs;
mod figures;
mod layers;
mod pipe;
mod reproduce;
mod sweep;

/// The repository's root (this package is its `cli/` folder).
pub fn repo() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("cli/ has a parent")
        .to_path_buf()
}

/// One `reproduce --quick --threads 2` run in a temporary folder, shared by the
/// tests that only read its output (the figures', the report's, and the
/// 2-thread side of the thread-count comparison): each run costs 8 s of a
/// 2-core machine.
pub fn quick_reproduce() -> &'static std::path::Path {
    use std::sync::OnceLock;
    static OUT: OnceLock<(tempfile::TempDir, std::path::PathBuf)> = OnceLock::new();
    &OUT.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_epiflex"))
            .args(["reproduce", "--quick", "--threads", "2", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (dir, out)
    })
    .1
}
