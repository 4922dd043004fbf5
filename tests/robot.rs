//! The HOAP-2 URDF and the kinematics built from it: known poses, finite differences, limits
//! read from the file.

use imitate::robot::{Chain, JointKind, Robot};
use nalgebra::Vector3;
use std::path::Path;

/// The HOAP-2 right arm's four joints (robots/hoap2_right_arm.toml).
const HOAP2_RIGHT_ARM: [&str; 4] = [
    "rarm_joint_1",
    "rarm_joint_2",
    "rarm_joint_3",
    "rarm_joint_4",
];

fn hoap2() -> Robot {
    Robot::from_file(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/hoap2.urdf"
    )))
    .expect("the shipped URDF loads")
}

fn arm(robot: &Robot) -> Chain {
    Chain::try_new(robot, "torso", "rarm_hand_point", &HOAP2_RIGHT_ARM, |_| 0.0).unwrap()
}

#[test]
fn whole_body_has_25_dofs_and_one_root() {
    let r = hoap2();
    assert_eq!(r.dofs(), 25);
    assert_eq!(r.links[r.root].name, "waist");
    // Every link but the root has exactly one parent joint.
    for (i, l) in r.links.iter().enumerate() {
        assert_eq!(r.parent_joint(i).is_some(), i != r.root, "{}", l.name);
    }
    for name in [
        "rarm_hand_point",
        "mouth",
        "camera",
        "head_link",
        "lleg_foot",
    ] {
        r.link_index(name).unwrap();
    }
}

#[test]
fn zero_pose_puts_the_hand_point_231_mm_ahead_of_the_shoulder() {
    let r = hoap2();
    let p = arm(&r).position(&[0.0; 4]);
    let shoulder = Vector3::new(-0.034, -0.0995, 0.090);
    assert!(
        (p - (shoulder + Vector3::new(0.231, 0.0, 0.0))).norm() < 1e-12,
        "{p}"
    );
}

#[test]
fn arms_down_posture_hangs_the_hand_below_the_shoulder() {
    let r = hoap2();
    let d = std::f64::consts::PI / 180.0;
    let p = arm(&r).position(&[90.0 * d, -10.0 * d, 10.0 * d, -25.0 * d]);
    let shoulder = Vector3::new(-0.034, -0.0995, 0.090);
    let rel = p - shoulder;
    assert!(rel.z < -0.18, "hand hangs down: {rel}");
    assert!(rel.y < 0.0, "abducted outward: {rel}");
}

#[test]
fn jacobian_matches_central_differences() {
    let r = hoap2();
    let c = arm(&r);
    let mut seed = 12345u64;
    let mut uniform = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..50 {
        let q: Vec<f64> = c
            .limits()
            .iter()
            .map(|[lo, hi]| lo + (hi - lo) * uniform())
            .collect();
        let (p, j) = c.position_jacobian(&q);
        assert!((p - c.position(&q)).norm() < 1e-15);
        let h = 1e-6;
        for i in 0..4 {
            let (mut a, mut b) = (q.clone(), q.clone());
            a[i] += h;
            b[i] -= h;
            let fd = (c.position(&a) - c.position(&b)) / (2.0 * h);
            assert!(
                (fd - j.column(i)).norm() < 1e-6,
                "joint {i} at {q:?}: {fd} vs {}",
                j.column(i)
            );
        }
    }
}

#[test]
fn pose_jacobians_match_central_differences() {
    // Column i is the tip's angular velocity per unit speed of joint i: the rotation vector of
    // R(q + h e_i) R(q - h e_i)^T over 2 h.
    let r = hoap2();
    let c = arm(&r);
    for q in [
        [0.3, -0.2, 0.1, -0.9],
        [1.2, -0.6, -1.1, -1.7],
        [-0.4, -1.2, 0.9, -0.2],
    ] {
        let (pose, jp, j) = c.pose_jacobians(&q);
        assert!((pose.to_homogeneous() - c.tip_pose(&q).to_homogeneous()).amax() < 1e-15);
        assert!((jp - c.position_jacobian(&q).1).amax() < 1e-15);
        let h = 1e-6;
        for i in 0..4 {
            let (mut a, mut b) = (q, q);
            a[i] += h;
            b[i] -= h;
            let turn = c.tip_pose(&a).rotation * c.tip_pose(&b).rotation.inverse();
            let fd = turn.scaled_axis() / (2.0 * h);
            assert!(
                (fd - j.column(i)).norm() < 1e-6,
                "joint {i} at {q:?}: {fd} vs {}",
                j.column(i)
            );
        }
    }
}

