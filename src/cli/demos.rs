use clap::Args;
use imitate::progress::Progress;
use imitate::scenario::Scenario;
use imitate::teach::Teacher;
use std::path::PathBuf;
use std::process::ExitCode;

/// `imitate demos`.
#[derive(Debug, Args)]
pub struct DemosArgs {
    /// The scenario TOML (e.g. scenarios/chess.toml).
    scenario: PathBuf,
    /// Output folder (default: results/<name>/demos); replaced whole.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// The seed of every random stream, overriding the scenario's `seed`.
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
}

pub fn demos(a: DemosArgs, quiet: bool) -> anyhow::Result<ExitCode> {
    let mut scenario = Scenario::from_file(&a.scenario)?;
    if let Some(seed) = a.seed {
        scenario.seed = seed;
    }
    let teacher = Teacher::new(&scenario)?;
    let bar = super::Bars::begun("demos", None, quiet);
    let t0 = std::time::Instant::now();
    let demos = teacher.demonstrate_all()?;
    bar.end(&format!(
        "{} demonstrations in {:.2} s",
        demos.len(),
        t0.elapsed().as_secs_f64()
    ));
    let out = a
        .out
        .unwrap_or_else(|| PathBuf::from("results").join(&scenario.name).join("demos"));
    imitate::record::write_demos(&out, &demos, scenario.demonstrations.samples)?;
    if !quiet {
        for d in &demos {
            let s = &d.summary;
            eprintln!(
                "demo {}: {:.2} s, {} samples, final error {:.1} mm, largest tracking error {:.1} mm, contacts with obstacles: {}{}",
                s.index,
                s.duration_s,
                s.samples,
                s.final_error_m * 1000.0,
                s.max_tracking_error_m * 1000.0,
                if s.obstacle_contact { "yes" } else { "no" },
                if s.redone > 0 {
                    format!(", redone {} times", s.redone)
                } else {
                    String::new()
                }
            );
        }
        eprintln!("wrote {}", out.display());
    }
    Ok(ExitCode::SUCCESS)
}
