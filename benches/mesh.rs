//! Mesh benchmarks (harness = false, prints figures):
//! - load + topology of a 1M-face binary PLY (target < 1 s),
//! - a 1024×1024 render of a 100k-face mesh (target < 100 ms).
//!
//! Run with `cargo bench --bench mesh`. Meshes are generated into a temporary directory.
//! Each figure is the median wall time and the mean process CPU time (both threads) per call;
//! on a shared machine the CPU figure is the steadier one.

use std::time::{Duration, Instant};

use nimbus::mesh::{DualGraph, PlyWriteOptions, Topology, load_mesh, orient, shapes, write_ply};
use nimbus::render::mesh::{MeshScene, MeshStyle, RenderSettings, View};

#[path = "common/cpu.rs"]
mod cpu;
use cpu::cpu_time;

/// Timing of `runs` calls: the median wall time and the mean CPU time per call.
struct Timing {
    wall: Duration,
    cpu: Option<Duration>,
}

impl std::fmt::Display for Timing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:7.1} ms wall", self.wall.as_secs_f64() * 1e3)?;
        if let Some(c) = self.cpu {
            write!(f, ", {:7.1} ms CPU", c.as_secs_f64() * 1e3)?;
        }
        Ok(())
    }
}

fn median<T>(runs: usize, mut f: impl FnMut() -> T) -> Timing {
    let cpu0 = cpu_time();
    let mut times: Vec<Duration> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(f());
            t.elapsed()
        })
        .collect();
    let cpu = cpu_time().zip(cpu0).map(|(b, a)| (b - a) / runs as u32);
    times.sort();
    Timing {
        wall: times[runs / 2],
        cpu,
    }
}

fn ms(t: Timing) -> String {
    t.to_string()
}

fn main() {
    let dir = tempfile::tempdir().expect("temp dir");
    // 708 × 707 cells, two triangles each: 1,001,112 faces on a wavy height field.
    let big = shapes::grid(708, 707, |x, y| (x * 0.05).sin() * (y * 0.07).cos() * 8.0);
    let path = dir.path().join("big.ply");
    write_ply(&path, &big, &PlyWriteOptions::default()).expect("write");
    let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    println!(
        "1M-face binary PLY: {} vertices, {} faces, {:.1} MB",
        big.vertex_count(),
        big.face_count(),
        bytes as f64 / 1e6
    );
    let load = median(5, || load_mesh(&path).expect("load"));
    let mesh = load_mesh(&path).expect("load").mesh;
    let topo = median(5, || Topology::new(&mesh));
    let t = Topology::new(&mesh);
    let both = median(5, || {
        let m = load_mesh(&path).expect("load").mesh;
        Topology::new(&m)
    });
    let dual = median(5, || DualGraph::new(&mesh, &t));
    let orient = median(5, || orient::analyze(&mesh, &t));
    println!("  load_mesh            {}", ms(load));
    println!("  Topology::new        {}", ms(topo));
    println!("  load + topology      {}  (target < 1000 ms)", ms(both));
    println!("  DualGraph::new       {}", ms(dual));
    println!("  orient::analyze      {}", ms(orient));

    // 224 × 224 cells: 100,352 faces.
    let mid = shapes::grid(224, 224, |x, y| (x * 0.15).sin() * (y * 0.11).cos() * 6.0);
    let topo = Topology::new(&mid);
    let scene = MeshScene::new(&mid, &topo, &MeshStyle::default()).expect("scene");
    println!("render 1024x1024, {} faces, iso view:", mid.face_count());
    for ss in [1, 2, 3] {
        let settings = RenderSettings {
            supersample: ss,
            ..Default::default()
        };
        let d = median(7, || scene.render(View::ISO, 1024, 1024, &settings));
        println!("  supersample {ss}        {}  (target < 100 ms)", ms(d));
    }
    let sphere = shapes::icosphere(6);
    let st = Topology::new(&sphere);
    let plain = MeshScene::new(&sphere, &st, &MeshStyle::default()).expect("scene");
    let d = median(7, || {
        plain.render(View::ISO, 1024, 1024, &RenderSettings::default())
    });
    println!(
        "  icosphere {} faces, plain, supersample 2: {}",
        sphere.face_count(),
        ms(d)
    );
    let labels: Vec<u32> = (0..sphere.face_count() as u32).map(|f| f / 4096).collect();
    let style = MeshStyle {
        labels: Some(&labels),
        ..Default::default()
    };
    let scene = MeshScene::new(&sphere, &st, &style).expect("scene");
    let d = median(7, || {
        scene.render(View::ISO, 1024, 1024, &RenderSettings::default())
    });
    println!(
        "  icosphere {} faces, {} segments, supersample 2: {}",
        sphere.face_count(),
        labels.last().map_or(0, |l| l + 1),
        ms(d)
    );
}
