//! `imitate sweep plan | run | status | merge` without a scheduler (a plain loop over the
//! indices): the frozen plan and its ids, runs by index that skip what is done, the status and
//! the merge by grid values; and the bad input that must stop before anything runs.

mod common;
use common::*;
use std::path::{Path, PathBuf};

fn said(out: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// A sweep file over the shipped chess scenario with a reduced map.
fn sweep_file(dir: &Path, grid: &str) -> PathBuf {
    let path = dir.join("sweep.toml");
    std::fs::write(
        &path,
        format!(
            "scenarios = [{:?}]\nseeds = \"3..4\"\ncells = 2\n[set]\n\"costmap.physics_cells\" = 0\n{grid}",
            scenario("chess").display().to_string()
        ),
    )
    .unwrap();
    path
}

fn plan(sweep: &Path, out: &Path) -> std::process::Output {
    imitate([
        "sweep",
        "plan",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
}

fn ids(plan: &Path) -> Vec<String> {
    std::fs::read_to_string(plan.join("manifest.jsonl"))
        .unwrap()
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["id"]
                .as_str()
                .unwrap()
                .to_string()
        })
        .collect()
}

#[test]
fn a_plan_runs_by_index_resumes_and_merges_by_grid_values() {
    let dir = scratch("sweep-plan");
    let sweep = sweep_file(
        &dir,
        "[grid]\n\"learning.covariance\" = [\"linear\", \"total\"]\n",
    );
    let s = dir.join("S");
    let out = plan(&sweep, &s);
    assert!(out.status.success(), "{}", said(&out));
    assert!(said(&out).contains("4 runs"), "{}", said(&out));
    let first_ids = ids(&s);
    assert_eq!(first_ids.len(), 4);
    check_manifest(&s);

    // Chunks of 3: index 0 runs 0..3, index 1 runs 3.
    let run = |index: &str| {
        imitate([
            "--quiet",
            "sweep",
            "run",
            s.to_str().unwrap(),
            "--index",
            index,
            "--chunk",
            "3",
        ])
    };
    let out = run("1");
    assert!(out.status.success(), "{}", said(&out));
    let status = imitate(["sweep", "status", s.to_str().unwrap()]);
    assert_eq!(status.status.code(), Some(1));
    assert!(
        said(&status).contains("4 runs: 1 done, 0 failed, 3 missing"),
        "{}",
        said(&status)
    );
    assert!(
        said(&status).contains("missing runs: 0-2"),
        "{}",
        said(&status)
    );
    let done = s.join("runs").join(&first_ids[3]).join("run.json");
    let written = std::fs::metadata(&done).unwrap().modified().unwrap();

    // A re-plan with the same inputs gives the same ids and keeps what is done.
    let out = plan(&sweep, &s);
    assert!(out.status.success(), "{}", said(&out));
    assert!(said(&out).contains("1 already done"), "{}", said(&out));
    assert_eq!(ids(&s), first_ids);

    let out = run("0");
    assert!(out.status.success(), "{}", said(&out));
    let out = run("1");
    assert!(
        said(&out).contains("0 done now, 1 already done"),
        "{}",
        said(&out)
    );
    assert_eq!(
        std::fs::metadata(&done).unwrap().modified().unwrap(),
        written
    );
    let status = imitate(["sweep", "status", s.to_str().unwrap()]);
    assert!(status.status.success(), "{}", said(&status));

    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&done).unwrap()).unwrap();
    assert_eq!(record["status"], "done");
    assert_eq!(record["index"], 3);
    assert!(record["record"]["checks"].as_array().unwrap().len() > 10);

    check_merge(&s);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The plan's manifest in index order (the grid's values, then the seeds), each line fully
