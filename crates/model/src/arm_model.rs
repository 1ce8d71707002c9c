//! `ArmModel`: the constant description of one 7-DoF hydraulic arm, and the algorithms on it.
//!
//! The model is immutable; the algorithms are functions of (model, q, q̇, q̈). Seven revolute joints
//! about their frames' z axes; three of them (the closed chains CC1–CC3) are driven by cylinders whose
//! barrel and rod are rigid bodies of their own, included exactly through the triangle geometry.
//! Bodies 0–6 are the links; bodies 7–12 are the barrel and rod of each cylinder in turn.

use crate::body_tree::{
    Axis, BodyCoordinate, Coordinate, DOF, Jacobian, JointMatrix, JointVector, PositionScratch,
    TreeBody, TreeMotion, TreePositions, TreeVelocities, VelocityScratch, forward_pass,
    generalized_force, mass_matrix, same_structure, tree_positions, tree_positions_side_by_side,
    tree_velocities, tree_velocities_side_by_side, twist_in_frame,
};
use crate::rigid_body::RigidBody;
use crate::spatial::{Pose, Twist, join};
use crate::triangle::{Triangle, TriangleState};
use nalgebra::{Rotation3, Vector3};

/// Number of cylinder-driven joints.
pub const CYLINDERS: usize = 3;
/// Number of rigid bodies: seven links, a barrel and a rod per cylinder.
pub const BODIES: usize = DOF + 2 * CYLINDERS;

/// One link and the joint that moves it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// Pose of the joint frame (before its rotation) in the previous link's frame, or in the
    /// arm's base frame for the first joint.
    pub placement: Pose,
    /// Inertial parameters in the link frame.
    pub body: RigidBody,
    /// Lower joint limit (rad).
    pub lower: f64,
    /// Upper joint limit (rad).
    pub upper: f64,
}

/// A cylinder that drives one joint through a triangle closed chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    /// Index (0-based) of the joint it drives.
    pub joint: usize,
    /// Its pins.
    pub triangle: Triangle,
    /// Pin-to-pin length at zero stroke (m).
    pub length_at_zero_stroke: f64,
    /// Barrel body, in the barrel frame: origin at the barrel pin, x towards the rod pin, z along the
    /// joint axis.
    pub barrel: RigidBody,
    /// Rod body, in the rod frame: origin at the rod pin, axes as the barrel frame's.
    pub rod: RigidBody,
}

/// Everything a simulator needs of one arm at (q, q̇): [`ArmModel::terms`].
#[derive(Clone, Debug)]
pub struct ArmTerms {
    /// Mass matrix M(q), cylinder bodies included.
    pub mass: JointMatrix,
    /// Bias h(q, q̇) = C(q, q̇) q̇ + G(q): the inverse dynamics at q̈ = 0.
    pub bias: JointVector,
    /// Flange Jacobian in flange axes.
    pub jacobian: Jacobian,
    /// Velocity-product acceleration J̇ q̇ of the flange, in flange axes.
    pub flange_bias_acceleration: Twist,
    /// Flange twist J q̇, in flange axes.
    pub flange_twist: Twist,
    /// Flange pose in the world.
    pub flange_pose: Pose,
    /// Length and barrel angle of each cylinder.
    pub triangles: [TriangleState; CYLINDERS],
}

/// The part of [`ArmTerms`] that depends on the angles q alone ([`ArmModel::positions`]).
#[derive(Clone, Debug)]
pub struct ArmPositions {
    /// Flange pose in the world.
    pub flange_pose: Pose,
    /// Flange Jacobian in flange axes.
    pub jacobian: Jacobian,
    /// Length and barrel angle of each cylinder.
    pub triangles: [TriangleState; CYLINDERS],
    /// The flange in the arm's base frame.
    flange: Pose,
    tree: TreePositions<BODIES>,
}

impl Default for ArmPositions {
    fn default() -> Self {
        Self {
            flange_pose: Pose::identity(),
            jacobian: Jacobian::zeros(),
            triangles: [TriangleState::default(); CYLINDERS],
            flange: Pose::identity(),
            tree: TreePositions::default(),
        }
    }
}

