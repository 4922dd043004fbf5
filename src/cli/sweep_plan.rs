//! `imitate sweep plan | run | slurm | status | merge`: a sweep file frozen into a plan, its
//! runs by index (under a Slurm array, GNU parallel or a loop), and their merge.

use clap::{Args, Subcommand};
use imitate::progress::Progress;
use imitate::sweep::batch::{self, RunStatus, array_spec, tasks_of};
use imitate::sweep::merge::{groups, write_merged};
use imitate::sweep::plan::{Plan, SweepFile};
use imitate::sweep::slurm::{self, DEFAULT_MAX_ARRAY_SIZE, SlurmSettings};
use std::path::PathBuf;
use std::process::ExitCode;

/// The steps of a planned sweep.
#[derive(Debug, Subcommand)]
pub enum PlanCommand {
    /// Freeze a sweep file (base scenarios, seeds, `[set]` and `[grid]` overrides by dotted
    /// key) into DIR/manifest.jsonl: one fully resolved run a line, each with an id that hashes
    /// it and this program's version. Every override is validated first; nothing runs.
    Plan(PlanArgs),
    /// Run the plan's runs [I*C, (I+1)*C): skips those done, continues past a failing one
    /// (its error is recorded), exits 1 if any failed. I defaults to SLURM_ARRAY_TASK_ID.
    Run(RunArgs),
    /// Write sbatch scripts for the plan: a job array of chunks and a merge job that waits
    /// for it with afterany (DIR/slurm/array.sbatch, merge.sbatch, submit.sh). Submits nothing.
    Slurm(SlurmArgs),
    /// Say which runs are done, failed or missing, with the array tasks to resubmit; exits 1
    /// unless every run is done.
    Status(DirArgs),
    /// Merge the runs' results by scenario and grid values into DIR/merged/ (the seed sweep's
    /// tables and figure per group, and groups.csv, checks.csv, contexts.csv side by side).
    Merge(DirArgs),
}

/// `imitate sweep plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// The sweep file (e.g. scenarios/sweep.toml).
    sweep: PathBuf,
    /// The plan folder.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// `imitate sweep run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The plan folder.
    dir: PathBuf,
    /// Which chunk (default: $SLURM_ARRAY_TASK_ID).
    #[arg(long, value_name = "I")]
    index: Option<usize>,
    /// Runs per chunk.
    #[arg(long, value_name = "C", default_value_t = 1)]
    chunk: usize,
}

/// `imitate sweep slurm`.
#[derive(Debug, Args)]
pub struct SlurmArgs {
    /// The plan folder.
    dir: PathBuf,
    /// Runs per array task (default: tasks of about ten minutes, under the array limit).
    #[arg(long, value_name = "C")]
    chunk: Option<usize>,
    /// Array tasks running at once (`--array=...%P`).
    #[arg(long, value_name = "P")]
    throttle: Option<usize>,
    /// Time limit of one array task (sbatch --time).
    #[arg(long, value_name = "TIME", default_value = "1:00:00")]
    time: String,
    /// Partition (sbatch --partition).
    #[arg(long, value_name = "NAME")]
    partition: Option<String>,
    /// CPUs per array task; the runs of a task share them.
    #[arg(long, value_name = "N", default_value_t = 2)]
    cpus_per_task: usize,
    /// The cluster's MaxArraySize (task ids 0..MaxArraySize-1).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_ARRAY_SIZE)]
    max_array_size: usize,
}

/// A plan folder.
#[derive(Debug, Args)]
pub struct DirArgs {
    /// The plan folder.
    dir: PathBuf,
}

/// Runs a planned-sweep command.
pub fn run(command: PlanCommand, quiet: bool) -> anyhow::Result<ExitCode> {
    match command {
        PlanCommand::Plan(a) => plan(a),
        PlanCommand::Run(a) => run_chunk(a, quiet),
        PlanCommand::Slurm(a) => write_slurm(a),
        PlanCommand::Status(a) => status(a),
        PlanCommand::Merge(a) => merge(a),
    }
}

