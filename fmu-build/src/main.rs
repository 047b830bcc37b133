//! `cargo run --release -p fmu-build [-- --out DIR] [--platforms linux64,win64]`:
//! build both FMU binaries and package them as `.fmu` files in one folder:
//! `<id>.fmu` (FMI 2.0) and `<id>-fmi3.fmu` (FMI 3.0) per FMU, both holding
//! the same binary, which exports both interfaces.
//!
//! Without `--platforms` the binaries are this machine's native build
//! (`binaries/linux64`, linked against the local glibc): the quick build for
//! day-to-day work. `--platforms` builds release binaries that load where
//! users are: `linux64` for glibc >= 2.17 (cargo-zigbuild, zig as the
//! linker) and `win64` (Debian's Rust with the standard library built from
//! source, mingw-w64 as the linker); `scripts/setup-cross.sh` installs both.
//!
//! The packaged modelDescription.xml and documentation are the checked-in,
//! generated files under `modelDescription/` (FMI 2.0) and
//! `modelDescription/fmi3/` (FMI 3.0); a test keeps them equal to the
//! generator. Before writing the archives the packager loads each freshly
//! built binary it can run and instantiates it with the FMI 2.0 XML's GUID
//! and, through `fmi3InstantiateCoSimulation`, with the FMI 3.0 XML's
//! instantiation token (linux64 natively, win64 under Wine when present), so
//! a stale description and a new binary can never be packaged together, nor
//! a binary without the FMI 3.0 interface into an FMI 3.0 archive.

mod guid_check;
mod package;

use package::{write_fmu, FmuContents};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// The FMUs of this workspace: (cargo package, modelIdentifier).
const FMUS: [(&str, &str); 2] = [
    ("fmu-plant", "AuvHeadingPlant"),
    ("fmu-controller", "AuvHeadingController"),
];

/// The newest glibc symbol version a portable linux64 binary may need.
const OLDEST_GLIBC: (u32, u32) = (2, 17);

/// Where a binary is built for.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Platform {
    /// This machine's toolchain and C library (the quick build).
    Native,
    /// x86-64 Linux, glibc >= 2.17.
    Linux64,
    /// x86-64 Windows 10 or later.
    Win64,
}

impl Platform {
    fn parse(name: &str) -> Result<Platform, String> {
        match name {
            "linux64" => Ok(Platform::Linux64),
            "win64" => Ok(Platform::Win64),
            other => Err(format!("unknown platform {other} (known: linux64, win64)")),
        }
    }

    /// The FMI 2.0 platform folder inside the archive.
    fn folder(self) -> &'static str {
        match self {
            Platform::Native | Platform::Linux64 => "linux64",
            Platform::Win64 => "win64",
        }
    }

    /// The FMI 3.0 platform tuple (the folder inside the archive).
    fn folder_fmi3(self) -> &'static str {
        match self {
            Platform::Native | Platform::Linux64 => "x86_64-linux",
            Platform::Win64 => "x86_64-windows",
        }
    }

    /// The file cargo writes for a cdylib package.
    fn cargo_file(self, package: &str) -> String {
        let stem = package.replace('-', "_");
        match self {
            Platform::Native | Platform::Linux64 => format!("lib{stem}.so"),
            Platform::Win64 => format!("{stem}.dll"),
        }
    }

    fn archive_path(self, id: &str, fmi: Fmi) -> String {
        let suffix = if self == Platform::Win64 { "dll" } else { "so" };
        let folder = match fmi {
            Fmi::V2 => self.folder(),
            Fmi::V3 => self.folder_fmi3(),
        };
        format!("binaries/{folder}/{id}.{suffix}")
    }
}

/// The FMI version of an archive.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Fmi {
    V2,
    V3,
}

struct Options {
    out: Option<PathBuf>,
    profile: String,
    build: bool,
    platforms: Vec<Platform>,
}

