use imitate::scenario::Scenario;
use imitate::teach::Teacher;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let s = Scenario::from_file(std::path::Path::new(&path)).unwrap();
    let t = Teacher::new(&s).unwrap();
    let t0 = std::time::Instant::now();
    match t.demonstrate_all() {
        Ok(demos) => {
            println!("{} demos in {:?}", demos.len(), t0.elapsed());
            for d in &demos { println!("{}", serde_json::to_string(&d.summary).unwrap()); }
        }
        Err(e) => println!("error: {e}"),
    }
}
