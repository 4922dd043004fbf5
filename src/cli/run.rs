use clap::Args;
use imitate::pipeline::{RunOptions, Stages, run as run_pipeline};
use imitate::scenario::Scenario;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Mutex;

/// `imitate run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scenario TOML (e.g. scenarios/chess.toml).
    scenario: PathBuf,
    /// Results folder (default: results/<name>); replaced whole when the run completes.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Cost map cells per axis, overriding the scenario's `costmap.cells`.
    #[arg(long, value_name = "N")]
    cells: Option<usize>,
    /// The seed of every random stream, overriding the scenario's `seed` (e.g. to look at one
    /// run of a sweep).
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
}

/// One indicatif bar per stage on stderr.
struct StageBars {
    quiet: bool,
    current: Mutex<Option<ProgressBar>>,
}

impl Stages for StageBars {
    fn begin(&self, stage: &str, total: Option<u64>) {
        let target = if self.quiet {
            ProgressDrawTarget::hidden()
        } else {
            ProgressDrawTarget::stderr()
        };
        let bar = ProgressBar::with_draw_target(total, target);
        let style = match total {
            Some(_) => ProgressStyle::with_template(
                "{prefix:>10} [{bar:30}] {pos}/{len} {elapsed_precise} {msg}",
            )
            .expect("valid")
            .progress_chars("=> "),
            None => ProgressStyle::with_template("{prefix:>10} {spinner} {elapsed_precise} {msg}")
                .expect("valid"),
        };
        bar.set_style(style);
        bar.set_prefix(stage.to_string());
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        *self.current.lock().expect("not poisoned") = Some(bar);
    }
    fn advance(&self) {
        if let Some(b) = self.current.lock().expect("not poisoned").as_ref() {
            b.inc(1);
        }
    }
    fn end(&self, message: &str) {
        if let Some(b) = self.current.lock().expect("not poisoned").take() {
            b.finish_with_message(message.to_string());
        }
    }
}

pub fn run(a: RunArgs, quiet: bool) -> anyhow::Result<ExitCode> {
    let mut scenario = Scenario::from_file(&a.scenario)?;
    if let Some(seed) = a.seed {
        scenario.seed = seed;
    }
    if let Some(n) = a.cells {
        anyhow::ensure!(
            (2..=201).contains(&n),
            "--cells must be between 2 and 201, got {n}"
        );
    }
    let out = a
        .out
        .unwrap_or_else(|| PathBuf::from("results").join(&scenario.name));
    let bars = StageBars {
        quiet,
        current: Mutex::new(None),
    };
    let t0 = std::time::Instant::now();
    let report = run_pipeline(
        &scenario,
        &RunOptions {
            out: out.clone(),
            costmap_cells: a.cells,
        },
        &bars,
    )?;
    let s = &report.summary;
    println!(
        "scenario {} ({:?}): K = {} (theta), {} (x); {:.1} s",
        s.scenario,
        s.task,
        s.states.theta,
        s.states.x,
        t0.elapsed().as_secs_f64()
    );
    for (name, model) in [("theta", &report.theta_model), ("x", &report.x_model)] {
        if model.bic_at_sweep_edge() {
            println!(
                "  note: BIC is lowest at the largest K of the sweep for {name} ({}); its curve has no minimum inside [learning] max_states (fig_bic.png)",
                model.states
            );
        }
    }
    for c in &s.contexts {
        let mut physics = c.physics.as_ref().map_or(String::new(), |p| {
            format!(
                ", physics: {} {:.0} mm off the demonstrated grip, object {:.1} mm from the goal",
                if p.grasped { "grasped" } else { "missed" },
                p.grasp_miss_m * 1000.0,
                p.object_error_m * 1000.0
            )
        });
        if !c.collided.is_empty() {
            physics.push_str(&format!(", hits {}", c.collided.join(" ")));
        }
        println!(
            "  {:<14} {:<6} mean H {:>10.3}  final error {:>6.1} mm  collisions {:>3}  saturations {:>3}{physics}",
            c.name,
            c.method.name(),
            c.mean_cost,
            c.final_error * 1000.0,
            c.collisions,
            c.saturations
        );
    }
    for c in &s.checks {
        println!(
            "  [{}] {} = {} (threshold {})",
            if c.passed { "pass" } else { "FAIL" },
            c.name,
            c.value,
            c.threshold
        );
    }
    println!("results in {}", out.display());
    Ok(if report.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
