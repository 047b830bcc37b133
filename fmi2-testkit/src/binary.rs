//! Finding and loading the FMU binary under test, and its variables.

use crate::loader::Library;
use fmi2::Model;
use std::path::{Path, PathBuf};

/// The cdylib of `crate_name` (underscores, e.g. `"fmu_plant"`) that `cargo test`
/// built for the running test binary, or, when `FMI2_BINARY_DIR` is set, the
/// file of that name in that folder (the packager's copies of the shipped
/// binaries: the platform tests check exactly what goes into the `.fmu`).
///
/// Cargo compiles a `crate-type = ["cdylib", "rlib"]` library once for both
/// types into `target/<profile>/deps/` next to the integration-test binary.
/// `cargo build` additionally copies it to `target/<profile>/`, but `cargo
/// test` does not refresh that copy, so it may be stale; this function never
/// uses it. The path follows `CARGO_TARGET_DIR` and `--target` because it is
/// derived from [`std::env::current_exe`].
pub fn cdylib_path(crate_name: &str) -> PathBuf {
    let file = format!(
        "{}{crate_name}{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    if let Some(dir) = std::env::var_os("FMI2_BINARY_DIR") {
        let path = Path::new(&dir).join(&file);
        assert!(
            path.is_file(),
            "FMI2_BINARY_DIR: {} not found",
            path.display()
        );
        return path;
    }
    let exe = std::env::current_exe().expect("current_exe");
    let deps = exe
        .parent()
        .expect("the test binary has a parent directory");
    let path = deps.join(&file);
    assert!(
        path.is_file(),
        "{} not found next to the test binary {}: cargo builds the cdylib there when the \
         test target depends on the library (crate-type = [\"cdylib\", \"rlib\"])",
        path.display(),
        exe.display()
    );
    path
}

/// Value reference of the variable called `name` (panics if there is none).
pub fn value_reference<M: Model>(name: &str) -> u32 {
    M::VARIABLES
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{} has no variable {name}", M::MODEL_IDENTIFIER))
        .value_reference
}

/// Load the FMU binary at `path` (panics if it cannot be loaded).
pub fn load(path: &Path) -> Library {
    Library::load(path).unwrap_or_else(|e| panic!("cannot load the FMU binary: {e}"))
}
