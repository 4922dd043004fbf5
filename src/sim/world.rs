use super::SimError;
use crate::robot::{Arm, JointKind, MeshPaths, Robot, Shape};
use crate::scene::SceneLayout;
use crate::task::{Role, Task};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;
use rapier3d_urdf::{UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};
use std::path::Path;
use std::sync::Arc;

/// Settings of the simulated world.
#[derive(Debug, Clone)]
pub struct WorldParams {
    /// Time step (s, default 0.001: 1000 Hz, the encoders' rate).
    pub dt_s: f64,
    /// Motor stiffness of the driven right arm (acceleration-based, 1/s^2, default 4e4).
    pub arm_stiffness: f64,
    /// Motor damping of the right arm (1/s, default 400).
    pub arm_damping: f64,
    /// Largest hand-point-to-object distance at which "close" grasps (m, default 0.03).
    pub grasp_tolerance_m: f64,
}

impl Default for WorldParams {
    fn default() -> Self {
        Self {
            dt_s: 0.001,
            arm_stiffness: 4e4,
            arm_damping: 400.0,
            grasp_tolerance_m: 0.03,
        }
    }
}

/// A contact between a right-arm link and something else, seen after a step.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// Simulation time (s).
    pub time_s: f64,
    /// The arm link's URDF name.
    pub link: String,
    /// What it touched: an object's name (a fixture's too).
    pub other: String,
    /// The loose object it touched (its index in the task's objects), if it was one.
    pub object: Option<usize>,
}

/// An f64 nalgebra isometry as rapier's and parry3d's f32 pose.
pub fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        Vector::new(t.x as f32, t.y as f32, t.z as f32),
        Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32),
    )
}

fn from_pose(p: &Pose) -> Isometry3<f64> {
    let t = p.translation;
    let r = p.rotation;
    Isometry3::from_parts(
        Translation3::new(f64::from(t.x), f64::from(t.y), f64::from(t.z)),
        UnitQuaternion::from_quaternion(Quaternion::new(
            f64::from(r.w),
            f64::from(r.x),
            f64::from(r.y),
            f64::from(r.z),
        )),
    )
}

/// The simulated world of one demonstration or replay.
///
/// The robot's root is fixed where the arm description puts it; the arm's joints are driven by
/// position motors with velocity feed-forward; every other joint is held at the arm's posture
/// (a context's joints at the layout's values) for the whole run.
pub struct World {
    physics: PhysicsWorld,
    robot: Robot,
    base: Isometry3<f64>,
    /// Rigid body of each robot link (frame-only links have none).
    link_bodies: Vec<Option<RigidBodyHandle>>,
    /// Multibody joint handle of each revolute robot joint.
    joint_handles: Vec<Option<MultibodyJointHandle>>,
    /// Robot joint indices of the driven arm's joints, in the chain's order.
    arm: Vec<usize>,
    /// Target of every joint (rad).
    targets: Vec<f64>,
    hand_link: usize,
    /// The hand point in the hand link's frame.
    hand_point: Isometry3<f64>,
    arm_colliders: Vec<(ColliderHandle, String)>,
    /// The gripper's links (the hand and its fingers), by name.
    hand_names: Vec<String>,
    scenery: Vec<(ColliderHandle, String)>,
    /// The task whose scene this is (object names and roles).
    task: Arc<Task>,
    /// The loose objects: index in the task's objects, body, collider.
    objects: Vec<(usize, RigidBodyHandle, ColliderHandle)>,
    grasp: Option<(usize, ImpulseJointHandle)>,
    params: WorldParams,
    steps: u64,
}

