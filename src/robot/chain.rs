use super::{JointKind, Robot, RobotError};
use nalgebra::{Isometry3, Matrix3xX, Point3, SMatrix, SVector, UnitQuaternion, Vector3};

/// The range a chain gives a continuous joint it controls (rad either way from the joint's
/// zero: a full turn), since the reproduction's constraints need bounds.
pub const CONTINUOUS_RANGE_RAD: f64 = std::f64::consts::TAU;

/// How a controlled joint moves its child: about or along a unit axis of its own frame.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Motion {
    /// Rotation about the axis (rad).
    Revolute,
    /// Translation along the axis (m).
    Prismatic,
}

/// One step of a chain: a fixed transform, then possibly a controlled motion.
#[derive(Debug, Clone)]
struct Step {
    origin: Isometry3<f64>,
    /// (index into the controlled joints, axis, motion) for a controlled joint.
    rotation: Option<(usize, nalgebra::Unit<Vector3<f64>>, Motion)>,
}

impl Step {
    /// `t` moved on by the controlled joint at position `q`.
    #[inline]
    fn apply(t: &mut Isometry3<f64>, axis: &nalgebra::Unit<Vector3<f64>>, motion: Motion, q: f64) {
        match motion {
            Motion::Revolute => *t *= UnitQuaternion::from_axis_angle(axis, q),
            Motion::Prismatic => *t *= nalgebra::Translation3::from(axis.into_inner() * q),
        }
    }
}

/// A serial kinematic chain from a base link down to a tip link, moved by a chosen set of its
/// revolute and prismatic joints (paper section III-C: x = f(theta), J = df/dtheta).
///
/// Movable joints on the path that are not controlled are held at the position given at
/// construction (e.g. the HOAP-2 gripper joint at 0). Positions are in the base link's frame.
#[derive(Debug, Clone)]
pub struct Chain {
    steps: Vec<Step>,
    limits: Vec<[f64; 2]>,
    max_velocity: Vec<f64>,
    names: Vec<String>,
}

impl Chain {
    /// The chain from `from` down to `to`, controlled by the joints `controlled` (in that
    /// order; revolute or prismatic); other joints on the path are held at `held(joint name)`
    /// (rad or m).
    pub fn try_new(
        robot: &Robot,
        from: &str,
        to: &str,
        controlled: &[&str],
        held: impl Fn(&str) -> f64,
    ) -> Result<Self, RobotError> {
        let base = robot.link_index(from)?;
        let tip = robot.link_index(to)?;
        let no_chain = |message: String| RobotError::NoChain {
            from: from.into(),
            to: to.into(),
            message,
        };
        let path = joint_path(robot, base, tip)
            .ok_or_else(|| no_chain(format!("`{from}` is not an ancestor of `{to}`")))?;
        if controlled.is_empty() || controlled.len() > super::MAX_DOFS {
            return Err(no_chain(format!(
                "{} controlled joints: 1 to {} are supported (hold the others at a posture)",
                controlled.len(),
                super::MAX_DOFS
            )));
        }
        let mut limits = vec![[0.0; 2]; controlled.len()];
        let mut max_velocity = vec![f64::INFINITY; controlled.len()];
        let mut found = vec![false; controlled.len()];
        let mut steps = Vec::with_capacity(path.len());
        for &j in &path {
            let joint = &robot.joints[j];
            match (
                &joint.kind,
                controlled.iter().position(|c| *c == joint.name),
            ) {
                (
                    JointKind::Revolute {
                        axis,
                        limits: l,
                        max_velocity: v,
                    }
                    | JointKind::Prismatic {
                        axis,
                        limits: l,
                        max_velocity: v,
                    },
                    Some(c),
                ) => {
                    if l[0] == l[1] {
                        return Err(no_chain(format!(
                            "joint `{}` has no range (its URDF limits are lower = upper = {}): \
                             give it a <limit> or hold it",
                            joint.name, l[0]
                        )));
                    }
                    let motion = match joint.kind {
                        JointKind::Prismatic { .. } => Motion::Prismatic,
                        _ => Motion::Revolute,
                    };
                    limits[c] = *l;
                    max_velocity[c] = *v;
                    found[c] = true;
                    steps.push(Step {
                        origin: joint.origin,
                        rotation: Some((c, *axis, motion)),
                    });
                }
                (
                    JointKind::Continuous {
                        axis,
                        max_velocity: v,
                    },
                    Some(c),
                ) => {
                    // The reproduction bounds every controlled joint: a continuous one may turn
                    // a full turn either way from its zero, so that every posture is inside
                    // its range twice and none is reached only across a bound.
                    limits[c] = [-CONTINUOUS_RANGE_RAD, CONTINUOUS_RANGE_RAD];
                    max_velocity[c] = *v;
                    found[c] = true;
                    steps.push(Step {
                        origin: joint.origin,
                        rotation: Some((c, *axis, Motion::Revolute)),
                    });
                }
                (JointKind::Fixed, Some(_)) => {
                    return Err(no_chain(format!(
                        "joint `{}` is fixed and cannot be controlled",
                        joint.name
                    )));
                }
                (_, None) => steps.push(Step {
                    origin: joint.transform(held(&joint.name)),
                    rotation: None,
                }),
            }
        }
        if let Some(i) = found.iter().position(|f| !f) {
            return Err(no_chain(format!(
                "joint `{}` is not on the path",
                controlled[i]
            )));
        }
        let merged = merge_fixed(steps);
        Ok(Self {
            steps: merged,
            limits,
            max_velocity,
            names: controlled.iter().map(|s| s.to_string()).collect(),
        })
    }

