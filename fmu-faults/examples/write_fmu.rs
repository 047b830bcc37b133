//! `cargo run -p fmu-faults --example write_fmu -- DIR`: write the extracted
//! FMU `DIR/FaultyPlant/` (modelDescription.xml and the binary of this
//! build) for tests of failure handling.

use fmi2::Model;
use fmu_faults::FaultyPlant;
use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(std::env::args().nth(1).expect("usage: write_fmu DIR"));
    let dir = out.join(FaultyPlant::MODEL_IDENTIFIER);
    let (folder, file) = if cfg!(windows) {
        ("win64", "fmu_faults.dll")
    } else {
        ("linux64", "libfmu_faults.so")
    };
    let binaries = dir.join("binaries").join(folder);
    std::fs::create_dir_all(&binaries).expect("create the FMU directory");
    // The description with the binary's fixed GUID (a test FMU has no checked-in XML).
    let xml = fmi2_description::model_description::<FaultyPlant>()
        .replace(&fmi2_description::guid::<FaultyPlant>(), FaultyPlant::GUID);
    std::fs::write(dir.join("modelDescription.xml"), xml).expect("write modelDescription.xml");
    // Examples run from target/<profile>/examples/; cargo builds the
    // package's cdylib into target/<profile>/deps/ for them.
    let exe = std::env::current_exe().expect("current_exe");
    let built = exe
        .parent()
        .and_then(|p| p.parent())
        .expect("target/<profile>")
        .join("deps")
        .join(file);
    let suffix = if cfg!(windows) { "dll" } else { "so" };
    std::fs::copy(&built, binaries.join(format!("FaultyPlant.{suffix}")))
        .unwrap_or_else(|e| panic!("{}: {e}", built.display()));
    println!("{}", dir.display());
}
