use clap::Args;
use imitate::learn::TaskModel;
use imitate::progress::Progress;
use imitate::reproduce::{CollisionChecker, Context, Desired, Method, costmap, reproduce};
use imitate::scenario::Scenario;
use imitate::teach::Teacher;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments shared by `reproduce` and `costmap`.
#[derive(Debug, Args)]
pub struct StageArgs {
    /// The scenario TOML.
    scenario: PathBuf,
    /// Folder with model_theta.json and model_x.json (default: results/<name>, as written by `imitate run`).
    #[arg(long, value_name = "DIR")]
    results: Option<PathBuf>,
}

/// `imitate costmap`.
#[derive(Debug, Args)]
pub struct CostMapArgs {
    #[command(flatten)]
    stage: StageArgs,
    /// Cells per axis (default: the scenario's `costmap.cells`).
    #[arg(long, value_name = "N")]
    cells: Option<usize>,
}

struct Loaded {
    scenario: Scenario,
    teacher: Teacher,
    desired: Desired,
}

fn load(a: &StageArgs) -> anyhow::Result<Loaded> {
    let scenario = Scenario::from_file(&a.scenario)?;
    let dir = a
        .results
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(&scenario.name));
    let theta: TaskModel = super::learn::load_model(&dir.join("model_theta.json"))?;
    let x: TaskModel = super::learn::load_model(&dir.join("model_x.json"))?;
    let timing = demo_timing(&dir.join("demos").join("summary.json"))?;
    let teacher = Teacher::new(&scenario)?;
    let joints = teacher.arm().joint_names();
    let mut desired = Desired::from_models(&theta, &x, joints, scenario.reproduction.steps)?
        .with_duration(timing.duration_s);
    if let Some(at) = timing.grasp_at {
        desired = desired.with_grasp_at(at);
    }
    if let Some(o) = timing.grasp_offset_m {
        desired = desired.with_held_offset(o);
    }
    let desired = desired.with_optima(teacher.arm(), teacher.layout().goal_marker(teacher.arm()));
    Ok(Loaded {
        scenario,
        teacher,
        desired,
    })
}

/// What a reproduction takes from the demonstrations' `demos/summary.json` (the run's pipeline
/// takes the same means from the demonstrations themselves).
#[derive(Debug, PartialEq)]
struct DemoTiming {
    /// The mean duration (s): the time a reproduction takes on the robot, which bounds its
    /// steps by the joints' speed limits.
    duration_s: f64,
    /// The mean time of the grasp, a fraction of each one's duration: when the hand stops
    /// reaching for the object and starts carrying it (`None` when the file gives no `grasp_s`).
    grasp_at: Option<f64>,
    /// Where the object's centre sat in the hand link's frame at the grasp, the mean (m; `None`
    /// when the file gives no `grasp_offset_m`).
    grasp_offset_m: Option<nalgebra::Vector3<f64>>,
}

/// Reads [`DemoTiming`] from `path`, naming the file and the demonstration of a bad entry.
fn demo_timing(path: &std::path::Path) -> anyhow::Result<DemoTiming> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        anyhow::anyhow!(
            "{}: cannot read the demonstrations' summary ({e}); run `imitate run SCENARIO.toml` first",
            path.display()
        )
    })?;
    let bad = |what: &str| anyhow::anyhow!("{}: {what}", path.display());
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| bad(&format!("not JSON: {e}")))?;
    let demos = v
        .as_array()
        .filter(|a| !a.is_empty())
        .ok_or_else(|| bad("expected a non-empty array of demonstrations"))?;
    let (mut duration, mut grasp, mut grasps) = (0.0, 0.0, 0);
    let (mut offset, mut offsets) = (nalgebra::Vector3::zeros(), 0);
    for (i, d) in demos.iter().enumerate() {
        let length = d["duration_s"]
            .as_f64()
            .filter(|s| s.is_finite() && *s > 0.0)
            .ok_or_else(|| {
                bad(&format!(
                    "demonstration {}: expected a positive `duration_s`",
                    i + 1
                ))
            })?;
        duration += length;
        if !d["grasp_s"].is_null() {
            grasp += d["grasp_s"]
                .as_f64()
                .filter(|s| (0.0..=length).contains(s))
                .ok_or_else(|| {
                    bad(&format!(
                        "demonstration {}: expected `grasp_s` between 0 and its `duration_s`",
                        i + 1
                    ))
                })?
                / length;
            grasps += 1;
        }
        if !d["grasp_offset_m"].is_null() {
            let o: [f64; 3] = serde_json::from_value(d["grasp_offset_m"].clone())
                .ok()
                .filter(|o: &[f64; 3]| o.iter().all(|v| v.is_finite()))
                .ok_or_else(|| {
                    bad(&format!(
                        "demonstration {}: expected `grasp_offset_m` as three numbers (m)",
                        i + 1
                    ))
                })?;
            offset += nalgebra::Vector3::from(o);
            offsets += 1;
        }
    }
    let n = demos.len();
    let all_or_none = |count: usize, what: &str| match count {
        0 => Ok(false),
        c if c == n => Ok(true),
        _ => Err(bad(&format!("`{what}` given for some demonstrations only"))),
    };
    Ok(DemoTiming {
        duration_s: duration / n as f64,
        grasp_at: all_or_none(grasps, "grasp_s")?.then(|| grasp / n as f64),
        grasp_offset_m: all_or_none(offsets, "grasp_offset_m")?
            .then(|| offset.map(|v| v / n as f64)),
    })
}

