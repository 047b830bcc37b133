//! `step_loop BINARY plant|controller STEPS [GUID]`: drive one FMU binary
//! through its C ABI for STEPS steps of 0.01 s (the benches' sea-state-4
//! cases), for instruction counts that do not depend on the machine's load:
//!
//! ```sh
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     target/release/examples/step_loop target/release/libfmu_plant.so plant 100000
//! ```
//!
//! The difference between two step counts divided by the difference in steps
//! is the cost of one `fmi2DoStep`, in instructions. GUID defaults to the
//! current sources' (give another to drive an older build).

use fmi2::{Model, Status};
use fmi2_testkit::binary::value_reference;
use fmi2_testkit::loader::{Library, Slave};
use fmu_controller::Controller;
use fmu_plant::Plant;
use std::path::Path;
use std::process::ExitCode;

fn drive<M: Model>(
    binary: &Path,
    steps: u64,
    guid_override: Option<&str>,
    inputs: &[(&str, f64)],
) -> Result<(), String> {
    let library = Library::load(binary)?;
    let guid = guid_override.unwrap_or(M::GUID);
    let slave = Slave::instantiate(&library, "step-loop", guid, false)
        .map_err(|log| format!("fmi2Instantiate: {log:?}"))?;
    let sea_state = value_reference::<M>("sea_state");
    let expect = |what: &str, status: Status| {
        if status == Status::Ok {
            Ok(())
        } else {
            Err(format!("{what}: {status:?}"))
        }
    };
    expect("sea_state", slave.set_integer(&[sea_state], &[4]))?;
    for &(name, value) in inputs {
        expect(
            name,
            slave.set_real(&[value_reference::<M>(name)], &[value]),
        )?;
    }
    expect("initialize", slave.initialize())?;
    for k in 0..steps {
        expect("fmi2DoStep", slave.do_step(k as f64 * 0.01, 0.01))?;
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (binary, model, steps) = match args.as_slice() {
        [b, m, s, ..] => (Path::new(b), m.as_str(), s.parse::<u64>()),
        _ => {
            eprintln!("usage: step_loop BINARY plant|controller STEPS [GUID]");
            return ExitCode::from(2);
        }
    };
    let Ok(steps) = steps else {
        eprintln!("step_loop: STEPS must be a whole number");
        return ExitCode::from(2);
    };
    let guid = args.get(3).map(String::as_str);
    let result = match model {
        "plant" => drive::<Plant>(binary, steps, guid, &[("rudder_command", 0.02)]),
        "controller" => drive::<Controller>(
            binary,
            steps,
            guid,
            &[("heading_reference", 0.1396), ("heading_measured", 0.1393)],
        ),
        other => Err(format!("unknown model {other}")),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("step_loop: {e}");
            ExitCode::FAILURE
        }
    }
}
