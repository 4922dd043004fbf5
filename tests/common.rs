//! Helpers shared by the integration tests: synthetic demonstrations and running the binary.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh, empty folder under the system temp dir for one test, removed when the test is done
/// with it; a failing (panicking) test leaves it in place to be looked at.
pub struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<std::ffi::OsStr> for Scratch {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.0.as_os_str()
    }
}

/// A [`Scratch`] folder named after the test and this process.
pub fn scratch(name: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("imitate-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    Scratch(dir)
}

/// A shipped scenario, `scenarios/<name>.toml`.
pub fn scenario(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios")).join(format!("{name}.toml"))
}

/// The lines that name the chess task, the task it is told apart from and the robot, by
/// absolute paths (for scenario files written to a scratch folder): three lines.
pub fn chess_task_lines() -> String {
    let root = env!("CARGO_MANIFEST_DIR");
    let tasks = format!("{root}/scenarios/tasks");
    format!(
        "task = \"{tasks}/chess.toml\"\nother_task = \"{tasks}/sugar.toml\"\n\
         robot = \"{root}/robots/hoap2_right_arm.toml\"\n"
    )
}

/// A shipped scenario's text with its task and robot paths (relative to scenarios/) made
/// absolute, so that a copy written elsewhere finds them.
pub fn with_absolute_paths(text: &str) -> String {
    let root = env!("CARGO_MANIFEST_DIR");
    text.replace(
        "task = \"tasks/",
        &format!("task = \"{root}/scenarios/tasks/"),
    )
    .replace("robot = \"../robots/", &format!("robot = \"{root}/robots/"))
}

/// `imitate --quiet --threads T run scenarios/<name>.toml --out OUT --cells N`.
pub fn run_scenario(name: &str, out: &Path, threads: &str, cells: &str) -> Output {
    imitate([
        "--quiet",
        "--threads",
        threads,
        "run",
        scenario(name).to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--cells",
        cells,
    ])
}

/// Asserts that each of `files` (relative paths) has the same bytes under `a` and under `b`.
pub fn assert_same_files(a: &Path, b: &Path, files: &[&str]) {
    for f in files {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
}

/// A small deterministic generator (SplitMix64) so tests need no extra dependency.
pub struct Mix(pub u64);
impl Mix {
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Approximately standard normal (sum of 12 uniforms minus 6).
    pub fn normal(&mut self) -> f64 {
        (0..12).map(|_| self.next_f64()).sum::<f64>() - 6.0
    }
}

/// A demonstration of the "reach" process: 4 smooth signals over t in [0, 1], with a
/// per-demonstration amplitude and phase jitter and sensor noise. `kind` 1 is a different process.
pub fn demo(kind: u32, index: u64, rows: usize) -> String {
    let mut rng = Mix(1000 * u64::from(kind) + index);
    let amp = 1.0 + 0.1 * rng.normal();
    let phase = 0.05 * rng.normal();
    let mut out = String::from("t,theta1,theta2,theta3,theta4\n");
    for i in 0..rows {
        let t = i as f64 / (rows - 1) as f64;
        let s = |f: f64, p: f64| amp * (f * std::f64::consts::PI * t + p + phase).sin();
        let v = match kind {
            0 => [
                s(1.0, 0.0),
                0.5 * s(2.0, 0.3) - 0.2,
                t * t + 0.1 * s(1.0, 1.0),
                -0.8 * t + 0.1,
            ],
            _ => [-s(3.0, 0.0), 0.8 * s(0.5, 1.0), 1.0 - t, 0.4 * s(4.0, 0.0)],
        };
        out.push_str(&t.to_string());
        for x in v {
            out.push_str(&format!(",{}", x + 0.01 * rng.normal()));
        }
        out.push('\n');
    }
    out
}

/// Writes `count` demonstrations of `kind` starting at index `first`; returns their paths.
pub fn write_demos(dir: &Path, kind: u32, first: u64, count: u64) -> Vec<PathBuf> {
    (first..first + count)
        .map(|i| {
            let p = dir.join(format!("k{kind}_{i}.csv"));
            std::fs::write(&p, demo(kind, i, 100)).unwrap();
            p
        })
        .collect()
}

/// Runs the `imitate` binary with `args`.
pub fn imitate<I, S>(args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    Command::new(env!("CARGO_BIN_EXE_imitate"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Stdout as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Every file under `dir`, recursively.
pub fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(files_under(&p));
        } else {
            out.push(p);
        }
    }
    out
}
