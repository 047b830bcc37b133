//! What the FMI 2.0 and the FMI 3.0 descriptions have in common: units, log
//! categories, default experiment, the hash that becomes the GUID or the
//! instantiation token, and the skeleton of `documentation/index.html`. Both
//! schemas spell these elements alike, so one serialization serves both.

use fmi2::logger::Category;
use fmi2::model::Model;
use fmi2::variables::{format_real, Variable};
use serde::Serialize;
use sha2::{Digest, Sha256};

#[derive(Serialize)]
pub(crate) struct UnitDefinitions<'a> {
    #[serde(rename = "Unit")]
    units: Vec<UnitXml<'a>>,
}

#[derive(Serialize)]
struct UnitXml<'a> {
    #[serde(rename = "@name")]
    name: &'a str,
    #[serde(rename = "BaseUnit")]
    base_unit: BaseUnitXml,
    #[serde(rename = "DisplayUnit", skip_serializing_if = "Vec::is_empty")]
    display_units: Vec<DisplayUnitXml<'a>>,
}

#[derive(Serialize)]
struct BaseUnitXml {
    #[serde(rename = "@kg", skip_serializing_if = "is_zero")]
    kg: i32,
    #[serde(rename = "@m", skip_serializing_if = "is_zero")]
    m: i32,
    #[serde(rename = "@s", skip_serializing_if = "is_zero")]
    s: i32,
    #[serde(rename = "@rad", skip_serializing_if = "is_zero")]
    rad: i32,
}

fn is_zero(v: &i32) -> bool {
    *v == 0
}

#[derive(Serialize)]
struct DisplayUnitXml<'a> {
    #[serde(rename = "@name")]
    name: &'a str,
    #[serde(rename = "@factor")]
    factor: String,
    #[serde(rename = "@offset")]
    offset: String,
}

#[derive(Serialize)]
pub(crate) struct LogCategories<'a> {
    #[serde(rename = "Category")]
    categories: Vec<CategoryXml<'a>>,
}

#[derive(Serialize)]
struct CategoryXml<'a> {
    #[serde(rename = "@name")]
    name: &'a str,
    #[serde(rename = "@description")]
    description: &'a str,
}

#[derive(Serialize)]
pub(crate) struct DefaultExperimentXml {
    #[serde(rename = "@startTime")]
    start_time: String,
    #[serde(rename = "@stopTime")]
    stop_time: String,
    #[serde(rename = "@stepSize")]
    step_size: String,
}

/// `UnitDefinitions` of the model's `UNITS`.
pub(crate) fn unit_definitions<M: Model>() -> UnitDefinitions<'static> {
    UnitDefinitions {
        units: M::UNITS
            .iter()
            .map(|u| UnitXml {
                name: u.name,
                base_unit: BaseUnitXml {
                    kg: u.base.kg,
                    m: u.base.m,
                    s: u.base.s,
                    rad: u.base.rad,
                },
                display_units: u
                    .display_units
                    .iter()
                    .map(|d| DisplayUnitXml {
                        name: d.name,
                        factor: format_real(d.factor),
                        offset: format_real(d.offset),
                    })
                    .collect(),
            })
            .collect(),
    }
}

/// `LogCategories`: the logger's categories, the same in both interfaces.
pub(crate) fn log_categories() -> LogCategories<'static> {
    LogCategories {
        categories: Category::ALL
            .iter()
            .map(|c| CategoryXml {
                name: c.name(),
                description: c.description(),
            })
            .collect(),
    }
}

/// `DefaultExperiment` of the model.
pub(crate) fn default_experiment<M: Model>() -> DefaultExperimentXml {
    let experiment = M::DEFAULT_EXPERIMENT;
    DefaultExperimentXml {
        start_time: format_real(experiment.start_time),
        stop_time: format_real(experiment.stop_time),
        step_size: format_real(experiment.step_size),
    }
}

/// The XML document of a description, indented by two spaces.
pub(crate) fn xml_document(description: &impl Serialize) -> String {
    let mut body = String::new();
    let mut serializer = quick_xml::se::Serializer::new(&mut body);
    serializer.indent(' ', 2);
    description
        .serialize(serializer)
        .expect("a model description always serializes");
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n")
}

/// The first 128 bits of the SHA-256 of `text` as `{8-4-4-4-12}` hex digits:
/// the GUID (FMI 2.0) and the instantiation token (FMI 3.0), each the hash
/// of its description rendered with an empty value.
pub(crate) fn braced_hash(text: &str) -> String {
    let digest = Sha256::digest(text.as_bytes());
    let h: Vec<String> = digest[..16].iter().map(|b| format!("{b:02x}")).collect();
    let h = h.concat();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &h[0..8],
        &h[8..12],
        &h[12..16],
        &h[16..20],
        &h[20..32]
    )
}

pub(crate) fn html_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The unit column of the variable table.
pub(crate) fn unit_text<M>(v: &Variable<M>) -> String {
    match (v.unit, v.display_unit) {
        (Some(u), Some(d)) => format!("{u} (shown in {d})"),
        (Some(u), None) => u.to_string(),
        _ => String::new(),
    }
}

/// The range column of the variable table.
pub(crate) fn range_text<M>(v: &Variable<M>) -> String {
    match (v.min, v.max) {
        (Some(a), Some(b)) => format!("[{}, {}]", format_real(a), format_real(b)),
        (Some(a), None) => format!("&ge; {}", format_real(a)),
        (None, Some(b)) => format!("&le; {}", format_real(b)),
        (None, None) => String::new(),
    }
}

/// One row of the HTML variable table; `start` and `range` are HTML already.
pub(crate) struct HtmlRow<'a> {
    pub name: &'a str,
    pub value_reference: u32,
    pub causality: &'a str,
    pub type_name: &'a str,
    pub unit: String,
    pub start: String,
    pub range: String,
    pub description: &'a str,
}

impl HtmlRow<'_> {
    pub(crate) fn render(&self) -> String {
        format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            html_escape(self.name),
            self.value_reference,
            self.causality,
            html_escape(self.type_name),
            html_escape(&self.unit),
            self.start,
            self.range,
            html_escape(self.description),
        )
    }
}

/// `documentation/index.html`: the model's text, `interface` (which FMI
/// version, the GUID or token), the variable table, then `sections` (HTML)
/// and the log categories.
pub(crate) fn html_page<M: Model>(interface: &str, rows: &str, sections: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{id}</title>\n\
<style>body{{font-family:sans-serif;max-width:70em;margin:2em auto;line-height:1.4}}\
table{{border-collapse:collapse}}td,th{{border:1px solid #bbb;padding:.2em .5em;vertical-align:top}}\
th{{background:#eee}}code{{white-space:nowrap}}</style>\n</head>\n<body>\n<h1>{id}</h1>\n\
<p>{desc}</p>\n<p>{interface}</p>\n{doc}\n\
<h2>Variables</h2>\n<table>\n<tr><th>name</th><th>value reference</th><th>causality</th><th>type</th>\
<th>unit</th><th>default</th><th>range</th><th>description</th></tr>\n{rows}</table>\n{sections}\
<h2>Log categories</h2>\n<ul>\n{cats}</ul>\n</body>\n</html>\n",
        id = M::MODEL_IDENTIFIER,
        desc = html_escape(M::DESCRIPTION),
        doc = M::DOCUMENTATION_HTML,
        cats = Category::ALL
            .iter()
            .map(|c| format!("<li><code>{}</code>: {}</li>\n", c.name(), c.description()))
            .collect::<String>(),
    )
}
