//! `nimbus eval MESH COMPUTED.seg REFERENCE.seg...`: the benchmark's metrics.

use std::path::PathBuf;

use clap::Args;
use nimbus::mesh::{load_mesh, read_seg};
use nimbus::segment::metrics::{EvalMesh, RandIndex};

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
pub(crate) fn run(args: &EvalArgs) -> anyhow::Result<()> {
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
