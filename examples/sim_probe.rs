use imitate::robot::{Chain, RIGHT_ARM, Robot};
use imitate::scenario::{Scene, Task};
use imitate::sim::{SceneLayout, World, WorldParams};
use std::path::Path;
fn main() {
    let path = Path::new("robots/hoap2.urdf");
    let robot = Robot::from_file(path).unwrap();
    let layout = SceneLayout::demonstrated(Task::Chess, &Scene::default());
    let d = std::f64::consts::PI / 180.0;
    let start = [60.0 * d, -20.0 * d, 0.0, -60.0 * d];
    let t0 = std::time::Instant::now();
    let mut w = World::new(path, &robot, &layout, start, WorldParams::default()).unwrap();
    println!("build {:?}", t0.elapsed());
    let chain = Chain::try_new(&robot, "waist", "rarm_hand_point", &RIGHT_ARM, |_| 0.0).unwrap();
    println!("hand sim {:?} fk {:?}", w.hand_point(), w.base() * nalgebra::Point3::from(chain.position(&start)));
    println!("q {:?}", w.arm_positions());
    let t0 = std::time::Instant::now();
    let mut max_err: f64 = 0.0;
    let mut contacts = 0;
    for i in 0..4000 {
        let t = i as f64 * 0.001;
        let q = [start[0] + 0.3 * (t * 2.0).sin(), start[1] + 0.2 * (t * 1.5).sin(), 0.3 * (t * 1.0).sin(), start[3] + 0.3 * (t * 2.5).sin()];
        let qd = [0.6 * (t * 2.0).cos(), 0.3 * (t * 1.5).cos(), 0.3 * t.cos(), 0.75 * (t * 2.5).cos()];
        w.command_arm(q, qd);
        let c = w.step(); if !c.is_empty() && contacts == 0 { println!("t={t} {:?} hand {:?}", c, w.hand_point()); } contacts += c.len();
        let m = w.arm_positions();
        for k in 0..4 { max_err = max_err.max((m[k] - q[k]).abs()); }
    }
    println!("4000 steps {:?}, max tracking err {:.5} rad, contacts {contacts}", t0.elapsed(), max_err);
    println!("queen {:?}", w.object_pose(imitate::sim::ObjectKind::Queen).unwrap().translation.vector);
    println!("mouth {:?}", w.mouth());
}
