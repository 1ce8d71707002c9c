//! The scenario layer is data: `scenario/` reads no module built above it (the set-up, the
//! controllers, the runs, the faults' wrapper, the path), which build from it instead.

const ABOVE: &[&str] = &[
    "setup",
    "controllers",
    "faults",
    "trajectory",
    "dual_arm_run",
    "single_arm_run",
    "closed_loop",
    "clearance",
    "snapshot",
    "speed",
    "design_report",
    "catalogue",
];

#[test]
fn the_scenario_layer_imports_nothing_built_above_it() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/src/scenario");
    let mut read = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for module in ABOVE {
                assert!(
                    !code.contains(&format!("crate::{module}")),
                    "{}:{}: {line}",
                    path.display(),
                    n + 1
                );
            }
        }
        read += 1;
    }
    assert!(read >= 6, "read {read} files of {dir}");
}
