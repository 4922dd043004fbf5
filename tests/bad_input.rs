//! Every kind of bad input gets a one-line error naming the file, exit code 2, no panic, and no
//! output file: demonstration CSVs, models, scenarios, and task files (a phase naming an object
//! that does not exist, two objects of one name, a goal on a link the robot lacks, a moved
//! object or goal out of reach, a context varying what the task does not have, an unknown
//! shape or role).

mod common;
use common::*;
use std::path::{Path, PathBuf};

/// Runs `learn` on `files` and checks the failure contract; returns stderr.
fn learn_fails(dir: &Path, files: &[PathBuf], extra: &[&str]) -> String {
    let model = dir.join("model.json");
    let mut args: Vec<String> = vec!["learn".into()];
    args.extend(files.iter().map(|p| p.display().to_string()));
    args.extend([
        "--out".into(),
        model.display().to_string(),
        "--quiet".into(),
    ]);
    args.extend(extra.iter().map(|s| s.to_string()));
    let out = imitate(&args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(!model.exists(), "no model may be left behind");
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
    err
}

fn with_bad(dir: &Path, name: &str, text: &str) -> Vec<PathBuf> {
    let mut files = write_demos(dir, 0, 0, 4);
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    files.push(p);
    files
}

#[test]
fn missing_file() {
    let dir = scratch("bad-missing");
    let mut files = write_demos(&dir, 0, 0, 2);
    files.push(dir.join("nope.csv"));
    let e = learn_fails(&dir, &files, &[]);
    assert!(e.contains("nope.csv"), "{e}");
}

#[test]
fn header_differs() {
    let dir = scratch("bad-header");
    let files = with_bad(
        &dir,
        "h.csv",
        "t,theta1,theta2,theta3,x\n0,1,2,3,4\n1,2,3,4,5\n",
    );
    let e = learn_fails(&dir, &files, &[]);
    assert!(e.contains("h.csv") && e.contains("same columns"), "{e}");
}

#[test]
fn nan_value() {
    let dir = scratch("bad-nan");
    let files = with_bad(
        &dir,
        "n.csv",
        "t,theta1,theta2,theta3,theta4\n0,1,2,3,4\n1,2,NaN,4,5\n",
    );
    let e = learn_fails(&dir, &files, &[]);
    assert!(
        e.contains("n.csv") && e.contains("line 3") && e.contains("theta2"),
        "{e}"
    );
}

#[test]
fn infinite_value() {
    let dir = scratch("bad-inf");
    let files = with_bad(
        &dir,
        "i.csv",
        "t,theta1,theta2,theta3,theta4\n0,1,2,3,4\n1,2,3,inf,5\n",
    );
    let e = learn_fails(&dir, &files, &[]);
    assert!(e.contains("i.csv") && e.contains("theta3"), "{e}");
}

#[test]
fn non_numeric_value() {
    let dir = scratch("bad-text");
    let files = with_bad(
        &dir,
        "x.csv",
        "t,theta1,theta2,theta3,theta4\n0,1,2,3,4\n1,2,3,4,five\n",
    );
    let e = learn_fails(&dir, &files, &[]);
    assert!(e.contains("x.csv") && e.contains("five"), "{e}");
}

#[test]
fn fewer_than_two_rows() {
    let dir = scratch("bad-rows");
    let files = with_bad(&dir, "r.csv", "t,theta1,theta2,theta3,theta4\n0,1,2,3,4\n");
    let e = learn_fails(&dir, &files, &[]);
    assert!(e.contains("r.csv") && e.contains("at least 2"), "{e}");
}

#[test]
fn time_not_increasing() {
    let dir = scratch("bad-time");
    let files = with_bad(
        &dir,
        "t.csv",
        "t,theta1,theta2,theta3,theta4\n0,1,2,3,4\n0.5,1,2,3,4\n0.5,2,3,4,5\n",
    );
    let e = learn_fails(&dir, &files, &[]);
    assert!(
        e.contains("t.csv") && e.contains("line 4") && e.contains("increasing"),
        "{e}"
    );
}

#[test]
fn zero_variance_signal() {
    let dir = scratch("bad-variance");
    let files: Vec<PathBuf> = (0..3)
        .map(|i| {
            let p = dir.join(format!("c{i}.csv"));
            std::fs::write(
                &p,
                format!("t,a,b\n0,{i},7\n1,{},7\n2,{},7\n", i + 1, i + 3),
            )
            .unwrap();
            p
        })
        .collect();
    let e = learn_fails(&dir, &files, &[]);
    assert!(e.contains("`b`") && e.contains("zero variance"), "{e}");
}

#[test]
fn too_many_states() {
    let dir = scratch("bad-states");
    let files = write_demos(&dir, 0, 0, 1);
    let e = learn_fails(&dir, &files, &["--states", "10"]);
    assert!(e.contains("10 states") && e.contains("100 samples"), "{e}");
}

fn good_model(dir: &Path) -> PathBuf {
    let files = write_demos(dir, 0, 0, 5);
    let model = dir.join("good.json");
    let mut args: Vec<String> = vec!["--quiet".into(), "learn".into()];
    args.extend(files.iter().map(|p| p.display().to_string()));
    args.extend([
        "--out".into(),
        model.display().to_string(),
        "--states".into(),
        "2".into(),
    ]);
    assert!(imitate(&args).status.success());
    model
}

fn model_fails(args: &[&str], needle: &[&str]) {
    let out = imitate(args);
    let e = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    for n in needle {
        assert!(e.contains(n), "`{n}` not in: {e}");
    }
}

#[test]
fn model_of_another_format() {
    let dir = scratch("bad-format");
    let model = good_model(&dir);
    let text = std::fs::read_to_string(&model)
        .unwrap()
        .replace("imitate-model/1", "imitate-model/0");
    let bad = dir.join("other.json");
    std::fs::write(&bad, text).unwrap();
    model_fails(
        &["regress", "--model", bad.to_str().unwrap(), "--steps", "3"],
        &["other.json", "format", "imitate-model/0"],
    );
}

#[test]
fn model_with_non_positive_definite_covariance() {
    let dir = scratch("bad-pd");
    let model = good_model(&dir);
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
    v["gmm"]["covariances"][1][0][0] = serde_json::json!(-1.0);
    let bad = dir.join("notpd.json");
    std::fs::write(&bad, serde_json::to_string(&v).unwrap()).unwrap();
    let demo = write_demos(&dir, 0, 20, 1);
    model_fails(
        &[
            "recognize",
            "--model",
            bad.to_str().unwrap(),
            demo[0].to_str().unwrap(),
        ],
        &["notpd.json", "gmm.covariances[1]", "positive definite"],
    );
}

#[test]
fn recognize_file_with_other_columns() {
    let dir = scratch("bad-columns");
    let model = good_model(&dir);
    let f = dir.join("cols.csv");
    std::fs::write(&f, "t,x1,x2,x3\n0,1,2,3\n1,2,3,4\n").unwrap();
    model_fails(
        &[
            "recognize",
            "--model",
            model.to_str().unwrap(),
            f.to_str().unwrap(),
        ],
        &["cols.csv", "columns"],
    );
}

#[test]
fn a_closed_stdout_ends_the_run_without_a_panic() {
    // `imitate run ... | head -0`: the reader is gone before the summary is printed. The
    // results are written first, whole.
    let dir = scratch("closed-pipe");
    let out = dir.join("out");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_imitate"))
        .args([
            "--quiet",
            "run",
            scenario("chess").to_str().unwrap(),
            "--cells",
            "2",
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_ne!(o.status.code(), Some(101), "{err}");
    assert!(out.join("summary.json").exists());
}

#[test]
fn an_unwritable_results_folder_is_one_line_saying_why_once() {
    // A file where the folder's parent should be: the run cannot write, says where and why on
    // one line, the operating system's reason once (not once per error that wraps it).
    let out = run_scenario("chess", Path::new("/dev/null/results"), "2", "2");
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(
        err.contains("/dev/null/results: cannot write results"),
        "{err}"
    );
    assert_eq!(err.matches("Not a directory").count(), 1, "{err}");
}

const TASKS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/tasks");
const ROBOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/hoap2_right_arm.toml");

/// A scenario in `dir` running the task text `task` (a file of its own), with `contexts`.
fn write_scenario(dir: &Path, task: &str, contexts: &str) -> PathBuf {
    std::fs::write(dir.join("task.toml"), task).unwrap();
    let s = dir.join("s.toml");
    std::fs::write(
        &s,
        format!(
            "name = \"bad\"\ntask = \"task.toml\"\nother_task = \"{TASKS}/sugar.toml\"\nrobot = \"{ROBOT}\"\n{contexts}"
        ),
    )
    .unwrap();
    s
}

/// `imitate check` and `imitate run` on the scenario both fail with one line holding every
/// one of `needles`, exit 2, nothing written.
fn fails(dir: &Path, scenario: &Path, needles: &[&str]) {
    let out_dir = dir.join("out");
    for args in [
        vec!["check".to_string(), scenario.display().to_string()],
        vec![
            "run".into(),
            scenario.display().to_string(),
            "--out".into(),
            out_dir.display().to_string(),
        ],
    ] {
        let out = imitate(&args);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {e}");
        assert!(!e.contains("panicked"), "{e}");
        assert_eq!(e.trim_end().lines().count(), 1, "one line: {e}");
        for n in needles {
            assert!(e.contains(n), "{args:?}: `{n}` not in: {e}");
        }
        assert!(!out_dir.exists(), "nothing may be written");
    }
}

/// The tower task's text with `from` replaced by `to` (which must be there).
fn tower_with(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(Path::new(TASKS).join("tower.toml")).unwrap();
    assert!(text.contains(from), "{from}");
    text.replacen(from, to, 1)
}

/// The 1-based line of the first line of `text` containing `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

#[test]
fn a_phase_naming_an_object_that_does_not_exist() {
    let dir = scratch("task-bad-phase-object");
    let task = tower_with(
        "to = { frame = \"goal\", offset = [0.0, 0.0, 0.03] }",
        "to = { frame = \"object\", object = \"saucer\", offset = [0.0, 0.0, 0.03] }",
    );
    let line = line_of(&task, "saucer");
    let s = write_scenario(&dir, &task, "");
    fails(
        &dir,
        &s,
        &[
            "task.toml",
            &format!("line {line}"),
            "phases[4].to",
            "no object of this task is named `saucer`",
        ],
    );
}

#[test]
fn two_objects_with_one_name() {
    let dir = scratch("task-bad-duplicate");
    let task = tower_with("name = \"cube\"", "name = \"base\"");
    let s = write_scenario(&dir, &task, "");
    fails(
        &dir,
        &s,
        &["task.toml", "objects[2].name", "objects[1] has it already"],
    );
}

#[test]
fn a_goal_on_a_link_the_robot_lacks_names_the_nearest_links() {
    let dir = scratch("task-bad-link");
    let sugar = std::fs::read_to_string(Path::new(TASKS).join("sugar.toml")).unwrap();
    let task = sugar.replace("link = \"mouth_marker\"", "link = \"mouth_marke\"");
    let line = line_of(&task, "mouth_marke\"");
    let s = write_scenario(&dir, &task, "");
    fails(
        &dir,
        &s,
        &[
            "task.toml",
            &format!("line {line}"),
            "objects[2].link",
            "nearest: `mouth_marker`",
        ],
    );
}

#[test]
fn a_moved_object_out_of_reach_says_by_how_much() {
    let dir = scratch("task-bad-reach");
    let task = tower_with("at = [-0.06, -0.06]", "at = [-0.06, -0.26]");
    let line = line_of(&task, "-0.26]");
    let s = write_scenario(&dir, &task, "");
    fails(
        &dir,
        &s,
        &[
            "task.toml",
            &format!("line {line}"),
            "objects[2].at",
            "within the arm's reach",
            "mm beyond",
        ],
    );
}

#[test]
fn a_goal_out_of_reach_says_by_how_much() {
    let dir = scratch("task-bad-goal-reach");
    // The red cube kept where it is (in the world), the blue one and the goal on it moved.
    let task = tower_with("at = [0.165, -0.075]", "at = [0.165, 0.35]").replacen(
        "relative_to = \"goal\"\nat = [-0.06, -0.06]",
        "at = [0.105, -0.135]",
        1,
    );
    let line = line_of(&task, "0.35]");
    let s = write_scenario(&dir, &task, "");
    fails(
        &dir,
        &s,
        &["task.toml", &format!("line {line}"), "goal.at", "mm beyond"],
    );
}

#[test]
fn a_context_varying_what_the_task_does_not_have() {
    let dir = scratch("task-bad-context");
    let task = tower_with("", "");
    let s = write_scenario(
        &dir,
        &task,
        "[[contexts]]\nname = \"turned\"\nhead = [0.1, 0.0]\n",
    );
    fails(
        &dir,
        &s,
        &["s.toml", "line 6", "contexts[0].head", "has no `head`"],
    );
    // A context joint the robot does not have.
    let sugar = std::fs::read_to_string(Path::new(TASKS).join("sugar.toml")).unwrap();
    let task = sugar.replace("\"head_joint_2\"]", "\"neck_joint\"]");
    let s = write_scenario(&dir, &task, "");
    fails(
        &dir,
        &s,
        &["task.toml", "context.joints", "neck_joint", "nearest"],
    );
}

#[test]
fn an_unknown_shape_or_role() {
    let dir = scratch("task-bad-shape");
    let task = tower_with(
        "shape = \"box\"\nsize = [0.025",
        "shape = \"cone\"\nsize = [0.025",
    );
    let line = line_of(&task, "cone");
    let s = write_scenario(&dir, &task, "");
    fails(
        &dir,
        &s,
        &["task.toml", &format!("line {line}"), "cone", "box"],
    );
    let task = tower_with("role = \"obstacle\"", "role = \"decoration\"");
    let line = line_of(&task, "decoration");
    let s = write_scenario(&dir, &task, "");
    fails(
        &dir,
        &s,
        &[
            "task.toml",
            &format!("line {line}"),
            "decoration",
            "obstacle",
        ],
    );
}

#[test]
fn a_task_file_that_cannot_be_read_names_the_scenario_line() {
    let dir = scratch("task-missing");
    let s = dir.join("s.toml");
    std::fs::write(
        &s,
        format!(
            "name = \"bad\"\ntask = \"nowhere.toml\"\nother_task = \"{TASKS}/sugar.toml\"\nrobot = \"{ROBOT}\"\n"
        ),
    )
    .unwrap();
    fails(&dir, &s, &["s.toml", "line 2", "`task`", "nowhere.toml"]);
}

/// The HOAP-2's arm description (robots/hoap2_right_arm.toml) as a `[robot]` table of a
/// scenario in a scratch folder (its URDF by absolute path), with `from` replaced by `to`.
fn robot_table_with(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(ROBOT).unwrap();
    assert!(text.contains(from), "{from}");
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/hoap2.urdf");
    let body = text
        .replacen(from, to, 1)
        .replace("urdf = \"hoap2.urdf\"", &format!("urdf = \"{urdf}\""))
        .replace("[posture]", "[robot.posture]");
    format!("[robot]\n{body}")
}

/// A chess scenario in `dir` whose robot is `robot` (a `[robot]` table, or a `robot = ...`
/// line), and the scenario's text.
fn write_robot_scenario(dir: &Path, robot: &str) -> (PathBuf, String) {
    let s = dir.join("s.toml");
    let (top, table) = if robot.starts_with('[') {
        (String::new(), robot.to_string())
    } else {
        (format!("{robot}\n"), String::new())
    };
    let text = format!(
        "name = \"arm\"\ntask = \"{TASKS}/chess.toml\"\nother_task = \"{TASKS}/sugar.toml\"\n{top}{table}"
    );
    std::fs::write(&s, &text).unwrap();
    (s, text)
}

#[test]
fn a_robot_table_naming_a_link_the_urdf_lacks_names_the_field_line_and_nearest_links() {
    let dir = scratch("robot-tip");
    let robot = robot_table_with(
        "tip_link = \"rarm_hand_point\"",
        "tip_link = \"rarm_hand_pnt\"",
    );
    let (s, text) = write_robot_scenario(&dir, &robot);
    let line = line_of(&text, "rarm_hand_pnt");
    fails(
        &dir,
        &s,
        &[
            "s.toml",
            &format!("line {line}"),
            "robot.tip_link",
            "rarm_hand_pnt",
            "`rarm_hand_point`",
        ],
    );
}

#[test]
fn a_posture_for_a_joint_the_urdf_lacks_names_it() {
    let dir = scratch("robot-posture");
    let robot = robot_table_with("larm_joint_4 = -25.0", "larm_joint_9 = -25.0");
    let (s, text) = write_robot_scenario(&dir, &robot);
    let line = line_of(&text, "[robot.posture]");
    fails(
        &dir,
        &s,
        &[&format!("line {line}"), "robot.posture", "larm_joint_9"],
    );
}

#[test]
fn a_hand_that_is_not_fixed_to_the_tip_and_a_habit_off_the_chain_are_refused() {
    let dir = scratch("robot-hand");
    let robot = robot_table_with("hand_link = \"rarm_hand\"", "hand_link = \"rarm_forearm\"");
    let (s, _) = write_robot_scenario(&dir, &robot);
    fails(&dir, &s, &["robot.hand_link", "through fixed joints"]);
    let robot = robot_table_with("[\"rarm_joint_3\"]", "[\"larm_joint_3\"]");
    let (s, _) = write_robot_scenario(&dir, &robot);
    fails(
        &dir,
        &s,
        &["robot.habit_joints", "larm_joint_3", "rarm_joint_1"],
    );
}

#[test]
fn an_arm_description_file_names_its_own_line() {
    let dir = scratch("robot-file");
    let text = std::fs::read_to_string(ROBOT)
        .unwrap()
        .replace(
            "urdf = \"hoap2.urdf\"",
            &format!(
                "urdf = \"{}/robots/hoap2.urdf\"",
                env!("CARGO_MANIFEST_DIR")
            ),
        )
        .replace("base_link = \"waist\"", "base_link = \"wasit\"");
    let file = dir.join("arm.toml");
    std::fs::write(&file, &text).unwrap();
    let (s, _) = write_robot_scenario(&dir, "robot = \"arm.toml\"");
    let line = line_of(&text, "wasit");
    fails(
        &dir,
        &s,
        &[
            "arm.toml",
            &format!("line {line}"),
            "`base_link`",
            "`waist`",
        ],
    );
    let (s, _) = write_robot_scenario(&dir, "robot = \"missing.toml\"");
    fails(&dir, &s, &["s.toml", "line 4", "`robot`", "missing.toml"]);
}

/// The chess task's text with `from` replaced by `to` (which must be there).
fn chess_with(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(Path::new(TASKS).join("chess.toml")).unwrap();
    assert!(text.contains(from), "{from}");
    text.replacen(from, to, 1)
}

#[test]
fn a_piece_standing_where_another_stands_names_both() {
    let dir = scratch("layout-overlap");
    // The knight put on the queen's square.
    let task = chess_with("at = [0.025, 0.025]", "at = [-0.05, 0.0]");
    let s = write_scenario(&dir, &task, "");
    let knight = task.lines().position(|l| l == "at = [-0.05, 0.0]").unwrap() + 1;
    fails(
        &dir,
        &s,
        &[
            "task.toml",
            &format!("line {knight}"),
            "objects[3].at",
            "`knight` overlaps",
            "`queen`",
            "mm",
        ],
    );
}

#[test]
fn a_piece_off_its_board_names_it_and_how_far() {
    let dir = scratch("layout-off-board");
    // The queen 7.5 mm beyond the board's near edge, well within the arm's reach.
    let task = chess_with("at = [-0.05, 0.0]", "at = [-0.095, 0.0]");
    let line = line_of(&task, "-0.095");
    let s = write_scenario(&dir, &task, "");
    fails(
        &dir,
        &s,
        &[
            "task.toml",
            &format!("line {line}"),
            "objects[2].at",
            "`queen`",
            "7.5 mm beyond",
            "`board`",
        ],
    );
}

#[test]
fn a_named_context_out_of_reach_names_it_and_how_far_it_misses() {
    let dir = scratch("layout-far-context");
    let task = chess_with("", "");
    // The goal square 0.29 m from the shoulder of an arm that reaches about 0.2 m, still on
    // the board (the queen, knight and bishop with it).
    let s = write_scenario(
        &dir,
        &task,
        "[[contexts]]\nname = \"far\"\ngoal = [0.255, -0.10]\n",
    );
    fails(
        &dir,
        &s,
        &[
            "s.toml",
            "line 7",
            "contexts[0].goal",
            "`far`",
            "misses",
            "mm",
        ],
    );
}

#[test]
fn a_held_joint_outside_its_limits_names_the_joint_the_value_and_the_limits() {
    let dir = scratch("robot-held-limits");
    let robot = robot_table_with("larm_joint_4 = -25.0", "larm_joint_4 = 720.0");
    let (s, text) = write_robot_scenario(&dir, &robot);
    let line = line_of(&text, "larm_joint_4 = 720.0");
    fails(
        &dir,
        &s,
        &[
            "s.toml",
            &format!("line {line}"),
            "robot.posture.larm_joint_4",
            "720",
            "limits",
        ],
    );
}

#[test]
fn a_misspelt_key_in_a_robot_table_names_the_key_and_the_table() {
    let dir = scratch("robot-misspelt");
    let robot = robot_table_with("tip_link = ", "tip_lnik = ");
    let (s, text) = write_robot_scenario(&dir, &robot);
    let line = line_of(&text, "tip_lnik");
    let out = imitate(["check", &s.display().to_string()]);
    let e = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{e}");
    for n in [
        "s.toml",
        &format!("line {line}"),
        "tip_lnik",
        "robot",
        "tip_link",
    ] {
        assert!(e.contains(n), "`{n}` not in: {e}");
    }
    assert!(!e.contains("untagged"), "{e}");
}

#[test]
fn no_message_shows_rusts_debug_output_or_a_wrong_article() {
    // Every message the hostile layouts above give, gathered: none prints `Some(`, `None`,
    // a quoted struct or "a obstacle".
    let dir = scratch("layout-words");
    let cases = [
        chess_with("at = [0.025, 0.025]", "at = [-0.05, 0.0]"),
        chess_with("at = [-0.05, 0.0]", "at = [-0.095, 0.0]"),
        tower_with("at = [-0.06, -0.06]", "at = [-0.06, -0.26]"),
    ];
    for task in cases {
        let s = write_scenario(&dir, &task, "");
        let out = imitate(["check", &s.display().to_string()]);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{e}");
        for bad in ["Some(", "None", " a obstacle", " a object", "{ "] {
            assert!(!e.contains(bad), "`{bad}` in: {e}");
        }
    }
}