impl World {
    /// Builds the world for `layout`, the robot standing in its posture with its arm at
    /// `arm_start` (rad, or m for a prismatic joint).
    pub fn new(
        arm_model: &Arm,
        layout: &SceneLayout,
        arm_start: &[f64],
        params: WorldParams,
    ) -> Result<Self, SimError> {
        let robot = &arm_model.robot;
        let (mut urdf_robot, urdf) = load_urdf(arm_model)?;
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, 0.0, -9.81);
        physics.integration_parameters.dt = params.dt_s as f32;
        let arm = arm_model.joints.clone();
        let targets = start_targets(arm_model, layout, arm_start)?;
        hold_undriven_joints(&mut urdf_robot, &urdf, robot, &arm, &targets)?;
        let inserted = insert_robot(&mut physics, urdf_robot, &urdf, robot)?;
        let (hand_link, hand_point) = (arm_model.hand_link, arm_model.hand_point);
        let arm_colliders = arm_model
            .moved_links
            .iter()
            .flat_map(|&i| {
                let name = &robot.links[i].name;
                inserted.link_colliders[i]
                    .iter()
                    .map(move |c| (*c, name.clone()))
            })
            .collect();
        let mut world = Self {
            physics,
            robot: robot.clone(),
            base: arm_model.base_pose,
            link_bodies: inserted.link_bodies,
            joint_handles: inserted.joint_handles,
            arm,
            targets,
            hand_link,
            hand_point,
            arm_colliders,
            hand_names: arm_model
                .hand_links
                .iter()
                .map(|&l| robot.links[l].name.clone())
                .collect(),
            scenery: Vec::new(),
            task: layout.task.clone(),
            objects: Vec::new(),
            grasp: None,
            params,
            steps: 0,
        };
        world.place_robot_at_targets();
        world.fix_still_links();
        world.build_scene(layout);
        world.open_fingers_around(layout.task_object());
        Ok(world)
    }

    /// Sets every multibody's coordinates to the targets (the start posture) and the motors.
    fn place_robot_at_targets(&mut self) {
        for i in self.arm.clone() {
            let Some(h) = self.joint_handles[i] else {
                continue;
            };
            let (stiffness, damping) = (self.params.arm_stiffness, self.params.arm_damping);
            let target = self.targets[i];
            if let Some((mb, link_id)) = self.physics.multibody_joints.get_mut(h) {
                let link = mb.link_mut(link_id).expect("link of its own joint");
                link.joint.data.set_motor(
                    JointAxis::AngX,
                    target as f32,
                    0.0,
                    stiffness as f32,
                    damping as f32,
                );
                let current = link.joint.coords()[3];
                let dof = link.assembly_id();
                let mut disp = vec![0.0; mb.ndofs()];
                disp[dof] = target as f32 - current;
                mb.apply_displacements(&disp);
            }
        }
        let roots: Vec<_> = self
            .physics
            .multibody_joints
            .multibodies()
            .map(|m| m.root().rigid_body_handle())
            .collect();
        for root in roots {
            if let Some(&link) = self.physics.multibody_joints.rigid_body_link(root)
                && let Some(mb) = self
                    .physics
                    .multibody_joints
                    .get_multibody_mut(link.multibody)
            {
                mb.forward_kinematics(&self.physics.bodies, true);
                mb.update_rigid_bodies(&mut self.physics.bodies, true);
            }
        }
    }

    /// Takes every link the right arm does not move out of the multibody and fixes it where it
    /// stands: the arm becomes a multibody of its own links on the fixed torso. Every other joint
    /// is locked at its posture ([`hold_undriven_joints`]), so those links never moved, but the
    /// multibody's mass matrix, Jacobians and kinematics were still computed over all 31 links
    /// at every step (half the time of a run). The robot's colliders keep out of each other's
    /// way by collision groups, as the multibody's disabled self-contacts kept them.
    fn fix_still_links(&mut self) {
        let moved = arm_moved_links(&self.robot, self.arm[0]);
        for (i, j) in self.robot.joints.iter().enumerate() {
            if moved[j.child] {
                continue;
            }
            if let Some(h) = self.joint_handles[i].take() {
                self.physics.multibody_joints.remove(h, false);
            }
            if let Some(b) = self.link_bodies[j.child]
                && let Some(body) = self.physics.bodies.get_mut(b)
            {
                body.set_body_type(RigidBodyType::Fixed, false);
            }
        }
        let robot_colliders: Vec<ColliderHandle> = self
            .link_bodies
            .iter()
            .flatten()
            .flat_map(|b| self.physics.bodies[*b].colliders().to_vec())
            .collect();
        for c in robot_colliders {
            if let Some(col) = self.physics.colliders.get_mut(c) {
                col.set_collision_groups(InteractionGroups::new(
                    ROBOT,
                    Group::ALL ^ ROBOT,
                    InteractionTestMode::And,
                ));
            }
        }
    }

    /// The task's solids: fixtures as fixed bodies, the moved object and the obstacles as
    /// dynamic ones, each with its friction and density.
    fn build_scene(&mut self, layout: &SceneLayout) {
        for (name, pose, shape) in crate::scene::scene_shapes(layout) {
            let builder = match shape {
                Shape::Box { half_extents: h } => {
                    ColliderBuilder::cuboid(h.x as f32, h.y as f32, h.z as f32)
                }
                // rapier's cylinders are along y, the scene's along z.
                Shape::Cylinder {
                    radius,
                    half_length,
                } => ColliderBuilder::cylinder(half_length as f32, radius as f32).position(
                    Pose::from_rotation(Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2)),
                ),
                Shape::Sphere { radius } => ColliderBuilder::ball(radius as f32),
                Shape::ConvexMesh(_) => unreachable!("a task object is a box, cylinder or sphere"),
            };
            let i = layout
                .task
                .def
                .object_index(&name)
                .expect("a scene shape is a task object");
            let o = &layout.task.def.objects[i];
            let loose = o.role != Role::Fixture;
            let density = if loose { o.density_kg_m3 } else { 0.0 };
            let body = if loose {
                RigidBodyBuilder::dynamic().can_sleep(false)
            } else {
                RigidBodyBuilder::fixed()
            }
            .pose(to_pose(&pose));
            let (handle, collider) = self.physics.insert(
                body,
                builder.friction(o.friction as f32).density(density as f32),
            );
            if loose {
                self.objects.push((i, handle, collider));
            } else {
                self.scenery.push((collider, name));
            }
        }
    }

    /// The hard-coded gripper's fingers are open around the object the task takes, so the hand
    /// does not knock it over on the way in: the gripper's colliders (the hand link's and its
    /// fingers') and `kind`'s never touch (the gripper's collision model need not leave room
    /// for the piece between its fingers: the HOAP-2's hand is a solid box). Once closed, the grasp holds the object to the
    /// hand; every other contact stays.
    fn open_fingers_around(&mut self, kind: usize) {
        const HAND: Group = Group::GROUP_2;
        for (c, link) in &self.arm_colliders {
            if self.hand_names.contains(link)
                && let Some(col) = self.physics.colliders.get_mut(*c)
            {
                col.set_collision_groups(col.collision_groups().with_memberships(HAND));
            }
        }
        if let Some(&(_, _, c)) = self.objects.iter().find(|o| o.0 == kind)
            && let Some(col) = self.physics.colliders.get_mut(c)
        {
            col.set_collision_groups(col.collision_groups().with_filter(Group::ALL ^ HAND));
        }
    }

    /// The kinematic robot model this world was built from.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Simulation time (s).
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * self.params.dt_s
    }

    /// Physics steps per second (1 / [`WorldParams::dt_s`]).
    pub fn rate_hz(&self) -> f64 {
        1.0 / self.params.dt_s
    }

    /// The physics time step (s).
    pub fn dt_s(&self) -> f64 {
        self.params.dt_s
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Commands the right arm's position targets (rad) and velocities (rad/s) for the next step.
    pub fn command_arm(&mut self, q: &[f64], qd: &[f64]) {
        for (k, j) in self.arm.clone().into_iter().enumerate() {
            self.targets[j] = q[k];
            self.set_motor(
                j,
                q[k],
                qd[k],
                self.params.arm_stiffness,
                self.params.arm_damping,
            );
        }
    }

    fn set_motor(&mut self, joint: usize, q: f64, qd: f64, stiffness: f64, damping: f64) {
        if let Some(h) = self.joint_handles[joint]
            && let Some((mb, link_id)) = self.physics.multibody_joints.get_mut(h)
        {
            let link = mb.link_mut(link_id).expect("link of its own joint");
            link.joint.data.set_motor(
                JointAxis::AngX,
                q as f32,
                qd as f32,
                stiffness as f32,
                damping as f32,
            );
        }
    }

    /// Advances the physics by one time step and returns the arm contacts after it.
    pub fn step(&mut self) -> Vec<Contact> {
        self.physics.step();
        self.steps += 1;
        self.arm_contacts()
    }

    /// Contacts of the right arm's links with the fixtures and the loose objects (the grasped
    /// object excluded).
    pub fn arm_contacts(&self) -> Vec<Contact> {
        let mut out = Vec::new();
        let grasped = self.grasp.map(|g| g.0);
        let others = self
            .scenery
            .iter()
            .map(|(c, n)| (*c, n.as_str(), None))
            .chain(
                self.objects
                    .iter()
                    .filter(|o| Some(o.0) != grasped)
                    .map(|o| (o.2, self.task.def.objects[o.0].name.as_str(), Some(o.0))),
            );
        for (other, name, object) in others {
            for (arm, link) in &self.arm_colliders {
                // Manifolds also hold speculative points ahead of a moving body; a contact is a
                // point that pushed (a normal impulse this step) or is within 0.1 mm of touching.
                let touching = self
                    .physics
                    .narrow_phase
                    .contact_pair(*arm, other)
                    .is_some_and(|p| {
                        p.manifolds().iter().any(|m| {
                            m.points
                                .iter()
                                .any(|c| c.dist < 1e-4 || c.data.impulse > 0.0)
                        })
                    });
                if touching {
                    out.push(Contact {
                        time_s: self.time_s(),
                        link: link.clone(),
                        other: name.to_string(),
                        object,
                    });
                }
            }
        }
        out
    }

    /// The encoder truth: the right arm's joint angles (rad).
    pub fn arm_positions(&self) -> Vec<f64> {
        self.arm.iter().map(|&j| self.joint_position(j)).collect()
    }

    /// Position of any revolute joint (rad); held joints report their posture.
    pub fn joint_position(&self, joint: usize) -> f64 {
        if !self.arm.contains(&joint) {
            return self.targets[joint];
        }
        self.joint_handles[joint]
            .and_then(|h| self.physics.multibody_joints.get(h))
            .and_then(|(mb, id)| mb.link(id).map(|l| f64::from(l.joint.coords()[3])))
            .unwrap_or(0.0)
    }

    /// World pose of a link's body (frame-only links: their parent's body composed with the frame).
    pub fn link_pose(&self, link: usize) -> Isometry3<f64> {
        match self.link_bodies[link] {
            Some(b) => from_pose(self.physics.bodies[b].position()),
            None => {
                let j = self
                    .robot
                    .parent_joint(link)
                    .expect("a frame-only link has a parent");
                let joint = &self.robot.joints[j];
                self.link_pose(joint.parent) * joint.transform(self.joint_position(j))
            }
        }
    }

    /// World pose of every link.
    pub fn link_poses(&self) -> Vec<Isometry3<f64>> {
        (0..self.robot.links.len())
            .map(|i| self.link_pose(i))
            .collect()
    }

    /// The hand point (grasp point) in the world frame.
    pub fn hand_point(&self) -> Vector3<f64> {
        (self.link_pose(self.hand_link) * self.hand_point)
            .translation
            .vector
    }

    /// The robot's root link's pose in the world (the scenario's `[robot]` base pose).
    pub fn base(&self) -> Isometry3<f64> {
        self.base
    }

    /// World pose of loose object `kind` (its index in the task's objects).
    pub fn object_pose(&self, kind: usize) -> Option<Isometry3<f64>> {
        self.objects
            .iter()
            .find(|o| o.0 == kind)
            .map(|o| from_pose(self.physics.bodies[o.1].position()))
    }

    /// The loose objects in the world (indices in the task's objects).
    pub fn object_kinds(&self) -> Vec<usize> {
        self.objects.iter().map(|o| o.0).collect()
    }

    /// "Close" the gripper on `kind`: fixes the object to the hand where it is, if the hand point
    /// is within the grasp tolerance of its centre (the paper's hard-coded gripper). Returns
    /// whether it grasped.
    pub fn close(&mut self, kind: usize) -> bool {
        self.close_at(kind, None)
    }

    /// Like [`Self::close`], but the gripper brings the object's centre to `offset` (m, in the
    /// hand link's frame) as it closes, as a gripper centres what it grasps; its orientation
    /// relative to the hand is kept.
    pub fn close_at(&mut self, kind: usize, offset: Option<Vector3<f64>>) -> bool {
        let Some(&(_, body, _)) = self.objects.iter().find(|o| o.0 == kind) else {
            return false;
        };
        let Some(hand_body) = self.link_bodies[self.hand_link] else {
            return false;
        };
        let obj = from_pose(self.physics.bodies[body].position());
        if (obj.translation.vector - self.hand_point()).norm() > self.params.grasp_tolerance_m
            || self.grasp.is_some()
        {
            return false;
        }
        let hand = self.link_pose(self.hand_link);
        let mut rel = hand.inverse() * obj;
        if let Some(o) = offset {
            rel.translation.vector = o;
        }
        let joint = FixedJointBuilder::new()
            .local_frame1(to_pose(&rel))
            .local_frame2(Pose::IDENTITY)
            .contacts_enabled(false);
        let h = self
            .physics
            .impulse_joints
            .insert(hand_body, body, joint, true);
        self.grasp = Some((kind, h));
        true
    }

    /// "Open" the gripper: releases whatever is held.
    pub fn open(&mut self) {
        if let Some((_, h)) = self.grasp.take() {
            self.physics.impulse_joints.remove(h, true);
        }
    }

    /// The centre of `kind` in the hand link's frame (m).
    pub fn offset_in_hand(&self, kind: usize) -> Option<Vector3<f64>> {
        let obj = self.object_pose(kind)?;
        Some(
            (self.link_pose(self.hand_link).inverse() * obj)
                .translation
                .vector,
        )
    }

    /// The object held, if any.
    pub fn grasped(&self) -> Option<usize> {
        self.grasp.map(|g| g.0)
    }

    /// The name of object `kind` (its index in the task's objects).
    pub fn object_name(&self, kind: usize) -> &str {
        &self.task.def.objects[kind].name
    }
}