impl ArmPositions {
    /// Mass matrix M(q), cylinder bodies included.
    pub fn mass(&self) -> &JointMatrix {
        &self.tree.mass
    }
}

/// The part of [`ArmTerms`] that depends on the rates q̇ ([`ArmModel::rate_terms`]).
#[derive(Clone, Copy, Debug)]
pub struct ArmRateTerms {
    /// Bias h(q, q̇) = C(q, q̇) q̇ + G(q).
    pub bias: JointVector,
    /// Velocity-product acceleration J̇ q̇ of the flange, in flange axes.
    pub flange_bias_acceleration: Twist,
    /// Flange twist J q̇, in flange axes.
    pub flange_twist: Twist,
}

impl ArmPositions {
    /// The flange's terms from the tree's motion `v` at these positions.
    fn rate_terms(&self, v: &TreeVelocities) -> ArmRateTerms {
        ArmRateTerms {
            bias: v.bias,
            flange_bias_acceleration: twist_in_frame(&self.flange, &v.bias_acceleration),
            flange_twist: twist_in_frame(&self.flange, &v.velocity),
        }
    }
}

/// The scratch of [`ArmPair::positions`], kept from one call to the next.
pub type PairPositionScratch = PositionScratch<BODIES, 2>;

/// The scratch of [`ArmPair::rate_terms`], kept from one call to the next.
pub type PairVelocityScratch = VelocityScratch<BODIES, 2>;

/// Two arms whose trees have one structure ([`ArmModel::side_by_side`]), so that one pass of a
/// recursion serves both, their numbers side by side.
#[derive(Clone, Copy, Debug)]
pub struct ArmPair<'a>([&'a ArmModel; 2]);

impl ArmPair<'_> {
    /// Each arm's [`ArmModel::positions`] at its angles `q`, bit for bit, from one pass of the
    /// tree's position work over both trees.
    pub fn positions(
        &self,
        q: [&JointVector; 2],
        out: [&mut ArmPositions; 2],
        scratch: &mut PairPositionScratch,
    ) {
        let [a, b] = out;
        let mut coords = [[BodyCoordinate::default(); BODIES]; 2];
        self.0[0].coordinates(q[0], &mut coords[0], &mut a.triangles);
        self.0[1].coordinates(q[1], &mut coords[1], &mut b.triangles);
        tree_positions_side_by_side(
            self.0.map(|arm| &arm.bodies),
            [&coords[0], &coords[1]],
            DOF - 1,
            [&mut a.tree, &mut b.tree],
            scratch,
        );
        self.0[0].flange_positions(a);
        self.0[1].flange_positions(b);
    }

    /// Each arm's [`ArmModel::rate_terms`] at its `positions` and rates `qd`, bit for bit, from
    /// one pass of the RNEA over both trees.
    pub fn rate_terms(
        &self,
        positions: [&ArmPositions; 2],
        qd: [&JointVector; 2],
        scratch: &mut PairVelocityScratch,
    ) -> [ArmRateTerms; 2] {
        let g = self.0.map(ArmModel::g_up_base);
        let v = tree_velocities_side_by_side(
            &self.0[0].bodies,
            positions.map(|p| &p.tree),
            qd,
            [&g[0], &g[1]],
            scratch,
        );
        [0, 1].map(|i| positions[i].rate_terms(&v[i]))
    }
}

/// An invalid arm description: what is wrong with which cylinder.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelError {
    /// Index of the offending cylinder in the `cylinders` given to [`ArmModel::new`].
    pub cylinder: usize,
    /// What is wrong with it.
    pub reason: String,
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "cylinder {}: {}", self.cylinder, self.reason)
    }
}

impl std::error::Error for ModelError {}

/// The constant description of one arm.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmModel {
    /// Pose of the arm's base frame in the world.
    pub base: Pose,
    /// The seven links.
    pub links: [Link; DOF],
    /// Pose of the flange frame in the last link's frame.
    pub flange: Pose,
    /// The cylinder-driven joints.
    pub cylinders: [Cylinder; CYLINDERS],
    /// Gravitational acceleration in world axes (m/s²).
    pub gravity: Vector3<f64>,
    bodies: [TreeBody; BODIES],
}

