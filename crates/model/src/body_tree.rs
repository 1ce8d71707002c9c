//! The arm as a tree of rigid bodies whose joint coordinates are functions of one joint angle.
//!
//! Each body hangs from its parent through a fixed placement and a one-axis joint: a rotation about
//! the body's z axis or a translation along its x axis. The joint coordinate c is a function of one
//! arm joint angle q_k: c = q_k for a link, and for the bodies of a cylinder closed chain the
//! triangle's barrel angle ψ(q_k) and cylinder length l(q_k) (docs/theory.md §1.7). The velocity recursion of
//! docs/theory.md §1.6 then covers open and closed chains alike:
//! ```text
//! ^B V = ^A U_Bᵀ ^A V + s c′ q̇_k
//! ^B a = ^A U_Bᵀ ^A a + s (c′ q̈_k + c″ q̇_k²) + (^B V ×) s c′ q̇_k
//! ```
//! with s = z_τ or x_f, and a the body-frame derivative of the twist (the V̇ of §1.3).
//!
//! [`forward_pass`] follows it literally, with a Jacobian per body; [`tree_positions`] and [`tree_velocities`] get the mass
//! matrix and bias a simulator needs in every derivative from the recursive algorithms instead.

use crate::lanes::{self, Lanes, Mat3, Vec3, Vec6};
use crate::rigid_body::RigidBody;
use crate::spatial::{Pose, Twist, Wrench, join, split};
use nalgebra::{Matrix3, Rotation3, SMatrix, SVector, Vector3};

/// Number of arm joints.
pub const DOF: usize = 7;

/// A 6 × 7 Jacobian: body twist per unit joint rate.
pub type Jacobian = SMatrix<f64, 6, DOF>;

/// A joint-space vector (angles, rates, torques).
pub type JointVector = SVector<f64, DOF>;

/// A joint-space matrix.
pub type JointMatrix = SMatrix<f64, DOF, DOF>;

/// The axis and kind of a body's joint to its parent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Axis {
    /// Rotation about the body frame's z axis (z_τ).
    RevoluteZ,
    /// Translation along the body frame's x axis (x_f).
    PrismaticX,
}

impl Axis {
    pub(crate) fn unit(self) -> Twist {
        match self {
            Axis::RevoluteZ => Twist::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
            Axis::PrismaticX => Twist::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        }
    }

    /// `frame` moved by the joint at coordinate `c`, from the motion's structure: a rotation about z
    /// mixes the first two columns, a translation along x moves the origin along the first.
    pub(crate) fn moved(self, frame: &Pose, c: &BodyCoordinate) -> Pose {
        let r = frame.rotation.matrix();
        let (x, y) = (r.column(0).into_owned(), r.column(1).into_owned());
        match self {
            Axis::RevoluteZ => {
                let (s, cos) = (c.sin, c.cos);
                let rotation =
                    Matrix3::from_columns(&[x * cos + y * s, y * cos - x * s, r.column(2).into()]);
                Pose::new(
                    Rotation3::from_matrix_unchecked(rotation),
                    frame.translation,
                )
            }
            Axis::PrismaticX => Pose::new(frame.rotation, frame.translation + x * c.value),
        }
    }
}

/// The value of a joint coordinate and its first two derivatives with respect to q_k.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Coordinate {
    /// c(q_k).
    pub value: f64,
    /// dc/dq_k.
    pub d1: f64,
    /// d²c/dq_k².
    pub d2: f64,
}

/// A body's joint coordinate c(q_k) at one q as the tree uses it: a revolute body's rotation
/// (cos c, sin c), a prismatic body's value, and c′, c″ for both. The sine and cosine come from
/// whoever knows them cheapest: a link shares its joint's with the triangle of the cylinder that
/// drives it, and a barrel's are its triangle's d / l, with no angle formed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyCoordinate {
    /// c of a prismatic body (unused by a revolute one).
    pub value: f64,
    /// cos c of a revolute body (unused by a prismatic one).
    pub cos: f64,
    /// sin c of a revolute body (unused by a prismatic one).
    pub sin: f64,
    /// dc/dq_k.
    pub d1: f64,
    /// d²c/dq_k².
    pub d2: f64,
}

impl Default for BodyCoordinate {
    /// A revolute body at c = 0 with c′ = 1: a link at its joint's zero.
    fn default() -> Self {
        Self::revolute(1.0, 0.0, 1.0, 0.0)
    }
}

impl BodyCoordinate {
    /// A revolute body turned by the angle whose cosine and sine are given.
    pub fn revolute(cos: f64, sin: f64, d1: f64, d2: f64) -> Self {
        Self {
            value: 0.0,
            cos,
            sin,
            d1,
            d2,
        }
    }

    /// A prismatic body at coordinate `c`.
    pub fn prismatic(c: &Coordinate) -> Self {
        Self {
            value: c.value,
            cos: 1.0,
            sin: 0.0,
            d1: c.d1,
            d2: c.d2,
        }
    }
}

