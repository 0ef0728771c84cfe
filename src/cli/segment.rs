//! `nimbus segment MESH --method M [...] -o DIR` (one segmentation job and its outputs) and
//! `nimbus eval MESH COMPUTED.seg REFERENCE.seg...` (the benchmark's metrics).

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use nimbus::mesh::{load_mesh, read_seg};
use nimbus::pipeline::run_specs;
use nimbus::scene::{Finite, JobSpec, MethodName, SegmentCount};
use nimbus::segment::Distance;
use nimbus::segment::bottom_up::Score;
use nimbus::segment::lloyd::{Centre, Init};
use nimbus::segment::metrics::{EvalMesh, RandIndex};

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

/// Arguments of `nimbus eval`.
#[derive(Debug, Args)]
pub(crate) struct EvalArgs {
    /// The mesh the segmentations label.
    mesh: PathBuf,
    /// The computed segmentation (.seg).
    computed: PathBuf,
    /// One or more reference segmentations (.seg); the scores are averaged over them.
    #[arg(required = true)]
    references: Vec<PathBuf>,
    /// Use the textbook Rand index D / C(N, 2) instead of the benchmark's normalisation.
    #[arg(long)]
    exact_ri: bool,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// Scores a segmentation against references.
pub(crate) fn run_eval(args: &EvalArgs) -> anyhow::Result<()> {
    let mesh = load_mesh(&args.mesh).map_err(nimbus::Error::from)?.mesh;
    let n = mesh.face_count();
    let computed = read_seg(&args.computed, n).map_err(nimbus::Error::from)?;
    let refs = args
        .references
        .iter()
        .map(|p| read_seg(p, n))
        .collect::<Result<Vec<_>, _>>()
        .map_err(nimbus::Error::from)?;
    let ri = if args.exact_ri {
        RandIndex::Exact
    } else {
        RandIndex::Benchmark
    };
    let s = EvalMesh::new(&mesh).score_all(&computed, &refs, ri);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&s)?);
    } else {
        let cd =
            s.cd.map_or_else(|| "n/a".to_string(), |c| format!("{c:.4}"));
        println!("references  {}", refs.len());
        println!("RI  (1-RI)  {:.4}", s.ri);
        println!("CD          {cd}");
        println!("HD          {:.4}  (Rm {:.4}, Rf {:.4})", s.hd, s.rm, s.rf);
        println!("GCE / LCE   {:.4} / {:.4}  (area)", s.gce, s.lce);
        println!("GCE / LCE   {:.4} / {:.4}  (faces)", s.gce_f, s.lce_f);
    }
    Ok(())
}
