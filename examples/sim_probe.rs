use imitate::robot::Robot;
use imitate::scenario::{Scene, Task};
use imitate::sim::{SceneLayout, World, WorldParams};
use std::path::Path;
fn main() {
    let path = Path::new("robots/hoap2.urdf");
    let robot = Robot::from_file(path).unwrap();
    let mut layout = SceneLayout::demonstrated(Task::Chess, &Scene::default());
    if std::env::var_os("LOWTABLE").is_some() {
        layout.table_height_m = 0.1;
    }
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let start = [args[0], args[1], args[2], args[3]];
    let target = [args[4], args[5], args[6], args[7]];
    let mut w = World::new(path, &robot, &layout, start, WorldParams::default()).unwrap();
    for i in 0..3000 {
        let s = (i as f64 / 1500.0).min(1.0);
        let q: Vec<f64> = (0..4)
            .map(|k| start[k] + (target[k] - start[k]) * s)
            .collect();
        w.command_arm([q[0], q[1], q[2], q[3]], [0.0; 4]);
        let c = w.step();
        if i % 500 == 499 {
            println!(
                "t={:.1} q={:?} cmd={:?} contacts={:?} hand={:?}",
                w.time_s(),
                w.arm_positions(),
                q,
                c,
                w.hand_point()
            );
        }
    }
}
