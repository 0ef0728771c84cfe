//! One frame across machines: `render --points-shard I/N` parts merged by `nimbus merge` give
//! the single run's PNG byte for byte (grey, colour, 3-D, lit), and a merge refuses sets that
//! are mixed, incomplete, duplicated or damaged, naming the file, without writing a PNG.

use std::path::{Path, PathBuf};

use crate::util::*;

const FLAGS: [&str; 6] = [
    "--size",
    "96x40",
    "--iterations",
    // Six chunks: seven parts leave one part with none.
    "1500000",
    "--compression",
    "fast",
];

fn scene(name: &str) -> String {
    root()
        .join("scenes")
        .join(name)
        .to_str()
        .unwrap()
        .to_string()
}

/// Renders parts `which` of `n` of frame 2 of `scene` into `dir`.
fn parts(
    scene: &str,
    n: usize,
    which: impl IntoIterator<Item = usize>,
    dir: &Path,
    extra: &[&str],
) {
    for i in which {
        let shard = format!("{i}/{n}");
        let r = run(&[
            &[
                "render",
                scene,
                "--frame",
                "2",
                "--points-shard",
                &shard,
                "-o",
            ][..],
            &[dir.to_str().unwrap()],
            &FLAGS,
            extra,
        ]
        .concat());
        assert!(r.status.success(), "{scene} part {shard}: {}", stderr(&r));
    }
}

fn merge(inputs: &[&Path], out: &Path) -> std::process::Output {
    let mut args = vec!["merge".to_string()];
    args.extend(inputs.iter().map(|p| p.to_str().unwrap().to_string()));
    args.extend(["-o", out.to_str().unwrap(), "--compression", "fast"].map(String::from));
    nimbus().args(&args).output().unwrap()
}

fn single(scene: &str, dir: &Path) -> PathBuf {
    let r = run(&[
        &["render", scene, "--frame", "2", "-o", dir.to_str().unwrap()][..],
        &FLAGS,
    ]
    .concat());
    assert!(r.status.success(), "{}", stderr(&r));
    let stem = Path::new(scene).file_stem().unwrap().to_str().unwrap();
    dir.join(format!("{stem}_00002.png"))
}

#[test]
fn merged_parts_are_byte_identical_to_a_single_run() {
    let tmp = tempfile::tempdir().unwrap();
    // Grey 2-D, colour, 3-D, and lit frames in 2-D (coloured) and 3-D.
    for (name, counts) in [
        ("stratus.ron", &[1, 2, 3, 7][..]),
        ("sunset.ron", &[1, 2, 3, 7]),
        ("cumulus-3d.ron", &[1, 2, 3, 7]),
        ("sunset-lit.ron", &[2, 7]),
        ("cumulus-3d-lit.ron", &[3]),
    ] {
        let s = scene(name);
        let want = std::fs::read(single(&s, &tmp.path().join(name))).unwrap();
        for &n in counts {
            let dir = tmp.path().join(format!("{name}-{n}"));
            parts(
                &s,
                n,
                1..=n,
                &dir,
                &["--threads", if n % 2 == 0 { "1" } else { "2" }],
            );
            let out = dir.join("merged.png");
            let r = merge(&[&dir], &out);
            assert!(r.status.success(), "{name} {n}: {}", stderr(&r));
            assert!(
                stderr(&r).contains(&format!("from {n} parts")),
                "{}",
                stderr(&r)
            );
            assert!(
                std::fs::read(&out).unwrap() == want,
                "{name}: the merge of {n} parts differs from the single run"
            );
        }
    }
}

