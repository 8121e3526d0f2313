//! `semgrasp._native.analyze_json`: a grasp given as contacts evaluated, as `semgrasp analyze
//! --json` evaluates its file ([`report::analyze`]): the input and the output as JSON text.

use pyo3::prelude::*;
use semgrasp_core::grasp::analysis::report::{self, AnalyzeInput};
use std::path::PathBuf;

/// Evaluates the analyze JSON `input` (its `mesh` relative to `dir`).
#[pyfunction]
#[pyo3(signature = (input, dir=PathBuf::from(".")))]
pub fn analyze_json(py: Python<'_>, input: &str, dir: PathBuf) -> PyResult<String> {
    let inp: AnalyzeInput =
        serde_json::from_str(input).map_err(|e| crate::error::with("not a grasp description", &e))?;
    let out = crate::cancel::run(py, "semgrasp-py-analyze", |_| {
        report::analyze(&inp, &dir).map_err(|e| crate::error::with("", &e))
    })??;
    serde_json::to_string(&out).map_err(|e| crate::error::msg(e.to_string()))
}