fn usage() -> &'static str {
    "usage: fmu-build [--out DIR] [--platforms linux64,win64] [--debug] [--no-build]\n\
     \n\
     Builds the cdylibs of fmu-plant and fmu-controller and writes\n\
     DIR/AuvHeadingPlant.fmu and DIR/AuvHeadingController.fmu (FMI 2.0) and\n\
     DIR/AuvHeadingPlant-fmi3.fmu and DIR/AuvHeadingController-fmi3.fmu (FMI 3.0).\n\
     --platforms LIST  portable release binaries for each platform of LIST\n\
     \x20                 (linux64: glibc >= 2.17; win64: Windows 10 or later), copied\n\
     \x20                 also to DIR/binaries/<platform>/ for the platform tests;\n\
     \x20                 needs scripts/setup-cross.sh (default DIR: build/release)\n\
     \x20                 without it: this machine's native build (default DIR: build/fmu)\n\
     --debug           package the debug build instead of the release build\n\
     --no-build        package the binaries already in target/ without running cargo"
}

fn parse_args() -> Result<Options, String> {
    let mut options = Options {
        out: None,
        profile: "release".into(),
        build: true,
        platforms: vec![Platform::Native],
    };
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--out" => options.out = Some(args.next().ok_or("--out needs a directory")?.into()),
            "--platforms" => {
                let list = args.next().ok_or("--platforms needs a list")?;
                options.platforms = list
                    .split(',')
                    .map(Platform::parse)
                    .collect::<Result<_, _>>()?;
            }
            "--debug" => options.profile = "debug".into(),
            "--no-build" => options.build = false,
            "-h" | "--help" => return Err(usage().into()),
            other => return Err(format!("unknown argument {other}\n{}", usage())),
        }
    }
    Ok(options)
}

/// Run a command to its end; an error names it.
fn run_command(mut command: Command, what: &str) -> Result<(), String> {
    let status = command
        .status()
        .map_err(|e| format!("cannot run {what}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status})"))
    }
}

/// The target directory of one platform's build, and the cargo command
/// building the FMU cdylibs into it.
fn cargo_for(platform: Platform, root: &Path, target_root: &Path) -> (PathBuf, Command) {
    let env_or = |name: &str, default: &str| std::env::var(name).unwrap_or_else(|_| default.into());
    let host_cargo = env_or("CARGO", "cargo");
    let (dir, mut command) = match platform {
        Platform::Native => {
            let mut command = Command::new(host_cargo);
            command.args(["build"]);
            (target_root.to_path_buf(), command)
        }
        Platform::Linux64 => {
            // Separate target directories: each platform's toolchain keeps
            // its own fingerprints and none rebuilds another's.
            let dir = target_root.join("linux64-glibc2.17");
            let mut command = Command::new(env_or("CARGO_ZIGBUILD", "cargo-zigbuild"));
            command
                .args(["zigbuild", "--target", "x86_64-unknown-linux-gnu.2.17"])
                .env("CARGO_TARGET_DIR", &dir);
            (dir.join("x86_64-unknown-linux-gnu"), command)
        }
        Platform::Win64 => {
            // Debian's Rust ships the standard library's sources but no
            // prebuilt Windows std: build it with the FMUs (-Zbuild-std,
            // allowed on a stable compiler by RUSTC_BOOTSTRAP).
            let dir = target_root.join("win64");
            let mut command = Command::new(env_or("WIN64_CARGO", "/usr/bin/cargo"));
            command
                .args(["build", "--target", "x86_64-pc-windows-gnu"])
                .args(["-Zbuild-std=std,panic_unwind"])
                .env("RUSTC", env_or("WIN64_RUSTC", "/usr/bin/rustc"))
                .env("RUSTC_BOOTSTRAP", "1")
                .env(
                    "CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER",
                    "x86_64-w64-mingw32-gcc",
                )
                .env("CARGO_TARGET_DIR", &dir);
            (dir.join("x86_64-pc-windows-gnu"), command)
        }
    };
    command.current_dir(root);
    (dir, command)
}

