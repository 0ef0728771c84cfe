//! Segmentation benchmark (harness = false, prints tables):
//!
//! - `psb`: every algorithm on the 19 meshes of `$NIMBUS_DATA/psb` (default `../shared/data`)
//!   with k = the mode of the human segment counts (ties to the smaller), scored against all
//!   humans with the benchmark's metrics; mean per category and overall, plus runtime;
//! - `speed`: segmentation times on the shared molar (10k faces) and its √3-subdivisions
//!   (90k, 810k faces), loading and topology reported separately;
//! - `pick`: the top-down first pick, sampled estimate against the exact minimiser;
//! - `seeds`: the seeded methods (Lloyd, random and k-means++ starts) over `SEEDS` seeds
//!   (default 10): the spread of their PSB Rand index error (not run by default).
//!
//! Run `cargo bench --bench segment [-- psb|speed|pick ...]` (all three by default).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use nimbus::mesh::{Mesh, Topology, load_mesh, read_seg, synthetic};
use nimbus::segment::angular::AngularWeights;
use nimbus::segment::bottom_up::{BottomUpParams, Score};
use nimbus::segment::lloyd::{Centre, Init, LloydParams};
use nimbus::segment::metrics::{EvalMesh, RandIndex, Scores, mean_scores, rand_error};
use nimbus::segment::top_down::{self, TopDownParams};
use nimbus::segment::watershed::{CurvatureEstimate, Height, MarkerRule, WatershedParams};
use nimbus::segment::{Distance, Method, SegmentMesh};

fn data_dir() -> PathBuf {
    std::env::var_os("NIMBUS_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data"))
}

/// An experiment override: environment variable `name` parsed as `T` (absent or unparsable:
/// `None`, so the library default applies).
fn env<T: std::str::FromStr>(name: &str) -> Option<T> {
    std::env::var(name).ok().and_then(|v| v.parse().ok())
}

/// Watershed defaults, with `WS_SMOOTH`, `WS_MORPH`, `WS_MIN` overrides for experiments,
/// `WS_CURV` / `WS_FLOOD` for the markers' / the flood's curvature (`tensor`, or the number of
/// rings of the quadric fit), `WS_PERSIST` (the persistence rule's smallest part; 0: the
/// threshold rule), `WS_HEIGHT` (`mean` or `k2`) and `WS_MERGE=1`.
fn watershed_params(k: usize) -> WatershedParams {
    let num = env::<f64>;
    let curv = |n: &str| {
        std::env::var(n).ok().map(|v| match v.parse::<usize>() {
            Ok(r) => CurvatureEstimate::Quadric(r),
            Err(_) => CurvatureEstimate::Tensor,
        })
    };
    let d = WatershedParams::default();
    WatershedParams {
        curvature: curv("WS_CURV").unwrap_or(d.curvature),
        flood_curvature: curv("WS_FLOOD").or(d.flood_curvature),
        k: Some(k),
        smoothing: num("WS_SMOOTH").map_or(d.smoothing, |v| v as usize),
        morphology: num("WS_MORPH").map_or(d.morphology, |v| v as usize),
        min_marker: num("WS_MIN").unwrap_or(d.min_marker),
        merge: num("WS_MERGE").map_or(d.merge, |v| v != 0.0),
        height: match std::env::var("WS_HEIGHT").as_deref() {
            Ok("mean") => Height::Mean,
            Ok("k2") => Height::MinCurvature,
            _ => d.height,
        },
        markers: match (num("WS_PERSIST"), d.markers) {
            (Some(v), _) if v <= 0.0 => MarkerRule::Threshold,
            (Some(v), _) => MarkerRule::Persistence { min_area: v },
            (None, m) => m,
        },
        ..d
    }
}

/// Angular-distance defaults, with `ANG_DELTA`, `ANG_CONVEX` overrides for experiments.
fn angular_weights() -> AngularWeights {
    let d = AngularWeights::default();
    AngularWeights {
        delta: env("ANG_DELTA").unwrap_or(d.delta),
        convex: env("ANG_CONVEX").unwrap_or(d.convex),
    }
}

