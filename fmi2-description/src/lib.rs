//! modelDescription.xml, the GUID, and `documentation/index.html`, all
//! generated from a model's variable table (`serde` + `quick-xml`).

use fmi2::logger::Category;
use fmi2::model::Model;
use fmi2::variables::{format_real, Access, Causality, Variable};
use serde::Serialize;
use sha2::{Digest, Sha256};
use std::path::Path;

/// Name of the tool written to `generationTool`.
pub const GENERATION_TOOL: &str = concat!("fmi2-rs ", env!("CARGO_PKG_VERSION"));

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct FmiModelDescription<'a> {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'a str,
    #[serde(rename = "@modelName")]
    model_name: &'a str,
    #[serde(rename = "@guid")]
    guid: &'a str,
    #[serde(rename = "@description")]
    description: &'a str,
    #[serde(rename = "@version")]
    version: &'a str,
    #[serde(rename = "@generationTool")]
    generation_tool: &'a str,
    #[serde(rename = "@variableNamingConvention")]
    variable_naming_convention: &'a str,
    #[serde(rename = "@numberOfEventIndicators")]
    number_of_event_indicators: u32,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation<'a>,
    #[serde(rename = "UnitDefinitions")]
    unit_definitions: UnitDefinitions<'a>,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories<'a>,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperimentXml,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables<'a>,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

#[derive(Serialize)]
struct CoSimulation<'a> {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'a str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    can_handle_variable_communication_step_size: bool,
    #[serde(rename = "@canInterpolateInputs")]
    can_interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously")]
    can_run_asynchronuously: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    can_be_instantiated_only_once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    can_not_use_memory_management_functions: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    provides_directional_derivative: bool,
}

#[derive(Serialize)]
struct UnitDefinitions<'a> {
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
struct LogCategories<'a> {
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
struct DefaultExperimentXml {
    #[serde(rename = "@startTime")]
    start_time: String,
    #[serde(rename = "@stopTime")]
    stop_time: String,
    #[serde(rename = "@stepSize")]
    step_size: String,
}

#[derive(Serialize)]
struct ModelVariables<'a> {
    #[serde(rename = "ScalarVariable")]
    variables: Vec<ScalarVariable<'a>>,
}

#[derive(Serialize)]
struct ScalarVariable<'a> {
    #[serde(rename = "@name")]
    name: &'a str,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description")]
    description: &'a str,
    #[serde(rename = "@causality")]
    causality: &'a str,
    #[serde(rename = "@variability")]
    variability: &'a str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<&'a str>,
    #[serde(rename = "$value")]
    kind: TypeXml<'a>,
}

#[derive(Serialize)]
enum TypeXml<'a> {
    Real {
        #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
        unit: Option<&'a str>,
        #[serde(rename = "@displayUnit", skip_serializing_if = "Option::is_none")]
        display_unit: Option<&'a str>,
        #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
        min: Option<String>,
        #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
        max: Option<String>,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<String>,
    },
    Integer {
        #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
        min: Option<String>,
        #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
        max: Option<String>,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<String>,
    },
    Boolean {
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<String>,
    },
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Outputs")]
    outputs: Unknowns,
    #[serde(rename = "InitialUnknowns")]
    initial_unknowns: Unknowns,
}

#[derive(Serialize)]
struct Unknowns {
    #[serde(rename = "Unknown")]
    unknowns: Vec<UnknownXml>,
}

#[derive(Serialize)]
struct UnknownXml {
    #[serde(rename = "@index")]
    index: usize,
}

fn scalar_variable<'a, M>(variable: &'a Variable<M>, defaults: &M) -> ScalarVariable<'a> {
    let start = variable.has_start().then(|| variable.value_text(defaults));
    let bound = |b: Option<f64>| b.map(format_real);
    let int_bound = |b: Option<f64>| b.map(|v| (v as i64).to_string());
    let kind = match variable.access {
        Access::Real { .. } => TypeXml::Real {
            unit: variable.unit,
            display_unit: variable.display_unit,
            min: bound(variable.min),
            max: bound(variable.max),
            start,
        },
        Access::Integer { .. } => TypeXml::Integer {
            min: int_bound(variable.min),
            max: int_bound(variable.max),
            start,
        },
        Access::Boolean { .. } => TypeXml::Boolean { start },
    };
    ScalarVariable {
        name: variable.name,
        value_reference: variable.value_reference,
        description: variable.description,
        causality: variable.causality.name(),
        variability: variable.variability.name(),
        initial: variable.initial().map(|i| i.name()),
        kind,
    }
}

