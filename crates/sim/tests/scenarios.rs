//! Loading scenarios: the built-in one, extension, and errors that name the key.
#![allow(missing_docs)]

use dualarm_model::machine::Drive;
use dualarm_sim::setup::Setup;
use dualarm_sim::{Scenario, setup::arm::left_arm};

#[test]
fn the_paper_scenario_loads_and_describes_seven_joints_three_cylinders() {
    let s = Scenario::load("paper").expect("paper loads");
    assert_eq!(s.spec.object.mass, 402.726);
    let arm = left_arm(&s.spec).unwrap();
    let cylinders: Vec<usize> = arm
        .actuators
        .iter()
        .enumerate()
        .filter(|(_, a)| matches!(a.drive, Drive::Cylinder { .. }))
        .map(|(j, _)| j + 1)
        .collect();
    assert_eq!(
        cylinders,
        vec![2, 4, 6],
        "J2, J4 and J6 are cylinder-driven"
    );
    // The stroke follows from the pins and the limits: at the limits the cylinder is at its ends.
    for c in &arm.model.cylinders {
        let link = &arm.model.links[c.joint];
        let (a, b) = (
            c.triangle.at(link.lower).length.value,
            c.triangle.at(link.upper).length.value,
        );
        let stroke = arm.actuators[c.joint].model.chambers.stroke;
        assert!((a.min(b) - c.length_at_zero_stroke).abs() < 1e-12);
        assert!(((a - b).abs() - stroke).abs() < 1e-12);
    }
}

/// `paper` with `edit`, validated to the end: loaded, then built.
fn paper_with(edit: &str) -> Result<Scenario, dualarm_sim::ScenarioError> {
    let s = Scenario::from_toml(&format!("extends = \"paper\"\n{edit}"), None)?;
    Setup::build(&s).map(|_| s)
}

#[test]
fn a_file_extends_paper_and_overrides_one_value() {
    let s = paper_with("[object]\nmass = 250.0\n").unwrap();
    assert_eq!(s.spec.object.mass, 250.0);
    assert_eq!(
        s.spec.object.size,
        [0.8, 0.4, 0.16],
        "the rest of the table is kept"
    );
    assert_eq!(s.spec.trajectory.radius, Some(0.25));
}

#[test]
fn errors_name_the_dotted_key() {
    for (edit, key) in [
        ("[object]\nmass = -1.0\n", "object.mass"),
        ("[object]\nmass = \"heavy\"\n", "object.mass"),
        ("[object]\ncolour = 3\n", "object"),
        ("[trajectory]\nradius = 0.0\n", "trajectory.radius"),
        ("[world]\ngravity = [0.0, 0.0]\n", "world.gravity"),
        (
            "[object]\ninertia = [1.0, 1.0, 5.0, 0.0, 0.0, 0.0]\n",
            "object.inertia",
        ),
    ] {
        let e = paper_with(edit).expect_err(edit);
        assert!(
            e.key.starts_with(key),
            "{edit:?}: error at {:?} ({e})",
            e.key
        );
    }
    let e = Scenario::load("no-such-scenario").unwrap_err();
    assert!(e.message.contains("paper"), "{e}");
}

