//! `nimbus info` and `nimbus view` as a user runs them.

use std::path::Path;
use std::process::{Command, Output};

use nimbus::mesh::{PlyWriteOptions, shapes, write_ply, write_seg};

fn nimbus(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_nimbus"))
        .args(args)
        .output()
        .expect("run nimbus")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn write_sphere(dir: &Path) -> String {
    let p = dir.join("s.ply");
    write_ply(&p, &shapes::icosphere(2), &PlyWriteOptions::default()).unwrap();
    p.display().to_string()
}

#[test]
fn info_json_has_the_documented_keys() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_sphere(dir.path());
    let out = nimbus(&["info", &p, "--json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["vertices"], 162);
    assert_eq!(v["faces"], 320);
    assert_eq!(v["edges"], 480);
    assert_eq!(v["boundary_loops"], 0);
    assert_eq!(v["components"], 1);
    assert_eq!(v["non_manifold_edges"], 0);
    assert_eq!(v["closed"], true);
    assert!(v["area"].as_f64().unwrap() > 12.0);
}

#[test]
fn info_table_says_open_and_triangulated() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("sq.off");
    std::fs::write(&p, "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n").unwrap();
    let out = nimbus(&["info", p.to_str().unwrap()]);
    let s = text(&out.stdout);
    assert!(out.status.success());
    assert!(
        s.contains("1 with more than 3 sides were triangulated"),
        "{s}"
    );
    assert!(
        s.contains("closed                 no (1 boundary loop"),
        "{s}"
    );
}

#[test]
fn bad_input_exits_with_2_and_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("broken.off");
    std::fs::write(&p, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n").unwrap();
    for args in [
        vec!["info", p.to_str().unwrap()],
        vec!["info", "/nonexistent/mesh.ply"],
        vec!["info", dir.path().to_str().unwrap()],
        vec!["view", p.to_str().unwrap(), "-o", "/tmp/never.png"],
    ] {
        let out = nimbus(&args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            text(&out.stderr)
        );
        let err = text(&out.stderr);
        assert!(err.starts_with("error: "), "{err}");
        assert!(err.contains(args[1].rsplit('/').next().unwrap()), "{err}");
    }
    let out = nimbus(&["info", p.to_str().unwrap()]);
    assert!(text(&out.stderr).contains("face 0 refers to vertex 5"));
}

#[test]
fn view_writes_a_png_of_the_requested_size() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_sphere(dir.path());
    let seg = dir.path().join("s.seg");
    write_seg(&seg, &(0..320).map(|f| f / 40).collect::<Vec<u32>>()).unwrap();
    let out_png = dir.path().join("v.png");
    let out = nimbus(&[
        "view",
        &p,
        "-o",
        out_png.to_str().unwrap(),
        "--views",
        "top,iso,30:10",
        "--size",
        "150x40",
        "--labels",
        seg.to_str().unwrap(),
        "--highlight",
        "2",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let img = image::open(&out_png).unwrap();
    assert_eq!((img.width(), img.height()), (150, 40));
    // Negative values read as values, not flags.
    let out = nimbus(&[
        "view",
        &p,
        "-o",
        out_png.to_str().unwrap(),
        "--up",
        "-y",
        "--views",
        "-30:-10",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("up -y"), "{}", text(&out.stderr));
    // Usage errors are exit code 2 too.
    for bad in [
        vec!["view", &p, "-o", "x.gif"],
        vec!["view", &p, "-o", "x.png", "--turntable", "3"],
        vec!["view", &p, "-o", "x.png", "--views", "sideways"],
        vec!["view", &p, "-o", "x.png", "--size", "0x10"],
        vec!["view", &p, "-o", "x.png", "--highlight", "1"],
    ] {
        assert_eq!(nimbus(&bad).status.code(), Some(2), "{bad:?}");
    }
}

#[test]
fn turntable_gif_has_n_frames() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_sphere(dir.path());
    let gif_path = dir.path().join("t.gif");
    let out = nimbus(&[
        "view",
        &p,
        "-o",
        gif_path.to_str().unwrap(),
        "--turntable",
        "5",
        "--size",
        "40x30",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let file = std::fs::File::open(&gif_path).unwrap();
    let mut d = gif::DecodeOptions::new().read_info(file).unwrap();
    let mut frames = 0;
    while let Some(f) = d.read_next_frame().unwrap() {
        assert_eq!((f.width, f.height), (40, 30));
        frames += 1;
    }
    assert_eq!(frames, 5);
}

#[test]
fn view_to_ply_exports_the_segment_colours() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_sphere(dir.path());
    let seg = dir.path().join("s.seg");
    let labels: Vec<u32> = (0..320).map(|f| f / 40).collect();
    write_seg(&seg, &labels).unwrap();
    for (flag, vertices) in [(None, 162), (Some("--unwelded"), 960)] {
        let out_ply = dir.path().join("c.ply");
        let mut args = vec![
            "view",
            &p,
            "-o",
            out_ply.to_str().unwrap(),
            "--labels",
            seg.to_str().unwrap(),
        ];
        args.extend(flag);
        let out = nimbus(&args);
        assert!(out.status.success(), "{}", text(&out.stderr));
        let back = nimbus::mesh::load_mesh(&out_ply).unwrap().mesh;
        assert_eq!(back.vertex_count(), vertices);
        let bytes = std::fs::read(&out_ply).unwrap();
        let header = text(&bytes[..bytes.windows(10).position(|w| w == b"end_header").unwrap()]);
        assert!(header.contains("property uchar red"), "{header}");
    }
}

#[test]
fn info_says_every_count_and_the_format_by_name_and_verbose_adds_timings() {
    let dir = tempfile::tempdir().unwrap();
    let tet = "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    let mesh = crate::util::write(dir.path(), "t.off", tet);
    let mesh = mesh.to_str().unwrap();
    let o = crate::util::run(&["info", mesh]);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(out.contains("t.off (OFF)"), "{out}");
    // Zero is an answer: these rows are there for a clean mesh too.
    assert!(out.contains("unreferenced vertices  0"), "{out}");
    assert!(out.contains("duplicate vertices     0"), "{out}");
    assert_eq!(crate::util::stderr(&o), "");
    let o = crate::util::run(&["-v", "info", mesh]);
    assert!(
        crate::util::stderr(&o).contains(" ms"),
        "{}",
        crate::util::stderr(&o)
    );

    let out_dir = dir.path().join("seg");
    let seg = |extra: &[&str]| {
        let mut args = vec!["segment", mesh, "--method", "lloyd", "--k", "2", "-o"];
        args.push(out_dir.to_str().unwrap());
        args.extend_from_slice(extra);
        crate::util::stderr(&crate::util::run(&args))
    };
    let normal = seg(&[]);
    let verbose = seg(&["-v"]);
    assert!(!normal.contains("segmented in"), "{normal}");
    assert!(
        verbose.contains("segmented in") && verbose.contains(" bytes)"),
        "{verbose}"
    );
}
