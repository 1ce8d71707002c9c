//! The `modelDescription.xml` of an FMU (FMI 2.0 §2.2): written from the slave's variable list,
//! the one the C API serves, so that a value reference is a variable's position in that list.
//!
//! Every variable is a Real: the inputs continuous (their start values given, §2.2.7), the
//! outputs continuous and `initial="calculated"`, the parameters fixed and `exact`; time is the
//! independent variable, after them. `ModelStructure` lists every output under `Outputs` and
//! `InitialUnknowns` (no dependencies stated: each may depend on every input).

use crate::variables::{Causality, UNITS, Variable};
use std::fmt::Write;

/// What the description states besides the variables.
pub struct Header<'a> {
    /// The model's name (`dualarm plant, paper`).
    pub model_name: &'a str,
    /// The binary's name, without `.so`.
    pub model_identifier: &'a str,
    /// One line.
    pub description: &'a str,
    /// The package's version.
    pub version: &'a str,
    /// The control period: the default step (s).
    pub step_size: f64,
    /// The scenario's duration (s), the default experiment's stop time.
    pub stop_time: f64,
}

/// XML's five escapes, for attribute values.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// A float in the shortest text that reads back as the same bits.
fn number(x: f64) -> String {
    format!("{x:?}")
}

/// The description with `guid` (see [`guid`]).
pub fn model_description(header: &Header<'_>, variables: &[Variable], guid: &str) -> String {
    let mut x = String::new();
    let h = header;
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{guid}" description="{}" generationTool="dualarm {}" version="{}" variableNamingConvention="structured" numberOfEventIndicators="0">"#,
        escape(h.model_name),
        escape(h.description),
        escape(h.version),
        escape(h.version),
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#,
        escape(h.model_identifier)
    );
    x.push_str("  <UnitDefinitions>\n");
    for (name, [kg, m, s, rad]) in UNITS {
        let mut base = String::new();
        for (unit, e) in [("kg", kg), ("m", m), ("s", s), ("rad", rad)] {
            if *e != 0 {
                let _ = write!(base, r#" {unit}="{e}""#);
            }
        }
        let _ = writeln!(
            x,
            r#"    <Unit name="{}"><BaseUnit{base}/></Unit>"#,
            escape(name)
        );
    }
    x.push_str("  </UnitDefinitions>\n");
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0.0" stopTime="{}" stepSize="{}"/>"#,
        number(h.stop_time),
        number(h.step_size)
    );
    x.push_str("  <ModelVariables>\n");
    for (vr, v) in variables.iter().enumerate() {
        let (causality, variability, initial) = match v.causality {
            Causality::Input => ("input", "continuous", ""),
            Causality::Output => ("output", "continuous", r#" initial="calculated""#),
            Causality::Parameter => ("parameter", "fixed", r#" initial="exact""#),
        };
        let mut real = format!(r#"unit="{}""#, escape(v.unit));
        if v.causality != Causality::Output {
            let _ = write!(real, r#" start="{}""#, number(v.start));
        }
        if let Some((lo, hi)) = v.range {
            let _ = write!(real, r#" min="{}" max="{}""#, number(lo), number(hi));
        }
        let _ = writeln!(
            x,
            r#"    <ScalarVariable name="{}" valueReference="{vr}" description="{}" causality="{causality}" variability="{variability}"{initial}><Real {real}/></ScalarVariable>"#,
            escape(&v.name),
            escape(&v.description),
        );
    }
    let _ = writeln!(
        x,
        r#"    <ScalarVariable name="time" valueReference="{}" description="Simulated time: the start time plus the control periods stepped" causality="independent" variability="continuous"><Real unit="s"/></ScalarVariable>"#,
        variables.len()
    );
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let outputs: Vec<usize> = (0..variables.len())
        .filter(|&i| variables[i].causality == Causality::Output)
        .collect();
    if !outputs.is_empty() {
        x.push_str("    <Outputs>\n");
        for i in &outputs {
            let _ = writeln!(x, r#"      <Unknown index="{}"/>"#, i + 1);
        }
        x.push_str("    </Outputs>\n    <InitialUnknowns>\n");
        for i in &outputs {
            let _ = writeln!(x, r#"      <Unknown index="{}"/>"#, i + 1);
        }
        x.push_str("    </InitialUnknowns>\n");
    }
    x.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    x
}

/// The description's GUID: a 128-bit FNV-1a hash of it written with the placeholder `{}`, so
/// that an FMU whose binary would describe it otherwise (another version, another scenario)
/// is refused at `fmi2Instantiate`.
pub fn guid(header: &Header<'_>, variables: &[Variable]) -> String {
    let text = model_description(header, variables, "{}");
    // FNV-1a, 128 bits (offset basis and prime of the FNV specification).
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    for b in text.bytes() {
        h ^= u128::from(b);
        h = h.wrapping_mul(0x0000000001000000000000000000013B);
    }
    let s = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &s[0..8],
        &s[8..12],
        &s[12..16],
        &s[16..20],
        &s[20..32]
    )
}
