use super::RobotError;
use super::mesh::{ConvexHull, MeshPaths, load_convex_hull, mesh_error};
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use std::path::{Path, PathBuf};

/// A primitive shape in its own frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A box centred on the origin.
    Box {
        /// Half the size along x, y, z (m).
        half_extents: Vector3<f64>,
    },
    /// A cylinder along the local z axis, centred on the origin (URDF convention).
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Half the length (m).
        half_length: f64,
    },
    /// A sphere centred on the origin.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A URDF `<mesh>` (STL or OBJ), taken as its convex hull.
    ConvexMesh(ConvexHull),
}

/// A shape placed in a link's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// Pose of the shape in the link frame.
    pub origin: Isometry3<f64>,
    /// The shape.
    pub shape: Shape,
}

/// A rigid link.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// URDF name.
    pub name: String,
    /// Mass (kg); 0 for frame-only links.
    pub mass: f64,
    /// Collision shapes.
    pub collisions: Vec<Geometry>,
    /// Visual shapes.
    pub visuals: Vec<Geometry>,
    /// Visual colour, RGBA in [0, 1].
    pub color: [f64; 4],
}

/// How a joint moves.
#[derive(Debug, Clone, PartialEq)]
pub enum JointKind {
    /// Rotation about `axis` (child frame) within `limits` (rad).
    Revolute {
        /// Unit rotation axis.
        axis: Unit<Vector3<f64>>,
        /// [lower, upper] in radians.
        limits: [f64; 2],
        /// Largest speed (rad/s), URDF `<limit velocity>`; infinite when the file gives none (0).
        max_velocity: f64,
    },
    /// Translation along `axis` (child frame) within `limits` (m).
    Prismatic {
        /// Unit translation axis.
        axis: Unit<Vector3<f64>>,
        /// [lower, upper] in metres.
        limits: [f64; 2],
        /// Largest speed (m/s), URDF `<limit velocity>`; infinite when the file gives none (0).
        max_velocity: f64,
    },
    /// Rotation about `axis` without limits (URDF `continuous`). A chain that controls it
    /// bounds it to a full turn either way ([`super::CONTINUOUS_RANGE_RAD`]: the
    /// reproduction's joint constraints need bounds).
    Continuous {
        /// Unit rotation axis.
        axis: Unit<Vector3<f64>>,
        /// Largest speed (rad/s); infinite when the file gives none.
        max_velocity: f64,
    },
    /// No motion.
    Fixed,
}

impl JointKind {
    /// True for a joint that moves (revolute, prismatic or continuous).
    pub fn is_movable(&self) -> bool {
        !matches!(self, JointKind::Fixed)
    }

    /// The URDF type's name, as a message names it.
    pub fn type_name(&self) -> &'static str {
        match self {
            JointKind::Revolute { .. } => "revolute",
            JointKind::Prismatic { .. } => "prismatic",
            JointKind::Continuous { .. } => "continuous",
            JointKind::Fixed => "fixed",
        }
    }
}

/// A joint between a parent and a child link.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// URDF name.
    pub name: String,
    /// Index of the parent link.
    pub parent: usize,
    /// Index of the child link.
    pub child: usize,
    /// Pose of the joint frame in the parent link frame.
    pub origin: Isometry3<f64>,
    /// Motion.
    pub kind: JointKind,
}

impl Joint {
    /// Transform from the child frame to the parent frame at position `q` (ignored if fixed).
    pub fn transform(&self, q: f64) -> Isometry3<f64> {
        match &self.kind {
            JointKind::Revolute { axis, .. } | JointKind::Continuous { axis, .. } => {
                self.origin * UnitQuaternion::from_axis_angle(axis, q)
            }
            JointKind::Prismatic { axis, .. } => {
                self.origin * Translation3::from(axis.into_inner() * q)
            }
            JointKind::Fixed => self.origin,
        }
    }

    /// Limits of a revolute (rad) or prismatic (m) joint.
    pub fn limits(&self) -> Option<[f64; 2]> {
        match self.kind {
            JointKind::Revolute { limits, .. } | JointKind::Prismatic { limits, .. } => {
                Some(limits)
            }
            JointKind::Continuous { .. } | JointKind::Fixed => None,
        }
    }
}

/// A robot: a tree of links joined by revolute, prismatic, continuous and fixed joints.
///
/// Joints are stored parent-before-child, so one pass computes every link pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// URDF robot name.
    pub name: String,
    /// Links, URDF order.
    pub links: Vec<Link>,
    /// Joints, sorted from the root to the leaves.
    pub joints: Vec<Joint>,
    /// The root link.
    pub root: usize,
    parent_joint: Vec<Option<usize>>,
}

