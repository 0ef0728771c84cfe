//! Whole `nimbus render` processes, the figures of issue 26: CPU seconds (user + system of the
//! child, so a shared machine's other load does not count) and wall seconds, the median of
//! alternating runs, for
//! - the stratus's eight maps at 1024², 1e8 points, one thread, against flam3 3.1.1 on the same
//!   genome (`flam3-render`, Debian's `flam3-utils`, when installed; the genome is read from
//!   `$NIMBUS_BENCH` or `../shared/bench/stratus-8maps.flam3`): target >= 12x flam3's CPU speed;
//! - colour (two curves, red and blue) against the same curves grey, 5e7 points, 1024² and 4096²:
//!   target >= 0.6;
//! - 3-D (the curves of `scenes/cumulus-3d.ron`, grey, no density filter) against the 2-D stratus
//!   at 1e8 points: target >= 0.6 for perspective; fog against no fog: target >= 0.7;
//! - the 2-D stratus at 4096², 1e8 points, two threads against one, wall: target >= 1.8.
//!
//! Run: `cargo bench --bench process` (`-- --repeat N` for N runs per case, default 3;
//! `-- --quick` for a tenth of the points). Prints `uptime`'s load beside the figures.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

#[path = "common/children.rs"]
mod children;
use children::children_cpu;

/// (CPU seconds, wall seconds) of one child process.
fn timed(cmd: &mut Command) -> (f64, f64) {
    let (c0, t0) = (children_cpu(), Instant::now());
    let status = cmd
        .stdout(Stdio::null())
        .status()
        .expect("start the command");
    assert!(status.success(), "{cmd:?} failed");
    (children_cpu() - c0, t0.elapsed().as_secs_f64())
}

/// One render of frame `frame` of `scene`.
fn render(
    scene: &Path,
    frame: u32,
    size: &str,
    points: u64,
    threads: u32,
    out: &Path,
) -> (f64, f64) {
    timed(
        Command::new(env!("CARGO_BIN_EXE_nimbus"))
            .arg("render")
            .arg(scene)
            .arg("-o")
            .arg(out)
            .args(["--frame", &frame.to_string(), "--size", size])
            .args(["--iterations", &points.to_string()])
            .args(["--threads", &threads.to_string()])
            .args(["--compression", "fast", "-q"]),
    )
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|l| l.split_whitespace().next().unwrap_or("?").to_string())
        .unwrap_or_else(|_| "?".into())
}

/// The stratus's final curves (frame 96 of `scenes/stratus.ron`), as one still frame.
const STRATUS: &str = r#"Scene(
    canvas: (size: (1024, 1024), supersample: 1, layout: "cloud"),
    view: (centre: (0.0, -1.5), width: 23.0),
    render: (points: 1000, seed: 1, tone: "log", exposure: 1.0, gamma: 2.2),
    timeline: (fps: 24, duration: 1.0),
    curves: [
        (name: "top", keyframes: [(time: 0.0, p0: (-10.0, 0.0), p1: (0.0, 1.0), p2: (10.0, 0.0), u: 0.5)]),
        (name: "bottom", keyframes: [(time: 0.0, p0: (-10.0, -3.0), p1: (0.0, -4.0), p2: (10.0, -3.0), u: 0.5)]),
        (name: "fall", keyframes: [(time: 0.0, p0: (-10.0, 0.0), p1: (0.0, -1.5), p2: (10.0, -3.0), u: 0.5)]),
        (name: "rise", keyframes: [(time: 0.0, p0: (-10.0, -3.0), p1: (0.0, -1.5), p2: (10.0, 0.0), u: 0.5)]),
    ],
)
"#;

