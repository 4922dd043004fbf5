//! A planned sweep on a real Slurm: a single-node cluster started here (tests/slurm/cluster.sh:
//! munged, slurmctld and slurmd, state in a temporary folder), a small sweep submitted as a job
//! array with a merge job after it (afterany), one scenario's runs made to fail (its robot file
//! removed after planning), the merged tables and the failed runs' listing checked, and the
//! failed task resubmitted once the file is back.
//!
//! Without Slurm (tests/slurm/install.sh installs it) the test says so and is skipped; CI sets
//! IMITATE_REQUIRE_SLURM=1, under which a missing Slurm is a failure.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

const CLUSTER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/slurm/cluster.sh");

fn found(exe: &str) -> bool {
    [
        "/usr/bin",
        "/usr/sbin",
        "/bin",
        "/sbin",
        "/usr/local/bin",
        "/usr/local/sbin",
    ]
    .iter()
    .any(|d| Path::new(d).join(exe).is_file())
}

/// Why Slurm cannot run here, if it cannot.
fn unavailable() -> Option<String> {
    let missing: Vec<&str> = ["munged", "slurmctld", "slurmd", "sbatch", "squeue"]
        .into_iter()
        .filter(|e| !found(e))
        .collect();
    if !missing.is_empty() {
        return Some(format!(
            "{} not installed (tests/slurm/install.sh installs Slurm)",
            missing.join(", ")
        ));
    }
    let uid = Command::new("id").arg("-u").output().ok()?;
    if String::from_utf8_lossy(&uid.stdout).trim() != "0" {
        return Some("the single-node cluster needs root (SlurmUser=root)".into());
    }
    None
}

/// Stops the cluster when the test ends, however it ends.
struct Cluster {
    dir: PathBuf,
    conf: String,
}

