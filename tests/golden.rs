//! Golden copies: every output of both shipped scenarios (`imitate run`, default settings) and of
//! the `imitate learn / recognize / regress` example of docs/usage.md, compared with the copies under
//! tests/golden/ made by commit 0e57aff (before the stage-types redesign, issue 13) and
//! re-blessed only by commits that change an output on purpose (`git log tests/golden` says
//! which and why).
//!
//! - CSV and JSON files: byte-identical, except the values of the `timings` object in
//!   `summary.json` and its `costmap.seconds` (wall-clock seconds), compared as present, not by
//!   value.
//! - PNG figures: byte-identical (so pixel-identical), by SHA-256 (tests/golden/digests.txt).
//! - The Rerun recording: per entity path, the SHA-256 of its rows (every component's data and
//!   the `step` and `sim_time` times; the log time and log tick, which are time stamps, aside),
//!   independent of how the SDK batched rows into chunks (tests/golden/recording_*.txt); the
//!   blueprint (views and containers) likewise, without its random ids.
//!
//! To remake the copies with another binary (only when an output is meant to change, and say so
//! in the commit): `IMITATE_GOLDEN_BIN=path/to/imitate IMITATE_BLESS=1 cargo test --release
//! --test golden`.

mod common;
use common::*;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const GOLDEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden");

/// The binary under test: `IMITATE_GOLDEN_BIN` (to bless with another build) or this crate's.
fn binary() -> PathBuf {
    std::env::var_os("IMITATE_GOLDEN_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_imitate")))
}

fn bless() -> bool {
    std::env::var_os("IMITATE_BLESS").is_some()
}

/// Runs the binary in `cwd` with `args`; panics with its output unless the exit code is one of
/// `codes`.
fn run_in(cwd: &Path, args: &[&str], codes: &[i32]) -> Output {
    let out = Command::new(binary())
        .current_dir(cwd)
        .args(args)
        .output()
        .expect("the binary runs");
    assert!(
        out.status.code().is_some_and(|c| codes.contains(&c)),
        "{args:?}: {:?}\n{}\n{}",
        out.status,
        stdout(&out),
        stderr(&out)
    );
    out
}

/// Every file under `dir`, as paths relative to it with `/` separators, sorted.
fn files_under(dir: &Path) -> Vec<String> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<String>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).unwrap();
                out.push(rel.to_string_lossy().replace('\\', "/"));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// `summary.json` with each value of its `timings` object and `costmap.seconds` replaced by 0
/// (they are wall-clock seconds); every other byte kept.
fn without_timings(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut inside = false;
    for line in text.split_inclusive('\n') {
        if inside && line.trim_start().starts_with('}') {
            inside = false;
        }
        if inside || line.trim_start().starts_with("\"seconds\": ") {
            let (key, rest) = line.split_once(": ").expect("a timings entry");
            let comma = if rest.trim_end().ends_with(',') {
                ","
            } else {
                ""
            };
            out.push_str(&format!("{key}: 0{comma}\n"));
        } else {
            out.push_str(line);
        }
        if line.trim_end().ends_with("\"timings\": {") {
            inside = true;
        }
    }
    out
}

fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// `text` with every UUID (8-4-4-4-12 hex digits) replaced by `<id>`: the blueprint's views and
/// containers get new random ids in every run.
#[cfg(feature = "rerun")]
fn without_uuids(text: &str) -> String {
    const SHAPE: [usize; 5] = [8, 4, 4, 4, 12];
    let is_uuid = |s: &[u8]| {
        let mut at = 0;
        for (i, n) in SHAPE.iter().enumerate() {
            if i > 0 {
                if s.get(at) != Some(&b'-') {
                    return false;
                }
                at += 1;
            }
            for _ in 0..*n {
                if !s.get(at).is_some_and(u8::is_ascii_hexdigit) {
                    return false;
                }
                at += 1;
            }
        }
        true
    };
    let bytes = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < bytes.len() {
        if is_uuid(&bytes[i..]) {
            out.push_str("<id>");
            i += 36;
        } else {
            let c = text[i..].chars().next().unwrap();
            out.push(c);
            i += c.len_utf8();
        }
    }
    out
}

