//! The crates' dependency graph, from their manifests: the model and the hydraulics sit at the
//! bottom; the plant (an engine) and the controllers sit side by side above them and never see each
//! other; the simulator wires them together. A controller that imported the plant could read its
//! true state, and a plant that imported a controller would make the two one program.
#![allow(missing_docs)]

/// (crate, its manifest, the workspace crates it may depend on).
const CRATES: &[(&str, &str, &[&str])] = &[
    (
        "dualarm-hydraulics",
        include_str!("../../hydraulics/Cargo.toml"),
        &[],
    ),
    (
        "dualarm-model",
        include_str!("../Cargo.toml"),
        &["dualarm-hydraulics"],
    ),
    (
        "dualarm-vdc-core",
        include_str!("../../vdc-core/Cargo.toml"),
        &["dualarm-model", "dualarm-hydraulics"],
    ),
    (
        "dualarm-plant",
        include_str!("../../plant/Cargo.toml"),
        &["dualarm-model", "dualarm-hydraulics"],
    ),
    (
        "dualarm-plant-rapier",
        include_str!("../../plant-rapier/Cargo.toml"),
        &["dualarm-model", "dualarm-hydraulics", "dualarm-plant"],
    ),
    (
        "dualarm-sim",
        include_str!("../../sim/Cargo.toml"),
        &[
            "dualarm-model",
            "dualarm-hydraulics",
            "dualarm-vdc-core",
            "dualarm-plant",
            "dualarm-plant-rapier",
        ],
    ),
    (
        "dualarm-fmi",
        include_str!("../../fmi/Cargo.toml"),
        &["dualarm-model", "dualarm-plant", "dualarm-sim"],
    ),
];

/// The workspace crates named in every dependency table of `manifest`.
fn workspace_dependencies(manifest: &str) -> Vec<String> {
    let mut in_table = false;
    let mut out = Vec::new();
    for line in manifest.lines() {
        let l = line.trim();
        if l.starts_with('[') {
            in_table = l.ends_with("dependencies]");
            continue;
        }
        if in_table && l.starts_with("dualarm-") {
            let name: String = l
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '-')
                .collect();
            out.push(name);
        }
    }
    out
}

#[test]
fn no_crate_depends_on_a_crate_it_must_not_see() {
    for (name, manifest, allowed) in CRATES {
        let deps = workspace_dependencies(manifest);
        for d in &deps {
            assert!(
                allowed.contains(&d.as_str()),
                "{name} depends on {d}; it may depend only on {allowed:?}"
            );
        }
    }
}

#[test]
fn the_manifest_reader_finds_the_dependencies() {
    // Without this, a reader that found nothing would pass the test above.
    let (_, manifest, _) = CRATES
        .iter()
        .find(|(name, _, _)| *name == "dualarm-sim")
        .expect("sim is listed");
    let sim = workspace_dependencies(manifest);
    for d in [
        "dualarm-model",
        "dualarm-vdc-core",
        "dualarm-plant",
        "dualarm-plant-rapier",
        "dualarm-hydraulics",
    ] {
        assert!(
            sim.iter().any(|s| s == d),
            "{d} not found in sim's manifest"
        );
    }
    let bad = "[package]\nname = \"x\"\n[dev-dependencies]\ndualarm-sim.workspace = true\n";
    assert_eq!(workspace_dependencies(bad), ["dualarm-sim"]);
}

#[test]
fn every_library_crate_of_the_workspace_is_checked() {
    // A new crate (a second engine, say) must be added above, or its edges go unchecked.
    let workspace = include_str!("../../../Cargo.toml");
    let members = workspace
        .lines()
        .find(|l| l.starts_with("members"))
        .expect("a members list");
    let listed: Vec<&str> = CRATES.iter().map(|(name, _, _)| *name).collect();
    let mut seen = 0;
    for path in members.split('"').filter(|p| p.starts_with("crates/")) {
        let dir = path.trim_start_matches("crates/");
        if dir == "py-bindings" {
            // The bindings sit on top of everything and are not imported by any crate.
            continue;
        }
        let name = format!("dualarm-{dir}");
        assert!(listed.contains(&name.as_str()), "{name} is not in CRATES");
        seen += 1;
    }
    assert_eq!(
        seen,
        CRATES.len(),
        "every listed crate is a workspace member"
    );
}
