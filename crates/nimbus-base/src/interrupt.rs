//! Interruption by a signal: SIGINT (Ctrl-C), SIGTERM and SIGHUP raise one process-wide flag that
//! every long loop polls through [`check`], so a command stops at its next poll, removes its
//! temporary files and exits with 128 + the signal's number (130, 143, 129).
//!
//! Polling is the normal path. [`install`] adds a backstop for loops that do not poll often
//! enough (a third-party parser, a system call): when the process is still running `grace` after
//! the signal, or at a second signal, it calls the binary's last-resort exit.

use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::time::Duration;

use crate::{Error, Result};

/// SIGINT's number, the signal [`raise`] stands for when none is given.
pub const SIGINT: i32 = 2;

static REQUESTED: AtomicBool = AtomicBool::new(false);
static SIGNAL: AtomicI32 = AtomicI32::new(0);

/// The process-wide flag (for APIs that take an `&AtomicBool`, such as the watch's stop flag).
pub fn flag() -> &'static AtomicBool {
    &REQUESTED
}

/// Records that signal `signal` arrived: the next [`check`] fails with [`Error::Interrupted`].
pub fn raise(signal: i32) {
    let _ = SIGNAL.compare_exchange(0, signal, Ordering::SeqCst, Ordering::SeqCst);
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Whether an interrupt was requested.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// The signal that interrupted the process, if any.
pub fn signal() -> Option<i32> {
    match SIGNAL.load(Ordering::Relaxed) {
        0 => None,
        s => Some(s),
    }
}

/// Polled by long loops.
///
/// # Errors
/// [`Error::Interrupted`] once a signal arrived.
pub fn check() -> Result<()> {
    if requested() {
        Err(Error::Interrupted)
    } else {
        Ok(())
    }
}

/// The exit code of an interrupted process: 128 + the signal (130 for Ctrl-C).
pub fn exit_code() -> u8 {
    u8::try_from(128 + signal().unwrap_or(SIGINT)).unwrap_or(130)
}

/// Handles SIGINT, SIGTERM and SIGHUP: each [`raise`]s the flag; when the process still runs
/// `grace` later, or at a second signal, `backstop` is called (it must end the process).
///
/// # Errors
/// The OS error when the handlers cannot be registered.
pub fn install(grace: Duration, backstop: fn()) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])?;
        std::thread::Builder::new()
            .name("nimbus-signals".into())
            .spawn(move || {
                let mut first: Option<std::time::Instant> = None;
                loop {
                    for s in signals.pending() {
                        if first.is_some() {
                            backstop();
                        }
                        raise(s);
                        first = Some(std::time::Instant::now());
                    }
                    if first.is_some_and(|t| t.elapsed() >= grace) {
                        backstop();
                    }
                    std::thread::sleep(Duration::from_millis(20));
                }
            })?;
    }
    #[cfg(not(unix))]
    {
        let _ = (grace, backstop);
    }
    Ok(())
}
