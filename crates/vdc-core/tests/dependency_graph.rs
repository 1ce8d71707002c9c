//! The controller's core never depends on the plant: they share model definitions (the
//! hydraulics crate's actuator models), not state.
#![allow(missing_docs)]

#[test]
fn vdc_core_depends_on_no_plant_or_simulation_crate() {
    let manifest = include_str!("../Cargo.toml");
    let deps: Vec<&str> = manifest
        .lines()
        .skip_while(|l| !l.starts_with("[dependencies]"))
        .skip(1)
        .take_while(|l| !l.starts_with('['))
        .filter(|l| !l.trim().is_empty())
        .collect();
    assert!(!deps.is_empty(), "the [dependencies] table was found");
    for d in deps {
        let name = d.trim_start();
        assert!(
            !(name.starts_with("dualarm-plant") || name.starts_with("dualarm-sim")),
            "vdc-core depends on {d}"
        );
    }
}
