//! `.fmu` packaging: a zip with modelDescription.xml, one binary per
//! platform under `binaries/<platform>/` (the FMI 2.0 platform names in a
//! 2.0 archive, the FMI 3.0 platform tuples in a 3.0 one) and the
//! documentation.

use std::io::{self, Write};
use std::path::Path;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// What goes into one `.fmu`.
pub struct FmuContents<'a> {
    pub model_description: &'a str,
    pub documentation_html: &'a str,
    /// (path inside the archive, bytes): `binaries/linux64/<id>.so` (FMI 2.0),
    /// `binaries/x86_64-linux/<id>.so` (FMI 3.0), ...
    pub binaries: &'a [(String, Vec<u8>)],
}

/// Write a `.fmu`. The archive is deterministic (fixed timestamps, fixed
/// order), so the same inputs give the same bytes.
pub fn write_fmu(path: &Path, contents: &FmuContents<'_>) -> io::Result<()> {
    let file = std::fs::File::create(path)?;
    let mut zip = ZipWriter::new(file);
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default());
    let mut entries: Vec<(&str, &[u8], u32)> = vec![(
        "modelDescription.xml",
        contents.model_description.as_bytes(),
        0o644,
    )];
    for (name, bytes) in contents.binaries {
        entries.push((name, bytes, 0o755));
    }
    entries.push((
        "documentation/index.html",
        contents.documentation_html.as_bytes(),
        0o644,
    ));
    for (name, bytes, mode) in entries {
        zip.start_file(name, options.unix_permissions(mode))
            .map_err(io::Error::other)?;
        zip.write_all(bytes)?;
    }
    zip.finish().map_err(io::Error::other)?;
    Ok(())
}
