//! Embeds the GUID of the checked-in modelDescription/AuvHeadingPlant.xml.
fn main() {
    fmi2::build_support::embed_guid("AuvHeadingPlant");
}
