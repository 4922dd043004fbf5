//! `imitate run` end to end on both shipped scenarios (reduced cost-map grid): the run completes,
//! its exit code follows its checks, and the results folder holds the documented files in their
//! exact formats. Whether the checks hold is a rate over many seeds: tests/sweep.rs.

mod common;
use common::*;
use std::path::Path;

fn run(name: &str, out: &Path, threads: &str) -> std::process::Output {
    run_scenario(name, out, threads, "7")
}

fn header(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string()
}

fn check_run(name: &str) {
    let dir = scratch(&format!("run-{name}"));
    let out = run(name, &dir, "2");
    let text = stdout(&out);
    let code = out.status.code();
    assert!(
        code == Some(0) || code == Some(1),
        "the run did not complete:\n{text}\n{}",
        stderr(&out)
    );
    check_files_and_headers(&dir);
    let first = if name == "sugar" {
        "pan,tilt,"
    } else {
        "goal1,goal2,"
    };
    let costmap = check_costmap(&dir, first);
    check_physics_subsample(&dir, &costmap, first);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    check_summary(&s, name);
    check_cheapest_cell_near_the_demonstrated_context(&costmap, name);
    check_speed_limit(&dir);
    let checks = s["checks"].as_array().unwrap();
    assert!(checks.len() > 10, "{checks:?}");
    let all_passed = checks.iter().all(|c| c["passed"] == true);
    assert_eq!(code, Some(if all_passed { 0 } else { 1 }), "{text}");
    assert_eq!(text.contains("[FAIL]"), !all_passed, "{text}");
    check_stages_alone(&dir, name, &costmap);
    check_view_without_viewer(&dir);
}

/// Every documented file is there; the CSV headers are the documented ones.
fn check_files_and_headers(dir: &Path) {
    for f in [
        "demos/theta_1.csv",
        "demos/x_5.csv",
        "demos/summary.json",
        "model_theta.json",
        "model_x.json",
        "desired.csv",
        "reproductions.csv",
        "costmap.csv",
        "costmap_physics.csv",
        "summary.json",
    ] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    let desired = header(&dir.join("desired.csv"));
    assert!(
        desired.starts_with(
            "t,rarm_joint_1,rarm_joint_2,rarm_joint_3,rarm_joint_4,x1,x2,x3,wtheta_1_1,wtheta_1_2,"
        ),
        "{desired}"
    );
    assert!(desired.ends_with(",wx_2_2,wx_2_3,wx_3_3"), "{desired}");
    assert_eq!(desired.split(',').count(), 8 + 10 + 6);
    assert_eq!(
        header(&dir.join("reproductions.csv")),
        "context,method,t,goal1,goal2,goal3,rarm_joint_1,rarm_joint_2,rarm_joint_3,rarm_joint_4,x1,x2,x3,cost"
    );
}

/// costmap.csv: its header (coordinates `first`), 7 x 7 rows, and the reachability reference
/// 0/1 with a reachable cell's miss within the 5 mm it allows; returns its text.
fn check_costmap(dir: &Path, first: &str) -> String {
    let costmap = std::fs::read_to_string(dir.join("costmap.csv")).unwrap();
    assert_eq!(
        costmap.lines().next().unwrap(),
        format!(
            "{first}mean_cost,final_error,collisions,saturations,reachable,reach_error,\
             avoid_mean_cost,avoid_final_error,avoid_collisions"
        )
    );
    assert_eq!(costmap.lines().count(), 1 + 49);
    let mut reachable = 0;
    for line in costmap.lines().skip(1) {
        let v: Vec<&str> = line.split(',').collect();
        let miss: f64 = v[7].parse().unwrap();
        match v[6] {
            "1" => {
                reachable += 1;
                assert!(miss <= 0.005, "{line}");
            }
            "0" => assert!(miss > 0.005, "{line}"),
            other => panic!("reachable = {other}: {line}"),
        }
    }
    assert!(reachable > 0, "some of the map is in reach\n{costmap}");
    assert_eq!(s_reachable(dir), reachable);
    costmap
}

