//! Reader and checker of an FMI 2.0 `modelDescription.xml`.
//!
//! This file is not part of the library's module tree: `build.rs` and `xtask` both
//! include it with `#[path]`, so that the build (which generates the Rust tables) and the
//! packager (which writes the documentation) read the XML through one piece of code.
//! Every check names the offending variable, so a bad description fails the build with a
//! message a person can act on.

#![allow(dead_code)]

use serde::Deserialize;

#[derive(Debug, Deserialize)]
pub struct ModelDescription {
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    #[serde(rename = "@modelName")]
    pub model_name: String,
    #[serde(rename = "@guid")]
    pub guid: String,
    #[serde(rename = "@description", default)]
    pub description: String,
    #[serde(rename = "@version", default)]
    pub version: String,
    #[serde(rename = "CoSimulation")]
    pub co_simulation: Option<Interface>,
    #[serde(rename = "ModelExchange")]
    pub model_exchange: Option<Interface>,
    #[serde(rename = "UnitDefinitions")]
    pub unit_definitions: Option<UnitDefinitions>,
    #[serde(rename = "TypeDefinitions")]
    pub type_definitions: Option<TypeDefinitions>,
    #[serde(rename = "LogCategories")]
    pub log_categories: Option<LogCategories>,
    #[serde(rename = "DefaultExperiment")]
    pub default_experiment: Option<DefaultExperiment>,
    #[serde(rename = "ModelVariables")]
    pub model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    pub model_structure: ModelStructure,
}

#[derive(Debug, Deserialize)]
pub struct Interface {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    #[serde(rename = "@canGetAndSetFMUstate", default)]
    pub can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUstate", default)]
    pub can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivative", default)]
    pub provides_directional_derivative: bool,
}

#[derive(Debug, Deserialize, Default)]
pub struct UnitDefinitions {
    #[serde(rename = "Unit", default)]
    pub units: Vec<Unit>,
}

#[derive(Debug, Deserialize)]
pub struct Unit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "DisplayUnit", default)]
    pub display_units: Vec<DisplayUnit>,
}

#[derive(Debug, Deserialize)]
pub struct DisplayUnit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@factor", default = "one")]
    pub factor: f64,
    #[serde(rename = "@offset", default)]
    pub offset: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Deserialize, Default)]
pub struct TypeDefinitions {
    #[serde(rename = "SimpleType", default)]
    pub simple_types: Vec<SimpleType>,
}

#[derive(Debug, Deserialize)]
pub struct SimpleType {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "Real")]
    pub real: Option<TypeAttributes>,
    #[serde(rename = "Integer")]
    pub integer: Option<TypeAttributes>,
    #[serde(rename = "Enumeration")]
    pub enumeration: Option<EnumerationType>,
}

#[derive(Debug, Deserialize, Default, Clone)]
pub struct TypeAttributes {
    #[serde(rename = "@quantity")]
    pub quantity: Option<String>,
    #[serde(rename = "@unit")]
    pub unit: Option<String>,
    #[serde(rename = "@displayUnit")]
    pub display_unit: Option<String>,
    #[serde(rename = "@min")]
    pub min: Option<f64>,
    #[serde(rename = "@max")]
    pub max: Option<f64>,
}

#[derive(Debug, Deserialize)]
pub struct EnumerationType {
    #[serde(rename = "Item", default)]
    pub items: Vec<EnumItem>,
}

#[derive(Debug, Deserialize)]
pub struct EnumItem {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@value")]
    pub value: i32,
    #[serde(rename = "@description", default)]
    pub description: String,
}

#[derive(Debug, Deserialize, Default)]
pub struct LogCategories {
    #[serde(rename = "Category", default)]
    pub categories: Vec<Category>,
}

#[derive(Debug, Deserialize)]
pub struct Category {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@description", default)]
    pub description: String,
}

#[derive(Debug, Deserialize)]
pub struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    pub start_time: Option<f64>,
    #[serde(rename = "@stopTime")]
    pub stop_time: Option<f64>,
    #[serde(rename = "@tolerance")]
    pub tolerance: Option<f64>,
    #[serde(rename = "@stepSize")]
    pub step_size: Option<f64>,
}

#[derive(Debug, Deserialize)]
pub struct ModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    pub variables: Vec<ScalarVariable>,
}

#[derive(Debug, Deserialize)]
pub struct ScalarVariable {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    #[serde(rename = "@description", default)]
    pub description: String,
    #[serde(rename = "@causality", default = "local")]
    pub causality: String,
    #[serde(rename = "@variability", default = "continuous")]
    pub variability: String,
    #[serde(rename = "@initial")]
    pub initial: Option<String>,
    #[serde(rename = "Real")]
    pub real: Option<VariableAttributes>,
    #[serde(rename = "Integer")]
    pub integer: Option<VariableAttributes>,
    #[serde(rename = "Boolean")]
    pub boolean: Option<VariableAttributes>,
    #[serde(rename = "String")]
    pub string: Option<VariableAttributes>,
    #[serde(rename = "Enumeration")]
    pub enumeration: Option<VariableAttributes>,
}