/// URDF `<origin xyz rpy>`: rotation R = Rz(yaw) Ry(pitch) Rx(roll), then translation.
pub(crate) fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    )
}

impl Robot {
    /// Reads and checks a URDF file; its meshes are looked for relative to it.
    pub fn from_file(path: &Path) -> Result<Self, RobotError> {
        Self::from_file_with(path, &[])
    }

    /// Reads and checks a URDF file, `package://` meshes looked for under `package_path`
    /// first ([`MeshPaths`]).
    pub fn from_file_with(path: &Path, package_path: &[PathBuf]) -> Result<Self, RobotError> {
        let text = std::fs::read_to_string(path).map_err(|source| RobotError::Io {
            path: path.into(),
            source,
        })?;
        let urdf = parse(&text, &path.display().to_string())?;
        Self::from_urdf(
            &urdf,
            &path.display().to_string(),
            &MeshPaths::for_file(path, package_path),
        )
    }

    /// Parses URDF text; `source_name` names it in errors, meshes are looked for relative to
    /// the working directory.
    ///
    /// Revolute, prismatic, continuous and fixed joints and box, cylinder, sphere and mesh
    /// (STL, OBJ) collision geometry are modelled: anything else is an error, never silently
    /// mapped to something else.
    pub fn from_urdf_str(text: &str, source_name: &str) -> Result<Self, RobotError> {
        Self::from_urdf(
            &parse(text, source_name)?,
            source_name,
            &MeshPaths::default(),
        )
    }

    /// From an already parsed URDF: its links with their shapes and colours, its joints
    /// ordered parents before children from the single root.
    pub fn from_urdf(
        urdf: &urdf_rs::Robot,
        source_name: &str,
        meshes: &MeshPaths,
    ) -> Result<Self, RobotError> {
        let links = urdf
            .links
            .iter()
            .map(|l| link_from_urdf(l, &urdf.materials, source_name, meshes))
            .collect::<Result<Vec<_>, _>>()?;
        let index = |name: &str| links.iter().position(|l| l.name == name);
        let mut parent_joint: Vec<Option<usize>> = vec![None; links.len()];
        let mut unsorted = Vec::with_capacity(urdf.joints.len());
        for j in &urdf.joints {
            let kind = joint_kind(j, source_name)?;
            let parent = index(&j.parent.link).ok_or_else(|| {
                structure(
                    source_name,
                    format!(
                        "joint `{}`: unknown parent link `{}`",
                        j.name, j.parent.link
                    ),
                )
            })?;
            let child = index(&j.child.link).ok_or_else(|| {
                structure(
                    source_name,
                    format!("joint `{}`: unknown child link `{}`", j.name, j.child.link),
                )
            })?;
            if parent_joint[child].is_some() {
                return Err(structure(
                    source_name,
                    format!("link `{}` has two parent joints", j.child.link),
                ));
            }
            parent_joint[child] = Some(unsorted.len());
            unsorted.push(Joint {
                name: j.name.clone(),
                parent,
                child,
                origin: pose(&j.origin),
                kind,
            });
        }
        let roots: Vec<usize> = (0..links.len())
            .filter(|&i| parent_joint[i].is_none())
            .collect();
        if roots.len() != 1 {
            let names: Vec<&str> = roots.iter().map(|&i| links[i].name.as_str()).collect();
            return Err(structure(
                source_name,
                format!("expected one root link, found {}: {names:?}", roots.len()),
            ));
        }
        let root = roots[0];
        let joints = parents_first(root, &unsorted).ok_or_else(|| {
            structure(
                source_name,
                "the joints form a cycle or a detached part".into(),
            )
        })?;
        let mut parent_joint = vec![None; links.len()];
        for (i, j) in joints.iter().enumerate() {
            parent_joint[j.child] = Some(i);
        }
        Ok(Self {
            name: urdf.name.clone(),
            links,
            joints,
            root,
            parent_joint,
        })
    }

    /// Index of a link by name.
    pub fn link_index(&self, name: &str) -> Result<usize, RobotError> {
        self.links
            .iter()
            .position(|l| l.name == name)
            .ok_or_else(|| RobotError::UnknownName {
                element: "link",
                name: name.into(),
                robot: self.name.clone(),
                nearest: super::nearest_names(name, self.links.iter().map(|l| l.name.as_str())),
            })
    }

