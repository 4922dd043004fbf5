//! `imitate robot`: what a user runs first on their own arm. Its output for the two shipped
//! robots, and every kind of bad robot description as one line naming the file, exit code 2.

mod common;
use common::*;
use std::path::{Path, PathBuf};

fn repo(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(p)
        .display()
        .to_string()
}

const PANDA: &str = "robots/example-robot-data/robots/panda_description/urdf/panda_collision.urdf";

#[test]
fn prints_the_pandas_tree_and_its_seven_joint_chain() {
    let out = imitate([
        "robot",
        &repo(PANDA),
        "--base",
        "panda_link0",
        "--tip",
        "panda_hand_tcp",
    ]);
    let text = stdout(&out);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(text.contains("robot `panda`"), "{text}");
    assert!(
        text.contains("13 links, 12 joints (9 movable), root `panda_link0`"),
        "{text}"
    );
    assert!(
        text.contains("[prismatic panda_finger_joint1] panda_leftfinger"),
        "{text}"
    );
    assert!(text.contains("chain `panda_link0` -> `panda_hand_tcp`: 7 controlled joints"));
    // Joint 4's limits and joint 5's speed limit, as the URDF gives them (rad, rad/s).
    let row = |j: &str| {
        text.lines()
            .find(|l| l.contains(j) && l.contains(" deg"))
            .unwrap()
    };
    let row4 = row("panda_joint4");
    assert!(
        row4.contains("[-176.0, -4.0] deg") && row4.contains("124.6 deg/s"),
        "{row4}"
    );
    let row5 = row("panda_joint5");
    assert!(row5.contains("149.5 deg/s"), "{row5}");
    // At the zero posture the flange points down: 333 + 316 + 384 - 107 - 103.4 mm up, 88 mm
    // forward (Franka's DH parameters).
    assert!(text.contains("tip      at [88, 0, 823] mm"), "{text}");
    assert!(
        text.contains("panda_hand: sphere radius 50 mm at [0, -75, 30] mm"),
        "{text}"
    );
}

#[test]
fn names_the_mesh_hulls_of_the_mesh_collision_panda() {
    let out = imitate([
        "robot",
        &repo("robots/example-robot-data/robots/panda_description/urdf/panda.urdf"),
        "--base",
        "panda_link0",
        "--tip",
        "panda_link8",
    ]);
    let text = stdout(&out);
    assert!(out.status.success(), "{}", stderr(&out));
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("panda_link3:"))
        .unwrap();
    assert!(
        line.contains("convex hull of") && line.contains("link3.stl"),
        "{line}"
    );
}

#[test]
fn without_a_chain_it_lists_the_leaves_to_choose_a_tip_from() {
    let out = imitate(["robot", &repo("robots/hoap2.urdf")]);
    let text = stdout(&out);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(text.contains("rarm_hand_point") && text.contains("--base LINK --tip LINK"));
}

/// `imitate robot ARGS` fails with one line on stderr containing every needle, exit 2.
fn fails(args: &[&str], needles: &[&str]) {
    let out = imitate(std::iter::once("robot").chain(args.iter().copied()));
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(stdout(&out).is_empty(), "nothing printed before the error");
    for n in needles {
        assert!(err.contains(n), "`{n}` in: {err}");
    }
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn an_unknown_link_names_the_nearest_ones() {
    fails(
        &[&repo(PANDA), "--base", "panda_link0", "--tip", "panda_hnd"],
        &["panda_hnd", "nearest", "`panda_hand`"],
    );
}

#[test]
fn a_base_that_is_not_an_ancestor_of_the_tip() {
    fails(
        &[
            &repo(PANDA),
            "--base",
            "panda_leftfinger",
            "--tip",
            "panda_link3",
        ],
        &["`panda_leftfinger` is not an ancestor of `panda_link3`"],
    );
}

#[test]
fn a_chain_without_a_movable_joint() {
    fails(
        &[
            &repo(PANDA),
            "--base",
            "panda_link8",
            "--tip",
            "panda_hand_tcp",
        ],
        &["no movable joint"],
    );
}

const TWO_LINKS: &str = r#"<robot name="r">
  <link name="a"/>
  <link name="b">JOINT_LINK</link>
  <joint name="j" type="TYPE"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"#;

#[test]
fn a_continuous_joint_on_the_chain_turns_a_full_turn_either_way() {
    let dir = scratch("robot-continuous");
    let text = TWO_LINKS
        .replace("TYPE", "continuous")
        .replace("JOINT_LINK", "");
    let p = write(&dir, "c.urdf", &text);
    let out = imitate([
        "robot",
        &p.display().to_string(),
        "--base",
        "a",
        "--tip",
        "b",
    ]);
    let text = stdout(&out);
    assert!(out.status.success(), "{}", stderr(&out));
    let row = text.lines().find(|l| l.contains(" j ")).unwrap();
    assert!(
        row.contains("continuous") && row.contains("[-360.0, 360.0] deg"),
        "{row}"
    );
}

#[test]
fn a_missing_mesh_is_named() {
    let dir = scratch("robot-mesh");
    let mesh = r#"<collision><geometry><mesh filename="meshes/gone.stl"/></geometry></collision>"#;
    let text = TWO_LINKS
        .replace("TYPE", "revolute")
        .replace("JOINT_LINK", mesh);
    let p = write(&dir, "m.urdf", &text);
    fails(
        &[&p.display().to_string()],
        &["m.urdf", "link `b`", "gone.stl", "not found"],
    );
}

#[test]
fn an_unsupported_geometry_is_named() {
    let dir = scratch("robot-capsule");
    let capsule =
        r#"<collision><geometry><capsule radius="0.1" length="0.2"/></geometry></collision>"#;
    let text = TWO_LINKS
        .replace("TYPE", "revolute")
        .replace("JOINT_LINK", capsule);
    let p = write(&dir, "c.urdf", &text);
    fails(
        &[&p.display().to_string()],
        &["c.urdf", "link `b`", "Capsule", "not supported"],
    );
}

#[test]
fn a_urdf_that_does_not_parse_names_its_line() {
    let dir = scratch("robot-parse");
    let text = TWO_LINKS
        .replace("TYPE", "revolute")
        .replace("JOINT_LINK", "")
        .replace("</joint>", "");
    let p = write(&dir, "p.urdf", &text);
    // The unclosed joint is found at the closing robot tag, line 6.
    fails(
        &[&p.display().to_string()],
        &["p.urdf:6:", "not a valid URDF"],
    );
    fails(
        &[&dir.join("none.urdf").display().to_string()],
        &["none.urdf", "cannot read"],
    );
}
