//! `pick-carry-place` on the rapier engine: the box rests on a table, is lifted clear, carried,
//! turned and set down on it again. At rest the table and the arms together carry the box's
//! weight, and the box sinks less than 1 mm into the table.
#![allow(missing_docs)]

use dualarm_model::spatial::rotation_from_wxyz;
use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;
use dualarm_sim::setup::Setup;
use nalgebra::Vector3;

/// Per logged tick: time, the table's normal force, the gap, and the arms' total vertical force
/// on the box (world z, from the true grasp wrenches).
fn series(r: &DualArmRun) -> Vec<(f64, f64, f64, f64)> {
    let model = Setup::build(&Scenario::load("pick-carry-place").unwrap())
        .unwrap()
        .plant()
        .clone();
    let grasp = [model.object.grasp_left, model.object.grasp_right];
    let log = r.log();
    let column = |name| log.find(name).unwrap().1;
    let (t, f, g) = (
        column("time"),
        column("support_forces"),
        column("support_gap"),
    );
    let (q, w) = (column("object_quaternion"), column("true_grasp_wrenches"));
    (0..t.len())
        .map(|k| {
            let r_o = rotation_from_wxyz([q[4 * k], q[4 * k + 1], q[4 * k + 2], q[4 * k + 3]]);
            let lift: f64 = (0..2)
                .map(|i| {
                    let o = 12 * k + 6 * i;
                    let f = Vector3::new(w[o], w[o + 1], w[o + 2]);
                    (r_o * grasp[i].rotation * f).z
                })
                .sum();
            (t[k], f[2 * k], g[k], lift)
        })
        .collect()
}

#[test]
fn the_box_is_picked_carried_and_placed_and_the_table_and_arms_share_its_weight() {
    let scenario = Scenario::load("pick-carry-place").unwrap();
    let weight = Setup::build(&scenario)
        .unwrap()
        .plant()
        .clone()
        .object
        .body
        .mass
        * 9.81;
    for kind in ["cmc", "pc"] {
        let mut r = DualArmRun::new(&Setup::build(&scenario).unwrap(), Some(kind)).unwrap();
        r.advance(usize::MAX);
        assert!(r.finished(), "{kind}: {:?}", r.error());
        let s = series(&r);
        // Never 1 mm into the table, touch-down included.
        let deepest = s.iter().map(|x| x.2).fold(f64::INFINITY, f64::min);
        assert!(deepest > -1e-3, "{kind}: {deepest} m into the table");
        let during = |a: f64, b: f64| s.iter().filter(move |x| x.0 >= a && x.0 < b);
        // At rest on the table before lift-off, after the arms' first half-second: the table
        // and the arms carry the weight together, the box sunk less than 1 mm.
        for &(t, normal, gap, lift) in during(0.5, 1.5) {
            assert!(gap > -1e-3 && gap < 1e-3, "{kind}, t = {t}: gap {gap} m");
            assert!(
                (normal + lift - weight).abs() < 0.01 * weight,
                "{kind}, t = {t}: table {normal} N + arms {lift} N against {weight} N"
            );
        }
        // Lifted clear: 0.3 m above the table, which then carries nothing.
        for &(t, normal, gap, _) in during(4.0, 7.0) {
            assert!(
                gap > 0.28 && normal == 0.0,
                "{kind}, t = {t}: gap {gap}, {normal} N"
            );
        }
        // Set down where the path ends, at the table's top: it ends on the table (within 1 mm
        // of touching, never 1 mm into it), the contact coming and going with the arms' last
        // micrometres of motion; over the last second the table and the arms carry its weight.
        let end: Vec<_> = during(11.0, 12.0).collect();
        for &&(t, _, gap, _) in &end {
            assert!(gap.abs() < 1e-3, "{kind}, t = {t}: gap {gap} m");
        }
        let carried = end.iter().map(|x| x.1 + x.3).sum::<f64>() / end.len() as f64;
        assert!(
            (carried - weight).abs() < 0.01 * weight,
            "{kind}: table and arms carry {carried} N of {weight} N over the last second"
        );
        let worst = end
            .iter()
            .map(|x| (x.1 + x.3 - weight).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "{kind}: at the end, table and arms within {worst} N of the weight at every tick"
        );
    }
}

#[test]
fn supports_need_the_rapier_engine() {
    let e = Setup::build(
        &Scenario::from_toml(
            "extends = \"pick-carry-place\"\n[plant]\nengine = \"exact\"\n",
            None,
        )
        .unwrap(),
    )
    .unwrap_err();
    assert_eq!(e.key, "supports", "{e}");
    let e = Scenario::from_toml(
        "extends = \"pick-carry-place\"\n[[supports]]\ncenter = [0, 0, 0]\nsize = [1, 1, -1]\nfriction = 0.5\nrestitution = 0\n",
        None,
    )
    .unwrap_err();
    assert_eq!(e.key, "supports[0].size", "{e}");
}
