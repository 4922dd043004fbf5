//! The robot as data: the HOAP-2's arm given as a `[robot]` table in the scenario teaches the
//! same demonstrations, byte for byte, as the shipped arm description file it copies.

mod common;
use common::*;
use std::path::Path;

#[test]
fn a_robot_table_and_the_arm_file_it_copies_teach_the_same_demonstrations() {
    let dir = scratch("arm-table");
    let root = env!("CARGO_MANIFEST_DIR");
    let arm = std::fs::read_to_string(Path::new(root).join("robots/hoap2_right_arm.toml"))
        .unwrap()
        .replace(
            "urdf = \"hoap2.urdf\"",
            &format!("urdf = \"{root}/robots/hoap2.urdf\""),
        )
        .replace("[posture]", "[robot.posture]");
    let chess = with_absolute_paths(&std::fs::read_to_string(scenario("chess")).unwrap());
    let two_demos = |text: &str| text.replace("count = 5 ", "count = 2 ");
    let by_file = dir.join("file.toml");
    std::fs::write(&by_file, two_demos(&chess)).unwrap();
    let robot_line = chess.lines().find(|l| l.starts_with("robot = ")).unwrap();
    let by_table = dir.join("table.toml");
    let table = two_demos(&chess.replace(robot_line, "")) + "\n[robot]\n" + &arm;
    std::fs::write(&by_table, &table).unwrap();
    let mut csvs = Vec::new();
    for (s, out) in [(&by_file, dir.join("a")), (&by_table, dir.join("b"))] {
        let o = imitate([
            "--quiet",
            "demos",
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        csvs.push(std::fs::read(out.join("theta_1.csv")).unwrap());
        let check = imitate(["check", s.to_str().unwrap()]);
        assert!(check.status.success(), "{}", stderr(&check));
        assert!(
            stdout(&check).contains(
                "arm of 4 joints: rarm_joint_1, rarm_joint_2, rarm_joint_3, rarm_joint_4"
            ),
            "{}",
            stdout(&check)
        );
    }
    assert!(!csvs[0].is_empty());
    assert_eq!(csvs[0], csvs[1]);
}

#[test]
fn no_joint_count_and_no_hoap2_name_is_fixed_in_the_code() {
    // Outside the unit tests (which reproduce on the HOAP-2's chess scene), no code names a
    // HOAP-2 link or joint or fixes the arm at four joints.
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let banned = [
        "rarm_",
        "larm_",
        "rleg_",
        "lleg_",
        "head_joint",
        "body_joint_",
        "\"waist\"",
        "RIGHT_ARM",
        "Vector4",
        "Matrix4",
        "Matrix3x4",
        "[f64; 4]",
    ];
    for f in files_under(&src) {
        let text = std::fs::read_to_string(&f).unwrap();
        let code = text.split("#[cfg(test)]").next().unwrap();
        for (i, line) in code.lines().enumerate() {
            let l = line.trim_start();
            if l.starts_with("//") {
                continue;
            }
            for b in banned {
                // An RGBA colour is four numbers, not a posture.
                let colour = b == "[f64; 4]" && (l.contains("color") || l.contains("objects"));
                let lanes = b == "[f64; 4]" && f.ends_with("em_pass.rs");
                assert!(
                    !l.contains(b) || colour || lanes,
                    "{}:{}: `{b}` in {line}",
                    f.display(),
                    i + 1
                );
            }
        }
    }
}