#[test]
fn paper_design_report_meets_the_sizing_rules() {
    use dualarm_sim::design_report::DesignReport;
    let s = Scenario::load("paper").unwrap();
    let r = DesignReport::run(&Setup::build(&s).unwrap(), 241).unwrap();
    for (name, arm) in [("left", &r.left), ("right", &r.right)] {
        let deg: Vec<f64> = arm.joint_margin.iter().map(|m| m.to_degrees()).collect();
        println!("{name}: joint margins (deg) {deg:.1?}");
        println!("{name}: stroke margins {:.3?}", arm.stroke_margin);
        println!("{name}: demand half {:.0?}", arm.demand_half_share);
        println!("{name}: demand min-contact {:.0?}", arm.demand_min_contact);
        println!("{name}: capacity ratio {:.2?}", arm.capacity_ratio);
        let smin = arm
            .min_singular_value
            .iter()
            .cloned()
            .fold(f64::MAX, f64::min);
        let reach = arm.reach_ratio.iter().cloned().fold(0.0, f64::max);
        println!("{name}: min singular value {smin:.3} m, max reach ratio {reach:.3}");
        assert!(
            deg.iter().all(|d| *d >= 10.0),
            "{name}: a joint comes within 10 degrees of a limit"
        );
        assert!(
            arm.stroke_margin.iter().all(|m| *m >= 0.05),
            "{name}: an actuator within 5 % of its stops"
        );
        assert!(reach < 0.85, "{name}: reach ratio {reach}");
        assert!(smin >= 0.15, "{name}: singular value {smin}");
        assert!(
            arm.capacity_ratio.iter().all(|c| *c >= 2.0),
            "{name}: an actuator below 2x its demand"
        );
    }
    println!(
        "min-contact grasp moment {:.3e} N·m",
        r.min_contact_grasp_moment
    );
    assert!(
        r.min_contact_grasp_moment < 1e-6,
        "the wrists carry pure forces under eq. (26)"
    );
}

/// A dotted key may reach into an optional table the file leaves out (J1 has no `hydraulics`
/// table in `paper`); a misspelt table name still fails, naming the key.
#[test]
fn overrides_create_an_optional_table_and_name_a_misspelt_one() {
    let paper = Scenario::load("paper").unwrap();
    let value = toml::Value::Float(40.0);
    let s = paper
        .with_overrides(&[("arm.joints[0].hydraulics.coulomb_pos".into(), value.clone())])
        .unwrap();
    let coulomb = |s: &Scenario| {
        left_arm(&s.spec).unwrap().actuators[0]
            .model
            .friction
            .coefficients
            .coulomb_pos
    };
    assert_eq!(coulomb(&s), 40.0);
    assert!(coulomb(&paper) > 100.0);
    for (key, named) in [
        ("arm.joints[0].hydraulic.coulomb_pos", "hydraulic"),
        ("arm.joints[0].hydraulics.coulombpos", "coulombpos"),
        ("objekt.mass", "objekt"),
    ] {
        let e = paper
            .with_overrides(&[(key.into(), value.clone())])
            .and_then(|s| Setup::build(&s))
            .unwrap_err()
            .to_string();
        println!("{key}: {e}");
        assert!(e.contains(named), "{key}: {e}");
    }
}

/// The dotted leaf keys of a table: tables descend, an array of tables descends as `[i]`, and
/// keys declared as a whole table (a pose, a body) stop there.
fn leaf_keys(prefix: &str, table: &toml::Table, declared: &[&str], out: &mut Vec<String>) {
    for (k, v) in table {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(t) if !declared.contains(&path.as_str()) => {
                leaf_keys(&path, t, declared, out)
            }
            toml::Value::Array(a) if a.iter().all(|x| x.is_table()) && !a.is_empty() => {
                for x in a {
                    leaf_keys(&format!("{path}[i]"), x.as_table().unwrap(), declared, out);
                }
            }
            _ => out.push(path),
        }
    }
}

#[test]
fn every_key_of_the_built_in_scenarios_is_declared_and_every_declaration_is_used() {
    use dualarm_sim::scenario::keys::KEYS;
    let declared: Vec<&str> = KEYS.iter().map(|k| k.path).collect();
    let mut seen = Vec::new();
    for name in Scenario::builtin_names() {
        leaf_keys(
            "",
            &Scenario::load(name).unwrap().table,
            &declared,
            &mut seen,
        );
    }
    seen.sort();
    seen.dedup();
    for k in &seen {
        assert!(
            declared.contains(&k.as_str()),
            "{k} is read but not declared"
        );
    }
    // Declared keys absent from every built-in are the ones with a default or optional ones.
    for k in KEYS {
        let optional = k.default.is_some()
            || k.path.starts_with("arm.joints[i].")
            || k.path.starts_with("faults[i].")
            || k.path.contains('<')
            || k.path == "grasp.kind";
        assert!(
            optional || seen.iter().any(|s| s == k.path),
            "{} is never used",
            k.path
        );
        assert!(!k.meaning.is_empty(), "{}", k.path);
    }
}