    /// Index of a joint by name.
    pub fn joint_index(&self, name: &str) -> Result<usize, RobotError> {
        self.joints
            .iter()
            .position(|j| j.name == name)
            .ok_or_else(|| RobotError::UnknownName {
                element: "joint",
                name: name.into(),
                robot: self.name.clone(),
                nearest: super::nearest_names(name, self.joints.iter().map(|j| j.name.as_str())),
            })
    }

    /// The joint whose child is `link`, if any.
    pub fn parent_joint(&self, link: usize) -> Option<usize> {
        self.parent_joint[link]
    }

    /// All joint positions zero.
    pub fn zero_positions(&self) -> Vec<f64> {
        vec![0.0; self.joints.len()]
    }

    /// World pose of every link, with the root at `base` and joint `i` at `q[i]` (rad).
    pub fn link_poses(&self, base: &Isometry3<f64>, q: &[f64]) -> Vec<Isometry3<f64>> {
        let mut poses = vec![Isometry3::identity(); self.links.len()];
        poses[self.root] = *base;
        for (i, j) in self.joints.iter().enumerate() {
            poses[j.child] = poses[j.parent] * j.transform(q[i]);
        }
        poses
    }

    /// [lower, upper] of a revolute (rad) or prismatic (m) joint by name, as the URDF gives
    /// them.
    pub fn joint_limits(&self, name: &str) -> Option<[f64; 2]> {
        self.joints
            .iter()
            .find(|j| j.name == name)
            .and_then(Joint::limits)
    }

    /// Number of joints that move (degrees of freedom).
    pub fn dofs(&self) -> usize {
        self.joints.iter().filter(|j| j.kind.is_movable()).count()
    }
}

/// urdf-rs's reading of URDF text, its error naming the file, and the line and column where
/// the text is not well-formed XML.
fn parse(text: &str, source_name: &str) -> Result<urdf_rs::Robot, RobotError> {
    urdf_rs::read_from_string(text).map_err(|e| RobotError::Parse {
        source_name: match xml_error_position(text) {
            Some((line, column, _)) => format!("{source_name}:{line}:{column}"),
            None => source_name.into(),
        },
        message: match xml_error_position(text) {
            Some((_, _, message)) => message,
            None => e.to_string(),
        },
    })
}

/// Where (1-based line and column) and why `text` is not well-formed XML, by xml-rs; `None`
/// when it is.
fn xml_error_position(text: &str) -> Option<(u64, u64, String)> {
    use xml::common::Position as _;
    let mut reader = xml::reader::EventReader::from_str(text);
    loop {
        match reader.next() {
            Ok(xml::reader::XmlEvent::EndDocument) => return None,
            Ok(_) => {}
            Err(e) => {
                let p = e.position();
                return Some((p.row + 1, p.column + 1, e.msg().to_string()));
            }
        }
    }
}

/// A part of the robot file the model does not support.
fn unsupported(
    source_name: &str,
    element: &'static str,
    name: &str,
    message: String,
) -> RobotError {
    RobotError::Unsupported {
        source_name: source_name.into(),
        element,
        name: name.into(),
        message,
    }
}

/// The robot file's links and joints do not form one tree.
fn structure(source_name: &str, message: String) -> RobotError {
    RobotError::Structure {
        source_name: source_name.into(),
        message,
    }
}

