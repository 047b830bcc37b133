//! `cargo run --release -p fmu-build [-- --out DIR]`: build both FMU binaries
//! and package them as `.fmu` files in one folder.
//!
//! The packaged modelDescription.xml and documentation are the checked-in,
//! generated files under `modelDescription/` (a test keeps them equal to the
//! generator). Before writing an archive the packager loads the freshly built
//! binary and instantiates it with the XML's GUID, so a stale description and
//! a new binary can never be packaged together.

use fmi2::loader::{Library, Slave};
use fmi2::package::{write_fmu, FmuContents};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// The FMUs of this workspace: (cargo package, modelIdentifier).
const FMUS: [(&str, &str); 2] = [
    ("fmu-plant", "AuvHeadingPlant"),
    ("fmu-controller", "AuvHeadingController"),
];

struct Options {
    out: PathBuf,
    profile: String,
    build: bool,
}

fn usage() -> &'static str {
    "usage: fmu-build [--out DIR] [--debug] [--no-build]\n\
     \n\
     Builds the cdylibs of fmu-plant and fmu-controller and writes\n\
     DIR/AuvHeadingPlant.fmu and DIR/AuvHeadingController.fmu (default DIR: build/fmu).\n\
     --debug     package the debug build instead of the release build\n\
     --no-build  package the binaries already in target/ without running cargo"
}

fn parse_args(root: &Path) -> Result<Options, String> {
    let mut options = Options {
        out: root.join("build/fmu"),
        profile: "release".into(),
        build: true,
    };
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--out" => options.out = args.next().ok_or("--out needs a directory")?.into(),
            "--debug" => options.profile = "debug".into(),
            "--no-build" => options.build = false,
            "-h" | "--help" => return Err(usage().into()),
            other => return Err(format!("unknown argument {other}\n{}", usage())),
        }
    }
    Ok(options)
}

fn build_binaries(root: &Path, profile: &str) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut command = Command::new(cargo);
    command.current_dir(root).args(["build", "--lib"]);
    for (package, _) in FMUS {
        command.args(["-p", package]);
    }
    if profile == "release" {
        command.arg("--release");
    }
    let status = command
        .status()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("cargo build failed ({status})"))
    }
}

/// The `guid` attribute of a modelDescription.xml.
fn guid_of(xml: &str) -> Option<&str> {
    let start = xml.find(" guid=\"")? + 7;
    let len = xml[start..].find('"')?;
    Some(&xml[start..start + len])
}

fn package(
    root: &Path,
    target: &Path,
    out: &Path,
    package: &str,
    id: &str,
) -> Result<PathBuf, String> {
    let read = |path: PathBuf| std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()));
    let binary_path = target.join(format!("lib{}.so", package.replace('-', "_")));
    let binary = read(binary_path.clone())?;
    let xml = String::from_utf8(read(root.join(format!("modelDescription/{id}.xml")))?)
        .map_err(|e| format!("{id}.xml: {e}"))?;
    let html = String::from_utf8(read(root.join(format!("modelDescription/{id}.html")))?)
        .map_err(|e| format!("{id}.html: {e}"))?;
    let guid = guid_of(&xml).ok_or_else(|| format!("{id}.xml has no guid attribute"))?;

    let library = Library::load(&binary_path)?;
    match Slave::instantiate(&library, "fmu-build-check", guid, false) {
        Ok(slave) => drop(slave),
        Err(log) => {
            let reasons: Vec<String> = log.into_iter().map(|r| r.message).collect();
            return Err(format!(
                "{} refuses the GUID of modelDescription/{id}.xml: {}\n\
                 regenerate with `UPDATE_MODEL_DESCRIPTION=1 cargo test -p {package}`",
                binary_path.display(),
                reasons.join("; ")
            ));
        }
    }

    let path = out.join(format!("{id}.fmu"));
    write_fmu(
        &path,
        &FmuContents {
            model_identifier: id,
            model_description: &xml,
            documentation_html: &html,
            linux64_binary: &binary,
        },
    )
    .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

fn write_index(out: &Path, written: &[(String, String)]) -> Result<(), String> {
    let mut text = String::from(
        "# FMUs\n\nFMI 2.0 co-simulation FMUs built by `cargo run --release -p fmu-build`.\n\
         Each archive holds `modelDescription.xml`, `binaries/linux64/<modelIdentifier>.so`\n\
         and `documentation/index.html` (every variable with unit, default and meaning).\n\n\
         | FMU | GUID |\n|---|---|\n",
    );
    for (file, guid) in written {
        text.push_str(&format!("| `{file}` | `{guid}` |\n"));
    }
    text.push_str(
        "\nConnect `AuvHeadingPlant.heading_measured` to `AuvHeadingController.heading_measured` and\n\
         `AuvHeadingController.rudder_command` to `AuvHeadingPlant.rudder_command`; see the\n\
         repository README for importing them into other tools.\n",
    );
    let path = out.join("README.md");
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))
}

fn run() -> Result<(), String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("fmu-build lives in the workspace")
        .to_path_buf();
    let options = parse_args(&root)?;
    if options.build {
        build_binaries(&root, &options.profile)?;
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"))
        .join(&options.profile);
    std::fs::create_dir_all(&options.out).map_err(|e| format!("{}: {e}", options.out.display()))?;
    let mut written = Vec::new();
    for (package_name, id) in FMUS {
        let path = package(&root, &target, &options.out, package_name, id)?;
        let xml = std::fs::read_to_string(root.join(format!("modelDescription/{id}.xml")))
            .map_err(|e| e.to_string())?;
        let guid = guid_of(&xml).unwrap_or("?").to_string();
        println!("wrote {} (GUID {guid})", path.display());
        written.push((format!("{id}.fmu"), guid));
    }
    write_index(&options.out, &written)
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fmu-build: {e}");
            ExitCode::FAILURE
        }
    }
}
