//! `imitate robot URDF [--base LINK --tip LINK]`: what imitate reads of a robot description,
//! the first thing to run on one's own arm: the link tree with each link's collision shapes,
//! and the chain between two links with its joints' limits and speed limits, its reach and the
//! tip's place at the zero posture.

use clap::Args;
use imitate::robot::{Chain, JointKind, Robot, Shape};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// `imitate robot`.
#[derive(Debug, Args)]
pub struct RobotArgs {
    /// The URDF file.
    urdf: PathBuf,
    /// The arm's base link (with --tip: print the chain between them).
    #[arg(long, value_name = "LINK", requires = "tip")]
    base: Option<String>,
    /// The arm's tip link, the hand point (with --base).
    #[arg(long, value_name = "LINK", requires = "base")]
    tip: Option<String>,
    /// A directory holding ROS packages, for `package://` mesh paths (searched before the
    /// URDF's own ancestors; repeat for several).
    #[arg(long, value_name = "DIR")]
    package_path: Vec<PathBuf>,
}

/// Prints the robot; exit 2 (one line naming the file and what is wrong) on a bad file or link.
pub fn robot(a: RobotArgs) -> anyhow::Result<ExitCode> {
    let robot = Robot::from_file_with(&a.urdf, &a.package_path)?;
    let chain = match (&a.base, &a.tip) {
        (Some(base), Some(tip)) => Some(Chain::between(&robot, base, tip, |_| None)?),
        _ => None,
    };
    let mut out = String::new();
    let w = &mut out;
    let movable = robot.joints.iter().filter(|j| j.kind.is_movable()).count();
    writeln!(
        w,
        "robot `{}` ({}): {} links, {} joints ({movable} movable), root `{}`",
        robot.name,
        a.urdf.display(),
        robot.links.len(),
        robot.joints.len(),
        robot.links[robot.root].name
    )?;
    writeln!(
        w,
        "\nlink tree (joint type, then the link and its collision shapes):"
    )?;
    tree(w, &robot, robot.root, "")?;
    match (&chain, &a.base, &a.tip) {
        (Some(c), Some(base), Some(tip)) => describe_chain(w, &robot, c, base, tip)?,
        _ => {
            let leaves: Vec<&str> = (0..robot.links.len())
                .filter(|&l| !robot.joints.iter().any(|j| j.parent == l))
                .map(|l| robot.links[l].name.as_str())
                .collect();
            writeln!(
                w,
                "\nGive --base LINK --tip LINK for an arm's chain (the tree's leaves: {}).",
                leaves.join(", ")
            )?;
        }
    }
    super::emit(&out)?;
    Ok(ExitCode::SUCCESS)
}

/// The subtree under `link`, one line a link, indented by depth.
fn tree(w: &mut String, robot: &Robot, link: usize, indent: &str) -> std::fmt::Result {
    let l = &robot.links[link];
    writeln!(w, "{indent}{}{}", l.name, shapes_brief(&l.collisions))?;
    let children: Vec<usize> = (0..robot.joints.len())
        .filter(|&j| robot.joints[j].parent == link)
        .collect();
    for j in children {
        let joint = &robot.joints[j];
        write!(w, "{indent}  [{} {}] ", joint.kind.type_name(), joint.name)?;
        // The child on the same line as its joint, its own children below.
        let mut sub = String::new();
        tree(&mut sub, robot, joint.child, &format!("{indent}  "))?;
        w.push_str(sub.trim_start());
    }
    Ok(())
}

/// `: 2 shapes (cylinder, sphere)`, or nothing for a link without collision shapes.
fn shapes_brief(shapes: &[imitate::robot::Geometry]) -> String {
    if shapes.is_empty() {
        return String::new();
    }
    let kinds: Vec<&str> = shapes.iter().map(|g| shape_kind(&g.shape)).collect();
    format!(": {}", kinds.join(", "))
}

fn shape_kind(s: &Shape) -> &'static str {
    match s {
        Shape::Box { .. } => "box",
        Shape::Cylinder { .. } => "cylinder",
        Shape::Sphere { .. } => "sphere",
        Shape::ConvexMesh(_) => "mesh hull",
    }
}

