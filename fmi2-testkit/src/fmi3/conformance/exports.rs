//! The exported symbols, seen from an FMI 3.0 importer.

use super::*;
use crate::conformance::assert_exports;

/// All 75 `fmi3*` functions resolve (with the 34 `fmi2*` ones and nothing
/// else: the export check shared with the FMI 2.0 suite), `fmi3GetVersion`
/// is "3.0", and the binary accepts the token of the checked-in FMI 3.0
/// description; the runtime's own list of its exports is the header's.
pub fn exported_symbols3<M: Model>(library: &Path) {
    let lib = load3(library);
    assert_eq!(lib.version(), "3.0", "fmi3GetVersion");
    drop(instance::<M>(&lib, "token-check"));
    assert_eq!(
        instantiation_token::<M>(),
        M::INSTANTIATION_TOKEN,
        "the token of modelDescription/fmi3/{}.xml is not the one the crate embeds",
        M::MODEL_IDENTIFIER
    );
    let runtime: std::collections::BTreeSet<&str> =
        fmi2::fmi3::EXPORTED_FUNCTIONS.iter().copied().collect();
    let standard: std::collections::BTreeSet<&str> = crate::fmi3::loader::FMI3_FUNCTIONS
        .iter()
        .copied()
        .collect();
    assert_eq!(
        runtime, standard,
        "fmi2::fmi3::EXPORTED_FUNCTIONS is not the list of fmi3Functions.h"
    );
    assert_exports(library);
}