/// The robot's joint `name`, or the error naming it.
fn find_joint(robot: &Robot, name: &str) -> Result<usize, SimError> {
    robot.joint_index(name).map_err(|_| SimError::Missing {
        what: "joint",
        name: name.into(),
    })
}

/// The collision group of every robot collider: they do not collide with each other.
const ROBOT: Group = Group::GROUP_3;

/// Whether each link of `robot` is moved by the joint `first` (the link it carries and every
/// link below it).
fn arm_moved_links(robot: &Robot, first: usize) -> Vec<bool> {
    let mut moved = vec![false; robot.links.len()];
    moved[robot.joints[first].child] = true;
    // `Robot::joints` is sorted from the root to the leaves: one pass reaches every descendant.
    for j in &robot.joints {
        moved[j.child] |= moved[j.parent];
    }
    moved
}

/// The arm's URDF loaded by rapier3d-urdf, its root fixed at the arm's root pose in the world;
/// bodies never fall asleep (a sleeping arm ignores new motor targets). A collision mesh
/// becomes its convex hull, as in the kinematic model ([`crate::robot::load_convex_hull`]).
fn load_urdf(arm: &Arm) -> Result<(UrdfRobot, urdf_rs::Robot), SimError> {
    let urdf_error = |message: String| SimError::Urdf {
        path: arm.urdf.display().to_string(),
        message,
    };
    let options = UrdfLoaderOptions {
        make_roots_fixed: true,
        shift: to_pose(&arm.root_pose),
        rigid_body_blueprint: RigidBodyBuilder::dynamic().can_sleep(false),
        mesh_converter: Some(MeshConverter::ConvexHull),
        ..Default::default()
    };
    let (loaded, mut urdf) = UrdfRobot::from_file(&arm.urdf, options.clone(), None)
        .map_err(|e| urdf_error(format!("{e:#}")))?;
    let anchored = anchor_empty_roots(&mut urdf);
    // rapier3d-urdf joins a mesh's file name to the URDF's directory, so a `package://` or
    // `file://` mesh would get no collider: the meshes are loaded again from the files the
    // kinematic model found for them.
    let paths = MeshPaths::for_file(&arm.urdf, &arm.package_path);
    let mut meshes = false;
    for link in &mut urdf.links {
        for c in &mut link.collision {
            if let urdf_rs::Geometry::Mesh { filename, .. } = &mut c.geometry {
                let found = paths
                    .resolve(filename)
                    .map_err(|m| urdf_error(format!("link `{}`: {m}", link.name)))?;
                *filename = found.display().to_string();
                meshes = true;
            }
        }
    }
    if !meshes && !anchored {
        return Ok((loaded, urdf));
    }
    // Every file name is now absolute, which `Path::join` keeps as it is.
    let loaded = UrdfRobot::from_robot(&urdf, options, Path::new("/"));
    Ok((loaded, urdf))
}