/// Build the FMU cdylibs for `platform`; returns the folder holding them.
fn build_binaries(
    platform: Platform,
    root: &Path,
    target_root: &Path,
    profile: &str,
    build: bool,
) -> Result<PathBuf, String> {
    let (dir, mut command) = cargo_for(platform, root, target_root);
    if build {
        command.arg("--lib");
        for (package, _) in FMUS {
            command.args(["-p", package]);
        }
        if profile == "release" {
            command.arg("--release");
        }
        run_command(command, &format!("cargo build for {}", platform.folder()))?;
    }
    Ok(dir.join(profile))
}

/// The newest `GLIBC_x.y` symbol version a shared object needs (objdump -T).
fn newest_glibc_version(binary: &Path) -> Result<Option<(u32, u32)>, String> {
    let output = Command::new("objdump")
        .arg("-T")
        .arg(binary)
        .output()
        .map_err(|e| format!("cannot run objdump: {e}"))?;
    if !output.status.success() {
        return Err(format!("objdump -T {} failed", binary.display()));
    }
    Ok(newest_glibc_in(&String::from_utf8_lossy(&output.stdout)))
}

/// The newest `GLIBC_x.y` in objdump's text (`GLIBC_2.2.5` counts as 2.2).
fn newest_glibc_in(objdump: &str) -> Option<(u32, u32)> {
    objdump
        .split(|c: char| c.is_whitespace() || c == '(' || c == ')')
        .filter_map(|word| word.strip_prefix("GLIBC_"))
        .filter_map(|version| {
            let mut parts = version.split('.').map(|p| p.parse::<u32>().ok());
            Some((parts.next()??, parts.next().flatten().unwrap_or(0)))
        })
        .max()
}

/// The Windows probe that instantiates a DLL with a GUID under Wine.
fn build_win64_probe(root: &Path, target_root: &Path) -> Result<PathBuf, String> {
    let (dir, mut command) = cargo_for(Platform::Win64, root, target_root);
    command.args(["--release", "-p", "fmu-build", "--bin", "fmu-probe"]);
    run_command(command, "cargo build of the win64 probe")?;
    Ok(dir.join("release/fmu-probe.exe"))
}

fn wine_available() -> bool {
    Command::new("wine")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Instantiate a win64 DLL with `guid` and `token` under Wine
/// (tools/wine/run.sh).
fn check_guid_under_wine(
    root: &Path,
    probe: &Path,
    binary: &Path,
    (guid, token): (&str, &str),
) -> Result<(), String> {
    let output = Command::new(root.join("tools/wine/run.sh"))
        .arg(probe)
        .arg(binary)
        .arg(guid)
        .arg(token)
        .output()
        .map_err(|e| format!("cannot run tools/wine/run.sh: {e}"))?;
    if output.status.success() {
        Ok(())
    } else {
        Err(format!(
            "{}{}",
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        ))
    }
}

/// Checks of one freshly built binary before it is packaged: `ids` are the
/// GUID of the FMI 2.0 description and the token of the FMI 3.0 one.
fn check_binary(
    platform: Platform,
    root: &Path,
    probe: Option<&Path>,
    binary: &Path,
    ids: (&str, &str),
) -> Result<(), String> {
    let (guid, token) = ids;
    if platform == Platform::Linux64 {
        match newest_glibc_version(binary)? {
            Some(v) if v > OLDEST_GLIBC => {
                return Err(format!(
                    "{} needs GLIBC_{}.{}, newer than {}.{}",
                    binary.display(),
                    v.0,
                    v.1,
                    OLDEST_GLIBC.0,
                    OLDEST_GLIBC.1
                ))
            }
            _ => {}
        }
    }
    let checked = match (platform, probe) {
        (Platform::Win64, Some(probe)) => check_guid_under_wine(root, probe, binary, ids),
        (Platform::Win64, None) => {
            println!(
                "win64: {} not instantiated (no wine here)",
                binary.display()
            );
            Ok(())
        }
        _ => guid_check::instantiate_with(binary, guid)
            .and_then(|()| guid_check::instantiate_fmi3_with(binary, token)),
    };
    checked.map_err(|reasons| {
        format!(
            "{} refuses the GUID {guid} or the instantiation token {token}: {reasons}\n\
             regenerate the descriptions with `UPDATE_MODEL_DESCRIPTION=1 cargo test --release --lib`",
            binary.display()
        )
    })
}

struct Built {
    platform: Platform,
    dir: PathBuf,
}

/// A checked-in description and documentation.
struct Description {
    xml: String,
    html: String,
}

impl Description {
    /// `modelDescription/<dir><id>.xml` and `.html`.
    fn read(root: &Path, dir: &str, id: &str) -> Result<Description, String> {
        let read = |extension: &str| {
            let path = root.join(format!("modelDescription/{dir}{id}.{extension}"));
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))
        };
        Ok(Description {
            xml: read("xml")?,
            html: read("html")?,
        })
    }
}

