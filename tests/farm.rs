//! Render farms and CI: shards give the same frames as one run, `assemble` builds the GIF,
//! a killed render resumes to byte-identical frames, Ctrl-C exits 130 cleanly, and golden
//! hashes pin the pixels of a few bundled frames for any thread count.

use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

use sha2::{Digest, Sha256};

use crate::util::*;

fn pixels_sha256(path: &Path) -> String {
    let px = decode_png(path).3;
    Sha256::digest(&px)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn pngs(dir: &Path) -> Vec<String> {
    entries(dir)
        .into_iter()
        .filter(|f| f.ends_with(".png"))
        .collect()
}

fn gif_frames(path: &Path) -> Vec<Vec<u8>> {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let mut out = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        out.push(f.buffer.to_vec());
    }
    out
}

#[test]
fn shards_match_a_single_run_and_assemble_into_the_same_gif() {
    let scene = root().join("scenes/stratus.ron");
    let s = scene.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let (one, split) = (dir.path().join("one"), dir.path().join("split"));
    let flags = [
        "--size",
        "40x12",
        "--iterations",
        "2000",
        "--compression",
        "fast",
    ];
    let r = run(&[
        &["render", s, "-o", one.to_str().unwrap(), "--gif"][..],
        &flags,
    ]
    .concat());
    assert!(r.status.success(), "{}", stderr(&r));
    for shard in ["1/3", "2/3", "3/3"] {
        let r = run(&[
            &[
                "render",
                s,
                "-o",
                split.to_str().unwrap(),
                "--shard",
                shard,
                "--threads",
                "1",
            ][..],
            &flags,
        ]
        .concat());
        assert!(r.status.success(), "{}", stderr(&r));
    }
    let frames = pngs(&one);
    assert_eq!(frames.len(), 97);
    assert_eq!(pngs(&split), frames);
    for f in &frames {
        assert_eq!(
            std::fs::read(one.join(f)).unwrap(),
            std::fs::read(split.join(f)).unwrap(),
            "{f} differs between a shard and a single run"
        );
    }
    // A watch preview in the directory is skipped by assemble.
    std::fs::copy(one.join(&frames[0]), split.join("preview.png")).unwrap();
    let gif = dir.path().join("assembled.gif");
    let r = run(&[
        "assemble",
        split.to_str().unwrap(),
        "-o",
        gif.to_str().unwrap(),
        "--fps",
        "24",
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(gif_frames(&gif), gif_frames(&one.join("stratus.gif")));
    // A missing frame (an unfinished shard) is an error, not a short GIF.
    std::fs::remove_file(split.join("stratus_00050.png")).unwrap();
    let r = run(&[
        "assemble",
        split.to_str().unwrap(),
        "-o",
        gif.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        stderr(&r).contains("stratus_00050.png is missing"),
        "{}",
        stderr(&r)
    );
    let r = run(&["render", s, "-o", split.to_str().unwrap(), "--shard", "4/3"]);
    assert_eq!(r.status.code(), Some(2));
}

#[test]
fn a_killed_render_resumes_to_identical_frames() {
    let scene = root().join("scenes/cumulonimbus.ron");
    let s = scene.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let (whole, killed) = (dir.path().join("whole"), dir.path().join("killed"));
    let flags = [
        "--size",
        "48x20",
        "--iterations",
        "400000",
        "--threads",
        "2",
        "--compression",
        "fast",
    ];
    let r = run(&[&["render", s, "-o", whole.to_str().unwrap()][..], &flags].concat());
    assert!(r.status.success(), "{}", stderr(&r));
    let mut child = nimbus()
        .args([&["render", s, "-o", killed.to_str().unwrap()][..], &flags].concat())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Kill it (SIGKILL: no chance to clean up) once some frames are done.
    let start = Instant::now();
    while pngs(&killed).len() < 20 && start.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done_before = pngs(&killed).len();
    assert!(
        done_before < 145,
        "the render finished before it could be killed"
    );
    let r = run(&[
        &["render", s, "-o", killed.to_str().unwrap(), "--resume"][..],
        &flags,
    ]
    .concat());
    assert!(r.status.success(), "{}", stderr(&r));
    let out = stderr(&r);
    assert!(out.contains("skipped"), "nothing was skipped: {out}");
    assert_eq!(pngs(&killed), pngs(&whole));
    for f in pngs(&whole) {
        assert_eq!(
            std::fs::read(whole.join(&f)).unwrap(),
            std::fs::read(killed.join(&f)).unwrap(),
            "{f} differs after resume"
        );
    }
    assert!(
        entries(&killed).iter().all(|f| !f.starts_with(".nimbus-")),
        "temporary files left: {:?}",
        entries(&killed)
    );
}

#[test]
fn ctrl_c_interrupts_a_render_with_exit_130_and_no_temporary_file() {
    let scene = root().join("scenes/stratus.ron");
    let dir = tempfile::tempdir().unwrap();
    let mut child = nimbus()
        .args([
            "render",
            scene.to_str().unwrap(),
            "-o",
            dir.path().to_str().unwrap(),
            "--size",
            "64x20",
            "--iterations",
            "3000000",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while pngs(dir.path()).is_empty() && start.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(5));
    }
    let ok = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok);
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    assert!(pngs(dir.path()).len() < 97);
    assert!(
        entries(dir.path())
            .iter()
            .all(|f| !f.starts_with(".nimbus-")),
        "{:?}",
        entries(dir.path())
    );
}

/// Golden SHA-256 hashes of the decoded pixels of small frames of the bundled scenes. They
/// change when the random streams, the chunking, the tone map or the layout change (see the
/// README); update them deliberately, never to make a test pass by accident.
const GOLDEN: [(&str, usize, &str); 4] = [
    (
        "stratus.ron",
        96,
        "edf3453f3a3cb3d86a07bd4752daf079057328c0754c3bc36fe0397df3178f8b",
    ),
    (
        "cumulonimbus.ron",
        72,
        "f097160b298a828c6e955c3eedbf0dacfe969d7f8e651b8e82afc05bc13fb7be",
    ),
    (
        "lenticular.toml",
        72,
        "a095d2117d2406e1da8fa5e3d8c908ba1791e2a1998448cf90a99035676e491a",
    ),
    (
        "sunset.ron",
        144,
        "c9e29a2f0c1f2cea2839ca27d04f30a8ff2052703e687195fb3a905bcd34b038",
    ),
];

/// 3-D variants of `scenes/cumulus-3d.ron` (its colour curves, or grey without their colours;
/// perspective, orthographic, fogged), frame 40, with their pixel hashes as the kernel drew
/// them before its walkers went SIMD (issue 26): every way a 3-D point is located.
const GOLDEN_3D: &[(&str, &str)] = &[
    (
        "perspective colour",
        "0182664747cb5416937f7295272ac68196197b93afb4bfecde8e269199b14e9b",
    ),
    (
        "perspective grey",
        "bf89e394719045470638107160089b651b1f06cbe71c544a16e3661b7a6a77c3",
    ),
    (
        "orthographic colour",
        "eb4316029a2019d2bd010a2d51b224606eea04d271850e531de88cece1608a5b",
    ),
    (
        "fogged colour",
        "9dbcf3a330da2058501c39a24755d0699b37d8bb94384987b1c1711348a912ad",
    ),
];

/// The text of a [`GOLDEN_3D`] variant.
fn cumulus_variant(name: &str) -> String {
    let mut text = std::fs::read_to_string(root().join("scenes/cumulus-3d.ron")).unwrap();
    let camera = "camera: (azimuth: 20, elevation: 12, fov: 35, revolution: 16)";
    assert!(
        text.contains(camera),
        "cumulus-3d.ron's camera line changed"
    );
    if name.contains("grey") {
        for colour in ["#fffaf0", "#8d9bb3", "#e9edf5", "#d5dcea"] {
            text = text.replace(&format!("colour: \"{colour}\", "), "");
        }
        assert!(
            !text.contains("colour:"),
            "cumulus-3d.ron has other colours"
        );
    }
    if name.contains("orthographic") {
        text = text.replace(
            camera,
            "camera: (azimuth: 20, elevation: 12, fov: 0, revolution: 16)",
        );
    }
    if name.contains("fogged") {
        text = text.replace(
            camera,
            "camera: (azimuth: 20, elevation: 12, fov: 35, fog: 2, revolution: 16)",
        );
    }
    text
}

#[test]
fn golden_3d_frames_are_the_same_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    for (name, golden) in GOLDEN_3D {
        let scene = dir.path().join(format!("{}.ron", name.replace(' ', "-")));
        std::fs::write(&scene, cumulus_variant(name)).unwrap();
        for threads in ["1", "2"] {
            let out = dir
                .path()
                .join(format!("{}-{threads}", name.replace(' ', "-")));
            render_ok(
                &scene,
                &out,
                "64x48",
                "300000",
                &["--frame", "40", "--threads", threads],
            );
            let stem = scene.file_stem().unwrap().to_str().unwrap();
            let hash = pixels_sha256(&out.join(format!("{stem}_00040.png")));
            assert_eq!(hash, *golden, "{name} with {threads} threads");
        }
    }
}

#[test]
fn golden_frames_are_the_same_for_any_thread_count() {
    for (name, frame, golden) in GOLDEN {
        let scene = root().join("scenes").join(name);
        let stem = name.split('.').next().unwrap();
        for threads in ["1", "2"] {
            let dir = tempfile::tempdir().unwrap();
            let frame_arg = frame.to_string();
            render_ok(
                &scene,
                dir.path(),
                "96x40",
                "600000",
                &["--frame", &frame_arg, "--threads", threads],
            );
            let hash = pixels_sha256(&dir.path().join(format!("{stem}_{frame:05}.png")));
            assert_eq!(hash, golden, "{name} frame {frame} with {threads} threads");
        }
    }
}
