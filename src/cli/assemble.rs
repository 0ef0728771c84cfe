//! `nimbus assemble`: a GIF from rendered frames (for shards rendered on several machines).

use std::path::PathBuf;

use clap::Args;

use super::verbosity::status;

/// Build a looping GIF from the `<scene-stem>_NNNNN.png` frames in a directory.
#[derive(Debug, Args)]
pub(crate) struct AssembleArgs {
    /// The directory holding the frames.
    dir: PathBuf,
    /// The GIF to write.
    #[arg(short, long)]
    output: PathBuf,
    /// Frames per second (the scene's fps).
    #[arg(long, default_value_t = 24.0)]
    fps: f64,
    /// Which scene's frames, when the directory holds several.
    #[arg(long)]
    stem: Option<String>,
}

pub(crate) fn run(args: AssembleArgs) -> anyhow::Result<()> {
    let n = nimbus::output::assemble_gif(&args.dir, &args.output, args.fps, args.stem.as_deref())?;
    status!("wrote {} ({n} frames)", args.output.display());
    Ok(())
}
