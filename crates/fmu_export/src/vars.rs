//! The variable table: one row per FMI variable, the single source of the
//! modelDescription.xml and of value-reference lookups.

/// A variable's value (and its FMI type).
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// fmi2Real.
    Real(f64),
    /// fmi2Integer.
    Integer(i32),
    /// fmi2Boolean.
    Boolean(bool),
    /// fmi2String.
    String(String),
}

impl Value {
    /// The FMI type's element name in modelDescription.xml.
    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Real(_) => "Real",
            Value::Integer(_) => "Integer",
            Value::Boolean(_) => "Boolean",
            Value::String(_) => "String",
        }
    }

    fn start_attr(&self) -> String {
        match self {
            Value::Real(v) => format!("{v:?}"),
            Value::Integer(v) => v.to_string(),
            Value::Boolean(v) => v.to_string(),
            Value::String(v) => xml_escape(v),
        }
    }
}

/// FMI causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set before initialisation (or while running when tunable).
    Parameter,
    /// Set by the importer at every communication point.
    Input,
    /// Computed by the model.
    Output,
}

/// FMI variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Constant after initialisation.
    Fixed,
    /// A parameter that may change between steps.
    Tunable,
    /// Changes only at communication points (Integer, Boolean, String, sampled Real).
    Discrete,
    /// A Real that may change continuously.
    Continuous,
}

/// One variable.
#[derive(Debug, Clone)]
pub struct Var {
    /// Structured name, e.g. `proximity[1]` or `hunger.food_tonic`.
    pub name: String,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Start value (inputs and parameters) and the type.
    pub start: Value,
    /// Unit, declared in UnitDefinitions.
    pub unit: Option<&'static str>,
    /// Smallest allowed value (Real, Integer).
    pub min: Option<f64>,
    /// Largest allowed value.
    pub max: Option<f64>,
    /// One line for the importer's user.
    pub description: String,
}

impl Var {
    /// A parameter.
    pub fn parameter(name: &str, start: Value, description: &str) -> Self {
        Self {
            name: name.into(),
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            start,
            unit: None,
            min: None,
            max: None,
            description: description.into(),
        }
    }

    /// An input, continuous when Real.
    pub fn input(name: &str, start: Value, description: &str) -> Self {
        let variability = match start {
            Value::Real(_) => Variability::Continuous,
            _ => Variability::Discrete,
        };
        Self {
            causality: Causality::Input,
            variability,
            ..Self::parameter(name, start, description)
        }
    }

    /// An output (initial = calculated), continuous when Real.
    pub fn output(name: &str, start: Value, description: &str) -> Self {
        Self {
            causality: Causality::Output,
            ..Self::input(name, start, description)
        }
    }

    /// With a unit.
    pub fn unit(mut self, u: &'static str) -> Self {
        self.unit = Some(u);
        self
    }

    /// With a range.
    pub fn range(mut self, min: Option<f64>, max: Option<f64>) -> Self {
        self.min = min;
        self.max = max;
        self
    }

    /// Tunable (parameters only).
    pub fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// Is `v` within the declared range? (A NaN or infinite Real never is.)
    pub fn admits(&self, v: &Value) -> Result<(), String> {
        let x = match v {
            Value::Real(x) => *x,
            Value::Integer(i) => f64::from(*i),
            _ => return Ok(()),
        };
        if !x.is_finite() {
            return Err(format!("{} = {x} is not finite", self.name));
        }
        if self.min.is_some_and(|m| x < m) || self.max.is_some_and(|m| x > m) {
            return Err(format!(
                "{} = {x} is outside its declared range [{}, {}]",
                self.name,
                self.min.map_or("-inf".into(), |m| m.to_string()),
                self.max.map_or("inf".into(), |m| m.to_string())
            ));
        }
        Ok(())
    }
}

/// `&`, `<`, `>`, `"` and `'` escaped for an XML attribute.
pub fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// What modelDescription.xml says besides the variables.
#[derive(Debug, Clone)]
pub struct Header {
    /// modelIdentifier (the binary's and the .fmu's name).
    pub model_identifier: &'static str,
    /// modelName.
    pub model_name: &'static str,
    /// description.
    pub description: &'static str,
    /// DefaultExperiment stepSize, s.
    pub step_size: f64,
}

