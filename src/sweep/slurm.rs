//! `imitate sweep slurm S/`: the sbatch scripts of a plan, never submitted by us: a job array
//! whose tasks each run a chunk of runs, and a merge job that waits for the whole array with
//! `afterany` (one failed task must not leave the merge pending forever).

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Slurm's default `MaxArraySize` (task ids 0..=1000).
pub const DEFAULT_MAX_ARRAY_SIZE: usize = 1001;

/// Settings of the scripts, kept in `S/slurm/settings.json` for `status`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlurmSettings {
    /// Runs in the plan.
    pub runs: usize,
    /// Runs per array task.
    pub chunk: usize,
    /// Array tasks.
    pub tasks: usize,
    /// Tasks running at once (`%P`), if limited.
    pub throttle: Option<usize>,
    /// `--time` of an array task.
    pub time: String,
    /// `--partition`, if given.
    pub partition: Option<String>,
    /// `--cpus-per-task`.
    pub cpus_per_task: usize,
    /// The program the tasks run.
    pub program: PathBuf,
}

/// The chunk when none is given: runs packed so that the array stays under `max_array` tasks
/// and, at about `seconds_per_run` per run, a task lasts about ten minutes.
pub fn default_chunk(runs: usize, max_array: usize, seconds_per_run: f64) -> usize {
    let by_time = (600.0 / seconds_per_run.max(0.1)).floor().max(1.0) as usize;
    by_time
        .min(runs.max(1))
        .max(runs.div_ceil(max_array.max(1)))
}

fn quote(p: &Path) -> String {
    let s = p.to_string_lossy();
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// The three files: `array.sbatch`, `merge.sbatch` and `submit.sh` (which submits the array,
/// then the merge with `--dependency=afterany:<array>`).
pub fn scripts(plan_dir: &Path, s: &SlurmSettings) -> Vec<(&'static str, String)> {
    let dir = quote(plan_dir);
    let exe = quote(&s.program);
    let logs = plan_dir.join("slurm").join("logs");
    let mut head = format!(
        "#!/bin/bash\n#SBATCH --cpus-per-task={}\n#SBATCH --time={}\n",
        s.cpus_per_task, s.time
    );
    if let Some(p) = &s.partition {
        head.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    let throttle = s.throttle.map_or(String::new(), |p| format!("%{p}"));
    let array = format!(
        "{head}#SBATCH --job-name=imitate-sweep\n#SBATCH --array=0-{}{throttle}\n#SBATCH --output={}/%A_%a.out\n\
         # {} runs of {}, {} per task; resubmit some tasks with sbatch --array=LIST this file.\n\
         set -euo pipefail\n\
         exec {exe} --quiet sweep run {dir} --index \"$SLURM_ARRAY_TASK_ID\" --chunk {}\n",
        s.tasks - 1,
        logs.display(),
        s.runs,
        plan_dir.display(),
        s.chunk,
        s.chunk,
    );
    let merge = format!(
        "#!/bin/bash\n#SBATCH --job-name=imitate-merge\n#SBATCH --cpus-per-task=1\n#SBATCH --time=30:00\n{}#SBATCH --output={}/merge_%j.out\n\
         # Runs after every array task has ended, however it ended (afterany).\n\
         {exe} --quiet sweep status {dir} || true\n\
         exec {exe} --quiet sweep merge {dir}\n",
        s.partition
            .as_ref()
            .map_or(String::new(), |p| format!("#SBATCH --partition={p}\n")),
        logs.display(),
    );
    let submit = format!(
        "#!/bin/bash\n# Submits the array, then the merge once every task has ended (afterany).\n\
         set -euo pipefail\n\
         here=$(cd \"$(dirname \"$0\")\" && pwd)\n\
         array=$(sbatch --parsable \"$@\" \"$here/array.sbatch\")\n\
         array=${{array%%;*}}\n\
         merge=$(sbatch --parsable --dependency=afterany:\"$array\" \"$here/merge.sbatch\")\n\
         merge=${{merge%%;*}}\n\
         echo \"array job $array ({} tasks), merge job $merge\"\n",
        s.tasks
    );
    vec![
        ("array.sbatch", array),
        ("merge.sbatch", merge),
        ("submit.sh", submit),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_keep_the_array_under_its_limit_and_tasks_minutes_long() {
        assert_eq!(default_chunk(100, 1001, 4.0), 100); // 150 would be 10 min: all in one
        assert_eq!(default_chunk(10_000, 1001, 4.0), 150);
        assert_eq!(default_chunk(1_000_000, 1001, 4.0), 1000); // the array limit wins
        assert_eq!(default_chunk(0, 1001, 4.0), 1);
    }

    #[test]
    fn the_merge_waits_with_afterany() {
        let s = SlurmSettings {
            runs: 11,
            chunk: 3,
            tasks: 4,
            throttle: Some(2),
            time: "20:00".into(),
            partition: Some("cpu".into()),
            cpus_per_task: 2,
            program: "/opt/imitate".into(),
        };
        let files = scripts(Path::new("/data/S"), &s);
        let array = &files[0].1;
        assert!(array.contains("#SBATCH --array=0-3%2\n"), "{array}");
        assert!(array.contains("--index \"$SLURM_ARRAY_TASK_ID\" --chunk 3"));
        assert!(array.contains("#SBATCH --partition=cpu\n"));
        assert!(files[2].1.contains("--dependency=afterany:"));
        assert!(!files[2].1.contains("afterok"));
        assert!(files[1].1.contains("sweep merge '/data/S'"));
    }
}
