//! Tasks as data: the three shipped tasks pass `imitate check`; the third task's name is
//! nowhere in the code and no code path is named after a task. (Bad task files and contexts:
//! tests/bad_input.rs.)

mod common;
use common::*;
use std::path::Path;

const TASKS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/tasks");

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
