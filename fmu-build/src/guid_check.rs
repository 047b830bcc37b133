//! Does an FMU binary accept a GUID? Shared by the packager (binaries of this
//! machine's kind) and `fmu-probe` (win64 DLLs, run under Wine).

use fmi2_loader::{Library, Slave};
use std::path::Path;

/// Load `binary` and instantiate it with `guid`; the error holds the FMU's
/// log lines (or why it could not be loaded).
pub fn instantiate_with(binary: &Path, guid: &str) -> Result<(), String> {
    let library = Library::load(binary)?;
    let accepted = match Slave::instantiate(&library, "fmu-build-check", guid, false) {
        Ok(slave) => {
            drop(slave);
            Ok(())
        }
        Err(log) => {
            let reasons: Vec<String> = log.into_iter().map(|r| r.message).collect();
            Err(reasons.join("; "))
        }
    };
    accepted
}
