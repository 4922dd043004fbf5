use super::{DataError, Dataset, Sequence};
use std::path::{Path, PathBuf};

/// Reads one demonstration file: its header (with `t`) and its sequence.
///
/// Checks, each with the file and line in the error: a header starting with `t` and at least one
/// signal, no repeated column, every row as long as the header, every value a finite number,
/// at least 2 rows, time strictly increasing.
pub fn read_sequence(path: &Path) -> Result<(Vec<String>, Sequence), DataError> {
    let text = std::fs::read_to_string(path).map_err(|source| DataError::Io {
        path: path.into(),
        source,
    })?;
    parse_sequence(path, &text)
}

fn parse_sequence(path: &Path, text: &str) -> Result<(Vec<String>, Sequence), DataError> {
    let p = || PathBuf::from(path);
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let csv_err = |e: csv::Error| DataError::Csv {
        path: p(),
        line: e.position().map_or(1, |pos| pos.line()),
        message: e.to_string(),
    };
    let header: Vec<String> = reader
        .headers()
        .map_err(csv_err)?
        .iter()
        .map(str::to_owned)
        .collect();
    check_header(path, &header)?;
    let dim = header.len() - 1;
    let mut times = Vec::new();
    let mut values = Vec::new();
    for record in reader.records() {
        let record = record.map_err(csv_err)?;
        let line = record.position().map_or(0, |pos| pos.line());
        if record.len() != header.len() {
            return Err(DataError::RowLength {
                path: p(),
                line,
                found: record.len(),
                expected: header.len(),
            });
        }
        for (field, column) in record.iter().zip(&header) {
            let value = field
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| DataError::BadValue {
                    path: p(),
                    line,
                    column: column.clone(),
                    value: field.to_owned(),
                })?;
            if column == "t" {
                if let Some(&previous) = times.last()
                    && value <= previous
                {
                    return Err(DataError::TimeNotIncreasing {
                        path: p(),
                        line,
                        t: value,
                        previous,
                    });
                }
                times.push(value);
            } else {
                values.push(value);
            }
        }
    }
    if times.len() < 2 {
        return Err(DataError::TooFewRows {
            path: p(),
            rows: times.len(),
        });
    }
    let name = path.display().to_string();
    Ok((header, Sequence::new(name, times, values, dim)))
}

/// A demonstration's header: `t` first, at least one signal, no column twice.
fn check_header(path: &Path, header: &[String]) -> Result<(), DataError> {
    let p = || PathBuf::from(path);
    match header.first() {
        Some(first) if first == "t" => {}
        first => {
            return Err(DataError::NoTimeColumn {
                path: p(),
                found: first.cloned().unwrap_or_default(),
            });
        }
    }
    if header.len() < 2 {
        return Err(DataError::NoSignals { path: p() });
    }
    for (i, name) in header.iter().enumerate() {
        if header[..i].contains(name) {
            return Err(DataError::DuplicateColumn {
                path: p(),
                column: name.clone(),
            });
        }
    }
    Ok(())
}

/// Reads demonstrations that must share one header; with `normalize_time` each file's `t` is
/// mapped linearly onto [0, 1].
pub fn read_dataset(paths: &[PathBuf], normalize_time: bool) -> Result<Dataset, DataError> {
    let first = paths.first().ok_or(DataError::Empty)?;
    let mut header: Option<Vec<String>> = None;
    let mut sequences = Vec::with_capacity(paths.len());
    for path in paths {
        let (h, seq) = read_sequence(path)?;
        match &header {
            None => header = Some(h),
            Some(expected) if *expected != h => {
                return Err(DataError::HeaderMismatch {
                    path: path.clone(),
                    found: h,
                    expected: expected.clone(),
                    first: first.clone(),
                });
            }
            Some(_) => {}
        }
        sequences.push(if normalize_time {
            seq.normalized_time()
        } else {
            seq
        });
    }
    let columns = header.expect("at least one file was read")[1..].to_vec();
    Ok(Dataset { columns, sequences })
}

