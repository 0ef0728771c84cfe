//! One frame split across machines (issue 25's targets), whole `nimbus` processes:
//!
//! - a 4096² frame of 1e10 points rendered as 16 `--points-shard` parts costs, over all the
//!   parts, within 3 % of the CPU of one `render --frame` (the chunks are not redrawn; what is
//!   added is each part's setup, histogram and compression);
//! - `nimbus merge` of the 16 parts takes under 10 % of one part's render time;
//! - how well parts compress: a dense 2-D frame (`scenes/cumulonimbus.ron`, the cloud alone)
//!   and a sparse 3-D one (`scenes/cumulus-3d.ron`).
//!
//! Run: `cargo bench --bench farm` (1e10 points: about 130 CPU-seconds for each of the two runs
//! of the 2-D frame); `-- --points 1e9` for a quicker run, `-- --parts N`, `-- --threads T`.
//! CPU is the children's user + system time from `getrusage(RUSAGE_CHILDREN)`, which holds on a
//! shared machine; the wall times need a quiet one (the load average is printed).
//!
//! The parts and the single run are minutes apart, and on a virtual machine the host's load
//! moves a memory-bound chaos game's CPU time by tens of per cent between them. So the bench
//! also runs, right after part 1, a single render of exactly part 1's chunks (the same random
//! streams, hence the same points), and an empty part: a part's own cost beside its chunks is
//! their difference, measured back to back, and the empty part is the fixed floor.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

#[path = "common/children.rs"]
mod children;
use children::children_cpu;

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

/// Runs nimbus with `args`: (CPU seconds, wall seconds).
fn nimbus(args: &[&str]) -> (f64, f64) {
    let (c0, t0) = (children_cpu(), Instant::now());
    let status = Command::new(env!("CARGO_BIN_EXE_nimbus"))
        .args(args)
        .arg("-q")
        .status()
        .expect("run nimbus");
    assert!(status.success(), "nimbus {args:?} failed");
    (children_cpu() - c0, t0.elapsed().as_secs_f64())
}

struct Options {
    points: String,
    parts: usize,
    threads: String,
}

fn options() -> Options {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str, default: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
            .unwrap_or_else(|| default.into())
    };
    Options {
        points: value("--points", "1e10"),
        parts: value("--parts", "16").parse().expect("--parts N"),
        threads: value("--threads", "2"),
    }
}

