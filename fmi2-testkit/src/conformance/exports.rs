//! The exported symbols: exactly the FMI 2.0 and FMI 3.0 functions, in the ELF or PE export table and through `dlsym`.

use crate::fmi3::loader::FMI3_FUNCTIONS;

use super::*;

/// Names neither interface of these co-simulation FMUs exports: the FMI 2.0
/// Model Exchange functions and Rust or C runtime entry points.
const NOT_EXPORTED: &[&str] = &[
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "rust_eh_personality",
    "main",
];

/// Every function the binary must export: the 34 FMI 2.0 common and
/// co-simulation functions and the 75 of `fmi3Functions.h` (one binary
/// serves both archives).
pub(crate) fn expected_exports() -> BTreeSet<String> {
    let fmi2: BTreeSet<&str> = EXPORTED_FUNCTIONS.iter().copied().collect();
    assert_eq!(fmi2.len(), 34, "EXPORTED_FUNCTIONS has duplicates");
    let fmi3: BTreeSet<&str> = FMI3_FUNCTIONS.iter().copied().collect();
    assert_eq!(fmi3.len(), 75, "FMI3_FUNCTIONS has duplicates");
    fmi2.union(&fmi3).map(|s| s.to_string()).collect()
}

/// The library resolves every one of [`EXPORTED_FUNCTIONS`] (and, through
/// [`expected_exports`], the FMI 3.0 functions) and nothing else: no Model
/// Exchange names, and its defined dynamic symbols are exactly those
/// ([`assert_exports`]). `fmi2GetVersion` is "2.0", `fmi2GetTypesPlatform`
/// "default", and the binary accepts `M`'s GUID.
pub fn exported_symbols<M: Model>(library: &Path) {
    let lib = load(library); // resolves all 34 or fails
                             // SAFETY: both return static NUL-terminated strings.
    let (version, platform) = unsafe {
        (
            CStr::from_ptr((lib.api.get_version)()),
            CStr::from_ptr((lib.api.get_types_platform)()),
        )
    };
    assert_eq!(version, c"2.0", "fmi2GetVersion");
    assert_eq!(platform, c"default", "fmi2GetTypesPlatform");
    drop(instance::<M>(&lib, "guid-check"));
    assert_exports(library);
}

/// Every name of [`expected_exports`] resolves through `dlsym`, none of
/// [`NOT_EXPORTED`] does, and the export table (PE) or the defined dynamic
/// function symbols (`nm -D --defined-only`, if `nm` is installed) are
/// exactly [`expected_exports`], with no data symbols.
pub(crate) fn assert_exports(library: &Path) {
    let expected = expected_exports();
    // SAFETY: loading an FMU binary runs no initializers beyond Rust's runtime.
    let raw = unsafe { libloading::Library::new(library) }
        .unwrap_or_else(|e| panic!("{}: {e}", library.display()));
    for name in &expected {
        let symbol = format!("{name}\0");
        // SAFETY: only the address is looked up, never called.
        let found = unsafe { raw.get::<*const ()>(symbol.as_bytes()) };
        assert!(found.is_ok(), "{name} does not resolve");
    }
    for name in NOT_EXPORTED {
        let symbol = format!("{name}\0");
        // SAFETY: as above.
        let found = unsafe { raw.get::<*const ()>(symbol.as_bytes()) };
        assert!(
            found.is_err(),
            "{name} resolves: the binary exports more than FMI 2.0 and 3.0 co-simulation"
        );
    }

    if cfg!(windows) {
        let bytes = std::fs::read(library).unwrap_or_else(|e| panic!("{}: {e}", library.display()));
        let exported: BTreeSet<String> = pe_exported_names(&bytes)
            .unwrap_or_else(|e| panic!("{}: {e}", library.display()))
            .into_iter()
            .collect();
        assert_same_names(
            &expected,
            &exported,
            &format!("export table of {}", library.display()),
        );
        return;
    }

    let output = match std::process::Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(library)
        .output()
    {
        Ok(output) => output,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            eprintln!("nm is not installed: skipped the nm -D --defined-only check");
            return;
        }
        Err(e) => panic!("running nm: {e}"),
    };
    assert!(
        output.status.success(),
        "nm -D --defined-only {} failed: {}",
        library.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    let text = String::from_utf8_lossy(&output.stdout);
    let mut text_symbols = BTreeSet::new();
    let mut other_symbols = Vec::new();
    for line in text.lines() {
        let fields: Vec<&str> = line.split_whitespace().collect();
        let (kind, name) = match fields.as_slice() {
            [_, kind, name] => (*kind, *name),
            [kind, name] => (*kind, *name),
            _ => continue,
        };
        let name = name.split('@').next().unwrap_or(name);
        if matches!(kind, "T" | "t" | "i") {
            text_symbols.insert(name.to_string());
        } else {
            other_symbols.push(format!("{kind} {name}"));
        }
    }
    assert_same_names(
        &expected,
        &text_symbols,
        &format!("nm -D --defined-only {}", library.display()),
    );
    assert!(
        other_symbols.is_empty(),
        "nm -D --defined-only {}: unexpected non-function dynamic symbols {other_symbols:?}",
        library.display()
    );
}

/// Panics, naming `source`, unless `found` holds exactly the `expected` names.
fn assert_same_names(expected: &BTreeSet<String>, found: &BTreeSet<String>, source: &str) {
    let missing: Vec<_> = expected.difference(found).collect();
    let extra: Vec<_> = found.difference(expected).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "{source}: missing {missing:?}, unexpected {extra:?}"
    );
}

/// The names in a PE (Windows DLL) export table.
pub fn pe_exported_names(dll: &[u8]) -> Result<Vec<String>, String> {
    let u16_at = |at: usize| -> Result<usize, String> {
        dll.get(at..at + 2)
            .map(|b| u16::from_le_bytes([b[0], b[1]]) as usize)
            .ok_or_else(|| format!("truncated at byte {at}"))
    };
    let u32_at = |at: usize| -> Result<usize, String> {
        dll.get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
            .ok_or_else(|| format!("truncated at byte {at}"))
    };
    let pe = u32_at(0x3c)?;
    if dll.get(pe..pe + 4) != Some(b"PE\0\0") {
        return Err("no PE signature".into());
    }
    let sections = u16_at(pe + 6)?;
    let optional = pe + 24;
    if u16_at(optional)? != 0x20b {
        return Err("not a PE32+ (64-bit) image".into());
    }
    // Data directory 0 of a PE32+ optional header: the export table.
    let export_rva = u32_at(optional + 112)?;
    let section_table = optional + u16_at(pe + 20)?;
    let to_offset = |rva: usize| -> Result<usize, String> {
        for i in 0..sections {
            let header = section_table + 40 * i;
            let (size, address, raw) = (
                u32_at(header + 8)?,
                u32_at(header + 12)?,
                u32_at(header + 20)?,
            );
            if (address..address + size).contains(&rva) {
                return Ok(rva - address + raw);
            }
        }
        Err(format!("RVA {rva:#x} is in no section"))
    };
    if export_rva == 0 {
        return Ok(Vec::new());
    }
    let directory = to_offset(export_rva)?;
    let count = u32_at(directory + 24)?;
    let names = to_offset(u32_at(directory + 32)?)?;
    (0..count)
        .map(|i| {
            let start = to_offset(u32_at(names + 4 * i)?)?;
            let len = dll[start..]
                .iter()
                .position(|&b| b == 0)
                .ok_or("unterminated export name")?;
            Ok(String::from_utf8_lossy(&dll[start..start + len]).into_owned())
        })
        .collect()
}
