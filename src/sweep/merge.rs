//! `imitate sweep merge S/`: the runs of a plan grouped by scenario and grid values, each group
//! summarised as a seed sweep is ([`summarise`]): `S/merged/<group>/` holds the seed sweep's
//! tables and figure, `S/merged/groups.csv`, `checks.csv` and `contexts.csv` set the groups
//! side by side, and `missing.txt` lists the runs without a result.

use super::batch::{RunStatus, read_run};
use super::plan::{Plan, PlannedRun};
use super::tables::{CHECK_COLUMNS, check_row, csv_text, number};
use super::{RunRow, SeedRange, Spread, SweepReport, summarise, write_sweep};
use std::path::Path;

/// One group: the runs that differ only in their seed.
#[derive(Debug, Clone)]
pub struct Group {
    /// `name key=value ...`.
    pub label: String,
    /// Its folder under `merged/`.
    pub folder: String,
    /// One of its runs (for the scenario and the settings).
    pub first: PlannedRun,
    /// Runs planned.
    pub planned: usize,
    /// Indices without a result.
    pub missing: Vec<usize>,
    /// Indices that failed.
    pub failed: Vec<usize>,
    /// The group as a seed sweep over its runs with a result.
    pub report: SweepReport,
}

/// A folder name from a group label: letters, digits, `.`, `=`, `-` and `_` kept, the rest `_`.
fn folder_name(i: usize, label: &str) -> String {
    let clean: String = label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._=-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .take(120)
        .collect();
    format!("{i:03}_{clean}")
}

/// The plan's groups in plan order, each summarised over the runs that have a result.
pub fn groups(plan: &Plan) -> Vec<Group> {
    let mut labels: Vec<String> = Vec::new();
    let mut members: Vec<Vec<&PlannedRun>> = Vec::new();
    for r in &plan.runs {
        let label = r.group();
        match labels.iter().position(|l| *l == label) {
            Some(i) => members[i].push(r),
            None => {
                labels.push(label);
                members.push(vec![r]);
            }
        }
    }
    labels
        .into_iter()
        .zip(members)
        .enumerate()
        .map(|(i, (label, runs))| {
            let first = runs[0].clone();
            let mut rows = Vec::new();
            let (mut missing, mut failed) = (Vec::new(), Vec::new());
            for r in &runs {
                match read_run(plan, r) {
                    None => missing.push(r.index),
                    Some(f) => {
                        if f.status == RunStatus::Failed {
                            failed.push(r.index);
                        }
                        rows.push(RunRow {
                            seed: r.seed,
                            outcome: match (f.record, f.error) {
                                (Some(rec), _) if f.status == RunStatus::Done => Ok(rec),
                                (_, e) => Err(e.unwrap_or_else(|| "failed".into())),
                            },
                        });
                    }
                }
            }
            let seeds: SeedRange = first.seeds.parse().expect("planned seeds parse");
            let scenario = first.runnable();
            let cells = first.cells.unwrap_or(scenario.costmap.cells);
            let report = summarise(&scenario, seeds, cells, rows);
            Group {
                folder: folder_name(i, &label),
                label,
                planned: runs.len(),
                missing,
                failed,
                first,
                report,
            }
        })
        .collect()
}

/// `group,scenario,<grid keys>` then `columns`: the head of every merged table.
fn header(plan: &Plan, columns: &[&str]) -> Vec<String> {
    let mut h: Vec<String> = vec!["group".into(), "scenario".into()];
    h.extend(plan.info.grid.iter().cloned());
    h.extend(columns.iter().map(|c| c.to_string()));
    h
}

/// A group's first fields: its folder, its scenario and its value of every grid key.
fn row_start(plan: &Plan, g: &Group) -> Vec<String> {
    let mut row = vec![g.folder.clone(), g.first.name.clone()];
    row.extend(
        plan.info
            .grid
            .iter()
            .map(|k| match g.first.settings.get(k) {
                Some(serde_json::Value::String(s)) => s.clone(),
                Some(v) => v.to_string(),
                None => String::new(),
            }),
    );
    row
}

/// `groups.csv`: one row per group: `group,scenario,<grid keys>,planned,done,failed,missing,all_checks_passed,all_checks_pass_rate`
/// (the rate over the runs with a result).
pub fn groups_csv(plan: &Plan, groups: &[Group]) -> String {
    let mut rows = vec![header(
        plan,
        &[
            "planned",
            "done",
            "failed",
            "missing",
            "all_checks_passed",
            "all_checks_pass_rate",
        ],
    )];
    for g in groups {
        let with_result = g.report.rows.len();
        let mut row = row_start(plan, g);
        row.extend([
            g.planned.to_string(),
            (with_result - g.failed.len()).to_string(),
            g.failed.len().to_string(),
            g.missing.len().to_string(),
            g.report.all_passed().to_string(),
            number((with_result > 0).then(|| g.report.all_passed() as f64 / with_result as f64)),
        ]);
        rows.push(row);
    }
    csv_text(rows)
}

/// `checks.csv`: every check of every group, the seed sweep's checks.csv columns after the
/// group's.
pub fn checks_csv(plan: &Plan, groups: &[Group]) -> String {
    let mut rows = vec![header(plan, &CHECK_COLUMNS)];
    for g in groups {
        for c in &g.report.checks {
            let mut row = row_start(plan, g);
            row.extend(check_row(c));
            rows.push(row);
        }
    }
    csv_text(rows)
}

/// Median, 95th percentile and largest value, or three empty fields.
fn spread_fields(s: Option<Spread>) -> [String; 3] {
    [
        number(s.map(|s| s.median)),
        number(s.map(|s| s.p95)),
        number(s.map(|s| s.max)),
    ]
}

/// `contexts.csv`: every named context's final and physics errors per group (m).
pub fn contexts_csv(plan: &Plan, groups: &[Group]) -> String {
    let mut rows = vec![header(
        plan,
        &[
            "context",
            "final_error_median",
            "final_error_p95",
            "final_error_max",
            "physics_error_median",
            "physics_error_p95",
            "physics_error_max",
        ],
    )];
    for g in groups {
        for c in &g.report.contexts {
            let mut row = row_start(plan, g);
            row.push(c.name.clone());
            row.extend(spread_fields(c.final_error_m));
            row.extend(spread_fields(c.physics_error_m));
            rows.push(row);
        }
    }
    csv_text(rows)
}

/// Writes `plan.dir/merged/` whole (temporary sibling, renamed).
pub fn write_merged(plan: &Plan, groups: &[Group]) -> Result<(), Box<dyn std::error::Error>> {
    let missing: Vec<usize> = groups
        .iter()
        .flat_map(|g| g.missing.iter().copied())
        .collect();
    crate::atomic::write_dir(
        &plan.dir.join("merged"),
        |tmp: &Path| -> Result<(), Box<dyn std::error::Error>> {
            std::fs::write(tmp.join("groups.csv"), groups_csv(plan, groups))?;
            std::fs::write(tmp.join("checks.csv"), checks_csv(plan, groups))?;
            std::fs::write(tmp.join("contexts.csv"), contexts_csv(plan, groups))?;
            if !missing.is_empty() {
                let mut text = String::from("# runs of the plan without a result (index id)\n");
                for i in &missing {
                    text.push_str(&format!("{i} {}\n", plan.runs[*i].id));
                }
                std::fs::write(tmp.join("missing.txt"), text)?;
            }
            for g in groups.iter().filter(|g| !g.report.rows.is_empty()) {
                write_sweep(&tmp.join(&g.folder), &g.report)?;
            }
            Ok(())
        },
    )
}
