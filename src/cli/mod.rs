//! Subcommands, one module each, and the mapping from errors to messages and exit codes.

use clap::{Parser, Subcommand};

/// nimbus: self-affine clouds from quadratic Bézier curves, and mesh segmentation.
#[derive(Debug, Parser)]
#[command(name = "nimbus", version, about)]
pub(crate) struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {}

/// Runs the chosen subcommand.
pub(crate) fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {}
}

/// The exit code for an error: the library's own classification when it is a nimbus error,
/// 1 (internal) otherwise.
pub(crate) fn exit_code(err: &anyhow::Error) -> u8 {
    err.chain()
        .find_map(|e| e.downcast_ref::<nimbus::Error>())
        .map_or(1, nimbus::Error::exit_code)
}

/// Prints an error with its causes to stderr.
pub(crate) fn report(err: &anyhow::Error) {
    eprintln!("error: {err:#}");
}