    /// The chain from `from` down to `to` controlled by every movable joint on the path (in
    /// path order) but those `held` gives a position (rad or m). A path with no such joint is
    /// an error.
    pub fn between(
        robot: &Robot,
        from: &str,
        to: &str,
        held: impl Fn(&str) -> Option<f64>,
    ) -> Result<Self, RobotError> {
        let base = robot.link_index(from)?;
        let tip = robot.link_index(to)?;
        let path = joint_path(robot, base, tip).ok_or_else(|| RobotError::NoChain {
            from: from.into(),
            to: to.into(),
            message: format!("`{from}` is not an ancestor of `{to}`"),
        })?;
        let controlled: Vec<&str> = path
            .iter()
            .map(|&j| &robot.joints[j])
            .filter(|j| j.kind.is_movable() && held(&j.name).is_none())
            .map(|j| j.name.as_str())
            .collect();
        if controlled.is_empty() {
            return Err(RobotError::NoChain {
                from: from.into(),
                to: to.into(),
                message: "no movable joint on the path to control".into(),
            });
        }
        Self::try_new(robot, from, to, &controlled, |n| held(n).unwrap_or(0.0))
    }

    /// The same chain with its tip moved by `local` in the tip frame: the point of a body held
    /// rigidly by the tip (e.g. the centre of a grasped object).
    pub fn with_tip_offset(&self, local: &Vector3<f64>) -> Self {
        let mut c = self.clone();
        if let Some(last) = c.steps.last_mut() {
            last.origin *= nalgebra::Translation3::from(*local);
        }
        c
    }

    /// Number of controlled joints n.
    pub fn dofs(&self) -> usize {
        self.limits.len()
    }

    /// [lower, upper] of each controlled joint (rad), read from the URDF.
    pub fn limits(&self) -> &[[f64; 2]] {
        &self.limits
    }

    /// Largest speed of each controlled joint (rad/s), read from the URDF (infinite if none).
    pub fn max_velocity(&self) -> &[f64] {
        &self.max_velocity
    }

    /// Names of the controlled joints.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Pose of the tip frame in the base frame.
    pub fn tip_pose(&self, q: &[f64]) -> Isometry3<f64> {
        let mut t = Isometry3::identity();
        for s in &self.steps {
            t *= s.origin;
            if let Some((c, axis, motion)) = &s.rotation {
                Step::apply(&mut t, axis, *motion, q[*c]);
            }
        }
        t
    }

    /// Forward kinematics x = f(theta): the tip position in the base frame (m).
    pub fn position(&self, q: &[f64]) -> Vector3<f64> {
        self.tip_pose(q).translation.vector
    }

    /// The tip position and the 3 x n position Jacobian, in one pass: `J_i = a_i x (p - o_i)`
    /// for a revolute joint (a_i the world axis of joint i, o_i its origin), `J_i = a_i` for a
    /// prismatic one.
    pub fn position_jacobian(&self, q: &[f64]) -> (Vector3<f64>, Matrix3xX<f64>) {
        let (t, j, _) = self.jacobians(q, false);
        (t.translation.vector, j)
    }