/// resolved.
fn check_manifest(s: &Path) {
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(s.join("manifest.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let got: Vec<(u64, &str)> = lines
        .iter()
        .map(|l| {
            (
                l["seed"].as_u64().unwrap(),
                l["settings"]["learning.covariance"].as_str().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        got,
        [(3, "linear"), (4, "linear"), (3, "total"), (4, "total")]
    );
    assert_eq!(lines[2]["scenario"]["learning"]["covariance"], "total");
    assert_eq!(lines[0]["scenario"]["costmap"]["physics_cells"], 0);
    assert_eq!(lines[1]["scenario"]["seed"], 4);
    assert!(Path::new(lines[0]["scenario"]["robot"]["urdf"].as_str().unwrap()).is_absolute());
}

/// `sweep merge`: a group per grid value with its runs, the merged rates the runs' own.
fn check_merge(s: &Path) {
    let out = imitate(["sweep", "merge", s.to_str().unwrap()]);
    assert!(out.status.success(), "{}", said(&out));
    let groups = std::fs::read_to_string(s.join("merged/groups.csv")).unwrap();
    assert_eq!(
        groups.lines().next().unwrap(),
        "group,scenario,learning.covariance,planned,done,failed,missing,all_checks_passed,all_checks_pass_rate"
    );
    assert_eq!(groups.lines().count(), 3, "{groups}");
    for (g, cov) in [
        ("000_chess_learning.covariance=linear", "linear"),
        ("001_chess_learning.covariance=total", "total"),
    ] {
        assert!(
            groups.contains(&format!("{g},chess,{cov},2,2,0,0,")),
            "{groups}"
        );
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(s.join("merged").join(g).join("summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(summary["seeds"]["count"], 2, "{summary}");
    }
    // The merged rates are the runs' own: run.completed over the 2 runs of each group.
    let checks = std::fs::read_to_string(s.join("merged/checks.csv")).unwrap();
    assert!(
        checks.contains("000_chess_learning.covariance=linear,chess,linear,run.completed,2,2,1,"),
        "{checks}"
    );
    let contexts = std::fs::read_to_string(s.join("merged/contexts.csv")).unwrap();
    assert!(
        contexts.lines().filter(|l| l.contains(",farther,")).count() == 2,
        "{contexts}"
    );
}

#[test]
fn bad_sweep_input_is_one_line_exit_2_and_nothing_runs() {
    let dir = scratch("sweep-plan-bad");
    let cases = [
        (
            "[grid]\n\"learning.covariancee\" = [\"linear\"]\n",
            "line 7: `learning.covariancee` = \"linear\": unknown field `covariancee`",
        ),
        ("[grid]\n", "`[grid]` is empty"),
        (
            "[grid]\n\"learning.covariance\" = []\n",
            "grid `learning.covariance` has no values",
        ),
        (
            "[grid]\n\"demonstrations.count\" = [5, 1000]\n",
            "`demonstrations.count` = 1000: between 2 and 100",
        ),
        (
            "[grid]\n\"learning.covariance\" = \"linear\"\n",
            "expected a list of values",
        ),
    ];
    for (grid, want) in cases {
        let sweep = sweep_file(&dir, grid);
        let out = plan(&sweep, &dir.join("never"));
        let text = String::from_utf8_lossy(&out.stderr).to_string();
        assert_eq!(out.status.code(), Some(2), "{grid}: {text}");
        assert!(text.contains(want), "{grid}: {text}");
        assert_eq!(text.trim().lines().count(), 1, "{text}");
        assert!(!dir.join("never").exists());
    }

    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_scenario_entries_are_one_line_exit_2() {
    let dir = scratch("sweep-plan-bad-entries");
    for (entries, want) in [
        (
            "[1]",
            "`scenarios` entry 1: 1: expected a scenario file name or { file =",
        ),
        (
            "[{ file = \"chess.toml\", seed = \"1\" }]",
            "unknown key `seed`",
        ),
    ] {
        std::fs::write(
            dir.join("entries.toml"),
            format!("scenarios = {entries}\nseeds = \"1\"\n"),
        )
        .unwrap();
        let out = plan(&dir.join("entries.toml"), &dir.join("never"));
        let text = String::from_utf8_lossy(&out.stderr).to_string();
        assert_eq!(out.status.code(), Some(2), "{text}");
        assert!(
            text.contains(want) && text.trim().lines().count() == 1,
            "{text}"
        );
    }

    let _ = std::fs::remove_dir_all(&dir);
}

/// An index beyond the plan; a plan made by another version; a manifest edited by hand: exit 2
/// and nothing runs.
#[test]
fn a_run_against_a_plan_it_cannot_trust_stops_before_running() {
    let dir = scratch("sweep-plan-bad-plan");
    let sweep = sweep_file(&dir, "");
    let s = dir.join("S");
    assert!(plan(&sweep, &s).status.success());
    let out = imitate(["sweep", "run", s.to_str().unwrap(), "--index", "2"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        said(&out)
            .contains("--index 2 is beyond the plan: 2 runs in chunks of 1 are indices 0..=1"),
        "{}",
        said(&out)
    );
    let info = s.join("plan.json");
    let original = std::fs::read_to_string(&info).unwrap();
    std::fs::write(
        &info,
        original.replace("\"imitate ", "\"imitate 0.0.0-old+"),
    )
    .unwrap();
    let out = imitate(["sweep", "run", s.to_str().unwrap(), "--index", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        said(&out).contains("planned by imitate 0.0.0-old+"),
        "{}",
        said(&out)
    );
    std::fs::write(&info, original).unwrap();
    let manifest = s.join("manifest.jsonl");
    let text = std::fs::read_to_string(&manifest).unwrap();
    std::fs::write(&manifest, text.replacen("\"count\":5", "\"count\":6", 1)).unwrap();
    let out = imitate(["sweep", "run", s.to_str().unwrap(), "--index", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        said(&out).contains("manifest.jsonl: line 1: run 0 does not match its id"),
        "{}",
        said(&out)
    );
    let out = imitate(["sweep", "run", s.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let ran = std::fs::read_dir(s.join("runs")).map_or(0, |d| d.count());
    assert_eq!(ran, 0, "nothing ran");
    let _ = std::fs::remove_dir_all(&dir);
}