#[test]
fn merge_refuses_mixed_missing_duplicated_and_damaged_parts() {
    let tmp = tempfile::tempdir().unwrap();
    let s = scene("stratus.ron");
    let dir = tmp.path().join("parts");
    parts(&s, 3, 1..=3, &dir, &[]);
    let part = |i: usize| dir.join(format!("stratus_00002.part-{i}-of-3.nhist"));
    // An earlier PNG at the output: a refused merge leaves it as it was.
    let out = tmp.path().join("out.png");
    std::fs::write(&out, b"earlier").unwrap();
    let refused = |inputs: &[&Path], needles: &[&str]| {
        let r = merge(inputs, &out);
        let err = stderr(&r);
        assert_eq!(r.status.code(), Some(2), "{inputs:?}: {err}");
        for n in needles {
            assert!(err.contains(n), "{inputs:?}: expected `{n}` in: {err}");
        }
        assert_eq!(std::fs::read(&out).unwrap(), b"earlier");
        assert!(
            entries(tmp.path()).iter().all(|e| !e.ends_with(".tmp")),
            "{:?}",
            entries(tmp.path())
        );
    };
    // A missing part, and the same part twice.
    refused(
        &[&part(1), &part(3)],
        &["part 2 of 3 is missing", "a part render may not"],
    );
    let copy = tmp.path().join("copy.nhist");
    std::fs::copy(part(2), &copy).unwrap();
    refused(
        &[&dir, &copy],
        &["part 2 of 3 is given twice", "copy.nhist"],
    );
    // Other settings (seed), another frame, another scene, another part count.
    let other = tmp.path().join("other");
    parts(&s, 3, [2], &other, &["--seed", "99"]);
    refused(
        &[
            &part(1),
            &other.join("stratus_00002.part-2-of-3.nhist"),
            &part(3),
        ],
        &["is not of the same set as", "its seed is 99"],
    );
    let cumulo = scene("cumulonimbus.ron");
    parts(&cumulo, 3, [3], &other, &[]);
    refused(
        &[
            &part(1),
            &part(2),
            &other.join("cumulonimbus_00002.part-3-of-3.nhist"),
        ],
        &[
            "cumulonimbus_00002.part-3-of-3.nhist",
            "its scene (SHA-256) is",
        ],
    );
    parts(&s, 2, [2], &other, &[]);
    refused(
        &[&part(1), &other.join("stratus_00002.part-2-of-2.nhist")],
        &["its part count is 2, not 3"],
    );
    // Another nimbus version, another format version (edited in place: same lengths).
    let edit = |from: &str, to: &str| {
        let bytes = std::fs::read(part(3)).unwrap();
        let text = String::from_utf8_lossy(&bytes[..400]).into_owned();
        assert!(text.contains(from), "{text}");
        let at = bytes
            .windows(from.len())
            .position(|w| w == from.as_bytes())
            .unwrap();
        let mut edited = bytes.clone();
        edited[at..at + to.len()].copy_from_slice(to.as_bytes());
        let path = tmp.path().join(format!("edited-{}.nhist", to.len()));
        std::fs::write(&path, edited).unwrap();
        path
    };
    let version = format!("\"nimbus\":\"{}\"", env!("CARGO_PKG_VERSION"));
    let older = edit(
        &version,
        &version.replace(env!("CARGO_PKG_VERSION"), "0.0.0"),
    );
    refused(
        &[&older, &part(1), &part(2)],
        &["edited", "drawn by nimbus 0.0.0"],
    );
    refused(
        &[&part(1), &part(2), &older],
        &["its nimbus version is 0.0.0"],
    );
    let later = edit("\"format\":1", "\"format\":7");
    refused(
        &[&part(1), &part(2), &later],
        &["nhist format 7", "reads format 1"],
    );
    // A truncated part (a copy cut short while it was being fetched), and one that is damaged.
    let bytes = std::fs::read(part(2)).unwrap();
    let cut = tmp.path().join("cut.nhist");
    std::fs::write(&cut, &bytes[..bytes.len() - 10]).unwrap();
    refused(&[&part(1), &cut, &part(3)], &["cut.nhist", "is truncated"]);
    let mut flipped = bytes.clone();
    let n = flipped.len();
    flipped[n - 20] ^= 0xff;
    std::fs::write(&cut, &flipped).unwrap();
    refused(&[&part(1), &cut, &part(3)], &["cut.nhist", "damaged"]);
    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    refused(&[&empty], &["holds no histogram parts"]);
    // The complete set still merges; into a directory, under the frame's usual name.
    let r = merge(&[&dir], &out);
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(&std::fs::read(&out).unwrap()[1..4], b"PNG");
    let r = merge(&[&dir], &empty);
    assert!(r.status.success(), "{}", stderr(&r));
    let named = std::fs::read(empty.join("stratus_00002.png")).unwrap();
    assert_eq!(named, std::fs::read(&out).unwrap());
}

#[test]
fn points_shard_flags_are_checked() {
    let tmp = tempfile::tempdir().unwrap();
    let s = scene("stratus.ron");
    let o = tmp.path().join("o");
    let o = o.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["render", &s, "-o", o, "--points-shard", "1/2"],
            "--points-shard needs --frame F",
        ),
        (
            vec![
                "render",
                &s,
                "-o",
                o,
                "--frame",
                "1",
                "--points-shard",
                "3/2",
            ],
            "--points-shard expects I/N with 1 <= I <= N (or auto), got `3/2`",
        ),
        (
            vec![
                "render",
                &s,
                "-o",
                o,
                "--frame",
                "1",
                "--points-shard",
                "1/2",
                "--shards",
                "2",
            ],
            "--shards N goes with `auto` only",
        ),
        (
            vec!["render", &s, "-o", o, "--shards", "2"],
            "--shards N goes with --shard auto",
        ),
    ] {
        let r = nimbus()
            .args(&args)
            .env_remove("SLURM_ARRAY_TASK_ID")
            .output()
            .unwrap();
        assert_eq!(r.status.code(), Some(2), "{args:?}: {}", stderr(&r));
        assert!(stderr(&r).contains(needle), "{args:?}: {}", stderr(&r));
    }
    assert!(!Path::new(o).exists());
}