/// modelDescription.xml for a header and variables, with the given GUID.
pub fn model_description(h: &Header, vars: &[Var], guid: &str) -> String {
    let mut units: Vec<&str> = vars.iter().filter_map(|v| v.unit).collect();
    units.sort_unstable();
    units.dedup();
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{}\" guid=\"{}\" description=\"{}\" generationTool=\"operant-fmu {}\" variableNamingConvention=\"structured\" numberOfEventIndicators=\"0\">\n",
        h.model_name,
        guid,
        xml_escape(h.description),
        env!("CARGO_PKG_VERSION")
    ));
    x.push_str(&format!(
        "  <CoSimulation modelIdentifier=\"{}\" canHandleVariableCommunicationStepSize=\"true\" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" canNotUseMemoryManagementFunctions=\"true\" canBeInstantiatedOnlyOncePerProcess=\"false\" providesDirectionalDerivative=\"false\"/>\n",
        h.model_identifier
    ));
    if !units.is_empty() {
        x.push_str("  <UnitDefinitions>\n");
        for u in &units {
            x.push_str(&format!("    <Unit name=\"{u}\"/>\n"));
        }
        x.push_str("  </UnitDefinitions>\n");
    }
    x.push_str("  <LogCategories>\n");
    for (c, d) in crate::instance::CATEGORIES {
        x.push_str(&format!(
            "    <Category name=\"{c}\" description=\"{d}\"/>\n"
        ));
    }
    x.push_str("  </LogCategories>\n");
    x.push_str(&format!(
        "  <DefaultExperiment startTime=\"0\" stopTime=\"100\" stepSize=\"{:?}\"/>\n",
        h.step_size
    ));
    x.push_str("  <ModelVariables>\n");
    for (i, v) in vars.iter().enumerate() {
        let causality = match v.causality {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        };
        let variability = match v.variability {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        };
        x.push_str(&format!(
            "    <ScalarVariable name=\"{}\" valueReference=\"{i}\" causality=\"{causality}\" variability=\"{variability}\" description=\"{}\"{}>\n",
            xml_escape(&v.name),
            xml_escape(&v.description),
            if v.causality == Causality::Output {
                " initial=\"calculated\""
            } else {
                ""
            }
        ));
        let mut attrs = String::new();
        if v.causality != Causality::Output {
            attrs.push_str(&format!(" start=\"{}\"", v.start.start_attr()));
        }
        if let Some(u) = v.unit {
            attrs.push_str(&format!(" unit=\"{u}\""));
        }
        let num = |f: f64| match v.start {
            Value::Integer(_) => format!("{}", f as i64),
            _ => format!("{f:?}"),
        };
        if let Some(m) = v.min {
            attrs.push_str(&format!(" min=\"{}\"", num(m)));
        }
        if let Some(m) = v.max {
            attrs.push_str(&format!(" max=\"{}\"", num(m)));
        }
        x.push_str(&format!("      <{}{attrs}/>\n", v.start.type_name()));
        x.push_str("    </ScalarVariable>\n");
    }
    x.push_str("  </ModelVariables>\n");
    x.push_str("  <ModelStructure>\n");
    let outputs: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    for tag in ["Outputs", "InitialUnknowns"] {
        x.push_str(&format!("    <{tag}>\n"));
        for i in &outputs {
            x.push_str(&format!("      <Unknown index=\"{i}\"/>\n"));
        }
        x.push_str(&format!("    </{tag}>\n"));
    }
    x.push_str("  </ModelStructure>\n");
    x.push_str("</fmiModelDescription>\n");
    x
}

/// A GUID from the description's content (two 64-bit FNV-1a hashes), so that
/// any change to the variables changes it.
pub fn guid_of(text: &str) -> String {
    let fnv = |seed: u64| {
        text.bytes().fold(seed, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
    };
    let (a, b) = (fnv(0xcbf2_9ce4_8422_2325), fnv(0x8422_2325_cbf2_9ce4));
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}
