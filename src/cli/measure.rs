//! `nimbus measure MESH...`: molaR's dental topography measures, one row per mesh.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::verbosity::{self, detail, status};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use nimbus::measure::{
    BoundaryDiscard, Fixes, MeasureError, MeasureName, OutlierScope, Params, PatchRule,
};
use nimbus::pipeline::measure::{
    BatchRow, MapKind, collect_inputs, measure_batch, measure_errors, to_csv, write_map,
};

/// Arguments of `nimbus measure`. The defaults are read from [`Params::default`], where each
/// is written once; the help shows them.
#[derive(Debug, Args)]
pub(crate) struct MeasureArgs {
    /// Mesh files (.ply, .obj, .stl, .off) or directories to walk for them.
    #[arg(required = true)]
    meshes: Vec<PathBuf>,
    /// Print the rows as a JSON list on stdout.
    #[arg(long, conflicts_with = "csv")]
    json: bool,
    /// Write the rows as CSV (one header row); `-` writes them to stdout.
    #[arg(long, value_name = "OUT.csv")]
    csv: Option<PathBuf>,
    /// The measures to compute (default: all six).
    #[arg(long, value_delimiter = ',', value_name = "dne,rfi,opc,opcr,slope,arc")]
    only: Vec<MeasureName>,
    /// DNE: percentage of the highest energy densities dropped.
    #[arg(long, default_value_t = Params::default().outliers)]
    outliers: f64,
    /// DNE: kappa threshold between concave (<=) and convex (>) faces.
    #[arg(long, default_value_t = Params::default().kappa, allow_negative_numbers = true)]
    kappa: f64,
    /// DNE and ARC: the faces zeroed at the boundary: vertex, leg or none.
    #[arg(long, default_value_t = Params::default().boundary)]
    boundary_discard: BoundaryDiscard,
    /// DNE: outlier quantile over all faces (c) or within convex and concave (s).
    #[arg(long, default_value_t = Params::default().scope)]
    oex: OutlierScope,
    /// RFI: radius of the alpha hull's empty discs, in molaR's scaled units (molaR 6.0's code
    /// default; its help says 0.06).
    #[arg(long, default_value_t = Params::default().alpha)]
    alpha: f64,
    /// OPC/OPCR: a patch counts with at least this many faces (when --min-area is 0).
    #[arg(long, default_value_t = Params::default().patches.min_faces)]
    min_faces: usize,
    /// OPC/OPCR: a patch counts when its area exceeds this fraction of the total (replaces
    /// --min-faces when positive).
    #[arg(long, default_value_t = Params::default().patches.min_area)]
    min_area: f64,
    /// OPC: rotation of the normals about +z in degrees, in [-360, 360].
    #[arg(long, default_value_t = Params::default().rotation, allow_negative_numbers = true)]
    rotation: f64,
    /// OPCR: number of rotations, 1..=360.
    #[arg(long, default_value_t = Params::default().steps)]
    steps: u32,
    /// OPCR: degrees between rotations, in (0, 360].
    #[arg(long, default_value_t = Params::default().step_size)]
    step_size: f64,
    /// Corrected variants of molaR quirks: size (true centroid size), kappa (three edges),
    /// lone-normal (a one-face vertex keeps its face's normal), slope (no rounding), or all.
    #[arg(long, value_delimiter = ',', value_parser = clap::builder::PossibleValuesParser::new(Fixes::NAMES))]
    fix: Vec<String>,
    /// Render per-face values instead of printing rows (one mesh; needs -o; no rows, so
    /// neither --json nor --csv).
    #[arg(long, value_enum, requires = "output", conflicts_with_all = ["json", "csv"])]
    map: Option<Map>,
    /// The map's output: .png (two views and a legend) or .ply (coloured mesh).
    #[arg(short, long, value_name = "OUT.png|OUT.ply", requires = "map")]
    output: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Map {
    Dne,
    Opc,
    Slope,
    Arc,
}

impl MeasureArgs {
    fn params(&self) -> Result<Params, MeasureError> {
        Ok(Params {
            outliers: self.outliers,
            kappa: self.kappa,
            boundary: self.boundary_discard,
            scope: self.oex,
            alpha: self.alpha,
            patches: PatchRule {
                min_faces: self.min_faces,
                min_area: self.min_area,
            },
            rotation: self.rotation,
            steps: self.steps,
            step_size: self.step_size,
            fixes: Fixes::named(&self.fix)?,
            ..Params::default()
        })
    }
}

/// Measures the meshes and prints or writes the rows; exit 2 when any mesh failed.
pub(crate) fn run(args: &MeasureArgs) -> anyhow::Result<()> {
    let params = args
        .params()
        .and_then(|p| p.validate().map(|()| p))
        .map_err(|e| nimbus::Error::Base(nimbus::Failure::Usage(format!("--{e}"))))?;
    let which: Vec<MeasureName> = if args.only.is_empty() {
        MeasureName::ALL.to_vec()
    } else {
        MeasureName::ALL
            .into_iter()
            .filter(|m| args.only.contains(m))
            .collect()
    };
    let files = collect_inputs(&args.meshes)?;
    if let (Some(kind), Some(out)) = (args.map, &args.output) {
        let [mesh] = files.as_slice() else {
            return Err(nimbus::Error::Base(nimbus::Failure::Usage(format!(
                "--map renders one mesh; got {} files",
                files.len()
            )))
            .into());
        };
        let kind = match kind {
            Map::Dne => MapKind::Dne,
            Map::Opc => MapKind::Opc,
            Map::Slope => MapKind::Slope,
            Map::Arc => MapKind::Arc,
        };
        write_map(mesh, kind, out, &params)?;
        status!("wrote {}", out.display());
        return Ok(());
    }
    if files.is_empty() {
        return Err(nimbus::Error::Base(nimbus::Failure::Usage(
            "no .ply, .obj, .stl or .off files found".into(),
        ))
        .into());
    }
    let bar = progress_bar(files.len());
    let started = std::time::Instant::now();
    let failed = AtomicUsize::new(0);
    let rows = measure_batch(&files, &params, &which, &|row| {
        report_row(&bar, row, &failed);
        bar.inc(1);
    });
    bar.finish_and_clear();
    detail!(
        "measured {} mesh{} in {:.2} s",
        rows.len(),
        if rows.len() == 1 { "" } else { "es" },
        started.elapsed().as_secs_f64()
    );
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else if args.csv.as_deref() == Some(std::path::Path::new("-")) {
        print!("{}", to_csv(&rows, &params, &which));
    } else if let Some(csv) = &args.csv {
        nimbus::files::write_file_atomic(csv, to_csv(&rows, &params, &which).as_bytes())
            .map_err(nimbus::Error::from)?;
        status!("wrote {} ({} rows)", csv.display(), rows.len());
    } else {
        print_table(&rows);
    }
    let failed = failed.load(Ordering::Relaxed);
    if failed > 0 {
        return Err(nimbus::Error::BatchFailed {
            failed,
            total: rows.len(),
        }
        .into());
    }
    Ok(())
}

/// A bar for batches of more than one mesh, hidden off a terminal and in CI.
fn progress_bar(n: usize) -> ProgressBar {
    let hidden = n < 2
        || !verbosity::status_on()
        || std::env::var_os("CI").is_some()
        || !std::io::IsTerminal::is_terminal(&std::io::stderr());
    let bar = if hidden {
        ProgressBar::with_draw_target(Some(n as u64), ProgressDrawTarget::hidden())
    } else {
        ProgressBar::new(n as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} meshes")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// Prints a failed mesh's error, a failed measure's error and each warning to stderr.
fn report_row(bar: &ProgressBar, row: &BatchRow, failed: &AtomicUsize) {
    match row {
        BatchRow::Failed { error, .. } => {
            failed.fetch_add(1, Ordering::Relaxed);
            bar.suspend(|| eprintln!("error: {error}"));
        }
        BatchRow::Measured(r) => bar.suspend(|| {
            for w in &r.warnings {
                status!("warning: {}: {w}", r.mesh.display());
            }
            for e in measure_errors(&r.measures) {
                status!("warning: {}: {e}", r.mesh.display());
            }
        }),
    }
}

/// A short human-readable summary per mesh (the binary's `println!`: a closed pipe ends
/// quietly, a full stdout is exit 1).
fn print_table(rows: &[BatchRow]) {
    for row in rows {
        let BatchRow::Measured(r) = row else {
            println!("{}: failed", row.mesh().display());
            continue;
        };
        let m = &r.measures;
        let mut parts = Vec::new();
        if let Some(d) = m.dne.as_ref().and_then(|o| o.value()) {
            parts.push(format!(
                "DNE {:.4} (convex {:.4}, concave {:.4})",
                d.total, d.convex, d.concave
            ));
        }
        if let Some(x) = m.rfi.as_ref().and_then(|o| o.value()) {
            parts.push(format!("RFI {:.5}", x.rfi));
        }
        if let Some(x) = m.opc.as_ref().and_then(|o| o.value()) {
            parts.push(format!("OPC {}", x.patches));
        }
        if let Some(x) = m.opcr.as_ref().and_then(|o| o.value()) {
            parts.push(format!("OPCR {:.2}", x.mean));
        }
        if let Some(x) = m.slope.as_ref().and_then(|o| o.value()) {
            parts.push(format!("slope {:.3}°", x.mean));
        }
        if let Some(x) = m.arc.as_ref().and_then(|o| o.value()) {
            parts.push(format!("ARC {:.4}", x.mean));
        }
        println!("{}: {}", r.mesh.display(), parts.join(", "));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Debug, Parser)]
    struct Measure {
        #[command(flatten)]
        args: MeasureArgs,
    }

    // The flags' defaults come from `Params::default()`; a flag added without one, or given a
    // literal default that drifts, shows here.
    #[test]
    fn flags_default_to_the_measure_defaults() {
        let parsed = Measure::try_parse_from(["measure", "molar.ply"]).map(|m| m.args.params());
        assert!(
            matches!(&parsed, Ok(Ok(p)) if *p == Params::default()),
            "{parsed:?}"
        );
    }
}
