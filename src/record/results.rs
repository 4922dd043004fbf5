use crate::reproduce::{CostMap, Desired, Reproduction};
use crate::task::Task;
use std::fmt::Write as _;

/// `desired.csv`: `t`, the arm's joints (`joints`, the URDF's names), `x1..x3` (relative to
/// the goal), then the upper triangles (row-major, diagonal included) of W_theta as
/// `wtheta_<i>_<j>` and of W_x as `wx_<i>_<j>`, 1-based.
pub fn desired_csv(d: &Desired, joints: &[String]) -> String {
    let n = joints.len();
    let mut out = format!("t,{},x1,x2,x3", joints.join(","));
    for i in 1..=n {
        for j in i..=n {
            write!(out, ",wtheta_{i}_{j}").expect("string write");
        }
    }
    for i in 1..=3 {
        for j in i..=3 {
            write!(out, ",wx_{i}_{j}").expect("string write");
        }
    }
    out.push('\n');
    for k in 0..d.len() {
        write!(out, "{}", d.times[k]).expect("string write");
        for v in d.theta[k].iter().chain(d.x[k].iter()) {
            write!(out, ",{v}").expect("string write");
        }
        for i in 0..n {
            for j in i..n {
                write!(out, ",{}", d.w_theta[k][(i, j)]).expect("string write");
            }
        }
        for i in 0..3 {
            for j in i..3 {
                write!(out, ",{}", d.w_x[k][(i, j)]).expect("string write");
            }
        }
        out.push('\n');
    }
    out
}

/// `reproductions.csv`: `context,method,t,goal1,goal2,goal3`, the arm's joints (`joints`, the
/// URDF's names), `x1..x3`, `cost`; x relative to the goal, cost H(t) of eq. 2.
pub fn reproductions_csv<R: std::borrow::Borrow<Reproduction>>(
    reps: &[R],
    joints: &[String],
) -> String {
    let mut out = format!(
        "context,method,t,goal1,goal2,goal3,{},x1,x2,x3,cost\n",
        joints.join(",")
    );
    for r in reps.iter().map(R::borrow) {
        for k in 0..r.times.len() {
            write!(
                out,
                "{},{},{},{},{},{}",
                r.context,
                r.method.name(),
                r.times[k],
                r.goal.x,
                r.goal.y,
                r.goal.z
            )
            .expect("string write");
            for v in r.theta[k].iter().chain(r.x[k].iter()) {
                write!(out, ",{v}").expect("string write");
            }
            writeln!(out, ",{}", r.cost[k]).expect("string write");
        }
    }
    out
}

/// `costmap_physics.csv`: the cost map's subsample replayed in physics, one row per cell and
/// method: the task's two context columns (`[context] columns`: `goal1,goal2`, `pan,tilt`), then
/// `method,grasped,object_error_m,obstacles_moved` (`grasped`, `obstacles_moved` 0/1).
pub fn costmap_physics_csv(task: &Task, cells: &[crate::reproduce::ReplayedCell]) -> String {
    let mut out = task.map_columns().join(",");
    out.push_str(",method,grasped,object_error_m,obstacles_moved\n");
    for c in cells {
        writeln!(
            out,
            "{},{},{},{},{},{}",
            c.coords[0],
            c.coords[1],
            c.method.name(),
            u8::from(c.grasped),
            c.object_error_m,
            u8::from(c.obstacles_moved)
        )
        .expect("string write");
    }
    out
}

/// `costmap.csv`: the task's two context columns (`[context] columns`), then
/// `mean_cost,final_error,collisions,saturations,reachable,reach_error` (the metric's
/// reproduction; `reachable` 0/1, the reference's miss in m, `inf` when every posture tried
/// collides), then `avoid_mean_cost,avoid_final_error,avoid_collisions` (the collision-aware
/// reproduction); one row per cell.
pub fn costmap_csv(map: &CostMap) -> String {
    let mut out = map.task.map_columns().join(",");
    out.push_str(",mean_cost,final_error,collisions,saturations,reachable,reach_error");
    out.push_str(",avoid_mean_cost,avoid_final_error,avoid_collisions\n");
    for c in &map.cells {
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{}",
            c.coords[0],
            c.coords[1],
            c.mean_cost,
            c.final_error,
            c.collisions,
            c.saturations,
            u8::from(c.reachable),
            c.reach_error,
            c.avoid.mean_cost,
            c.avoid.final_error,
            c.avoid.collisions
        )
        .expect("string write");
    }
    out
}
