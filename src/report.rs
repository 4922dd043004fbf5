//! How an error is told to a person: the CLI's `imitate: <line>` and the Python package's
//! exception messages are the same line.

/// The error and its causes on one line, each cause once: many of the library's errors already
/// say their source in their own message (`cannot write results: <why>`), and a cause whose
/// text the line already holds is not repeated.
pub fn error_line(e: &(dyn std::error::Error + 'static)) -> String {
    let mut line = e.to_string();
    let mut source = e.source();
    while let Some(cause) = source {
        let text = cause.to_string();
        if !line.contains(&text) {
            line.push_str(": ");
            line.push_str(&text);
        }
        source = cause.source();
    }
    line
}

/// Numbers as a person writes them in a TOML file: `[55, -25, 0.5]` (no Rust `Debug` forms).
pub fn numbers(values: &[f64]) -> String {
    let parts: Vec<String> = values.iter().map(|v| v.to_string()).collect();
    format!("[{}]", parts.join(", "))
}

/// A value as a file would write it, for an error message: `None` is "not given", strings are
/// quoted, arrays are bracketed (JSON's forms, which TOML shares), never Rust's `Some(...)`.
pub fn shown<T: serde::Serialize>(value: &T) -> String {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::Null) => "not given".into(),
        Ok(v) => v.to_string().replace(',', ", "),
        Err(_) => "a value that cannot be shown".into(),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn numbers_read_as_written() {
        assert_eq!(super::numbers(&[55.0, -25.0, 0.5]), "[55, -25, 0.5]");
        assert_eq!(super::numbers(&[]), "[]");
    }
}
