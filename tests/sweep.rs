//! `imitate sweep` end to end: the shipped scenarios over a sweep of seeds nobody picked (the
//! first 20 of docs/findings.md's 200-seed sweep, with a reduced cost map), the rates CI holds them
//! to, the sweep folder's files and formats, independence from the thread count, and bad input.

mod common;
use common::*;
use std::path::Path;

fn sweep(name: &str, seeds: &str, out: &Path, threads: &str) -> std::process::Output {
    imitate([
        "--quiet",
        "--threads",
        threads,
        "sweep",
        scenario(name).to_str().unwrap(),
        "--seeds",
        seeds,
        "--cells",
        "3",
        "--out",
        out.to_str().unwrap(),
    ])
}

/// The checks whose pass rate over these 20 seeds is below the rate the scenario requires
/// today (docs/findings.md, "What the shipped scenarios produce", says why). CI holds every other check
/// to its required rate, so none can fall below it unnoticed; a check that gets fixed is taken
/// off this list.
fn known_below(name: &str) -> &'static [&'static str] {
    match name {
        // Every rate met on these 20 seeds since the joint-angle weights are transferred to the
        // moved goals (docs/findings.md, "Reaching a moved goal").
        "chess" => &[],
        // 0.955 over the 200 seeds (0.95 required), 18 of these 20 (seeds 7 and 10): one of
        // the 3 x 3 map's cells presses the held red cube into the blue one, where GMR's last
        // state ends x_d(T) a few millimetres low (docs/findings.md, "The held object's point").
        "tower" => &["costmap.avoid_physics_rate"],
        // Every rate met on these 20 seeds since recognition judges each third of a score
        // (docs/findings.md, "The Franka Panda").
        "panda_chess" => &[],
        _ => &[
            // 0.96 over the 200 seeds, 18 of these 20.
            "states.x_spread_ratio",
        ],
    }
}

fn sweep_of_20_seeds(name: &str) {
    let dir = scratch(&format!("sweep-rates-{name}"));
    let out = sweep(name, "1..20", &dir, "2");
    let text = stdout(&out);
    let code = out.status.code();
    assert!(
        code == Some(0) || code == Some(1),
        "{text}\n{}",
        stderr(&out)
    );
    let checks = std::fs::read_to_string(dir.join("checks.csv")).unwrap();
    assert_eq!(
        checks.lines().next().unwrap(),
        "check,runs,passed,pass_rate,required_rate,median,p95,worst,threshold,verdict"
    );
    let mut reader = csv::Reader::from_reader(checks.as_bytes());
    let mut names = Vec::new();
    let mut any_failed = false;
    for row in reader.records() {
        let row = row.unwrap();
        names.push(row[0].to_string());
        let (runs, passed): (usize, usize) = (row[1].parse().unwrap(), row[2].parse().unwrap());
        let (rate, required): (f64, f64) = (row[3].parse().unwrap(), row[4].parse().unwrap());
        assert!(passed <= runs && (rate - passed as f64 / runs as f64).abs() < 1e-12);
        let met = rate >= required;
        assert_eq!(&row[9], if met { "pass" } else { "FAIL" }, "{row:?}");
        any_failed |= !met;
        if !known_below(name).contains(&&row[0]) {
            assert!(met, "{name}: {row:?}\n{text}");
        }
    }
    assert_eq!(
        code == Some(1),
        any_failed,
        "the exit code follows the verdicts\n{text}"
    );
    // Every check the issue asks a rate of is there.
    for want in [
        "run.completed",
        "demos.worst_final_error_m",
        "demos.obstacles_touched",
        "recognition.other_task_accepted",
        "sweep.demos_not_redone",
        "recognition.held_out_accepted",
        "demonstrated.final_error_m",
        "demonstrated.physics_error_m",
        "demonstrated.collisions",
        "demonstrated.baselines_not_worse",
        "states.x_spread_ratio",
        "costmap.avoid_collisions",
        "costmap.avoid_solved_rate",
        "costmap.avoid_physics_rate",
    ] {
        assert!(names.iter().any(|n| n == want), "{want} missing: {names:?}");
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["format"], "imitate-sweep/1");
    assert_eq!(s["seeds"]["count"], 20);
    assert_eq!(
        (s["runs"].as_u64(), s["completed"].as_u64()),
        (Some(20), Some(20))
    );
    assert_eq!(s["passed"], !any_failed);
    assert_eq!(s["checks"].as_array().unwrap().len(), names.len());
    let runs = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 21);
    assert!(dir.join("fig_sweep.png").exists());
}

#[test]
fn chess_over_20_seeds() {
    sweep_of_20_seeds("chess");
}

#[test]
fn sugar_over_20_seeds() {
    sweep_of_20_seeds("sugar");
}

#[test]
fn tower_over_20_seeds() {
    sweep_of_20_seeds("tower");
}

/// The Franka Panda, a 7-joint arm from its makers' URDF, over the same 20 seeds.
#[test]
fn panda_chess_over_20_seeds() {
    sweep_of_20_seeds("panda_chess");
}

/// The Kinova Jaco 2, a 6-joint arm whose robot file gives only its chain, on the Panda's chess
/// scenario with only the robot swapped, over the same 20 seeds.

#[test]
fn a_sweep_does_not_depend_on_the_thread_count() {
    let (a, b) = (scratch("sweep-t1"), scratch("sweep-t2"));
    let one = sweep("sugar", "101..103", &a, "1");
    let two = sweep("sugar", "101..103", &b, "2");
    assert!(one.status.code() == two.status.code(), "{}", stderr(&one));
    assert_same_files(
        &a,
        &b,
        &["runs.csv", "checks.csv", "summary.json", "fig_sweep.png"],
    );
    let runs = std::fs::read_to_string(a.join("runs.csv")).unwrap();
    let header = runs.lines().next().unwrap();
    assert!(
        header.starts_with("seed,status,error,states_theta,states_x,redone,passed,"),
        "{header}"
    );
    assert!(header.contains(",demonstrated.final_error_m,demonstrated.final_error_m.passed,"));
    let seeds: Vec<&str> = runs
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(seeds, ["101", "102", "103"]);
}

#[test]
fn bad_seeds_and_an_unwritable_folder_are_one_line_errors() {
    let dir = scratch("sweep-bad");
    for (seeds, says) in [
        ("", "empty"),
        ("9..3", "reversed"),
        ("1..x", "expected A..B"),
        ("1..2..3", "expected A..B"),
    ] {
        let out = dir.join("never");
        let o = sweep("chess", seeds, &out, "1");
        assert_eq!(o.status.code(), Some(2), "{seeds}: {}", stderr(&o));
        let err = stderr(&o);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(says), "{seeds}: {err}");
        assert!(!out.exists());
    }
    // A folder under a file cannot be made.
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let o = sweep("chess", "1..2", &file.join("sweep"), "1");
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("a-file/sweep") && err.contains("cannot write"),
        "{err}"
    );
    let leftovers: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(leftovers.len(), 1, "only the file itself");
}
