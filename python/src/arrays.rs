//! Rust values as NumPy arrays (`float64`, C order) and back.

use nalgebra::{Isometry3, Matrix3};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// Rows of `N` numbers as an `(n, N)` array.
pub fn rows<'py, const N: usize>(py: Python<'py>, rows: &[[f64; N]]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    PyArray1::from_vec(py, flat).reshape([rows.len(), N])
}

/// Rows of `N` indices as an `(n, N)` array of `uint32`.
pub fn index_rows<'py, const N: usize>(
    py: Python<'py>,
    rows: &[[u32; N]],
) -> PyResult<Bound<'py, PyArray2<u32>>> {
    let flat: Vec<u32> = rows.iter().flatten().copied().collect();
    PyArray1::from_vec(py, flat).reshape([rows.len(), N])
}

/// A vector as a 1-D array.
pub fn vector<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A pose as its 4×4 homogeneous matrix (the CLI's `matrix`).
pub fn pose<'py>(py: Python<'py>, p: &Isometry3<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    rows(py, &semgrasp_core::semantics::json::matrix(p))
}

/// Poses as an `(n, 4, 4)` array.
pub fn poses<'py>(py: Python<'py>, ps: &[Isometry3<f64>]) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let flat: Vec<f64> =
        ps.iter().flat_map(|p| semgrasp_core::semantics::json::matrix(p).into_iter().flatten()).collect();
    PyArray1::from_vec(py, flat).reshape([ps.len(), 4, 4])
}

/// A 3×3 matrix as a `(3, 3)` array.
pub fn matrix3<'py>(py: Python<'py>, m: &Matrix3<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let r: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]));
    rows(py, &r)
}

/// Any array-like of floats as a flat vector, checked: `what` names it in errors.
pub fn floats(a: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let arr: PyReadonlyArrayDyn<'_, f64> = a
        .extract()
        .or_else(|_| {
            let np = a.py().import("numpy")?;
            np.call_method1("asarray", (a, "float64"))?.extract()
        })
        .map_err(|e| crate::error::msg(format!("{what} must be an array of numbers: {e}")))?;
    let shape = arr.shape().to_vec();
    let v = arr.as_array().iter().copied().collect::<Vec<f64>>();
    if v.iter().any(|x| !x.is_finite()) {
        return Err(crate::error::msg(format!("{what} must be finite numbers")));
    }
    Ok((v, shape))
}

/// A float vector of length `n` (`None`: any length).
pub fn vector_of(a: &Bound<'_, PyAny>, n: Option<usize>, what: &str) -> PyResult<Vec<f64>> {
    let (v, shape) = floats(a, what)?;
    if shape.len() != 1 || n.is_some_and(|n| v.len() != n) {
        return Err(crate::error::msg(match n {
            Some(n) => format!("{what} must be {n} numbers, not an array of shape {shape:?}"),
            None => format!("{what} must be a 1-D array, not one of shape {shape:?}"),
        }));
    }
    Ok(v)
}

/// A 4×4 homogeneous rigid transform, checked as the CLI checks `--pose`.
pub fn isometry(a: &Bound<'_, PyAny>, what: &str) -> PyResult<Isometry3<f64>> {
    let (v, shape) = floats(a, what)?;
    if shape != [4, 4] {
        return Err(crate::error::msg(format!(
            "{what} must be a 4×4 matrix, not an array of shape {shape:?}"
        )));
    }
    // The pose-matrix rule of every JSON pose, as the CLI's `--palm` applies it.
    let m: [[f64; 4]; 4] = std::array::from_fn(|r| std::array::from_fn(|c| v[r * 4 + c]));
    semgrasp_core::semantics::json::PoseJson::Matrix(m)
        .to_isometry()
        .map_err(|e| crate::error::with(what, &e))
}
