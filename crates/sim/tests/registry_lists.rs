//! Every hand-written list of controllers names exactly the registry's: the key table (and with
//! it docs/scenario-reference.md), the shared gains' doc, the bindings' run, the stubs and the
//! usage guide. A new controller that one of them misses fails here.

use dualarm_sim::controllers::REGISTRY;
use dualarm_sim::scenario::keys::KEYS;

/// The names in backticks or double quotes on the first line of `text` that contains `anchor`.
fn listed<'a>(text: &'a str, anchor: &str) -> Vec<&'a str> {
    let line = text
        .lines()
        .find(|l| l.contains(anchor))
        .unwrap_or_else(|| panic!("no line with {anchor:?}"));
    line.split(['`', '"'])
        .skip(1)
        .step_by(2)
        .filter(|n| REGISTRY.iter().any(|e| e.name == *n) || looks_like_a_name(n))
        .collect()
}

/// A token that could be a controller's name (lower-case words joined by hyphens), so that a
/// listed name the registry lacks is caught too.
fn looks_like_a_name(n: &str) -> bool {
    !n.is_empty()
        && n.split('-')
            .all(|w| !w.is_empty() && w.chars().all(|c| c.is_ascii_lowercase()))
        && n.len() <= 12
}

fn file(relative: &str) -> String {
    let path = format!("{}/../../{relative}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn names(dual_only: bool) -> Vec<&'static str> {
    REGISTRY
        .iter()
        .filter(|e| !dual_only || e.is_dual_arm())
        .map(|e| e.name)
        .collect()
}

#[test]
fn every_list_of_controllers_is_the_registrys() {
    let kind = KEYS
        .iter()
        .find(|k| k.path == "controller.kind")
        .expect("declared");
    let meaning = kind.meaning.split_once("registry").expect("a list").1;
    assert_eq!(listed(meaning, "("), names(true), "keys.rs controller.kind");
    let reference = file("docs/scenario-reference.md");
    let row = reference
        .lines()
        .find(|l| l.starts_with("| `controller.kind`"))
        .expect("the key's row");
    assert_eq!(
        listed(row.split_once("registry (").expect("a list").1, ")"),
        names(true),
        "docs/scenario-reference.md (regenerate it: dualarm keys --markdown)"
    );
    assert_eq!(
        listed(&file("crates/vdc-core/src/gains.rs"), "registry (`"),
        names(true),
        "vdc-core gains.rs"
    );
    assert_eq!(
        listed(&file("crates/py-bindings/src/run.rs"), "a dual-arm one (`"),
        names(true),
        "py-bindings run.rs"
    );
    assert_eq!(
        listed(&file("python/dualarm/_core.pyi"), "or a dual-arm one (\""),
        names(true),
        "_core.pyi"
    );
    let usage = file("docs/usage.md");
    // The line's comment after its call's own "pc".
    let mut choices = listed(&usage, "run(controller=\"pc\")  #")[1..].to_vec();
    let mut all = names(false);
    choices.sort();
    all.sort();
    assert_eq!(choices, all, "docs/usage.md's Simulator.run line");
    let run_line = usage
        .lines()
        .find(|l| l.contains("`dualarm run SCENARIO [--controller "))
        .expect("the run command's row");
    let choices: Vec<&str> = run_line
        .split_once("--controller ")
        .and_then(|(_, rest)| rest.split_once(']'))
        .map(|(list, _)| list.split("\\|").collect())
        .expect("the choices");
    assert_eq!(choices, names(false), "docs/usage.md's dualarm run row");
}