/// The motion of every body at one state: poses, twists, velocity-product accelerations and
/// Jacobians, all in each body's own frame.
#[derive(Clone, Debug)]
pub struct TreeMotion<const N: usize> {
    /// Pose of each body in the arm's base frame.
    pub pose: [Pose; N],
    /// Pose of each body in its parent's frame (in the base frame for a body hanging from it).
    pub local: [Pose; N],
    /// Body twist ^B V.
    pub twist: [Twist; N],
    /// Body-frame acceleration ^B a (with the given joint accelerations).
    pub accel: [Twist; N],
    /// Body Jacobian: ^B V = J q̇.
    pub jacobian: [Jacobian; N],
}

/// V × m for motion vectors in [v; ω] order: (V×) = [ω× v×; 0 ω×], applied without forming it.
pub fn motion_cross(v: &Twist, m: &Twist) -> Twist {
    let (lin, ang) = split(v);
    let (m_lin, m_ang) = split(m);
    join(&(ang.cross(&m_lin) + lin.cross(&m_ang)), &ang.cross(&m_ang))
}

/// V ×* F for a force vector: (V×*) = −(V×)ᵀ = [ω× 0; v× ω×].
pub fn force_cross(v: &Twist, f: &Wrench) -> Wrench {
    let (lin, ang) = split(v);
    let (force, moment) = split(f);
    join(
        &ang.cross(&force),
        &(lin.cross(&force) + ang.cross(&moment)),
    )
}

/// ^B V = ^A U_Bᵀ ^A V for `pose` = ^A T_B, from the structure of U (§1.2) instead of a 6 × 6
/// product: v_B = Rᵀ(v_A + ω_A × r), ω_B = Rᵀ ω_A.
pub fn twist_in_frame(pose: &Pose, v: &Twist) -> Twist {
    let (lin, ang) = split(v);
    let rt = pose.rotation.inverse();
    join(&(rt * (lin + ang.cross(&pose.translation))), &(rt * ang))
}

/// ^A F = ^A U_B ^B F for `pose` = ^A T_B (the same wrench, moved from B to A), from the structure
/// of U (§1.2): f_A = R f_B, m_A = R m_B + r × f_A.
pub fn wrench_to_parent(pose: &Pose, f: &Wrench) -> Wrench {
    let (force, moment) = split(f);
    let force_a = pose.rotation * force;
    join(
        &force_a,
        &(pose.rotation * moment + pose.translation.cross(&force_a)),
    )
}

/// One body of the tree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TreeBody {
    /// Index of the parent body; `None` for a body hanging from the base.
    pub parent: Option<usize>,
    /// Fixed pose of the joint frame in the parent body's frame.
    pub placement: Pose,
    /// The joint's axis and kind.
    pub axis: Axis,
    /// The arm joint q_k whose angle drives this body's coordinate.
    pub joint: usize,
    /// Inertial parameters in the body frame.
    pub inertia: RigidBody,
    /// The placement's rotation as a signed permutation of axes, when it is one (every joint
    /// frame of the shipped arms is turned by multiples of 90°): composing with it then moves and
    /// negates columns instead of multiplying 3 × 3 matrices.
    quarter_turn: Option<SignedPermutation>,
    /// Whether the placement is the identity (a rod's joint frame is its barrel's, free to
    /// slide): the body's frame is then its parent's pose itself.
    unplaced: bool,
    /// Whether the body's axes are principal (its inertia matrix diagonal, as every body of the
    /// shipped arms has it): its spatial inertia in the base then takes fewer products.
    principal: bool,
}

/// A body's [`TreeBody::structure`]: its parent and joint, its axis, its placement's quarter-turn
/// axes (their signs are numbers, free to differ) and whether it has none, and whether its inertia
/// is principal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct BodyStructure {
    parent: Option<usize>,
    joint: usize,
    axis: Axis,
    quarter_turn: Option<[usize; 3]>,
    unplaced: bool,
    principal: bool,
}

/// A rotation whose column j is `signs[j]` times the unit vector of axis `axes[j]`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct SignedPermutation {
    axes: [usize; 3],
    signs: [f64; 3],
}

impl SignedPermutation {
    /// The signed permutation within 1e-12 of `r`, if there is one: a rotation given through
    /// angles of exactly 90° carries their cosines' rounding (6e-17), which this drops.
    fn near(r: &Rotation3<f64>) -> Option<Self> {
        let m = r.matrix();
        let mut axes = [0; 3];
        let mut signs = [0.0; 3];
        for j in 0..3 {
            let col = m.column(j);
            let k = col.iamax();
            if (col[k].abs() - 1.0).abs() > 1e-12 || (0..3).any(|i| i != k && col[i].abs() > 1e-12)
            {
                return None;
            }
            axes[j] = k;
            signs[j] = col[k].signum();
        }
        Some(Self { axes, signs })
    }