/// A bundled scene with its canvas replaced by a `4096²` cloud alone at supersample 1.
fn poster_scene(dir: &Path, name: &str, canvas: &str) -> PathBuf {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(name),
    )
    .expect("the bundled scene");
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("canvas:"))
        .expect("a canvas line");
    let text = text.replace(
        line,
        &format!("    canvas: ({canvas}size: (4096, 4096), supersample: 1, layout: \"cloud\"),"),
    );
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// One scene's run: the whole frame, its parts, their merge; prints the figures.
fn split(dir: &Path, scene: &Path, o: &Options, whole: bool) {
    let s = scene.to_str().unwrap();
    let frame = [
        "--frame",
        "48",
        "--iterations",
        &o.points,
        "--threads",
        &o.threads,
    ];
    let stem = scene.file_stem().unwrap().to_str().unwrap();
    let single_dir = dir.join(format!("{stem}-single"));
    let parts_dir = dir.join(format!("{stem}-parts"));
    println!(
        "{stem}: 4096x4096, {} points, {} parts, {} threads",
        o.points, o.parts, o.threads
    );
    let single = whole.then(|| {
        let out = single_dir.to_str().unwrap();
        nimbus(&[&["render", s, "-o", out][..], &frame].concat())
    });
    let mut parts = Vec::new();
    let mut same_chunks = None;
    for i in 1..=o.parts {
        let shard = format!("{i}/{}", o.parts);
        let out = parts_dir.to_str().unwrap();
        parts.push(nimbus(
            &[
                &["render", s, "-o", out, "--points-shard", &shard][..],
                &frame,
            ]
            .concat(),
        ));
        if i == 1 && whole {
            same_chunks = Some(single_of_part_one(dir, s, o));
        }
    }
    let merged = dir.join(format!("{stem}-merged.png"));
    let merge = nimbus(&[
        "merge",
        parts_dir.to_str().unwrap(),
        "-o",
        merged.to_str().unwrap(),
    ]);
    let part_cpu: f64 = parts.iter().map(|p| p.0).sum();
    let mean_part = (
        part_cpu / o.parts as f64,
        parts.iter().map(|p| p.1).sum::<f64>() / o.parts as f64,
    );
    if let Some((points, cpu)) = same_chunks {
        let part = parts[0].0;
        println!(
            "  part 1 beside one render of its {points} points (which also tone-maps and writes \
             a PNG): {part:.2} s CPU against {cpu:.2} s ({:+.2} %)",
            (part / cpu - 1.0) * 100.0
        );
        let empty_dir = dir.join(format!("{stem}-empty"));
        let empty = nimbus(&[
            "render",
            s,
            "-o",
            empty_dir.to_str().unwrap(),
            "--frame",
            "48",
            "--iterations",
            "1",
            "--points-shard",
            &format!("1/{}", o.parts.max(2)),
            "--threads",
            &o.threads,
        ]);
        println!(
            "  an empty part:   {:8.2} s CPU (start-up, scene, an untouched histogram, its file)",
            empty.0
        );
    }
    if let Some((cpu, wall)) = single {
        println!("  single render:   {cpu:8.2} s CPU, {wall:7.2} s wall");
        println!(
            "  {} parts:        {part_cpu:8.2} s CPU in all ({:+.2} % of the single run's)",
            o.parts,
            (part_cpu / cpu - 1.0) * 100.0
        );
        let png = single_dir.join(format!("{stem}_00048.png"));
        let same = std::fs::read(png).unwrap() == std::fs::read(&merged).unwrap();
        println!("  merged PNG identical to the single run's: {same}");
    }
    println!(
        "  one part (mean): {:8.2} s CPU, {:7.2} s wall",
        mean_part.0, mean_part.1
    );
    println!(
        "  merge:           {:8.2} s CPU ({:.1} % of a part's), {:7.2} s wall ({:.1} % of a part's)",
        merge.0,
        merge.0 / mean_part.0 * 100.0,
        merge.1,
        merge.1 / mean_part.1 * 100.0
    );
    let bytes: u64 = std::fs::read_dir(&parts_dir)
        .unwrap()
        .filter_map(|e| e.ok()?.metadata().ok())
        .map(|m| m.len())
        .sum();
    // In memory a part is 4 bytes a cell (grey counts) or 4 + 24 (colour: count and three u64
    // sums), as a single run's merged histogram holds it.
    let colour = std::fs::read(parts_dir.join(format!("{stem}_00048.part-1-of-{}.nhist", o.parts)))
        .map(|b| String::from_utf8_lossy(&b[..b.len().min(1 << 16)]).contains("\"colour\":true"))
        .unwrap_or(false);
    let raw = 4096u64 * 4096 * if colour { 28 } else { 4 } * o.parts as u64;
    println!(
        "  parts on disk:   {:.1} MiB for {:.1} MiB of {} histograms: {:.1}x smaller",
        bytes as f64 / f64::from(1 << 20),
        raw as f64 / f64::from(1 << 20),
        if colour { "colour" } else { "grey" },
        raw as f64 / bytes as f64
    );
}

/// The points of a chunk (`nimbus_render::render::CHUNK_POINTS`).
const CHUNK_POINTS: u64 = 1 << 18;

/// A single render of exactly part 1's chunks (0..k: the same random streams, so the same
/// points): (its point count, its CPU seconds).
fn single_of_part_one(dir: &Path, scene: &str, o: &Options) -> (u64, f64) {
    let points: f64 = o.points.parse().expect("--points is a number");
    let chunks = (points as u64).div_ceil(CHUNK_POINTS);
    // Part 1 of N draws chunks 0..chunks/N (`ChunkShare::chunks`).
    let own = (chunks / o.parts as u64 * CHUNK_POINTS).min(points as u64);
    let out = dir.join("same-chunks");
    let n = own.to_string();
    let (cpu, _) = nimbus(&[
        "render",
        scene,
        "-o",
        out.to_str().unwrap(),
        "--frame",
        "48",
        "--iterations",
        &n,
        "--threads",
        &o.threads,
    ]);
    (own, cpu)
}

fn main() {
    let o = options();
    let dir = tempfile::tempdir().unwrap();
    println!("load average before: {}", load_average());
    let dense = poster_scene(dir.path(), "cumulonimbus.ron", "");
    split(dir.path(), &dense, &o, true);
    let sparse = poster_scene(
        dir.path(),
        "cumulus-3d.ron",
        "background: \"#3d6fa3\", foreground: \"#ffffff\", ",
    );
    let sparse_options = Options {
        points: format!("{}", o.points.parse::<f64>().unwrap_or(1e10) / 100.0),
        parts: o.parts,
        threads: o.threads.clone(),
    };
    split(dir.path(), &sparse, &sparse_options, false);
    println!("load average after: {}", load_average());
}
