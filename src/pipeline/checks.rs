use super::Summary;
use crate::reproduce::Method;
use crate::scenario::Checks;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

/// One check: its value, its threshold and the verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// What is checked.
    pub name: String,
    /// The measured value.
    pub value: Value,
    /// The threshold (a bound, a range or a required value).
    pub threshold: Value,
    /// Whether it holds.
    pub passed: bool,
}

fn at_most(name: &str, value: f64, threshold: f64) -> Check {
    Check {
        name: name.into(),
        value: json!(value),
        threshold: json!(threshold),
        passed: value <= threshold,
    }
}

fn at_least(name: &str, value: f64, threshold: f64) -> Check {
    Check {
        name: name.into(),
        value: json!(value),
        threshold: json!({ "at_least": threshold }),
        passed: value >= threshold,
    }
}

/// Evaluates every configured check against a run's figures.
pub fn evaluate(c: &Checks, s: &Summary) -> Vec<Check> {
    let mut out = Vec::new();
    if let Some([lo, hi]) = c.states {
        for (m, k) in [("theta", s.states.theta), ("x", s.states.x)] {
            out.push(Check {
                name: format!("states.{m}"),
                value: json!(k),
                threshold: json!([lo, hi]),
                passed: (lo..=hi).contains(&k),
            });
        }
    }
    if let Some(t) = c.min_x_spread_ratio {
        out.push(at_least(
            "states.x_spread_ratio",
            s.states.x_spread_ratio,
            t,
        ));
    }
    if let Some(t) = c.demo_final_error_m {
        let worst = s.demos.iter().map(|d| d.final_error_m).fold(0.0, f64::max);
        out.push(at_most("demos.worst_final_error_m", worst, t));
        let touched = s
            .demos
            .iter()
            .filter(|d| d.obstacle_contact || d.obstacles_moved)
            .count();
        out.push(Check {
            name: "demos.obstacles_touched".into(),
            value: json!(touched),
            threshold: json!(0),
            passed: touched == 0,
        });
    }
    if c.recognition == Some(true) {
        // A demonstration belongs to the task when both of its modalities are accepted.
        let decide = |expected: bool| {
            let files: Vec<_> = s
                .recognition
                .iter()
                .filter(|r| r.expected == expected)
                .collect();
            !files.is_empty() && files.iter().all(|r| r.accepted)
        };
        let (held_out, other) = (decide(true), decide(false));
        out.push(Check {
            name: "recognition.held_out_accepted".into(),
            value: json!(held_out),
            threshold: json!(true),
            passed: held_out,
        });
        out.push(Check {
            name: "recognition.other_task_accepted".into(),
            value: json!(other),
            threshold: json!(false),
            passed: !other,
        });
    }
    let metric = |name: &str| {
        s.contexts
            .iter()
            .find(|e| e.name == name && e.method == s.judged_method)
    };
    if let Some(t) = c.mean_cost_demonstrated
        && let Some(e) = metric(crate::reproduce::DEMONSTRATED)
    {
        out.push(at_most("demonstrated.mean_cost", e.mean_cost, t));
    }
    let metrics: Vec<_> = s
        .contexts
        .iter()
        .filter(|e| e.method == s.judged_method)
        .collect();
    if let Some(t) = c.final_error_m {
        for e in &metrics {
            out.push(at_most(
                &format!("{}.final_error_m", e.name),
                e.final_error,
                t,
            ));
        }
    }
    if c.no_collision == Some(true) {
        for e in &metrics {
            out.push(Check {
                name: format!("{}.collisions", e.name),
                value: json!(e.collisions),
                threshold: json!(0),
                passed: e.collisions == 0,
            });
        }
    }
    for e in &metrics {
        let limit = if e.name == crate::reproduce::DEMONSTRATED {
            c.physics_error_m
        } else {
            c.context_physics_error_m
        };
        if let Some(t) = limit
            && let Some(p) = &e.physics
        {
            out.push(at_most(
                &format!("{}.physics_error_m", e.name),
                p.object_error_m,
                t,
            ));
            if s.task != crate::scenario::Task::Chess {
                continue;
            }
            out.push(Check {
                name: format!("{}.physics_obstacles_moved", e.name),
                value: json!(p.obstacles_moved),
                threshold: json!(false),
                passed: !p.obstacles_moved,
            });
        }
    }
    if let Some(t) = c.map_worst_final_error_m {
        out.push(at_most(
            "costmap.worst_final_error_m",
            s.costmap.worst_final_error,
            t,
        ));
    }
    if c.map_no_collision == Some(true) {
        let n = s.costmap.avoid_cells_with_collisions;
        out.push(Check {
            name: "costmap.avoid_collisions".into(),
            value: json!(n),
            threshold: json!(0),
            passed: n == 0,
        });
    }
    if let Some(t) = c.map_solved_rate {
        let m = &s.costmap;
        let rate = if m.reachable_cells == 0 {
            1.0
        } else {
            m.reachable_cells_solved_avoid as f64 / m.reachable_cells as f64
        };
        out.push(at_least("costmap.avoid_solved_rate", rate, t));
    }
    if let Some(t) = c.map_physics_rate
        && let Some(p) = s.costmap.physics.iter().find(|p| p.method == Method::Avoid)
    {
        out.push(at_least("costmap.avoid_physics_rate", p.pass_rate, t));
    }
    if c.metric_beats_baselines == Some(true) {
        for e in &metrics {
            let worse = s
                .contexts
                .iter()
                .filter(|b| b.name == e.name && b.method.is_baseline())
                .filter(|b| b.mean_cost <= e.mean_cost)
                .count();
            out.push(Check {
                name: format!("{}.baselines_not_worse", e.name),
                value: json!(worse),
                threshold: json!(0),
                passed: worse == 0,
            });
        }
    }
    out
}