    fn matrix(&self) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| {
            if i == self.axes[j] {
                self.signs[j]
            } else {
                0.0
            }
        })
    }
}

impl TreeBody {
    /// A body hanging from `parent` (`None`: the base) through `placement` and a joint about
    /// `axis` driven by arm joint `joint`. A placement within 1e-12 of a quarter-turn rotation is
    /// taken as that exact rotation.
    pub fn new(
        parent: Option<usize>,
        placement: Pose,
        axis: Axis,
        joint: usize,
        inertia: RigidBody,
    ) -> Self {
        let quarter_turn = SignedPermutation::near(&placement.rotation);
        let placement = match quarter_turn {
            Some(p) => Pose::new(
                Rotation3::from_matrix_unchecked(p.matrix()),
                placement.translation,
            ),
            None => placement,
        };
        let i = &inertia.inertia;
        Self {
            parent,
            placement,
            axis,
            joint,
            inertia,
            quarter_turn,
            unplaced: placement == Pose::identity(),
            principal: [i.m12, i.m13, i.m21, i.m23, i.m31, i.m32] == [0.0; 6],
        }
    }

    /// What a pass over the tree branches on at this body: trees equal in it body by body take
    /// one pass side by side.
    pub(crate) fn structure(&self) -> BodyStructure {
        BodyStructure {
            parent: self.parent,
            joint: self.joint,
            axis: self.axis,
            quarter_turn: self.quarter_turn.map(|t| t.axes),
            unplaced: self.unplaced,
            principal: self.principal,
        }
    }
}

/// Forward pass over bodies in topological order (parents before children).
///
/// `coords[b]` is body b's joint coordinate at the current q; `qd` and `qdd` the joint rates and
/// accelerations. Gravity is not included here.
pub fn forward_pass<const N: usize>(
    bodies: &[TreeBody; N],
    coords: &[BodyCoordinate; N],
    qd: &JointVector,
    qdd: &JointVector,
) -> TreeMotion<N> {
    let mut out = TreeMotion {
        pose: [Pose::identity(); N],
        local: [Pose::identity(); N],
        twist: [Twist::zeros(); N],
        accel: [Twist::zeros(); N],
        jacobian: [Jacobian::zeros(); N],
    };
    for (b, body) in bodies.iter().enumerate() {
        let c = coords[b];
        let local = body.axis.moved(&body.placement, &c);
        let (pose, v_parent, a_parent, j_parent) = match body.parent {
            Some(p) => (
                out.pose[p].compose(&local),
                out.twist[p],
                out.accel[p],
                out.jacobian[p],
            ),
            None => (local, Twist::zeros(), Twist::zeros(), Jacobian::zeros()),
        };
        let ut = local.u().transpose();
        let s = body.axis.unit();
        let k = body.joint;
        let rate = c.d1 * qd[k];
        let twist = ut * v_parent + s * rate;
        let accel = ut * a_parent
            + s * (c.d1 * qdd[k] + c.d2 * qd[k] * qd[k])
            + motion_cross(&twist, &(s * rate));
        let mut jac = ut * j_parent;
        let mut col = jac.column_mut(k);
        col += s * c.d1;
        out.pose[b] = pose;
        out.local[b] = local;
        out.twist[b] = twist;
        out.accel[b] = accel;
        out.jacobian[b] = jac;
    }
    out
}

/// Generalised force `Σ_b J_bᵀ (M_b a_b + C_b(ω_b) V_b + G_b)` over the first `count` bodies of a
/// forward pass, with `g_up` (the negative of gravity) in base axes.
pub fn generalized_force<const N: usize>(
    bodies: &[TreeBody; N],
    motion: &TreeMotion<N>,
    g_up_base: &Vector3<f64>,
    count: usize,
) -> JointVector {
    let mut tau = JointVector::zeros();
    for (b, body) in bodies.iter().enumerate().take(count) {
        let g_body = motion.pose[b].rotation.inverse() * g_up_base;
        let f = body
            .inertia
            .net_wrench(&motion.twist[b], &motion.accel[b], &g_body);
        tau += motion.jacobian[b].transpose() * f;
    }
    tau
}

/// Joint-space mass matrix `Σ_b J_bᵀ M_b J_b` over the first `count` bodies.
pub fn mass_matrix<const N: usize>(
    bodies: &[TreeBody; N],
    motion: &TreeMotion<N>,
    count: usize,
) -> JointMatrix {
    let mut m = JointMatrix::zeros();
    for (b, body) in bodies.iter().enumerate().take(count) {
        let j = &motion.jacobian[b];
        m += j.transpose() * body.inertia.mass_matrix() * j;
    }
    m
}