impl Cluster {
    fn start(dir: &Path) -> Self {
        let out = Command::new("bash")
            .arg(CLUSTER)
            .arg("start")
            .arg(dir)
            .output()
            .expect("bash runs");
        assert!(
            out.status.success(),
            "the cluster did not start: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        let conf = String::from_utf8_lossy(&out.stdout).trim().to_string();
        Self {
            dir: dir.into(),
            conf,
        }
    }

    fn command(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", &self.conf);
        c
    }

    /// Waits until the queue is empty.
    fn wait_idle(&self, timeout: Duration) {
        let t0 = Instant::now();
        loop {
            let out = self
                .command("squeue")
                .args(["-h", "-o", "%i %T"])
                .output()
                .unwrap();
            let queue = String::from_utf8_lossy(&out.stdout).trim().to_string();
            if out.status.success() && queue.is_empty() {
                return;
            }
            assert!(
                t0.elapsed() < timeout,
                "jobs still queued after {timeout:?}: {queue}"
            );
            std::thread::sleep(Duration::from_millis(500));
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new("bash")
            .arg(CLUSTER)
            .arg("stop")
            .arg(&self.dir)
            .status();
    }
}

fn text(out: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

#[test]
fn a_planned_sweep_runs_as_a_slurm_array_and_merges() {
    if let Some(why) = unavailable() {
        assert!(
            std::env::var_os("IMITATE_REQUIRE_SLURM").is_none(),
            "IMITATE_REQUIRE_SLURM is set but Slurm cannot run: {why}"
        );
        eprintln!("SKIPPED a_planned_sweep_runs_as_a_slurm_array_and_merges: {why}");
        return;
    }
    let work = scratch("slurm");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // munged runs as the munge user and must reach its key under here.
        std::fs::set_permissions(&work, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let cluster = Cluster::start(&work.join("cluster"));

    let (urdf, doomed_urdf) = write_sweep_files(&work);
    let plan = work.join("plan");
    let out = imitate([
        "sweep",
        "plan",
        work.join("sweep.toml").to_str().unwrap(),
        "--out",
        plan.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    // Runs: ok linear 1, 2 (0, 1), ok total 1, 2 (2, 3), doomed linear 1 (4), doomed total 1 (5).
    assert_eq!(
        std::fs::read_to_string(plan.join("manifest.jsonl"))
            .unwrap()
            .lines()
            .count(),
        6
    );
    std::fs::remove_file(&doomed_urdf).unwrap();

    let out = imitate([
        "sweep",
        "slurm",
        plan.to_str().unwrap(),
        "--chunk",
        "2",
        "--throttle",
        "2",
        "--cpus-per-task",
        "1",
        "--time",
        "10:00",
    ]);
    assert!(out.status.success(), "{}", text(&out));
    let array = std::fs::read_to_string(plan.join("slurm/array.sbatch")).unwrap();
    assert!(array.contains("#SBATCH --array=0-2%2"), "{array}");
    let submit = cluster
        .command("bash")
        .arg(plan.join("slurm/submit.sh"))
        .output()
        .unwrap();
    assert!(submit.status.success(), "{}", text(&submit));
    cluster.wait_idle(Duration::from_secs(600));

    check_first_merge(&plan, &submit);
    check_status_names_the_failures(&plan);
    resubmit_with_the_robot_file_back(&cluster, &plan, &urdf, &doomed_urdf);
    drop(cluster);
}

/// Two copies of the chess scenario (the second's robot file, returned second, is to go away
/// after planning) and a sweep file over both with a grid of two covariance rules.
fn write_sweep_files(work: &Path) -> (PathBuf, PathBuf) {
    // Two copies of the chess scenario; the second's robot file goes away after planning.
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/hoap2.urdf");
    let doomed_urdf = work.join("doomed/hoap2.urdf");
    std::fs::create_dir_all(doomed_urdf.parent().unwrap()).unwrap();
    std::fs::copy(&urdf, &doomed_urdf).unwrap();
    let chess = with_absolute_paths(&std::fs::read_to_string(scenario("chess")).unwrap());
    let with = |name: &str, urdf: &Path| {
        // The robot: the HOAP-2's arm description on this URDF.
        let arm = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/hoap2_right_arm.toml"),
        )
        .unwrap()
        .replace(
            "urdf = \"hoap2.urdf\"",
            &format!("urdf = {:?}", urdf.display().to_string()),
        );
        let robot = work.join(format!("{name}_arm.toml"));
        std::fs::write(&robot, arm).unwrap();
        // The top-level name and robot replaced (those before the first table).
        let table = chess.find("\n[").unwrap();
        let (top, tables) = chess.split_at(table);
        let top: Vec<&str> = top
            .lines()
            .filter(|l| !l.starts_with("name") && !l.starts_with("robot"))
            .collect();
        let body = format!("{}{tables}", top.join("\n"));
        format!(
            "name = \"{name}\"\nrobot = {:?}\n{body}\n",
            robot.display().to_string()
        )
    };
    std::fs::write(work.join("ok.toml"), with("ok", &urdf)).unwrap();
    std::fs::write(work.join("doomed.toml"), with("doomed", &doomed_urdf)).unwrap();
    std::fs::write(
        work.join("sweep.toml"),
        "scenarios = [\"ok.toml\", { file = \"doomed.toml\", seeds = \"1\" }]\n\
         seeds = \"1..2\"\ncells = 2\n\
         [set]\n\"costmap.physics_cells\" = 0\n\
         [grid]\n\"learning.covariance\" = [\"linear\", \"total\"]\n",
    )
    .unwrap();
    (urdf, doomed_urdf)
}

/// The merge job ran although task 2 failed (afterany): the groups, the checks and each
/// group's folder.
fn check_first_merge(plan: &Path, submit: &std::process::Output) {
    let merged = plan.join("merged/groups.csv");
    assert!(
        merged.is_file(),
        "the merge job did not run: {}",
        text(submit)
    );
    let groups = std::fs::read_to_string(&merged).unwrap();
    let rows: Vec<Vec<&str>> = groups
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 4, "{groups}");
    // group,scenario,learning.covariance,planned,done,failed,missing,...
    let row = |scenario: &str, cov: &str| {
        rows.iter()
            .find(|r| r[1] == scenario && r[2] == cov)
            .unwrap_or_else(|| panic!("no group {scenario} {cov}: {groups}"))
            .clone()
    };
    for cov in ["linear", "total"] {
        assert_eq!(row("ok", cov)[3..7], ["2", "2", "0", "0"], "{groups}");
        assert_eq!(row("doomed", cov)[3..7], ["1", "0", "1", "0"], "{groups}");
    }
    let checks = std::fs::read_to_string(plan.join("merged/checks.csv")).unwrap();
    assert!(
        checks
            .lines()
            .any(|l| l
                .starts_with("000_ok_learning.covariance=linear,ok,linear,run.completed,2,2,1,")),
        "{checks}"
    );
    for g in [
        "000_ok_learning.covariance=linear",
        "001_ok_learning.covariance=total",
    ] {
        assert!(plan.join("merged").join(g).join("fig_sweep.png").is_file());
        let runs = std::fs::read_to_string(plan.join("merged").join(g).join("runs.csv")).unwrap();
        assert_eq!(runs.lines().count(), 3, "{runs}");
    }
}

/// `sweep status` after the first submission: the failed runs, their error naming the robot
/// file, and the task to resubmit.
fn check_status_names_the_failures(plan: &Path) {
    let status = imitate(["sweep", "status", plan.to_str().unwrap()]);
    let said = text(&status);
    assert_eq!(status.status.code(), Some(1), "{said}");
    assert!(
        said.contains("6 runs: 4 done, 2 failed, 0 missing"),
        "{said}"
    );
    assert!(said.contains("failed runs: 4-5"), "{said}");
    assert!(
        said.contains("doomed/hoap2.urdf"),
        "the error names the robot file: {said}"
    );
    assert!(said.contains("sbatch --array=2 "), "{said}");
}

/// Resubmitted with the file back: the task completes and a new merge sees every run; the runs
/// that were done are not run again.
fn resubmit_with_the_robot_file_back(
    cluster: &Cluster,
    plan: &Path,
    urdf: &Path,
    doomed_urdf: &Path,
) {
    let merged = plan.join("merged/groups.csv");
    let manifest = std::fs::read_to_string(plan.join("manifest.jsonl")).unwrap();
    let first: serde_json::Value = serde_json::from_str(manifest.lines().next().unwrap()).unwrap();
    let first_run = plan
        .join("runs")
        .join(first["id"].as_str().unwrap())
        .join("run.json");
    let written = std::fs::metadata(&first_run).unwrap().modified().unwrap();
    std::fs::copy(urdf, doomed_urdf).unwrap();
    let again = cluster
        .command("bash")
        .arg(plan.join("slurm/submit.sh"))
        .arg("--array=2")
        .output()
        .unwrap();
    assert!(again.status.success(), "{}", text(&again));
    cluster.wait_idle(Duration::from_secs(600));
    let status = imitate(["sweep", "status", plan.to_str().unwrap()]);
    assert!(status.status.success(), "{}", text(&status));
    let groups = std::fs::read_to_string(&merged).unwrap();
    assert!(
        groups
            .lines()
            .filter(|l| l.contains(",doomed,"))
            .all(|l| l.contains(",1,1,0,0,")),
        "{groups}"
    );
    assert_eq!(
        std::fs::metadata(&first_run).unwrap().modified().unwrap(),
        written
    );
    let logs: Vec<_> = std::fs::read_dir(plan.join("slurm/logs"))
        .unwrap()
        .collect();
    assert!(logs.len() >= 5, "array and merge logs: {logs:?}");
}
