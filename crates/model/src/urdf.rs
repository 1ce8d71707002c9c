//! URDF export of an arm's link tree, so that any robotics tool can load the same arm.

use crate::arm_model::ArmModel;
use crate::body_tree::DOF;
use crate::spatial::Pose;
use std::fmt::Write;

fn origin(p: &Pose) -> String {
    let (r, pi, y) = p.rotation.euler_angles();
    let t = p.translation;
    format!(
        "<origin xyz=\"{:.17e} {:.17e} {:.17e}\" rpy=\"{r:.17e} {pi:.17e} {y:.17e}\"/>",
        t.x, t.y, t.z
    )
}

impl ArmModel {
    /// The arm without its cylinder bodies as URDF: joint axes, limits, masses, centres of mass and
    /// inertia tensors about them in each link frame. The world-to-base pose is a fixed joint.
    /// With `collision_radii`, each link also has collision geometry: its capsule of that radius
    /// along its segment (joint to next joint, the last link to the flange) as the cylinder URDF
    /// can describe (it has no capsule), a sphere where the segment has no length.
    pub fn to_urdf(&self, name: &str, collision_radii: Option<&[f64; DOF]>) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "<?xml version=\"1.0\"?>");
        let _ = writeln!(s, "<robot name=\"{name}\">");
        let _ = writeln!(
            s,
            "  <!-- Exported by dualarm. URDF describes trees only: the three cylinder closed chains \
             (barrel and rod bodies pinned between two links, driving J2, J4 and J6 through their \
             triangle geometry) cannot be expressed and are left out; this is the model of \
             ArmModel.mass_matrix(q, cylinders=False). -->"
        );
        let _ = writeln!(s, "  <link name=\"world\"/>");
        let _ = writeln!(s, "  <link name=\"base\"/>");
        let _ = writeln!(
            s,
            "  <joint name=\"base_mount\" type=\"fixed\"><parent link=\"world\"/><child link=\"base\"/>{}</joint>",
            origin(&self.base)
        );
        for (j, link) in self.links.iter().enumerate() {
            let parent = if j == 0 {
                "base".to_owned()
            } else {
                format!("link{j}")
            };
            let b = &link.body;
            let i = &b.inertia;
            let _ = writeln!(
                s,
                "  <joint name=\"J{}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"link{}\"/>{}<axis xyz=\"0 0 1\"/><limit lower=\"{:.17e}\" upper=\"{:.17e}\" effort=\"0\" velocity=\"0\"/></joint>",
                j + 1,
                j + 1,
                origin(&link.placement),
                link.lower,
                link.upper
            );
            let collision = collision_radii.map_or(String::new(), |r| {
                let end = self.segment_end(j);
                let length = end.norm();
                if length < 1e-9 {
                    return format!(
                        "<collision><geometry><sphere radius=\"{:.17e}\"/></geometry></collision>",
                        r[j]
                    );
                }
                let turn = nalgebra::Rotation3::rotation_between(&nalgebra::Vector3::z(), &end)
                    .unwrap_or_else(|| {
                        nalgebra::Rotation3::from_axis_angle(
                            &nalgebra::Vector3::x_axis(),
                            std::f64::consts::PI,
                        )
                    });
                format!(
                    "<collision>{}<geometry><cylinder radius=\"{:.17e}\" length=\"{:.17e}\"/></geometry></collision>",
                    origin(&Pose::new(turn, end * 0.5)),
                    r[j],
                    length
                )
            });
            let _ = writeln!(
                s,
                "  <link name=\"link{}\"><inertial><origin xyz=\"{:.17e} {:.17e} {:.17e}\" rpy=\"0 0 0\"/><mass value=\"{:.17e}\"/><inertia ixx=\"{:.17e}\" ixy=\"{:.17e}\" ixz=\"{:.17e}\" iyy=\"{:.17e}\" iyz=\"{:.17e}\" izz=\"{:.17e}\"/></inertial>{}</link>",
                j + 1,
                b.com.x,
                b.com.y,
                b.com.z,
                b.mass,
                i[(0, 0)],
                i[(0, 1)],
                i[(0, 2)],
                i[(1, 1)],
                i[(1, 2)],
                i[(2, 2)],
                collision
            );
        }
        let _ = writeln!(s, "  <link name=\"flange\"/>");
        let _ = writeln!(
            s,
            "  <joint name=\"flange_mount\" type=\"fixed\"><parent link=\"link{DOF}\"/><child link=\"flange\"/>{}</joint>",
            origin(&self.flange)
        );
        s.push_str("</robot>\n");
        s
    }
}
