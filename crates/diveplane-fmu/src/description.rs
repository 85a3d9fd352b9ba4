//! `modelDescription.xml` (FMI 2.0, co-simulation) of the two FMUs: their variables (the
//! plant's state of Eq. 5-6, its applied camber, the foils' loads of Eq. 3-4 and the
//! disturbance of Eq. 2; the controller's measured state and camber command of Eq. 13 or
//! Eq. 56), their units and model structure, and the scenario's duration as the default
//! experiment.

use crate::resources::Role;
use crate::{controller, plant, Model};

/// One scalar variable (all are Reals).
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Name.
    pub name: &'static str,
    /// Value reference.
    pub vr: u32,
    /// `input` or `output`.
    pub causality: &'static str,
    /// `continuous` or `discrete`.
    pub variability: &'static str,
    /// Unit (a name of the unit definitions).
    pub unit: &'static str,
    /// Description.
    pub description: &'static str,
    /// Start value (inputs only).
    pub start: Option<f64>,
}

const UNITS: [(&str, &str); 7] = [
    ("1", ""),
    ("m", "m=\"1\""),
    ("m/s", "m=\"1\" s=\"-1\""),
    ("rad", "rad=\"1\""),
    ("rad/s", "rad=\"1\" s=\"-1\""),
    ("N", "kg=\"1\" m=\"1\" s=\"-2\""),
    ("N.m", "kg=\"1\" m=\"2\" s=\"-2\""),
];

/// The variables of `model`, in `modelDescription.xml`'s order.
pub fn variables(model: &Model) -> Vec<Variable> {
    let v = |name, vr, causality, variability, unit, description, start| Variable {
        name,
        vr,
        causality,
        variability,
        unit,
        description,
        start,
    };
    match model {
        Model::Plant(p) => {
            use plant::vr::*;
            let out = |name, vr, unit, description| v(name, vr, "output", "continuous", unit, description, None);
            vec![
                v(
                    "camber_cmd",
                    CAMBER_CMD,
                    "input",
                    "continuous",
                    "m",
                    "Camber command delta_c (before the actuator)",
                    Some(p.start(CAMBER_CMD)),
                ),
                v(
                    "st1",
                    ST1,
                    "input",
                    "continuous",
                    "1",
                    "Foil 1 Strouhal number request, latched at each flap-cycle boundary",
                    Some(p.start(ST1)),
                ),
                v(
                    "st2",
                    ST2,
                    "input",
                    "continuous",
                    "1",
                    "Foil 2 Strouhal number request, latched at each flap-cycle boundary",
                    Some(p.start(ST2)),
                ),
                out("z", Z, "m", "Depth z, positive down"),
                out("w", W, "m/s", "Heave velocity w, positive down"),
                out("q", Q, "rad/s", "Pitch rate q, positive nose up"),
                out("theta", THETA, "rad", "Pitch angle theta"),
                out("delta", DELTA, "m", "Applied camber delta (after limit, rate limit and servo lag)"),
                out("f_d", F_D, "N", "Disturbance heave force f_d (flow excitation included)"),
                out("m_d", M_D, "N.m", "Disturbance pitch moment m_d (flow excitation included)"),
                out("zdot_f", ZDOT_F, "m/s", "Vertical fluid velocity z'_f"),
                out("f_p", F_P, "N", "Foils' normal force f_p"),
                out("m_p", M_P, "N.m", "Foils' pitch moment m_p"),
                out("st1_applied", ST1_APPLIED, "1", "Foil 1 Strouhal number of the current flap cycle"),
                out("st2_applied", ST2_APPLIED, "1", "Foil 2 Strouhal number of the current flap cycle"),
                out("f_p_mean", F_P_MEAN, "N", "Foils' normal force averaged over the current flap cycle"),
                out("m_p_mean", M_P_MEAN, "N.m", "Foils' pitch moment averaged over the current flap cycle"),
            ]
        }
        Model::Controller(c) => {
            use controller::vr::*;
            let inp =
                |name, vr, unit, description| v(name, vr, "input", "continuous", unit, description, Some(c.start(vr)));
            let out = |name, vr, unit, description| v(name, vr, "output", "discrete", unit, description, None);
            vec![
                inp("z", Z, "m", "Measured depth z"),
                inp("w", W, "m/s", "Measured heave velocity w"),
                inp("q", Q, "rad/s", "Measured pitch rate q"),
                inp("theta", THETA, "rad", "Measured pitch angle theta"),
                inp("delta", DELTA, "m", "Camber applied over the last period"),
                inp("f_p", F_P, "N", "Foils' normal force f_p"),
                inp("m_p", M_P, "N.m", "Foils' pitch moment m_p"),
                inp("f_p_mean", F_P_MEAN, "N", "Foils' normal force averaged over the flap cycle"),
                inp("m_p_mean", M_P_MEAN, "N.m", "Foils' pitch moment averaged over the flap cycle"),
                out(
                    "camber_cmd",
                    CAMBER_CMD,
                    "m",
                    "Camber command delta_c, computed at the step's start and held over it",
                ),
                out("y_r", Y_R, "m", "Reference depth y_r at the last tick"),
                out("fault", FAULT, "1", "0, or the vehicle computer's fault code (the command is then held)"),
            ]
        }
    }
}

