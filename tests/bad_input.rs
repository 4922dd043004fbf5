//! Every kind of bad input gets a one-line error naming the file, exit code 2, no panic, and no
//! output file.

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
