//! Compiles `c/baseline_vanderpol.c`, the minimal C FMU that the `instantiate`
//! bench measures the Rust FMUs against, into a shared library in `OUT_DIR`
//! and tells the bench where it is (`BASELINE_VANDERPOL_LIB`).
//!
//! The `cc` crate supplies the C compiler and the flags of the profile being
//! built (the bench profile: optimised, position-independent code); it only
//! builds static archives itself, so the link step to a shared library is run
//! here with the same compiler. Nothing of this reaches the FMU crates.

use std::path::PathBuf;
use std::process::Command;

fn main() {
    let source = "c/baseline_vanderpol.c";
    println!("cargo:rerun-if-changed={source}");
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("run by cargo"));
    let file = format!(
        "{}baseline_vanderpol{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    let library = out_dir.join(file);

    let compiler = cc::Build::new()
        .pic(true)
        .warnings(true)
        .extra_warnings(true)
        .warnings_into_errors(true)
        .get_compiler();
    let status = Command::new(compiler.path())
        .args(compiler.args())
        .arg("-shared")
        .arg("-o")
        .arg(&library)
        .arg(source)
        .status()
        .unwrap_or_else(|e| panic!("{}: {e}", compiler.path().display()));
    assert!(
        status.success(),
        "compiling {source} into {} failed: {status}",
        library.display()
    );
    println!(
        "cargo:rustc-env=BASELINE_VANDERPOL_LIB={}",
        library.display()
    );
}
