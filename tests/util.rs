//! Helpers shared by the integration tests: running the binary, temporary scenes, decoding PNGs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The built `nimbus` binary.
pub fn nimbus() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_nimbus"));
    c.env_remove("NO_COLOR").env("CI", "1");
    c
}

/// Runs `nimbus` with `args` and returns its output.
pub fn run(args: &[&str]) -> Output {
    nimbus().args(args).output().expect("run nimbus")
}

/// The repository root (for bundled scenes).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write fixture");
    p
}

/// Decodes a PNG into (width, height, channels, pixels).
pub fn decode_png(path: &Path) -> (u32, u32, usize, Vec<u8>) {
    let img = image::open(path).unwrap_or_else(|e| panic!("decode {}: {e}", path.display()));
    let (w, h) = (img.width(), img.height());
    let channels = usize::from(img.color().channel_count());
    (w, h, channels, img.into_bytes())
}

/// stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The entries of a directory, sorted.
pub fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// A small static scene in RON with the given curves block and extra top-level fields.
pub fn ron_scene(extra: &str, curves: &str) -> String {
    format!(
        "Scene(\n    canvas: (size: (64, 32), supersample: 1),\n    render: (points: 20000, seed: 3),\n{extra}\n    curves: [\n{curves}\n    ],\n)\n"
    )
}

/// Runs `nimbus render SCENE -o OUT --size SIZE --iterations POINTS EXTRA...` and asserts it
/// succeeded (showing stderr otherwise).
pub fn render_ok(scene: &Path, out: &Path, size: &str, points: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--size",
        size,
        "--iterations",
        points,
    ];
    args.extend_from_slice(extra);
    let r = run(&args);
    assert!(r.status.success(), "{args:?}: {}", stderr(&r));
    r
}

/// Writes a small generated molar (12 rings) to `dir/tooth.ply` and returns its path.
pub fn small_molar(dir: &Path) -> String {
    use nimbus::mesh::{PlyWriteOptions, synthetic, write_ply};
    let p = dir.join("tooth.ply");
    let m = synthetic::molar(&synthetic::MolarShape {
        rings: 12,
        ..Default::default()
    });
    write_ply(&p, &m, &PlyWriteOptions::default()).unwrap();
    p.display().to_string()
}

/// The frame delays (hundredths of a second) of a GIF.
pub fn gif_delays(path: &Path) -> Vec<u16> {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut dec = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let mut delays = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        delays.push(f.delay);
    }
    delays
}

/// splitmix64: the tests' own seeded generator, so every run tries the same inputs.
pub struct Gen(pub u64);

impl Gen {
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}