/// A spatial inertia in base coordinates: mass m, first moment h = m c of the centre of mass c,
/// and rotational inertia Ī about the base origin, so that `I [v; ω] = [m v − h × ω; h × v + Ī ω]`
/// (the M_A of §1.3 about the base origin). Taken about one point in one frame, the inertias of
/// several bodies add: the composite bodies of the CRBA are sums.
#[derive(Clone, Copy, Debug)]
struct SpatialInertia {
    mass: f64,
    moment: Vector3<f64>,
    rotational: Matrix3<f64>,
}

impl SpatialInertia {
    const ZERO: Self = Self {
        mass: 0.0,
        moment: Vector3::new(0.0, 0.0, 0.0),
        rotational: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };
}

/// The part of the tree's dynamics that depends on the coordinates alone ([`tree_positions`]):
/// every body's pose, joint axis (unit and times c′) and spatial inertia in base coordinates, the
/// CRBA mass matrix and one body's Jacobian. An integrator whose stages share their angles
/// computes it once for them, then [`tree_velocities`] per stage.
#[derive(Clone, Debug)]
pub struct TreePositions<const N: usize> {
    d2: [f64; N],
    unit_axis: [Twist; N],
    axis: [Twist; N],
    inertia: [SpatialInertia; N],
    /// Joint-space mass matrix `Σ_b J_bᵀ M_b J_b`.
    pub mass: JointMatrix,
    /// The target body's pose in the base frame.
    pub pose: Pose,
    /// Its Jacobian: spatial velocity per unit joint rate.
    pub jacobian: Jacobian,
    target: usize,
}

impl<const N: usize> Default for TreePositions<N> {
    fn default() -> Self {
        Self {
            d2: [0.0; N],
            unit_axis: [Twist::zeros(); N],
            axis: [Twist::zeros(); N],
            inertia: [SpatialInertia::ZERO; N],
            mass: JointMatrix::zeros(),
            pose: Pose::identity(),
            jacobian: Jacobian::zeros(),
            target: 0,
        }
    }
}

/// The rate-dependent part of the tree's dynamics at given positions ([`tree_velocities`]).
#[derive(Clone, Copy, Debug)]
pub struct TreeVelocities {
    /// Bias `h(q, q̇) = C(q, q̇) q̇ + G(q)`: the generalised force at q̈ = 0.
    pub bias: JointVector,
    /// The target body's spatial velocity.
    pub velocity: Twist,
    /// Its spatial velocity-product acceleration (q̈ = 0, gravity left out).
    pub bias_acceleration: Twist,
}

/// The position half of the tree's mass matrix, bias and the motion of body `target`, written
/// into `out`; [`tree_velocities`] is the other half. Together, in O(N) passes plus the
/// O(N·depth) mass-matrix sums.
///
/// All spatial vectors are in base coordinates, where a joint's axis stays fixed in both the bodies
/// it joins, composite inertias are plain sums, and (Featherstone, *Rigid Body Dynamics
/// Algorithms*, 2008, ch. 5–6):
/// ```text
/// forward:   V_b = V_p + S_b ċ_b,   A_b = A_p + S_b c″ q̇_k² + V_b × S_b ċ_b          (RNEA)
///            f_b = I_b (A_b + A_g) + V_b ×* I_b V_b,   A_g = [g_up; 0]
/// backward:  F_b = f_b + Σ_children F_c,   h_k = Σ_{b: joint k} c′_b S_bᵀ F_b
/// mass:      I^c_b = I_b + Σ_children I^c_c,
///            M_{k_a k_b} += (S_a c′_a)ᵀ I^c_b (S_b c′_b) for b and each ancestor a         (CRBA)
/// ```
/// with ċ_b = c′_b q̇_k. A pair of bodies on one joint (a barrel and its rod) adds both ways to
/// the diagonal. The result equals `mass_matrix` and `generalized_force` of a forward pass at
/// q̈ = 0, without its 6 × 7 Jacobian per body.
pub fn tree_positions<const N: usize>(
    bodies: &[TreeBody; N],
    coords: &[BodyCoordinate; N],
    target: usize,
    out: &mut TreePositions<N>,
) {
    tree_positions_side_by_side(
        [bodies],
        [coords],
        target,
        [out],
        &mut PositionScratch::default(),
    );
}

/// The scratch of a position pass over L trees of N bodies side by side
/// ([`ArmPair::positions`](crate::arm_model::ArmPair::positions)). Every entry is
/// written before it is read, so one scratch serves pass after pass without being cleared (at
/// two trees its arrays are past the size where clearing them costs more than the lanes save).
#[derive(Clone, Debug)]
pub struct PositionScratch<const N: usize, const L: usize> {
    pose: [PoseLanes<L>; N],
    axis: [Vec6<L>; N],
    composite: [InertiaLanes<L>; N],
}

