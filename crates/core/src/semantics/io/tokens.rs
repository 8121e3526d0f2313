//! Number parsing shared by the text readers: finite values only, with the line in the error.

use crate::semantics::MeshError;
use std::path::Path;

pub(crate) fn f64_at(tok: Option<&str>, file: &Path, line: usize, what: &str) -> Result<f64, MeshError> {
    let tok = tok.ok_or_else(|| MeshError::parse(file, line, format!("missing {what}")))?;
    let v: f64 =
        tok.parse().map_err(|_| MeshError::parse(file, line, format!("{what} {tok:?} is not a number")))?;
    if !v.is_finite() {
        return Err(MeshError::parse(file, line, format!("{what} {tok:?} is not finite")));
    }
    Ok(v)
}

pub(crate) fn check_finite(v: f64, file: &Path, offset: u64, what: &str) -> Result<f64, MeshError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(MeshError::binary(file, offset, format!("{what} is {v}, not a finite number")))
    }
}