fn render<M: Model>(guid: &str) -> String {
    let defaults = M::new();
    let variables = M::VARIABLES;
    // FMI indices are 1-based positions in ModelVariables.
    let indices = |keep: fn(&Variable<M>) -> bool| Unknowns {
        unknowns: variables
            .iter()
            .enumerate()
            .filter(|(_, v)| keep(v))
            .map(|(i, _)| UnknownXml { index: i + 1 })
            .collect(),
    };
    let experiment = M::DEFAULT_EXPERIMENT;
    let description = FmiModelDescription {
        fmi_version: "2.0",
        model_name: M::MODEL_IDENTIFIER,
        guid,
        description: M::DESCRIPTION,
        version: M::VERSION,
        generation_tool: GENERATION_TOOL,
        variable_naming_convention: "flat",
        number_of_event_indicators: 0,
        co_simulation: CoSimulation {
            model_identifier: M::MODEL_IDENTIFIER,
            needs_execution_tool: false,
            can_handle_variable_communication_step_size: true,
            can_interpolate_inputs: false,
            max_output_derivative_order: 0,
            can_run_asynchronuously: false,
            can_be_instantiated_only_once_per_process: false,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: false,
        },
        unit_definitions: UnitDefinitions {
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
        },
        log_categories: LogCategories {
            categories: Category::ALL
                .iter()
                .map(|c| CategoryXml {
                    name: c.name(),
                    description: c.description(),
                })
                .collect(),
        },
        default_experiment: DefaultExperimentXml {
            start_time: format_real(experiment.start_time),
            stop_time: format_real(experiment.stop_time),
            step_size: format_real(experiment.step_size),
        },
        model_variables: ModelVariables {
            variables: variables
                .iter()
                .map(|v| scalar_variable(v, &defaults))
                .collect(),
        },
        model_structure: ModelStructure {
            outputs: indices(|v| v.causality == Causality::Output),
            initial_unknowns: indices(|v| {
                matches!(
                    v.causality,
                    Causality::Output | Causality::CalculatedParameter
                )
            }),
        },
    };
    let mut body = String::new();
    let mut serializer = quick_xml::se::Serializer::new(&mut body);
    serializer.indent(' ', 2);
    description
        .serialize(serializer)
        .expect("a model description always serializes");
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n")
}