/// The motion of every body, and the cylinders' triangle states, at one (q, q̇, q̈).
#[derive(Clone, Debug)]
pub struct ArmMotion {
    /// Poses (in the base frame), twists, accelerations and Jacobians of all bodies.
    pub tree: TreeMotion<BODIES>,
    /// Length and barrel angle of each cylinder.
    pub triangles: [TriangleState; CYLINDERS],
}

/// Every body's frame at one q, which the angles alone fix: what the controller's forward
/// recursion ([`ArmModel::velocities`]), the virtual decomposition's required forces and the
/// flange's kinematics ([`ArmModel::flange_kinematics_at`]) share within one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyFrames {
    /// Each body's joint coordinate (its rotation's cos and sin or its slide, c′ and c″).
    pub coordinates: [BodyCoordinate; BODIES],
    /// Pose of each body in the arm's base frame.
    pub pose: [Pose; BODIES],
    /// Pose of each body in its parent's frame (in the base frame for the first link).
    pub local: [Pose; BODIES],
    /// Length and barrel angle of each cylinder.
    pub triangles: [TriangleState; CYLINDERS],
}

impl Default for BodyFrames {
    /// Every body at its joint's zero in an identity pose: storage for [`ArmModel::frames_into`].
    fn default() -> Self {
        Self {
            coordinates: [BodyCoordinate::default(); BODIES],
            pose: [Pose::identity(); BODIES],
            local: [Pose::identity(); BODIES],
            triangles: [TriangleState::default(); CYLINDERS],
        }
    }
}

impl ArmModel {
    /// Builds the body tree; checks that the cylinders drive distinct joints in their joint planes.
    pub fn new(
        base: Pose,
        links: [Link; DOF],
        flange: Pose,
        cylinders: [Cylinder; CYLINDERS],
        gravity: Vector3<f64>,
    ) -> Result<Self, ModelError> {
        for (i, c) in cylinders.iter().enumerate() {
            if c.joint >= DOF || cylinders[..i].iter().any(|o| o.joint == c.joint) {
                return Err(ModelError {
                    cylinder: i,
                    reason: format!(
                        "joint {} is not a distinct joint index below {DOF}",
                        c.joint
                    ),
                });
            }
            if (c.triangle.barrel_pin.z - c.triangle.rod_pin.z).abs() > 1e-12 {
                return Err(ModelError {
                    cylinder: i,
                    reason: "barrel and rod pins must lie in one plane normal to the joint axis"
                        .into(),
                });
            }
        }
        let parent = |j: usize| if j == 0 { None } else { Some(j - 1) };
        let mut bodies = [TreeBody::new(
            None,
            Pose::identity(),
            Axis::RevoluteZ,
            0,
            RigidBody::massless(),
        ); BODIES];
        for (j, link) in links.iter().enumerate() {
            bodies[j] = TreeBody::new(parent(j), link.placement, Axis::RevoluteZ, j, link.body);
        }
        for (i, c) in cylinders.iter().enumerate() {
            let pin = Pose::new(Rotation3::identity(), c.triangle.barrel_pin);
            bodies[DOF + 2 * i] = TreeBody::new(
                parent(c.joint),
                links[c.joint].placement.compose(&pin),
                Axis::RevoluteZ,
                c.joint,
                c.barrel,
            );
            bodies[DOF + 2 * i + 1] = TreeBody::new(
                Some(DOF + 2 * i),
                Pose::identity(),
                Axis::PrismaticX,
                c.joint,
                c.rod,
            );
        }
        Ok(Self {
            base,
            links,
            flange,
            cylinders,
            gravity,
            bodies,
        })
    }

    /// `payload` (inertial parameters in the flange frame) described in the last link's frame.
    pub fn payload_in_last_link(&self, payload: &RigidBody) -> RigidBody {
        // in_frame takes the new frame's pose in the current one: the link's pose in the flange.
        let link_in_flange = self.flange.inverse();
        payload.in_frame(
            link_in_flange.rotation.matrix(),
            &link_in_flange.translation,
        )
    }

