//! `imitate check SCENARIO`: reads a scenario and its tasks, loads the robot, and checks every
//! name the task refers to and that its points are within the arm's reach, without running
//! anything; prints what it found.

use clap::Args;
use imitate::reproduce::map_ranges;
use imitate::robot::Arm;
use imitate::scenario::Scenario;
use imitate::scene::SceneLayout;
use imitate::task::{Role, ShapeKind, Task, Vary, reach_report};
use imitate::teach::{Teacher, check_layouts, map_reach};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// `imitate check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The scenario TOML.
    scenario: PathBuf,
}

/// Checks the scenario; exit 0 when it can run, 2 (an error naming the file, line and field)
/// when not.
pub fn check(a: CheckArgs) -> anyhow::Result<ExitCode> {
    let scenario = Scenario::from_file(&a.scenario)?;
    let arm = scenario.arm()?;
    let (robot, chain) = (&arm.robot, &arm.chain);
    let mut out = String::new();
    let task = scenario.task();
    let layout = SceneLayout::demonstrated(task.clone());
    let report = reach_report(&task, &arm, &layout)?;
    let other = scenario.other_task();
    let other_layout = SceneLayout::demonstrated(other.clone());
    reach_report(&other, &arm, &other_layout)?;
    // The script tried by inverse kinematics in every layout the run will use.
    let teacher = Teacher::new(&scenario)?;
    check_layouts(&teacher, &scenario)?;
    let mut other_scenario = scenario.other_task_scenario();
    other_scenario.contexts.clear();
    let other_teacher = Teacher::new(&other_scenario)?;
    check_layouts(&other_teacher, &other_scenario)?;
    let w = &mut out;
    writeln!(w, "{}: ok", a.scenario.display())?;
    writeln!(
        w,
        "  robot    {} ({}), arm of {} joints: {}",
        robot.name,
        scenario.robot_path().display(),
        chain.dofs(),
        chain.names().join(", ")
    )?;
    let placed = &scenario.placement;
    if !placed.is_identity() {
        writeln!(
            w,
            "  placed   the task frame's origin at {} m in the world, every length of the task x {}",
            imitate::report::numbers(&placed.at_m),
            placed.scale
        )?;
    }
    let postures = teacher.postures();
    let degrees = |q: &[f64]| {
        let rounded: Vec<f64> = q.iter().map(|v| (v * 10.0).round() / 10.0).collect();
        imitate::report::numbers(&rounded)
    };
    writeln!(
        w,
        "  teacher  ready {} deg, rest {} deg ({})",
        degrees(&postures.ready_deg),
        degrees(&postures.rest_deg),
        if arm.postures.is_some() {
            "the robot file's"
        } else {
            "found by inverse kinematics from the task"
        }
    )?;
    describe_task(w, &task, &layout, &arm, scenario.context_spread())?;
    writeln!(
        w,
        "  reach    {} (the arm reaches {:.3} m from its first joint)",
        report
            .points
            .iter()
            .map(|(what, d)| format!("{what} {d:.3} m"))
            .collect::<Vec<_>>()
            .join(", "),
        report.reach_m
    )?;
    let ctx = &task.def.context;
    writeln!(
        w,
        "  contexts demonstrated{}",
        scenario
            .contexts
            .iter()
            .map(|c| {
                let [a, b] = c.coords();
                format!(", {} ({} = [{a:.4}, {b:.4}])", c.name, ctx.name)
            })
            .collect::<String>()
    )?;
    let [r1, r2] = map_ranges(robot, &layout);
    let n = scenario.costmap.cells;
    let map = map_reach(
        &teacher,
        [r1, r2],
        n,
        scenario.demonstrations.success_error_m,
    );
    writeln!(
        w,
        "  cost map {n} x {n} over {} [{:.4}, {:.4}] x {} [{:.4}, {:.4}]",
        ctx.columns[0], r1[0], r1[1], ctx.columns[1], r2[0], r2[1],
    )?;
    if map.out_of_reach > 0 {
        let warning = format!(
            "imitate: warning: {} of the cost map's {} cells ({:.0} %) put the task out of the arm's reach inside its joint limits; summary.json gives the map's solved rates over all cells (`solved_rate_all`, these counted as unsolved) and over the reachable ones (`solved_rate_reachable`; `checks.map_solved_rate` judges the collision-aware one)\n",
            map.out_of_reach,
            map.cells,
            100.0 * map.share_out_of_reach()
        );
        eprint!("{warning}");
    }
    writeln!(
        w,
        "  other    {} ({}): recognition must reject its demonstration",
        other.name(),
        other.def.source.display()
    )?;
    super::emit(&out)?;
    Ok(ExitCode::SUCCESS)
}

/// The task's objects, goal, context and script, a line each.
fn describe_task(
    w: &mut String,
    task: &Task,
    layout: &SceneLayout,
    arm: &Arm,
    spread: f64,
) -> std::fmt::Result {
    let def = &task.def;
    writeln!(
        w,
        "  task     {} ({}): {}",
        def.name,
        def.source.display(),
        def.description
    )?;
    for (i, o) in def.objects.iter().enumerate() {
        let shape = match o.shape {
            Some(ShapeKind::Box) => {
                let s = o.size.unwrap_or_default();
                format!("box {} x {} x {} mm", mm(s[0]), mm(s[1]), mm(s[2]))
            }
            Some(ShapeKind::Cylinder) => format!(
                "cylinder r {} h {} mm",
                mm(o.radius.unwrap_or(0.0)),
                mm(o.height.unwrap_or(0.0))
            ),
            Some(ShapeKind::Sphere) => format!("sphere r {} mm", mm(o.radius.unwrap_or(0.0))),
            None => format!("on link {}", o.link.as_deref().unwrap_or("?")),
        };
        let at = if o.role == Role::Marker {
            String::new()
        } else {
            let c = layout.object_center(i);
            let on = o.on.as_ref().map_or(String::new(), |s| format!(" on {s}"));
            format!(" at [{:.3}, {:.3}, {:.3}] m{on}", c.x, c.y, c.z)
        };
        writeln!(
            w,
            "  object   {} ({}): {shape}{at}",
            o.name,
            format!("{:?}", o.role).to_lowercase()
        )?;
    }
    let g = layout.goal_marker(arm);
    let goal = match (&def.goal.on, &def.goal.marker) {
        (Some(on), _) => format!("on {on}"),
        (_, Some(m)) => format!("marker {m}"),
        _ => String::new(),
    };
    writeln!(
        w,
        "  goal     {goal}, at [{:.3}, {:.3}, {:.3}] m in the demonstrated layout",
        g.x, g.y, g.z
    )?;
    let c = &def.context;
    let what = match c.vary {
        Vary::Goal => "the goal's [x, y] on its support".to_string(),
        Vary::Joints => format!("the joints {} and {}", c.joints[0], c.joints[1]),
    };
    writeln!(
        w,
        "  context  `{}` varies {what}; the demonstrations spread it by {spread}{}",
        c.name,
        if spread == c.spread {
            String::new()
        } else {
            format!(" (the scenario's; the task's is {})", c.spread)
        }
    )?;
    let total: f64 = def.phases.iter().map(|p| p.duration_s).sum();
    writeln!(
        w,
        "  script   {} phases, {:.2} s nominal: {}",
        def.phases.len(),
        total,
        def.phases
            .iter()
            .map(|p| p.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// A length in mm, without trailing zeros.
fn mm(v: f64) -> String {
    let s = format!("{:.1}", v * 1000.0);
    s.trim_end_matches(".0").to_string()
}
