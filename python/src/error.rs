//! Errors as Python exceptions: `SemgraspError` (a `ValueError`, so that bad input is caught
//! as such) with the message the CLI prints after `error: ` — the context, then each cause
//! whose text the message does not already hold.

use pyo3::PyErr;
use pyo3::exceptions::PyValueError;

pyo3::create_exception!(
    _native,
    SemgraspError,
    PyValueError,
    "A semgrasp error: bad input (a file, an option, a database) with the CLI's message."
);

/// An error and its causes, `outer: cause: …`, as the CLI writes them.
pub fn chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut out = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !out.contains(&text) {
            out.push_str(": ");
            out.push_str(&text);
        }
        cause = c.source();
    }
    out
}

/// `context: error chain` as a [`SemgraspError`].
pub fn with(context: &str, e: &(dyn std::error::Error + 'static)) -> PyErr {
    let c = chain(e);
    if context.is_empty() {
        SemgraspError::new_err(c)
    } else {
        SemgraspError::new_err(format!("{context}: {c}"))
    }
}

/// An error of its own message.
pub fn msg(text: impl Into<String>) -> PyErr {
    SemgraspError::new_err(text.into())
}