#[test]
fn declared_ranges_are_checked_naming_the_key() {
    use dualarm_sim::scenario::keys::{KEYS, Range};
    let mut unchecked: Vec<&str> = KEYS
        .iter()
        .filter(|k| !matches!(k.range, Range::Other(_)))
        .map(|k| k.path)
        .collect();
    for name in Scenario::builtin_names() {
        let base = Scenario::load(name).unwrap();
        for k in KEYS {
            let bad = match k.range {
                Range::Positive | Range::BelowNyquist | Range::OpenUnit | Range::NonNegative => {
                    -1.0
                }
                Range::Finite => f64::NAN,
                Range::Bounds => 2.0,
                Range::Other(_) => continue,
            };
            let mut v = &toml::Value::Table(base.table.clone());
            for p in k.path.split('.') {
                match v.as_table().and_then(|t| t.get(p)) {
                    Some(x) => v = x,
                    None => break,
                }
            }
            let replaced = match v {
                toml::Value::Array(a) => {
                    toml::Value::Array(a.iter().map(|_| toml::Value::Float(bad)).collect())
                }
                toml::Value::Float(_) | toml::Value::Integer(_) => toml::Value::Float(bad),
                _ => continue,
            };
            let e = base
                .with_overrides(&[(k.path.to_string(), replaced)])
                .unwrap_err();
            assert_eq!(e.key, k.path, "{name}: {e}");
            unchecked.retain(|p| *p != k.path);
        }
    }
    assert!(unchecked.is_empty(), "ranges never tried: {unchecked:?}");
}

#[test]
fn a_registered_controller_has_a_table_of_its_own_and_others_are_unknown() {
    let load = paper_with;
    // An empty table of a registered controller is its own, and kept for it.
    let s = load("[controller.cmc]\n").unwrap();
    assert!(s.controller_tables["cmc"].is_empty());
    assert!(s.to_toml().contains("[controller.cmc]"));
    // PC and CMC read the shared tables, so a gain in their own table is refused, naming it.
    let e = load("[controller.pc]\nposition_gain = 1.0\n").unwrap_err();
    assert_eq!(e.key, "controller.pc", "{e}");
    // A name no controller registered is neither a shared table nor a controller's own.
    let e = load("[controller.lqr]\ngain = 1.0\n").unwrap_err();
    assert!(
        e.key == "controller.lqr"
            && e.message.contains("neither a shared table")
            && e.message.contains("pc-adaptive"),
        "{e}"
    );
}

