use super::RecordError;
use super::artifacts::write_file;
use crate::data::{Modality, write_sequence};
use crate::teach::{DemoSummary, Demonstration};
use std::path::Path;

/// Writes the demonstrations into `dir` (replacing it whole):
/// - `theta_<i>.csv` (`t` and the arm's joints by their URDF names) and `x_<i>.csv` (`t,x1,x2,x3`), time normalised to
///   [0, 1], at the sensors' own samples or interpolated to `samples` rows: the `imitate learn` input;
/// - `raw/theta_<i>.csv` and `raw/x_<i>.csv`: the sensor-rate recordings, t in seconds;
/// - `summary.json`: one [`DemoSummary`] per demonstration.
pub fn write_demos(
    dir: &Path,
    demos: &[Demonstration],
    samples: Option<usize>,
) -> anyhow::Result<()> {
    crate::atomic::write_dir(dir, |tmp| -> anyhow::Result<()> {
        Ok(write_demos_into(tmp, demos, samples)?)
    })
}

/// [`write_demos`] into an existing (temporary) folder.
pub fn write_demos_into(
    tmp: &Path,
    demos: &[Demonstration],
    samples: Option<usize>,
) -> Result<(), RecordError> {
    let raw = tmp.join("raw");
    std::fs::create_dir_all(&raw).map_err(|source| RecordError::Io { path: raw, source })?;
    for d in demos {
        let i = d.index;
        for m in Modality::ALL {
            let columns = d.columns(m);
            write_sequence(
                &tmp.join(format!("{m}_{i}.csv")),
                &columns,
                &d.normalized(m, samples),
            )?;
            write_sequence(
                &tmp.join(format!("raw/{m}_{i}.csv")),
                &columns,
                d.signals(m),
            )?;
        }
    }
    let summaries: Vec<&DemoSummary> = demos.iter().map(|d| &d.summary).collect();
    write_file(
        &tmp.join("summary.json"),
        serde_json::to_string_pretty(&summaries)? + "\n",
    )
}
