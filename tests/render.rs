//! `nimbus render` on still frames: outputs, determinism, and the cloud core through the binary.

use crate::util::*;

#[test]
fn renders_the_bundled_stratus_reproducibly() {
    let dir = tempfile::tempdir().unwrap();
    let scene = root().join("scenes/stratus.ron");
    let out = |name: &str, extra: &[&str]| {
        let o = dir.path().join(name);
        let extra = [&["--frame", "0"][..], extra].concat();
        render_ok(&scene, &o, "96x48", "30000", &extra);
        o.join("stratus_00000.png")
    };
    let a = out("a", &["--threads", "1"]);
    let b = out("b", &["--threads", "2"]);
    let c = out("c", &["--seed", "99"]);
    let (w, h, _, px) = decode_png(&a);
    assert_eq!((w, h), (96, 48));
    assert!(px.iter().any(|&v| v > 0), "the frame is black");
    assert_eq!(
        std::fs::read(&a).unwrap(),
        std::fs::read(&b).unwrap(),
        "thread count changed the bytes"
    );
    assert_ne!(
        decode_png(&a).3,
        decode_png(&c).3,
        "a different seed gave the same pixels"
    );
    // Only the frame and its manifest, no temporary files.
    assert_eq!(
        entries(&dir.path().join("a")),
        vec!["stratus.manifest.json", "stratus_00000.png"]
    );
}

#[test]
fn size_flag_and_missing_output_dir_are_handled() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(
        dir.path(),
        "one.ron",
        &ron_scene(
            "",
            r#"(name: "c", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),"#,
        ),
    );
    let out = dir.path().join("deep/nested/out");
    let r = run(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--size",
        "40x20",
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(decode_png(&out.join("one_00000.png")).0, 40);
}