/// Per entity path: the number of rows and the SHA-256 of the sorted rows, each row written as
/// its user timelines' times and its components' data (arrow's debug form). The log time, the
/// log tick and the recording's start time are time stamps and left out; in the blueprint store
/// the random ids of views and containers read `<id>` (so views of one kind share an entry) and
/// the root container's id is left out.
#[cfg(feature = "rerun")]
fn recording_digest(rrd: &Path) -> String {
    use rerun::external::arrow::array::Array as _;
    use rerun::external::re_log_encoding::DecoderApp;
    use rerun::external::re_log_types::{LogMsg, StoreKind};
    use std::collections::BTreeMap;
    let file = std::io::BufReader::new(std::fs::File::open(rrd).unwrap());
    let mut rows: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for msg in DecoderApp::decode_lazy(file) {
        let LogMsg::ArrowMsg(store, arrow) = msg.expect("a valid rrd message") else {
            continue;
        };
        let blueprint = store.kind() == StoreKind::Blueprint;
        let chunk = rerun::log::Chunk::from_arrow_msg(&arrow).expect("a valid chunk");
        let mut timelines: Vec<(String, &[i64])> = chunk
            .timelines()
            .iter()
            .filter(|(name, _)| !matches!(name.as_str(), "log_time" | "log_tick"))
            .map(|(name, col)| (name.to_string(), col.times_raw()))
            .collect();
        timelines.sort_by(|a, b| a.0.cmp(&b.0));
        let mut components: Vec<_> = chunk
            .components()
            .values()
            .map(|c| (c.descriptor.to_string(), &c.list_array))
            .filter(|(name, _)| {
                !matches!(
                    name.as_str(),
                    "RecordingInfo:start_time" | "ViewportBlueprint:root_container"
                )
            })
            .collect();
        components.sort_by(|a, b| a.0.cmp(&b.0));
        let path = chunk.entity_path().to_string();
        let key = if blueprint {
            format!("blueprint {}", without_uuids(&path))
        } else {
            path
        };
        let entity = rows.entry(key).or_default();
        for i in 0..chunk.num_rows() {
            let mut row = String::new();
            for (name, times) in &timelines {
                row.push_str(&format!("{name}={};", times[i]));
            }
            for (name, list) in &components {
                if list.is_valid(i) {
                    row.push_str(&format!("{name}={:?};", list.value(i)));
                }
            }
            entity.push(if blueprint { without_uuids(&row) } else { row });
        }
    }
    let mut out = String::new();
    for (entity, mut list) in rows {
        list.sort();
        let digest = sha256_hex(list.join("\n").as_bytes());
        out.push_str(&format!("{entity} {} {digest}\n", list.len()));
    }
    out
}

/// Compares (or with `IMITATE_BLESS`, writes) the outputs under `dir`, golden folder `name`.
/// Text files are compared whole; figures and the recording by digest. Returns the lines of
/// tests/golden/digests.txt for this folder.
fn compare_outputs(name: &str, dir: &Path, digests: &mut Vec<String>) {
    let golden = Path::new(GOLDEN).join(name);
    let files = files_under(dir);
    let mut text_files = Vec::new();
    for rel in &files {
        let bytes = std::fs::read(dir.join(rel)).unwrap();
        match rel.rsplit_once('.').map(|(_, e)| e) {
            Some("csv" | "json") => {
                let text = String::from_utf8(bytes).unwrap();
                let text = if rel.ends_with("summary.json") && !rel.contains("demos/") {
                    without_timings(&text)
                } else {
                    text
                };
                text_files.push(rel.clone());
                let g = golden.join(rel);
                if bless() {
                    std::fs::create_dir_all(g.parent().unwrap()).unwrap();
                    std::fs::write(&g, &text).unwrap();
                } else {
                    let want = std::fs::read_to_string(&g)
                        .unwrap_or_else(|e| panic!("{name}/{rel}: no golden copy ({e})"));
                    if want != text {
                        let line = want
                            .lines()
                            .zip(text.lines())
                            .position(|(a, b)| a != b)
                            .map_or(want.lines().count().min(text.lines().count()), |i| i);
                        panic!(
                            "{name}/{rel} differs from its golden copy at line {}:\n want: {}\n  got: {}",
                            line + 1,
                            want.lines().nth(line).unwrap_or("<end>"),
                            text.lines().nth(line).unwrap_or("<end>")
                        );
                    }
                }
            }
            Some("png") => digests.push(format!("{name}/{rel} {}", sha256_hex(&bytes))),
            Some("rrd") => {
                #[cfg(feature = "rerun")]
                {
                    let got = recording_digest(&dir.join(rel));
                    let g = Path::new(GOLDEN).join(format!("recording_{name}.txt"));
                    if bless() {
                        std::fs::write(&g, &got).unwrap();
                    } else {
                        let want = std::fs::read_to_string(&g).unwrap();
                        let differ: Vec<_> = want
                            .lines()
                            .filter(|l| !got.lines().any(|m| m == *l))
                            .chain(got.lines().filter(|l| !want.lines().any(|m| m == *l)))
                            .collect();
                        assert!(
                            differ.is_empty(),
                            "{name}/{rel}: entities whose data differ from the golden copy:\n{}",
                            differ.join("\n")
                        );
                    }
                }
            }
            _ => panic!("{name}/{rel}: an output of an unexpected kind"),
        }
    }
    if !bless() {
        // No golden text file may go missing.
        let want: Vec<String> = files_under(&golden);
        assert_eq!(
            want, text_files,
            "{name}: the set of CSV/JSON outputs changed"
        );
    }
}