/// The GUID: a hash of everything in the description, so any change to the
/// interface (names, references, units, start values, texts) changes it.
pub fn guid<M: Model>() -> String {
    let digest = Sha256::digest(render::<M>("").as_bytes());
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

/// The complete modelDescription.xml.
pub fn model_description<M: Model>() -> String {
    render::<M>(&guid::<M>())
}

fn html_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `documentation/index.html`: the model's own text plus the variable table.
pub fn documentation_html<M: Model>() -> String {
    let defaults = M::new();
    let mut rows = String::new();
    for v in M::VARIABLES {
        let start = if v.has_start() {
            v.value_text(&defaults)
        } else {
            String::new()
        };
        let unit = match (v.unit, v.display_unit) {
            (Some(u), Some(d)) => format!("{u} (shown in {d})"),
            (Some(u), None) => u.to_string(),
            _ => String::new(),
        };
        let range = match (v.min, v.max) {
            (Some(a), Some(b)) => format!("[{}, {}]", format_real(a), format_real(b)),
            (Some(a), None) => format!("&ge; {}", format_real(a)),
            (None, Some(b)) => format!("&le; {}", format_real(b)),
            (None, None) => String::new(),
        };
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            html_escape(v.name),
            v.value_reference,
            v.causality.name(),
            v.var_type().name(),
            html_escape(&unit),
            start,
            range,
            html_escape(v.description),
        ));
    }
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{id}</title>\n\
<style>body{{font-family:sans-serif;max-width:70em;margin:2em auto;line-height:1.4}}\
table{{border-collapse:collapse}}td,th{{border:1px solid #bbb;padding:.2em .5em;vertical-align:top}}\
th{{background:#eee}}code{{white-space:nowrap}}</style>\n</head>\n<body>\n<h1>{id}</h1>\n\
<p>{desc}</p>\n<p>FMI 2.0 co-simulation FMU, GUID <code>{guid}</code>, version {version}.</p>\n{doc}\n\
<h2>Variables</h2>\n<table>\n<tr><th>name</th><th>value reference</th><th>causality</th><th>type</th>\
<th>unit</th><th>default</th><th>range</th><th>description</th></tr>\n{rows}</table>\n\
<h2>Log categories</h2>\n<ul>\n{cats}</ul>\n</body>\n</html>\n",
        id = M::MODEL_IDENTIFIER,
        desc = html_escape(M::DESCRIPTION),
        guid = guid::<M>(),
        version = M::VERSION,
        doc = M::DOCUMENTATION_HTML,
        rows = rows,
        cats = Category::ALL
            .iter()
            .map(|c| format!("<li><code>{}</code>: {}</li>\n", c.name(), c.description()))
            .collect::<String>(),
    )
}

/// Compare the checked-in `<dir>/<id>.xml` and `<dir>/<id>.html` with the
/// generator; with `UPDATE_MODEL_DESCRIPTION=1` rewrite them instead.
/// Returns a description of the drift, if any.
pub fn check_generated_files<M: Model>(dir: &Path) -> Result<(), String> {
    let files = [
        (
            format!("{}.xml", M::MODEL_IDENTIFIER),
            model_description::<M>(),
        ),
        (
            format!("{}.html", M::MODEL_IDENTIFIER),
            documentation_html::<M>(),
        ),
    ];
    let update = std::env::var("UPDATE_MODEL_DESCRIPTION").is_ok_and(|v| v == "1");
    for (name, generated) in files {
        let path = dir.join(&name);
        if update {
            std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
            std::fs::write(&path, generated).map_err(|e| format!("{}: {e}", path.display()))?;
            continue;
        }
        let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
        if checked_in != generated {
            return Err(format!(
                "{} differs from the generator; regenerate with \
                 `UPDATE_MODEL_DESCRIPTION=1 cargo test` and review the diff",
                path.display()
            ));
        }
    }
    if !update && M::GUID != guid::<M>() {
        return Err(format!(
            "{} embeds the GUID {} but its table hashes to {}: rebuild (its build.rs reads \
             the checked-in XML)",
            M::MODEL_IDENTIFIER,
            M::GUID,
            guid::<M>()
        ));
    }
    Ok(())
}

/// Consistency checks of a variable table that the type system cannot make:
/// unique names and value references, units declared in `UNITS`, start
/// values finite and inside their range. Each model crate runs this in a test.
pub fn check_table<M: Model>() -> Result<(), String> {
    let defaults = M::new();
    let mut problems = Vec::new();
    let variables = M::VARIABLES;
    for (i, v) in variables.iter().enumerate() {
        for w in &variables[..i] {
            if w.name == v.name {
                problems.push(format!("duplicate name {}", v.name));
            }
            if w.value_reference == v.value_reference && w.var_type() == v.var_type() {
                problems.push(format!(
                    "{} and {} share {} value reference {}",
                    w.name,
                    v.name,
                    v.var_type().name(),
                    v.value_reference
                ));
            }
        }
        if v.value_reference as usize >= u16::MAX as usize {
            problems.push(format!("{}: value reference too large", v.name));
        }
        if v.description.is_empty() {
            problems.push(format!("{}: no description", v.name));
        }
        if let Some(unit) = v.unit {
            match M::UNITS.iter().find(|u| u.name == unit) {
                None => problems.push(format!("{}: unit {unit} is not in UNITS", v.name)),
                Some(u) => {
                    if let Some(d) = v.display_unit {
                        if !u.display_units.iter().any(|x| x.name == d) {
                            problems.push(format!(
                                "{}: display unit {d} is not defined for {unit}",
                                v.name
                            ));
                        }
                    }
                }
            }
        } else if v.display_unit.is_some() {
            problems.push(format!("{}: display unit without unit", v.name));
        }
        if v.var_type() == fmi2::variables::VarType::Real && v.unit.is_none() {
            problems.push(format!("{}: Real variable without unit", v.name));
        }
        if v.has_start() {
            let value = match v.access {
                Access::Real { get, .. } => get(&defaults),
                Access::Integer { get, .. } => get(&defaults) as f64,
                Access::Boolean { .. } => 0.0,
            };
            let lo = v.min.unwrap_or(f64::NEG_INFINITY);
            let hi = v.max.unwrap_or(f64::INFINITY);
            if !value.is_finite() || !(lo..=hi).contains(&value) {
                problems.push(format!(
                    "{}: start value {value} outside [{lo}, {hi}]",
                    v.name
                ));
            }
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems.join("\n"))
    }
}
