//! For a model crate's `build.rs`: embed the GUID of the checked-in
//! `modelDescription/<id>.xml` and the `instantiationToken` of the checked-in
//! `modelDescription/fmi3/<id>.xml`, so that `fmi2Instantiate` and
//! `fmi3InstantiateCoSimulation` compare with constants instead of rendering
//! and hashing the descriptions.
//!
//! ```ignore
//! // build.rs
//! fn main() {
//!     fmi2::build_support::embed_guid("AuvHeadingPlant");
//! }
//! // the Model impl
//! const GUID: &'static str = include!(concat!(env!("OUT_DIR"), "/guid.rs"));
//! const INSTANTIATION_TOKEN: &'static str =
//!     include!(concat!(env!("OUT_DIR"), "/instantiation_token.rs"));
//! ```
//!
//! A crate whose description is not generated yet gets a placeholder; its
//! description test then fails and `UPDATE_MODEL_DESCRIPTION=1` writes the
//! XML, which cargo's `rerun-if-changed` picks up at the next build.

use std::path::PathBuf;

/// The value of the root element's `attribute` in a modelDescription.xml.
fn root_attribute<'a>(xml: &'a str, attribute: &str) -> Option<&'a str> {
    let key = format!(" {attribute}=\"");
    let start = xml.find(&key)? + key.len();
    let len = xml[start..].find('"')?;
    Some(&xml[start..start + len])
}

/// The `guid` attribute of an FMI 2.0 modelDescription.xml.
pub fn guid_attribute(xml: &str) -> Option<&str> {
    root_attribute(xml, "guid")
}

/// The `instantiationToken` attribute of an FMI 3.0 modelDescription.xml.
pub fn instantiation_token_attribute(xml: &str) -> Option<&str> {
    root_attribute(xml, "instantiationToken")
}

/// Write `$OUT_DIR/<out_file>` (a string literal) from the checked-in
/// description `modelDescription/<relative>`.
fn embed(relative: &str, read: fn(&str) -> Option<&str>, out_file: &str) {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("run by cargo"));
    let xml_path = manifest.join("../modelDescription").join(relative);
    println!("cargo:rerun-if-changed={}", xml_path.display());
    let xml = std::fs::read_to_string(&xml_path).unwrap_or_default();
    let value = read(&xml).unwrap_or("{not generated yet}");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("run by cargo")).join(out_file);
    std::fs::write(&out, format!("{value:?}\n"))
        .unwrap_or_else(|e| panic!("{}: {e}", out.display()));
}

/// Write `$OUT_DIR/guid.rs` and `$OUT_DIR/instantiation_token.rs` from
/// `modelDescription/<model_identifier>.xml` and
/// `modelDescription/fmi3/<model_identifier>.xml`.
pub fn embed_guid(model_identifier: &str) {
    embed(
        &format!("{model_identifier}.xml"),
        guid_attribute,
        "guid.rs",
    );
    embed(
        &format!("fmi3/{model_identifier}.xml"),
        instantiation_token_attribute,
        "instantiation_token.rs",
    );
}

#[cfg(test)]
mod tests {
    use super::{guid_attribute, instantiation_token_attribute};

    #[test]
    fn the_guid_attribute_is_read_from_the_root_element() {
        let xml = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"M\" guid=\"{1-2}\" x=\"y\">";
        assert_eq!(guid_attribute(xml), Some("{1-2}"));
        assert_eq!(guid_attribute("<fmiModelDescription/>"), None);
        let xml3 = "<fmiModelDescription fmiVersion=\"3.0\" instantiationToken=\"{3-4}\">";
        assert_eq!(instantiation_token_attribute(xml3), Some("{3-4}"));
    }
}
