//! Kinematics of any URDF arm against descriptions that are not our own: the Franka Emika
//! Panda's forward kinematics against Franka's published Denavit-Hartenberg parameters, both
//! robots' Jacobians against central differences, a prismatic-and-revolute chain against a
//! hand computation, and the Panda's STL collision meshes against the raw files.

use imitate::robot::{Chain, Robot, Shape};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::FRAC_PI_2;
use std::path::{Path, PathBuf};

/// The HOAP-2 right arm's four joints (robots/hoap2_right_arm.toml).
const HOAP2_RIGHT_ARM: [&str; 4] = [
    "rarm_joint_1",
    "rarm_joint_2",
    "rarm_joint_3",
    "rarm_joint_4",
];

fn panda_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots/example-robot-data/robots/panda_description/urdf")
}

fn panda() -> Robot {
    Robot::from_file(&panda_dir().join("panda_collision.urdf")).expect("the vendored Panda loads")
}

fn hoap2() -> Robot {
    Robot::from_file(&Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/hoap2.urdf")).unwrap()
}

/// The Panda's arm, base to flange (panda_link8), every movable joint on the way controlled.
fn panda_arm(r: &Robot) -> Chain {
    Chain::between(r, "panda_link0", "panda_link8", |_| None).unwrap()
}

/// Franka's published parameters (Craig's modified convention), one row per joint and the
/// flange: (a, d, alpha) in m and rad.
const PANDA_DH: [(f64, f64, f64); 8] = [
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -FRAC_PI_2),
    (0.0, 0.316, FRAC_PI_2),
    (0.0825, 0.0, FRAC_PI_2),
    (-0.0825, 0.384, -FRAC_PI_2),
    (0.0, 0.0, FRAC_PI_2),
    (0.088, 0.0, FRAC_PI_2),
    (0.0, 0.107, 0.0),
];

/// The flange's pose in the base frame by the DH table: each row Rx(alpha) Tx(a) Rz(theta)
/// Tz(d), the flange's theta 0.
fn panda_dh(q: &[f64]) -> Isometry3<f64> {
    let mut t = Isometry3::identity();
    for (i, (a, d, alpha)) in PANDA_DH.iter().enumerate() {
        let theta = q.get(i).copied().unwrap_or(0.0);
        t = t
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), *alpha)
            * Translation3::new(*a, 0.0, 0.0)
            * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta)
            * Translation3::new(0.0, 0.0, *d);
    }
    t
}

/// `n` postures drawn uniformly inside the chain's limits.
fn postures(chain: &Chain, n: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            chain
                .limits()
                .iter()
                .map(|[lo, hi]| rng.random_range(*lo..=*hi))
                .collect()
        })
        .collect()
}

#[test]
fn panda_forward_kinematics_equal_franka_dh_parameters_at_1000_postures() {
    let r = panda();
    let arm = panda_arm(&r);
    assert_eq!(arm.dofs(), 7);
    let names: Vec<String> = (1..=7).map(|i| format!("panda_joint{i}")).collect();
    assert_eq!(arm.names(), names.as_slice());
    for q in postures(&arm, 1000, 31) {
        let urdf = arm.tip_pose(&q);
        let dh = panda_dh(&q);
        let dp = (urdf.translation.vector - dh.translation.vector).norm();
        assert!(dp < 1e-9, "position {dp} m apart at {q:?}");
        let dr = urdf.rotation.angle_to(&dh.rotation);
        assert!(dr < 1e-9, "orientation {dr} rad apart at {q:?}");
    }
}

