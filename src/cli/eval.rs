//! `nimbus eval MESH COMPUTED.seg REFERENCE.seg...` and `nimbus eval --dataset DIR PRED_DIR`:
//! the benchmark's metrics for one mesh or a whole benchmark directory.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use nimbus::mesh::{load_mesh, read_seg};
use nimbus::pipeline::benchmark::{DatasetEvaluation, GroupMean, evaluate_dataset};
use nimbus::segment::metrics::{EvalMesh, RandIndex, Scores};

use super::verbosity::status;

/// Arguments of `nimbus eval`.
#[derive(Debug, Args)]
pub(crate) struct EvalArgs {
    /// MESH COMPUTED.seg REFERENCE.seg... (the scores are averaged over the references); with
    /// --dataset, the one folder of predictions PRED_DIR/<id>.seg (or <id>.<tag>.seg, as
    /// `nimbus segment -o PRED_DIR` writes them).
    #[arg(
        required = true,
        value_name = "MESH COMPUTED.seg REFERENCE.seg... | PRED_DIR"
    )]
    inputs: Vec<PathBuf>,
    /// A benchmark directory laid out like the Princeton benchmark: off/<id>.off and
    /// seg/<id>/*.seg (the human segmentations).
    #[arg(long, value_name = "DIR")]
    dataset: Option<PathBuf>,
    /// Use the textbook Rand index D / C(N, 2) instead of the benchmark's normalisation.
    #[arg(long)]
    exact_ri: bool,
    /// Print one JSON object (with --dataset: every metric per mesh and per reference).
    #[arg(long)]
    json: bool,
    /// With --dataset: write a bar chart of --metric per category, the human baseline beside
    /// each bar (every pair of a mesh's humans scored against each other).
    #[arg(long, value_name = "OUT.png", requires = "dataset")]
    plot: Option<PathBuf>,
    /// The metric of the chart.
    #[arg(long, value_enum, default_value_t = Metric::Ri, requires = "plot")]
    metric: Metric,
}

/// A metric of the benchmark, as the chart's choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum Metric {
    /// Rand index error, 1 - RI.
    #[value(name = "RI", alias = "ri")]
    Ri,
    /// Cut discrepancy.
    #[value(name = "CD", alias = "cd")]
    Cd,
    /// Hamming distance.
    #[value(name = "HD", alias = "hd")]
    Hd,
    /// Global consistency error (area).
    #[value(name = "GCE", alias = "gce")]
    Gce,
    /// Local consistency error (area).
    #[value(name = "LCE", alias = "lce")]
    Lce,
}

impl Metric {
    fn of(self, s: &Scores) -> Option<f64> {
        match self {
            Metric::Ri => Some(s.ri),
            Metric::Cd => s.cd,
            Metric::Hd => Some(s.hd),
            Metric::Gce => Some(s.gce),
            Metric::Lce => Some(s.lce),
        }
    }

    fn title(self) -> &'static str {
        match self {
            Metric::Ri => "1 - RI",
            Metric::Cd => "CD",
            Metric::Hd => "HD",
            Metric::Gce => "GCE",
            Metric::Lce => "LCE",
        }
    }
}

fn rand_index(args: &EvalArgs) -> RandIndex {
    if args.exact_ri {
        RandIndex::Exact
    } else {
        RandIndex::Benchmark
    }
}

/// Scores a segmentation against references, or a benchmark directory.
pub(crate) fn run(args: &EvalArgs) -> anyhow::Result<()> {
    if let Some(dataset) = &args.dataset {
        let [pred] = args.inputs.as_slice() else {
            return Err(usage(
                "with --dataset DIR, give one folder of predictions PRED_DIR",
            ));
        };
        return run_dataset(args, dataset, pred);
    }
    let [mesh, computed, references @ ..] = args.inputs.as_slice() else {
        return Err(usage("expected MESH COMPUTED.seg REFERENCE.seg..."));
    };
    if references.is_empty() {
        return Err(usage(
            "expected MESH COMPUTED.seg REFERENCE.seg...: no reference",
        ));
    }
    let mesh = load_mesh(mesh).map_err(nimbus::Error::from)?.mesh;
    let n = mesh.face_count();
    let computed = read_seg(computed, n).map_err(nimbus::Error::from)?;
    let refs = references
        .iter()
        .map(|p| read_seg(p, n))
        .collect::<Result<Vec<_>, _>>()
        .map_err(nimbus::Error::from)?;
    let s = EvalMesh::new(&mesh).score_all(&computed, &refs, rand_index(args));
    if args.json {
        let mut v = serde_json::to_value(s)?;
        if let Some(o) = v.as_object_mut() {
            o.insert("reference_count".into(), refs.len().into());
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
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

fn usage(message: &str) -> anyhow::Error {
    nimbus::Error::Base(nimbus::Failure::Usage(message.to_string())).into()
}

fn run_dataset(args: &EvalArgs, dataset: &Path, pred: &Path) -> anyhow::Result<()> {
    if !pred.is_dir() {
        return Err(usage(&format!(
            "{}: the predictions must be a folder of <id>.seg files",
            pred.display()
        )));
    }
    let report = evaluate_dataset(dataset, pred, rand_index(args), args.plot.is_some())?;
    // A warning, not a result: on stderr (the JSON lists them too, under `missing`).
    if !report.missing.is_empty() {
        status!(
            "warning: missing predictions ({}) in {}: {}",
            report.missing.len(),
            pred.display(),
            report.missing.join(", ")
        );
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
    }
    if let Some(out) = &args.plot {
        write_plot(&report, args.metric, out)?;
        status!("wrote {}", out.display());
    }
    Ok(())
}

fn print_table(r: &DatasetEvaluation) {
    println!(
        "{:<12} {:>6} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7}",
        "category", "meshes", "1-RI", "CD", "HD", "Rm", "Rf", "GCE", "LCE"
    );
    let row = |g: &GroupMean| {
        let s = &g.mean;
        let cd = s.cd.map_or_else(|| "n/a".into(), |c| format!("{c:.4}"));
        println!(
            "{:<12} {:>6} {:>7.4} {:>7} {:>7.4} {:>7.4} {:>7.4} {:>7.4} {:>7.4}",
            g.name, g.meshes, s.ri, cd, s.hd, s.rm, s.rf, s.gce, s.lce
        );
    };
    r.categories.iter().for_each(row);
    if let Some(o) = &r.overall {
        row(o);
    }
}

fn write_plot(r: &DatasetEvaluation, metric: Metric, out: &Path) -> anyhow::Result<()> {
    use nimbus::render::chart::{BarRow, bar_chart};
    let rows: Vec<BarRow> = r
        .categories
        .iter()
        .chain(r.overall.as_ref())
        .map(|g| BarRow {
            label: g.name.clone(),
            value: metric.of(&g.mean).unwrap_or(0.0),
            baseline: g.human.as_ref().and_then(|h| metric.of(h)),
        })
        .collect();
    let title = format!("{} per category (lower is better)", metric.title());
    let img = bar_chart(&title, ("predicted", "human"), &rows);
    nimbus::output::write_png(out, &img, nimbus::output::PngCompression::Small)
        .map_err(nimbus::Error::from)?;
    Ok(())
}