/// The physics subsample: the reachable cells of the 5 x 5 spread over the 7 x 7 grid
/// (indices 0, 2, 3, 5, 6 per axis), each replayed by the metric and the collision-aware
/// method, in that order.
fn check_physics_subsample(dir: &Path, costmap: &str, first: &str) {
    let cells: Vec<Vec<&str>> = costmap
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let sub: Vec<&Vec<&str>> = [0, 2, 3, 5, 6]
        .iter()
        .flat_map(|i| [0, 2, 3, 5, 6].iter().map(move |j| i * 7 + j))
        .map(|c| &cells[c])
        .filter(|c| c[6] == "1")
        .collect();
    let physics = std::fs::read_to_string(dir.join("costmap_physics.csv")).unwrap();
    let mut rows = physics.lines();
    assert_eq!(
        rows.next().unwrap(),
        format!("{first}method,grasped,object_error_m,obstacles_moved")
    );
    let rows: Vec<Vec<&str>> = rows.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2 * sub.len(), "{physics}");
    for (pair, cell) in rows.chunks(2).zip(&sub) {
        for (row, method) in pair.iter().zip(["metric", "avoid"]) {
            assert_eq!(
                (row[0], row[1], row[2]),
                (cell[0], cell[1], method),
                "{physics}"
            );
            assert!(row[4].parse::<f64>().unwrap() >= 0.0);
        }
    }
}

/// summary.json: its fields, every replay grasped, and the paper's claim that the farther the
/// goal, the higher the cost (the map spans both).
fn check_summary(s: &serde_json::Value, name: &str) {
    assert_eq!(s["scenario"], name);
    assert!(s["states"]["theta"].as_u64().unwrap() >= 1 && s["states"]["x"].as_u64().unwrap() >= 1);
    assert_eq!(s["recognition"].as_array().unwrap().len(), 4);
    assert_eq!(s["costmap"]["cells"], 49);
    assert!(s["states"]["x_spread_ratio"].as_f64().unwrap() > 0.0);
    assert!(s["costmap"]["seconds"].as_f64().unwrap() > 0.0);
    let seed = match name {
        "chess" => 7,
        "sugar" => 11,
        _ => 5,
    };
    assert_eq!(s["seed"], seed);
    assert_eq!(
        s["task"], name,
        "each shipped scenario runs the task of its name"
    );
    let contexts = s["contexts"].as_array().unwrap();
    assert_eq!(contexts.len(), 4 * 4, "4 contexts x 4 methods");
    for c in contexts {
        let replayed = c["method"] == "metric" || c["method"] == "avoid";
        assert_eq!(c["physics"].is_null(), !replayed, "{c}");
        if !c["physics"].is_null() {
            // Every replay grasped, within the 20 mm capture range of the demonstrated grip.
            assert_eq!(c["physics"]["grasped"], true, "{c}");
            assert!(c["physics"]["grasp_miss_m"].as_f64().unwrap() < 0.02, "{c}");
        }
    }
    let [lo, hi] = [
        s["costmap"]["mean_cost_range"][0].as_f64().unwrap(),
        s["costmap"]["mean_cost_range"][1].as_f64().unwrap(),
    ];
    let demonstrated = contexts
        .iter()
        .find(|c| c["name"] == "demonstrated" && c["method"] == "metric")
        .unwrap()["mean_cost"]
        .as_f64()
        .unwrap();
    assert!(
        hi > 3.0 * demonstrated,
        "map [{lo}, {hi}], demonstrated {demonstrated}"
    );
}

/// The paper's claim that the cost grows away from the demonstrated context, on the map: its
/// cheapest cell lies within one grid step of the demonstrated context on both axes (which the
/// 7 x 7 grid need not hold exactly: the chess and tower goals fall between grid lines).
fn check_cheapest_cell_near_the_demonstrated_context(costmap: &str, name: &str) {
    let demonstrated = match name {
        "chess" => [0.171, -0.10],
        "sugar" => [0.0, 0.0],
        _ => [0.165, -0.075],
    };
    let cells: Vec<[f64; 3]> = costmap
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').take(3).map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect();
    let step = |k: usize| {
        let mut v: Vec<f64> = cells.iter().map(|c| c[k]).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v[1] - v[0]
    };
    let cheapest = cells.iter().min_by(|a, b| a[2].total_cmp(&b[2])).unwrap();
    for k in 0..2 {
        assert!(
            (cheapest[k] - demonstrated[k]).abs() <= step(k) + 1e-12,
            "{name}: the cheapest cell {cheapest:?} is more than a step from {demonstrated:?}"
        );
    }
}

