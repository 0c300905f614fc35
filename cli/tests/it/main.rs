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
