//! Big canvases are drawn binned (`crates/nimbus-render/src/render/binned.rs`: the workers share
//! one histogram by tile): their frames are the same bytes for one, two and three threads, and
//! the merge of a frame's parts is the single run's PNG, grey and colour. (That the binned
//! histogram is the direct path's exactly is checked in the render crate's unit tests, where
//! the threshold can be lowered.)

use crate::util::*;

#[test]
fn binned_frames_are_the_same_for_any_thread_count_and_their_parts_merge() {
    // 1600x1200 at supersample 2: 3.8 million cells in the stratus's side-by-side cloud panel,
    // 7.7 million in the sunset's: both past the binning threshold (3 x 2^20 cells).
    let flags = [
        "--size",
        "1600x1200",
        "--iterations",
        "1000000",
        "--frame",
        "2",
        "--compression",
        "fast",
    ];
    let tmp = tempfile::tempdir().unwrap();
    for name in ["stratus.ron", "sunset.ron"] {
        let scene = root().join("scenes").join(name);
        let scene = scene.to_str().unwrap();
        let stem = name.split('.').next().unwrap();
        let png = |dir: &std::path::Path| {
            std::fs::read(dir.join(format!("{stem}_00002.png"))).expect("the frame")
        };
        let mut want = None;
        for threads in ["1", "2", "3"] {
            let dir = tmp.path().join(format!("{stem}-{threads}"));
            let out = dir.to_str().unwrap();
            let r = run(&[
                &["render", scene, "-o", out, "--threads", threads][..],
                &flags,
            ]
            .concat());
            assert!(r.status.success(), "{name}: {}", stderr(&r));
            let bytes = png(&dir);
            match &want {
                None => want = Some(bytes),
                Some(w) => assert!(*w == bytes, "{name}: {threads} threads differ from one"),
            }
        }
        let parts = tmp.path().join(format!("{stem}-parts"));
        for shard in ["1/2", "2/2"] {
            let out = parts.to_str().unwrap();
            let r = run(&[
                &[
                    "render",
                    scene,
                    "-o",
                    out,
                    "--points-shard",
                    shard,
                    "--threads",
                    "2",
                ][..],
                &flags,
            ]
            .concat());
            assert!(r.status.success(), "{name} part {shard}: {}", stderr(&r));
        }
        let merged = parts.join("merged.png");
        let r = run(&[
            "merge",
            parts.to_str().unwrap(),
            "-o",
            merged.to_str().unwrap(),
            "--compression",
            "fast",
        ]);
        assert!(r.status.success(), "{name}: {}", stderr(&r));
        assert!(
            std::fs::read(&merged).unwrap() == want.unwrap(),
            "{name}: the merged parts differ from the single run"
        );
    }
}
