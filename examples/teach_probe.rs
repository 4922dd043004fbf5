use imitate::scenario::Scenario;
use imitate::teach::Teacher;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let idx: usize = std::env::args().nth(2).map_or(1, |s| s.parse().unwrap());
    let s = Scenario::from_file(std::path::Path::new(&path)).unwrap();
    let t = Teacher::new(&s).unwrap();
    match t.demonstrate(idx) {
        Ok(d) => println!("{}", serde_json::to_string(&d.summary).unwrap()),
        Err(e) => println!("error: {e}"),
    }
}
