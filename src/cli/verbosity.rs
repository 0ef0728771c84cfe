//! `--quiet` and `--verbose`: one process-wide level, set once from the global flags.
//!
//! Quiet prints errors only (plus what a script asked for: JSON, tables, the paths of results);
//! normal adds status lines ("wrote ...", warnings, the progress bar); verbose adds timings and
//! per-frame detail. Status and detail go to stderr; stdout carries results only.

use std::sync::atomic::{AtomicU8, Ordering};

const QUIET: u8 = 0;
const NORMAL: u8 = 1;
const VERBOSE: u8 = 2;

static LEVEL: AtomicU8 = AtomicU8::new(NORMAL);

/// Sets the level from the global flags (clap makes them exclusive).
pub(crate) fn set(quiet: bool, verbose: bool) {
    let level = if quiet {
        QUIET
    } else if verbose {
        VERBOSE
    } else {
        NORMAL
    };
    LEVEL.store(level, Ordering::Relaxed);
}

/// Whether status lines (and the progress bar, and warnings) are printed.
pub(crate) fn status_on() -> bool {
    LEVEL.load(Ordering::Relaxed) >= NORMAL
}

/// Whether timings and per-frame detail are printed.
pub(crate) fn verbose_on() -> bool {
    LEVEL.load(Ordering::Relaxed) >= VERBOSE
}

/// A status line on stderr ("wrote ...", "watching ..."), unless `--quiet`.
macro_rules! status {
    ($($arg:tt)*) => {
        if $crate::cli::verbosity::status_on() {
            eprintln!($($arg)*);
        }
    };
}

/// A result line on stdout, printed even with `--quiet`: what a script reads (the address
/// `watch --serve` listens on). The binary's `println!` ends quietly on a closed pipe.
macro_rules! result {
    ($($arg:tt)*) => {
        println!($($arg)*)
    };
}

/// A timing or detail line on stderr, only with `--verbose`.
macro_rules! detail {
    ($($arg:tt)*) => {
        if $crate::cli::verbosity::verbose_on() {
            eprintln!($($arg)*);
        }
    };
}

pub(crate) use {detail, result, status};
