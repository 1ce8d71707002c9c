//! `dualarm show`: the annotated text loads back as the same scenario, carries the built-in
//! files' source comments on their keys, the units of the key table, and marks overrides.

use dualarm_sim::Scenario;
use dualarm_sim::scenario::show::annotated;

fn line_of<'a>(text: &'a str, start: &str) -> &'a str {
    text.lines()
        .find(|l| l.starts_with(start))
        .unwrap_or_else(|| panic!("no line starting with {start:?} in\n{text}"))
}

#[test]
fn the_annotated_paper_loads_back_as_the_same_scenario() {
    for name in Scenario::builtin_names() {
        let text = annotated(name, &[]).unwrap();
        let back = Scenario::from_toml(&text, None).unwrap();
        assert_eq!(back.table, Scenario::load(name).unwrap().table, "{name}");
    }
}

#[test]
fn every_value_carries_its_unit_and_its_files_comment() {
    let text = annotated("paper", &[]).unwrap();
    println!("{text}");
    let mass = line_of(&text, "mass = 402.726");
    assert!(mass.contains("# kg · [P]"), "{mass}");
    let gravity = line_of(&text, "gravity = ");
    assert!(gravity.contains("m/s² · [P] z up"), "{gravity}");
    // A comment block above a key (no trailing comment) is taken too.
    let posture = line_of(&text, "posture_deg = ");
    assert!(posture.contains("[D] the start posture"), "{posture}");
    // Inside an array of tables, each entry keeps its own comments.
    let j2 = text
        .split("[[arm.joints]]  # arm.joints[1]")
        .nth(1)
        .unwrap();
    let pin = line_of(j2, "barrel_pin = ");
    assert!(pin.contains("0.9 m from the axis"), "{pin}");
    assert!(text.contains("\n# Keys left at their defaults:\n"));
}

#[test]
fn a_derived_file_replaces_its_bases_comments_and_overrides_are_marked() {
    let text = annotated("single-arm-circle", &[]).unwrap();
    let kind = line_of(&text, "kind = \"vdc\"");
    assert!(!kind.contains("[P]") && !kind.contains("[D]"), "{kind}");
    let o = vec![("object.mass".to_owned(), toml::Value::Float(480.0))];
    let text = annotated("paper", &o).unwrap();
    let mass = line_of(&text, "mass = 480.0");
    assert!(
        mass.ends_with("# kg · set by override (object.mass)"),
        "{mass}"
    );
    let bad = vec![("log.every".to_owned(), toml::Value::Integer(0))];
    let e = annotated("paper", &bad).unwrap_err().to_string();
    assert!(e.contains("log.every"), "{e}");
}