/// Reads the `t` column of a CSV file (other columns are ignored), e.g. for `regress --times`.
pub fn read_times(path: &Path) -> Result<Vec<f64>, DataError> {
    let text = std::fs::read_to_string(path).map_err(|source| DataError::Io {
        path: path.into(),
        source,
    })?;
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let csv_err = |e: csv::Error| DataError::Csv {
        path: path.into(),
        line: e.position().map_or(1, |pos| pos.line()),
        message: e.to_string(),
    };
    let header = reader.headers().map_err(csv_err)?.clone();
    let column = header
        .iter()
        .position(|h| h == "t")
        .ok_or_else(|| DataError::NoTimeColumn {
            path: path.into(),
            found: header.iter().collect::<Vec<_>>().join(","),
        })?;
    let mut times = Vec::new();
    for record in reader.records() {
        let record = record.map_err(csv_err)?;
        let line = record.position().map_or(0, |pos| pos.line());
        let field = record.get(column).unwrap_or("");
        let t = field
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| DataError::BadValue {
                path: path.into(),
                line,
                column: "t".into(),
                value: field.into(),
            })?;
        times.push(t);
    }
    if times.is_empty() {
        return Err(DataError::TooFewRows {
            path: path.into(),
            rows: 0,
        });
    }
    Ok(times)
}

/// A sequence as CSV text with header `t,<columns>`, every number in Rust's shortest
/// round-trip form.
pub fn sequence_to_csv(columns: &[String], seq: &Sequence) -> String {
    let mut out = String::from("t");
    for c in columns {
        out.push(',');
        out.push_str(c);
    }
    out.push('\n');
    for (n, t) in seq.times.iter().enumerate() {
        out.push_str(&t.to_string());
        for v in seq.row(n) {
            out.push(',');
            out.push_str(&v.to_string());
        }
        out.push('\n');
    }
    out
}

/// Writes a sequence to `path` atomically (temporary file, then rename).
pub fn write_sequence(path: &Path, columns: &[String], seq: &Sequence) -> Result<(), DataError> {
    crate::atomic::write_atomic(path, sequence_to_csv(columns, seq).as_bytes()).map_err(|source| {
        DataError::Write {
            path: path.into(),
            source,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<(Vec<String>, Sequence), DataError> {
        parse_sequence(Path::new("demo.csv"), text)
    }

    #[test]
    fn reads_a_good_file() {
        let (h, s) = parse("t,a,b\n0,1,2\n0.5,3,4\n").unwrap();
        assert_eq!(h, ["t", "a", "b"]);
        assert_eq!(s.times, [0.0, 0.5]);
        assert_eq!(s.values, [1.0, 2.0, 3.0, 4.0]);
    }

    #[test]
    fn round_trips_through_text() {
        let (h, s) = parse("t,a\n0,0.1\n1,0.30000000000000004\n").unwrap();
        let again = parse(&sequence_to_csv(&h[1..], &s)).unwrap().1;
        assert_eq!(again, s);
    }

    #[test]
    fn rejects_nan_with_line_and_column() {
        let e = parse("t,a\n0,1\n1,NaN\n").unwrap_err().to_string();
        assert!(
            e.contains("line 3") && e.contains("`a`") && e.contains("NaN"),
            "{e}"
        );
    }

    #[test]
    fn rejects_infinity_and_text() {
        assert!(matches!(
            parse("t,a\n0,inf\n1,2\n"),
            Err(DataError::BadValue { .. })
        ));
        assert!(matches!(
            parse("t,a\n0,abc\n1,2\n"),
            Err(DataError::BadValue { .. })
        ));
    }

    #[test]
    fn rejects_a_single_row() {
        assert!(matches!(
            parse("t,a\n0,1\n"),
            Err(DataError::TooFewRows { rows: 1, .. })
        ));
    }

    #[test]
    fn rejects_time_going_back() {
        let e = parse("t,a\n0,1\n1,2\n1,3\n").unwrap_err();
        assert!(
            matches!(e, DataError::TimeNotIncreasing { line: 4, .. }),
            "{e}"
        );
    }

    #[test]
    fn rejects_missing_time_column_and_short_rows() {
        assert!(matches!(
            parse("a,t\n0,1\n1,2\n"),
            Err(DataError::NoTimeColumn { .. })
        ));
        assert!(matches!(
            parse("t,a\n0,1\n1\n"),
            Err(DataError::RowLength { line: 3, .. })
        ));
        assert!(matches!(
            parse("t\n0\n1\n"),
            Err(DataError::NoSignals { .. })
        ));
    }
}