/// Top-down defaults, with `TD_EXACT` (exact first pick up to this many faces), `TD_SAMPLES`
/// and `TD_CANDIDATES` overrides for experiments.
fn top_down_params(k: usize, distance: Distance) -> TopDownParams {
    let d = TopDownParams::new(k, distance);
    TopDownParams {
        exact_max_faces: env("TD_EXACT").unwrap_or(d.exact_max_faces),
        samples: env("TD_SAMPLES").unwrap_or(d.samples),
        candidates: env("TD_CANDIDATES").unwrap_or(d.candidates),
        ..d
    }
}

/// Lloyd defaults, with `LL_INIT` (random, kmeans++, farthest), `LL_CENTRE` (inner, snap) and
/// `LL_N` (rounds) overrides for experiments.
fn lloyd_params(k: usize, distance: Distance) -> LloydParams {
    let d = LloydParams::new(k, distance);
    LloydParams {
        init: env("LL_INIT").unwrap_or(d.init),
        centre: env("LL_CENTRE").unwrap_or(d.centre),
        iterations: env("LL_N").unwrap_or(d.iterations),
        ..d
    }
}

/// The algorithms compared, by name, for a target k.
fn methods(k: usize) -> Vec<(&'static str, Method)> {
    vec![
        (
            "bottom-up normal",
            Method::BottomUp(BottomUpParams {
                k: Some(k),
                ..Default::default()
            }),
        ),
        (
            "bottom-up plane-fit",
            Method::BottomUp(BottomUpParams {
                k: Some(k),
                score: Score::PlaneFit,
                ..Default::default()
            }),
        ),
        (
            "top-down geometric",
            Method::TopDown(top_down_params(k, Distance::Geometric)),
        ),
        (
            "top-down geodesic",
            Method::TopDown(top_down_params(k, Distance::Geodesic)),
        ),
        (
            "top-down angular",
            Method::TopDown(top_down_params(k, Distance::Angular)),
        ),
        ("watershed", Method::Watershed(watershed_params(k))),
        (
            "lloyd geometric",
            Method::Lloyd(lloyd_params(k, Distance::Geometric)),
        ),
        (
            "lloyd geodesic",
            Method::Lloyd(lloyd_params(k, Distance::Geodesic)),
        ),
        (
            "lloyd angular",
            Method::Lloyd(lloyd_params(k, Distance::Angular)),
        ),
    ]
}

const CATEGORIES: [(u32, &str); 19] = [
    (1, "Human"),
    (21, "Cup"),
    (41, "Glasses"),
    (61, "Airplane"),
    (81, "Ant"),
    (101, "Chair"),
    (121, "Octopus"),
    (141, "Table"),
    (161, "Teddy"),
    (181, "Hand"),
    (201, "Plier"),
    (221, "Fish"),
    (241, "Bird"),
    (281, "Armadillo"),
    (301, "Bust"),
    (321, "Mech"),
    (341, "Bearing"),
    (361, "Vase"),
    (381, "Fourleg"),
];

/// The mode of the human segment counts (ties to the smaller).
fn mode_k(humans: &[Vec<u32>]) -> usize {
    let mut counts = std::collections::BTreeMap::new();
    for h in humans {
        let k = h.iter().max().map_or(0, |&m| m as usize + 1);
        *counts.entry(k).or_insert(0) += 1;
    }
    let best = counts.values().copied().max().unwrap_or(0);
    counts
        .iter()
        .find(|&(_, &c)| c == best)
        .map_or(1, |(&k, _)| k)
}

fn load_psb(dir: &Path, id: u32) -> (Mesh, Vec<Vec<u32>>) {
    let mesh = load_mesh(&dir.join(format!("off/{id}.off")))
        .expect("PSB mesh")
        .mesh;
    let mut humans = Vec::new();
    for n in 0.. {
        let p = dir.join(format!("seg/{id}/{id}_{n}.seg"));
        if !p.exists() {
            break;
        }
        humans.push(read_seg(&p, mesh.face_count()).expect("human seg"));
    }
    (mesh, humans)
}