#[test]
fn panda_limits_and_speed_limits_come_from_its_urdf() {
    let arm = panda_arm(&panda());
    assert_eq!(arm.limits()[3], [-3.0718, -0.0698]);
    assert_eq!(arm.limits()[5], [-0.0175, 3.7525]);
    assert_eq!(
        arm.max_velocity(),
        [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
    );
}

/// Every column of the position Jacobian (and, where given, the orientation Jacobian) within
/// `tol` of central differences of the forward kinematics.
fn check_jacobians(chain: &Chain, q: &[f64], tol: f64) {
    let h = 1e-6;
    let (pose, j, jw) = chain.pose_jacobians(q);
    let (p, j2) = chain.position_jacobian(q);
    assert_eq!(p, pose.translation.vector);
    assert_eq!(j, j2);
    for i in 0..chain.dofs() {
        let (mut a, mut b) = (q.to_vec(), q.to_vec());
        a[i] += h;
        b[i] -= h;
        let (ta, tb) = (chain.tip_pose(&a), chain.tip_pose(&b));
        let fd = (ta.translation.vector - tb.translation.vector) / (2.0 * h);
        assert!(
            (fd - j.column(i)).norm() < tol,
            "joint {i}: {fd} vs {}",
            j.column(i)
        );
        // The rotation from b to a, per unit of joint motion, as an angular velocity.
        let w = (ta.rotation * tb.rotation.inverse()).scaled_axis() / (2.0 * h);
        assert!(
            (w - jw.column(i)).norm() < tol,
            "joint {i}: {w} vs {}",
            jw.column(i)
        );
    }
}

#[test]
fn jacobians_match_central_differences_for_both_robots() {
    let panda = panda();
    let arm = panda_arm(&panda);
    for q in postures(&arm, 50, 7) {
        check_jacobians(&arm, &q, 1e-7);
    }
    let hoap2 = hoap2();
    let right = Chain::try_new(&hoap2, "waist", "rarm_hand_point", &HOAP2_RIGHT_ARM, |_| {
        0.0
    })
    .unwrap();
    for q in postures(&right, 50, 8) {
        check_jacobians(&right, &q, 1e-7);
    }
}

/// A turntable with a slide on it: a revolute joint about z at 0.1 m up, a prismatic joint
/// along the turned x axis 0.2 m out, the tip 0.05 m to the side of the slider.
const SLIDE_URDF: &str = r#"<robot name="slide">
  <link name="base"/><link name="turn"/><link name="slider"/><link name="tip"/>
  <joint name="turn" type="revolute"><parent link="base"/><child link="turn"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="2"/></joint>
  <joint name="slide" type="prismatic"><parent link="turn"/><child link="slider"/>
    <origin xyz="0.2 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.05" upper="0.1" effort="1" velocity="0.3"/></joint>
  <joint name="tip" type="fixed"><parent link="slider"/><child link="tip"/>
    <origin xyz="0 0.05 0"/></joint>
</robot>"#;

#[test]
fn a_prismatic_and_revolute_chain_matches_the_hand_computation() {
    let r = Robot::from_urdf_str(SLIDE_URDF, "slide.urdf").unwrap();
    let c = Chain::between(&r, "base", "tip", |_| None).unwrap();
    assert_eq!(c.names(), ["turn", "slide"]);
    assert_eq!(c.limits(), [[-3.0, 3.0], [-0.05, 0.1]]);
    assert_eq!(c.max_velocity(), [2.0, 0.3]);
    let (th, s) = (std::f64::consts::FRAC_PI_6, 0.03);
    // p = (0, 0, 0.1) + Rz(th) (0.2 + s, 0.05, 0).
    let (u, v) = (0.2 + s, 0.05);
    let expected = Vector3::new(
        u * th.cos() - v * th.sin(),
        u * th.sin() + v * th.cos(),
        0.1,
    );
    let (p, j) = c.position_jacobian(&[th, s]);
    assert!((p - expected).norm() < 1e-15, "{p} vs {expected}");
    // dp/dth = Rz'(th) (u, v, 0); dp/ds = Rz(th) (1, 0, 0).
    let d_th = Vector3::new(
        -u * th.sin() - v * th.cos(),
        u * th.cos() - v * th.sin(),
        0.0,
    );
    let d_s = Vector3::new(th.cos(), th.sin(), 0.0);
    assert!((j.column(0) - d_th).norm() < 1e-15);
    assert!((j.column(1) - d_s).norm() < 1e-15);
    // The slide turns nothing: its orientation column is zero, the turntable's is z.
    let (_, _, jw) = c.pose_jacobians(&[th, s]);
    assert_eq!(jw.column(1), Vector3::zeros());
    assert_eq!(jw.column(0), Vector3::z());
    check_jacobians(&c, &[th, s], 1e-8);
    // The reach from the turntable: 0.2 m out, at most 0.1 m of slide, 0.05 m to the side.
    let (first, reach) = c.reach_from_first_joint(&[0.0, 0.0]);
    assert_eq!(first, Vector3::new(0.0, 0.0, 0.1));
    assert!((reach - 0.35).abs() < 1e-15, "{reach}");
}

#[test]
fn chains_refuse_what_they_cannot_control() {
    let r = Robot::from_urdf_str(SLIDE_URDF, "slide.urdf").unwrap();
    let e = Chain::between(&r, "tip", "base", |_| None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("not an ancestor"), "{e}");
    let e = Chain::between(&r, "slider", "tip", |_| None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no movable joint"), "{e}");
    let held = Chain::between(&r, "base", "tip", |n| (n == "turn").then_some(0.5)).unwrap();
    assert_eq!(held.names(), ["slide"]);
    let continuous = SLIDE_URDF.replace(
        r#"name="turn" type="revolute""#,
        r#"name="turn" type="continuous""#,
    );
    let r = Robot::from_urdf_str(&continuous, "c.urdf").unwrap();
    // Controlled, a continuous joint is bounded to a full turn either way; held, it is fine.
    let turning = Chain::between(&r, "base", "tip", |_| None).unwrap();
    let i = turning.names().iter().position(|n| n == "turn").unwrap();
    let turn = std::f64::consts::TAU;
    assert_eq!(turning.limits()[i], [-turn, turn]);
    Chain::between(&r, "base", "tip", |n| (n == "turn").then_some(0.0)).unwrap();
    let stuck = SLIDE_URDF.replace(r#"lower="-0.05" upper="0.1""#, r#"lower="0" upper="0""#);
    let r = Robot::from_urdf_str(&stuck, "s.urdf").unwrap();
    let e = Chain::between(&r, "base", "tip", |_| None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`slide` has no range"), "{e}");
}

/// The vertices of a binary STL file, read by hand (80-byte header, a u32 count, then 50
/// bytes a triangle: normal, three vertices, attribute).
fn stl_vertices(path: &Path) -> Vec<Point3<f64>> {
    let b = std::fs::read(path).unwrap();
    let n = u32::from_le_bytes(b[80..84].try_into().unwrap()) as usize;
    assert_eq!(b.len(), 84 + 50 * n, "a binary STL");
    let f = |o: usize| f64::from(f32::from_le_bytes(b[o..o + 4].try_into().unwrap()));
    (0..n)
        .flat_map(|t| (0..3).map(move |v| 84 + 50 * t + 12 + 12 * v))
        .map(|o| Point3::new(f(o), f(o + 4), f(o + 8)))
        .collect()
}

#[test]
fn the_panda_with_stl_collision_meshes_loads_each_as_its_convex_hull() {
    let r =
        Robot::from_file(&panda_dir().join("panda.urdf")).expect("meshes resolve by package://");
    let meshes = panda_dir().join("../meshes/collision");
    for (link, file) in [
        ("panda_link0", "link0"),
        ("panda_link4", "link4"),
        ("panda_hand", "hand"),
    ] {
        let l = &r.links[r.link_index(link).unwrap()];
        assert_eq!(l.collisions.len(), 1, "{link}");
        let Shape::ConvexMesh(hull) = &l.collisions[0].shape else {
            panic!("{link}: a mesh")
        };
        assert!(
            hull.source.ends_with(format!("{file}.stl")),
            "{:?}",
            hull.source
        );
        let raw = stl_vertices(&meshes.join(format!("{file}.stl")));
        // The hull's extent is the raw mesh's, along every axis ...
        for k in 0..3 {
            let lo = |v: &[Point3<f64>]| v.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
            let hi = |v: &[Point3<f64>]| v.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
            assert!(
                (lo(&hull.vertices) - lo(&raw)).abs() < 1e-12,
                "{link} axis {k}"
            );
            assert!(
                (hi(&hull.vertices) - hi(&raw)).abs() < 1e-12,
                "{link} axis {k}"
            );
        }
        // ... and every raw vertex is on or inside every face of it (outward normals).
        for t in hull.triangles.iter() {
            let [a, b, c] = t.map(|i| hull.vertices[i as usize]);
            let n = (b - a).cross(&(c - a)).normalize();
            for p in &raw {
                assert!(n.dot(&(p - a)) < 1e-9, "{link}: a vertex outside the hull");
            }
        }
        assert!(hull.vertices.len() <= raw.len());
    }
    // The fingers' prismatic joints load, with the URDF's travel.
    let j = &r.joints[r.joint_index("panda_finger_joint1").unwrap()];
    assert_eq!(j.limits(), Some([0.0, 0.04]));
}

#[test]
fn a_missing_mesh_is_named() {
    let text = std::fs::read_to_string(panda_dir().join("panda.urdf"))
        .unwrap()
        .replace("collision/link3.stl", "collision/link3_missing.stl");
    let dir = std::env::temp_dir().join(format!("imitate-kin-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("panda_missing.urdf");
    std::fs::write(&path, text).unwrap();
    // Away from the package tree, the first mesh is not found, and the error says how to
    // give the package path.
    let e = Robot::from_file(&path).unwrap_err().to_string();
    assert!(
        e.contains("panda_missing.urdf") && e.contains("link0.stl"),
        "{e}"
    );
    assert!(e.contains("--package-path"), "{e}");
    // With it, the missing one is named, with its link.
    let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots");
    let e = Robot::from_file_with(&path, std::slice::from_ref(&robots))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("link3_missing.stl") && e.contains("panda_link3"),
        "{e}"
    );
    let text = std::fs::read_to_string(panda_dir().join("panda.urdf")).unwrap();
    std::fs::write(&path, text).unwrap();
    // Found through the user's package path instead of the URDF's ancestors.
    Robot::from_file_with(&path, &[robots]).unwrap();
}

/// A posture of `arm` whose `link` has its origin `depth` below the table's top, over the
/// table, found by a seeded search within the joint limits.
fn link_below_table(
    arm: &imitate::robot::Arm,
    layout: &imitate::scene::SceneLayout,
    link: usize,
    top: f64,
) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    for _ in 0..200_000 {
        let q: Vec<f64> = arm
            .chain
            .limits()
            .iter()
            .map(|[lo, hi]| rng.random_range(*lo..*hi))
            .collect();
        let p = layout.link_poses(arm, &q)[link].translation.vector;
        if (top - 0.03..top - 0.01).contains(&p.z) && (0.35..0.75).contains(&p.x) && p.y.abs() < 0.3
        {
            return q;
        }
    }
    panic!("no posture puts the link under the table top");
}

#[test]
fn stl_collision_meshes_touch_the_scene_in_physics() {
    // The Panda's hand pushed 10-30 mm into the table: its collider touches the table in the
    // rapier world, whether the URDF gives it as spheres (panda_collision.urdf) or as an STL
    // mesh behind a `package://` path (panda.urdf), which physics takes as its convex hull.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let at = root.join("scenarios/panda_chess.toml");
    let text = std::fs::read_to_string(&at).unwrap();
    let read = imitate::scenario::Scenario::from_str_at(&text, &at).unwrap();
    for urdf in ["panda_collision.urdf", "panda.urdf"] {
        let mut scenario = read.clone();
        let imitate::scenario::RobotRef::Inline(spec) = &mut scenario.robot else {
            panic!("a read scenario holds its robot's description");
        };
        spec.urdf = spec.urdf.with_file_name(urdf);
        let arm = scenario.arm().unwrap();
        let layout = imitate::scene::SceneLayout::demonstrated(scenario.task());
        let hand = arm.robot.link_index("panda_hand").unwrap();
        let q = link_below_table(&arm, &layout, hand, 0.30);
        let mut world =
            imitate::sim::World::new(&arm, &layout, &q, imitate::sim::WorldParams::default())
                .unwrap();
        let contacts = world.step();
        assert!(
            contacts
                .iter()
                .any(|c| c.link == "panda_hand" && c.other == "table"),
            "{urdf}: the hand under the table top touches nothing: {contacts:?}"
        );
    }
}

#[test]
fn the_reach_is_the_farthest_the_tip_gets_inside_the_limits_not_the_sum_of_offsets() {
    // Against 200 000 postures drawn uniformly inside the limits (another generator and seed
    // than the chain's own search): the reach is at least their farthest and within 1 % of it,
    // and the Panda's is short of the sum of its links' offsets (its elbow cannot stretch the
    // 82.5 mm offsets straight).
    for (robot, base, tip) in [
        (panda(), "panda_link0", "panda_link8"),
        (hoap2(), "waist", "rarm_hand_point"),
    ] {
        let chain = Chain::between(&robot, base, tip, |_| None).unwrap();
        let (first, reach) = chain.reach_within_limits();
        let (_, sum) = chain.reach_from_first_joint(&vec![0.0; chain.dofs()]);
        let mut rng = ChaCha8Rng::seed_from_u64(2026);
        let sampled = (0..200_000)
            .map(|_| {
                let q: Vec<f64> = chain
                    .limits()
                    .iter()
                    .map(|[lo, hi]| rng.random_range(*lo..*hi))
                    .collect();
                (chain.position(&q) - first).norm()
            })
            .fold(0.0f64, f64::max);
        assert!(
            reach >= sampled - 1e-9,
            "{tip}: {reach} < sampled {sampled}"
        );
        assert!(
            reach <= 1.01 * sampled,
            "{tip}: {reach} vs sampled {sampled}"
        );
        assert!(reach <= sum + 1e-9, "{tip}: {reach} > sum of offsets {sum}");
        if base == "panda_link0" {
            assert!(reach < sum - 0.01, "the Panda's {reach} vs sum {sum}");
        }
    }
}

#[test]
fn the_physics_arm_stands_where_the_kinematic_arm_does_on_every_shipped_robot() {
    // rapier3d-urdf drops an empty root link with the fixed joint below it (the Kinova's
    // `base`, a quarter turn about z above its arm): the world must still place every link
    // where the kinematic model does, so the hand the teacher's IK steers is the hand physics
    // moves. At three postures inside the limits, before any step.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for file in ["chess.toml", "panda_chess.toml", "trials/kinova_chess.toml"] {
        let scenario =
            imitate::scenario::Scenario::from_file(&root.join("scenarios").join(file)).unwrap();
        let arm = scenario.arm().unwrap();
        let layout = imitate::scene::SceneLayout::demonstrated(scenario.task());
        for f in [0.3, 0.5, 0.7] {
            let q: Vec<f64> = arm
                .chain
                .limits()
                .iter()
                .map(|[lo, hi]| {
                    let (lo, hi) = (lo.max(-3.0), hi.min(3.0));
                    lo + f * (hi - lo)
                })
                .collect();
            let world =
                imitate::sim::World::new(&arm, &layout, &q, imitate::sim::WorldParams::default())
                    .unwrap();
            let (physics, kinematic) = (world.hand_point(), arm.hand_world(&q));
            assert!(
                (physics - kinematic).norm() < 1e-4,
                "{file} at {f}: physics hand {physics} vs kinematic {kinematic}"
            );
        }
    }
}