/// rapier3d-urdf (0.36) drops an empty root link (no visual, collision or inertial: the Kinova's
/// `base`) and anchors its fixed children at the root's pose, losing the fixed joint's origin
/// (the Kinova's quarter turn about z between `base` and `j2s6s200_link_base`): the physics arm
/// then stands turned from the kinematic one. Such a root is given a unit mass, which a fixed
/// body ignores, so that it is kept and its fixed joints place their children. Returns whether
/// a root was changed (the robot must then be built again from `urdf`).
fn anchor_empty_roots(urdf: &mut urdf_rs::Robot) -> bool {
    let identity = |o: &urdf_rs::Pose| o.xyz.0 == [0.0; 3] && o.rpy.0 == [0.0; 3];
    let mut changed = false;
    for link in &mut urdf.links {
        let is_root = !urdf.joints.iter().any(|j| j.child.link == link.name);
        let empty =
            link.visual.is_empty() && link.collision.is_empty() && link.inertial.mass.value == 0.0;
        let displaced = urdf.joints.iter().any(|j| {
            j.parent.link == link.name
                && matches!(j.joint_type, urdf_rs::JointType::Fixed)
                && !identity(&j.origin)
        });
        if is_root && empty && displaced {
            link.inertial.mass.value = 1.0;
            changed = true;
        }
    }
    changed
}