fn psb(filter: Option<&str>) {
    let dir = data_dir().join("psb");
    if !dir.is_dir() {
        println!("psb: {} not found, skipped", dir.display());
        return;
    }
    let names: Vec<&str> = methods(2).iter().map(|(n, _)| *n).collect();
    let mut per_method: Vec<Vec<Scores>> = vec![Vec::new(); names.len()];
    let mut time = vec![Duration::ZERO; names.len()];
    println!("\n## PSB (19 meshes, k = mode of the human counts), 1 - RI per category\n");
    print!("| category | k |");
    for n in &names {
        print!(" {n} |");
    }
    println!();
    println!("|---|---:|{}", "---:|".repeat(names.len()));
    for &(id, cat) in &CATEGORIES {
        let (mesh, humans) = load_psb(&dir, id);
        let k = mode_k(&humans);
        let sm = SegmentMesh::new(&mesh).with_angular_weights(angular_weights());
        let eval = EvalMesh::new(&mesh);
        print!("| {cat} | {k} |");
        for (i, (name, m)) in methods(k).into_iter().enumerate() {
            if filter.is_some_and(|f| !name.contains(f)) {
                print!(" - |");
                continue;
            }
            let t = Instant::now();
            let seg = m.run(&sm).expect("segmentation");
            time[i] += t.elapsed();
            let s = eval.score_all(seg.labels(), &humans, RandIndex::Benchmark);
            print!(" {:.3} ({}) |", s.ri, seg.count());
            per_method[i].push(s);
        }
        println!();
    }
    // The other metrics per category (the RI table above is the headline).
    type Metric = (&'static str, fn(&Scores) -> Option<f64>);
    let metrics: [Metric; 6] = [
        ("CD", |s| s.cd),
        ("HD", |s| Some(s.hd)),
        ("Rm", |s| Some(s.rm)),
        ("Rf", |s| Some(s.rf)),
        ("GCE", |s| Some(s.gce)),
        ("LCE", |s| Some(s.lce)),
    ];
    for (metric, get) in metrics {
        println!("\n## PSB {metric} per category\n");
        print!("| category |");
        for n in &names {
            print!(" {n} |");
        }
        println!();
        println!("|---|{}", "---:|".repeat(names.len()));
        for (row, &(_, cat)) in CATEGORIES.iter().enumerate() {
            print!("| {cat} |");
            for scores in &per_method {
                match scores.get(row).and_then(get) {
                    Some(v) => print!(" {v:.3} |"),
                    None => print!(" - |"),
                }
            }
            println!();
        }
    }
    println!("\n## PSB overall means (errors; lower is better)\n");
    println!("| method | RI | CD | HD | Rm | Rf | GCE | LCE | time (19 meshes) |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (i, n) in names.iter().enumerate() {
        if per_method[i].is_empty() {
            continue;
        }
        let m = mean_scores(&per_method[i]);
        println!(
            "| {n} | {:.3} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} s |",
            m.ri,
            m.cd.map_or("n/a".into(), |c| format!("{c:.3}")),
            m.hd,
            m.rm,
            m.rf,
            m.gce,
            m.lce,
            time[i].as_secs_f64()
        );
    }
}

/// The spread over seeds of the PSB Rand index error of the seeded methods: a single seed's
/// score differs from the next by more than the gaps between methods.
fn seeds() {
    let dir = data_dir().join("psb");
    if !dir.is_dir() {
        println!("seeds: {} not found, skipped", dir.display());
        return;
    }
    let n_seeds: u64 = env("SEEDS").unwrap_or(10);
    let variants: [(&str, Distance, Init); 6] = [
        ("lloyd geometric, random", Distance::Geometric, Init::Random),
        (
            "lloyd geometric, kmeans++",
            Distance::Geometric,
            Init::PlusPlus,
        ),
        ("lloyd geodesic, random", Distance::Geodesic, Init::Random),
        (
            "lloyd geodesic, kmeans++",
            Distance::Geodesic,
            Init::PlusPlus,
        ),
        ("lloyd angular, random", Distance::Angular, Init::Random),
        ("lloyd angular, kmeans++", Distance::Angular, Init::PlusPlus),
    ];
    let meshes: Vec<_> = CATEGORIES
        .iter()
        .map(|&(id, _)| load_psb(&dir, id))
        .collect();
    println!("\n## PSB 1 - RI over seeds 0..{n_seeds} (mean of the 19 meshes per seed)\n");
    println!("| method | seed 0 | mean | min | max |");
    println!("|---|---:|---:|---:|---:|");
    for (name, distance, init) in variants {
        let mut per_seed = Vec::new();
        for seed in 0..n_seeds {
            let mut total = 0.0;
            for (mesh, humans) in &meshes {
                let sm = SegmentMesh::new(mesh);
                let p = LloydParams {
                    init,
                    seed,
                    ..LloydParams::new(mode_k(humans), distance)
                };
                let seg = Method::Lloyd(p).run(&sm).expect("segmentation");
                let ri: f64 = humans
                    .iter()
                    .map(|h| rand_error(seg.labels(), h, RandIndex::Benchmark))
                    .sum();
                total += ri / humans.len() as f64;
            }
            per_seed.push(total / meshes.len() as f64);
        }
        let mean = per_seed.iter().sum::<f64>() / per_seed.len() as f64;
        let min = per_seed.iter().copied().fold(f64::INFINITY, f64::min);
        let max = per_seed.iter().copied().fold(0.0, f64::max);
        println!(
            "| {name} | {:.3} | {mean:.3} | {min:.3} | {max:.3} |",
            per_seed[0]
        );
    }
}

/// Median wall time of `runs` calls.
fn median<T>(runs: usize, mut f: impl FnMut() -> T) -> Duration {
    let mut times: Vec<Duration> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(f());
            t.elapsed()
        })
        .collect();
    times.sort();
    times[runs / 2]
}

