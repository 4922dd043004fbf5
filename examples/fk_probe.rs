use imitate::robot::{Chain, RIGHT_ARM, Robot};
fn main() {
    let robot = Robot::from_file(std::path::Path::new("robots/hoap2.urdf")).unwrap();
    let c = Chain::try_new(&robot, "torso", "rarm_hand_point", &RIGHT_ARM, |_| 0.0).unwrap();
    let q: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse::<f64>().unwrap().to_radians())
        .collect();
    let p = c.position(&q);
    let sh = nalgebra::Vector3::new(-0.034, -0.0995, 0.090);
    let tilt = nalgebra::Vector3::new(-0.026, 0.0, 0.171);
    println!(
        "hand (torso) {:?} from shoulder {:.4} rel tilt {:?}",
        p,
        (p - sh).norm(),
        p - tilt
    );
}
