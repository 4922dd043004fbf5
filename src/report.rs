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
