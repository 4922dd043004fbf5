use crate::data::write_sequence;
use crate::teach::{DemoSummary, Demonstration, HAND_COLUMNS, JOINT_COLUMNS};
use std::path::Path;

/// Writes the demonstrations into `dir` (replacing it whole):
/// - `theta_<i>.csv` (`t,theta1..theta4`) and `x_<i>.csv` (`t,x1,x2,x3`), time normalised to
///   [0, 1], at the sensors' own samples or interpolated to `samples` rows: the `imitate learn` input;
/// - `raw/theta_<i>.csv` and `raw/x_<i>.csv`: the sensor-rate recordings, t in seconds;
/// - `summary.json`: one [`DemoSummary`] per demonstration.
pub fn write_demos(
    dir: &Path,
    demos: &[Demonstration],
    samples: Option<usize>,
) -> anyhow::Result<()> {
    crate::atomic::write_dir(dir, |tmp| write_demos_into(tmp, demos, samples))
}

/// [`write_demos`] into an existing (temporary) folder.
pub fn write_demos_into(
    tmp: &Path,
    demos: &[Demonstration],
    samples: Option<usize>,
) -> anyhow::Result<()> {
    let joints: Vec<String> = JOINT_COLUMNS.iter().map(|s| s.to_string()).collect();
    let hand: Vec<String> = HAND_COLUMNS.iter().map(|s| s.to_string()).collect();
    {
        std::fs::create_dir_all(tmp.join("raw"))?;
        for d in demos {
            let i = d.index;
            write_sequence(
                &tmp.join(format!("theta_{i}.csv")),
                &joints,
                &d.joints_normalized(samples),
            )?;
            write_sequence(
                &tmp.join(format!("x_{i}.csv")),
                &hand,
                &d.hand_normalized(samples),
            )?;
            write_sequence(&tmp.join(format!("raw/theta_{i}.csv")), &joints, &d.joints)?;
            write_sequence(&tmp.join(format!("raw/x_{i}.csv")), &hand, &d.hand)?;
        }
        let summaries: Vec<&DemoSummary> = demos.iter().map(|d| &d.summary).collect();
        std::fs::write(
            tmp.join("summary.json"),
            serde_json::to_string_pretty(&summaries)? + "\n",
        )?;
        Ok(())
    }
}