    /// [`Self::position_jacobian`] for a chain of exactly `N` controlled joints, on the stack:
    /// the form the hot loops use (every reproduction step and IK step), the same numbers.
    ///
    /// # Panics
    /// When the chain does not have `N` controlled joints.
    pub fn position_jacobian_fixed<const N: usize>(
        &self,
        q: &[f64],
    ) -> (Vector3<f64>, SMatrix<f64, 3, N>) {
        assert_eq!(self.dofs(), N, "a chain of {} joints, not {N}", self.dofs());
        let mut axes = [(Vector3::zeros(), Vector3::zeros(), Motion::Revolute); N];
        let t = self.walk(q, |c, a, o, m| axes[c] = (a, o, m));
        let p = t.translation.vector;
        let mut j = SMatrix::<f64, 3, N>::zeros();
        for (c, (a, o, m)) in axes.iter().enumerate() {
            j.set_column(c, &linear_column(a, o, &p, *m));
        }
        (p, j)
    }

    /// The tip pose and its 3 x n position and orientation Jacobians, in one pass:
    /// `J_i = a_i x (p - o_i)` and `J_w,i = a_i` for a revolute joint (a_i the world axis of
    /// joint i, o_i its origin; `J_w` gives the tip frame's angular velocity per unit speed of
    /// each joint), `J_i = a_i` and `J_w,i = 0` for a prismatic one.
    pub fn pose_jacobians(&self, q: &[f64]) -> (Isometry3<f64>, Matrix3xX<f64>, Matrix3xX<f64>) {
        let (t, j, jw) = self.jacobians(q, true);
        (t, j, jw.expect("asked for"))
    }

    /// The pass behind [`Self::position_jacobian`] and [`Self::pose_jacobians`]: the
    /// orientation Jacobian only when `orientation` (the IK's hot loop needs none).
    fn jacobians(
        &self,
        q: &[f64],
        orientation: bool,
    ) -> (Isometry3<f64>, Matrix3xX<f64>, Option<Matrix3xX<f64>>) {
        let mut axes = Vec::with_capacity(self.dofs());
        let t = self.walk(q, |c, a, o, m| axes.push((c, a, o, m)));
        let p = t.translation.vector;
        let mut j = Matrix3xX::zeros(self.dofs());
        let mut jw = orientation.then(|| Matrix3xX::zeros(self.dofs()));
        for (c, a, o, m) in axes {
            j.set_column(c, &linear_column(&a, &o, &p, m));
            if let (Some(jw), Motion::Revolute) = (jw.as_mut(), m) {
                jw.set_column(c, &a);
            }
        }
        (t, j, jw)
    }

    /// The forward pass of the Jacobians: the tip pose at `q`, calling `joint(c, a, o, m)` on
    /// the way with each controlled joint's index, world axis, origin (before its motion) and
    /// motion.
    fn walk(
        &self,
        q: &[f64],
        mut joint: impl FnMut(usize, Vector3<f64>, Vector3<f64>, Motion),
    ) -> Isometry3<f64> {
        let mut t = Isometry3::identity();
        for s in &self.steps {
            t *= s.origin;
            if let Some((c, axis, motion)) = &s.rotation {
                joint(
                    *c,
                    t.rotation * axis.into_inner(),
                    t.translation.vector,
                    *motion,
                );
                Step::apply(&mut t, axis, *motion, q[*c]);
            }
        }
        t
    }

    /// Transforms a point given in the tip frame into the base frame.
    pub fn tip_point(&self, q: &[f64], local: &Point3<f64>) -> Point3<f64> {
        self.tip_pose(q) * local
    }

    /// `q` with every controlled position clamped into its limits.
    ///
    /// # Panics
    /// When the chain does not have `N` controlled joints.
    pub fn clamp_to_limits<const N: usize>(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        assert_eq!(self.dofs(), N, "a chain of {} joints, not {N}", self.dofs());
        SVector::from_fn(|i, _| q[i].clamp(self.limits[i][0], self.limits[i][1]))
    }

