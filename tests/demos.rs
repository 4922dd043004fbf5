//! `imitate demos`: demonstrations out of the physics world meet the task (queen to its square,
//! sugar to the mouth), stay inside the joint limits, vary like a human's, and are reproducible
//! to the byte.

mod common;
use common::*;
use imitate::robot::{Chain, Robot};
use std::path::Path;

/// The HOAP-2 right arm's four joints (robots/hoap2_right_arm.toml).
const HOAP2_RIGHT_ARM: [&str; 4] = [
    "rarm_joint_1",
    "rarm_joint_2",
    "rarm_joint_3",
    "rarm_joint_4",
];

fn run_demos(name: &str, out: &Path, threads: &str) {
    let o = imitate([
        "--quiet",
        "--threads",
        threads,
        "demos",
        scenario(name).to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

fn summary(dir: &Path) -> Vec<serde_json::Value> {
    serde_json::from_str::<serde_json::Value>(
        &std::fs::read_to_string(dir.join("summary.json")).unwrap(),
    )
    .unwrap()
    .as_array()
    .unwrap()
    .clone()
}

fn read_rows(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn chess_demonstrations_push_the_queen_to_its_square_without_touching_the_others() {
    let dir = scratch("demos-chess");
    run_demos("chess", &dir, "2");
    let s = summary(&dir);
    assert_eq!(s.len(), 5);
    for d in &s {
        let e = d["final_error_m"].as_f64().unwrap();
        assert!(e < 0.010, "queen {e} m from the goal: {d}");
        assert_eq!(d["obstacle_contact"], false, "{d}");
        assert_eq!(d["obstacles_moved"], false, "{d}");
    }
    // The time-normalised files, the learn command's format, keep the sensors' own samples
    // (no `samples` in the scenario): the raw rows with t mapped onto [0, 1].
    let x = std::fs::read_to_string(dir.join("x_1.csv")).unwrap();
    assert!(x.starts_with("t,x1,x2,x3\n"));
    let th = std::fs::read_to_string(dir.join("theta_3.csv")).unwrap();
    assert!(th.starts_with("t,rarm_joint_1,rarm_joint_2,rarm_joint_3,rarm_joint_4\n"));
    let raw = read_rows(&dir.join("raw/x_1.csv"));
    let normalized = read_rows(&dir.join("x_1.csv"));
    assert_eq!(normalized.len(), raw.len());
    let span = raw.last().unwrap()[0] - raw[0][0];
    for (n, r) in normalized.iter().zip(&raw) {
        assert!((n[0] - (r[0] - raw[0][0]) / span).abs() < 1e-12);
        assert_eq!(n[1..], r[1..]);
    }
    assert_eq!(normalized.last().unwrap()[0], 1.0);
    // The raw recordings are at 15 Hz.
    for w in raw.windows(2) {
        assert!(
            (w[1][0] - w[0][0] - 1.0 / 15.0).abs() < 0.0011,
            "{} -> {}",
            w[0][0],
            w[1][0]
        );
    }
}

#[test]
fn sugar_demonstrations_bring_the_sugar_to_the_mouth() {
    let dir = scratch("demos-sugar");
    run_demos("sugar", &dir, "2");
    for d in summary(&dir) {
        let e = d["final_error_m"].as_f64().unwrap();
        assert!(e < 0.010, "sugar {e} m from the mouth: {d}");
    }
    // The hand path is relative to the mouth marker: it ends near zero (within the 10 mm
    // vision noise and the grasp offset).
    let x = read_rows(&dir.join("raw/x_2.csv"));
    let last = x.last().unwrap();
    assert!(
        (last[1].powi(2) + last[2].powi(2) + last[3].powi(2)).sqrt() < 0.05,
        "{last:?}"
    );
}

#[test]
fn joint_angles_never_leave_the_urdf_limits() {
    let robot = Robot::from_file(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/hoap2.urdf"
    )))
    .unwrap();
    let chain = Chain::try_new(&robot, "torso", "rarm_hand_point", &HOAP2_RIGHT_ARM, |_| {
        0.0
    })
    .unwrap();
    for name in ["chess", "sugar"] {
        let dir = scratch(&format!("demos-limits-{name}"));
        run_demos(name, &dir, "2");
        for i in 1..=5 {
            let rows = read_rows(&dir.join(format!("raw/theta_{i}.csv")));
            for row in &rows {
                assert!(
                    chain.within_limits(&row[1..], 1e-9),
                    "{name} demo {i}: {row:?} outside {:?}",
                    chain.limits()
                );
            }
            // Nor their speed limits: the mean speed between two samples is at most the peak.
            for w in rows.windows(2) {
                for (j, v_max) in chain.max_velocity().iter().enumerate() {
                    let v = (w[1][j + 1] - w[0][j + 1]).abs() / (w[1][0] - w[0][0]);
                    assert!(
                        v <= *v_max,
                        "{name} demo {i} joint {j}: {v} rad/s at t = {}",
                        w[0][0]
                    );
                }
            }
        }
    }
}

#[test]
fn same_seed_gives_byte_identical_files_whatever_the_thread_count() {
    let (a, b) = (scratch("demos-same-a"), scratch("demos-same-b"));
    run_demos("chess", &a, "1");
    run_demos("chess", &b, "2");
    assert_same_files(
        &a,
        &b,
        &[
            "theta_1.csv",
            "x_1.csv",
            "theta_5.csv",
            "x_5.csv",
            "raw/theta_2.csv",
            "raw/x_4.csv",
            "summary.json",
        ],
    );
}

/// The rows (`t` first, on [0, 1]) linearly interpolated at `u`.
fn at(rows: &[Vec<f64>], u: f64) -> Vec<f64> {
    let k = rows.partition_point(|r| r[0] < u).clamp(1, rows.len() - 1);
    let (a, b) = (&rows[k - 1], &rows[k]);
    let w = ((u - a[0]) / (b[0] - a[0])).clamp(0.0, 1.0);
    a.iter().zip(b).map(|(a, b)| a + w * (b - a)).collect()
}

/// Mean over the times `u = k / 99` for k in `range` of the across-demonstration standard
/// deviation (norm over the signals); each demonstration has its own sample count.
fn spread(demos: &[Vec<Vec<f64>>], range: std::ops::Range<usize>) -> f64 {
    let n = demos.len() as f64;
    let mut total = 0.0;
    for k in range.clone() {
        let rows: Vec<Vec<f64>> = demos.iter().map(|d| at(d, k as f64 / 99.0)).collect();
        let dims = rows[0].len();
        let mut var = 0.0;
        for j in 1..dims {
            let mean = rows.iter().map(|r| r[j]).sum::<f64>() / n;
            var += rows.iter().map(|r| (r[j] - mean).powi(2)).sum::<f64>() / n;
        }
        total += var.sqrt();
    }
    total / range.len() as f64
}

#[test]
fn chess_constraints_tighten_along_the_task() {
    let dir = scratch("demos-spread");
    run_demos("chess", &dir, "2");
    for modality in ["theta", "x"] {
        let demos: Vec<Vec<Vec<f64>>> = (1..=5)
            .map(|i| read_rows(&dir.join(format!("{modality}_{i}.csv"))))
            .collect();
        let (first, last) = (spread(&demos, 0..33), spread(&demos, 67..100));
        assert!(
            first > last,
            "{modality}: first third {first}, last third {last}"
        );
        if modality == "x" {
            // Relative to the goal the hand path is what the task constrains; at the end its
            // spread is mostly the vision noise. The joint angles at the end vary with where the
            // board was set down, by design.
            assert!(
                first > 1.5 * last,
                "{modality}: first third {first}, last third {last}"
            );
        }
    }
}

#[test]
fn a_bad_scenario_is_a_one_line_error_with_the_field() {
    let dir = scratch("demos-bad");
    let s = dir.join("bad.toml");
    std::fs::write(
        &s,
        format!(
            "name = \"b\"\n{}\n[demonstrations]\ncount = 0\n",
            chess_task_lines()
        ),
    )
    .unwrap();
    let o = imitate([
        "demos",
        s.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("bad.toml") && e.contains("line 7") && e.contains("demonstrations.count"),
        "{e}"
    );
    assert!(!dir.join("out").exists());
}

#[test]
fn a_bad_margin_stops_the_run_before_anything_runs() {
    // Through `imitate run`: one line naming the file, line and field, exit 2, no results.
    let dir = scratch("run-bad-margin");
    for (text, field) in [
        (
            "[reproduction]\nmargin_m = -0.02\n",
            "reproduction.margin_m",
        ),
        ("[reproduction]\nmargin_m = nan\n", "reproduction.margin_m"),
        ("[costmap]\ncells = 0\n", "costmap.cells"),
    ] {
        let s = dir.join("bad.toml");
        std::fs::write(&s, format!("name = \"b\"\n{}\n{text}", chess_task_lines())).unwrap();
        let out = dir.join("out");
        let o = imitate(["run", s.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{text}");
        let e = stderr(&o);
        assert!(
            e.contains("bad.toml") && e.contains("line 7") && e.contains(field),
            "{text}: {e}"
        );
        assert_eq!(e.trim().lines().count(), 1, "{e}");
        assert!(!out.exists());
    }
}
