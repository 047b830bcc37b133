//! For a model crate's `build.rs`: embed the GUID of the checked-in
//! `modelDescription/<id>.xml`, so that `fmi2Instantiate` compares with a
//! constant instead of rendering and hashing the description.
//!
//! ```ignore
//! // build.rs
//! fn main() {
//!     fmi2::build_support::embed_guid("AuvHeadingPlant");
//! }
//! // the Model impl
//! const GUID: &'static str = include!(concat!(env!("OUT_DIR"), "/guid.rs"));
//! ```
//!
//! A crate whose description is not generated yet gets a placeholder; its
//! description test then fails and `UPDATE_MODEL_DESCRIPTION=1` writes the
//! XML, which cargo's `rerun-if-changed` picks up at the next build.

use std::path::PathBuf;

/// The `guid` attribute of a modelDescription.xml.
pub fn guid_attribute(xml: &str) -> Option<&str> {
    let start = xml.find(" guid=\"")? + 7;
    let len = xml[start..].find('"')?;
    Some(&xml[start..start + len])
}

/// Write `$OUT_DIR/guid.rs` (a string literal) from
/// `$CARGO_MANIFEST_DIR/../modelDescription/<model_identifier>.xml`.
pub fn embed_guid(model_identifier: &str) {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("run by cargo"));
    let xml_path = manifest
        .join("../modelDescription")
        .join(format!("{model_identifier}.xml"));
    println!("cargo:rerun-if-changed={}", xml_path.display());
    let xml = std::fs::read_to_string(&xml_path).unwrap_or_default();
    let guid = guid_attribute(&xml).unwrap_or("{not generated yet}");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("run by cargo")).join("guid.rs");
    std::fs::write(&out, format!("{guid:?}\n"))
        .unwrap_or_else(|e| panic!("{}: {e}", out.display()));
}

#[cfg(test)]
mod tests {
    use super::guid_attribute;

    #[test]
    fn the_guid_attribute_is_read_from_the_root_element() {
        let xml = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"M\" guid=\"{1-2}\" x=\"y\">";
        assert_eq!(guid_attribute(xml), Some("{1-2}"));
        assert_eq!(guid_attribute("<fmiModelDescription/>"), None);
    }
}