fn local() -> String {
    "local".into()
}
fn continuous() -> String {
    "continuous".into()
}

#[derive(Debug, Deserialize, Default, Clone)]
pub struct VariableAttributes {
    #[serde(rename = "@declaredType")]
    pub declared_type: Option<String>,
    #[serde(rename = "@start")]
    pub start: Option<String>,
    #[serde(rename = "@unit")]
    pub unit: Option<String>,
    #[serde(rename = "@displayUnit")]
    pub display_unit: Option<String>,
    #[serde(rename = "@min")]
    pub min: Option<f64>,
    #[serde(rename = "@max")]
    pub max: Option<f64>,
    #[serde(rename = "@nominal")]
    pub nominal: Option<f64>,
    #[serde(rename = "@derivative")]
    pub derivative: Option<usize>,
}

#[derive(Debug, Deserialize, Default)]
pub struct ModelStructure {
    #[serde(rename = "Outputs")]
    pub outputs: Option<Unknowns>,
    #[serde(rename = "Derivatives")]
    pub derivatives: Option<Unknowns>,
    #[serde(rename = "InitialUnknowns")]
    pub initial_unknowns: Option<Unknowns>,
}

#[derive(Debug, Deserialize, Default)]
pub struct Unknowns {
    #[serde(rename = "Unknown", default)]
    pub unknowns: Vec<Unknown>,
}

#[derive(Debug, Deserialize)]
pub struct Unknown {
    #[serde(rename = "@index")]
    pub index: usize,
    #[serde(rename = "@dependencies")]
    pub dependencies: Option<String>,
}

/// The base type of a variable, as the generated tables name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

impl BaseType {
    pub fn name(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
            BaseType::Enumeration => "Enumeration",
        }
    }
}

/// One variable with its declared type resolved: what the generated tables and the
/// documentation need.
#[derive(Debug, Clone)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub description: String,
    pub causality: String,
    pub variability: String,
    pub initial: String,
    pub base_type: BaseType,
    pub start: Option<f64>,
    pub unit: Option<String>,
    pub display_unit: Option<String>,
    pub quantity: Option<String>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub nominal: Option<f64>,
    pub derivative: Option<usize>,
    /// Enumeration items `(name, value)` when `base_type` is `Enumeration`.
    pub items: Vec<(String, i32)>,
}

/// A checked model description.
#[derive(Debug)]
pub struct Checked {
    pub raw: ModelDescription,
    pub model_identifier: String,
    pub variables: Vec<Variable>,
}

/// The FMI 2.0 default of `initial` for a causality/variability pair (FMI 2.0 Table 2.4.7).
fn default_initial(causality: &str, variability: &str) -> &'static str {
    match (causality, variability) {
        (_, "constant") => "exact",
        ("parameter", _) => "exact",
        ("calculatedParameter", _) => "calculated",
        ("input", _) => "",
        ("independent", _) => "",
        ("output", _) | ("local", _) => "calculated",
        _ => "",
    }
}

fn parse_start(base: BaseType, s: &str, name: &str) -> Result<f64, String> {
    match base {
        BaseType::Boolean => match s.trim() {
            "true" | "1" => Ok(1.0),
            "false" | "0" => Ok(0.0),
            other => Err(format!("variable '{name}': Boolean start '{other}' is not true/false")),
        },
        BaseType::String => Ok(f64::NAN),
        _ => s.trim().parse::<f64>().map_err(|_| format!("variable '{name}': start '{s}' is not a number")),
    }
}