/// One URDF link: its collision shapes (box, cylinder, sphere or a mesh's convex hull; an
/// all-zero box is none), its visual shapes (the primitives: a visual mesh is not read, the
/// recording draws the collision shapes) and its colour (its own material's, or the named
/// material's, or grey).
fn link_from_urdf(
    l: &urdf_rs::Link,
    materials: &[urdf_rs::Material],
    source_name: &str,
    meshes: &MeshPaths,
) -> Result<Link, RobotError> {
    let geometry = |g: &urdf_rs::Geometry,
                    origin: &urdf_rs::Pose,
                    visual: bool|
     -> Result<Option<Geometry>, RobotError> {
        let shape = match g {
            urdf_rs::Geometry::Box { size } => {
                if size.iter().all(|s| *s == 0.0) {
                    return Ok(None);
                }
                Shape::Box {
                    half_extents: Vector3::new(size[0], size[1], size[2]) / 2.0,
                }
            }
            urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
                radius: *radius,
                half_length: length / 2.0,
            },
            urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: *radius },
            urdf_rs::Geometry::Mesh { .. } if visual => return Ok(None),
            urdf_rs::Geometry::Mesh { filename, scale } => {
                let path = meshes
                    .resolve(filename)
                    .map_err(|m| mesh_error(source_name, &l.name, m))?;
                let scale = scale.map_or([1.0; 3], |s| s.0);
                Shape::ConvexMesh(
                    load_convex_hull(&path, scale)
                        .map_err(|m| mesh_error(source_name, &l.name, m))?,
                )
            }
            other => {
                return Err(unsupported(
                    source_name,
                    "link",
                    &l.name,
                    format!(
                        "geometry {other:?} is not supported; use box, cylinder, sphere or \
                             an STL or OBJ mesh"
                    ),
                ));
            }
        };
        Ok(Some(Geometry {
            origin: pose(origin),
            shape,
        }))
    };
    let collisions = l
        .collision
        .iter()
        .map(|c| geometry(&c.geometry, &c.origin, false))
        .collect::<Result<Vec<_>, _>>()?;
    let visuals = l
        .visual
        .iter()
        .map(|v| geometry(&v.geometry, &v.origin, true))
        .collect::<Result<Vec<_>, _>>()?;
    let color = l
        .visual
        .iter()
        .find_map(|v| v.material.as_ref().and_then(|m| m.color.as_ref()))
        .or_else(|| {
            let name = l
                .visual
                .iter()
                .find_map(|v| v.material.as_ref().map(|m| m.name.clone()))?;
            materials
                .iter()
                .find(|m| m.name == name)
                .and_then(|m| m.color.as_ref())
        })
        .map_or([0.7, 0.7, 0.7, 1.0], |c| c.rgba.0);
    Ok(Link {
        name: l.name.clone(),
        mass: l.inertial.mass.value,
        collisions: collisions.into_iter().flatten().collect(),
        visuals: visuals.into_iter().flatten().collect(),
        color,
    })
}

/// A URDF joint's kind: revolute or prismatic (a unit axis, ordered limits, a non-negative
/// velocity limit, 0 meaning none), continuous (a unit axis, no limits) or fixed. Floating and
/// planar joints are refused.
fn joint_kind(j: &urdf_rs::Joint, source_name: &str) -> Result<JointKind, RobotError> {
    let fail = |message: String| unsupported(source_name, "joint", &j.name, message);
    let axis = || {
        let a = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
        Unit::try_new(a, 1e-12).ok_or_else(|| fail("zero axis".into()))
    };
    let limit = &j.limit;
    let max_velocity = || {
        if limit.velocity.is_nan() || limit.velocity < 0.0 {
            return Err(fail(format!(
                "limit velocity {} is negative",
                limit.velocity
            )));
        }
        Ok(if limit.velocity > 0.0 {
            limit.velocity
        } else {
            f64::INFINITY
        })
    };
    let limits = || {
        if limit.lower.is_nan() || limit.upper.is_nan() || limit.lower > limit.upper {
            return Err(fail(format!(
                "limit lower {} above upper {}",
                limit.lower, limit.upper
            )));
        }
        Ok([limit.lower, limit.upper])
    };
    match j.joint_type {
        urdf_rs::JointType::Revolute => Ok(JointKind::Revolute {
            axis: axis()?,
            limits: limits()?,
            max_velocity: max_velocity()?,
        }),
        urdf_rs::JointType::Prismatic => Ok(JointKind::Prismatic {
            axis: axis()?,
            limits: limits()?,
            max_velocity: max_velocity()?,
        }),
        urdf_rs::JointType::Continuous => Ok(JointKind::Continuous {
            axis: axis()?,
            max_velocity: max_velocity()?,
        }),
        urdf_rs::JointType::Fixed => Ok(JointKind::Fixed),
        ref other => Err(fail(format!(
            "type {other:?} is not supported; use revolute, prismatic, continuous or fixed"
        ))),
    }
}

/// The joints walked out from `root`, each after the joint of its parent link; `None` when some joint is
/// not reached (a cycle or a detached part).
fn parents_first(root: usize, unsorted: &[Joint]) -> Option<Vec<Joint>> {
    let mut joints = Vec::with_capacity(unsorted.len());
    let mut frontier = vec![root];
    while let Some(link) = frontier.pop() {
        for j in unsorted.iter().filter(|j| j.parent == link) {
            frontier.push(j.child);
            joints.push(j.clone());
        }
    }
    (joints.len() == unsorted.len()).then_some(joints)
}
