//! Every default the key table states is the default the scenario's types take: a scenario
//! without the key and one that sets it to the stated default read the same.

use dualarm_sim::Scenario;
use dualarm_sim::scenario::keys::KEYS;
use dualarm_sim::setup::Setup;

/// Removes the dotted `key` from `table` (no-op where absent).
fn remove(table: &mut toml::Table, key: &str) {
    match key.split_once('.') {
        None => {
            table.remove(key);
        }
        Some((head, rest)) => {
            if let Some(toml::Value::Table(t)) = table.get_mut(head) {
                remove(t, rest);
            }
        }
    }
}

#[test]
fn every_stated_default_is_the_one_the_scenario_takes() {
    let paper = Scenario::load("paper").unwrap();
    let mut checked = 0;
    for k in KEYS {
        let Some(default) = k.default else { continue };
        if k.path == "arm.link_radii" {
            continue; // Computed from the arm: the test below.
        }
        assert!(
            !k.path.contains('['),
            "{}: per-entry defaults need a case here",
            k.path
        );
        let value: toml::Table = toml::from_str(&format!("v = {default}"))
            .unwrap_or_else(|e| panic!("{}: default {default:?} is not TOML: {e}", k.path));
        let mut absent = paper.table.clone();
        remove(&mut absent, k.path);
        let absent =
            Scenario::from_table(absent).unwrap_or_else(|e| panic!("{} absent: {e}", k.path));
        let stated = paper
            .with_overrides(&[(k.path.to_owned(), value["v"].clone())])
            .unwrap_or_else(|e| panic!("{} = {default}: {e}", k.path));
        assert_eq!(
            absent.spec, stated.spec,
            "{}: the key table says {default}, the scenario takes another",
            k.path
        );
        checked += 1;
    }
    assert!(checked >= 12, "only {checked} defaults checked");
}

#[test]
fn the_link_radii_default_is_a_tenth_of_each_segment_at_least_4_cm() {
    let setup = Setup::load("paper").unwrap();
    assert!(setup.scenario().spec.arm.link_radii.is_none());
    let arm = &setup.plant().arms[0].model;
    for (j, r) in setup.link_radii().iter().enumerate() {
        let segment = arm.segment_end(j).norm();
        assert_eq!(*r, (0.1 * segment).max(0.04), "link {}", j + 1);
    }
}
