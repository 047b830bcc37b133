//! Embeds the GUID and the FMI 3.0 instantiation token of the checked-in descriptions.
fn main() {
    fmi2::build_support::embed_guid("AuvHeadingPlant");
}