/// `text` escaped for an XML attribute.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// A number as XML writes it (shortest round-trip form, with an exponent when needed).
fn number(v: f64) -> String {
    format!("{v:?}")
}

/// The `modelDescription.xml` of the FMU of `role` whose model is `model`, for the scenario
/// named `name` (`description`), with GUID `guid`; `step_s` is the default communication step.
pub fn model_description(role: Role, model: &Model, name: &str, description: &str, guid: &str, step_s: f64) -> String {
    let vars = variables(model);
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{}\" guid=\"{guid}\" description=\"{}\" \
         generationTool=\"diveplane {}\" variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">\n",
        escape(&format!("{}_{name}", role.model_identifier())),
        escape(description),
        env!("CARGO_PKG_VERSION"),
    ));
    x.push_str(&format!(
        "  <CoSimulation modelIdentifier=\"{}\" canHandleVariableCommunicationStepSize=\"{}\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" \
         canGetAndSetFMUstate=\"false\" canSerializeFMUstate=\"false\" providesDirectionalDerivative=\"false\"/>\n",
        role.model_identifier(),
        role == Role::Plant,
    ));
    x.push_str("  <UnitDefinitions>\n");
    for (unit, base) in UNITS {
        if base.is_empty() {
            x.push_str(&format!("    <Unit name=\"{unit}\"/>\n"));
        } else {
            x.push_str(&format!("    <Unit name=\"{unit}\">\n      <BaseUnit {base}/>\n    </Unit>\n"));
        }
    }
    x.push_str("  </UnitDefinitions>\n");
    x.push_str(&format!(
        "  <DefaultExperiment startTime=\"0.0\" stopTime=\"{}\" stepSize=\"{}\"/>\n",
        number(model.stop_time()),
        number(step_s)
    ));
    x.push_str("  <ModelVariables>\n");
    for v in &vars {
        let start = v.start.map(|s| format!(" start=\"{}\"", number(s))).unwrap_or_default();
        x.push_str(&format!(
            "    <ScalarVariable name=\"{}\" valueReference=\"{}\" causality=\"{}\" variability=\"{}\" description=\"{}\">\n      <Real unit=\"{}\"{start}/>\n    </ScalarVariable>\n",
            v.name,
            v.vr,
            v.causality,
            v.variability,
            escape(v.description),
            v.unit,
        ));
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    // Every output but the plant's applied camber is a state, a function of the state and
    // time, or (the law's command) computed at the step's start and held: none depends on an
    // input set at the same communication point, so `dependencies=""` says so, and a master
    // sees no algebraic loop. An instantaneous actuator passes the command straight to
    // `delta`, so it keeps the default (it may depend on every input).
    let outputs: Vec<(usize, &str)> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == "output")
        .map(|(i, v)| (i + 1, if v.name == "delta" { "" } else { " dependencies=\"\"" }))
        .collect();
    for (i, dependencies) in &outputs {
        x.push_str(&format!("      <Unknown index=\"{i}\"{dependencies}/>\n"));
    }
    x.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for (i, dependencies) in &outputs {
        x.push_str(&format!("      <Unknown index=\"{i}\"{dependencies}/>\n"));
    }
    x.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    x
}