/// Write `<id>.fmu` and `<id>-fmi3.fmu`; returns each path with its FMI
/// version and its GUID or instantiation token.
fn package(
    root: &Path,
    out: &Path,
    built: &[Built],
    probe: Option<&Path>,
    stage: bool,
    (package, id): (&str, &str),
) -> Result<Vec<(PathBuf, Fmi, String)>, String> {
    let read = |path: PathBuf| std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()));
    let fmi2 = Description::read(root, "", id)?;
    let fmi3 = Description::read(root, "fmi3/", id)?;
    let guid = fmi2::build_support::guid_attribute(&fmi2.xml)
        .ok_or_else(|| format!("{id}.xml has no guid attribute"))?
        .to_string();
    let token = fmi2::build_support::instantiation_token_attribute(&fmi3.xml)
        .ok_or_else(|| format!("fmi3/{id}.xml has no instantiationToken attribute"))?
        .to_string();

    let mut binaries = Vec::new();
    for b in built {
        let binary = b.dir.join(b.platform.cargo_file(package));
        check_binary(b.platform, root, probe, &binary, (&guid, &token))?;
        let bytes = read(binary.clone())?;
        if stage {
            // The platform tests load exactly these bytes: a later test build
            // may overwrite target/ with differently featured libraries.
            let staged = out.join("binaries").join(b.platform.folder());
            std::fs::create_dir_all(&staged).map_err(|e| format!("{}: {e}", staged.display()))?;
            let copy = staged.join(b.platform.cargo_file(package));
            std::fs::write(&copy, &bytes).map_err(|e| format!("{}: {e}", copy.display()))?;
        }
        binaries.push((b.platform, bytes));
    }

    let archives = [
        (Fmi::V2, format!("{id}.fmu"), &fmi2, guid),
        (Fmi::V3, format!("{id}-fmi3.fmu"), &fmi3, token),
    ];
    let mut written = Vec::new();
    for (fmi, name, description, identity) in archives {
        let path = out.join(name);
        let binaries: Vec<(String, Vec<u8>)> = binaries
            .iter()
            .map(|(platform, bytes)| (platform.archive_path(id, fmi), bytes.clone()))
            .collect();
        write_fmu(
            &path,
            &FmuContents {
                model_description: &description.xml,
                documentation_html: &description.html,
                binaries: &binaries,
            },
        )
        .map_err(|e| format!("{}: {e}", path.display()))?;
        written.push((path, fmi, identity));
    }
    Ok(written)
}

