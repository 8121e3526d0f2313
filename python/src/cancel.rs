//! Long calls: the work runs on a named thread while the calling thread, without the GIL,
//! waits for it and every 50 ms takes the GIL back to run Python's signal handlers. A
//! `KeyboardInterrupt` (or any exception a handler raises) cancels the work's token, waits for
//! the work to stop, and is raised.

use pyo3::prelude::*;
use semgrasp_core::grasp::planner::CancelToken;
use std::time::Duration;

/// How often the waiting thread looks at Python's signals.
const POLL: Duration = Duration::from_millis(50);

/// Runs `work(token)` on the thread `name`; returns its result, or the exception a signal
/// handler raised (the work cancelled through its token and finished first).
pub fn run<T, F>(py: Python<'_>, name: &str, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce(&CancelToken) -> T + Send,
{
    let token = CancelToken::new();
    py.detach(|| {
        let (tx, rx) = std::sync::mpsc::sync_channel::<T>(1);
        std::thread::scope(|s| {
            let t = &token;
            std::thread::Builder::new()
                .name(name.to_string())
                .spawn_scoped(s, move || {
                    let _ = tx.send(work(t));
                })
                .map_err(|e| crate::error::msg(format!("starting the thread {name}: {e}")))?;
            loop {
                match rx.recv_timeout(POLL) {
                    Ok(v) => return Ok(v),
                    Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                        return Err(crate::error::msg(format!("the thread {name} stopped without a result")));
                    }
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                        if let Err(e) = Python::attach(|py| py.check_signals()) {
                            token.cancel();
                            // The scope joins the worker; its result (a cancelled run) is dropped.
                            return Err(e);
                        }
                    }
                }
            }
        })
    })
}
