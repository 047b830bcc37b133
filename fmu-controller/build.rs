//! Embeds the GUID of the checked-in modelDescription/AuvHeadingController.xml.
fn main() {
    fmi2::build_support::embed_guid("AuvHeadingController");
}
