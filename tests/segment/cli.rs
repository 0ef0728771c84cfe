//! `nimbus segment`, `nimbus eval` and scene jobs as a user runs them.

use nimbus::mesh::{PlyWriteOptions, read_seg, shapes, write_ply, write_seg};

use crate::util::{run, small_molar, stderr, write};

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn segment_writes_the_four_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = small_molar(dir.path());
    let out = dir.path().join("out");
    let o = run(&[
        "segment",
        &mesh,
        "--method",
        "top-down",
        "--k",
        "5",
        "--distance",
        "geodesic",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let file = |ext: &str| out.join(format!("tooth.top-down-geodesic-k5.{ext}"));
    for ext in ["seg", "ply", "png", "json"] {
        assert!(file(ext).is_file(), "missing .{ext}");
    }
    let labels = read_seg(&file("seg"), 864).unwrap();
    assert_eq!(labels.iter().max(), Some(&4));
    assert_eq!(labels[0], 0);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(file("json")).unwrap()).unwrap();
    assert_eq!(v["segments"], 5);
    assert_eq!(v["faces"], 864);
    assert_eq!(v["parameters"]["k"], 5);
    assert_eq!(v["parameters"]["distance"], "geodesic");
    let per: Vec<serde_json::Value> = v["per_segment"].as_array().unwrap().clone();
    assert_eq!(per.len(), 5);
    let faces: u64 = per.iter().map(|s| s["faces"].as_u64().unwrap()).sum();
    assert_eq!(faces, 864);
    assert!(v["runtime_ms"].as_f64().unwrap() >= 0.0);
    let (w, h, _, _) = crate::util::decode_png(&file("png"));
    assert_eq!((w, h), (1200, 600));
}

#[test]
fn output_names_follow_the_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = small_molar(dir.path());
    let out = dir.path().join("o");
    let o = out.to_str().unwrap();
    for (args, name) in [
        (
            vec!["--method", "bottom-up", "--threshold", "0.2"],
            "tooth.bottom-up.seg",
        ),
        (
            vec!["--method", "bottom-up", "--k", "3", "--score", "plane-fit"],
            "tooth.bottom-up-plane-fit-k3.seg",
        ),
        (
            vec!["--method", "lloyd", "--k", "4", "--iterations", "1"],
            "tooth.lloyd-geometric-k4-n1.seg",
        ),
        (
            vec!["--method", "watershed", "--k", "4"],
            "tooth.watershed-k4.seg",
        ),
        (
            vec!["--method", "watershed", "--k", "4", "--smoothing", "3"],
            "tooth.watershed-k4-s3.seg",
        ),
        (
            vec!["--method", "top-down", "--k", "3", "--distance", "angular"],
            "tooth.top-down-angular-k3.seg",
        ),
        (
            vec![
                "--method",
                "lloyd",
                "--k",
                "3",
                "--distance",
                "angular",
                "--init",
                "farthest",
                "--centre",
                "snap",
            ],
            "tooth.lloyd-angular-k3-n10-farthest-snap.seg",
        ),
    ] {
        let mut a = vec!["segment", mesh.as_str()];
        a.extend(args);
        a.extend(["-o", o]);
        let r = run(&a);
        assert!(r.status.success(), "{}", stderr(&r));
        assert!(out.join(name).is_file(), "{name}");
    }
    assert!(out.join("tooth.watershed-k4.markers.png").is_file());
}

#[test]
fn bad_segment_requests_exit_2_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = small_molar(dir.path());
    let o = dir.path().join("o").display().to_string();
    for (args, msg) in [
        (vec!["--method", "lloyd", "--k", "0"], "k = 0"),
        (
            vec!["--method", "top-down", "--k", "100000"],
            "number of faces (864)",
        ),
        (vec!["--method", "lloyd"], "needs k"),
        (
            vec!["--method", "bottom-up", "--threshold", "3"],
            "threshold = 3",
        ),
        (
            vec!["--method", "bottom-up", "--iterations", "3"],
            "iterations does not apply",
        ),
        (
            vec!["--method", "watershed", "--threshold", "nan"],
            "not a finite number",
        ),
        (
            vec!["--method", "top-down", "--k", "3", "--centre", "snap"],
            "centre does not apply",
        ),
        (
            vec!["--method", "lloyd", "--k", "3", "--distance", "angle"],
            "expected one of `geometric`, `geodesic`, `angular`",
        ),
    ] {
        let mut a = vec!["segment", mesh.as_str()];
        a.extend(args.iter().copied());
        a.extend(["-o", o.as_str()]);
        let r = run(&a);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {}", stderr(&r));
        assert!(stderr(&r).contains(msg), "{args:?}: {}", stderr(&r));
    }
    let r = run(&[
        "segment",
        "missing.ply",
        "--method",
        "lloyd",
        "--k",
        "2",
        "-o",
        &o,
    ]);
    assert_eq!(r.status.code(), Some(2));
}

