//! `imitate learn / recognize / regress` end to end: the file contracts of ../ARCHITECTURE.md.

mod common;
use common::*;
use std::path::PathBuf;

fn learn(
    dir: &std::path::Path,
    demos: &[PathBuf],
    extra: &[&str],
) -> (std::process::Output, PathBuf) {
    let model = dir.join("model.json");
    let mut args: Vec<String> = vec!["--quiet".into(), "learn".into()];
    args.extend(demos.iter().map(|p| p.display().to_string()));
    args.extend(["--out".into(), model.display().to_string()]);
    args.extend(extra.iter().map(|s| s.to_string()));
    (imitate(&args), model)
}

#[test]
fn learn_writes_a_model_with_the_documented_fields() {
    let dir = scratch("learn-fields");
    let demos = write_demos(&dir, 0, 0, 5);
    let (out, model) = learn(&dir, &demos, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
    assert_eq!(v["format"], "imitate-model/1");
    assert_eq!(
        v["columns"],
        serde_json::json!(["t", "theta1", "theta2", "theta3", "theta4"])
    );
    let k = v["states"].as_u64().unwrap() as usize;
    assert!((2..=15).contains(&k), "K = {k}");
    let sel = v["selection"].as_array().unwrap();
    assert_eq!(sel.len(), 15);
    // BIC recomputed from the stored numbers: -L + n/2 ln N with N = 500.
    for c in sel {
        let (ll, n, bic) = (
            c["log_likelihood"].as_f64().unwrap(),
            c["parameters"].as_f64().unwrap(),
            c["bic"].as_f64().unwrap(),
        );
        let kk = c["states"].as_f64().unwrap();
        assert_eq!(n, (kk - 1.0) + kk * (4.0 + 10.0));
        assert!((bic - (-ll + n / 2.0 * 500f64.ln())).abs() < 1e-9 * bic.abs().max(1.0));
    }
    let best = sel
        .iter()
        .min_by(|a, b| {
            a["bic"]
                .as_f64()
                .unwrap()
                .total_cmp(&b["bic"].as_f64().unwrap())
        })
        .unwrap();
    assert_eq!(best["states"].as_u64().unwrap() as usize, k);
    assert_eq!(v["gmm"]["means"].as_array().unwrap().len(), k);
    assert_eq!(v["gmr"]["means"][0].as_array().unwrap().len(), 5);
    assert_eq!(v["gmr"]["covariance"], "linear");
    assert_eq!(v["time_range"], serde_json::json!([0.0, 1.0]));
    assert!(v["regularization"].as_f64().unwrap() > 0.0);
    assert!(v["recognition"]["threshold_per_sample"].is_f64());
}

#[test]
fn same_seed_same_bytes_whatever_the_thread_count() {
    let dir = scratch("learn-threads");
    let demos = write_demos(&dir, 0, 0, 5);
    let mut models = Vec::new();
    for threads in ["1", "2"] {
        let model = dir.join(format!("m{threads}.json"));
        let mut args: Vec<String> = vec![
            "--quiet".into(),
            "--threads".into(),
            threads.into(),
            "learn".into(),
        ];
        args.extend(demos.iter().map(|p| p.display().to_string()));
        args.extend([
            "--out".into(),
            model.display().to_string(),
            "--max-states".into(),
            "6".into(),
        ]);
        assert!(imitate(&args).status.success());
        models.push(std::fs::read(model).unwrap());
    }
    assert_eq!(models[0], models[1]);
}

#[test]
fn recognition_accepts_held_out_and_rejects_another_process() {
    let dir = scratch("recognize");
    let train = write_demos(&dir, 0, 0, 5);
    let held_out = write_demos(&dir, 0, 10, 2);
    let other = write_demos(&dir, 1, 0, 2);
    let (out, model) = learn(&dir, &train, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let mut args = vec![
        "recognize".to_string(),
        "--model".into(),
        model.display().to_string(),
    ];
    args.extend(
        held_out
            .iter()
            .chain(&other)
            .map(|p| p.display().to_string()),
    );
    let out = imitate(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "file,log_likelihood,per_sample,third_1,third_2,third_3,accepted"
    );
    assert_eq!(lines.len(), 5);
    for (line, expected) in lines[1..].iter().zip(["true", "true", "false", "false"]) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[6], expected, "{text}");
        let (ll, per): (f64, f64) = (f[1].parse().unwrap(), f[2].parse().unwrap());
        let thirds: Vec<f64> = f[3..6].iter().map(|v| v.parse().unwrap()).collect();
        if per.is_finite() {
            // The thirds are the score's parts: they add up to it.
            let sum: f64 = thirds.iter().sum();
            assert!((sum - per).abs() < 1e-9 * per.abs().max(1.0), "{line}");
        }
        // An impossible sequence under the learned transitions scores -inf.
        assert!(
            per == ll / 100.0 || (per - ll / 100.0).abs() < 1e-9 * ll.abs().max(1.0),
            "{line}"
        );
    }
}

