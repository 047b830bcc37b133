//! `fmu-probe BINARY GUID`: load an FMU binary and instantiate it with GUID;
//! exit 0 if it accepts, 1 with the FMU's log lines if not. The packager
//! cross-builds it for Windows and runs it under Wine, to check the win64
//! DLLs it cannot load itself.

#[path = "../guid_check.rs"]
mod guid_check;

use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [binary, guid] = args.as_slice() else {
        eprintln!("usage: fmu-probe BINARY GUID");
        return ExitCode::from(2);
    };
    match guid_check::instantiate_with(Path::new(binary), guid) {
        Ok(()) => {
            println!("{binary}: accepts GUID {guid}");
            ExitCode::SUCCESS
        }
        Err(reasons) => {
            eprintln!("fmu-probe: {binary}: {reasons}");
            ExitCode::FAILURE
        }
    }
}