impl<const N: usize, const L: usize> Default for PositionScratch<N, L> {
    fn default() -> Self {
        Self {
            pose: [PoseLanes::ZERO; N],
            axis: [[Lanes::ZERO; 6]; N],
            composite: [InertiaLanes::ZERO; N],
        }
    }
}

/// [`tree_positions`] of L trees of one structure (body by body the same parent, joint, axis,
/// quarter-turn axes or none, and whether the inertia is principal, as
/// [`ArmModel::side_by_side`](crate::ArmModel::side_by_side) checks; the numbers are each tree's
/// own) at once, each tree's result its own call's bit for bit, in one pass whose arithmetic on
/// the L trees goes side by side.
pub(crate) fn tree_positions_side_by_side<const N: usize, const L: usize>(
    bodies: [&[TreeBody; N]; L],
    coords: [&[BodyCoordinate; N]; L],
    target: usize,
    mut out: [&mut TreePositions<N>; L],
    scratch: &mut PositionScratch<N, L>,
) {
    let zero = Lanes::<L>::ZERO;
    let shape = bodies[0];
    debug_assert!(bodies.iter().all(|t| same_structure(&t[..], &shape[..])));
    // Every entry is written before it is read (parents come first), whatever it starts as.
    let PositionScratch {
        pose,
        axis,
        composite,
    } = scratch;
    for (b, body) in shape.iter().enumerate() {
        let frame = match body.parent {
            // The composition would return the parent's pose unchanged but for the sign of zero
            // entries, at the cost of a 3 × 3 product.
            Some(p) if body.unplaced => pose[p],
            Some(p) => pose[p].placed(body.quarter_turn.map(|t| t.axes), |l| &bodies[l][b]),
            None => PoseLanes::gather(|l| &bodies[l][b].placement),
        };
        let unit = frame.spatial(body.axis);
        let coordinate = |f: fn(&BodyCoordinate) -> f64| Lanes::from_fn(|l| f(&coords[l][b]));
        let d1 = coordinate(|c| c.d1);
        axis[b] = std::array::from_fn(|k| unit[k] * d1);
        pose[b] = frame.moved(
            body.axis,
            &coordinate(|c| c.cos),
            &coordinate(|c| c.sin),
            &coordinate(|c| c.value),
        );
        composite[b] = InertiaLanes::of(|l| &bodies[l][b].inertia, body.principal, &pose[b]);
        for (l, o) in out.iter_mut().enumerate() {
            o.unit_axis[b] = lanes::lane6(&unit, l);
            o.axis[b] = lanes::lane6(&axis[b], l);
            o.d2[b] = coords[l][b].d2;
            o.inertia[b] = composite[b].lane(l);
        }
    }
    // Children come after their parents, so a reverse sweep completes each subtree first.
    for (b, body) in shape.iter().enumerate().rev() {
        if let Some(p) = body.parent {
            let i = composite[b];
            composite[p].add(&i);
        }
    }
    let mut mass = [[zero; DOF]; DOF];
    for (b, body) in shape.iter().enumerate() {
        let y = composite[b].apply(&axis[b]);
        mass[body.joint][body.joint] += lanes::dot6(&axis[b], &y);
        let mut a = body.parent;
        while let Some(i) = a {
            let m = lanes::dot6(&axis[i], &y);
            mass[shape[i].joint][body.joint] += m;
            mass[body.joint][shape[i].joint] += m;
            a = shape[i].parent;
        }
    }
    let mut jacobian = [[zero; 6]; DOF];
    let mut a = Some(target);
    while let Some(i) = a {
        let col = &mut jacobian[shape[i].joint];
        *col = lanes::add(col, &axis[i]);
        a = shape[i].parent;
    }
    for (l, o) in out.into_iter().enumerate() {
        o.mass = JointMatrix::from_fn(|r, c| mass[r][c].0[l]);
        o.jacobian = Jacobian::from_fn(|r, c| jacobian[c][r].0[l]);
        o.pose = pose[target].lane(l);
        o.target = target;
    }
}

/// Whether two trees have one structure, body by body.
pub(crate) fn same_structure(a: &[TreeBody], b: &[TreeBody]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.structure() == y.structure())
}

/// L poses side by side: rotation rows by columns, and translation.
#[derive(Clone, Copy, Debug)]
struct PoseLanes<const L: usize> {
    r: Mat3<L>,
    t: Vec3<L>,
}

impl<const L: usize> PoseLanes<L> {
    const ZERO: Self = Self {
        r: [[Lanes::ZERO; 3]; 3],
        t: [Lanes::ZERO; 3],
    };

