use super::{ContextEntry, Summary};
use crate::data::Modality;
use crate::reproduce::{DEMONSTRATED, Method};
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
    /// Where a failed check failed, when the run knows more than the value (the obstacle that
    /// moved and by how much, the grasp's miss against its capture range, the deepest
    /// collision); absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detail: Option<String>,
}

impl Check {
    /// The value and its bound as a person reads them: a length in mm (`8.3 mm (at most 10
    /// mm)`), a rate in percent, a count or a yes/no against what is required. `summary.json`
    /// keeps the full-precision numbers.
    pub fn describe(&self) -> String {
        let length = self.name.ends_with("_m");
        let rate = self.name.ends_with("_rate");
        let show = |v: &Value| -> String {
            match v {
                Value::Bool(b) => if *b { "yes" } else { "no" }.to_string(),
                Value::Number(n) if n.is_i64() || n.is_u64() => n.to_string(),
                Value::Number(n) => {
                    let x = n.as_f64().unwrap_or(f64::NAN);
                    if length {
                        format!("{} mm", short(x * 1000.0))
                    } else if rate {
                        format!("{} %", short(x * 100.0))
                    } else {
                        short(x)
                    }
                }
                other => other.to_string(),
            }
        };
        let bound = match &self.threshold {
            Value::Object(o) if o.contains_key("at_least") => {
                format!("at least {}", show(&o["at_least"]))
            }
            Value::Array(r) if r.len() == 2 => {
                format!("between {} and {}", show(&r[0]), show(&r[1]))
            }
            Value::Number(_) if !matches!(self.value, Value::Number(ref n) if n.is_i64() || n.is_u64()) =>
            {
                format!("at most {}", show(&self.threshold))
            }
            other => format!("required {}", show(other)),
        };
        match &self.detail {
            Some(d) => format!("{} ({bound}): {d}", show(&self.value)),
            None => format!("{} ({bound})", show(&self.value)),
        }
    }

    /// This check with `detail` said where it failed, if it failed.
    fn failing_because(mut self, detail: impl FnOnce() -> Option<String>) -> Self {
        if !self.passed {
            self.detail = detail();
        }
        self
    }
}

/// A number with at most three decimals and no trailing zeros.
fn short(x: f64) -> String {
    if !x.is_finite() {
        return x.to_string();
    }
    let s = if x.abs() >= 100.0 {
        format!("{x:.0}")
    } else if x.abs() >= 10.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.3}")
    };
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn at_most(name: &str, value: f64, threshold: f64) -> Check {
    Check {
        name: name.into(),
        value: json!(value),
        threshold: json!(threshold),
        passed: value <= threshold,
        detail: None,
    }
}

fn at_least(name: &str, value: f64, threshold: f64) -> Check {
    Check {
        name: name.into(),
        value: json!(value),
        threshold: json!({ "at_least": threshold }),
        passed: value >= threshold,
        detail: None,
    }
}

/// A check that `value` equals `required` (a count of zero, a boolean).
fn equals<T: Serialize + PartialEq>(name: &str, value: T, required: T) -> Check {
    Check {
        name: name.into(),
        passed: value == required,
        value: json!(value),
        threshold: json!(required),
        detail: None,
    }
}

/// Evaluates every configured check against a run's figures, in a fixed order: the states, the
/// demonstrations, the recognition, the named contexts, the cost map, the baselines.
pub fn evaluate(c: &Checks, s: &Summary) -> Vec<Check> {
    let mut out = states(c, s);
    out.extend(demos(c, s));
    out.extend(recognition(c, s));
    out.extend(contexts(c, s));
    out.extend(context_physics(c, s));
    out.extend(map(c, s));
    out.extend(baselines(c, s));
    out
}

/// The reproductions of the judged method at the named contexts, in context order.
fn judged(s: &Summary) -> impl Iterator<Item = &ContextEntry> {
    s.contexts.iter().filter(|e| e.method == s.judged_method)
}