/// Two curves, `{a}` and `{b}` their colour fields (empty for grey).
fn two_curves(a: &str, b: &str) -> String {
    format!(
        r#"Scene(
    canvas: (size: (1024, 1024), supersample: 1, layout: "cloud"),
    view: (centre: (0.0, -1.5), width: 23.0),
    render: (points: 1000, seed: 4, tone: "log", exposure: 1.0, gamma: 2.2),
    timeline: (fps: 24, duration: 1.0),
    curves: [
        (name: "upper", {a}keyframes: [(time: 0.0, p0: (-10.0, 0.0), p1: (0.0, 1.0), p2: (10.0, 0.0), u: 0.4)]),
        (name: "lower", {b}keyframes: [(time: 0.0, p0: (-10.0, -3.0), p1: (0.0, -1.5), p2: (10.0, 0.0), u: 0.6)]),
    ],
)
"#
    )
}

/// `scenes/cumulus-3d.ron` at 1024², grey, without its density filter, with `camera` replacing
/// its camera line.
fn cumulus(camera: &str) -> String {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cumulus-3d.ron"),
    )
    .expect("scenes/cumulus-3d.ron");
    let mut out = String::new();
    for line in text.lines() {
        let t = line.trim_start();
        let line = if t.starts_with("canvas:") {
            "    canvas: (size: (1024, 1024), supersample: 1),".to_string()
        } else if t.starts_with("render:") {
            "    render: (points: 1000, seed: 2, tone: \"log\", exposure: 1.2, gamma: 2.2),".into()
        } else if t.starts_with("density_filter:") {
            continue;
        } else if t.starts_with("camera:") {
            format!("    camera: {camera},")
        } else {
            let mut l = line.to_string();
            while let Some(at) = l.find("colour: \"#") {
                l.replace_range(at..at + "colour: \"#rrggbb\", ".len(), "");
            }
            l
        };
        out.push_str(&line);
        out.push('\n');
    }
    out
}

struct Case {
    name: &'static str,
    scene: PathBuf,
    frame: u32,
    size: &'static str,
    points: u64,
    threads: u32,
}

/// Median (CPU, wall) of each case, runs alternating between the cases.
fn run(cases: &[Case], repeat: usize, out: &Path) -> Vec<(f64, f64)> {
    let mut runs = vec![(Vec::new(), Vec::new()); cases.len()];
    for _ in 0..repeat {
        for (c, r) in cases.iter().zip(runs.iter_mut()) {
            let (cpu, wall) = render(&c.scene, c.frame, c.size, c.points, c.threads, out);
            r.0.push(cpu);
            r.1.push(wall);
        }
    }
    runs.into_iter()
        .map(|(c, w)| (median(c), median(w)))
        .collect()
}