/// One shape with its sizes (mm) and where it sits in its link (mm).
fn shape_line(g: &imitate::robot::Geometry) -> String {
    let what = match &g.shape {
        Shape::Box { half_extents: h } => format!(
            "box {:.0} x {:.0} x {:.0} mm",
            2000.0 * h.x,
            2000.0 * h.y,
            2000.0 * h.z
        ),
        Shape::Cylinder {
            radius,
            half_length,
        } => format!(
            "cylinder radius {:.0} mm, length {:.0} mm",
            1000.0 * radius,
            2000.0 * half_length
        ),
        Shape::Sphere { radius } => format!("sphere radius {:.0} mm", 1000.0 * radius),
        Shape::ConvexMesh(h) => format!(
            "convex hull of {} ({} vertices)",
            h.source.display(),
            h.vertices.len()
        ),
    };
    format!("{what} at {} mm", mm(&g.origin.translation.vector))
}

/// A point in m as `[x, y, z]` in whole mm (no `-0`).
fn mm(p: &nalgebra::Vector3<f64>) -> String {
    let c: Vec<String> = p
        .iter()
        .map(|v| format!("{:.0}", (1000.0 * v).round() + 0.0))
        .collect();
    format!("[{}]", c.join(", "))
}

fn describe_chain(
    w: &mut String,
    robot: &Robot,
    chain: &Chain,
    base: &str,
    tip: &str,
) -> anyhow::Result<()> {
    writeln!(
        w,
        "\nchain `{base}` -> `{tip}`: {} controlled joints",
        chain.dofs()
    )?;
    writeln!(
        w,
        "  {:<3} {:<24} {:<10} {:>22} {:>16}",
        "#", "joint", "type", "limits", "speed limit"
    )?;
    for (i, name) in chain.names().iter().enumerate() {
        let j = &robot.joints[robot.joint_index(name)?];
        let [lo, hi] = chain.limits()[i];
        let v = chain.max_velocity()[i];
        let (limits, speed) = match j.kind {
            JointKind::Prismatic { .. } => (
                format!("[{:.1}, {:.1}] mm", 1000.0 * lo, 1000.0 * hi),
                speed_text(v * 1000.0, "mm/s"),
            ),
            _ => (
                format!("[{:.1}, {:.1}] deg", lo.to_degrees(), hi.to_degrees()),
                speed_text(v.to_degrees(), "deg/s"),
            ),
        };
        writeln!(
            w,
            "  {:<3} {:<24} {:<10} {:>22} {:>16}",
            i + 1,
            name,
            j.kind.type_name(),
            limits,
            speed
        )?;
    }
    let zero = vec![0.0; chain.dofs()];
    let (first, reach) = chain.reach_within_limits();
    let p = chain.position(&zero);
    writeln!(
        w,
        "  reach    {reach:.3} m from the first joint (at {} mm in `{base}`), the farthest the tip gets inside the joint limits",
        mm(&first)
    )?;
    writeln!(
        w,
        "  tip      at {} mm in `{base}` at the zero posture",
        mm(&p)
    )?;
    writeln!(w, "  collision shapes of the links the chain moves:")?;
    let tip_index = robot.link_index(tip)?;
    let mut moved = Vec::new();
    let mut l = tip_index;
    while let Some(j) = robot.parent_joint(l) {
        moved.push(l);
        if robot.links[robot.joints[j].parent].name == base {
            break;
        }
        l = robot.joints[j].parent;
    }
    moved.reverse();
    for l in moved {
        let link = &robot.links[l];
        if link.collisions.is_empty() {
            writeln!(w, "    {}: none", link.name)?;
        }
        for g in &link.collisions {
            writeln!(w, "    {}: {}", link.name, shape_line(g))?;
        }
    }
    Ok(())
}

fn speed_text(v: f64, unit: &str) -> String {
    if v.is_finite() {
        format!("{v:.1} {unit}")
    } else {
        "none".into()
    }
}
