//! `semgrasp._native`: the Python module over semgrasp's core and store crates (PyO3, the
//! stable ABI). The Python package `semgrasp` (python/semgrasp) wraps it in typed classes.
//!
//! In: Python values (paths, names, NumPy arrays, keyword options). Out: native handles
//! (objects, hands, stores) and plain dicts of NumPy arrays, floats and strings with the field
//! names of the CLI's JSON (`docs/cli.md`); errors as `semgrasp.SemgraspError` with the CLI's
//! messages. Long calls run without the GIL on a named worker thread and stop when the
//! calling thread gets Ctrl-C (`KeyboardInterrupt`), cancelling the planner's token.

mod analyze;
mod arrays;
mod batch;
mod cancel;
mod error;
mod hand;
mod object;
mod plan;
mod simulate;
mod store;

use pyo3::prelude::*;

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SemgraspError", m.py().get_type::<error::SemgraspError>())?;
    m.add_class::<object::Object>()?;
    m.add_class::<hand::Hand>()?;
    m.add_class::<store::Store>()?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(analyze::analyze_json, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(hand::builtin_hands, m)?)?;
    m.add_function(wrap_pyfunction!(batch::dataset_task, m)?)?;
    m.add_function(wrap_pyfunction!(batch::merge, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
