//! The machine as rapier bodies and joints, and the engine-neutral state written to and read from
//! them.

use crate::clearance::signed_distance;
use crate::convert::{from_pose, from_rotation, from_vec, to_matrix, to_pose, to_rotation, to_vec};
use crate::settings::RapierSettings;
use crate::surroundings::Surroundings;
use dualarm_model::machine::{ArmSetup, Drive};
use dualarm_model::{DOF, JointVector, Pose, RigidBody, Twist, Wrench};
use dualarm_plant::environment::Contact;
use dualarm_plant::model::PlantModel;
use dualarm_plant::state::ObjectState;
use nalgebra::Vector3;
use rapier3d_f64::prelude::*;
use std::f64::consts::FRAC_PI_2;

/// One arm's bodies: its links in order, and the multibody joint that moves each.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ArmBodies {
    links: [RigidBodyHandle; DOF],
    joints: [MultibodyJointHandle; DOF],
}

/// The rapier world of the dual-arm machine.
pub(crate) struct World {
    physics: PhysicsWorld,
    arms: [ArmBodies; 2],
    object: RigidBodyHandle,
    grasps: [ImpulseJointHandle; 2],
    /// The length of one solver substep (s): a joint's impulse over it is its force.
    substep: f64,
    /// The object's collision shape, and each support's.
    object_collider: ColliderHandle,
    supports: Vec<ColliderHandle>,
    /// The time a contact's impulse is accumulated over (s): its force is the impulse over it.
    contact_impulse_time: f64,
}

/// rapier 0.36 derives `Clone` for every set a step reads and writes (bodies, colliders, both
/// joint sets, the islands, the broad and narrow phases with their contact manifolds and
/// warm-start impulses, the CCD solver's cache), and not for its two pipelines, which hold only
/// the scratch buffers of a step (and a memo the joint set re-primes on a pipeline's first
/// step). The copy therefore clones the sets and starts new pipelines.
impl Clone for World {
    fn clone(&self) -> Self {
        let p = &self.physics;
        Self {
            physics: PhysicsWorld {
                gravity: p.gravity,
                integration_parameters: p.integration_parameters,
                physics_pipeline: PhysicsPipeline::new(),
                collision_pipeline: CollisionPipeline::new(),
                islands: p.islands.clone(),
                broad_phase: p.broad_phase.clone(),
                narrow_phase: p.narrow_phase.clone(),
                bodies: p.bodies.clone(),
                colliders: p.colliders.clone(),
                impulse_joints: p.impulse_joints.clone(),
                multibody_joints: p.multibody_joints.clone(),
                soft_bodies: p.soft_bodies.clone(),
                ccd_solver: p.ccd_solver.clone(),
            },
            arms: self.arms,
            object: self.object,
            grasps: self.grasps,
            substep: self.substep,
            object_collider: self.object_collider,
            supports: self.supports.clone(),
            contact_impulse_time: self.contact_impulse_time,
        }
    }
}

/// rapier's revolute joint turns about its frames' x axis, ours about z: each joint frame is
/// turned by this rotation (x onto z), which leaves the angle as it is.
fn x_onto_z() -> Pose {
    Pose::new(
        nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), -FRAC_PI_2),
        Vector3::zeros(),
    )
}

fn mass_properties(b: &RigidBody) -> MassProperties {
    MassProperties::with_inertia_matrix(to_vec(&b.com), b.mass, to_matrix(&b.inertia))
}

/// A dynamic body that behaves as a plant's must: no damping, never asleep.
fn plant_body(pose: &Pose, body: &RigidBody) -> RigidBodyBuilder {
    RigidBodyBuilder::dynamic()
        .pose(to_pose(pose))
        .additional_mass_properties(mass_properties(body))
        .linear_damping(0.0)
        .angular_damping(0.0)
        .can_sleep(false)
}

