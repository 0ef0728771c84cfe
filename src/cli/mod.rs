//! Subcommands, one module each, and the mapping from errors to messages and exit codes.

mod assemble;
mod check;
mod common;
mod eval;
mod render;
mod watch;

use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand};

mod info;
mod segment;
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
    Render(render::RenderArgs),
    Check(check::CheckArgs),
    Watch(watch::WatchArgs),
    Assemble(assemble::AssembleArgs),
    /// Print counts and properties of a mesh.
    Info(info::InfoArgs),
    /// Render a mesh, plain or coloured by a segmentation, to PNG (or a GIF turntable).
    View(view::ViewArgs),
    /// Segment a mesh with one of the paper's four algorithms; writes .seg, .ply, .png, .json.
    Segment(segment::SegmentArgs),
    /// Score a segmentation against references with the Princeton benchmark's metrics.
    Eval(eval::EvalArgs),
}

/// Set by Ctrl-C; long renders poll it between chunks.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Runs the chosen subcommand.
pub(crate) fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Render(args) => render::run(args, &INTERRUPTED),
        Command::Check(args) => check::run(args),
        Command::Watch(args) => watch::run(args, &INTERRUPTED),
        Command::Assemble(args) => assemble::run(args),
        Command::Info(args) => info::run(&args),
        Command::View(args) => view::run(&args),
        Command::Segment(args) => segment::run(&args),
        Command::Eval(args) => eval::run(&args),
    }
}

/// Marks the process as interrupted (called from the Ctrl-C handler).
pub(crate) fn interrupt() {
    INTERRUPTED.store(true, Ordering::Relaxed);
}

/// The exit code for an error: the library's own classification when it is a nimbus error,
/// 1 (internal) otherwise.
pub(crate) fn exit_code(err: &anyhow::Error) -> u8 {
    err.chain()
        .find_map(|e| e.downcast_ref::<nimbus::Error>())
        .map_or(1, nimbus::Error::exit_code)
}

/// Prints an error to stderr: a scene diagnostic as a snippet of the file, anything else with
/// its chain of causes.
pub(crate) fn report(err: &anyhow::Error) {
    if let Some(nimbus::Error::Scene(scene)) =
        err.chain().find_map(|e| e.downcast_ref::<nimbus::Error>())
    {
        let colour = std::io::IsTerminal::is_terminal(&std::io::stderr())
            && std::env::var_os("NO_COLOR").is_none();
        eprint!("{}", scene.render(colour));
        return;
    }
    // The chain of causes, leaving out a cause whose text its parent already quotes (an OS
    // error named in the message and also kept as its source).
    let mut text = err.to_string();
    for cause in err.chain().skip(1) {
        let c = cause.to_string();
        if !text.contains(&c) {
            text = format!("{text}: {c}");
        }
    }
    eprintln!("error: {text}");
}
