//! Commands of the `imitate` binary; each is a thin shell over one library stage.

mod check;
mod demos;
mod learn;

mod robot;
mod run;
mod stages;
mod sweep;
mod sweep_plan;

use clap::Subcommand;
use std::process::ExitCode;

pub use imitate::progress::Bars;

/// The stages, one command each.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Every stage for one scenario: demonstrations in physics, both models with BIC,
    /// recognition, reproductions at the named contexts, the cost map, results/<name>/ and the
    /// checks (exit code 1 when one fails).
    Run(run::RunArgs),
    /// The whole pipeline once per seed (in parallel) and every check as a pass rate over the
    /// seeds, with the distributions of its values: results/<name>-sweep/ (runs.csv, checks.csv,
    /// summary.json, fig_sweep.png); exit code 1 when a check's rate is below the rate the
    /// scenario requires (`[checks] min_pass_rate`, `min_pass_rates`).
    Sweep(sweep::SweepArgs),
    /// Check a scenario and its tasks without running anything: every field, every name the
    /// task refers to (objects, robot links and joints), and that the moved object and the goal
    /// are within the arm's reach; prints what it found (exit 2 at the first problem).
    Check(check::CheckArgs),
    /// What imitate reads of a URDF: the link tree with each link's collision shapes, and with
    /// --base/--tip the arm's chain (joints, limits, speed limits, reach, collision shapes);
    /// the first thing to run on one's own arm (exit 2 on a bad file or link).
    Robot(robot::RobotArgs),
    /// Run the scripted kinesthetic teacher of a scenario in physics and write the demonstrations
    /// (`theta_<i>.csv`, `x_<i>.csv`, time-normalised; `raw/` at the sensor rate; `summary.json`).
    Demos(demos::DemosArgs),
    /// Reproduce the task at the scenario's contexts with every method, from the models of a
    /// previous run; prints reproductions CSV.
    Reproduce(stages::StageArgs),
    /// The cost map of the metric reproduction over the scenario's grid of contexts; prints costmap CSV.
    Costmap(stages::CostMapArgs),
    /// Open a run's recording.rrd in the Rerun viewer.
    View(stages::ViewArgs),
    /// Fit a task model (GMM by EM with BIC over K, HMM by Baum-Welch, GMR) on demonstration CSVs.
    Learn(learn::LearnArgs),
    /// Score demonstration CSVs against a model with the forward algorithm; prints
    /// `file,log_likelihood,per_sample,accepted`.
    Recognize(learn::RecognizeArgs),
    /// Desired trajectory and covariance by GMR on time; prints `t`, the signals, then `cov_<a>_<b>`.
    Regress(learn::RegressArgs),
}

/// Writes command output to stdout; a closed pipe (`| head`) ends the output quietly.
pub fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

/// Runs a command; `Ok` carries the exit code (1 for a failed check), `Err` means bad input (2).
pub fn run(command: Command, quiet: bool) -> anyhow::Result<ExitCode> {
    match command {
        Command::Run(a) => run::run(a, quiet),
        Command::Sweep(a) => sweep::sweep(a, quiet),
        Command::Demos(a) => demos::demos(a, quiet),
        Command::Check(a) => check::check(a),
        Command::Robot(a) => robot::robot(a),
        Command::Reproduce(a) => stages::reproduce_cmd(a),
        Command::Costmap(a) => stages::costmap_cmd(a, quiet),
        Command::View(a) => stages::view(a),
        Command::Learn(a) => learn::learn(a, quiet),
        Command::Recognize(a) => learn::recognize(a),
        Command::Regress(a) => learn::regress(a),
    }
}