fn ms(d: Duration) -> String {
    format!("{:.1} ms", d.as_secs_f64() * 1e3)
}

fn speed() {
    let path = data_dir().join("teeth/molar-chlorocebus.ply");
    let base = if path.exists() {
        let t = Instant::now();
        let m = load_mesh(&path).expect("molar").mesh;
        println!(
            "\nload molar-chlorocebus.ply ({} faces): {}",
            m.face_count(),
            ms(t.elapsed())
        );
        m
    } else {
        println!("\n{} not found: using the synthetic molar", path.display());
        synthetic::molar(&Default::default())
    };
    let m90 = synthetic::sqrt3_subdivide(&synthetic::sqrt3_subdivide(&base));
    let m810 = synthetic::sqrt3_subdivide(&synthetic::sqrt3_subdivide(&m90));
    println!(
        "\n## Speed (segmentation best of 5 runs, preparation median of 3; topology and per-face data excluded, reported first)\n"
    );
    println!(
        "| step | {} faces | {} faces | {} faces |",
        base.face_count(),
        m90.face_count(),
        m810.face_count()
    );
    println!("|---|---:|---:|---:|");
    let meshes = [&base, &m90, &m810];
    let prep: Vec<Duration> = meshes
        .iter()
        .map(|m| median(3, || SegmentMesh::with_topology(m, Topology::new(m))))
        .collect();
    println!(
        "| topology + normals/areas/centroids | {} | {} | {} |",
        ms(prep[0]),
        ms(prep[1]),
        ms(prep[2])
    );
    let sms: Vec<SegmentMesh<'_>> = meshes.iter().map(|m| SegmentMesh::new(m)).collect();
    let graph: Vec<Duration> = meshes
        .iter()
        .zip(&sms)
        .map(|(_, sm)| {
            median(3, || {
                nimbus::mesh::DualGraph::from_centroids(sm.topology(), sm.centroids())
            })
        })
        .collect();
    println!(
        "| dual graph (built once, included below where used) | {} | {} | {} |",
        ms(graph[0]),
        ms(graph[1]),
        ms(graph[2])
    );
    let angular: Vec<Duration> = sms
        .iter()
        .map(|sm| {
            median(3, || {
                nimbus::segment::angular::angular_graph(sm, Default::default())
            })
        })
        .collect();
    println!(
        "| angular graph (orientation + weights, over the dual graph) | {} | {} | {} |",
        ms(angular[0]),
        ms(angular[1]),
        ms(angular[2])
    );
    let curv: Vec<Duration> = meshes
        .iter()
        .map(|m| median(3, || nimbus::mesh::curvature::principal_curvatures(m)))
        .collect();
    println!(
        "| curvature alone (part of watershed) | {} | {} | {} |",
        ms(curv[0]),
        ms(curv[1]),
        ms(curv[2])
    );
    let cases: Vec<(&str, Method)> = vec![
        (
            "bottom-up normal, k=10",
            Method::BottomUp(BottomUpParams {
                k: Some(10),
                ..Default::default()
            }),
        ),
        (
            "bottom-up plane-fit, k=10",
            Method::BottomUp(BottomUpParams {
                k: Some(10),
                score: Score::PlaneFit,
                ..Default::default()
            }),
        ),
        (
            "top-down geometric, k=20",
            Method::TopDown(TopDownParams::new(20, Distance::Geometric)),
        ),
        (
            "top-down geodesic, k=20",
            Method::TopDown(TopDownParams::new(20, Distance::Geodesic)),
        ),
        (
            "watershed (curvature incl.), k=10",
            Method::Watershed(WatershedParams {
                k: Some(10),
                ..Default::default()
            }),
        ),
        (
            "lloyd geometric, k=10, N=10",
            Method::Lloyd(LloydParams::new(10, Distance::Geometric)),
        ),
        (
            "lloyd geodesic, k=10, N=10",
            Method::Lloyd(LloydParams::new(10, Distance::Geodesic)),
        ),
        (
            "lloyd geodesic snapped centres, k=10, N=10",
            Method::Lloyd(LloydParams {
                centre: Centre::Snap,
                ..LloydParams::new(10, Distance::Geodesic)
            }),
        ),
        (
            "top-down angular, k=20",
            Method::TopDown(TopDownParams::new(20, Distance::Angular)),
        ),
        (
            "lloyd angular, k=10, N=10",
            Method::Lloyd(LloydParams::new(10, Distance::Angular)),
        ),
        (
            "lloyd angular farthest start, k=10, N=10",
            Method::Lloyd(LloydParams {
                init: Init::Farthest,
                ..LloydParams::new(10, Distance::Angular)
            }),
        ),
    ];
    for (name, method) in &cases {
        let runs: Vec<Duration> = meshes
            .iter()
            .map(|m| {
                let mut v: Vec<Duration> = (0..5)
                    .map(|_| {
                        let sm = SegmentMesh::new(m);
                        let t = Instant::now();
                        std::hint::black_box(method.run(&sm).expect("segmentation"));
                        t.elapsed()
                    })
                    .collect();
                v.sort();
                // Best of 5: the machine is shared, and contention only ever adds time.
                v[0]
            })
            .collect();
        println!(
            "| {name} | {} | {} | {} |",
            ms(runs[0]),
            ms(runs[1]),
            ms(runs[2])
        );
    }
}