impl World {
    /// Builds both arms at the joint angles `q`, the object at `object`, the welds, and the
    /// object's shape with the supports around it.
    pub(crate) fn new(
        model: &PlantModel,
        q: &[JointVector; 2],
        object: &ObjectState,
        settings: &RapierSettings,
        surroundings: &Surroundings,
    ) -> Self {
        let mut physics = PhysicsWorld::new();
        physics.gravity = to_vec(&model.gravity());
        let p = &mut physics.integration_parameters;
        p.dt = settings.step;
        p.num_solver_iterations = settings.solver_iterations;
        p.num_internal_pgs_iterations = settings.pgs_iterations;
        // A game's tolerances, undone: millimetre contact needs a slop far below 5 mm, and a
        // plant has no speed limit.
        p.normalized_allowed_linear_error = 1e-6;
        p.normalized_max_linear_velocity = f64::MAX;
        // Coulomb friction at every contact point, not the game default's one cone per four
        // points and a twist constraint.
        p.friction_model = FrictionModel::Coulomb;
        // A held load is steady: each step starts from the last one's joint impulses.
        p.warmstart_joints = true;
        let turn = x_onto_z();
        let arms = [0, 1].map(|i| {
            let arm = &model.arms[i].model;
            let poses = arm.body_poses(&q[i]);
            let base = physics
                .bodies
                .insert(RigidBodyBuilder::fixed().pose(to_pose(&arm.base)));
            let mut parent = base;
            let mut links = [base; DOF];
            let mut joints = [MultibodyJointHandle::invalid(); DOF];
            for (j, link) in arm.links.iter().enumerate() {
                let handle = physics.bodies.insert(plant_body(&poses[j], &link.body));
                let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                    .local_frame1(to_pose(&link.placement.compose(&turn)))
                    .local_frame2(to_pose(&turn))
                    .contacts_enabled(false)
                    .build();
                joints[j] = physics
                    .multibody_joints
                    .insert(parent, handle, joint, true)
                    .expect("a chain of new bodies has no loop");
                links[j] = handle;
                parent = handle;
            }
            ArmBodies { links, joints }
        });
        let pose_o = Pose::new(object.orientation.to_rotation_matrix(), object.position);
        let object_handle = physics
            .bodies
            .insert(plant_body(&pose_o, &model.object.body));
        let grasps = [0, 1].map(|i| {
            let weld = FixedJointBuilder::new()
                .local_frame1(to_pose(&model.arms[i].model.flange))
                .local_frame2(to_pose(model.object.grasp(i)))
                .contacts_enabled(false);
            physics
                .impulse_joints
                .insert(arms[i].links[DOF - 1], object_handle, weld, true)
        });
        // The pair's coefficients are the larger of the two: the supports' own.
        let half = surroundings.object_size * 0.5;
        let object_collider = physics.colliders.insert_with_parent(
            ColliderBuilder::cuboid(half.x, half.y, half.z)
                .density(0.0)
                .friction(0.0)
                .friction_combine_rule(CoefficientCombineRule::Max)
                .restitution(0.0)
                .restitution_combine_rule(CoefficientCombineRule::Max),
            object_handle,
            &mut physics.bodies,
        );
        let supports = surroundings
            .supports
            .iter()
            .map(|s| {
                let body = physics
                    .bodies
                    .insert(RigidBodyBuilder::fixed().translation(to_vec(&s.center)));
                let half = s.size * 0.5;
                physics.colliders.insert_with_parent(
                    ColliderBuilder::cuboid(half.x, half.y, half.z)
                        .friction(s.friction)
                        .friction_combine_rule(CoefficientCombineRule::Max)
                        .restitution(s.restitution)
                        .restitution_combine_rule(CoefficientCombineRule::Max),
                    body,
                    &mut physics.bodies,
                )
            })
            .collect();
        let mut world = Self {
            physics,
            arms,
            object: object_handle,
            grasps,
            substep: settings.step / settings.solver_iterations as f64,
            object_collider,
            supports,
            contact_impulse_time: settings.step,
        };
        for (i, arm) in arms.iter().enumerate() {
            let mb = world.multibody_mut(arm);
            // rapier damps every free angular joint axis by 0.1 by default.
            mb.damping_mut().fill(0.0);
            world.set_joints(i, &q[i], &JointVector::zeros());
        }
        world.set_object(object, &model.object.body);
        world
    }

