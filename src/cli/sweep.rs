use clap::Args;
use imitate::progress::Progress;
use imitate::scenario::Scenario;
use imitate::sweep::{SeedRange, SweepReport, run_seeds, summarise, write_sweep};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `imitate sweep`: a seed sweep on this machine, or (with a subcommand) a planned sweep of a
/// grid run by index anywhere.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    command: Option<super::sweep_plan::PlanCommand>,
    /// The scenario TOML (e.g. scenarios/chess.toml); only its seed changes between runs.
    #[arg(required = true)]
    scenario: Option<PathBuf>,
    /// The seeds: A..B, both ends included (e.g. 1..200), or a single seed.
    #[arg(long, value_name = "A..B", required = true)]
    seeds: Option<String>,
    /// Cost map cells per axis of every run, overriding the scenario's `costmap.cells`.
    #[arg(long, value_name = "N")]
    cells: Option<usize>,
    /// Sweep folder (default: results/<name>-sweep); replaced whole when the sweep completes.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// Fails early, before any run, when `dir` cannot be written: its parent is created and a
/// temporary sibling made and removed.
pub(super) fn ensure_writable(dir: &Path) -> anyhow::Result<()> {
    let err = |e: std::io::Error| {
        anyhow::anyhow!("{}: cannot write the sweep folder: {e}", dir.display())
    };
    if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(err)?;
    }
    let probe = imitate::atomic::temp_path(dir);
    std::fs::create_dir_all(&probe).map_err(err)?;
    std::fs::remove_dir_all(&probe).map_err(err)
}

pub fn sweep(a: SweepArgs, quiet: bool) -> anyhow::Result<ExitCode> {
    if let Some(command) = a.command {
        return super::sweep_plan::run(command, quiet);
    }
    let (Some(scenario_path), Some(seeds)) = (a.scenario, a.seeds) else {
        anyhow::bail!(
            "sweep needs a SCENARIO and --seeds A..B, or a subcommand (plan, run, slurm, status, merge)"
        );
    };
    let scenario = Scenario::from_file(&scenario_path)?;
    let seeds: SeedRange = seeds.parse()?;
    if let Some(n) = a.cells {
        anyhow::ensure!(
            (2..=201).contains(&n),
            "--cells must be between 2 and 201, got {n}"
        );
    }
    let cells = a.cells.unwrap_or(scenario.costmap.cells);
    let out = a
        .out
        .unwrap_or_else(|| PathBuf::from("results").join(format!("{}-sweep", scenario.name)));
    ensure_writable(&out)?;

    let bar = super::Bars::begun("sweep", Some(seeds.len() as u64), quiet);
    let failed = std::sync::atomic::AtomicUsize::new(0);
    let t0 = std::time::Instant::now();
    let rows = run_seeds(&scenario, seeds, a.cells, &|row| {
        if !row.passed() {
            let n = failed.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            bar.message(&format!("{n} with a failed check"));
        }
        bar.advance();
    });
    let seconds = t0.elapsed().as_secs_f64();
    bar.end(&format!("{} runs in {seconds:.0} s", rows.len()));
    let report = summarise(&scenario, seeds, cells, rows);
    write_sweep(&out, &report)
        .map_err(|e| anyhow::anyhow!("{}: cannot write the sweep folder: {e}", out.display()))?;

    print_report(&report, seconds);
    if let Some(s) = report.rows.iter().find(|r| !r.passed()) {
        println!(
            "  look at one: imitate run {} --seed {}",
            scenario_path.display(),
            s.seed
        );
    }
    println!("results in {}", out.display());
    Ok(if report.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The sweep's verdict on the terminal: one line of totals, then each check's pass rate against
/// its required rate, its spread and worst value, and the seeds that failed it.
fn print_report(report: &SweepReport, seconds: f64) {
    println!(
        "sweep {} seeds {} ({} runs, {:.1} s each on average, {:.0} s in all): {} completed, every check passed in {}",
        report.scenario,
        report.seeds,
        report.rows.len(),
        seconds / report.rows.len() as f64,
        seconds,
        report.completed(),
        report.all_passed()
    );
    println!(
        "  {:<40} {:>9} {:>9} {:>12} {:>12} {:>12}",
        "check", "pass rate", "required", "median", "p95", "worst"
    );
    let show = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.4}"));
    for c in &report.checks {
        println!(
            "  [{}] {:<34} {:>9.3} {:>9.3} {:>12} {:>12} {:>12}",
            if c.met() { "pass" } else { "FAIL" },
            c.check,
            c.pass_rate,
            c.required_rate,
            show(c.spread.map(|s| s.median)),
            show(c.spread.map(|s| s.p95)),
            c.worst
                .as_ref()
                .map_or("-".to_string(), |w| match w.as_f64() {
                    Some(x) if !w.is_u64() && !w.is_i64() => format!("{x:.4}"),
                    _ => w.to_string(),
                }),
        );
        if !c.met() {
            let list: Vec<String> = c.failed_seeds.iter().take(12).map(u64::to_string).collect();
            let more = c.failed_seeds.len().saturating_sub(12);
            println!(
                "         failed in seeds {}{}",
                list.join(" "),
                if more > 0 {
                    format!(" and {more} more")
                } else {
                    String::new()
                }
            );
        }
    }
}
