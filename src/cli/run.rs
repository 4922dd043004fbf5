use clap::Args;
use imitate::pipeline::{RunOptions, run as run_pipeline};
use imitate::scenario::Scenario;
use std::path::PathBuf;
use std::process::ExitCode;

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
    let bars = super::Bars::new(quiet);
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
        "scenario {} (task {}): K = {} (theta), {} (x); {:.1} s",
        s.scenario,
        s.task,
        s.states.theta,
        s.states.x,
        t0.elapsed().as_secs_f64()
    );
    for (name, model) in report.artifacts.models.iter() {
        if model.bic_at_sweep_edge() {
            println!(
                "  note: BIC is lowest at the largest K of the sweep for {name} ({}); its curve has no minimum inside [learning] max_states (fig_bic.png)",
                model.states
            );
        }
    }
    for c in &s.contexts {
        let mut physics = c.physics.as_ref().map_or(String::new(), |p| {
            let mut line = format!(
                ", physics: {} {:.0} mm off the demonstrated grip (capture range {:.0} mm), object {:.1} mm from the goal",
                if p.grasped { "grasped" } else { "missed" },
                p.grasp_miss_m * 1000.0,
                p.grasp_tolerance_m * 1000.0,
                p.object_error_m * 1000.0
            );
            if p.obstacles_moved
                && let Some(o) = &p.most_moved_obstacle
            {
                line.push_str(&format!(", `{o}` moved {:.1} mm", p.most_moved_m * 1000.0));
            }
            line
        });
        if !c.collided.is_empty() {
            physics.push_str(&format!(", hits {}", c.collided.join(" ")));
            if let Some(d) = &c.deepest_collision {
                physics.push_str(&format!(
                    " (deepest `{}` into `{}` by {:.1} mm)",
                    d.link,
                    d.other,
                    d.depth_m * 1000.0
                ));
            }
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
            "  [{}] {} = {}",
            if c.passed { "pass" } else { "FAIL" },
            c.name,
            c.describe()
        );
    }
    println!("results in {}", out.display());
    Ok(if report.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