#[test]
fn eval_prints_the_metrics_as_json() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("g.ply");
    write_ply(
        &mesh,
        &shapes::grid(2, 1, |_, _| 0.0),
        &PlyWriteOptions::default(),
    )
    .unwrap();
    let a = dir.path().join("a.seg");
    let b = dir.path().join("b.seg");
    write_seg(&a, &[0, 0, 1, 1]).unwrap();
    write_seg(&b, &[0, 0, 0, 1]).unwrap();
    let (m, a, b) = (
        mesh.display().to_string(),
        a.display().to_string(),
        b.display().to_string(),
    );
    let o = run(&["eval", &m, &a, &b, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in ["RI", "CD", "HD", "Rm", "Rf", "GCE", "LCE"] {
        assert!(v.get(key).is_some(), "{key} missing: {v}");
    }
    assert!((v["RI"].as_f64().unwrap() - 0.75).abs() < 1e-12);
    let o = run(&["eval", &m, &a, &b, "--json", "--exact-ri"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((v["RI"].as_f64().unwrap() - 0.5).abs() < 1e-12);
    // One segment: CD undefined, printed as null.
    let one = dir.path().join("one.seg");
    write_seg(&one, &[0; 4]).unwrap();
    let o = run(&["eval", &m, one.to_str().unwrap(), &b, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["CD"].is_null());
    // A reference with the wrong face count is an error.
    let short = dir.path().join("short.seg");
    write_seg(&short, &[0, 1]).unwrap();
    let o = run(&["eval", &m, &a, short.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
}

/// A small TOML scene for job tests (shared with the measure tests).
pub(crate) const SCENE_HEAD: &str = r#"
[canvas]
size = [64, 32]

[render]
points = 2000

[[curves]]
name = "c"

[[curves.keyframes]]
time = 0.0
p0 = [-1.0, 0.0]
p1 = [0.0, 1.0]
p2 = [1.0, 0.0]
"#;

#[test]
fn scene_jobs_run_after_the_frames() {
    let dir = tempfile::tempdir().unwrap();
    small_molar(dir.path());
    let scene = format!(
        "{SCENE_HEAD}
[[jobs]]
mesh = \"tooth.ply\"
method = \"lloyd\"
k = 3
iterations = 1

[[jobs]]
mesh = \"tooth.ply\"
method = \"watershed\"
k = 3
"
    );
    let p = write(dir.path(), "s.toml", &scene);
    let out = dir.path().join("out");
    let o = run(&["render", p.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("tooth.lloyd-geometric-k3-n1.seg").is_file());
    assert!(out.join("tooth.watershed-k3.markers.png").is_file());
    assert!(text(&o.stdout).contains("segmentation lloyd-geometric-k3-n1: 3 segments"));
}

#[test]
fn bad_scene_jobs_point_at_the_value() {
    let dir = tempfile::tempdir().unwrap();
    for (job, msg, marked) in [
        (
            "mesh = \"synthetic:molar\"\nmethod = \"lloyd\"\nk = 0",
            "at least 1",
            "0",
        ),
        (
            "mesh = \"synthetic:molar\"\nmethod = \"slic\"",
            "unknown method",
            "slic",
        ),
        (
            "mesh = \"nowhere.ply\"\nmethod = \"watershed\"",
            "not found",
            "nowhere.ply",
        ),
        (
            "mesh = \"synthetic:molar\"\nmethod = \"top-down\"",
            "needs k",
            "top-down",
        ),
        (
            "mesh = \"synthetic:molar\"\nmethod = \"lloyd\"\nk = 2\ncolour = 1",
            "unknown field",
            "colour",
        ),
    ] {
        let p = write(
            dir.path(),
            "bad.toml",
            &format!("{SCENE_HEAD}\n[[jobs]]\n{job}\n"),
        );
        let o = run(&["check", p.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{job}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(msg), "{job}: {e}");
        assert!(e.contains(marked), "{job}: {e}");
    }
}

#[test]
fn job_parameters_out_of_range_fail_check_at_the_parameter() {
    let dir = tempfile::tempdir().unwrap();
    for (job, key) in [
        (
            "mesh = \"synthetic:molar\"\nmethod = \"bottom-up\"\nthreshold = 5",
            "threshold = 5",
        ),
        (
            "mesh = \"synthetic:molar\"\nthreshold = -1\nscore = \"plane-fit\"\nmethod = \"bottom-up\"",
            "threshold = -1",
        ),
    ] {
        let scene = format!(
            "{SCENE_HEAD}\n[[jobs]]\nmesh = \"synthetic:molar\"\nmethod = \"lloyd\"\nk = 2\n\n[[jobs]]\n{job}\n"
        );
        let line = scene
            .lines()
            .position(|l| l == key)
            .expect("the parameter's line")
            + 1;
        let p = write(dir.path(), "range.toml", &scene);
        let o = run(&["check", p.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{job}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("job 2: threshold") && e.contains("out of range"),
            "{e}"
        );
        assert!(e.contains(&format!("range.toml:{line}:1")), "{job}: {e}");
        assert!(o.stdout.is_empty(), "nothing checked or rendered");
    }
}

#[test]
fn bundled_tooth_scene_checks() {
    let p = crate::util::root().join("scenes/tooth-segmentation.toml");
    let o = run(&["check", p.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn bundled_tooth_scene_renders_the_papers_figures() {
    // The whole comparison on a fresh clone: every job's four files (and the watershed's
    // marker figure), with the segment counts the jobs ask for.
    let dir = tempfile::tempdir().unwrap();
    let p = crate::util::root().join("scenes/tooth-segmentation.toml");
    let o = run(&[
        "render",
        p.to_str().unwrap(),
        "-o",
        dir.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let jobs = [
        ("bottom-up", None),
        ("bottom-up-plane-fit-k10", Some(10)),
        ("top-down-geometric-k20", Some(20)),
        ("top-down-geodesic-k20", Some(20)),
        ("top-down-geometric-k10", Some(10)),
        ("top-down-geodesic-k10", Some(10)),
        ("watershed-k4", Some(4)),
        ("lloyd-geometric-k10-n1", Some(10)),
        ("lloyd-geometric-k10-n4", Some(10)),
    ];
    for (tag, k) in jobs {
        for ext in ["seg", "ply", "png", "json"] {
            let f = dir.path().join(format!("synthetic-molar.{tag}.{ext}"));
            assert!(f.is_file(), "{}", f.display());
        }
        let json = std::fs::read_to_string(dir.path().join(format!("synthetic-molar.{tag}.json")));
        let v: serde_json::Value = serde_json::from_str(&json.unwrap()).unwrap();
        let segments = v["segments"].as_u64().unwrap();
        match k {
            Some(k) => assert_eq!(segments, k, "{tag}"),
            // The paper's threshold run gives many small segments.
            None => assert!(segments > 20, "{tag}: {segments}"),
        }
    }
    assert!(
        dir.path()
            .join("synthetic-molar.watershed-k4.markers.png")
            .is_file()
    );
    assert!(dir.path().join("tooth-segmentation_00000.png").is_file());
}

#[test]
fn a_segment_that_fails_part_way_replaces_none_of_its_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let tet = "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    let mesh = write(dir.path(), "m.off", tet);
    let out = dir.path().join("out");
    let segment = || {
        run(&[
            "segment",
            mesh.to_str().unwrap(),
            "--method",
            "lloyd",
            "--k",
            "2",
            "-o",
            out.to_str().unwrap(),
        ])
    };
    let o = segment();
    assert!(o.status.success(), "{}", stderr(&o));
    let file = |ext: &str| out.join(format!("m.lloyd-geometric-k2-n10.{ext}"));
    let before: Vec<Vec<u8>> = ["seg", "ply", "json"]
        .iter()
        .map(|e| std::fs::read(file(e)).unwrap())
        .collect();
    // Another mesh under the same name, and the picture's place taken by a directory: the
    // picture cannot be written, so neither are the labels, the mesh or the summary.
    write(
        dir.path(),
        "m.off",
        "OFF\n6 8 0\n1 0 0\n-1 0 0\n0 1 0\n0 -1 0\n0 0 1\n0 0 -1\n\
         3 0 2 4\n3 2 1 4\n3 1 3 4\n3 3 0 4\n3 2 0 5\n3 1 2 5\n3 3 1 5\n3 0 3 5\n",
    );
    std::fs::remove_file(file("png")).unwrap();
    std::fs::create_dir(file("png")).unwrap();
    let o = segment();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is a directory"), "{}", stderr(&o));
    for (ext, old) in ["seg", "ply", "json"].iter().zip(&before) {
        assert_eq!(
            &std::fs::read(file(ext)).unwrap(),
            old,
            ".{ext} was replaced"
        );
    }
    crate::watch::no_temp_files(&out);
    // With the way clear, all four are of the new mesh.
    std::fs::remove_dir(file("png")).unwrap();
    let o = segment();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(read_seg(&file("seg"), 8).unwrap().len(), 8);
    assert!(file("png").is_file());
}

/// Writes `mesh` as `name` in `dir` and returns its path.
fn mesh_file(dir: &std::path::Path, name: &str, mesh: &nimbus::mesh::Mesh) -> String {
    let path = dir.join(name);
    write_ply(&path, mesh, &PlyWriteOptions::default()).unwrap();
    path.to_str().unwrap().to_string()
}

/// `nimbus segment MESH --method bottom-up EXTRA -o DIR`: the labels of its one `.seg`.
fn bottom_up(mesh: &str, out: &std::path::Path, extra: &[&str], faces: usize) -> Vec<u32> {
    let mut args = vec!["segment", mesh, "--method", "bottom-up", "-o"];
    args.push(out.to_str().unwrap());
    args.extend_from_slice(extra);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let seg = std::fs::read_dir(out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "seg"))
        .unwrap();
    let labels = read_seg(&seg, faces).unwrap();
    std::fs::remove_dir_all(out).unwrap();
    labels
}

fn sizes(labels: &[u32]) -> Vec<usize> {
    let mut n = vec![0; *labels.iter().max().unwrap() as usize + 1];
    for &l in labels {
        n[l as usize] += 1;
    }
    n
}

#[test]
fn the_default_bottom_up_finds_the_two_slopes_of_a_roof_and_balances_a_sphere() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    // A roof: two planes of slope 1/2 meeting in a ridge along x = 20. The answer at k = 2
    // is its two slopes.
    let roof = nimbus::mesh::shapes::grid(40, 20, |x, _| -0.5 * (x - 20.0).abs());
    let roof_path = mesh_file(dir.path(), "roof.ply", &roof);
    let n = roof.face_count();
    let side = |f: usize| {
        let [a, b, c] = roof.faces()[f];
        let p = roof.positions();
        p[a as usize].x + p[b as usize].x + p[c as usize].x > 60.0
    };
    let labels = bottom_up(&roof_path, &out, &["--k", "2"], n);
    assert_eq!(sizes(&labels), vec![n / 2, n / 2], "the slopes are halves");
    let right = labels[(0..n).rfind(|&f| side(f)).unwrap()];
    assert!(
        (0..n).all(|f| (labels[f] == right) == side(f)),
        "split at the ridge"
    );

    // No flag at all on a sphere: ten segments of comparable size (by symmetry the answer has
    // no giant), where the normal score puts nearly everything in one.
    let sphere = nimbus::mesh::shapes::icosphere(3);
    let sphere_path = mesh_file(dir.path(), "sphere.ply", &sphere);
    let n = sphere.face_count();
    let default = sizes(&bottom_up(&sphere_path, &out, &[], n));
    assert_eq!(default.len(), 10);
    assert!(*default.iter().max().unwrap() < n / 4, "{default:?}");
    assert!(*default.iter().min().unwrap() > n / 40, "{default:?}");
    let normal = sizes(&bottom_up(&sphere_path, &out, &["--score", "normal"], n));
    assert!(*normal.iter().max().unwrap() > n / 2, "{normal:?}");
}