/// Parse and check one model description. The error names the variable at fault.
pub fn parse(xml: &str) -> Result<Checked, String> {
    let raw: ModelDescription = quick_xml::de::from_str(xml).map_err(|e| format!("malformed modelDescription: {e}"))?;
    if raw.fmi_version != "2.0" {
        return Err(format!("fmiVersion is '{}', expected '2.0'", raw.fmi_version));
    }
    if raw.guid.trim().is_empty() {
        return Err("the guid attribute is empty".into());
    }
    let model_identifier = match (&raw.co_simulation, &raw.model_exchange) {
        (Some(cs), Some(me)) if cs.model_identifier != me.model_identifier => {
            return Err(format!(
                "CoSimulation modelIdentifier '{}' differs from ModelExchange's '{}'",
                cs.model_identifier, me.model_identifier
            ))
        }
        (Some(cs), _) => cs.model_identifier.clone(),
        (None, Some(me)) => me.model_identifier.clone(),
        (None, None) => return Err("neither <CoSimulation> nor <ModelExchange> is declared".into()),
    };
    let empty_types = TypeDefinitions::default();
    let types = raw.type_definitions.as_ref().unwrap_or(&empty_types);
    let units: Vec<&str> =
        raw.unit_definitions.as_ref().map(|u| u.units.iter().map(|u| u.name.as_str()).collect()).unwrap_or_default();

    let mut variables = Vec::new();
    let mut seen_vr: Vec<(BaseType, u32, &str)> = Vec::new();
    let mut seen_names: Vec<&str> = Vec::new();
    for sv in &raw.model_variables.variables {
        let name = sv.name.as_str();
        if seen_names.contains(&name) {
            return Err(format!("variable '{name}' is declared twice"));
        }
        seen_names.push(name);
        let typed: Vec<(BaseType, &VariableAttributes)> = [
            (BaseType::Real, &sv.real),
            (BaseType::Integer, &sv.integer),
            (BaseType::Boolean, &sv.boolean),
            (BaseType::String, &sv.string),
            (BaseType::Enumeration, &sv.enumeration),
        ]
        .into_iter()
        .filter_map(|(b, a)| a.as_ref().map(|a| (b, a)))
        .collect();
        let (base_type, attrs) = match typed.as_slice() {
            [one] => *one,
            [] => {
                return Err(format!(
                    "variable '{name}' has an unknown type: it needs exactly one of Real, Integer, Boolean, String, Enumeration"
                ))
            }
            _ => return Err(format!("variable '{name}' declares more than one type element")),
        };
        if let Some(&(_, _, other)) = seen_vr.iter().find(|(b, vr, _)| *b == base_type && *vr == sv.value_reference) {
            return Err(format!(
                "variable '{name}' has valueReference {} which '{other}' already uses",
                sv.value_reference
            ));
        }
        seen_vr.push((base_type, sv.value_reference, name));

        const CAUSALITIES: [&str; 6] = ["parameter", "calculatedParameter", "input", "output", "local", "independent"];
        const VARIABILITIES: [&str; 5] = ["constant", "fixed", "tunable", "discrete", "continuous"];
        if !CAUSALITIES.contains(&sv.causality.as_str()) {
            return Err(format!("variable '{name}' has unknown causality '{}'", sv.causality));
        }
        if !VARIABILITIES.contains(&sv.variability.as_str()) {
            return Err(format!("variable '{name}' has unknown variability '{}'", sv.variability));
        }
        if sv.variability == "continuous" && base_type != BaseType::Real {
            return Err(format!("variable '{name}' is continuous but not Real"));
        }
        let initial = sv.initial.clone().unwrap_or_else(|| default_initial(&sv.causality, &sv.variability).to_string());
        if !["", "exact", "approx", "calculated"].contains(&initial.as_str()) {
            return Err(format!("variable '{name}' has unknown initial '{initial}'"));
        }

        // Resolve the declared type.
        let mut declared = TypeAttributes::default();
        let mut items = Vec::new();
        if let Some(dt) = &attrs.declared_type {
            let st = types.simple_types.iter().find(|t| &t.name == dt).ok_or_else(|| {
                format!(
                    "variable '{name}' has declaredType '{dt}', which TypeDefinitions does not define (unknown type)"
                )
            })?;
            let matches = match base_type {
                BaseType::Real => st.real.clone(),
                BaseType::Integer => st.integer.clone(),
                BaseType::Enumeration => st.enumeration.as_ref().map(|e| {
                    items = e.items.iter().map(|i| (i.name.clone(), i.value)).collect();
                    TypeAttributes::default()
                }),
                _ => None,
            };
            declared = matches.ok_or_else(|| {
                format!("variable '{name}' is {} but its declaredType '{dt}' is not", base_type.name())
            })?;
        } else if base_type == BaseType::Enumeration {
            return Err(format!("variable '{name}' is an Enumeration without declaredType"));
        }
        let unit = attrs.unit.clone().or(declared.unit.clone());
        if let Some(u) = &unit {
            if !units.contains(&u.as_str()) {
                return Err(format!("variable '{name}' has unit '{u}', which UnitDefinitions does not define"));
            }
        }

        let needs_start = sv.causality == "input"
            || sv.causality == "parameter"
            || sv.variability == "constant"
            || initial == "exact"
            || initial == "approx";
        let start = match &attrs.start {
            Some(s) => Some(parse_start(base_type, s, name)?),
            None if needs_start => {
                return Err(format!(
                    "variable '{name}' (causality {}, initial '{}') needs a start value",
                    sv.causality, initial
                ))
            }
            None => None,
        };
        if initial == "calculated" && start.is_some() {
            return Err(format!("variable '{name}' has initial 'calculated' and must not have a start value"));
        }
        let min = attrs.min.or(declared.min);
        let max = attrs.max.or(declared.max);
        if let (Some(s), Some(lo)) = (start, min) {
            if s < lo {
                return Err(format!("variable '{name}': start {s} is below min {lo}"));
            }
        }
        if let (Some(s), Some(hi)) = (start, max) {
            if s > hi {
                return Err(format!("variable '{name}': start {s} is above max {hi}"));
            }
        }
        if base_type == BaseType::Enumeration {
            if let Some(s) = start {
                if !items.iter().any(|(_, v)| *v as f64 == s) {
                    return Err(format!("variable '{name}': start {s} is not an item of its enumeration"));
                }
            }
        }
        variables.push(Variable {
            name: sv.name.clone(),
            value_reference: sv.value_reference,
            description: sv.description.clone(),
            causality: sv.causality.clone(),
            variability: sv.variability.clone(),
            initial,
            base_type,
            start,
            unit,
            display_unit: attrs.display_unit.clone().or(declared.display_unit.clone()),
            quantity: declared.quantity.clone(),
            min,
            max,
            nominal: attrs.nominal,
            derivative: attrs.derivative,
            items,
        });
    }

    // ModelStructure: every output is listed, and only outputs are.
    let outputs: Vec<usize> =
        raw.model_structure.outputs.as_ref().map(|o| o.unknowns.iter().map(|u| u.index).collect()).unwrap_or_default();
    for &i in &outputs {
        let v = variables.get(i.wrapping_sub(1)).ok_or_else(|| {
            format!("ModelStructure/Outputs lists index {i}, but there are only {} variables", variables.len())
        })?;
        if v.causality != "output" {
            return Err(format!("ModelStructure/Outputs lists '{}', which is not an output", v.name));
        }
    }
    for (i, v) in variables.iter().enumerate() {
        if v.causality == "output" && !outputs.contains(&(i + 1)) {
            return Err(format!("output '{}' (index {}) is missing from ModelStructure/Outputs", v.name, i + 1));
        }
        if let Some(d) = v.derivative {
            if d == 0 || d > variables.len() {
                return Err(format!("variable '{}' is the derivative of index {d}, which does not exist", v.name));
            }
        }
    }
    // Derivatives: exactly the variables with a `derivative` attribute, each the
    // derivative of a continuous Real state.
    let derivatives: Vec<usize> = raw
        .model_structure
        .derivatives
        .as_ref()
        .map(|d| d.unknowns.iter().map(|u| u.index).collect())
        .unwrap_or_default();
    for &i in &derivatives {
        let v = variables.get(i.wrapping_sub(1)).ok_or_else(|| {
            format!("ModelStructure/Derivatives lists index {i}, but there are only {} variables", variables.len())
        })?;
        if v.derivative.is_none() {
            return Err(format!("ModelStructure/Derivatives lists '{}', which has no derivative attribute", v.name));
        }
    }
    for (i, v) in variables.iter().enumerate() {
        if let Some(d) = v.derivative {
            if !derivatives.contains(&(i + 1)) {
                return Err(format!(
                    "'{}' is a state derivative (derivative=\"{d}\") missing from ModelStructure/Derivatives",
                    v.name
                ));
            }
            let state = &variables[d - 1];
            if state.base_type != BaseType::Real || state.variability != "continuous" {
                return Err(format!(
                    "'{}' is the derivative of '{}', which is not a continuous Real",
                    v.name, state.name
                ));
            }
        }
    }
    for list in [&raw.model_structure.derivatives, &raw.model_structure.initial_unknowns] {
        for u in list.iter().flat_map(|l| l.unknowns.iter()) {
            if u.index == 0 || u.index > variables.len() {
                return Err(format!("ModelStructure lists index {}, which does not exist", u.index));
            }
        }
    }
    Ok(Checked { raw, model_identifier, variables })
}

/// The identifier of a variable as a Rust constant: `l_f` becomes `L_F`, and the state
/// derivative `der(v_x)` becomes `DER_V_X`.
pub fn const_name(name: &str) -> String {
    if let Some(inner) = name.strip_prefix("der(").and_then(|n| n.strip_suffix(')')) {
        return format!("DER_{}", const_name(inner));
    }
    name.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_uppercase() } else { '_' }).collect()
}

/// Upper-case names must stay distinct, or the generated constants would clash.
pub fn check_const_names(vars: &[Variable]) -> Result<(), String> {
    for (i, a) in vars.iter().enumerate() {
        for b in &vars[..i] {
            if const_name(&a.name) == const_name(&b.name) {
                return Err(format!(
                    "variables '{}' and '{}' map to the same Rust constant {}",
                    b.name,
                    a.name,
                    const_name(&a.name)
                ));
            }
        }
    }
    Ok(())
}