/// A fresh folder under the system's temporary directory.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("dualarm-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_file_that_extends_itself_or_a_cycle_of_files_is_refused_naming_the_chain() {
    let dir = scratch("cycle");
    std::fs::write(dir.join("self.toml"), "extends = \"self.toml\"\n").unwrap();
    std::fs::write(dir.join("m1.toml"), "extends = \"m2.toml\"\n").unwrap();
    std::fs::write(
        dir.join("m2.toml"),
        "extends = \"m1.toml\"\n[object]\nmass = 1.0\n",
    )
    .unwrap();
    let e = Scenario::from_path(&dir.join("self.toml")).unwrap_err();
    assert_eq!(e.key, "extends");
    assert!(
        e.message.starts_with("a cycle: ") && e.message.contains("self.toml → "),
        "{e}"
    );
    let e = Scenario::load(dir.join("m1.toml").to_str().unwrap()).unwrap_err();
    assert!(
        e.message.contains("m1.toml → ") && e.message.contains("m2.toml → "),
        "{e}"
    );
    // From text, the chain starts at the first file named.
    let e = Scenario::from_toml("extends = \"m1.toml\"\n", Some(&dir)).unwrap_err();
    assert!(e.message.starts_with("a cycle: "), "{e}");
    // A chain of distinct files ending in a built-in loads.
    std::fs::write(
        dir.join("a.toml"),
        "extends = \"paper\"\n[object]\nmass = 410.0\n",
    )
    .unwrap();
    std::fs::write(dir.join("b.toml"), "extends = \"a.toml\"\n").unwrap();
    assert_eq!(
        Scenario::from_path(&dir.join("b.toml"))
            .unwrap()
            .spec
            .object
            .mass,
        410.0
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn toml_syntax_errors_and_non_utf8_files_say_where() {
    let e = Scenario::from_toml("extends = \"paper\"\n[object]\nmass = [1,\n", None).unwrap_err();
    assert!(e.message.starts_with("scenario (line 3, column"), "{e}");
    let dir = scratch("utf8");
    let path = dir.join("bad.toml");
    std::fs::write(&path, b"extends = \"paper\"\n# caf\xe9\n").unwrap();
    let e = Scenario::from_path(&path).unwrap_err();
    assert!(
        e.message.ends_with("(line 2, column 6): not UTF-8 text"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn integrator_steps_that_would_never_finish_a_tick_are_refused() {
    for (edit, key) in [
        (
            "[plant]\nintegrator_step = 1e-300\n",
            "plant.integrator_step",
        ),
        (
            "[plant]\nintegrator_step = 5e-324\n",
            "plant.integrator_step",
        ),
        ("[plant]\nintegrator_step = 1e-8\n", "plant.integrator_step"),
        ("[plant]\nintegrator_step = 2e-3\n", "plant.integrator_step"),
        (
            "[plant]\ncontrol_period = 5e-6\nintegrator_step = 5e-6\n",
            "plant.control_period",
        ),
    ] {
        let e = paper_with(edit).unwrap_err();
        assert_eq!(e.key, key, "{edit}: {e}");
    }
    // The bound itself is allowed: 10 000 steps of 0.1 µs per 1 ms period.
    assert!(paper_with("[plant]\nintegrator_step = 1e-7\n").is_ok());
}

#[test]
fn a_derived_error_names_the_keys_it_came_from() {
    let e = Scenario::load("paper")
        .unwrap()
        .with_overrides(&[(
            "arm.joints[3].cylinder.barrel_pin".to_string(),
            toml::Value::Array(vec![
                toml::Value::Float(0.0),
                toml::Value::Float(-1e30),
                toml::Value::Float(0.0),
            ]),
        )])
        .and_then(|s| Setup::build(&s))
        .unwrap_err();
    assert!(e.key.starts_with("arm.joints[3].cylinder"), "{e}");
    assert!(!e.key.contains("hydraulics"), "{e}");
}

#[test]
fn the_rapier_settings_are_checked_naming_the_key() {
    let load = paper_with;
    let rapier = "[plant]\nengine = \"rapier\"\n";
    for (table, key) in [
        ("[plant.rapier]\nstep = 0.0003\n", "plant.rapier.step"),
        ("[plant.rapier]\nstep = -0.00025\n", "plant.rapier.step"),
        ("[plant.rapier]\nstep = 1e-9\n", "plant.rapier.step"),
        (
            "[plant.rapier]\nsolver_iterations = 0\n",
            "plant.rapier.solver_iterations",
        ),
        (
            "[plant.rapier]\npgs_iterations = 5000\n",
            "plant.rapier.pgs_iterations",
        ),
        ("[grasp]\nkind = \"compliant\"\n", "grasp.kind"),
    ] {
        assert_eq!(
            load(&format!("{rapier}{table}")).unwrap_err().key,
            key,
            "{table}"
        );
    }
    // The exact engine does not read them: a period rapier's step does not divide is fine there.
    load("[plant]\ncontrol_period = 3e-4\nintegrator_step = 1e-4\n").unwrap();
    let e = load("[arm]\nlink_radii = [0.1, 0.1, 0.1, 0, 0.1, 0.1, 0.1]\n").unwrap_err();
    assert_eq!(e.key, "arm.link_radii", "{e}");
}
