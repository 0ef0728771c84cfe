//! `nimbus check`: parse and validate a scene without rendering, and summarise it.

use std::path::{Path, PathBuf};

use clap::Args;
use serde_json::{Value, json};

use nimbus::pipeline::Summary;
use nimbus::render::human_bytes;

/// Parse and validate a scene (every frame's IFS included) and print a summary.
#[derive(Debug, Args)]
pub(crate) struct CheckArgs {
    /// The scene file (.ron or .toml).
    scene: PathBuf,
    /// Print the summary as JSON: `{"ok": true, ...}`, or for an invalid scene
    /// `{"ok": false, "diagnostics": [...]}` (the exit code is the same as without --json).
    #[arg(long)]
    json: bool,
    /// The memory budget of a frame (e.g. 8G, 512M), as `render --max-memory`: a scene whose
    /// frame would exceed it is refused, as `render` refuses it.
    #[arg(long, value_parser = super::common::parse_bytes)]
    max_memory: Option<u64>,
}

pub(crate) fn run(args: CheckArgs) -> anyhow::Result<()> {
    let checked = nimbus::scene::load_scene(&args.scene)
        .map_err(nimbus::Error::from)
        .and_then(|scene| {
            let overrides = nimbus::pipeline::Overrides {
                max_memory: args.max_memory,
                ..Default::default()
            };
            nimbus::pipeline::summarize_with(&scene, &overrides)
        });
    let s = match checked {
        Ok(s) => s,
        Err(err) => {
            if args.json {
                // The diagnostics are the result: on stdout as JSON, and nothing on stderr.
                let diagnostics = vec![diagnostic(&err, &args.scene)];
                let v = json!({"ok": false, "diagnostics": diagnostics});
                println!("{}", serde_json::to_string_pretty(&v)?);
                return Err(super::Reported::new(&err).into());
            }
            return Err(err.into());
        }
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&s.to_check_json())?);
    } else if super::verbosity::status_on() {
        print_summary(&s);
    } else {
        // --quiet: the verdict alone, without the summary.
        println!("{}: ok", s.path);
    }
    Ok(())
}

/// One error as a diagnostic object: where it points (for scene errors) and the hint.
fn diagnostic(err: &nimbus::Error, scene: &Path) -> Value {
    let (file, message, help, start, end) = match err {
        nimbus::Error::Scene(e) => {
            let at = |i: usize| nimbus::scene::line_col(e.text(), i);
            (
                e.path().display().to_string(),
                e.message().to_string(),
                e.help().map(str::to_string),
                e.span().map(|s| at(s.start)),
                e.span().map(|s| at(s.end)),
            )
        }
        other => (
            scene.display().to_string(),
            other.to_string(),
            None,
            None,
            None,
        ),
    };
    json!({
        "severity": "error",
        "message": message,
        "file": file,
        "line": start.map(|p| p.0),
        "column": start.map(|p| p.1),
        "end_line": end.map(|p| p.0),
        "end_column": end.map(|p| p.1),
        "help": help,
    })
}

/// Seconds as a short human-readable duration.
fn duration(secs: f64) -> String {
    match secs {
        s if s < 1.0 => "under a second".into(),
        s if s < 120.0 => format!("{s:.0} s"),
        s if s < 7200.0 => format!("{:.0} min", s / 60.0),
        s if s < 172_800.0 => format!("{:.0} h", s / 3600.0),
        s => format!("{:.0} days", s / 86_400.0),
    }
}

fn plural(n: usize, word: &str) -> String {
    format!("{n} {word}{}", if n == 1 { "" } else { "s" })
}

fn print_summary(s: &Summary) {
    println!("{}: ok", s.path);
    if s.curves > 0 {
        let curves: Vec<String> = s
            .curve_details
            .iter()
            .map(|c| format!("{} ({})", c.name, plural(c.keyframes, "keyframe")))
            .collect();
        println!(
            "  {} ({} maps per frame): {}",
            plural(s.curves, "curve"),
            s.maps,
            curves.join(", ")
        );
        println!(
            "  {} over {} s at {} fps",
            plural(s.frames, "frame"),
            s.duration,
            s.fps
        );
        println!(
            "  {}x{} pixels at {}x supersampling, {} points per frame, {} in all; histograms {} per frame",
            s.size[0],
            s.size[1],
            s.supersample,
            s.points_per_frame,
            s.total_points,
            human_bytes(s.histogram_memory)
        );
        if s.filter_memory > 0 {
            println!(
                "  density filter {} per frame",
                human_bytes(s.filter_memory)
            );
        }
        println!(
            "  chaos game about {} on {} at {:.0} M points/s each (an estimate; tone map and encoding not counted)",
            duration(s.estimated_seconds),
            plural(s.threads, "thread"),
            s.points_per_second / 1e6
        );
        if let Some(l) = &s.light {
            println!(
                "  lit as a volume: {} voxels along its longest side ({} in all), {}",
                l.volume,
                l.voxels,
                plural(l.octaves as usize, "scattering octave")
            );
        }
    } else {
        println!("  no curves: segmentation jobs only");
    }
    if !s.jobs.is_empty() {
        println!("  {}:", plural(s.jobs.len(), "segmentation job"));
        for j in &s.jobs {
            println!("    {} ({} on {})", j.tag, j.method, j.mesh);
        }
    }
    for w in &s.warnings {
        println!("  warning: {}", w.message);
    }
}
