//! The Rerun recording and the PNG figures of `imitate run`: the documented entity paths are in
//! the `.rrd` (read back with rerun's own decoder) with the expected number of time points, and
//! the figures are valid PNGs of the stated size.

mod common;
use common::*;
use std::path::Path;

fn run_small(name: &str) -> Scratch {
    let dir = scratch(&format!("rec-{name}"));
    let out = run_scenario(name, &dir, "2", "5");
    // 1: a check failed, which a recording shows as well as a pass.
    let code = out.status.code();
    assert!(
        code == Some(0) || code == Some(1),
        "{}\n{}",
        stdout(&out),
        stderr(&out)
    );
    dir
}

/// Width and height from a PNG's IHDR chunk, after checking the signature.
fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(
        &b[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    assert_eq!(&b[12..16], b"IHDR");
    (
        u32::from_be_bytes(b[16..20].try_into().unwrap()),
        u32::from_be_bytes(b[20..24].try_into().unwrap()),
    )
}

#[test]
fn figures_are_pngs_of_the_stated_size() {
    let dir = run_small("sugar");
    for f in [
        "fig_demos_theta.png",
        "fig_demos_x.png",
        "fig_costmap.png",
        "fig_costmap_avoid.png",
        "fig_bic.png",
    ] {
        assert_eq!(png_size(&dir.join(f)), imitate::record::FIGURE_SIZE, "{f}");
        assert!(
            std::fs::metadata(dir.join(f)).unwrap().len() > 20_000,
            "{f} looks empty"
        );
    }
}

/// Rows per entity path in the recording: (static rows, rows per timeline).
#[cfg(feature = "rerun")]
fn entity_rows(
    rrd: &Path,
) -> std::collections::BTreeMap<String, (usize, std::collections::BTreeMap<String, usize>)> {
    use rerun::external::re_log_encoding::DecoderApp;
    use rerun::external::re_log_types::LogMsg;
    use std::collections::BTreeMap;
    let file = std::io::BufReader::new(std::fs::File::open(rrd).unwrap());
    let mut out: BTreeMap<String, (usize, BTreeMap<String, usize>)> = BTreeMap::new();
    for msg in DecoderApp::decode_lazy(file) {
        if let LogMsg::ArrowMsg(_, arrow) = msg.expect("a valid rrd message") {
            let chunk = rerun::log::Chunk::from_arrow_msg(&arrow).expect("a valid chunk");
            let e = out.entry(chunk.entity_path().to_string()).or_default();
            if chunk.is_static() {
                e.0 += chunk.num_rows();
            }
            for name in chunk.timelines().keys() {
                *e.1.entry(name.to_string()).or_default() += chunk.num_rows();
            }
        }
    }
    out
}

#[cfg(feature = "rerun")]
#[test]
fn recording_holds_the_documented_entities() {
    let dir = run_small("chess");
    let rows = entity_rows(&dir.join("recording.rrd"));
    let has = |p: &str| rows.contains_key(p) || rows.contains_key(&format!("/{p}"));
    let get = |p: &str| {
        rows.get(p)
            .or_else(|| rows.get(&format!("/{p}")))
            .cloned()
            .unwrap_or_default()
    };
    for p in [
        "world/table",
        "world/board",
        "world/robot/torso",
        "world/robot/head_link",
        "demos/1/hand",
        "demos/1/hand_rel",
        "model/x/states/0",
        "model/theta/states/0",
        "model/x/desired",
        "model/x/weights",
        "reproductions/demonstrated/hand",
        "reproductions/demonstrated/desired",
        "reproductions/demonstrated/desired_joints",
        "reproductions/left/collisions",
        "reproductions/farther/physics/hand",
        "reproductions/farther/physics/objects/queen/shape",
        "costmap/grid",
        "costmap/image",
        "costmap/contexts",
    ] {
        assert!(
            has(p),
            "{p} missing; have {:?}",
            rows.keys().take(40).collect::<Vec<_>>()
        );
    }
    // One arm pose and one joint-angle scalar per vision sample of each demonstration.
    let samples = std::fs::read_to_string(dir.join("demos/raw/x_1.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert_eq!(
        get("demos/1/arm/rarm_forearm").1.get("sim_time").copied(),
        Some(samples)
    );
    assert_eq!(
        get("demos/1/theta/rarm_joint_2").1.get("sim_time").copied(),
        Some(samples)
    );
    assert_eq!(
        get("demos/1/objects/queen").1.get("sim_time").copied(),
        Some(samples)
    );
    // Each physics replay at 15 Hz over its duration and the 0.1 s of settling after it.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let duration = summary["contexts"][0]["physics"]["duration_s"]
        .as_f64()
        .unwrap();
    let frames = ((duration + 0.1) * 15.0).floor() as usize + 1;
    for p in [
        "reproductions/right/physics/arm/rarm_hand",
        "reproductions/right/physics/objects/queen",
        "reproductions/right/physics/objects/bishop",
    ] {
        let n = get(p).1.get("sim_time").copied().unwrap_or(0);
        assert!(
            n.abs_diff(frames) <= 1,
            "{p}: {n} frames, expected {frames}"
        );
    }
    // H(t) of each named context's reproduction on the `step` timeline: 100 steps.
    for c in ["demonstrated", "farther", "left", "right"] {
        assert_eq!(
            get(&format!("reproductions/{c}/cost"))
                .1
                .get("step")
                .copied(),
            Some(100),
            "{c}"
        );
    }
}
