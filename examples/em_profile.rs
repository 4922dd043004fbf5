use imitate::data::read_dataset;
use imitate::learn::{Gmm, GmmParams, Points};
fn main() {
    let paths: Vec<std::path::PathBuf> = std::env::args().skip(1).map(Into::into).collect();
    let data = read_dataset(&paths, false).unwrap();
    let pts = Points::new(
        data.sequences
            .iter()
            .flat_map(|s| s.values.iter().copied())
            .collect(),
        data.dim(),
    );
    let var = pts.variance();
    let reg = 1e-4 * var.iter().sum::<f64>() / var.len() as f64;
    let mut total_it = 0;
    let t0 = std::time::Instant::now();
    for k in 1..=15 {
        for r in 0..5 {
            let f = Gmm::fit_once(
                &pts,
                &GmmParams {
                    states: k,
                    regularization: reg,
                    ..Default::default()
                },
                r,
            );
            total_it += f.iterations;
            if r == 0 {
                println!(
                    "K={k} it={} conv={} ll={}",
                    f.iterations, f.converged, f.log_likelihood
                );
            }
        }
    }
    println!("total iterations {total_it} in {:?}", t0.elapsed());
}
