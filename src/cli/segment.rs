//! `nimbus segment MESH --method M [...] -o DIR`: one segmentation job and its outputs.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use nimbus::pipeline::run_specs;
use nimbus::scene::{Finite, JobSpec, MethodName, SegmentCount};
use nimbus::segment::Distance;
use nimbus::segment::bottom_up::Score;
use nimbus::segment::lloyd::{Centre, Init};

/// Arguments of `nimbus segment`.
#[derive(Debug, Args)]
pub(crate) struct SegmentArgs {
    /// The mesh file (.ply, .obj, .stl, .off), or `synthetic:molar`.
    mesh: String,
    /// bottom-up, top-down, watershed or lloyd.
    #[arg(long)]
    method: MethodName,
    /// Number of segments (required by top-down and lloyd).
    #[arg(long)]
    k: Option<usize>,
    /// geometric, geodesic or angular (Katz and Tal's concavity-weighted geodesic; top-down, lloyd).
    #[arg(long)]
    distance: Option<Distance>,
    /// Lloyd refinement rounds N (default 10).
    #[arg(long)]
    iterations: Option<u32>,
    /// Bottom-up: stop when the next score exceeds S; watershed: marker threshold on k2·R.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    threshold: Option<f64>,
    /// Random seed (default 0).
    #[arg(long)]
    seed: Option<u64>,
    /// Bottom-up score: normal (the paper's) or plane-fit (Garland's).
    #[arg(long)]
    score: Option<Score>,
    /// Watershed: rounds of curvature smoothing.
    #[arg(long)]
    smoothing: Option<u32>,
    /// Lloyd initialisation: random, kmeans++ or farthest (the top-down representatives).
    #[arg(long)]
    init: Option<Init>,
    /// Lloyd with a graph distance: move centres to the innermost face (inner, default) or
    /// to the face nearest the centroid (snap).
    #[arg(long)]
    centre: Option<Centre>,
    /// Output directory (created if missing).
    #[arg(short, long)]
    output: PathBuf,
}

/// Runs one segmentation and prints where its outputs went.
pub(crate) fn run(args: &SegmentArgs) -> anyhow::Result<()> {
    let threshold = args
        .threshold
        .map(Finite::try_from)
        .transpose()
        .map_err(|e| nimbus::Error::Usage(format!("--threshold: {e}")))?;
    let spec = JobSpec {
        k: args.k.map(SegmentCount),
        distance: args.distance,
        iterations: args.iterations,
        threshold,
        seed: args.seed,
        score: args.score,
        smoothing: args.smoothing,
        init: args.init,
        centre: args.centre,
        ..JobSpec::new(args.mesh.clone(), args.method)
    };
    let reports = run_specs(&[spec], Path::new(""), &args.output)?;
    // A closed pipe (`| head`) is not an error worth a panic.
    let mut out = std::io::stdout().lock();
    for r in reports {
        let _ = writeln!(
            out,
            "{}: {} segments in {:.1} ms",
            r.tag,
            r.segments,
            r.runtime.as_secs_f64() * 1e3
        );
        for o in &r.outputs {
            let _ = writeln!(out, "wrote {}", o.display());
        }
    }
    Ok(())
}
