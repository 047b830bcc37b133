//! `fmu-probe BINARY GUID TOKEN`: load an FMU binary and instantiate it with
//! GUID through its FMI 2.0 interface and with TOKEN through its FMI 3.0
//! interface; exit 0 if it accepts both, 1 with the FMU's log lines if not.
//! The packager cross-builds it for Windows and runs it under Wine, to check
//! the win64 DLLs it cannot load itself.

#[path = "../guid_check.rs"]
mod guid_check;

use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [binary, guid, token] = args.as_slice() else {
        eprintln!("usage: fmu-probe BINARY GUID TOKEN");
        return ExitCode::from(2);
    };
    let path = Path::new(binary);
    let checked = guid_check::instantiate_with(path, guid)
        .and_then(|()| guid_check::instantiate_fmi3_with(path, token));
    match checked {
        Ok(()) => {
            println!("{binary}: accepts GUID {guid} and instantiation token {token}");
            ExitCode::SUCCESS
        }
        Err(reasons) => {
            eprintln!("fmu-probe: {binary}: {reasons}");
            ExitCode::FAILURE
        }
    }
}