/// BIC's state counts within `[checks] states`, and the hand path's spread ratio.
fn states(c: &Checks, s: &Summary) -> Vec<Check> {
    let mut out = Vec::new();
    if let Some([lo, hi]) = c.states {
        for (m, k) in [(Modality::Theta, s.states.theta), (Modality::X, s.states.x)] {
            out.push(Check {
                name: format!("states.{m}"),
                value: json!(k),
                threshold: json!([lo, hi]),
                passed: (lo..=hi).contains(&k),
                detail: None,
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
    out
}

/// Every demonstration met its task and touched no obstacle.
fn demos(c: &Checks, s: &Summary) -> Vec<Check> {
    let Some(t) = c.demo_final_error_m else {
        return Vec::new();
    };
    let worst = s.demos.iter().map(|d| d.final_error_m).fold(0.0, f64::max);
    let touched = s
        .demos
        .iter()
        .filter(|d| d.obstacle_contact || d.obstacles_moved)
        .count();
    vec![
        at_most("demos.worst_final_error_m", worst, t),
        equals("demos.obstacles_touched", touched, 0),
    ]
}

/// The held-out demonstration accepted, the other task's rejected; a demonstration belongs to
/// the task when the models of every modality in `[checks] recognition_by` (default both)
/// accept it.
fn recognition(c: &Checks, s: &Summary) -> Vec<Check> {
    if c.recognition != Some(true) {
        return Vec::new();
    }
    let by = c.recognition_modalities();
    let decide = |expected: bool| {
        let files: Vec<_> = s
            .recognition
            .iter()
            .filter(|r| r.expected == expected && by.contains(&r.modality))
            .collect();
        !files.is_empty() && files.iter().all(|r| r.accepted)
    };
    vec![
        equals("recognition.held_out_accepted", decide(true), true),
        equals("recognition.other_task_accepted", decide(false), false),
    ]
}

/// The judged method's cost at the demonstrated context, final errors and collisions at every
/// named context.
fn contexts(c: &Checks, s: &Summary) -> Vec<Check> {
    let mut out = Vec::new();
    if let Some(t) = c.mean_cost_demonstrated
        && let Some(e) = judged(s).find(|e| e.name == DEMONSTRATED)
    {
        out.push(at_most("demonstrated.mean_cost", e.mean_cost, t));
    }
    if let Some(t) = c.final_error_m {
        for e in judged(s) {
            out.push(at_most(
                &format!("{}.final_error_m", e.name),
                e.final_error,
                t,
            ));
        }
    }
    if c.no_collision == Some(true) {
        for e in judged(s) {
            out.push(
                equals(&format!("{}.collisions", e.name), e.collisions, 0).failing_because(|| {
                    e.deepest_collision.as_ref().map(|d| {
                        format!(
                            "deepest `{}` into `{}` by {:.1} mm",
                            d.link,
                            d.other,
                            d.depth_m * 1000.0
                        )
                    })
                }),
            );
        }
    }
    out
}

/// The physics replays at the named contexts: the object within its threshold of the goal
/// (`physics_error_m` at the demonstrated context, `context_physics_error_m` elsewhere), and
/// for a task with obstacles, none moved.
fn context_physics(c: &Checks, s: &Summary) -> Vec<Check> {
    let mut out = Vec::new();
    for e in judged(s) {
        let limit = if e.name == DEMONSTRATED {
            c.physics_error_m
        } else {
            c.context_physics_error_m
        };
        let (Some(t), Some(p)) = (limit, &e.physics) else {
            continue;
        };
        out.push(
            at_most(&format!("{}.physics_error_m", e.name), p.object_error_m, t)
                .failing_because(|| Some(grasp_detail(p))),
        );
        if s.has_obstacles {
            out.push(
                equals(
                    &format!("{}.physics_obstacles_moved", e.name),
                    p.obstacles_moved,
                    false,
                )
                .failing_because(|| {
                    p.most_moved_obstacle
                        .as_ref()
                        .map(|o| format!("`{o}` moved {:.1} mm", p.most_moved_m * 1000.0))
                }),
            );
        }
    }
    out
}

/// How the replay's grasp went, against the capture range it is judged by.
pub fn grasp_detail(p: &crate::reproduce::PhysicsOutcome) -> String {
    let (miss, range) = (p.grasp_miss_m * 1000.0, p.grasp_tolerance_m * 1000.0);
    if p.grasped {
        format!("grasped {miss:.1} mm off the demonstrated grip (capture range {range:.0} mm)")
    } else {
        format!(
            "the gripper never closed: at best {miss:.1} mm off the demonstrated grip, beyond the capture range of {range:.0} mm"
        )
    }
}

/// The cost map: its worst final error, the collision-aware reproduction's collisions, solved
/// share of the reachable cells and physics pass rate.
fn map(c: &Checks, s: &Summary) -> Vec<Check> {
    let m = &s.costmap;
    let mut out = Vec::new();
    if let Some(t) = c.map_worst_final_error_m {
        out.push(at_most(
            "costmap.worst_final_error_m",
            m.worst_final_error,
            t,
        ));
    }
    if c.map_no_collision == Some(true) {
        out.push(equals(
            "costmap.avoid_collisions",
            m.avoid_cells_with_collisions,
            0,
        ));
    }
    if let Some(t) = c.map_solved_rate {
        out.push(at_least(
            "costmap.avoid_solved_rate",
            m.solved_rate_reachable_avoid,
            t,
        ));
    }
    if let Some(t) = c.map_physics_rate
        && let Some(p) = m.physics.iter().find(|p| p.method == Method::Avoid)
    {
        out.push(at_least("costmap.avoid_physics_rate", p.pass_rate, t));
    }
    out
}

/// At every named context, no baseline reproduces with a mean H at or below the judged
/// method's, H being the cost the judged method minimises there: with the joint-angle weights
/// transferred to the context when the scenario transfers them, the paper's otherwise.
fn baselines(c: &Checks, s: &Summary) -> Vec<Check> {
    if c.metric_beats_baselines != Some(true) {
        return Vec::new();
    }
    let minimised = |e: &ContextEntry| e.mean_cost_transferred.unwrap_or(e.mean_cost);
    judged(s)
        .map(|e| {
            let worse = s
                .contexts
                .iter()
                .filter(|b| b.name == e.name && b.method.is_baseline())
                .filter(|b| minimised(b) <= minimised(e))
                .count();
            equals(&format!("{}.baselines_not_worse", e.name), worse, 0)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::{CostMapSummary, MapPhysics, RecognitionEntry, States};
    use crate::reproduce::PhysicsOutcome;
    use crate::teach::DemoSummary;

    /// The test tasks: one with obstacles (a pushed piece between two others), one without.
    #[derive(Clone, Copy)]
    enum Task {
        WithObstacles,
        Free,
    }

    fn physics(object_error_m: f64, obstacles_moved: bool) -> PhysicsOutcome {
        PhysicsOutcome {
            grasped: true,
            object_error_m,
            obstacles_moved,
            most_moved_obstacle: Some("knight".into()),
            most_moved_m: if obstacles_moved { 0.0042 } else { 0.0 },
            grasp_distance_m: 0.0,
            grasp_miss_m: 0.0,
            grasp_tolerance_m: 0.02,
            contact_steps: 0,
            duration_s: 3.6,
            frames: Vec::new(),
        }
    }

    fn entry(
        name: &str,
        method: Method,
        mean_cost: f64,
        physics: Option<PhysicsOutcome>,
    ) -> ContextEntry {
        ContextEntry {
            name: name.into(),
            method,
            mean_cost,
            mean_cost_transferred: None,
            final_error: 0.01,
            collisions: 0,
            saturations: 0,
            velocity_saturations: 0,
            collided: Vec::new(),
            deepest_collision: None,
            physics,
        }
    }

    fn recognized(accepted: bool, expected: bool, modality: Modality) -> RecognitionEntry {
        RecognitionEntry {
            file: format!("{modality}.csv"),
            modality,
            per_sample: 0.0,
            accepted,
            expected,
        }
    }

    #[test]
    fn a_failed_check_says_where_it_failed_and_a_passed_one_says_nothing_more() {
        let moved = equals("left.physics_obstacles_moved", true, false)
            .failing_because(|| Some("`knight` moved 4.2 mm".into()));
        assert_eq!(moved.describe(), "yes (required no): `knight` moved 4.2 mm");
        let held = equals("left.physics_obstacles_moved", false, false)
            .failing_because(|| panic!("asked for a passed check"));
        assert_eq!(held.detail, None);
        let mut p = physics(0.03, false);
        p.grasp_miss_m = 0.0123;
        assert_eq!(
            grasp_detail(&p),
            "grasped 12.3 mm off the demonstrated grip (capture range 20 mm)"
        );
        p.grasped = false;
        assert!(grasp_detail(&p).contains("never closed: at best 12.3 mm"));
    }

    #[test]
    fn checks_read_in_the_units_a_person_reads() {
        assert_eq!(
            at_most("demonstrated.physics_error_m", 0.008300278413418311, 0.01).describe(),
            "8.3 mm (at most 10 mm)"
        );
        assert_eq!(
            at_least("costmap.avoid_solved_rate", 0.9631, 0.95).describe(),
            "96.3 % (at least 95 %)"
        );
        assert_eq!(
            equals("left.collisions", 2usize, 0).describe(),
            "2 (required 0)"
        );
        assert_eq!(
            equals("recognition.other_task_accepted", false, false).describe(),
            "no (required no)"
        );
        assert_eq!(
            at_most("demonstrated.mean_cost", 0.1441438, 5.0).describe(),
            "0.144 (at most 5)"
        );
        let states = Check {
            name: "states.theta".into(),
            value: json!(11),
            threshold: json!([3, 15]),
            passed: true,
            detail: None,
        };
        assert_eq!(states.describe(), "11 (between 3 and 15)");
        assert_eq!(
            at_least("states.x_spread_ratio", 10.4695, 2.0).describe(),
            "10.5 (at least 2)"
        );
    }

    /// A run of `task` with two named contexts judged by `avoid`, a baseline at each.
    fn summary(task: Task) -> Summary {
        Summary {
            scenario: "test".into(),
            task: "test".into(),
            has_obstacles: matches!(task, Task::WithObstacles),
            seed: 1,
            states: States {
                theta: 4,
                x: 16,
                x_spread_ratio: 3.0,
            },
            recognition: vec![
                recognized(true, true, Modality::Theta),
                recognized(true, true, Modality::X),
                recognized(false, false, Modality::Theta),
                recognized(true, false, Modality::X),
            ],
            contexts: vec![
                entry(
                    DEMONSTRATED,
                    Method::Avoid,
                    1.0,
                    Some(physics(0.012, false)),
                ),
                entry(DEMONSTRATED, Method::Joints, 2.0, None),
                entry("left", Method::Avoid, 5.0, Some(physics(0.012, true))),
                entry("left", Method::Joints, 5.0, None),
            ],
            costmap: CostMapSummary {
                cells: 4,
                seconds: 0.0,
                worst_final_error: 0.05,
                mean_cost_range: [1.0, 9.0],
                cells_with_collisions: 0,
                reachable_cells: 0,
                reachable_cells_solved: 0,
                avoid_cells_with_collisions: 2,
                reachable_cells_solved_avoid: 0,
                solved_rate_reachable: 1.0,
                solved_rate_all: 0.0,
                solved_rate_reachable_avoid: 1.0,
                solved_rate_all_avoid: 0.0,
                physics: vec![MapPhysics {
                    method: Method::Avoid,
                    replayed: 4,
                    passed: 3,
                    pass_rate: 0.75,
                    threshold_m: 0.015,
                    obstacles_moved: 0,
                    worst_object_error_m: 0.02,
                }],
            },
            checks: Vec::new(),
            demos: vec![DemoSummary {
                index: 1,
                duration_s: 3.6,
                samples: 55,
                final_error_m: 0.004,
                obstacle_contact: false,
                obstacles_moved: true,
                contacts: Vec::new(),
                max_tracking_error_m: 0.0,
                grasp_s: 1.8,
                grasp_offset_m: [0.0; 3],
                redone: 0,
            }],
            timings: Default::default(),
            judged_method: Method::Avoid,
        }
    }

    fn verdicts(c: &Checks, s: &Summary) -> Vec<(String, bool)> {
        evaluate(c, s)
            .into_iter()
            .map(|c| (c.name, c.passed))
            .collect()
    }

    fn named(v: &[(&str, bool)]) -> Vec<(String, bool)> {
        v.iter().map(|(n, p)| (n.to_string(), *p)).collect()
    }

    #[test]
    fn nothing_configured_nothing_checked() {
        assert!(evaluate(&Checks::default(), &summary(Task::WithObstacles)).is_empty());
    }

    #[test]
    fn state_counts_are_judged_per_modality_against_the_range() {
        let c = Checks {
            states: Some([3, 15]),
            min_x_spread_ratio: Some(2.0),
            ..Checks::default()
        };
        let checks = evaluate(&c, &summary(Task::WithObstacles));
        assert_eq!(checks[0].threshold, json!([3, 15]));
        assert_eq!(checks[2].threshold, json!({"at_least": 2.0}));
        assert_eq!(
            verdicts(&c, &summary(Task::WithObstacles)),
            named(&[
                ("states.theta", true),
                ("states.x", false),
                ("states.x_spread_ratio", true)
            ])
        );
    }

    #[test]
    fn a_demonstration_that_moved_an_obstacle_fails_the_demos() {
        let c = Checks {
            demo_final_error_m: Some(0.01),
            ..Checks::default()
        };
        assert_eq!(
            verdicts(&c, &summary(Task::WithObstacles)),
            named(&[
                ("demos.worst_final_error_m", true),
                ("demos.obstacles_touched", false)
            ])
        );
    }

    #[test]
    fn a_demonstration_belongs_to_the_task_when_both_modalities_accept_it() {
        let c = Checks {
            recognition: Some(true),
            ..Checks::default()
        };
        let mut s = summary(Task::WithObstacles);
        // The other task's joint angles are rejected: it does not belong, whatever x says.
        assert_eq!(
            verdicts(&c, &s),
            named(&[
                ("recognition.held_out_accepted", true),
                ("recognition.other_task_accepted", true)
            ])
        );
        s.recognition[1].accepted = false;
        s.recognition[2].accepted = true;
        assert_eq!(
            verdicts(&c, &s),
            named(&[
                ("recognition.held_out_accepted", false),
                ("recognition.other_task_accepted", false)
            ])
        );
    }

    #[test]
    fn recognition_by_the_hand_path_reads_only_its_decisions() {
        let c = Checks {
            recognition: Some(true),
            recognition_by: Some(vec![Modality::X]),
            ..Checks::default()
        };
        let mut s = summary(Task::WithObstacles);
        // The other task's hand path is accepted: by x alone it belongs, whatever theta says.
        assert_eq!(
            verdicts(&c, &s),
            named(&[
                ("recognition.held_out_accepted", true),
                ("recognition.other_task_accepted", false)
            ])
        );
        // The held-out joint angles rejected do not matter; its hand path rejected does.
        s.recognition[0].accepted = false;
        s.recognition[3].accepted = false;
        assert_eq!(
            verdicts(&c, &s),
            named(&[
                ("recognition.held_out_accepted", true),
                ("recognition.other_task_accepted", true)
            ])
        );
        s.recognition[1].accepted = false;
        assert_eq!(
            verdicts(&c, &s)[0],
            ("recognition.held_out_accepted".to_string(), false)
        );
    }

    #[test]
    fn physics_thresholds_differ_at_the_demonstrated_context_and_obstacles_count_for_chess() {
        let c = Checks {
            physics_error_m: Some(0.01),
            context_physics_error_m: Some(0.015),
            ..Checks::default()
        };
        assert_eq!(
            verdicts(&c, &summary(Task::WithObstacles)),
            named(&[
                ("demonstrated.physics_error_m", false),
                ("demonstrated.physics_obstacles_moved", true),
                ("left.physics_error_m", true),
                ("left.physics_obstacles_moved", false)
            ])
        );
        // The sugar scene has no obstacles to move.
        assert_eq!(
            verdicts(&c, &summary(Task::Free)),
            named(&[
                ("demonstrated.physics_error_m", false),
                ("left.physics_error_m", true)
            ])
        );
    }

    #[test]
    fn only_the_judged_method_is_checked_at_the_contexts_and_baselines_must_cost_more() {
        let c = Checks {
            mean_cost_demonstrated: Some(1.5),
            final_error_m: Some(0.02),
            no_collision: Some(true),
            metric_beats_baselines: Some(true),
            ..Checks::default()
        };
        assert_eq!(
            verdicts(&c, &summary(Task::WithObstacles)),
            named(&[
                ("demonstrated.mean_cost", true),
                ("demonstrated.final_error_m", true),
                ("left.final_error_m", true),
                ("demonstrated.collisions", true),
                ("left.collisions", true),
                ("demonstrated.baselines_not_worse", true),
                // A baseline as cheap as the judged method counts against it.
                ("left.baselines_not_worse", false)
            ])
        );
    }

    #[test]
    fn baselines_are_compared_by_the_cost_the_judged_method_minimises() {
        let c = Checks {
            metric_beats_baselines: Some(true),
            ..Checks::default()
        };
        let mut s = summary(Task::WithObstacles);
        // By the paper's H the joints baseline ties at "left"; with the weights transferred to
        // the context (what the judged method minimised there) it costs more.
        for (e, moved) in s.contexts.iter_mut().zip([1.0, 2.0, 3.0, 7.0]) {
            e.mean_cost_transferred = Some(moved);
        }
        assert_eq!(
            verdicts(&c, &s),
            named(&[
                ("demonstrated.baselines_not_worse", true),
                ("left.baselines_not_worse", true)
            ])
        );
        s.contexts[3].mean_cost_transferred = Some(2.5);
        assert_eq!(
            verdicts(&c, &s)[1],
            ("left.baselines_not_worse".to_string(), false)
        );
    }

    #[test]
    fn the_map_checks_read_its_summary() {
        let c = Checks {
            map_worst_final_error_m: Some(0.04),
            map_no_collision: Some(true),
            map_solved_rate: Some(0.9),
            map_physics_rate: Some(0.7),
            ..Checks::default()
        };
        let checks = evaluate(&c, &summary(Task::WithObstacles));
        // No reachable cell: nothing to solve, the rate is 1.
        assert_eq!(checks[2].value, json!(1.0));
        assert_eq!(
            verdicts(&c, &summary(Task::WithObstacles)),
            named(&[
                ("costmap.worst_final_error_m", false),
                ("costmap.avoid_collisions", false),
                ("costmap.avoid_solved_rate", true),
                ("costmap.avoid_physics_rate", true)
            ])
        );
    }
}
