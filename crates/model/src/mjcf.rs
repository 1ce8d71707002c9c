//! MJCF export of the machine (both arms and the object welded to their flanges), so that a user
//! can open it in MuJoCo, and the lumped arm it is built from.
//!
//! MuJoCo takes kinematic trees; the cylinder triangles close loops. The export lumps each
//! cylinder's barrel onto the link its barrel pin sits on and its rod onto the link its rod pin
//! sits on, with their poses at one posture: [`ArmModel::lumped`] is that model here, so that
//! MuJoCo's mass matrix of the export and ours of the lumped arm are the same at that posture
//! (and differ from the exact arm's by the barrels' and rods' own rotation).

use crate::arm_model::ArmModel;
use crate::body_tree::DOF;
use crate::rigid_body::RigidBody;
use crate::spatial::Pose;
use nalgebra::{UnitQuaternion, Vector3};
use std::fmt::Write;

impl ArmModel {
    /// This arm with each cylinder's barrel welded to the link its barrel pin sits on (the one
    /// before the driven joint) and its rod to the driven joint's link, where they are at the
    /// posture `q`; the cylinders keep their geometry but carry no mass.
    pub fn lumped(&self, q: &crate::JointVector) -> ArmModel {
        let poses = self.body_poses(q);
        let mut links = self.links;
        let mut cylinders = self.cylinders;
        for (c, cylinder) in cylinders.iter_mut().enumerate() {
            let j = cylinder.joint;
            // Body index of the barrel and rod of cylinder c, after the seven links.
            let (barrel, rod) = (DOF + 2 * c, DOF + 2 * c + 1);
            for (body, part, link) in [
                (barrel, cylinder.barrel, j.checked_sub(1)),
                (rod, cylinder.rod, Some(j)),
            ] {
                // A barrel pinned to the base (a cylinder at J1) welds to the fixed base, where
                // it no longer takes part in the dynamics.
                let Some(link) = link else { continue };
                let in_link = poses[body].inverse().compose(&poses[link]);
                let moved = part.in_frame(in_link.rotation.matrix(), &in_link.translation);
                links[link].body = links[link].body.combined(&moved);
            }
            cylinder.barrel = RigidBody::massless();
            cylinder.rod = RigidBody::massless();
        }
        ArmModel::new(self.base, links, self.flange, cylinders, self.gravity)
            .expect("lumping moves mass only: the geometry stays valid")
    }
}

/// The machine's description for [`machine_mjcf`].
pub struct MjcfMachine<'a> {
    /// Arm 1 (left) and arm 2 (right), lumped or not (their cylinders' masses are left out).
    pub arms: [&'a ArmModel; 2],
    /// Each arm's joint angles at the start (rad): the reference posture `qpos0`.
    pub q0: [crate::JointVector; 2],
    /// The object's body, in {O}.
    pub object: RigidBody,
    /// Its box edges (m).
    pub size: Vector3<f64>,
    /// The pose of {O} in the world at the start.
    pub object_pose: Pose,
    /// {T1} and {T2} in {O}.
    pub grasp: [Pose; 2],
    /// Control period (s): the export's timestep.
    pub timestep: f64,
}

fn vec3(v: &Vector3<f64>) -> String {
    format!("{:.17e} {:.17e} {:.17e}", v.x, v.y, v.z)
}

/// MuJoCo's `quat` attribute, (w, x, y, z).
fn quat(p: &Pose) -> String {
    let q = UnitQuaternion::from_rotation_matrix(&p.rotation);
    format!("{:.17e} {:.17e} {:.17e} {:.17e}", q.w, q.i, q.j, q.k)
}

/// The `pos` and `quat` attributes of a frame at pose `p` in its parent's.
fn placed(p: &Pose) -> String {
    format!("pos=\"{}\" quat=\"{}\"", vec3(&p.translation), quat(p))
}

fn inertial(b: &RigidBody) -> String {
    let i = &b.inertia;
    format!(
        "<inertial pos=\"{}\" mass=\"{:.17e}\" fullinertia=\"{:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e}\"/>",
        vec3(&b.com),
        b.mass,
        i[(0, 0)],
        i[(1, 1)],
        i[(2, 2)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 2)]
    )
}