fn pick() {
    println!("\n## Top-down first pick: sampled estimate vs exact\n");
    println!(
        "| mesh | faces | distance | exact pick | exact sum | sampled pick | its sum | excess | exact time | sampled time |"
    );
    println!("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|");
    let dir = data_dir();
    let mut meshes: Vec<(String, Mesh)> = Vec::new();
    for id in [341, 241, 1] {
        let p = dir.join(format!("psb/off/{id}.off"));
        if let Ok(m) = load_mesh(&p) {
            meshes.push((format!("psb {id}"), m.mesh));
        }
    }
    if let Ok(m) = load_mesh(&dir.join("teeth/molar-chlorocebus.ply")) {
        meshes.push(("molar".into(), m.mesh));
    }
    for (name, mesh) in &meshes {
        let sm = SegmentMesh::new(mesh);
        for d in [Distance::Geometric, Distance::Geodesic, Distance::Angular] {
            let p = TopDownParams::new(1, d);
            let t = Instant::now();
            let exact = top_down::first_pick(&sm, d, true, p.samples, p.candidates, 0);
            let te = t.elapsed();
            let t = Instant::now();
            let approx = top_down::first_pick(&sm, d, false, p.samples, p.candidates, 0);
            let ta = t.elapsed();
            let sum = |f: u32| top_down::distance_sum(&sm, d, f, &mut Vec::new());
            let (se, sa) = (sum(exact), sum(approx));
            println!(
                "| {name} | {} | {d} | {exact} | {se:.1} | {approx} | {sa:.1} | {:.4} % | {} | {} |",
                mesh.face_count(),
                100.0 * (sa - se) / se,
                ms(te),
                ms(ta)
            );
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let want = |s: &str| args.is_empty() || args.iter().any(|a| a == s);
    let filter = std::env::var("SEG_FILTER").ok();
    if want("psb") {
        psb(filter.as_deref());
    }
    if want("speed") {
        speed();
    }
    if want("pick") {
        pick();
    }
    if args.iter().any(|a| a == "seeds") {
        seeds();
    }
}
