//! The FMUs' variable lists and descriptions, from the Rust side (fmpy checks them too, in
//! `tests/test_fmu.py`): the plant's ports as the issue lists them, unique names, a GUID that
//! follows the scenario.
#![allow(missing_docs)]

use dualarm_fmi::variables::Causality;
use dualarm_fmi::{Fmu, Role};
use dualarm_sim::Scenario;

fn paper() -> Scenario {
    Scenario::load("paper").unwrap()
}

fn count(fmu: &Fmu, causality: Causality) -> usize {
    fmu.variables
        .iter()
        .filter(|v| v.causality == causality)
        .count()
}

#[test]
fn the_plant_has_the_valves_in_the_readings_and_truth_out_and_five_parameters() {
    let fmu = Fmu::new(Role::Plant, paper()).unwrap();
    assert_eq!(count(&fmu, Causality::Input), 14);
    // Per arm 7 joints × (angle, stroke, p_a, p_b) + a wrist wrench, the supply reading; then
    // the object's pose (3 + 4), twist (6), two grasp wrenches, η and η − η_opt.
    assert_eq!(
        count(&fmu, Causality::Output),
        2 * (7 * 4 + 6) + 1 + 7 + 6 + 12 + 6 + 6
    );
    assert_eq!(count(&fmu, Causality::Parameter), 5);
    let mut names: Vec<&str> = fmu.variables.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names[0], "arm1.J1.valve");
    assert_eq!(names[14], "arm1.J1.angle");
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), fmu.variables.len(), "names are unique");
    let mass = fmu
        .variables
        .iter()
        .find(|v| v.name == "object.mass")
        .unwrap();
    assert_eq!((mass.unit, mass.start), ("kg", 402.726));
}

#[test]
fn the_controller_reads_the_plant_s_outputs_and_writes_its_inputs() {
    let plant = Fmu::new(Role::Plant, paper()).unwrap();
    let cmc = Fmu::new(Role::Controller("cmc".into()), paper()).unwrap();
    let names = |fmu: &Fmu, c: Causality| -> Vec<String> {
        fmu.variables
            .iter()
            .filter(|v| v.causality == c)
            .map(|v| v.name.clone())
            .collect()
    };
    let readings = names(&cmc, Causality::Input);
    assert_eq!(readings, names(&plant, Causality::Output)[..readings.len()]);
    let outputs = names(&cmc, Causality::Output);
    assert_eq!(outputs[..14], names(&plant, Causality::Input)[..]);
    assert!(outputs.iter().any(|n| n == "object.mass_estimate"));
    // The sensor monitor's flags close the outputs: the joints' arm by arm, then the wrists'.
    let flags = &outputs[outputs.len() - 16..];
    assert_eq!(flags[1], "arm1.J2.sensor_flag");
    assert_eq!(
        flags[14..],
        ["arm1.wrist.sensor_flag", "arm2.wrist.sensor_flag"]
    );
    assert!(
        flags.iter().all(|n| n.ends_with(".sensor_flag")),
        "{flags:?}"
    );
    let e = Fmu::new(Role::Controller("vdc".into()), paper())
        .err()
        .unwrap();
    assert!(e.starts_with("controller.kind"), "{e}");
}

#[test]
fn the_guid_follows_the_scenario_and_the_description_lists_every_output() {
    let fmu = Fmu::new(Role::Plant, paper()).unwrap();
    let heavier = paper()
        .with_overrides(&[("object.mass".into(), toml::Value::Float(480.0))])
        .unwrap();
    let other = Fmu::new(Role::Plant, heavier).unwrap();
    assert_ne!(fmu.guid(), other.guid());
    let xml = fmu.model_description();
    assert!(xml.contains(&format!("guid=\"{}\"", fmu.guid())));
    let outputs = xml.split("<Outputs>").nth(1).unwrap();
    let listed = outputs
        .split("</Outputs>")
        .next()
        .unwrap()
        .matches("<Unknown")
        .count();
    assert_eq!(listed, count(&fmu, Causality::Output));
}
