//! Chaos-game kernel benchmark: points per second, wall and CPU time, for 8 and 32 maps,
//! 1024² and 4096² histograms, uniform and weighted selection, 1 and 2 threads, grey (counts)
//! and colour (counts and colour sums, issue 13). Each colour case runs right after its grey
//! case and prints the ratio of their CPU rates (targets: >= 0.6 at 1024², >= 0.5 at 4096², one
//! thread); with several runs, the median of the per-pair ratios and their range.
//!
//! Run: `cargo bench --bench chaos` (add `-- --quick` for fewer points, `-- --ratios` for the
//! one-thread uniform cases only, five alternating runs each with medians, `-- --side 4096` for
//! one histogram size (any N: 2048 places the binning threshold, 16384 is a poster), `-- --maps
//! N`, `-- --threads N` and `-- --points P` to narrow the cases, `-- --repeat N` for N runs per
//! case, `-- --verbose` for every run's rates, `-- --same-size-frames` to time each run after an
//! untimed one of the same size, as an animation's frames follow each other). CPU time is read from
//! `/proc/self/stat` (user + system, all threads), so on a shared machine the CPU figure is the
//! one that compares across runs.

use std::time::Instant;

use glam::{DAffine2, DMat2, DVec2};
use nimbus::geom::ColourMap;
use nimbus::render::{ChaosJob, NoProgress, PixelView, ViewWindow, run_chaos};
use nimbus::rng::WyRand;

#[path = "common/cpu.rs"]
mod cpu;
use cpu::cpu_time;

/// `n` random contractive maps: rotation, scales in 0.35..0.65, a little shear, spread
/// translations, so the attractor covers the view.
fn random_maps(n: usize, seed: u64) -> Vec<DAffine2> {
    let mut r = WyRand::new(seed);
    let mut f = move || f64::from(r.next_f32());
    (0..n)
        .map(|_| {
            let angle = f() * std::f64::consts::TAU;
            let (sx, sy) = (0.35 + 0.3 * f(), 0.35 + 0.3 * f());
            let shear = 0.2 * (f() - 0.5);
            let rot = DMat2::from_angle(angle);
            let m = rot * DMat2::from_cols(DVec2::new(sx, 0.0), DVec2::new(shear, sy));
            DAffine2::from_mat2_translation(m, DVec2::new(2.0 * f() - 1.0, 2.0 * f() - 1.0))
        })
        .collect()
}

/// One run's rates (M points per wall second and per CPU second) and hit percentage.
struct Run {
    wall: f64,
    cpu: f64,
    hit: f64,
}

