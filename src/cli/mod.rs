//! Subcommands, one module each, and the mapping from errors to messages and exit codes.

use clap::{Parser, Subcommand};

mod info;
mod view;

/// nimbus: self-affine clouds from quadratic Bézier curves, and mesh segmentation.
#[derive(Debug, Parser)]
#[command(name = "nimbus", version, about)]
pub(crate) struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print counts and properties of a mesh.
    Info(info::InfoArgs),
    /// Render a mesh, plain or coloured by a segmentation, to PNG (or a GIF turntable).
    View(view::ViewArgs),
}

/// Runs the chosen subcommand.
pub(crate) fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Info(args) => info::run(&args),
        Command::View(args) => view::run(&args),
    }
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
