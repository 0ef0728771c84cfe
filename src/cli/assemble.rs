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
    /// Frames per second, 0.0016..=50 (a GIF shows a frame for 2 to 65535 hundredths of a
    /// second; default: the rate the render recorded in the frames' manifest).
    #[arg(long)]
    fps: Option<f64>,
    /// Which scene's frames, when the directory holds several.
    #[arg(long)]
    stem: Option<String>,
}

pub(crate) fn run(args: AssembleArgs) -> anyhow::Result<()> {
    let (n, fps) =
        nimbus::output::assemble_gif(&args.dir, &args.output, args.fps, args.stem.as_deref())
            .map_err(nimbus::Error::from)?;
    if let Some(problem) = nimbus::output::gif_fps_problem(fps) {
        eprintln!("warning: {problem}");
    }
    status!("wrote {} ({n} frames at {fps} fps)", args.output.display());
    Ok(())
}