/// No reproduced step is faster than the joints' speed limit (6 rad/s in robots/hoap2.urdf)
/// over the demonstrations' mean duration.
fn check_speed_limit(dir: &Path) {
    let demos: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("demos/summary.json")).unwrap())
            .unwrap();
    let demos = demos.as_array().unwrap();
    let duration = demos
        .iter()
        .map(|d| d["duration_s"].as_f64().unwrap())
        .sum::<f64>()
        / demos.len() as f64;
    let max_step = 6.0 * duration / 99.0;
    let reps = std::fs::read_to_string(dir.join("reproductions.csv")).unwrap();
    let rows: Vec<Vec<String>> = reps
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    let mut fastest: f64 = 0.0;
    for w in rows.windows(2) {
        if w[0][0] == w[1][0] && w[0][1] == w[1][1] {
            for (a, b) in w[0][6..10].iter().zip(&w[1][6..10]) {
                let d = b.parse::<f64>().unwrap() - a.parse::<f64>().unwrap();
                fastest = fastest.max(d.abs());
            }
        }
    }
    assert!(
        fastest > 0.0 && fastest <= max_step * (1.0 + 1e-9),
        "largest step {fastest} rad, limit {max_step}"
    );
}

/// The model files reload through the CLI, and one stage alone from the run's models gives the
/// same reproductions and the same cost map.
fn check_stages_alone(dir: &Path, name: &str, costmap: &str) {
    let out = imitate([
        "regress",
        "--model",
        dir.join("model_x.json").to_str().unwrap(),
        "--steps",
        "3",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let scen = scenario(name);
    let out = imitate([
        "reproduce",
        scen.to_str().unwrap(),
        "--results",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        stdout(&out),
        std::fs::read_to_string(dir.join("reproductions.csv")).unwrap()
    );
    let out = imitate([
        "--quiet",
        "costmap",
        scen.to_str().unwrap(),
        "--results",
        dir.to_str().unwrap(),
        "--cells",
        "7",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        stdout(&out),
        costmap,
        "the cost map of `costmap` is the run's"
    );
}

/// Without a viewer on PATH, `view` says how to get the matching one (the recording exists
/// only with the default `rerun` feature).
fn check_view_without_viewer(dir: &Path) {
    if cfg!(feature = "rerun") {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_imitate"))
            .args(["view", dir.to_str().unwrap()])
            .env("PATH", "/nonexistent")
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1));
        assert!(
            stderr(&out).contains("pip install rerun-sdk==0.36.3"),
            "{}",
            stderr(&out)
        );
    }
}

#[test]
fn chess_scenario_runs_end_to_end() {
    check_run("chess");
}

#[test]
fn sugar_scenario_runs_end_to_end() {
    check_run("sugar");
}

#[test]
fn the_third_task_runs_end_to_end_from_its_task_file_alone() {
    check_run("tower");
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let (a, b) = (scratch("run-threads-1"), scratch("run-threads-2"));
    let _ = run("chess", &a, "1");
    let _ = run("chess", &b, "2");
    assert_same_files(
        &a,
        &b,
        &[
            "costmap.csv",
            "reproductions.csv",
            "desired.csv",
            "model_theta.json",
            "model_x.json",
            "demos/x_3.csv",
        ],
    );
}

#[test]
fn a_failed_check_exits_with_1() {
    let dir = scratch("run-failing");
    let text = std::fs::read_to_string(scenario("chess")).unwrap().replace(
        "mean_cost_demonstrated = 5.0",
        "mean_cost_demonstrated = 0.000001",
    );
    let s = dir.join("strict.toml");
    std::fs::write(&s, with_absolute_paths(&text)).unwrap();
    let out = imitate([
        "--quiet",
        "run",
        s.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
        "--cells",
        "3",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stdout(&out));
    assert!(
        stdout(&out).contains("[FAIL] demonstrated.mean_cost"),
        "{}",
        stdout(&out)
    );
    // Results are still written: the run completed, a threshold was not met.
    assert!(dir.join("out/summary.json").exists());
    // A stage alone needs the demonstrations' durations as well as the models: without
    // demos/summary.json it names the file and exits 2.
    let models = dir.join("models-only");
    std::fs::create_dir_all(&models).unwrap();
    for f in ["model_theta.json", "model_x.json"] {
        std::fs::copy(dir.join("out").join(f), models.join(f)).unwrap();
    }
    let out = imitate([
        "reproduce",
        s.to_str().unwrap(),
        "--results",
        models.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let e = stderr(&out);
    assert!(
        e.contains("demos/summary.json") && e.contains("imitate run") && e.lines().count() == 1,
        "{e}"
    );
}

/// `summary.json`'s count of reachable cost-map cells.
fn s_reachable(dir: &std::path::Path) -> usize {
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    s["costmap"]["reachable_cells"].as_u64().unwrap() as usize
}