/// `imitate reproduce`: the three methods at every named context; reproductions CSV to stdout.
pub fn reproduce_cmd(a: StageArgs) -> anyhow::Result<ExitCode> {
    let l = load(&a)?;
    let arm = l.teacher.arm();
    let base = l.teacher.layout().clone();
    let contexts = Context::named(&l.scenario, &base, arm);
    let mut reps = Vec::new();
    for ctx in &contexts {
        let checker = CollisionChecker::new(arm, &ctx.layout);
        for m in Method::ALL {
            reps.push(reproduce(
                arm,
                &l.desired,
                ctx,
                m,
                &checker,
                &l.scenario.reproduction.solver_params(),
            ));
        }
    }
    super::emit(&imitate::record::reproductions_csv(
        &reps,
        l.teacher.arm().joint_names(),
    ))?;
    Ok(ExitCode::SUCCESS)
}

/// `imitate costmap`: the metric reproduction over the grid; costmap CSV to stdout.
pub fn costmap_cmd(a: CostMapArgs, quiet: bool) -> anyhow::Result<ExitCode> {
    let l = load(&a.stage)?;
    let n = a.cells.unwrap_or(l.scenario.costmap.cells);
    anyhow::ensure!(
        (2..=201).contains(&n),
        "--cells must be between 2 and 201, got {n}"
    );
    let bar = super::Bars::begun("costmap", Some((n * n) as u64), quiet);
    let map = costmap(
        l.teacher.arm(),
        &l.desired,
        l.teacher.layout(),
        n,
        &l.scenario.reproduction.solver_params(),
        l.scenario.costmap.solved_m,
        &bar,
    );
    bar.end(&format!("{} cells", map.cells.len()));
    super::emit(&imitate::record::costmap_csv(&map))?;
    Ok(ExitCode::SUCCESS)
}

/// `imitate view`.
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// A results folder (with recording.rrd) or an .rrd file.
    path: PathBuf,
}

/// The rerun-sdk version whose viewer reads our recordings.
pub const RERUN_VERSION: &str = "0.36.3";

/// Opens the recording in the Rerun viewer if `rerun` is on PATH; otherwise says how to get it.
pub fn view(a: ViewArgs) -> anyhow::Result<ExitCode> {
    let rrd = if a.path.is_dir() {
        a.path.join("recording.rrd")
    } else {
        a.path.clone()
    };
    anyhow::ensure!(
        rrd.is_file(),
        "{}: no recording here; run `imitate run SCENARIO.toml` first",
        rrd.display()
    );
    match std::process::Command::new("rerun").arg(&rrd).status() {
        Ok(s) if s.success() => Ok(ExitCode::SUCCESS),
        Ok(s) => anyhow::bail!("the Rerun viewer exited with {s}"),
        Err(_) => {
            eprintln!(
                "imitate: no Rerun viewer on PATH. Install the matching one with\n    pip install rerun-sdk=={RERUN_VERSION}\nthen run `rerun {}`.",
                rrd.display()
            );
            Ok(ExitCode::from(1))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::demo_timing;

    fn timing(name: &str, json: &str) -> anyhow::Result<super::DemoTiming> {
        let path = std::env::temp_dir().join(format!(
            "imitate-demo-timing-{name}-{}.json",
            std::process::id()
        ));
        std::fs::write(&path, json).unwrap();
        let got = demo_timing(&path);
        std::fs::remove_file(&path).unwrap();
        got
    }

    /// The one-line error `timing` gives for a bad file.
    fn timing_error(name: &str, json: &str) -> String {
        timing(name, json).unwrap_err().to_string()
    }

    #[test]
    fn the_grasp_is_the_mean_fraction_of_each_duration() {
        let t = timing(
            "both",
            r#"[{"duration_s": 4.0, "grasp_s": 1.0}, {"duration_s": 2.0, "grasp_s": 1.0}]"#,
        )
        .unwrap();
        assert_eq!(t.duration_s, 3.0);
        // (1/4 + 1/2) / 2, not 2 / 6.
        assert_eq!(t.grasp_at, Some(0.375));
        assert_eq!(t.grasp_offset_m, None);
        let none = timing("none", r#"[{"duration_s": 4.0}]"#).unwrap();
        assert_eq!(none.grasp_at, None);
    }

    #[test]
    fn the_grip_is_the_mean_offset() {
        let t = timing(
            "grip",
            r#"[{"duration_s": 1.0, "grasp_offset_m": [0.01, 0.0, -0.02]},
                {"duration_s": 1.0, "grasp_offset_m": [0.03, 0.002, 0.0]}]"#,
        )
        .unwrap();
        assert_eq!(
            t.grasp_offset_m,
            Some(nalgebra::Vector3::new(0.02, 0.001, -0.01))
        );
        let bad = timing_error(
            "badgrip",
            r#"[{"duration_s": 1.0, "grasp_offset_m": [0.01, 0.0, -0.02]},
                {"duration_s": 1.0, "grasp_offset_m": [0.03, "x", 0.0]}]"#,
        );
        assert!(
            bad.contains("demonstration 2") && bad.contains("grasp_offset_m"),
            "{bad}"
        );
        let some = timing_error(
            "somegrip",
            r#"[{"duration_s": 1.0, "grasp_offset_m": [0.01, 0.0, -0.02]}, {"duration_s": 1.0}]"#,
        );
        assert!(some.contains("some demonstrations only"), "{some}");
    }

    #[test]
    fn a_bad_grasp_time_names_its_demonstration() {
        let late = timing_error(
            "late",
            r#"[{"duration_s": 4.0, "grasp_s": 1.0}, {"duration_s": 2.0, "grasp_s": 3.0}]"#,
        );
        assert!(
            late.contains("demonstration 2") && late.contains("grasp_s"),
            "{late}"
        );
        let some = timing_error(
            "some",
            r#"[{"duration_s": 4.0, "grasp_s": 1.0}, {"duration_s": 2.0}]"#,
        );
        assert!(some.contains("some demonstrations only"), "{some}");
    }
}
