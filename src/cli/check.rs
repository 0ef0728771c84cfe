//! `nimbus check`: parse and validate a scene without rendering, and summarise it.

use std::path::PathBuf;

use clap::Args;

/// Parse and validate a scene (every frame's IFS included) and print a summary.
#[derive(Debug, Args)]
pub(crate) struct CheckArgs {
    /// The scene file (.ron or .toml).
    scene: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

pub(crate) fn run(args: CheckArgs) -> anyhow::Result<()> {
    let scene = nimbus::scene::load_scene(&args.scene)?;
    let s = nimbus::pipeline::summarize(&scene)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&s)?);
        return Ok(());
    }
    println!("{}: ok", s.path);
    println!(
        "  {} curve{} ({} maps per frame): {}",
        s.curves,
        if s.curves == 1 { "" } else { "s" },
        s.maps,
        s.curve_details
            .iter()
            .map(|c| format!(
                "{} ({} keyframe{})",
                c.name,
                c.keyframes,
                if c.keyframes == 1 { "" } else { "s" }
            ))
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!(
        "  {} frames over {} s at {} fps",
        s.frames, s.duration, s.fps
    );
    println!(
        "  {}x{} pixels at {}x supersampling, {} points per frame, {} in all; histograms {} per frame",
        s.size[0], s.size[1], s.supersample, s.points_per_frame, s.total_points, s.histogram_memory
    );
    for w in &s.warnings {
        println!("  warning: {w}");
    }
    Ok(())
}
