//! docs/reference.md names every key of the scenario, task and robot files and of the run's
//! summaries: each shipped file is read through the schema, serialized (every field of every
//! table it holds, the ones left at their defaults included) and each key path looked up in
//! its section of the reference. A field added to the schema and not to the reference fails.

use imitate::robot::ArmSpec;
use imitate::scenario::Scenario;
use imitate::task::TaskDef;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The keys each `## ` section of docs/reference.md documents: the first cell of each table row.
fn reference() -> BTreeMap<String, BTreeSet<String>> {
    let text =
        std::fs::read_to_string(root().join("docs/reference.md")).expect("docs/reference.md");
    let mut sections = BTreeMap::new();
    let mut current = String::new();
    for line in text.lines() {
        if let Some(title) = line.strip_prefix("## ") {
            current = title.trim().to_string();
            continue;
        }
        if let Some(cell) = line.strip_prefix("| `")
            && let Some((key, _)) = cell.split_once('`')
        {
            sections
                .entry(current.clone())
                .or_insert_with(BTreeSet::new)
                .insert(key.to_string());
        }
    }
    sections
}

/// Free-form tables: their keys are names the user (or the run) chooses.
const FREE: &[(&str, &str)] = &[
    ("checks.min_pass_rates", "<check>"),
    ("posture", "<joint>"),
    ("robot.posture", "<joint>"),
    ("timings", "<stage>"),
];

/// Every key path of `value` under `prefix`: tables joined by `.`, arrays of tables by `[]`.
fn paths(value: &Value, prefix: &str, out: &mut BTreeSet<String>) {
    match value {
        Value::Object(map) => {
            if let Some((_, name)) = FREE.iter().find(|(p, _)| *p == prefix) {
                out.insert(format!("{prefix}.{name}"));
                return;
            }
            for (k, v) in map {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                // A table is documented by its keys, a value by its own row.
                let table =
                    v.is_object() || v.as_array().is_some_and(|a| a.iter().any(Value::is_object));
                let free = FREE.iter().any(|(p, _)| *p == key);
                if !table && !free {
                    out.insert(key.clone());
                }
                paths(v, &key, out);
            }
        }
        Value::Array(items) => {
            for item in items.iter().filter(|i| i.is_object()) {
                paths(item, &format!("{prefix}[]"), out);
            }
        }
        _ => {}
    }
}

fn json<T: serde::Serialize>(v: &T) -> Value {
    serde_json::to_value(v).expect("serializable")
}

fn shipped(dir: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
        .expect("folder")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

/// Keys of `found` missing from `section` of the reference, with the file that uses them.
fn missing(
    reference: &BTreeMap<String, BTreeSet<String>>,
    section: &str,
    found: &BTreeMap<String, String>,
) -> Vec<String> {
    let documented = reference.get(section).cloned().unwrap_or_default();
    found
        .iter()
        .filter(|(k, _)| !documented.contains(*k))
        .map(|(k, file)| format!("{section}: `{k}` (used by {file})"))
        .collect()
}

fn add(found: &mut BTreeMap<String, String>, keys: BTreeSet<String>, file: &Path) {
    for k in keys {
        found.entry(k).or_insert_with(|| {
            file.strip_prefix(root())
                .unwrap_or(file)
                .display()
                .to_string()
        });
    }
}

#[test]
fn the_reference_names_every_key_of_every_shipped_file_and_of_the_summaries() {
    let reference = reference();
    for section in [
        "Scenario file",
        "Task file",
        "Robot file",
        "summary.json",
        "demos/summary.json",
    ] {
        assert!(
            reference.get(section).is_some_and(|s| !s.is_empty()),
            "docs/reference.md has no `## {section}` table"
        );
    }
    let (mut scenario, mut task, mut robot) = (BTreeMap::new(), BTreeMap::new(), BTreeMap::new());
    for file in shipped("scenarios") {
        // A sweep plan is another kind of file (docs/usage.md).
        let Ok(s) = Scenario::from_file(&file) else {
            assert!(
                std::fs::read_to_string(&file).unwrap().contains("[grid]")
                    || std::fs::read_to_string(&file)
                        .unwrap()
                        .contains("scenarios ="),
                "{} is neither a scenario nor a sweep plan",
                file.display()
            );
            continue;
        };
        let mut v = json(&s);
        let object = v.as_object_mut().expect("a table");
        for side in ["task", "other_task"] {
            let mut keys = BTreeSet::new();
            paths(&object.remove(side).expect("read"), "", &mut keys);
            add(&mut task, keys, &file);
        }
        let mut keys = BTreeSet::new();
        paths(&object.remove("robot").expect("read"), "", &mut keys);
        add(&mut robot, keys, &file);
        let mut keys = BTreeSet::new();
        paths(&v, "", &mut keys);
        // Each named context sets the task's context by name (`goal = [...]`).
        let keys = keys
            .into_iter()
            .map(|k| match k.strip_prefix("contexts[].") {
                Some("name") | None => k,
                Some(_) => "contexts[].<context>".into(),
            })
            .chain(["task".into(), "other_task".into(), "robot".into()])
            .collect();
        add(&mut scenario, keys, &file);
    }
    for file in shipped("scenarios/tasks") {
        let mut keys = BTreeSet::new();
        paths(
            &json(&TaskDef::from_file(&file).expect("a shipped task reads")),
            "",
            &mut keys,
        );
        add(&mut task, keys, &file);
    }
    for file in shipped("robots") {
        let spec: ArmSpec = toml::from_str(&std::fs::read_to_string(&file).unwrap())
            .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let mut keys = BTreeSet::new();
        paths(&json(&spec), "", &mut keys);
        add(&mut robot, keys, &file);
    }
    // The run's summaries, as the golden chess run wrote them.
    let (mut summary, mut demos) = (BTreeMap::new(), BTreeMap::new());
    for (file, found, prefix) in [
        ("tests/golden/chess/summary.json", &mut summary, ""),
        ("tests/golden/chess/demos/summary.json", &mut demos, ""),
    ] {
        let path = root().join(file);
        let v: Value =
            serde_json::from_str(&std::fs::read_to_string(&path).expect(file)).expect(file);
        let mut keys = BTreeSet::new();
        paths(&v, prefix, &mut keys);
        add(found, keys, &path);
    }
    let mut problems = Vec::new();
    problems.extend(missing(&reference, "Scenario file", &scenario));
    problems.extend(missing(&reference, "Task file", &task));
    problems.extend(missing(&reference, "Robot file", &robot));
    problems.extend(missing(&reference, "summary.json", &summary));
    problems.extend(missing(&reference, "demos/summary.json", &demos));
    assert!(
        problems.is_empty(),
        "docs/reference.md does not document these keys:\n{}",
        problems.join("\n")
    );
    // And the reference is read the way this test reads it: a scenario's robot table too.
    assert!(reference["Scenario file"].contains("robot.urdf"));
}

#[test]
fn the_key_walk_finds_nested_tables_arrays_of_tables_and_free_form_names() {
    let v = serde_json::json!({
        "a": 1,
        "b": {"c": [1, 2], "d": null},
        "e": [{"f": 1}, {"g": {"h": 2}}],
        "timings": {"learn": 0.1},
    });
    let mut keys = BTreeSet::new();
    paths(&v, "", &mut keys);
    let want: BTreeSet<String> = ["a", "b.c", "b.d", "e[].f", "e[].g.h", "timings.<stage>"]
        .into_iter()
        .map(String::from)
        .collect();
    assert_eq!(keys, want);
}