fn measure(job: &ChaosJob<'_>, points: u64) -> Run {
    let (c0, t0) = (cpu_time().unwrap_or_default().as_secs_f64(), Instant::now());
    let hist = run_chaos(job, &NoProgress).expect("benchmark render");
    let wall = t0.elapsed().as_secs_f64();
    let cpu = (cpu_time().unwrap_or_default().as_secs_f64() - c0).max(1e-9);
    let side = f64::from(job.target.width) * f64::from(job.target.height);
    Run {
        wall: points as f64 / wall / 1e6,
        cpu: points as f64 / cpu / 1e6,
        hit: 100.0 * hist.hit_pixels() as f64 / side,
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let k = v.len() / 2;
    if v.len() % 2 == 1 {
        v[k]
    } else {
        0.5 * (v[k - 1] + v[k])
    }
}

fn min_max(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), &x| (lo.min(x), hi.max(x)))
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    // `--ratios`: only the one-thread uniform cases, grey then colour (the targets).
    let ratios = std::env::args().any(|a| a == "--ratios");
    // `--side N`: only the N x N histograms.
    let args: Vec<String> = std::env::args().collect();
    let only_side: Option<u32> = args
        .iter()
        .position(|a| a == "--side")
        .and_then(|i| args.get(i + 1)?.parse().ok());
    // `--repeat N`: N alternating grey/colour runs per case, medians printed (default 5 with
    // `--ratios`, else 1).
    let repeat: usize = args
        .iter()
        .position(|a| a == "--repeat")
        .and_then(|i| args.get(i + 1)?.parse().ok())
        .unwrap_or(if ratios { 5 } else { 1 })
        .max(1);
    // `--verbose`: every run's rates.
    let verbose = args.iter().any(|a| a == "--verbose");
    let same_size = args.iter().any(|a| a == "--same-size-frames");
    // `--points N`: points per case.
    let points: u64 = args
        .iter()
        .position(|a| a == "--points")
        .and_then(|i| args.get(i + 1)?.parse::<f64>().ok())
        .map_or(if quick { 10_000_000 } else { 60_000_000 }, |p| p as u64);
    // `--maps N`: only the N-map cases (8 or 32).
    let only_maps: Option<usize> = args
        .iter()
        .position(|a| a == "--maps")
        .and_then(|i| args.get(i + 1)?.parse().ok());
    // `--threads N`: only the N-thread cases.
    let only_threads: Option<usize> = args
        .iter()
        .position(|a| a == "--threads")
        .and_then(|i| args.get(i + 1)?.parse().ok());
    println!("chaos-game kernel: {points} points per case; M points/s (wall) and per CPU-second");
    println!(
        "{:<5} {:<11} {:<9} {:>7} {:<7} {:>10} {:>10} {:>8} {:>17}",
        "maps",
        "histogram",
        "select",
        "threads",
        "mode",
        "wall M/s",
        "CPU M/s",
        "hit %",
        "colour/grey"
    );
    for &n in &[8usize, 32] {
        if only_maps.is_some_and(|m| m != n) {
            continue;
        }
        let maps = random_maps(n, 7 + n as u64);
        // Fit the view to a sample of the attractor.
        let probe = nimbus::geom::fixed_point(&maps[0]).unwrap_or(DVec2::ZERO);
        let (mut lo, mut hi, mut x) = (DVec2::splat(f64::MAX), DVec2::splat(f64::MIN), probe);
        let mut r = WyRand::new(1);
        for i in 0..200_000 {
            x = maps[(r.next_u64() % n as u64) as usize].transform_point2(x);
            if i > 100 {
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        // `--side N` runs any size (2048 to find the binning threshold, 16384 for a poster).
        let sides = only_side.map_or(vec![1024u32, 4096], |s| vec![s]);
        for &side in &sides {
            let view = ViewWindow::fit(lo, hi, 0.0, side, side);
            for weighted in [false, true] {
                if ratios && weighted {
                    continue;
                }
                let probabilities: Vec<f64> = if weighted {
                    (0..n).map(|i| 1.0 + (i % 4) as f64).collect()
                } else {
                    vec![1.0; n]
                };
                let total: f64 = probabilities.iter().sum();
                let probabilities: Vec<f64> = probabilities.iter().map(|p| p / total).collect();
                // Colours spread over the cube, blend 0.5: what a colour scene asks of the kernel.
                let colours: Vec<ColourMap> = (0..n)
                    .map(|i| {
                        let c = [i % 2, (i / 2) % 2, (i / 4) % 2].map(|b| b as f64);
                        ColourMap::new(c, 0.5)
                    })
                    .collect();
                for threads in [1usize, 2] {
                    if (ratios && threads > 1) || only_threads.is_some_and(|t| t != threads) {
                        continue;
                    }
                    let job = |colour: bool| ChaosJob {
                        maps: &maps,
                        probabilities: &probabilities,
                        target: PixelView {
                            world_to_pixel: view.world_to_pixel(side, side),
                            width: side,
                            height: side,
                        },
                        points,
                        warmup: 32,
                        seed: 3,
                        frame: 0,
                        threads,
                        colours: colour.then_some(colours.as_slice()),
                    };
                    // Grey and colour alternate, so a slow spell of a shared machine hits both.
                    let mut grey = Vec::new();
                    let mut colour = Vec::new();
                    for _ in 0..repeat {
                        // `--same-size-frames`: every run twice in a row, the second timed, as
                        // in an animation whose frames reuse the previous frame's buffers.
                        for c in [false, true] {
                            if same_size {
                                measure(&job(c), points);
                            }
                            let run = measure(&job(c), points);
                            if c { colour.push(run) } else { grey.push(run) }
                        }
                        if verbose {
                            let (g, c) = (&grey[grey.len() - 1], &colour[colour.len() - 1]);
                            println!("  run: grey {:.1}, colour {:.1} M/s CPU", g.cpu, c.cpu);
                        }
                    }
                    let mut per_run: Vec<f64> = grey
                        .iter()
                        .zip(&colour)
                        .map(|(g, c)| c.cpu / g.cpu)
                        .collect();
                    for (mode, runs) in [("grey", &grey), ("colour", &colour)] {
                        let ratio = if mode == "colour" {
                            let (lo, hi) = min_max(&per_run);
                            let m = median(&mut per_run);
                            if repeat > 1 {
                                format!("{m:.2} ({lo:.2}-{hi:.2})")
                            } else {
                                format!("{m:.2}")
                            }
                        } else {
                            String::new()
                        };
                        println!(
                            "{:<5} {:<11} {:<9} {:>7} {:<7} {:>10.1} {:>10.1} {:>8.1} {:>17}",
                            n,
                            format!("{side}x{side}"),
                            if weighted { "weighted" } else { "uniform" },
                            threads,
                            mode,
                            median(&mut runs.iter().map(|r| r.wall).collect::<Vec<_>>()),
                            median(&mut runs.iter().map(|r| r.cpu).collect::<Vec<_>>()),
                            runs[0].hit,
                            ratio
                        );
                    }
                }
            }
        }
    }
}
