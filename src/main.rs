//! The `imitate` command line: one command per pipeline stage (ARCHITECTURE.md).

use clap::Parser;
use std::process::ExitCode;

mod cli;

/// Robot programming by demonstration: learn a task's constraints from a few demonstrations
/// (GMM/HMM/GMR), recognise new ones, and reproduce the task in new contexts.
#[derive(Debug, Parser)]
#[command(name = "imitate", version, about, long_about = None)]
pub struct Cli {
    /// No progress output on stderr.
    #[arg(long, global = true)]
    quiet: bool,
    /// Worker threads for parallel stages (default: all cores). Results do not depend on it.
    #[arg(long, global = true, value_name = "N")]
    threads: Option<usize>,
    #[command(subcommand)]
    command: cli::Command,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(n) = cli.threads {
        if n == 0 {
            eprintln!("imitate: --threads must be at least 1");
            return ExitCode::from(2);
        }
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            eprintln!("imitate: cannot start {n} threads: {e}");
            return ExitCode::from(2);
        }
    }
    match cli::run(cli.command, cli.quiet) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("imitate: {e:#}");
            ExitCode::from(2)
        }
    }
}
