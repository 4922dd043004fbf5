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
    /// Worker threads for parallel stages (default: $SLURM_CPUS_PER_TASK inside a Slurm job,
    /// else all cores). Results do not depend on it.
    #[arg(long, global = true, value_name = "N")]
    threads: Option<usize>,
    #[command(subcommand)]
    command: cli::Command,
}

/// Writing to a closed pipe (`imitate run ... | head -1`) ends the process quietly, as it does
/// for other command-line tools, instead of a panic in `println!`: Rust ignores SIGPIPE by
/// default, which turns the write into an error.
#[cfg(unix)]
fn quiet_on_closed_pipe() {
    // SAFETY: called first in main, before any thread exists; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

#[cfg(not(unix))]
fn quiet_on_closed_pipe() {}

fn main() -> ExitCode {
    quiet_on_closed_pipe();
    let cli = Cli::parse();
    // Inside a Slurm job, the CPUs it was given, not the whole node's.
    let slurm_cpus = || {
        std::env::var("SLURM_CPUS_PER_TASK")
            .ok()
            .and_then(|v| v.parse::<usize>().ok())
            .filter(|n| *n > 0)
    };
    if let Some(n) = cli.threads.or_else(slurm_cpus) {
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
            eprintln!("imitate: {}", imitate::report::error_line(e.as_ref()));
            ExitCode::from(2)
        }
    }
}
