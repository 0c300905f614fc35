//! Links the `epiflex` binary as a position-dependent executable on x86-64
//! Linux. A position-independent one is relocated at every start: 12952
//! dynamic relocations, written into 188 KB of copy-on-write pages, which at
//! a process of a few milliseconds (`relax` of 20 cells) is a measurable part
//! of its time (docs/benchmarks.md, "Processes"). The code stays compiled as
//! position-independent (the library is also linked into the Python
//! extension); only this executable's link resolves it at a fixed address.
fn main() {
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let arch = std::env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
    let env = std::env::var("CARGO_CFG_TARGET_ENV").unwrap_or_default();
    if os == "linux" && arch == "x86_64" && env == "gnu" {
        println!("cargo:rustc-link-arg-bin=epiflex=-no-pie");
    }
    println!("cargo:rerun-if-changed=build.rs");
}
