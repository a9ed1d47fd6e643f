//! Stopping long work between attitudes (Ctrl-C in Python).
//!
//! A caller that wants a running job to stop calls [`request`] and, once the job has returned
//! [`crate::error::Error::Interrupted`], [`release`]. The engine's loops call [`check`] before
//! each attitude (and each TPMC batch or ray dispatch), so a job stops within one unit of work
//! and returns no partial result. The flag is process-wide: every job running while a request
//! is outstanding stops (the command line never requests; a Ctrl-C there ends the process, and
//! its outputs, written whole or not at all, are left as they were).

use crate::error::{Error, Result};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Outstanding requests to stop.
static REQUESTS: AtomicUsize = AtomicUsize::new(0);

/// Asks every running job to stop at its next [`check`].
pub fn request() {
    REQUESTS.fetch_add(1, Ordering::SeqCst);
}

/// Withdraws one [`request`] (after the job it was for has returned).
pub fn release() {
    // Never below zero, even for an unpaired release.
    let _ = REQUESTS.fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| n.checked_sub(1));
}

/// `Err(Interrupted)` while a request is outstanding.
pub fn check() -> Result<()> {
    if REQUESTS.load(Ordering::Relaxed) > 0 {
        Err(Error::Interrupted)
    } else {
        Ok(())
    }
}
