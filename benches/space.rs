//! 3-D against 2-D chaos game, same run, same machine: points per CPU-second for 8 and 32
//! random contractive maps at 1024x1024, one thread, orthographic and perspective cameras, with
//! and without fog. Issue 17's target: 3-D >= 0.6x the 2-D rate per core.
//!
//! Run: `cargo bench --bench space` (add `-- --quick` for fewer points). CPU time is read from
//! `/proc/self/stat`, so the ratio holds on a shared machine.

use std::time::Instant;

use glam::{DAffine2, DAffine3, DMat2, DMat3, DVec2, DVec3};
use nimbus::geom::camera::Camera;
use nimbus::geom::{Space, Space3};
use nimbus::render::{
    CameraView, ChaosJob, Fog, Histogram, NoProgress, PixelView, ViewWindow, run_chaos,
};
use nimbus::rng::WyRand;

#[path = "common/cpu.rs"]
mod cpu;
use cpu::cpu_time;

fn maps_2d(n: usize, seed: u64) -> Vec<DAffine2> {
    let mut r = WyRand::new(seed);
    let mut f = move || f64::from(r.next_f32());
    (0..n)
        .map(|_| {
            let rot = DMat2::from_angle(f() * std::f64::consts::TAU);
            let (sx, sy) = (0.35 + 0.3 * f(), 0.35 + 0.3 * f());
            let m = rot * DMat2::from_diagonal(DVec2::new(sx, sy));
            DAffine2::from_mat2_translation(m, DVec2::new(2.0 * f() - 1.0, 2.0 * f() - 1.0))
        })
        .collect()
}

fn maps_3d(n: usize, seed: u64) -> Vec<DAffine3> {
    let mut r = WyRand::new(seed);
    let mut f = move || f64::from(r.next_f32());
    (0..n)
        .map(|_| {
            let rot = DMat3::from_euler(glam::EulerRot::ZXZ, 6.3 * f(), 6.3 * f(), 6.3 * f());
            let s = DVec3::new(0.35 + 0.3 * f(), 0.35 + 0.3 * f(), 0.35 + 0.3 * f());
            let t = DVec3::new(2.0 * f() - 1.0, 2.0 * f() - 1.0, 2.0 * f() - 1.0);
            DAffine3::from_mat3_translation(rot * DMat3::from_diagonal(s), t)
        })
        .collect()
}

fn timed(run: impl FnOnce() -> Histogram, points: u64, side: u32) -> (f64, f64, f64) {
    let (c0, t0) = (cpu_time().unwrap_or_default().as_secs_f64(), Instant::now());
    let hist = run();
    let wall = t0.elapsed().as_secs_f64();
    let cpu = (cpu_time().unwrap_or_default().as_secs_f64() - c0).max(1e-9);
    let hit = 100.0 * hist.hit_pixels() as f64 / f64::from(side * side);
    (points as f64 / wall / 1e6, points as f64 / cpu / 1e6, hit)
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let points: u64 = if quick { 10_000_000 } else { 60_000_000 };
    let side = 1024u32;
    let uniform = |n: usize| vec![1.0 / n as f64; n];
    println!("2-D vs 3-D chaos game, {side}x{side}, 1 thread, {points} points per case");
    println!(
        "{:<5} {:<22} {:>9} {:>9} {:>6} {:>9}",
        "maps", "kernel", "wall M/s", "CPU M/s", "hit %", "vs 2-D"
    );
    for n in [8usize, 32] {
        let probabilities = uniform(n);
        let m2 = maps_2d(n, 7 + n as u64);
        let mut x = nimbus::geom::fixed_point(&m2[0]).unwrap_or(DVec2::ZERO);
        let (mut lo, mut hi) = (DVec2::splat(f64::MAX), DVec2::splat(f64::MIN));
        let mut r = WyRand::new(1);
        for i in 0..200_000 {
            x = m2[(r.next_u64() % n as u64) as usize].transform_point2(x);
            if i > 100 {
                (lo, hi) = (lo.min(x), hi.max(x));
            }
        }
        let view = ViewWindow::fit(lo, hi, 0.0, side, side);
        let job2 = ChaosJob {
            maps: &m2,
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
            threads: 1,
            colours: None,
        };
        let (w2, c2, hit2) = timed(|| run_chaos(&job2, &NoProgress).unwrap(), points, side);
        println!(
            "{n:<5} {:<22} {w2:>9.1} {c2:>9.1} {hit2:>6.1} {:>9}",
            "2-D", "1.00x"
        );

        let m3 = maps_3d(n, 11 + n as u64);
        let mut x = Space3::fixed_point(&m3[0]).unwrap_or(DVec3::ZERO);
        let mut sample = Vec::with_capacity(200_000);
        for i in 0..200_000 {
            x = m3[(r.next_u64() % n as u64) as usize].transform_point3(x);
            if i > 100 {
                sample.push(x);
            }
        }
        let (lo, hi) = sample
            .iter()
            .fold((DVec3::MAX, DVec3::MIN), |(a, b), p| (a.min(*p), b.max(*p)));
        let radius = 0.5 * (hi - lo).length();
        for (name, perspective, fog) in [
            ("3-D orthographic", false, false),
            ("3-D perspective", true, false),
            ("3-D perspective + fog", true, true),
        ] {
            // Fit the camera to the projected sample, as the 2-D view is fitted to the
            // attractor's box, so both kernels cover a similar share of the raster.
            let mut cam = Camera {
                target: 0.5 * (lo + hi),
                azimuth: 30.0,
                elevation: 20.0,
                distance: 3.0 * radius,
                fov: 0.0,
                width: 1.0,
            };
            let [right, up, forward] = cam.basis();
            let eye = cam.eye();
            let extent = sample.iter().fold(0.0f64, |e, p| {
                if perspective {
                    let q = *p - eye;
                    let z = q.dot(forward);
                    e.max(q.dot(right).abs() / z).max(q.dot(up).abs() / z)
                } else {
                    let q = *p - cam.target;
                    e.max(q.dot(right).abs()).max(q.dot(up).abs())
                }
            });
            if perspective {
                cam.fov = 2.0 * extent.atan().to_degrees();
            } else {
                cam.width = 2.0 * extent;
            }
            let job3 = ChaosJob {
                maps: &m3,
                probabilities: &probabilities,
                target: CameraView {
                    projection: cam.projection(side, side),
                    fog: fog.then_some(Fog {
                        reference: cam.distance - radius,
                        halving: radius,
                    }),
                    width: side,
                    height: side,
                },
                points,
                warmup: 32,
                seed: 3,
                frame: 0,
                threads: 1,
                colours: None,
            };
            let (w3, c3, hit3) = timed(|| run_chaos(&job3, &NoProgress).unwrap(), points, side);
            println!(
                "{n:<5} {name:<22} {w3:>9.1} {c3:>9.1} {hit3:>6.1} {:>8.2}x",
                c3 / c2
            );
        }
    }
}
