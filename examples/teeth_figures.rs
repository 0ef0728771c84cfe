//! Regenerates the figures of the comparison on the real teeth (`docs/segmentation.md`): the
//! paper's runs of all four algorithms on both shared scans, plus the angular-distance runs.
//!
//!     cargo run --release --example teeth_figures -- OUT_DIR
//!
//! The scans are read from `$NIMBUS_DATA/teeth` (default `../shared/data/teeth`). The figures
//! are not committed: the scans are licensed differently from nimbus (see their README), and
//! renders of them are derived material.

use std::path::{Path, PathBuf};

use nimbus::pipeline::run_jobs;
use nimbus::scene::{Finite, JobSpec, MethodName, SegmentCount};
use nimbus::segment::Distance;
use nimbus::segment::bottom_up::Score;
use nimbus::segment::lloyd::Init;

fn jobs(mesh: &str) -> Vec<JobSpec> {
    let job = |method| JobSpec::new(mesh, method);
    let mut v = vec![
        JobSpec {
            threshold: Some(Finite(0.01)),
            ..job(MethodName::BottomUp)
        },
        JobSpec {
            k: Some(SegmentCount(10)),
            score: Some(Score::PlaneFit),
            ..job(MethodName::BottomUp)
        },
        JobSpec {
            k: Some(SegmentCount(6)),
            ..job(MethodName::Watershed)
        },
        JobSpec {
            k: Some(SegmentCount(6)),
            smoothing: Some(10),
            ..job(MethodName::Watershed)
        },
    ];
    for k in [10, 20] {
        for d in [Distance::Geometric, Distance::Geodesic, Distance::Angular] {
            v.push(JobSpec {
                k: Some(SegmentCount(k)),
                distance: Some(d),
                ..job(MethodName::TopDown)
            });
        }
    }
    for n in [1, 4] {
        v.push(JobSpec {
            k: Some(SegmentCount(10)),
            iterations: Some(n),
            ..job(MethodName::Lloyd)
        });
    }
    v.push(JobSpec {
        k: Some(SegmentCount(10)),
        distance: Some(Distance::Angular),
        init: Some(Init::Farthest),
        ..job(MethodName::Lloyd)
    });
    v
}

fn main() {
    let Some(out) = std::env::args().nth(1).map(PathBuf::from) else {
        eprintln!("usage: cargo run --release --example teeth_figures -- OUT_DIR");
        std::process::exit(2);
    };
    let data = std::env::var_os("NIMBUS_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data"));
    let teeth = data.join("teeth");
    for scan in ["molar-chlorocebus.ply", "ex_tooth1.ply"] {
        if !teeth.join(scan).is_file() {
            eprintln!("{} not found: set NIMBUS_DATA", teeth.join(scan).display());
            std::process::exit(2);
        }
        let dir = out.join(scan.trim_end_matches(".ply"));
        let checked: Result<Vec<_>, _> =
            jobs(scan).into_iter().map(|j| j.resolve(&teeth)).collect();
        let run = checked
            .map_err(nimbus::Error::from)
            .and_then(|jobs| run_jobs(&jobs, &dir));
        match run {
            Ok(reports) => {
                for r in reports {
                    println!(
                        "{scan}: {} -> {} segments ({:.1} ms)",
                        r.tag,
                        r.segments,
                        r.runtime.as_secs_f64() * 1e3
                    );
                }
            }
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(1);
            }
        }
    }
}