/// Compares (or blesses) the digests of one test's figures.
fn compare_digests(file: &str, got: Vec<String>) {
    let g = Path::new(GOLDEN).join(file);
    let got = got.join("\n") + "\n";
    if bless() {
        std::fs::write(&g, &got).unwrap();
    } else {
        let want = std::fs::read_to_string(&g).unwrap();
        for (w, o) in want.lines().zip(got.lines()) {
            assert_eq!(w, o, "a figure differs from its golden copy (SHA-256)");
        }
        assert_eq!(want.lines().count(), got.lines().count(), "figures");
    }
}

fn shipped_scenario(name: &str) {
    let dir = scratch(&format!("golden-{name}"));
    let scenario = scenario(name);
    // Exit code 1: a check failed (issue 9); the outputs are written all the same.
    run_in(
        &dir,
        &["--quiet", "run", scenario.to_str().unwrap(), "--out", name],
        &[0, 1],
    );
    let mut digests = Vec::new();
    compare_outputs(name, &dir.join(name), &mut digests);
    compare_digests(&format!("figures_{name}.txt"), digests);
}

#[test]
fn chess_outputs_equal_their_golden_copies() {
    shipped_scenario("chess");
}

#[test]
fn sugar_outputs_equal_their_golden_copies() {
    shipped_scenario("sugar");
}

/// The example of docs/usage.md: `learn` on the chess run's hand-path demonstrations, then `recognize`
/// and `regress` with the model (their stdout is their output).
#[test]
fn learn_example_outputs_equal_their_golden_copies() {
    let dir = scratch("golden-learn");
    let scenario = scenario("chess");
    run_in(
        &dir,
        &[
            "--quiet",
            "run",
            scenario.to_str().unwrap(),
            "--out",
            "chess",
        ],
        &[0, 1],
    );
    let demos: Vec<String> = (1..=5).map(|i| format!("chess/demos/x_{i}.csv")).collect();
    let out = dir.join("learn");
    std::fs::create_dir_all(&out).unwrap();
    let mut args = vec!["--quiet", "learn"];
    args.extend(demos.iter().map(String::as_str));
    args.extend(["--out", "learn/x.json", "--max-states", "8"]);
    run_in(&dir, &args, &[0]);
    let recognize = run_in(
        &dir,
        &[
            "recognize",
            "--model",
            "learn/x.json",
            "chess/demos/heldout/x_6.csv",
            "chess/demos/other/x_1.csv",
        ],
        &[0],
    );
    std::fs::write(out.join("recognize.csv"), &recognize.stdout).unwrap();
    let regress = run_in(
        &dir,
        &["regress", "--model", "learn/x.json", "--steps", "5"],
        &[0],
    );
    std::fs::write(out.join("regress.csv"), &regress.stdout).unwrap();
    let mut digests = Vec::new();
    compare_outputs("learn", &out, &mut digests);
    assert!(digests.is_empty());
}