/// The machine as MJCF: each arm a chain of hinge joints about their frames' z (the links'
/// masses as [`ArmModel::links`] holds them, so pass lumped arms for the cylinders' share), a
/// site `T1`/`T2` at each flange, the object a free body with a box geom and sites at its grasps,
/// and each grasp welded by an equality between the two sites. `qpos0` is the start: both arms'
/// angles, then the object's pose. The implicitfast integrator at the control period, no contacts
/// (the welded machine has none), joint limits as ranges.
pub fn machine_mjcf(m: &MjcfMachine<'_>, name: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "<mujoco model=\"{name}\">");
    let _ = writeln!(
        s,
        "  <!-- Exported by dualarm: two 7-DoF arms with their cylinder triangles lumped onto the \
         links they pin to (ArmModel.lumped), the object welded to both flanges. No hydraulics: \
         the joints are unactuated. -->"
    );
    let g = m.arms[0].gravity;
    let _ = writeln!(
        s,
        "  <option timestep=\"{:.17e}\" integrator=\"implicitfast\" gravity=\"{}\"><flag contact=\"disable\"/></option>",
        m.timestep,
        vec3(&g)
    );
    let _ = writeln!(s, "  <compiler angle=\"radian\" autolimits=\"true\"/>");
    let _ = writeln!(s, "  <worldbody>");
    for (a, arm) in m.arms.iter().enumerate() {
        let prefix = format!("arm{}_", a + 1);
        let _ = writeln!(s, "    <body name=\"{prefix}base\" {}>", placed(&arm.base));
        for (j, link) in arm.links.iter().enumerate() {
            let indent = "  ".repeat(j + 3);
            let _ = writeln!(
                s,
                "{indent}<body name=\"{prefix}link{}\" {}>",
                j + 1,
                placed(&link.placement)
            );
            let _ = writeln!(
                s,
                "{indent}  <joint name=\"{prefix}J{}\" type=\"hinge\" axis=\"0 0 1\" range=\"{:.17e} {:.17e}\" ref=\"0\"/>",
                j + 1,
                link.lower,
                link.upper
            );
            let _ = writeln!(s, "{indent}  {}", inertial(&link.body));
        }
        let indent = "  ".repeat(DOF + 3);
        let _ = writeln!(
            s,
            "{indent}<site name=\"T{}\" {} size=\"0.02\"/>",
            a + 1,
            placed(&arm.flange)
        );
        for j in (0..DOF).rev() {
            let _ = writeln!(s, "{}</body>", "  ".repeat(j + 3));
        }
        let _ = writeln!(s, "    </body>");
    }
    let o = &m.object_pose;
    let _ = writeln!(s, "    <body name=\"object\" {}>", placed(o));
    let _ = writeln!(s, "      <freejoint name=\"object\"/>");
    let _ = writeln!(s, "      {}", inertial(&m.object));
    let half = m.size / 2.0;
    let _ = writeln!(
        s,
        "      <geom name=\"box\" type=\"box\" size=\"{}\" mass=\"0\" contype=\"0\" conaffinity=\"0\"/>",
        vec3(&half)
    );
    for (i, grasp) in m.grasp.iter().enumerate() {
        let _ = writeln!(
            s,
            "      <site name=\"object_T{}\" {} size=\"0.02\"/>",
            i + 1,
            placed(grasp)
        );
    }
    let _ = writeln!(s, "    </body>");
    let _ = writeln!(s, "  </worldbody>");
    let _ = writeln!(s, "  <equality>");
    for i in 1..=2 {
        let _ = writeln!(
            s,
            "    <weld name=\"grasp{i}\" site1=\"T{i}\" site2=\"object_T{i}\"/>"
        );
    }
    let _ = writeln!(s, "  </equality>");
    let qpos: Vec<String> =
        m.q0.iter()
            .flat_map(|q| q.iter().map(|x| format!("{x:.17e}")))
            .chain([vec3(&o.translation), quat(o)])
            .collect();
    let _ = writeln!(
        s,
        "  <keyframe><key name=\"start\" qpos=\"{}\"/></keyframe>",
        qpos.join(" ")
    );
    s.push_str("</mujoco>\n");
    s
}
