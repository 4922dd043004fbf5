use super::{COMPLETED, CheckRate, SweepReport};
use serde_json::{Value, json};
use std::path::Path;

/// A check value as a CSV field: numbers with full round-trip precision, booleans as
/// `true`/`false`.
fn field(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Null => String::new(),
        other => other.to_string(),
    }
}

pub(super) fn number(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| x.to_string())
}

pub(super) fn csv_text(rows: Vec<Vec<String>>) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.write_record(&r).expect("writing to memory");
    }
    String::from_utf8(w.into_inner().expect("writing to memory")).expect("UTF-8 fields")
}

/// Check names that appear in the rows, in order (the columns of runs.csv).
fn check_names(r: &SweepReport) -> Vec<&str> {
    r.checks
        .iter()
        .map(|c| c.check.as_str())
        .filter(|n| *n != COMPLETED && *n != super::REDO_RATE)
        .collect()
}

/// `runs.csv`: one row per seed: `seed,status,error,states_theta,states_x,redone,passed`, then
/// for each check its value and `<check>.passed`. A run that stopped has `status` `error`, its
/// message, and empty figures.
pub fn runs_csv(r: &SweepReport) -> String {
    let names = check_names(r);
    let mut header: Vec<String> = [
        "seed",
        "status",
        "error",
        "states_theta",
        "states_x",
        "redone",
        "passed",
    ]
    .map(String::from)
    .to_vec();
    for n in &names {
        header.push((*n).to_string());
        header.push(format!("{n}.passed"));
    }
    let mut rows = vec![header];
    for row in &r.rows {
        let mut line = vec![row.seed.to_string()];
        match &row.outcome {
            Ok(rec) => {
                line.extend([
                    "ok".to_string(),
                    String::new(),
                    rec.states[0].to_string(),
                    rec.states[1].to_string(),
                    rec.redone.to_string(),
                    row.passed().to_string(),
                ]);
                for n in &names {
                    match rec.checks.iter().find(|c| c.name == *n) {
                        Some(c) => line.extend([field(&c.value), c.passed.to_string()]),
                        None => line.extend([String::new(), String::new()]),
                    }
                }
            }
            Err(e) => {
                line.extend(["error".to_string(), e.clone()]);
                line.extend(std::iter::repeat_n(String::new(), 3));
                line.push("false".into());
                line.extend(std::iter::repeat_n(String::new(), 2 * names.len()));
            }
        }
        rows.push(line);
    }
    csv_text(rows)
}

/// The columns of a check's row in `checks.csv` (the merged `checks.csv` of a planned sweep
/// puts its group's fields before them).
pub(super) const CHECK_COLUMNS: [&str; 10] = [
    "check",
    "runs",
    "passed",
    "pass_rate",
    "required_rate",
    "median",
    "p95",
    "worst",
    "threshold",
    "verdict",
];

/// One check's row under [`CHECK_COLUMNS`].
pub(super) fn check_row(c: &CheckRate) -> Vec<String> {
    vec![
        c.check.clone(),
        c.runs.to_string(),
        c.passed.to_string(),
        c.pass_rate.to_string(),
        c.required_rate.to_string(),
        number(c.spread.map(|s| s.median)),
        number(c.spread.map(|s| s.p95)),
        c.worst.as_ref().map_or(String::new(), field),
        field(&c.threshold),
        verdict(c).into(),
    ]
}

/// `checks.csv`: one row per check:
/// `check,runs,passed,pass_rate,required_rate,median,p95,worst,threshold,verdict`.
pub fn checks_csv(r: &SweepReport) -> String {
    let mut rows = vec![CHECK_COLUMNS.map(String::from).to_vec()];
    rows.extend(r.checks.iter().map(check_row));
    csv_text(rows)
}

fn verdict(c: &CheckRate) -> &'static str {
    if c.met() { "pass" } else { "FAIL" }
}

/// `summary.json`: the sweep's plan, every check as a rate, the contexts' error distributions,
/// the state counts chosen and the verdict.
pub fn summary_json(r: &SweepReport) -> String {
    let histogram = |i: usize| {
        let mut h = std::collections::BTreeMap::<usize, usize>::new();
        for rec in r.rows.iter().filter_map(|row| row.outcome.as_ref().ok()) {
            *h.entry(rec.states[i]).or_default() += 1;
        }
        h.into_iter()
            .map(|(k, n)| json!({"states": k, "runs": n}))
            .collect::<Vec<_>>()
    };
    let errors: Vec<Value> = r
        .rows
        .iter()
        .filter_map(|row| {
            row.outcome
                .as_ref()
                .err()
                .map(|e| json!({"seed": row.seed, "error": e}))
        })
        .collect();
    let v = json!({
        "format": "imitate-sweep/1",
        "scenario": r.scenario,
        "task": r.task,
        "seeds": {"first": r.seeds.first, "last": r.seeds.last, "count": r.seeds.len()},
        "cells": r.cells,
        "runs": r.rows.len(),
        "completed": r.completed(),
        "all_checks_passed": r.all_passed(),
        "passed": r.passed(),
        "failing_checks": r.checks.iter().filter(|c| !c.met()).map(|c| c.check.clone()).collect::<Vec<_>>(),
        "checks": r.checks,
        "contexts": r.contexts,
        "states": {"theta": histogram(0), "x": histogram(1)},
        "errors": errors,
    });
    serde_json::to_string_pretty(&v).expect("serialises") + "\n"
}

/// Writes the sweep folder `dir` whole (through a temporary sibling, renamed at the end):
/// runs.csv, checks.csv, summary.json and fig_sweep.png.
pub fn write_sweep(dir: &Path, r: &SweepReport) -> Result<(), Box<dyn std::error::Error>> {
    crate::atomic::write_dir(dir, |tmp| -> Result<(), Box<dyn std::error::Error>> {
        std::fs::write(tmp.join("runs.csv"), runs_csv(r))?;
        std::fs::write(tmp.join("checks.csv"), checks_csv(r))?;
        std::fs::write(tmp.join("summary.json"), summary_json(r))?;
        crate::record::sweep_figure(&tmp.join("fig_sweep.png"), r)?;
        Ok(())
    })
}