fn report(label: &str, ratio: f64, target: f64) {
    let verdict = if ratio >= target {
        "in target"
    } else {
        "OUT OF TARGET"
    };
    println!("  {label}: {ratio:.2} (target >= {target}) {verdict}");
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "--quick");
    let repeat: usize = args
        .iter()
        .position(|a| a == "--repeat")
        .and_then(|i| args.get(i + 1)?.parse().ok())
        .unwrap_or(3)
        .max(1);
    let scale = if quick { 10 } else { 1 };
    let dir = tempfile::tempdir().expect("temporary directory");
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).expect("write a scene");
        p
    };
    let out = dir.path().join("out");
    let stratus = write("stratus.ron", STRATUS);
    let grey2 = write("grey2.ron", &two_curves("", ""));
    let colour2 = write(
        "colour2.ron",
        &two_curves("colour: \"#ff2020\", ", "colour: \"#2040ff\", "),
    );
    let base = "(azimuth: 20, elevation: 12, fov: 35, revolution: 16)";
    let perspective = write("perspective.ron", &cumulus(base));
    let orthographic = write(
        "orthographic.ron",
        &cumulus("(azimuth: 20, elevation: 12, fov: 0, revolution: 16)"),
    );
    let fogged = write(
        "fogged.ron",
        &cumulus("(azimuth: 20, elevation: 12, fov: 35, fog: 2, revolution: 16)"),
    );
    let case = |name, scene: &PathBuf, frame, size, points: u64, threads| Case {
        name,
        scene: scene.clone(),
        frame,
        size,
        points: points / scale,
        threads,
    };
    println!(
        "whole `nimbus render` processes, median of {repeat} alternating runs; load {}",
        load()
    );

    // 1. The stratus against flam3.
    let genome = std::env::var_os("NIMBUS_BENCH")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/bench"))
        .join("stratus-8maps.flam3");
    let flam3 = Command::new("flam3-render")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok();
    let stratus_case = [case(
        "stratus 1024² 1e8",
        &stratus,
        0,
        "1024x1024",
        100_000_000,
        1,
    )];
    let (mut ours, mut theirs) = (Vec::new(), Vec::new());
    for _ in 0..repeat {
        ours.push(run(&stratus_case, 1, &out)[0]);
        if flam3 && genome.is_file() && !quick {
            let input = std::fs::File::open(&genome).expect("the flam3 genome");
            theirs.push(timed(
                Command::new("flam3-render")
                    .env("nthreads", "1")
                    .env("out", dir.path().join("flam3.png"))
                    .stdin(input)
                    .stderr(Stdio::null()),
            ));
        }
    }
    let ours_cpu = median(ours.iter().map(|r| r.0).collect());
    println!(
        "stratus, 8 maps, 1024², 1e8 points, 1 thread: {ours_cpu:.2} s CPU, {:.0} M points per CPU-second",
        stratus_case[0].points as f64 / ours_cpu / 1e6
    );
    if theirs.is_empty() {
        println!(
            "  flam3: not measured (needs `flam3-render` and {}; not with --quick)",
            genome.display()
        );
    } else {
        let flam3_cpu = median(theirs.iter().map(|r| r.0).collect());
        println!("  flam3 3.1.1, same genome, nthreads=1: {flam3_cpu:.2} s CPU");
        report("flam3 CPU / nimbus CPU", flam3_cpu / ours_cpu, 12.0);
    }

    // 2. Colour against grey.
    for size in ["1024x1024", "4096x4096"] {
        let cases = [
            case("grey", &grey2, 0, size, 50_000_000, 1),
            case("colour", &colour2, 0, size, 50_000_000, 1),
        ];
        let r = run(&cases, repeat, &out);
        println!(
            "two curves, {size}, 5e7 points, 1 thread: grey {:.2} s CPU, colour {:.2} s CPU",
            r[0].0, r[1].0
        );
        report("colour / grey speed", r[0].0 / r[1].0, 0.6);
    }

    // 3. 3-D against 2-D, fog against none.
    let cases = [
        case("2-D", &stratus, 0, "1024x1024", 100_000_000, 1),
        case(
            "3-D perspective",
            &perspective,
            48,
            "1024x1024",
            100_000_000,
            1,
        ),
        case(
            "3-D orthographic",
            &orthographic,
            48,
            "1024x1024",
            100_000_000,
            1,
        ),
        case(
            "3-D perspective + fog",
            &fogged,
            48,
            "1024x1024",
            100_000_000,
            1,
        ),
    ];
    let r = run(&cases, repeat, &out);
    println!("1024², 1e8 points, 1 thread:");
    for (c, (cpu, wall)) in cases.iter().zip(&r) {
        println!("  {:<22} {cpu:.2} s CPU {wall:.2} s wall", c.name);
    }
    report("3-D perspective / 2-D speed", r[0].0 / r[1].0, 0.6);
    report("3-D orthographic / 2-D speed", r[0].0 / r[2].0, 0.6);
    report("fog / no fog speed", r[1].0 / r[3].0, 0.7);

    // 4. Two threads at 4096².
    let cases = [
        case("1 thread", &stratus, 0, "4096x4096", 100_000_000, 1),
        case("2 threads", &stratus, 0, "4096x4096", 100_000_000, 2),
    ];
    let r = run(&cases, repeat, &out);
    println!(
        "stratus 4096², 1e8 points: 1 thread {:.2} s wall ({:.2} CPU), 2 threads {:.2} s wall ({:.2} CPU)",
        r[0].1, r[0].0, r[1].1, r[1].0
    );
    report("2 threads / 1 thread wall speed", r[0].1 / r[1].1, 1.8);
    println!("load at the end {}", load());
}