    /// This arm with `payload` (inertial parameters in the flange frame) welded to its last link.
    pub fn with_payload(&self, payload: &RigidBody) -> ArmModel {
        let payload = self.payload_in_last_link(payload);
        let mut links = self.links;
        links[DOF - 1].body = links[DOF - 1].body.combined(&payload);
        ArmModel::new(self.base, links, self.flange, self.cylinders, self.gravity)
            .expect("the cylinders were validated when this arm was built")
    }

    /// The rigid bodies in tree order (links, then barrel and rod of each cylinder).
    pub fn bodies(&self) -> &[TreeBody; BODIES] {
        &self.bodies
    }

    /// Joint coordinates of every body at `q` into `coords`, and the cylinders' triangles into
    /// `triangles` (every entry of both written): one sine and cosine per joint angle serve its
    /// link and its cylinder's triangle, whose barrel turns by the triangle's own direction.
    fn coordinates(
        &self,
        q: &JointVector,
        coords: &mut [BodyCoordinate; BODIES],
        triangles: &mut [TriangleState; CYLINDERS],
    ) {
        for j in 0..DOF {
            coords[j] = link_coordinate(q[j]);
        }
        for (i, cyl) in self.cylinders.iter().enumerate() {
            let link = &coords[cyl.joint];
            let t = cyl.triangle.at_turn(link.cos, link.sin);
            triangles[i] = t;
            coords[DOF + 2 * i] =
                BodyCoordinate::revolute(t.angle.cos, t.angle.sin, t.angle.d1, t.angle.d2);
            coords[DOF + 2 * i + 1] = BodyCoordinate::prismatic(&t.length);
        }
    }

    /// Poses, twists, accelerations and Jacobians of every body.
    pub fn motion(&self, q: &JointVector, qd: &JointVector, qdd: &JointVector) -> ArmMotion {
        let mut triangles = [TriangleState::default(); CYLINDERS];
        let mut coords = [BodyCoordinate::default(); BODIES];
        self.coordinates(q, &mut coords, &mut triangles);
        ArmMotion {
            tree: forward_pass(&self.bodies, &coords, qd, qdd),
            triangles,
        }
    }

    fn body_count(cylinders: bool) -> usize {
        if cylinders { BODIES } else { DOF }
    }

    /// Gravity's negative ("g up", as VDC writes it) in base axes.
    fn g_up_base(&self) -> Vector3<f64> {
        -(self.base.rotation.inverse() * self.gravity)
    }

    /// Every body's frame at `q`, composed from the base outwards as [`ArmModel::motion`]
    /// composes them (its poses bit for bit).
    pub fn frames(&self, q: &JointVector) -> BodyFrames {
        let mut f = BodyFrames::default();
        self.frames_into(q, &mut f);
        f
    }

    /// [`ArmModel::frames`] written into `f` (every field): a controller that keeps its frames
    /// from tick to tick neither clears them nor moves 3 kB out of a return.
    pub fn frames_into(&self, q: &JointVector, f: &mut BodyFrames) {
        self.coordinates(q, &mut f.coordinates, &mut f.triangles);
        for (b, body) in self.bodies.iter().enumerate() {
            let local = body.axis.moved(&body.placement, &f.coordinates[b]);
            f.pose[b] = match body.parent {
                Some(p) => f.pose[p].compose(&local),
                None => local,
            };
            f.local[b] = local;
        }
    }

    /// The forward recursion of §1.6 for the controller: every body's twist ^B V at (q, q̇) and its
    /// required twist ^B V_r = ^A U_Bᵀ ^A V_r + s c′ q̇_r for the required rates `qr`, in one pass
    /// without Jacobians, over the bodies' `frames` at q. Returns (V, V_r).
    pub fn velocities(
        &self,
        frames: &BodyFrames,
        qd: &JointVector,
        qr: &JointVector,
    ) -> ([Twist; BODIES], [Twist; BODIES]) {
        let mut twist = [Twist::zeros(); BODIES];
        let mut required = [Twist::zeros(); BODIES];
        self.velocities_into(frames, qd, qr, &mut twist, &mut required);
        (twist, required)
    }