    #[inline(always)]
    fn gather<'a>(pose: impl Fn(usize) -> &'a Pose) -> Self {
        let p: [&Pose; L] = std::array::from_fn(pose);
        Self {
            r: std::array::from_fn(|i| {
                std::array::from_fn(|j| Lanes::from_fn(|l| p[l].rotation.matrix()[(i, j)]))
            }),
            t: std::array::from_fn(|k| Lanes::from_fn(|l| p[l].translation[k])),
        }
    }

    fn lane(&self, l: usize) -> Pose {
        Pose::new(
            Rotation3::from_matrix_unchecked(Matrix3::from_fn(|i, j| self.r[i][j].0[l])),
            Vector3::from_fn(|k, _| self.t[k].0[l]),
        )
    }

    /// These poses composed with each lane's `body(l)`'s placement: through its quarter turn's
    /// `axes` (one for all lanes; the signs are each body's), moving and negating columns instead
    /// of multiplying 3 × 3 matrices, or by the general product.
    #[inline(always)]
    fn placed<'a>(&self, axes: Option<[usize; 3]>, body: impl Fn(usize) -> &'a TreeBody) -> Self {
        let bodies: [&TreeBody; L] = std::array::from_fn(body);
        let placement = PoseLanes::gather(|l| &bodies[l].placement);
        let translation = lanes::add(&self.t, &lanes::mat_vec(&self.r, &placement.t));
        let r = match axes {
            Some(axes) => {
                let sign = |j: usize| {
                    Lanes::from_fn(|l| bodies[l].quarter_turn.map_or(0.0, |t| t.signs[j]))
                };
                let signs = [sign(0), sign(1), sign(2)];
                std::array::from_fn(|i| std::array::from_fn(|j| self.r[i][axes[j]] * signs[j]))
            }
            None => lanes::mat_mul(&self.r, &placement.r),
        };
        Self { r, t: translation }
    }

    /// The unit joint motion as a spatial motion vector in base coordinates (at the base origin,
    /// in base axes), for the joint frames at these poses in the base: [o × z; z] for a rotation
    /// about the frame's z axis through its origin o, [x; 0] for a translation along its x axis.
    /// The joint moves neither, so the same vector serves the parent and the body.
    #[inline(always)]
    fn spatial(&self, axis: Axis) -> Vec6<L> {
        let zero = Lanes::ZERO;
        match axis {
            Axis::RevoluteZ => {
                let z = [self.r[0][2], self.r[1][2], self.r[2][2]];
                lanes::joined(&lanes::cross(&self.t, &z), &z)
            }
            Axis::PrismaticX => {
                lanes::joined(&[self.r[0][0], self.r[1][0], self.r[2][0]], &[zero; 3])
            }
        }
    }

    /// [`Axis::moved`] at these frames by the coordinates (cos, sin for a rotation, the value for
    /// a translation).
    #[inline(always)]
    fn moved(&self, axis: Axis, cos: &Lanes<L>, sin: &Lanes<L>, value: &Lanes<L>) -> Self {
        let r = &self.r;
        match axis {
            Axis::RevoluteZ => Self {
                r: std::array::from_fn(|i| {
                    let (x, y) = (r[i][0], r[i][1]);
                    [x * *cos + y * *sin, y * *cos - x * *sin, r[i][2]]
                }),
                t: self.t,
            },
            Axis::PrismaticX => Self {
                r: self.r,
                t: std::array::from_fn(|k| self.t[k] + r[k][0] * *value),
            },
        }
    }
}

/// The rate half of [`tree_positions`]: the RNEA at the positions `p` with rates `qd` and `g_up`
/// (the negative of gravity) in base axes, giving the bias and the target body's motion.
pub fn tree_velocities<const N: usize>(
    bodies: &[TreeBody; N],
    p: &TreePositions<N>,
    qd: &JointVector,
    g_up_base: &Vector3<f64>,
) -> TreeVelocities {
    let [v] = tree_velocities_side_by_side(
        bodies,
        [p],
        [qd],
        [g_up_base],
        &mut VelocityScratch::default(),
    );
    v
}

/// The scratch of an RNEA over L trees of N bodies side by side
/// ([`ArmPair::rate_terms`](crate::arm_model::ArmPair::rate_terms)), which like
/// [`PositionScratch`] serves pass after pass without being cleared.
#[derive(Clone, Debug)]
pub struct VelocityScratch<const N: usize, const L: usize> {
    velocity: [Vec6<L>; N],
    acceleration: [Vec6<L>; N],
    force: [Vec6<L>; N],
    axis: [Vec6<L>; N],
}

impl<const N: usize, const L: usize> Default for VelocityScratch<N, L> {
    fn default() -> Self {
        let zero = [[Lanes::ZERO; 6]; N];
        Self {
            velocity: zero,
            acceleration: zero,
            force: zero,
            axis: zero,
        }
    }
}