fn plan(a: PlanArgs) -> anyhow::Result<ExitCode> {
    let file = SweepFile::from_file(&a.sweep)?;
    let runs = file.plan()?;
    super::sweep::ensure_writable(&a.out.join("runs"))?;
    let plan = Plan::write(&a.out, &file, &runs)?;
    let groups = runs
        .iter()
        .map(|r| r.group())
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    let done = batch::status(&plan).done.len();
    println!(
        "plan {}: {} runs ({} scenario(s) x {} grid setting(s) x seeds), {groups} groups{}",
        a.out.display(),
        runs.len(),
        file.scenarios.len(),
        file.grid.iter().map(|(_, v)| v.len()).product::<usize>(),
        if done > 0 {
            format!("; {done} already done (kept)")
        } else {
            String::new()
        }
    );
    println!(
        "next: imitate sweep run {} --index I [--chunk C], or imitate sweep slurm {}",
        a.out.display(),
        a.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn run_chunk(a: RunArgs, quiet: bool) -> anyhow::Result<ExitCode> {
    let plan = Plan::load(&a.dir)?;
    anyhow::ensure!(a.chunk >= 1, "--chunk must be at least 1");
    let index = match a.index {
        Some(i) => i,
        None => std::env::var("SLURM_ARRAY_TASK_ID")
            .map_err(|_| anyhow::anyhow!("--index is missing and SLURM_ARRAY_TASK_ID is not set"))?
            .parse()
            .map_err(|e| anyhow::anyhow!("SLURM_ARRAY_TASK_ID: not an index: {e}"))?,
    };
    let range = batch::chunk_range(&plan, index, a.chunk).map_err(anyhow::Error::msg)?;
    let bar = super::Bars::begun("runs", Some(range.len() as u64), quiet);
    let out = batch::run_range(&plan, range.clone(), &|f| {
        if f.status == RunStatus::Failed {
            bar.message(&format!("run {} failed", f.index));
        }
        bar.advance();
    })
    .map_err(|e| anyhow::anyhow!("{}: cannot write a run's result: {e}", a.dir.display()))?;
    bar.end(&format!("{} runs", range.len()));
    println!(
        "runs {}..{}: {} done now, {} already done, {} failed",
        range.start,
        range.end - 1,
        out.done.len(),
        out.skipped.len(),
        out.failed.len()
    );
    for (i, e) in &out.failed {
        println!("  run {i} ({}) failed: {e}", plan.runs[*i].id);
    }
    Ok(if out.failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn write_slurm(a: SlurmArgs) -> anyhow::Result<ExitCode> {
    let plan = Plan::load(&a.dir)?;
    let n = plan.runs.len();
    anyhow::ensure!(n > 0, "{}: the plan has no runs", a.dir.display());
    anyhow::ensure!(a.cpus_per_task >= 1, "--cpus-per-task must be at least 1");
    anyhow::ensure!(a.max_array_size >= 1, "--max-array-size must be at least 1");
    if let Some(p) = a.throttle {
        anyhow::ensure!(p >= 1, "--throttle must be at least 1");
    }
    // They go into the scripts verbatim: Slurm's forms only.
    anyhow::ensure!(
        !a.time.is_empty()
            && a.time
                .chars()
                .all(|c| c.is_ascii_digit() || c == ':' || c == '-'),
        "--time {:?}: expected Slurm's form, e.g. 30:00, 2:00:00 or 1-12:00:00",
        a.time
    );
    if let Some(p) = &a.partition {
        anyhow::ensure!(
            !p.is_empty()
                && p.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "_-.,".contains(c)),
            "--partition {p:?}: expected partition names (letters, digits, _ - . and commas)"
        );
    }
    // About 4 core-seconds per run (BENCHES.md), shared by the task's CPUs.
    let chunk = match a.chunk {
        Some(0) => anyhow::bail!("--chunk must be at least 1"),
        Some(c) => c,
        None => slurm::default_chunk(n, a.max_array_size, 4.0 / a.cpus_per_task as f64),
    };
    let tasks = n.div_ceil(chunk);
    anyhow::ensure!(
        tasks <= a.max_array_size,
        "{n} runs in chunks of {chunk} make {tasks} array tasks, over the cluster's MaxArraySize {}: use --chunk {} or more",
        a.max_array_size,
        n.div_ceil(a.max_array_size)
    );
    let dir = std::path::absolute(&a.dir)?;
    let settings = SlurmSettings {
        runs: n,
        chunk,
        tasks,
        throttle: a.throttle,
        time: a.time,
        partition: a.partition,
        cpus_per_task: a.cpus_per_task,
        program: std::env::current_exe()?,
    };
    let folder = dir.join("slurm");
    std::fs::create_dir_all(folder.join("logs"))
        .map_err(|e| anyhow::anyhow!("{}: {e}", folder.display()))?;
    for (name, text) in slurm::scripts(&dir, &settings) {
        let path = folder.join(name);
        imitate::atomic::write_atomic(&path, text.as_bytes())
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755))?;
        }
    }
    let path = folder.join("settings.json");
    let json = serde_json::to_string_pretty(&settings)? + "\n";
    imitate::atomic::write_atomic(&path, json.as_bytes())
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    println!(
        "{}: an array of {tasks} tasks ({chunk} runs each{}) and a merge job after it (afterany)",
        folder.display(),
        a.throttle
            .map_or(String::new(), |p| format!(", at most {p} at once"))
    );
    println!("submit: {}/submit.sh", folder.display());
    Ok(ExitCode::SUCCESS)
}