    /// [`ArmModel::velocities`] written into `twist` and `required` (every entry).
    pub fn velocities_into(
        &self,
        frames: &BodyFrames,
        qd: &JointVector,
        qr: &JointVector,
        twist: &mut [Twist; BODIES],
        required: &mut [Twist; BODIES],
    ) {
        for (b, body) in self.bodies.iter().enumerate() {
            let c = frames.coordinates[b];
            let s = body.axis.unit();
            let (v, vr) = match body.parent {
                Some(p) => (
                    twist_in_frame(&frames.local[b], &twist[p]),
                    twist_in_frame(&frames.local[b], &required[p]),
                ),
                None => (Twist::zeros(), Twist::zeros()),
            };
            twist[b] = v + s * (c.d1 * qd[body.joint]);
            required[b] = vr + s * (c.d1 * qr[body.joint]);
        }
    }

    /// Each link's frame in the arm's base frame at `q`: the links alone (the cylinder bodies hang
    /// off the chain), composed as [`ArmModel::motion`] composes them, so the poses are its poses
    /// bit for bit without its Jacobian per body.
    fn link_frames(&self, q: &JointVector) -> [Pose; DOF] {
        let mut link = [Pose::identity(); DOF];
        for (j, body) in self.bodies[..DOF].iter().enumerate() {
            let local = body.axis.moved(&body.placement, &link_coordinate(q[j]));
            link[j] = if j == 0 {
                local
            } else {
                link[j - 1].compose(&local)
            };
        }
        link
    }

    /// Pose of the flange in the world.
    pub fn flange_pose(&self, q: &JointVector) -> Pose {
        self.base
            .compose(&self.link_frames(q)[DOF - 1])
            .compose(&self.flange)
    }

    /// World pose of each link's frame at `q` (the first [`DOF`] of [`ArmModel::body_poses`]).
    pub fn link_poses(&self, q: &JointVector) -> [Pose; DOF] {
        self.link_frames(q).map(|p| self.base.compose(&p))
    }

    /// World pose of every body frame at `q`.
    pub fn body_poses(&self, q: &JointVector) -> [Pose; BODIES] {
        let m = self.motion(q, &JointVector::zeros(), &JointVector::zeros());
        m.tree.pose.map(|p| self.base.compose(&p))
    }

    /// Flange Jacobian in flange axes: rows [v; ω] of the flange origin.
    pub fn jacobian_flange(&self, q: &JointVector) -> Jacobian {
        let m = self.motion(q, &JointVector::zeros(), &JointVector::zeros());
        self.flange.u().transpose() * m.tree.jacobian[DOF - 1]
    }

    /// Flange Jacobian in world axes: rows [v; ω] of the flange origin.
    pub fn jacobian_world(&self, q: &JointVector) -> Jacobian {
        let (pose, jacobian) = self.flange_kinematics(q);
        Self::to_world(&pose, &jacobian)
    }

    /// The flange's world pose and its Jacobian in flange axes from one forward pass (the IK needs
    /// both at every tick; a tick's own frames give them with [`ArmModel::flange_kinematics_at`]).
    ///
    /// Only the links matter here (the cylinder bodies hang off the chain), and column k is joint
    /// k's unit twist moved to the flange: ^F U_kᵀ s_k.
    pub fn flange_kinematics(&self, q: &JointVector) -> (Pose, Jacobian) {
        self.flange_of(&self.link_frames(q))
    }

    /// [`ArmModel::flange_kinematics`] from the bodies' `frames` at q, computed once for the
    /// whole tick: the same numbers, bit for bit.
    pub fn flange_kinematics_at(&self, frames: &BodyFrames) -> (Pose, Jacobian) {
        self.flange_of(&frames.pose[..DOF])
    }