    fn multibody_mut(&mut self, arm: &ArmBodies) -> &mut Multibody {
        self.physics
            .multibody_joints
            .get_mut(arm.joints[0])
            .expect("the arm's joints are in the set")
            .0
    }

    fn multibody(&self, arm: usize) -> &Multibody {
        self.physics
            .multibody_joints
            .get(self.arms[arm].joints[0])
            .expect("the arm's joints are in the set")
            .0
    }

    /// Arm `arm`'s joint angles and rates.
    pub(crate) fn joints(&self, arm: usize) -> (JointVector, JointVector) {
        let mb = self.multibody(arm);
        let v = mb.generalized_velocity();
        let mut q = JointVector::zeros();
        let mut qd = JointVector::zeros();
        for (j, handle) in self.arms[arm].joints.iter().enumerate() {
            let (_, id) = self
                .physics
                .multibody_joints
                .get(*handle)
                .expect("the arm's joints are in the set");
            let link = mb.link(id).expect("a joint's link is in its multibody");
            // The free angular coordinate about the joint's x axis.
            q[j] = link.joint.coords()[3];
            qd[j] = v[link.assembly_id()];
        }
        (q, qd)
    }

    /// Sets arm `arm`'s joint angles and rates, and its links' poses from them.
    pub(crate) fn set_joints(&mut self, arm: usize, q: &JointVector, qd: &JointVector) {
        let handles = self.arms[arm];
        let ids = handles.joints.map(|h| {
            self.physics
                .multibody_joints
                .get(h)
                .expect("the arm's joints are in the set")
                .1
        });
        let (mbs, bodies) = (&mut self.physics.multibody_joints, &mut self.physics.bodies);
        let mb = mbs
            .get_mut(handles.joints[0])
            .expect("the arm's joints are in the set")
            .0;
        for (j, id) in ids.iter().enumerate() {
            let link = mb
                .link_mut(*id)
                .expect("a joint's link is in its multibody");
            let now = link.joint.coords()[3];
            link.joint.apply_displacement(&[q[j] - now]);
            let at = link.assembly_id();
            mb.generalized_velocity_mut()[at] = qd[j];
        }
        mb.forward_kinematics(bodies, true);
        mb.update_rigid_bodies(bodies, true);
    }

    /// The object's pose and twist ({O} axes).
    pub(crate) fn object(&self) -> ObjectState {
        let rb = &self.physics.bodies[self.object];
        let pose = from_pose(rb.position());
        let omega = from_vec(rb.angvel());
        // rapier's linear velocity is the centre of mass's.
        let v_com = from_vec(rb.linvel());
        let v_o = v_com + omega.cross(&(pose.translation - from_vec(rb.center_of_mass())));
        let rt = pose.rotation.inverse();
        let (v, w) = (rt * v_o, rt * omega);
        ObjectState {
            position: pose.translation,
            orientation: from_rotation(rb.position().rotation),
            twist: Twist::new(v.x, v.y, v.z, w.x, w.y, w.z),
        }
    }

    /// Sets the object's pose and twist, and its inertial parameters `body` (in {O}).
    pub(crate) fn set_object(&mut self, o: &ObjectState, body: &RigidBody) {
        let rb = &mut self.physics.bodies[self.object];
        rb.set_additional_mass_properties(mass_properties(body), true);
        // Now, not at the next step: the twist below is set about the new centre of mass.
        rb.recompute_mass_properties_from_colliders(&self.physics.colliders);
        let r = o.orientation.to_rotation_matrix();
        rb.set_position(
            rapier3d_f64::math::Pose::from_parts(to_vec(&o.position), to_rotation(&o.orientation)),
            true,
        );
        let omega = r * o.twist.fixed_rows::<3>(3).into_owned();
        let v_o = r * o.twist.fixed_rows::<3>(0).into_owned();
        let v_com = v_o + omega.cross(&(r * body.com));
        rb.set_linvel(to_vec(&v_com), true);
        rb.set_angvel(to_vec(&omega), true);
    }

