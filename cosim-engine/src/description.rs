//! The parts of an FMI 2.0 `modelDescription.xml` the engine needs: the
//! model identifier, the GUID, the generating tool, and every scalar
//! variable's name, value reference, type, causality and declared unit, in
//! document order.

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

/// The FMI 2.0 base type of a scalar variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    /// Read and written as `fmi2Integer`, but not an Integer output block's
    /// member (as in the Python master, which groups outputs by declared type).
    Enumeration,
    Boolean,
    String,
}

impl VarType {
    pub fn name(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Enumeration => "Enumeration",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        }
    }
}

/// One `ScalarVariable`.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub causality: String,
    pub var_type: VarType,
    /// The `unit` of a Real variable, else that of its `declaredType` (as
    /// fmpy reads it: the variable's own attribute, even empty, comes first).
    pub unit: Option<String>,
}

/// What the engine reads from a modelDescription.xml.
#[derive(Clone, Debug, Default)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub guid: String,
    pub generation_tool: String,
    /// `modelIdentifier` of the `CoSimulation` element (empty if there is none).
    pub co_simulation_identifier: String,
    pub variables: Vec<ScalarVariable>,
}

impl ModelDescription {
    /// Parse the XML text; an error names what is missing or malformed.
    pub fn parse(xml: &str) -> Result<ModelDescription, String> {
        let mut reader = Reader::from_str(xml);
        let mut description = ModelDescription::default();
        // The ScalarVariable being read: its attributes, waiting for its type element.
        let mut pending: Option<(String, u32, String)> = None;
        // The SimpleType being read (its name), and the units of those read.
        let mut pending_type: Option<String> = None;
        let mut type_units: Vec<(String, Option<String>)> = Vec::new();
        loop {
            let event = reader
                .read_event()
                .map_err(|e| format!("modelDescription.xml: {e}"))?;
            match event {
                Event::Start(e) | Event::Empty(e) => {
                    let name = e.name();
                    match name.as_ref() {
                        b"fmiModelDescription" => {
                            description.fmi_version =
                                attribute(&e, "fmiVersion")?.unwrap_or_default();
                            description.guid = attribute(&e, "guid")?.unwrap_or_default();
                            description.generation_tool =
                                attribute(&e, "generationTool")?.unwrap_or_default();
                        }
                        b"CoSimulation" => {
                            description.co_simulation_identifier =
                                attribute(&e, "modelIdentifier")?.unwrap_or_default();
                        }
                        b"ScalarVariable" => {
                            let name =
                                attribute(&e, "name")?.ok_or("a ScalarVariable has no name")?;
                            let vr = attribute(&e, "valueReference")?
                                .ok_or_else(|| format!("{name} has no valueReference"))?;
                            let vr = vr.parse::<u32>().map_err(|_| {
                                format!("{name}: valueReference {vr:?} is not a u32")
                            })?;
                            let causality =
                                attribute(&e, "causality")?.unwrap_or_else(|| "local".into());
                            pending = Some((name, vr, causality));
                        }
                        b"SimpleType" => pending_type = attribute(&e, "name")?,
                        b"Real" | b"Integer" | b"Enumeration" | b"Boolean" | b"String" => {
                            let is_real = name.as_ref() == b"Real";
                            if let Some((name, value_reference, causality)) = pending.take() {
                                let var_type = match name_of(&e).as_str() {
                                    "Real" => VarType::Real,
                                    "Boolean" => VarType::Boolean,
                                    "String" => VarType::String,
                                    "Enumeration" => VarType::Enumeration,
                                    _ => VarType::Integer,
                                };
                                let own = if is_real {
                                    attribute(&e, "unit")?
                                } else {
                                    None
                                };
                                let unit = match own {
                                    Some(unit) => Some(unit),
                                    None => attribute(&e, "declaredType")?.and_then(|t| {
                                        type_units
                                            .iter()
                                            .find(|(n, _)| *n == t)
                                            .and_then(|(_, u)| u.clone())
                                    }),
                                };
                                description.variables.push(ScalarVariable {
                                    name,
                                    value_reference,
                                    causality,
                                    var_type,
                                    unit,
                                });
                            } else if let Some(type_name) = pending_type.take() {
                                type_units.push((type_name, attribute(&e, "unit")?));
                            }
                        }
                        _ => {}
                    }
                }
                Event::Eof => break,
                _ => {}
            }
        }
        if description.fmi_version.is_empty() {
            return Err("modelDescription.xml has no fmiModelDescription element".into());
        }
        Ok(description)
    }

    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// Names with `causality` and type `var_type`, in document order.
    pub fn names(&self, causality: &str, var_type: VarType) -> Vec<String> {
        self.variables
            .iter()
            .filter(|v| v.causality == causality && v.var_type == var_type)
            .map(|v| v.name.clone())
            .collect()
    }
}

fn name_of(e: &BytesStart<'_>) -> String {
    String::from_utf8_lossy(e.name().as_ref()).into_owned()
}

fn attribute(e: &BytesStart<'_>, key: &str) -> Result<Option<String>, String> {
    for attr in e.attributes() {
        let attr = attr.map_err(|err| format!("modelDescription.xml: {err}"))?;
        if attr.key.as_ref() == key.as_bytes() {
            let value = attr
                .unescape_value()
                .map_err(|err| format!("modelDescription.xml: {key}: {err}"))?;
            return Ok(Some(value.into_owned()));
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{1}" generationTool="T &amp; U">
  <CoSimulation modelIdentifier="M"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="3" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="mode" valueReference="7" causality="parameter" variability="fixed">
      <Enumeration declaredType="Mode" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="on" valueReference="3" causality="input"><Boolean start="true"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;

    #[test]
    fn variables_are_read_in_document_order_with_their_types() {
        let d = ModelDescription::parse(XML).unwrap();
        assert_eq!(d.fmi_version, "2.0");
        assert_eq!(d.guid, "{1}");
        assert_eq!(d.generation_tool, "T & U");
        assert_eq!(d.co_simulation_identifier, "M");
        let kinds: Vec<_> = d
            .variables
            .iter()
            .map(|v| (v.name.as_str(), v.value_reference, v.var_type))
            .collect();
        assert_eq!(
            kinds,
            [
                ("x", 3, VarType::Real),
                ("mode", 7, VarType::Enumeration),
                ("on", 3, VarType::Boolean)
            ]
        );
        assert_eq!(d.names("output", VarType::Real), ["x"]);
        assert_eq!(d.variable("on").unwrap().causality, "input");
    }

    #[test]
    fn a_variable_without_a_reference_is_an_error() {
        let xml = XML.replace(r#" valueReference="7""#, "");
        assert!(ModelDescription::parse(&xml)
            .unwrap_err()
            .contains("mode has no valueReference"));
    }
}