/// [`tree_velocities`] of L trees of `bodies`' structure (their parents and joints; the numbers
/// are the positions' own) at once, each tree's result its own call's bit for bit, in one pass
/// whose arithmetic on the L trees goes side by side.
pub(crate) fn tree_velocities_side_by_side<const N: usize, const L: usize>(
    bodies: &[TreeBody; N],
    p: [&TreePositions<N>; L],
    qd: [&JointVector; L],
    g_up_base: [&Vector3<f64>; L],
    scratch: &mut VelocityScratch<N, L>,
) -> [TreeVelocities; L] {
    let zero = Lanes::ZERO;
    // Every entry is written before it is read (parents come first), whatever it starts as.
    let VelocityScratch {
        velocity,
        acceleration,
        force,
        axis,
    } = scratch;
    let g = |k: usize| Lanes::from_fn(|l| g_up_base[l][k]);
    let gravity = [g(0), g(1), g(2), zero, zero, zero];
    for (b, body) in bodies.iter().enumerate() {
        let (v_parent, a_parent) = match body.parent {
            Some(k) => (velocity[k], acceleration[k]),
            None => ([zero; 6], [zero; 6]),
        };
        let rate = Lanes::from_fn(|l| qd[l][body.joint]);
        axis[b] = lanes::gather6(|l| p[l].axis[b]);
        let unit = lanes::gather6(|l| p[l].unit_axis[b]);
        let sdot: Vec6<L> = std::array::from_fn(|k| axis[b][k] * rate);
        velocity[b] = lanes::add(&v_parent, &sdot);
        let s = Lanes::from_fn(|l| p[l].d2[b]) * rate * rate;
        let bent: Vec6<L> = std::array::from_fn(|k| unit[k] * s);
        acceleration[b] = lanes::add(
            &lanes::add(&a_parent, &bent),
            &motion_cross_lanes(&velocity[b], &sdot),
        );
        let i = InertiaLanes::gather(|l| &p[l].inertia[b]);
        force[b] = lanes::add(
            &i.apply(&lanes::add(&acceleration[b], &gravity)),
            &force_cross_lanes(&velocity[b], &i.apply(&velocity[b])),
        );
    }
    let mut bias = [zero; DOF];
    for (b, body) in bodies.iter().enumerate().rev() {
        bias[body.joint] += lanes::dot6(&axis[b], &force[b]);
        if let Some(k) = body.parent {
            force[k] = lanes::add(&force[k], &force[b]);
        }
    }
    std::array::from_fn(|l| TreeVelocities {
        bias: JointVector::from_fn(|j, _| bias[j].0[l]),
        velocity: lanes::lane6(&velocity[p[l].target], l),
        bias_acceleration: lanes::lane6(&acceleration[p[l].target], l),
    })
}

/// [`motion_cross`] on lanes.
#[inline(always)]
fn motion_cross_lanes<const L: usize>(v: &Vec6<L>, m: &Vec6<L>) -> Vec6<L> {
    let (lin, ang) = lanes::halves(v);
    let (m_lin, m_ang) = lanes::halves(m);
    lanes::joined(
        &lanes::add(&lanes::cross(&ang, &m_lin), &lanes::cross(&lin, &m_ang)),
        &lanes::cross(&ang, &m_ang),
    )
}

/// [`force_cross`] on lanes.
#[inline(always)]
fn force_cross_lanes<const L: usize>(v: &Vec6<L>, f: &Vec6<L>) -> Vec6<L> {
    let (lin, ang) = lanes::halves(v);
    let (force, moment) = lanes::halves(f);
    lanes::joined(
        &lanes::cross(&ang, &force),
        &lanes::add(&lanes::cross(&lin, &force), &lanes::cross(&ang, &moment)),
    )
}

/// L bodies' [`SpatialInertia`] side by side.
#[derive(Clone, Copy, Debug)]
struct InertiaLanes<const L: usize> {
    mass: Lanes<L>,
    moment: Vec3<L>,
    rotational: Mat3<L>,
}

impl<const L: usize> InertiaLanes<L> {
    const ZERO: Self = Self {
        mass: Lanes::ZERO,
        moment: [Lanes::ZERO; 3],
        rotational: [[Lanes::ZERO; 3]; 3],
    };