#[test]
fn a_point_held_by_the_tip_moves_with_it() {
    // The chain extended to a point fixed in the tip frame (a grasped object's centre) puts it
    // where the tip pose does, and its Jacobian matches central differences too.
    let r = hoap2();
    let c = arm(&r);
    let local = nalgebra::Vector3::new(0.004, -0.002, -0.014);
    let held = c.with_tip_offset(&local);
    for q in [[0.3, -0.2, 0.1, -0.9], [1.2, -0.6, -1.1, -1.7]] {
        let want = c.tip_point(&q, &nalgebra::Point3::from(local)).coords;
        assert!((held.position(&q) - want).norm() < 1e-15);
        let (_, j) = held.position_jacobian(&q);
        let h = 1e-6;
        for i in 0..4 {
            let (mut a, mut b) = (q, q);
            a[i] += h;
            b[i] -= h;
            let fd = (held.position(&a) - held.position(&b)) / (2.0 * h);
            assert!((fd - j.column(i)).norm() < 1e-6, "joint {i}");
        }
    }
}

#[test]
#[allow(clippy::approx_constant)] // 1.0472 is the value written in the URDF
fn limits_come_from_the_file() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/hoap2.urdf")).unwrap();
    let r = Robot::from_urdf_str(&text, "hoap2.urdf").unwrap();
    assert_eq!(arm(&r).limits()[3], [-2.0071, 0.01745]);
    let changed = text.replace(
        r#"lower="-2.0071" upper="0.01745""#,
        r#"lower="-1.5" upper="0.25""#,
    );
    let r2 = Robot::from_urdf_str(&changed, "changed.urdf").unwrap();
    assert_eq!(arm(&r2).limits()[3], [-1.5, 0.25]);
    // Speed limits too; a file without one (velocity 0) leaves the joint unbounded.
    assert_eq!(arm(&r).max_velocity(), [6.0; 4]);
    let slow = text.replace(
        r#"lower="-1.6755" upper="0.0175" effort="2.0" velocity="6.0""#,
        r#"lower="-1.6755" upper="0.0175" effort="2.0" velocity="1.5""#,
    );
    let r3 = Robot::from_urdf_str(&slow, "slow.urdf").unwrap();
    assert_eq!(arm(&r3).max_velocity(), [6.0, 1.5, 6.0, 6.0]);
    let unbounded = text.replace(r#"velocity="6.0""#, r#"velocity="0""#);
    let r4 = Robot::from_urdf_str(&unbounded, "unbounded.urdf").unwrap();
    assert!(arm(&r4).max_velocity().iter().all(|v| v.is_infinite()));
    let j = r.joint_index("head_joint_2").unwrap();
    assert!(matches!(
        r.joints[j].kind,
        JointKind::Revolute {
            limits: [-0.2618, 1.0472],
            ..
        }
    ));
}

#[test]
fn mouth_sits_where_the_numbers_say() {
    let r = hoap2();
    let poses = r.link_poses(&nalgebra::Isometry3::identity(), &r.zero_positions());
    let torso = poses[r.link_index("torso").unwrap()];
    let mouth = torso.inverse() * poses[r.link_index("mouth").unwrap()];
    assert!((mouth.translation.vector - Vector3::new(0.004, 0.0, 0.146)).norm() < 1e-12);
}

#[test]
fn unsupported_joint_types_are_errors_not_fixed_joints() {
    let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
        <joint name="float" type="floating"><parent link="a"/><child link="b"/></joint></robot>"#;
    let e = Robot::from_urdf_str(urdf, "r.urdf")
        .unwrap_err()
        .to_string();
    assert!(e.contains("float") && e.contains("Floating"), "{e}");
}

#[test]
fn two_roots_are_rejected() {
    let urdf = r#"<robot name="r"><link name="a"/><link name="b"/></robot>"#;
    let e = Robot::from_urdf_str(urdf, "r.urdf")
        .unwrap_err()
        .to_string();
    assert!(e.contains("one root"), "{e}");
}

#[test]
fn loads_in_rapier3d_urdf_with_every_link_and_joint() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/hoap2.urdf");
    let (robot, urdf) = rapier3d_urdf::UrdfRobot::from_file(
        path,
        rapier3d_urdf::UrdfLoaderOptions::default(),
        None,
    )
    .unwrap();
    // Frame-only links (hand points, mouth, camera) are squeezed into their parents.
    let frames = urdf
        .links
        .iter()
        .filter(|l| l.inertial.mass.value == 0.0 && l.visual.is_empty())
        .count();
    assert_eq!(robot.links.len(), urdf.links.len() - frames);
    assert_eq!(robot.joints.len(), urdf.joints.len() - frames);
}
