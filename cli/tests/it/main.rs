//! The integration tests, one binary of modules (the library and the binary
//! link once): the CLI's outputs, exit codes and messages, the figures and the
//! report of `reproduce`, sweeps, pipes, the documentation's links and
//! examples, the layering of the library, and the Python package's suite.

mod cli;
mod docs;
mod figures;
mod layers;
mod pipe;
mod python;
mod reproduce;
mod sweep;

/// The repository's root (this package is its `cli/` folder).
pub fn repo() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("cli/ has a parent")
        .to_path_buf()
}