/// Every joint's target at the start: the arm's posture, the context's joints at the
/// layout's values, the arm's joints at `arm_start`.
fn start_targets(arm: &Arm, layout: &SceneLayout, arm_start: &[f64]) -> Result<Vec<f64>, SimError> {
    let mut turned = Vec::new();
    for (name, v) in layout.context_joints() {
        turned.push((find_joint(&arm.robot, name)?, v));
    }
    Ok(arm.full_posture(&turned, arm_start))
}

/// Every joint but the arm's driven ones is held at its posture for the whole run (the HOAP-2's
/// legs, waist and left arm, a gripper's fingers, and a context's joints at its values): they
/// become fixed joints with the posture value baked into the joint frame. The multibody then
/// has the arm's degrees of freedom alone (the HOAP-2: 4 instead of 25, a mass matrix 40x
/// cheaper to update); [`World::fix_still_links`] then
/// takes the links those joints carry out of it.
fn hold_undriven_joints(
    urdf_robot: &mut UrdfRobot,
    urdf: &urdf_rs::Robot,
    robot: &Robot,
    arm: &[usize],
    targets: &[f64],
) -> Result<(), SimError> {
    for j in &mut urdf_robot.joints {
        let i = robot.joint_index(&urdf.joints[j.urdf_joint_index].name)?;
        if arm.contains(&i) {
            continue;
        }
        // rapier3d-urdf puts a joint's axis along its frame's local x.
        let held = match robot.joints[i].kind {
            JointKind::Revolute { .. } | JointKind::Continuous { .. } => {
                Pose::from_rotation(Rotation::from_rotation_x(targets[i] as f32))
            }
            JointKind::Prismatic { .. } => {
                Pose::from_translation(Vector::new(targets[i] as f32, 0.0, 0.0))
            }
            JointKind::Fixed => continue,
        };
        j.joint.local_frame1 *= held;
        j.joint.locked_axes = JointAxesMask::LOCKED_FIXED_AXES;
        j.joint.limit_axes = JointAxesMask::empty();
    }
    Ok(())
}