    /// Clears the forces of the last step and applies each actuator's `net` force (or torque)
    /// along its stroke to the links it joins: a cylinder's as equal and opposite forces along
    /// its pin line at the pins, a vane's as equal and opposite torques about the joint axis.
    pub(crate) fn apply_actuators(&mut self, arm: usize, setup: &ArmSetup, net: &[f64; DOF]) {
        let links = self.arms[arm].links;
        let bodies = &mut self.physics.bodies;
        for h in links {
            bodies[h].reset_forces(false);
            bodies[h].reset_torques(false);
        }
        let base = setup.model.base;
        for j in 0..DOF {
            let inboard = if j == 0 {
                base
            } else {
                from_pose(bodies[links[j - 1]].position())
            };
            // The joint's frame before its rotation, fixed to the inboard link.
            let joint_frame = inboard.compose(&setup.model.links[j].placement);
            match setup.actuators[j].drive {
                Drive::Cylinder { index } => {
                    let t = &setup.model.cylinders[index].triangle;
                    let outboard = from_pose(bodies[links[j]].position());
                    let a = joint_frame.transform_point(&t.barrel_pin);
                    let b = outboard.transform_point(&t.rod_pin);
                    let f = (b - a).normalize() * net[j];
                    bodies[links[j]].add_force_at_point(to_vec(&f), to_vec(&b), false);
                    if j > 0 {
                        bodies[links[j - 1]].add_force_at_point(to_vec(&-f), to_vec(&a), false);
                    }
                }
                Drive::Rotary { .. } => {
                    let tau = joint_frame.rotation * Vector3::z() * net[j];
                    bodies[links[j]].add_torque(to_vec(&tau), false);
                    if j > 0 {
                        bodies[links[j - 1]].add_torque(to_vec(&-tau), false);
                    }
                }
            }
        }
    }

    /// Sets the Gauss–Seidel sweeps per solver substep.
    pub(crate) fn set_pgs_iterations(&mut self, n: usize) {
        self.physics
            .integration_parameters
            .num_internal_pgs_iterations = n;
    }

    /// One rapier step.
    pub(crate) fn step(&mut self) {
        self.physics.step();
    }

    /// The supports' contact with the object over the last step, and the object's distance to
    /// the nearest of them now.
    pub(crate) fn contact(&self) -> Contact {
        if self.supports.is_empty() {
            return Contact::NONE;
        }
        let (mut normal, mut friction, mut gap) = (0.0, 0.0, f64::INFINITY);
        let object = &self.physics.colliders[self.object_collider];
        for &support in &self.supports {
            if let Some(pair) = self
                .physics
                .narrow_phase
                .contact_pair(self.object_collider, support)
            {
                for m in pair.solver_manifolds() {
                    normal += m.points.iter().map(|p| p.data.impulse).sum::<f64>();
                    // One tangent basis per manifold (its normal's): the impulses add there.
                    let t = m.points.iter().fold([0.0; 2], |a, p| {
                        [
                            a[0] + p.data.tangent_impulse[0],
                            a[1] + p.data.tangent_impulse[1],
                        ]
                    });
                    friction += t[0].hypot(t[1]);
                }
            }
            let s = &self.physics.colliders[support];
            let d = signed_distance(object.position(), object.shape(), s.position(), s.shape());
            gap = f64::min(gap, d);
        }
        Contact {
            normal_force: normal.abs() / self.contact_impulse_time,
            friction_force: friction / self.contact_impulse_time,
            gap,
        }
    }

    /// ^{Ti}F: the wrench arm `i`'s weld applied to the object over the last solver substep, at
    /// {Ti}, in {Ti} axes (the impulse of that substep over its length).
    pub(crate) fn grasp_wrench(&self, i: usize) -> Wrench {
        let joint = self
            .physics
            .impulse_joints
            .get(self.grasps[i])
            .expect("the welds are in the set");
        let i = &joint.impulses;
        -Wrench::new(i[0], i[1], i[2], 0.5 * i[3], 0.5 * i[4], 0.5 * i[5]) / self.substep
    }
}
