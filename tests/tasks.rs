//! Tasks as data: the three shipped tasks pass `imitate check`; the third task's name is
//! nowhere in the code and no code path is named after a task; every kind of bad task or
//! context is one line naming the file, the line and the field, exit code 2, nothing written.

mod common;
use common::*;
use std::path::{Path, PathBuf};

const TASKS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/tasks");
const ROBOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/hoap2.urdf");

/// Every file under `dir`, recursively.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(files_under(&p));
        } else {
            out.push(p);
        }
    }
    out
}

#[test]
fn the_third_task_is_nowhere_in_the_code() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    for f in files_under(&src) {
        let text = std::fs::read_to_string(&f).unwrap().to_lowercase();
        assert!(
            !text.contains("tower"),
            "{} names the third task: the code must not know it",
            f.display()
        );
    }
    // And it is a task of its own: its file exists and is not a copy of another's.
    let tower = std::fs::read_to_string(Path::new(TASKS).join("tower.toml")).unwrap();
    assert!(tower.contains("name = \"tower\""));
}

#[test]
fn no_code_path_is_named_after_a_shipped_task() {
    // Outside the unit tests (`#[cfg(test)]` to the end of a file), no type, variant or
    // function carries a task's or a piece's name.
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    for f in files_under(&src) {
        let text = std::fs::read_to_string(&f).unwrap();
        let code = text.split("#[cfg(test)]").next().unwrap();
        for name in ["Chess", "Sugar", "Queen", "Knight", "Bishop"] {
            assert!(
                !code.contains(name),
                "{} has `{name}` outside its tests",
                f.display()
            );
        }
    }
}

#[test]
fn check_prints_what_it_found_for_every_shipped_scenario() {
    for (name, moved, other) in [
        ("chess", "queen (moved)", "sugar"),
        ("sugar", "sugar (moved)", "chess"),
        ("tower", "cube (moved)", "sugar"),
    ] {
        let out = imitate(["check", scenario(name).to_str().unwrap()]);
        let text = stdout(&out);
        assert_eq!(out.status.code(), Some(0), "{text}{}", stderr(&out));
        assert!(text.contains(": ok"), "{text}");
        assert!(text.contains(moved), "{name}: {text}");
        assert!(text.contains("reach "), "{name}: {text}");
        assert!(
            text.contains(&format!("other    {other}")),
            "{name}: {text}"
        );
        assert!(text.contains("cost map 21 x 21"), "{name}: {text}");
    }
}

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
    let task = tower_with("at = [0.105, -0.135]", "at = [0.105, -0.335]");
    let line = line_of(&task, "-0.335");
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
    let task = tower_with("at = [0.165, -0.075]", "at = [0.165, 0.35]");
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
        format!("name = \"bad\"\ntask = \"nowhere.toml\"\nother_task = \"{TASKS}/sugar.toml\"\n"),
    )
    .unwrap();
    fails(&dir, &s, &["s.toml", "line 2", "`task`", "nowhere.toml"]);
}