/// The settings of the plan's Slurm scripts, if `sweep slurm` wrote them.
fn slurm_settings(plan: &Plan) -> Option<SlurmSettings> {
    std::fs::read_to_string(plan.dir.join("slurm").join("settings.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<SlurmSettings>(&t).ok())
}

fn status(a: DirArgs) -> anyhow::Result<ExitCode> {
    let plan = Plan::load(&a.dir)?;
    let s = batch::status(&plan);
    println!(
        "{}: {} runs: {} done, {} failed, {} missing",
        a.dir.display(),
        plan.runs.len(),
        s.done.len(),
        s.failed.len(),
        s.missing.len()
    );
    let failed: Vec<usize> = s.failed.iter().map(|(i, _)| *i).collect();
    for (i, e) in s.failed.iter().take(20) {
        println!("  failed run {i} ({}): {e}", plan.runs[*i].id);
    }
    if s.failed.len() > 20 {
        println!("  ... and {} more", s.failed.len() - 20);
    }
    if !failed.is_empty() {
        println!("failed runs: {}", array_spec(&failed));
    }
    if !s.missing.is_empty() {
        println!("missing runs: {}", array_spec(&s.missing));
    }
    let mut redo: Vec<usize> = failed.iter().chain(&s.missing).copied().collect();
    redo.sort_unstable();
    match (redo.is_empty(), slurm_settings(&plan)) {
        (true, _) => {}
        (false, Some(settings)) => println!(
            "resubmit (chunks of {}): sbatch --array={} {}",
            settings.chunk,
            array_spec(&tasks_of(&redo, settings.chunk)),
            a.dir.join("slurm").join("array.sbatch").display()
        ),
        (false, None) => println!(
            "to run them: imitate sweep run {} --index I for I in {}",
            a.dir.display(),
            array_spec(&redo)
        ),
    }
    Ok(if redo.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn merge(a: DirArgs) -> anyhow::Result<ExitCode> {
    let plan = Plan::load(&a.dir)?;
    let groups = groups(&plan);
    write_merged(&plan, &groups)
        .map_err(|e| anyhow::anyhow!("{}: cannot write merged/: {e}", a.dir.display()))?;
    println!(
        "{}: {} groups of {} runs",
        a.dir.join("merged").display(),
        groups.len(),
        plan.runs.len()
    );
    println!(
        "  {:<50} {:>5} {:>5} {:>6} {:>7} {:>10}",
        "group", "runs", "done", "failed", "missing", "all passed"
    );
    for g in &groups {
        let with_result = g.report.rows.len();
        println!(
            "  {:<50} {:>5} {:>5} {:>6} {:>7} {:>10}",
            g.label,
            g.planned,
            with_result - g.failed.len(),
            g.failed.len(),
            g.missing.len(),
            if with_result > 0 {
                format!("{:.3}", g.report.all_passed() as f64 / with_result as f64)
            } else {
                "-".into()
            }
        );
    }
    let missing: Vec<usize> = groups
        .iter()
        .flat_map(|g| g.missing.iter().copied())
        .collect();
    if !missing.is_empty() {
        println!(
            "missing runs (not merged): {} (see merged/missing.txt)",
            array_spec(&missing)
        );
    }
    Ok(ExitCode::SUCCESS)
}
