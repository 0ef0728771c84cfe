//! `nimbus merge`: one frame from the histogram parts that `render --points-shard` wrote.

use std::path::PathBuf;

use clap::Args;

use super::common::choice;
use super::verbosity::status;
use nimbus::output::PngCompression;

/// Add up one frame's histogram parts (`render --points-shard I/N`) into its PNG.
///
/// The PNG is the same, byte for byte, as `render --frame F` of the same settings on one
/// machine. A set that is mixed (scenes, frames, settings, versions), incomplete, duplicated or
/// damaged is refused, naming the file, and no PNG is written.
#[derive(Debug, Args)]
pub(crate) struct MergeArgs {
    /// Part files (`.nhist`), or directories whose part files are read; every part of one set
    /// exactly once.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// The PNG to write (an existing directory: the frame's usual name in it).
    #[arg(short, long)]
    output: PathBuf,
    /// PNG compression, as for `render`: `fast` or `small`.
    #[arg(long, default_value = "small", value_parser = choice::<PngCompression>(PngCompression::NAMES))]
    compression: PngCompression,
}

pub(crate) fn run(args: MergeArgs) -> anyhow::Result<()> {
    // The parts reported the frame's warnings already; a signal stops the merge through the
    // interrupt checks between its steps.
    let silent = nimbus::pipeline::Silent;
    let report =
        nimbus::pipeline::merge_parts(&args.inputs, &args.output, args.compression, &silent)?;
    status!(
        "wrote {} (frame {} of {}, from {} parts)",
        report.path.display(),
        report.frame,
        report.scene,
        report.parts
    );
    Ok(())
}
