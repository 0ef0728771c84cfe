//! `nimbus segment MESH --method M [...] -o DIR`: one segmentation job and its outputs.

use std::path::{Path, PathBuf};

use clap::Args;

use super::common::choice;
use super::verbosity::{detail, status};
use nimbus::pipeline::run_jobs_with_views;
use nimbus::render::mesh::View;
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
    #[arg(long, value_parser = choice::<MethodName>(MethodName::NAMES))]
    method: MethodName,
    /// Number of segments (required by top-down and lloyd; bottom-up without --threshold
    /// defaults to 10, merged by the plane-fit score unless --score says otherwise).
    #[arg(long)]
    k: Option<usize>,
    /// geometric, geodesic or angular (Katz and Tal's concavity-weighted geodesic; top-down, lloyd).
    #[arg(long, value_parser = choice::<Distance>(Distance::NAMES))]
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
    /// Bottom-up score: normal (the paper's; the default with --threshold) or plane-fit
    /// (Garland's; the default when merging stops at --k segments).
    #[arg(long, value_parser = choice::<Score>(Score::NAMES))]
    score: Option<Score>,
    /// Watershed: rounds of curvature smoothing.
    #[arg(long)]
    smoothing: Option<u32>,
    /// Lloyd initialisation: random, kmeans++ or farthest (the top-down representatives).
    #[arg(long, value_parser = choice::<Init>(Init::NAMES))]
    init: Option<Init>,
    /// Lloyd with a graph distance: move centres to the innermost face (inner, default) or
    /// to the face nearest the centroid (snap).
    #[arg(long, value_parser = choice::<Centre>(Centre::NAMES))]
    centre: Option<Centre>,
    /// Output directory (created if missing).
    #[arg(short, long)]
    output: PathBuf,
    /// The views of the .png, side by side (as `nimbus view --views`): top, bottom, front,
    /// back, left, right, iso, or AZIMUTH:ELEVATION in degrees.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "top,iso",
        allow_hyphen_values = true
    )]
    views: Vec<View>,
}

/// Runs one segmentation and prints where its outputs went.
pub(crate) fn run(args: &SegmentArgs) -> anyhow::Result<()> {
    let threshold = args
        .threshold
        .map(Finite::try_from)
        .transpose()
        .map_err(|e| nimbus::Error::Base(nimbus::Failure::Usage(format!("--threshold: {e}"))))?;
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
    let job = spec.resolve(Path::new("")).map_err(nimbus::Error::from)?;
    let start = std::time::Instant::now();
    let reports = run_jobs_with_views(&[job], &args.output, &args.views)?;
    let total = start.elapsed();
    for r in reports {
        detail!(
            "{}: segmented in {:.1} ms; loading, segmenting and writing took {:.1} ms",
            r.tag,
            r.runtime.as_secs_f64() * 1e3,
            total.as_secs_f64() * 1e3
        );
        for o in &r.outputs {
            let bytes = std::fs::metadata(o).map_or(0, |m| m.len());
            detail!("  {} ({bytes} bytes)", o.display());
        }
        // The binary's `println!` ends quietly on a closed pipe (`| head`).
        println!(
            "{}: {} segment{} in {:.1} ms",
            r.tag,
            r.segments,
            if r.segments == 1 { "" } else { "s" },
            r.runtime.as_secs_f64() * 1e3
        );
        for o in &r.outputs {
            status!("wrote {}", o.display());
        }
        if r.segments == 1 {
            status!("{}", one_segment_hint(args.method));
        }
    }
    Ok(())
}

/// What to try when a segmentation came out as one segment.
pub(crate) fn one_segment_hint(method: MethodName) -> String {
    let what = match method {
        MethodName::BottomUp => "a larger --k, or a lower --threshold",
        MethodName::Watershed => "--k, or a lower --threshold",
        MethodName::TopDown | MethodName::Lloyd => "a larger --k",
    };
    format!("hint: the result has one segment; try {what}")
}
