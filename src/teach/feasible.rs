//! What `imitate check` predicts before anything runs: whether the demonstrator's script can
//! take the arm through the task in the demonstrated layout and at every named context (inverse
//! kinematics inside the joint limits, waypoint by waypoint), whether those layouts put objects
//! in each other or off their supports, and what share of the cost map's contexts the script
//! cannot reach.

use super::Teacher;
use crate::scenario::{Scenario, ScenarioError};
use crate::scene::SceneLayout;
use rayon::prelude::*;

/// How much of the cost map's grid the demonstrator's script can reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapReach {
    /// Cells of the grid.
    pub cells: usize,
    /// Of them, those whose layout puts a waypoint of the script out of the arm's reach.
    pub out_of_reach: usize,
}

impl MapReach {
    /// The share of cells out of reach.
    pub fn share_out_of_reach(&self) -> f64 {
        self.out_of_reach as f64 / self.cells.max(1) as f64
    }
}

/// The misses of the script in `layout`, as one phrase: "the end of `push` by 48.0 mm, ...".
fn misses_text(misses: &[(String, f64)]) -> String {
    misses
        .iter()
        .map(|(phase, m)| format!("the end of `{phase}` by {:.1} mm", m * 1000.0))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Checks the demonstrated layout and every named context of `scenario`: no overlapping or
/// unsupported object ([`crate::task::layout_report`]), and every waypoint of the script within
/// the arm's reach inside its joint limits, to the tolerance a demonstration is judged by
/// (`demonstrations.success_error_m`: a demonstrator who cannot bring the hand that near a
/// waypoint cannot demonstrate the task there, and a reproduction has nothing to follow). The
/// error names the task file's goal (the
/// demonstrated layout) or the scenario's `contexts[i]`, with how far each waypoint is missed.
pub fn check_layouts(teacher: &Teacher, scenario: &Scenario) -> Result<(), ScenarioError> {
    let task = teacher.task();
    let demonstrated = teacher.layout();
    let tolerance_m = scenario.demonstrations.success_error_m;
    let misses = teacher.unreachable_waypoints(demonstrated, tolerance_m);
    if !misses.is_empty() {
        let def = &task.def;
        let text = std::fs::read_to_string(&def.source).unwrap_or_default();
        return Err(ScenarioError::OutOfRange {
            path: def.source.clone(),
            line: crate::task::line_in(&text, "goal", None, "at"),
            field: "goal".into(),
            value: def.goal.at.map_or_else(
                || "the demonstrated layout".into(),
                |a| crate::report::numbers(&a),
            ),
            expected: format!(
                "a layout the arm reaches inside its joint limits: its inverse kinematics misses {}, beyond the {:.1} mm a demonstration may miss by (`demonstrations.success_error_m`); move the task nearer the robot (the scenario's [placement]) or shrink it",
                misses_text(&misses),
                tolerance_m * 1000.0
            ),
        });
    }
    let ctx = &task.def.context;
    let text = std::fs::read_to_string(&scenario.source).unwrap_or_default();
    for (i, c) in scenario.contexts.iter().enumerate() {
        let layout = demonstrated.with_context_coords(c.coords());
        crate::task::layout_report(task, &layout, Some(&c.name))?;
        let misses = teacher.unreachable_waypoints(&layout, tolerance_m);
        if !misses.is_empty() {
            return Err(ScenarioError::OutOfRange {
                path: scenario.source.clone(),
                line: crate::task::line_in(&text, "contexts", Some(i), &ctx.name),
                field: format!("contexts[{i}].{}", ctx.name),
                value: crate::report::numbers(&c.coords()),
                expected: format!(
                    "a context the arm reaches inside its joint limits: at `{}` its inverse kinematics misses {}, beyond the {:.1} mm a demonstration may miss by (`demonstrations.success_error_m`); move it nearer the demonstrated one",
                    c.name,
                    misses_text(&misses),
                    tolerance_m * 1000.0
                ),
            });
        }
    }
    Ok(())
}

/// How many of the cost map's `cells` x `cells` contexts (over `ranges`) put a waypoint of the
/// script farther than `tolerance_m` out of the arm's reach, in parallel.
pub fn map_reach(
    teacher: &Teacher,
    ranges: [[f64; 2]; 2],
    cells: usize,
    tolerance_m: f64,
) -> MapReach {
    let demonstrated: &SceneLayout = teacher.layout();
    let at = |r: [f64; 2], k: usize| {
        if cells <= 1 {
            0.5 * (r[0] + r[1])
        } else {
            r[0] + (r[1] - r[0]) * k as f64 / (cells - 1) as f64
        }
    };
    let out_of_reach = (0..cells * cells)
        .into_par_iter()
        .filter(|&n| {
            let layout = demonstrated
                .with_context_coords([at(ranges[0], n / cells), at(ranges[1], n % cells)]);
            !teacher
                .unreachable_waypoints(&layout, tolerance_m)
                .is_empty()
        })
        .count();
    MapReach {
        cells: cells * cells,
        out_of_reach,
    }
}