/// Where the robot's parts went in the physics world, by the robot model's link and joint
/// indices.
struct InsertedRobot {
    link_bodies: Vec<Option<RigidBodyHandle>>,
    link_colliders: Vec<Vec<ColliderHandle>>,
    joint_handles: Vec<Option<MultibodyJointHandle>>,
}

/// Inserts the robot as one multibody (no self-contacts) and maps its handles to the robot
/// model's indices.
fn insert_robot(
    physics: &mut PhysicsWorld,
    urdf_robot: UrdfRobot,
    urdf: &urdf_rs::Robot,
    robot: &Robot,
) -> Result<InsertedRobot, SimError> {
    let link_names: Vec<String> = urdf_robot
        .links
        .iter()
        .map(|l| urdf.links[l.urdf_link_index].name.clone())
        .collect();
    let joint_names: Vec<String> = urdf_robot
        .joints
        .iter()
        .map(|j| urdf.joints[j.urdf_joint_index].name.clone())
        .collect();
    let handles = urdf_robot.insert_using_multibody_joints(
        &mut physics.bodies,
        &mut physics.colliders,
        &mut physics.multibody_joints,
        UrdfMultibodyOptions::DISABLE_SELF_CONTACTS,
    );
    let mut link_bodies = vec![None; robot.links.len()];
    let mut link_colliders: Vec<Vec<ColliderHandle>> = vec![Vec::new(); robot.links.len()];
    for (name, h) in link_names.iter().zip(&handles.links) {
        let i = robot.link_index(name)?;
        link_bodies[i] = Some(h.body);
        link_colliders[i] = h.colliders.iter().map(|c| c.handle).collect();
    }
    let mut joint_handles = vec![None; robot.joints.len()];
    for (name, h) in joint_names.iter().zip(&handles.joints) {
        joint_handles[robot.joint_index(name)?] = h.joint;
    }
    Ok(InsertedRobot {
        link_bodies,
        link_colliders,
        joint_handles,
    })
}