    /// The flange's world pose and flange-axes Jacobian from the links' frames in the base.
    fn flange_of(&self, link: &[Pose]) -> (Pose, Jacobian) {
        let flange = link[DOF - 1].compose(&self.flange);
        // ^F U_kᵀ s_k from the frames' axes and origins: link k turns about its z axis z_k through
        // its origin p_k, so its column is [z_k × (p_F − p_k); z_k] in base axes, turned into
        // flange axes (about 40 flops, where the inverse, compose and twist move took 150).
        let to_flange = flange.rotation.inverse();
        let mut jacobian = Jacobian::zeros();
        for (j, l) in link.iter().enumerate() {
            let z = l.rotation.matrix().column(2).into_owned();
            let v = z.cross(&(flange.translation - l.translation));
            jacobian.set_column(j, &join(&(to_flange * v), &(to_flange * z)));
        }
        (self.base.compose(&flange), jacobian)
    }

    /// A flange-axes Jacobian in world axes, for the flange at `pose`.
    pub fn to_world(pose: &Pose, jacobian: &Jacobian) -> Jacobian {
        let r = *pose.rotation.matrix();
        let mut rot = nalgebra::Matrix6::zeros();
        rot.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        rot.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
        rot * jacobian
    }

    /// Joint-space mass matrix, with or without the cylinder bodies.
    pub fn mass_matrix(&self, q: &JointVector, cylinders: bool) -> JointMatrix {
        let m = self.motion(q, &JointVector::zeros(), &JointVector::zeros());
        mass_matrix(&self.bodies, &m.tree, Self::body_count(cylinders))
    }

    /// Joint torques `M(q) q̈ + h(q, q̇)` (gravity included) for a free arm.
    pub fn inverse_dynamics(
        &self,
        q: &JointVector,
        qd: &JointVector,
        qdd: &JointVector,
        cylinders: bool,
    ) -> JointVector {
        let m = self.motion(q, qd, qdd);
        generalized_force(
            &self.bodies,
            &m.tree,
            &self.g_up_base(),
            Self::body_count(cylinders),
        )
    }

    /// Gravity torques `G(q)`.
    pub fn gravity_torques(&self, q: &JointVector, cylinders: bool) -> JointVector {
        self.inverse_dynamics(q, &JointVector::zeros(), &JointVector::zeros(), cylinders)
    }

    /// Mass matrix, bias, flange Jacobian and flange motion at (q, q̇). The plant needs them in
    /// every derivative, so they come from the recursive algorithms of [`tree_positions`] and
    /// [`tree_velocities`] (CRBA and RNEA) rather than from [`ArmModel::motion`] with its Jacobian
    /// per body; both agree to rounding. [`ArmModel::positions`] then [`ArmModel::terms_at`].
    pub fn terms(&self, q: &JointVector, qd: &JointVector) -> ArmTerms {
        let mut p = ArmPositions::default();
        self.positions(q, &mut p);
        self.terms_at(&p, qd)
    }

    /// The part of [`ArmModel::terms`] that depends on the angles `q` alone, written into `out`:
    /// an integrator whose stages share their angles computes it once for them.
    pub fn positions(&self, q: &JointVector, out: &mut ArmPositions) {
        let mut coords = [BodyCoordinate::default(); BODIES];
        self.coordinates(q, &mut coords, &mut out.triangles);
        tree_positions(&self.bodies, &coords, DOF - 1, &mut out.tree);
        self.flange_positions(out);
    }

    /// The flange's pose and Jacobian of `out`, from its tree's.
    fn flange_positions(&self, out: &mut ArmPositions) {
        out.flange = out.tree.pose.compose(&self.flange);
        for (k, col) in out.tree.jacobian.column_iter().enumerate() {
            out.jacobian
                .set_column(k, &twist_in_frame(&out.flange, &col.into_owned()));
        }
        out.flange_pose = self.base.compose(&out.flange);
    }

    /// [`ArmModel::terms`] at the angles of `positions` and the rates `qd`.
    pub fn terms_at(&self, positions: &ArmPositions, qd: &JointVector) -> ArmTerms {
        let p = positions;
        let v = self.rate_terms(p, qd);
        ArmTerms {
            mass: p.tree.mass,
            bias: v.bias,
            jacobian: p.jacobian,
            flange_bias_acceleration: v.flange_bias_acceleration,
            flange_twist: v.flange_twist,
            flange_pose: p.flange_pose,
            triangles: p.triangles,
        }
    }