/// `README.md` of the output folder: `written` is (archive, FMI version,
/// GUID or instantiation token) per archive.
fn write_index(
    out: &Path,
    written: &[(String, Fmi, String)],
    platforms: &[Platform],
) -> Result<(), String> {
    let folders = |folder: fn(Platform) -> &'static str| {
        let names: Vec<String> = platforms
            .iter()
            .map(|&p| format!("`binaries/{}/`", folder(p)))
            .collect();
        names.join(" and ")
    };
    let mut text = format!(
        "# FMUs\n\nCo-simulation FMUs built by `cargo run --release -p fmu-build`:\n\
         `<id>.fmu` is FMI 2.0 (binaries under {}),\n\
         `<id>-fmi3.fmu` is FMI 3.0 (binaries under {}), the same binary in both.\n\
         Each archive holds `modelDescription.xml`, the binaries and\n\
         `documentation/index.html` (every variable with unit, default and meaning).\n\n\
         | FMU | FMI | GUID / instantiation token |\n|---|---|---|\n",
        folders(Platform::folder),
        folders(Platform::folder_fmi3)
    );
    for (file, fmi, identity) in written {
        let version = match fmi {
            Fmi::V2 => "2.0",
            Fmi::V3 => "3.0",
        };
        text.push_str(&format!("| `{file}` | {version} | `{identity}` |\n"));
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
    let options = parse_args()?;
    let portable = options.platforms != [Platform::Native];
    let out = options.out.clone().unwrap_or_else(|| {
        root.join(if portable {
            "build/release"
        } else {
            "build/fmu"
        })
    });
    let target_root = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let mut built = Vec::new();
    for &platform in &options.platforms {
        let dir = build_binaries(
            platform,
            &root,
            &target_root,
            &options.profile,
            options.build,
        )?;
        built.push(Built { platform, dir });
    }
    let probe = if options.platforms.contains(&Platform::Win64) && wine_available() {
        Some(build_win64_probe(&root, &target_root)?)
    } else {
        None
    };
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut written = Vec::new();
    for fmu in FMUS {
        for (path, fmi, identity) in package(&root, &out, &built, probe.as_deref(), portable, fmu)?
        {
            let what = match fmi {
                Fmi::V2 => "GUID",
                Fmi::V3 => "instantiation token",
            };
            println!("wrote {} ({what} {identity})", path.display());
            let name = path.file_name().expect("an archive file").to_string_lossy();
            written.push((name.into_owned(), fmi, identity));
        }
    }
    write_index(&out, &written, &options.platforms)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_newest_glibc_version_is_found_in_objdump_output() {
        let text = "0000 DF *UND* 0000 (GLIBC_2.2.5) memcpy\n\
                    0000 DF *UND* 0000 (GLIBC_2.14) memcpy\n\
                    0000 DF *UND* 0000 (GLIBC_2.3.4) __sprintf_chk\n\
                    0000 DF *UND* 0000  GLIBC_PRIVATE __libc_x\n";
        assert_eq!(newest_glibc_in(text), Some((2, 14)));
        assert_eq!(newest_glibc_in("no versions"), None);
        assert!(Some((2, 34)) > Some(OLDEST_GLIBC));
    }

    #[test]
    fn platforms_name_their_folders_and_files() {
        assert_eq!(Platform::parse("win64"), Ok(Platform::Win64));
        assert!(Platform::parse("darwin64").is_err());
        assert_eq!(
            Platform::Win64.archive_path("M", Fmi::V2),
            "binaries/win64/M.dll"
        );
        assert_eq!(
            Platform::Linux64.archive_path("M", Fmi::V2),
            "binaries/linux64/M.so"
        );
        assert_eq!(
            Platform::Win64.archive_path("M", Fmi::V3),
            "binaries/x86_64-windows/M.dll"
        );
        assert_eq!(
            Platform::Native.archive_path("M", Fmi::V3),
            "binaries/x86_64-linux/M.so"
        );
        assert_eq!(Platform::Native.cargo_file("fmu-plant"), "libfmu_plant.so");
        assert_eq!(Platform::Win64.cargo_file("fmu-plant"), "fmu_plant.dll");
    }
}
