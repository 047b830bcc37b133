//! The FMU binaries link only what they need: the normal dependency tree of
//! each FMU crate (what `cargo build -p fmu-plant` links into the shipped
//! `.so`; dev- and build-dependencies excluded, every target platform
//! included) has none of the description generator's crates (`quick-xml`,
//! `serde`, `sha2`: the GUID is a constant embedded at build time), the
//! loader's (`libloading`) or the benches' (`criterion`).
//!
//! Each tree is read from `cargo tree`, run with the cargo that runs this
//! test (`CARGO`), so it is the resolution cargo really uses. A tree that
//! lacks crates known to be in it (the FMU crate itself, `fmi2`, `libm`)
//! fails too, so an empty or misread output can not pass.

use std::collections::BTreeSet;
use std::process::Command;

/// Crates an FMU binary must not link.
const FORBIDDEN: &[&str] = &["quick-xml", "serde", "sha2", "libloading", "criterion"];

/// Names of the crates in the normal dependency tree of `package`.
fn normal_dependencies(package: &str) -> BTreeSet<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let output = Command::new(&cargo)
        .args(["tree", "--locked", "-p", package])
        .args(["-e", "normal", "--target", "all", "--prefix", "none"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap_or_else(|e| panic!("{cargo} tree: {e}"));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{cargo} tree -p {package} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    // Lines are "name vX.Y.Z (path)" or "name vX.Y.Z (*)" for a repeat.
    stdout
        .lines()
        .filter_map(|line| line.split_whitespace().next())
        .map(str::to_owned)
        .collect()
}

/// The forbidden crates that `tree` contains.
fn forbidden_in(tree: &BTreeSet<String>, forbidden: &[&str]) -> Vec<String> {
    forbidden
        .iter()
        .filter(|name| tree.contains(**name))
        .map(|name| name.to_string())
        .collect()
}

fn check(package: &str) {
    let tree = normal_dependencies(package);
    for known in [package, "fmi2", "libm"] {
        assert!(
            tree.contains(known),
            "cargo tree -p {package} lists no {known}: the output was not read right: {tree:?}"
        );
    }
    let found = forbidden_in(&tree, FORBIDDEN);
    assert!(
        found.is_empty(),
        "{package} links {found:?} in its normal dependency tree: {tree:?}"
    );
}

#[test]
fn the_plant_links_no_description_loader_or_bench_crate() {
    check("fmu-plant");
}

#[test]
fn the_controller_links_no_description_loader_or_bench_crate() {
    check("fmu-controller");
}

#[test]
fn a_crate_that_is_in_the_tree_is_reported() {
    // The same search on a crate the plant does link must find it.
    let tree = normal_dependencies("fmu-plant");
    assert_eq!(
        forbidden_in(&tree, &["libm", "quick-xml"]),
        vec!["libm".to_string()]
    );
}