#[test]
fn regress_prints_means_and_upper_triangle() {
    let dir = scratch("regress");
    let demos = write_demos(&dir, 0, 0, 5);
    let (out, model) = learn(&dir, &demos, &["--states", "3"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = imitate([
        "regress",
        "--model",
        model.to_str().unwrap(),
        "--steps",
        "11",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[..5], ["t", "theta1", "theta2", "theta3", "theta4"]);
    assert_eq!(header[5], "cov_theta1_theta1");
    assert_eq!(header[6], "cov_theta1_theta2");
    assert_eq!(header.last().unwrap(), &"cov_theta4_theta4");
    assert_eq!(header.len(), 5 + 10);
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 11);
    assert_eq!(rows[0][0], 0.0);
    assert_eq!(rows[10][0], 1.0);
    // The regression follows the demonstrated process: theta1 ~ sin(pi t), theta4 ~ 0.1 - 0.8 t.
    let mid = &rows[5];
    assert!((mid[1] - 1.0).abs() < 0.15, "theta1(0.5) = {}", mid[1]);
    assert!(
        (mid[4] - (0.1 - 0.4)).abs() < 0.05,
        "theta4(0.5) = {}",
        mid[4]
    );
    // Variances positive.
    assert!(rows.iter().all(|r| r[5] > 0.0 && r[14] > 0.0));
    // --times gives the same numbers at the same times.
    let times = dir.join("times.csv");
    std::fs::write(&times, "t\n0\n0.5\n").unwrap();
    let out = imitate([
        "regress",
        "--model",
        model.to_str().unwrap(),
        "--times",
        times.to_str().unwrap(),
    ]);
    let again: Vec<Vec<f64>> = stdout(&out)
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(again[0], rows[0]);
    assert_eq!(again[1], rows[5]);
}

#[test]
fn model_file_round_trips_bit_for_bit() {
    let dir = scratch("roundtrip");
    let demos = write_demos(&dir, 0, 0, 5);
    let (out, model) = learn(
        &dir,
        &demos,
        &[
            "--max-states",
            "5",
            "--encoding",
            "joint",
            "--covariance",
            "total",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(&model).unwrap();
    let parsed = imitate::learn::TaskModel::from_json(&text).unwrap();
    assert_eq!(parsed.to_json(), text);
    assert_eq!(
        imitate::learn::TaskModel::from_json(&parsed.to_json()).unwrap(),
        parsed
    );
}

#[test]
fn a_sweep_that_ends_at_its_largest_k_says_so() {
    let dir = scratch("learn-edge");
    let demos = write_demos(&dir, 0, 0, 5);
    let run = |extra: &[&str]| {
        let mut args: Vec<String> = vec!["learn".into()];
        args.extend(demos.iter().map(|p| p.display().to_string()));
        args.extend(["--out".into(), dir.join("m.json").display().to_string()]);
        args.extend(extra.iter().map(|s| s.to_string()));
        let out = imitate(&args);
        assert!(out.status.success(), "{}", stderr(&out));
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("m.json")).unwrap()).unwrap();
        (stderr(&out), v)
    };
    // The data have more than one phase: a sweep of K = 1..2 ends at 2 and notes it.
    let (e, v) = run(&["--max-states", "2"]);
    assert_eq!(v["states"], 2);
    assert!(
        e.contains("note: BIC is lowest at the largest K tried (2)"),
        "{e}"
    );
    // A fixed K is no sweep; --quiet silences the note.
    let (e, _) = run(&["--states", "3"]);
    assert!(!e.contains("note:"), "{e}");
    let (e, _) = run(&["--max-states", "2", "--quiet"]);
    assert!(!e.contains("note:"), "{e}");
}

#[test]
fn a_covariance_floor_bounds_every_state_and_is_stored() {
    // Synthetic demonstrations with 0.01 noise: with a floor of 0.05 on every signal, every
    // state's covariance minus 0.05^2 I is positive semi-definite, for both encodings, and the
    // floor is in the model file; fewer states are needed than without it.
    let dir = scratch("learn-floor");
    let demos = write_demos(&dir, 0, 0, 5);
    let (out, plain) = learn(&dir, &demos, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let k_plain =
        serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&plain).unwrap())
            .unwrap()["states"]
            .as_u64()
            .unwrap();
    for encoding in ["hmm", "joint"] {
        let (out, model) = learn(&dir, &demos, &["--min-std", "0.05", "--encoding", encoding]);
        assert!(out.status.success(), "{}", stderr(&out));
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
        assert_eq!(v["min_std"], serde_json::json!([0.05, 0.05, 0.05, 0.05]));
        assert!(v["states"].as_u64().unwrap() <= k_plain, "{encoding}");
        for c in v["gmm"]["covariances"].as_array().unwrap() {
            let rows: Vec<Vec<f64>> = serde_json::from_value(c.clone()).unwrap();
            let d = rows.len();
            // The signal block (the joint encoding's GMM has t first).
            let off = d - 4;
            let m = nalgebra::DMatrix::from_fn(4, 4, |r, k| {
                rows[off + r][off + k] - if r == k { 0.05f64.powi(2) } else { 0.0 }
            });
            let low = nalgebra::SymmetricEigen::new(m).eigenvalues.min();
            assert!(low > -1e-12, "{encoding}: eigenvalue {low}");
        }
    }
    for (bad, says) in [
        ("-0.1", "non-negative"),
        ("0.1,0.2", "one per signal"),
        ("x", "invalid"),
    ] {
        let (out, model) = learn(&dir, &demos, &[&format!("--min-std={bad}")]);
        assert_eq!(out.status.code(), Some(2), "{bad}");
        let e = stderr(&out);
        assert!(e.contains("min") && e.contains(says), "{bad}: {e}");
        let _ = model;
    }
}

#[test]
fn tol_sets_where_em_stops_and_bad_values_are_one_line_errors() {
    let dir = scratch("learn-tol");
    let demos = write_demos(&dir, 0, 0, 5);
    let fitted = |extra: &[&str]| {
        let (out, model) = learn(&dir, &demos, extra);
        assert!(out.status.success(), "{}", stderr(&out));
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
        v["selection"][0]["log_likelihood"].as_f64().unwrap()
    };
    // EM climbs the likelihood; stopped at a gain of 0.1 nats per sample it ends lower than at
    // the default 1e-6, from the same start.
    let tight = fitted(&["--states", "4", "--restarts", "1"]);
    let loose = fitted(&["--states", "4", "--restarts", "1", "--tol", "0.1"]);
    assert!(loose < tight, "--tol 0.1: {loose} against {tight}");
    for bad in ["0", "-1e-3", "nan", "inf", "x"] {
        let (out, _) = learn(&dir, &demos, &[&format!("--tol={bad}")]);
        assert_eq!(out.status.code(), Some(2), "{bad}");
        let e = stderr(&out);
        // Ours are one line; clap's own for a non-number adds its "--help" hint.
        assert!(e.lines().next().unwrap().contains("--tol"), "{bad}: {e}");
        if bad != "x" {
            assert_eq!(e.trim_end().lines().count(), 1, "{bad}: {e}");
        }
    }
    // One k-means++ seeding per restart (scikit-learn's) fits; none is an error.
    assert!(fitted(&["--states", "4", "--restarts", "1", "--kmeans-restarts", "1"]).is_finite());
    let (out, _) = learn(&dir, &demos, &["--kmeans-restarts", "0"]);
    assert_eq!(out.status.code(), Some(2));
    let e = stderr(&out);
    assert!(
        e.contains("--kmeans-restarts 0") && e.trim_end().lines().count() == 1,
        "{e}"
    );
}

#[test]
fn predictive_recognition_is_stored_and_scores_with_heavier_tails() {
    // The same fit with either emissions: only `recognition` differs; the predictive model's
    // record says how many demonstrations, and `recognize` reads it: far from the states (the
    // other process) it loses far less per sample than under the fitted Gaussians.
    let dir = scratch("learn-predictive");
    let train = write_demos(&dir, 0, 0, 5);
    let probe = [write_demos(&dir, 0, 10, 1), write_demos(&dir, 1, 0, 1)].concat();
    let model_of = |emissions: &str| {
        let (out, model) = learn(&dir, &train, &["--recognition", emissions]);
        assert!(out.status.success(), "{}", stderr(&out));
        let kept = dir.join(format!("{emissions}.json"));
        std::fs::rename(&model, &kept).unwrap();
        kept
    };
    let (fitted, predictive) = (model_of("fitted"), model_of("predictive"));
    let json = |p: &PathBuf| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let (f, p) = (json(&fitted), json(&predictive));
    assert!(f["recognition"].get("predictive").is_none());
    assert_eq!(p["recognition"]["predictive"]["demonstrations"], 5);
    assert!(
        p["recognition"]["rule"]
            .as_str()
            .unwrap()
            .contains("posterior predictive")
    );
    for key in ["gmm", "hmm", "gmr", "selection", "states"] {
        assert_eq!(f[key], p[key], "{key}");
    }
    let scores = |model: &PathBuf| -> Vec<(f64, String)> {
        let mut args = vec!["recognize".to_string(), "--model".into()];
        args.push(model.display().to_string());
        args.extend(probe.iter().map(|p| p.display().to_string()));
        let out = imitate(&args);
        assert!(out.status.success(), "{}", stderr(&out));
        stdout(&out)
            .lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                (f[2].parse().unwrap(), f[6].to_string())
            })
            .collect()
    };
    let (sf, sp) = (scores(&fitted), scores(&predictive));
    assert_eq!(sp[0].1, "true", "held out: {sp:?}");
    assert_eq!(sp[1].1, "false", "other process: {sp:?}");
    assert!(
        sp[1].0 - sf[1].0 > 10.0,
        "the other process per sample: predictive {} vs fitted {}",
        sp[1].0,
        sf[1].0
    );
    let (out, _) = learn(&dir, &train, &["--recognition", "student"]);
    assert_eq!(out.status.code(), Some(2));
    let e = stderr(&out);
    assert!(
        e.contains("--recognition") && e.contains("fitted or predictive"),
        "{e}"
    );
}