    /// Each lane's `body(l)` with its frame at `pose` in the base: Ī = R I Rᵀ + m (|c|² 1 − c cᵀ)
    /// (parallel axes), of which only the upper triangle is computed. With `principal` (the
    /// body's inertia matrix diagonal), R I is R's columns scaled: the same products, less the
    /// zero ones.
    #[inline(always)]
    fn of<'a>(body: impl Fn(usize) -> &'a RigidBody, principal: bool, pose: &PoseLanes<L>) -> Self {
        let bodies: [&RigidBody; L] = std::array::from_fn(body);
        let r = &pose.r;
        let com: Vec3<L> = std::array::from_fn(|k| Lanes::from_fn(|l| bodies[l].com[k]));
        let c = lanes::add(&lanes::mat_vec(r, &com), &pose.t);
        let mass = Lanes::from_fn(|l| bodies[l].mass);
        let h: Vec3<L> = std::array::from_fn(|k| c[k] * mass);
        let i = |a: usize, b: usize| Lanes::from_fn(|l| bodies[l].inertia[(a, b)]);
        let ri: Mat3<L> = if principal {
            let d = [i(0, 0), i(1, 1), i(2, 2)];
            std::array::from_fn(|a| std::array::from_fn(|b| r[a][b] * d[b]))
        } else {
            // Written out: through `lanes::mat_mul`, the same products, the position pass took
            // 2.2 k instructions more a plant period (callgrind; the cause is the compiler's, not
            // traced).
            let m: Mat3<L> = std::array::from_fn(|a| std::array::from_fn(|b| i(a, b)));
            std::array::from_fn(|a| {
                std::array::from_fn(|b| r[a][0] * m[0][b] + r[a][1] * m[1][b] + r[a][2] * m[2][b])
            })
        };
        let ch = c[0] * h[0] + c[1] * h[1] + c[2] * h[2];
        let e = |a: usize, b: usize| {
            ri[a][0] * r[b][0] + ri[a][1] * r[b][1] + ri[a][2] * r[b][2] - c[a] * h[b]
        };
        let (xy, xz, yz) = (e(0, 1), e(0, 2), e(1, 2));
        Self {
            mass,
            moment: h,
            rotational: [
                [e(0, 0) + ch, xy, xz],
                [xy, e(1, 1) + ch, yz],
                [xz, yz, e(2, 2) + ch],
            ],
        }
    }

    fn lane(&self, l: usize) -> SpatialInertia {
        SpatialInertia {
            mass: self.mass.0[l],
            moment: Vector3::from_fn(|k, _| self.moment[k].0[l]),
            rotational: Matrix3::from_fn(|a, b| self.rotational[a][b].0[l]),
        }
    }

    /// The inertia of the two bodies together (taken about one point in one frame, they add).
    #[inline(always)]
    fn add(&mut self, other: &Self) {
        self.mass += other.mass;
        self.moment = lanes::add(&self.moment, &other.moment);
        for (a, b) in self.rotational.iter_mut().zip(&other.rotational) {
            *a = lanes::add(a, b);
        }
    }

    #[inline(always)]
    fn gather<'a>(inertia: impl Fn(usize) -> &'a SpatialInertia) -> Self {
        let trees: [&SpatialInertia; L] = std::array::from_fn(inertia);
        Self {
            mass: Lanes::from_fn(|l| trees[l].mass),
            moment: std::array::from_fn(|k| Lanes::from_fn(|l| trees[l].moment[k])),
            rotational: std::array::from_fn(|r| {
                std::array::from_fn(|c| Lanes::from_fn(|l| trees[l].rotational[(r, c)]))
            }),
        }
    }

    /// The momentum (or, for an acceleration, the inertial wrench) I x.
    #[inline(always)]
    fn apply(&self, x: &Vec6<L>) -> Vec6<L> {
        let (v, w) = lanes::halves(x);
        let rw = lanes::mat_vec(&self.rotational, &w);
        let mc = lanes::cross(&self.moment, &w);
        lanes::joined(
            &std::array::from_fn(|k| v[k] * self.mass - mc[k]),
            &lanes::add(&lanes::cross(&self.moment, &v), &rw),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quarter_turn_placement_composes_as_the_matrix_product_and_others_are_left_general() {
        let turn =
            Rotation3::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, -std::f64::consts::PI);
        let placement = Pose::new(turn, Vector3::new(0.1, -0.3, 0.7));
        let body = TreeBody::new(None, placement, Axis::RevoluteZ, 0, RigidBody::massless());
        assert!(body.quarter_turn.is_some());
        // The rounding of the angles' cosines is gone, the rotation otherwise the same.
        assert!((body.placement.rotation.matrix() - turn.matrix()).amax() < 1e-15);
        assert!(
            body.placement
                .rotation
                .matrix()
                .iter()
                .all(|v| [-1.0, 0.0, 1.0].contains(v))
        );
        let parent = Pose::new(
            Rotation3::from_euler_angles(0.3, -1.1, 2.0),
            Vector3::new(1.0, 2.0, -0.5),
        );
        let fast = PoseLanes::<1>::gather(|_| &parent)
            .placed(body.quarter_turn.map(|t| t.axes), |_| &body)
            .lane(0);
        let product = parent.compose(&body.placement);
        assert!((fast.rotation.matrix() - product.rotation.matrix()).amax() < 1e-15);
        assert!((fast.translation - product.translation).amax() < 1e-15);
        let oblique = Pose::new(
            Rotation3::from_euler_angles(0.2, 0.0, 0.0),
            Vector3::zeros(),
        );
        let general = TreeBody::new(None, oblique, Axis::RevoluteZ, 0, RigidBody::massless());
        assert_eq!(general.quarter_turn, None);
        assert_eq!(general.placement, oblique);
    }
}