    /// The rate-dependent part of [`ArmModel::terms`] at the angles of `positions`.
    pub fn rate_terms(&self, positions: &ArmPositions, qd: &JointVector) -> ArmRateTerms {
        let v = tree_velocities(&self.bodies, &positions.tree, qd, &self.g_up_base());
        positions.rate_terms(&v)
    }

    /// The two arms side by side, when their trees have one structure (for every body the same
    /// parent, joint, axis and kind of placement and inertia, as an arm and its mirror image
    /// have).
    pub fn side_by_side<'a>(arms: [&'a ArmModel; 2]) -> Option<ArmPair<'a>> {
        same_structure(&arms[0].bodies, &arms[1].bodies).then_some(ArmPair(arms))
    }

    /// The end of link `j`'s segment in its own frame (its start is the frame's origin): the next
    /// joint's origin, the flange's for the last link. The clearance checks and the URDF's
    /// collision geometry put the link's capsule along it.
    pub fn segment_end(&self, j: usize) -> Vector3<f64> {
        if j + 1 < DOF {
            self.links[j + 1].placement.translation
        } else {
            self.flange.translation
        }
    }

    /// Pin-to-pin length, dl/dq (the lever arm) and d²l/dq² of each cylinder at `q`.
    pub fn cylinder_lengths(&self, q: &JointVector) -> [Coordinate; CYLINDERS] {
        self.cylinder_triangles(q).map(|t| t.length)
    }

    /// Each cylinder's triangle at its joint's angle in `q`.
    pub fn cylinder_triangles(&self, q: &JointVector) -> [TriangleState; CYLINDERS] {
        self.cylinders.map(|c| c.triangle.at(q[c.joint]))
    }
}

/// A link's coordinate: its joint angle, turning it one to one.
fn link_coordinate(q: f64) -> BodyCoordinate {
    let (s, c) = crate::angle::sin_cos(q);
    BodyCoordinate::revolute(c, s, 1.0, 0.0)
}

/// The reflection S = diag(−1, 1, 1) in the plane x = 0.
fn reflect() -> nalgebra::Matrix3<f64> {
    nalgebra::Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, 1.0))
}

/// A body's inertial parameters after the change of frame `d` (a signed axis permutation).
fn remap_body(b: &RigidBody, d: &nalgebra::Matrix3<f64>) -> RigidBody {
    RigidBody {
        mass: b.mass,
        com: d * b.com,
        inertia: d * b.inertia * d,
    }
}

impl ArmModel {
    /// The mirror image of this arm in the world plane x = 0.
    ///
    /// Every frame T becomes S T S (S = diag(−1, 1, 1)), so each stays right-handed; because a
    /// reflection reverses the sense of every rotation, each joint angle changes sign:
    /// `mirrored.flange_pose(−q) = S · flange_pose(q) · S`, with the limits negated and swapped.
    /// A cylinder's barrel frame is defined by its pins (x towards the rod pin), which turns the
    /// mirrored frame by π about z: its bodies are re-expressed with D = diag(1, −1, 1).
    /// Gravity belongs to the world, which both arms share: it is not mirrored.
    pub fn mirrored(&self) -> ArmModel {
        let s = reflect();
        let d = nalgebra::Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
        let links = self.links.map(|l| Link {
            placement: l.placement.mirrored(),
            body: remap_body(&l.body, &s),
            lower: -l.upper,
            upper: -l.lower,
        });
        let cylinders = self.cylinders.map(|c| Cylinder {
            joint: c.joint,
            triangle: Triangle {
                barrel_pin: s * c.triangle.barrel_pin,
                rod_pin: s * c.triangle.rod_pin,
            },
            length_at_zero_stroke: c.length_at_zero_stroke,
            barrel: remap_body(&c.barrel, &d),
            rod: remap_body(&c.rod, &d),
        });
        ArmModel::new(
            self.base.mirrored(),
            links,
            self.flange.mirrored(),
            cylinders,
            self.gravity,
        )
        .expect("the mirror image of a valid arm is valid")
    }
}
