//! Long calls run on a worker thread without the GIL, while the calling thread waits in
//! slices of 100 ms and checks for Ctrl-C between them: a KeyboardInterrupt stops the work
//! between points (or blocks of periods) and is raised.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

/// Runs `work` on a scoped thread without the GIL; the calling thread waits for its progress
/// messages, hands each to `on_progress` (with the GIL), and checks for Ctrl-C at least every
/// 100 ms however fast the messages come. On Ctrl-C (or an error from `on_progress`) it sets
/// the stop flag, keeps handing over the messages of the work that winds down (a map's
/// columns that still finish), and raises the error once the work has stopped.
pub fn run_detached<T: Send, P: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool, &mpsc::Sender<P>) -> T + Send,
    on_progress: impl FnMut(Python<'_>, P) -> PyResult<()>,
) -> PyResult<T> {
    let (result, pending) = run_detached_keeping(py, work, on_progress);
    match pending {
        Some(e) => Err(e),
        None => result,
    }
}

/// [`run_detached`], with what the work returned kept beside the error that stopped it (a
/// Ctrl-C): the work wound down between points and its result holds what was done.
pub fn run_detached_keeping<T: Send, P: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool, &mpsc::Sender<P>) -> T + Send,
    mut on_progress: impl FnMut(Python<'_>, P) -> PyResult<()>,
) -> (PyResult<T>, Option<PyErr>) {
    const SLICE: Duration = Duration::from_millis(100);
    let stop = AtomicBool::new(false);
    let (tx, rx) = mpsc::channel::<P>();
    // The receiver is not Sync; the lock makes the wait shareable with the detached closure.
    let rx = std::sync::Mutex::new(rx);
    let mut pending: Option<PyErr> = None;
    let fail = |e: PyErr, pending: &mut Option<PyErr>| {
        stop.store(true, Ordering::Relaxed);
        pending.get_or_insert(e);
    };
    let result = std::thread::scope(|s| {
        let stop = &stop;
        let handle = s.spawn(move || {
            let out = work(stop, &tx);
            drop(tx);
            out
        });
        let mut checked = std::time::Instant::now();
        loop {
            let next = py.detach(|| {
                rx.lock()
                    .map_err(|_| mpsc::RecvTimeoutError::Disconnected)?
                    .recv_timeout(SLICE)
            });
            match next {
                Ok(msg) => {
                    if let Err(e) = on_progress(py, msg) {
                        fail(e, &mut pending);
                    }
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
            if checked.elapsed() >= SLICE {
                checked = std::time::Instant::now();
                if let Err(e) = py.check_signals() {
                    fail(e, &mut pending);
                }
            }
        }
        py.detach(|| handle.join())
    });
    // A Ctrl-C that came in the last slice is raised here, before any result is built.
    if let Err(e) = py.check_signals() {
        fail(e, &mut pending);
    }
    let result = result.map_err(|_| PyRuntimeError::new_err("wormgear: internal error (a panic in the native code)"));
    (result, pending)
}