    /// The first controlled joint's position in the base frame at `q`, and the chain's reach
    /// from it: the sum of the distances between successive joint origins down to the tip, and
    /// of each prismatic joint's longest travel, an upper bound of how far the tip gets from
    /// that joint in any posture.
    pub fn reach_from_first_joint(&self, q: &[f64]) -> (Vector3<f64>, f64) {
        let mut t = Isometry3::identity();
        let mut first: Option<Vector3<f64>> = None;
        let mut last = Vector3::zeros();
        let mut reach = 0.0;
        for s in &self.steps {
            t *= s.origin;
            let p = t.translation.vector;
            match first {
                Some(_) => reach += (p - last).norm(),
                None if s.rotation.is_some() => first = Some(p),
                None => {}
            }
            last = p;
            if let Some((c, axis, motion)) = &s.rotation {
                if *motion == Motion::Prismatic {
                    let [lo, hi] = self.limits[*c];
                    reach += lo.abs().max(hi.abs());
                }
                Step::apply(&mut t, axis, *motion, q[*c]);
                last = t.translation.vector;
            }
        }
        (first.unwrap_or(last), reach)
    }

    /// The chain's true reach: the first controlled joint's position (base frame) and the
    /// farthest the tip gets from it with every joint inside its limits (m), found by sampling
    /// 4096 postures uniformly within the limits (a fixed seed: the same answer every time),
    /// then climbing from the 8 farthest by steps that halve when they stop gaining. Never more
    /// than [`Self::reach_from_first_joint`]'s sum of the links' lengths.
    pub fn reach_within_limits(&self) -> (Vector3<f64>, f64) {
        use rand::{RngExt, SeedableRng};
        let n = self.dofs();
        let (first, _) = self.reach_from_first_joint(&vec![0.0; n]);
        let dist = |q: &[f64]| (self.position(q) - first).norm();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x0072_6561_6368);
        let mut samples: Vec<(f64, Vec<f64>)> = (0..4096)
            .map(|_| {
                let q: Vec<f64> = self
                    .limits
                    .iter()
                    .map(|[lo, hi]| lo + (hi - lo) * rng.random::<f64>())
                    .collect();
                (dist(&q), q)
            })
            .collect();
        samples.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut best = 0.0f64;
        for (d, mut q) in samples.into_iter().take(8) {
            let mut d = d;
            let mut step = 0.25;
            while step > 1e-4 {
                let mut gained = false;
                for k in 0..n {
                    let [lo, hi] = self.limits[k];
                    for dir in [1.0, -1.0] {
                        let old = q[k];
                        q[k] = (old + dir * step * (hi - lo)).clamp(lo, hi);
                        let e = dist(&q);
                        if e > d + 1e-12 {
                            d = e;
                            gained = true;
                        } else {
                            q[k] = old;
                        }
                    }
                }
                if !gained {
                    step *= 0.5;
                }
            }
            best = best.max(d);
        }
        (first, best)
    }

    /// True when every controlled position is within its limits (inclusive, with `tol`).
    pub fn within_limits(&self, q: &[f64], tol: f64) -> bool {
        q.iter()
            .zip(&self.limits)
            .all(|(v, [lo, hi])| *v >= lo - tol && *v <= hi + tol)
    }
}

/// A position Jacobian's column: how the point `p` moves per unit speed of a joint with world
/// axis `a` and origin `o`.
#[inline]
fn linear_column(a: &Vector3<f64>, o: &Vector3<f64>, p: &Vector3<f64>, m: Motion) -> Vector3<f64> {
    match m {
        Motion::Revolute => a.cross(&(p - o)),
        Motion::Prismatic => *a,
    }
}

/// The joints from link `base` down to link `tip`, in that order; `None` if `base` is not an
/// ancestor of `tip`.
fn joint_path(robot: &Robot, base: usize, tip: usize) -> Option<Vec<usize>> {
    let mut path = Vec::new();
    let mut link = tip;
    while link != base {
        let j = robot.parent_joint(link)?;
        path.push(j);
        link = robot.joints[j].parent;
    }
    path.reverse();
    Some(path)
}

/// The steps with each run of fixed steps merged into the next rotating step's origin (and
/// the last run into a final fixed step), for speed.
fn merge_fixed(steps: Vec<Step>) -> Vec<Step> {
    let mut merged: Vec<Step> = Vec::with_capacity(steps.len());
    let mut pending = Isometry3::identity();
    for s in steps {
        match s.rotation {
            None => pending *= s.origin,
            Some(_) => {
                merged.push(Step {
                    origin: pending * s.origin,
                    rotation: s.rotation,
                });
                pending = Isometry3::identity();
            }
        }
    }
    merged.push(Step {
        origin: pending,
        rotation: None,
    });
    merged
}
