//! Tooth-measure benchmark (harness = false, prints figures):
//!
//! - `one`: all six molaR measures of one ~10k-face tooth on one core (`molar-chlorocebus.ply`
//!   from `$NIMBUS_DATA/teeth`, default `../shared/data`), the median of 30 runs, split into
//!   topology + shared data and each measure; target ≤ 30 ms in total;
//! - `batch`: a directory of `TEETH` (default 1000) copies of that tooth, read and measured by
//!   the batch code on a 2-thread pool; target ≤ 20 s.
//!
//! Run `cargo bench --bench measure [-- one|batch]` (both by default).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use nimbus::measure::{self, MeasureName, Params, Surface};
use nimbus::mesh::{Topology, load_mesh};
use nimbus::pipeline::measure::{BatchRow, measure_batch};

#[path = "common/cpu.rs"]
mod cpu;
use cpu::cpu_time;

fn tooth_path() -> PathBuf {
    std::env::var_os("NIMBUS_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data"))
        .join("teeth/molar-chlorocebus.ply")
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn one(path: &Path) {
    let mesh = load_mesh(path).expect("tooth").mesh;
    let params = Params::default();
    let runs = 30;
    let mut total = Vec::new();
    let mut prep = Vec::new();
    let mut each: Vec<Vec<Duration>> = vec![Vec::new(); 6];
    let cpu0 = cpu_time();
    for _ in 0..runs {
        let t0 = Instant::now();
        let topology = Topology::new(&mesh);
        let surface = Surface::new(&mesh, &topology, params.fixes.size);
        let t1 = Instant::now();
        prep.push(t1 - t0);
        for (i, m) in MeasureName::ALL.iter().enumerate() {
            let t = Instant::now();
            let r = measure::measure(&surface, &params, &[*m]);
            std::hint::black_box(r);
            each[i].push(t.elapsed());
        }
        total.push(t0.elapsed());
    }
    let cpu = cpu_time()
        .zip(cpu0)
        .map(|(b, a)| ms(b - a) / f64::from(runs));
    println!(
        "one tooth ({} faces, {} vertices), one core, median wall time of {runs} runs:",
        mesh.face_count(),
        mesh.vertex_count()
    );
    println!("  topology + shared data  {:7.2} ms", ms(median(prep)));
    for (m, d) in MeasureName::ALL.iter().zip(each) {
        println!("  {:<22}  {:7.2} ms", m.as_str(), ms(median(d)));
    }
    println!(
        "  all six, total          {:7.2} ms   (target <= 30 ms)",
        ms(median(total))
    );
    if let Some(c) = cpu {
        println!("  all six, mean CPU time  {c:7.2} ms   (unaffected by other processes)");
    }
}

fn batch(path: &Path) {
    let n: usize = std::env::var("TEETH")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000);
    let dir = tempfile::tempdir().expect("temp dir");
    let bytes = std::fs::read(path).expect("tooth");
    for i in 0..n {
        let p = dir.path().join(format!("tooth-{i:04}.ply"));
        std::fs::write(&p, &bytes).expect("write copy");
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    let cpu0 = cpu_time();
    let t = Instant::now();
    let files = pool.install(|| {
        nimbus::pipeline::measure::collect_inputs(&[dir.path().to_path_buf()]).expect("walk")
    });
    let rows =
        pool.install(|| measure_batch(&files, &Params::default(), &MeasureName::ALL, &|_| {}));
    let elapsed = t.elapsed();
    let cpu = cpu_time().zip(cpu0).map(|(b, a)| (b - a).as_secs_f64());
    let ok = rows
        .iter()
        .filter(|r| matches!(r, BatchRow::Measured(_)))
        .count();
    assert_eq!(ok, n, "every copy measured");
    println!(
        "batch: {n} teeth in a directory, all six measures, files read, 2 threads: {:.2} s \
         ({:.1} ms per tooth; target <= 20 s)",
        elapsed.as_secs_f64(),
        ms(elapsed) / n as f64
    );
    if let Some(c) = cpu {
        println!(
            "  CPU time of both threads {c:.2} s ({:.1} ms per tooth)",
            c * 1e3 / n as f64
        );
    }
}

fn main() {
    let path = tooth_path();
    if !path.exists() {
        println!("SKIPPED: {} not found; set NIMBUS_DATA", path.display());
        return;
    }
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let all = args.is_empty();
    if all || args.iter().any(|a| a == "one") {
        one(&path);
    }
    if all || args.iter().any(|a| a == "batch") {
        batch(&path);
    }
}
