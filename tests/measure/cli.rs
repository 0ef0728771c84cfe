//! `nimbus measure` from the command line, on generated fixtures: batches, JSON and CSV,
//! failures per mesh, bad input, maps and scene jobs.

use std::path::{Path, PathBuf};

use glam::DVec3;
use nimbus::mesh::shapes::{grid, icosphere};
use nimbus::mesh::{Mesh, PlyWriteOptions, load_mesh, write_ply};

use crate::segment::cli::SCENE_HEAD;
use crate::util::{decode_png, run, stderr, write};

/// A bumpy open height field, cusps up, its grid jittered (molaR's duplicate filter wipes out
/// a regular grid's footprint): a stand-in tooth every measure succeeds on.
fn bumpy() -> Mesh {
    let g = grid(24, 20, |x, y| {
        1.5 * (0.5 * x).sin() * (0.45 * y).cos() + 0.02 * x * y - 0.1 * (x - 12.0).powi(2) / 12.0
    });
    let jittered = g
        .positions()
        .iter()
        .map(|p| {
            let dx = 0.2 * (7.3 * p.y + 1.1 * p.x).sin();
            let dy = 0.2 * (5.1 * p.x + 2.3 * p.y).cos();
            DVec3::new(p.x + dx, p.y + dy, p.z)
        })
        .collect();
    Mesh::new(jittered, g.faces().to_vec()).unwrap()
}

fn save(dir: &Path, name: &str, mesh: &Mesh) -> PathBuf {
    let p = dir.join(name);
    write_ply(&p, mesh, &PlyWriteOptions::default()).unwrap();
    p
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn json_rows(stdout: &[u8]) -> Vec<serde_json::Value> {
    let v: serde_json::Value = serde_json::from_slice(stdout).expect("JSON on stdout");
    v.as_array().expect("a list").clone()
}

#[test]
fn json_rows_have_the_pinned_keys() {
    let dir = tempfile::tempdir().unwrap();
    let p = save(dir.path(), "bumpy.ply", &bumpy());
    let o = run(&["measure", p.to_str().unwrap(), "--json", "--alpha", "50"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = json_rows(&o.stdout);
    assert_eq!(rows.len(), 1);
    let r = &rows[0];
    assert_eq!(r["faces"], 24 * 20 * 2);
    assert_eq!(r["vertices"], 25 * 21);
    assert!(r["mesh"].as_str().unwrap().ends_with("bumpy.ply"));
    let keys = |v: &serde_json::Value| {
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    let sorted = |k: &[&str]| {
        let mut v: Vec<String> = k.iter().map(|s| s.to_string()).collect();
        v.sort();
        v
    };
    let dne = [
        "total",
        "convex",
        "concave",
        "convex_area",
        "concave_area",
        "boundary_faces",
        "outlier_faces",
    ];
    assert_eq!(keys(&r["dne"]), sorted(&dne));
    for k in ["rfi", "area_3d", "area_2d"] {
        assert!(r["rfi"][k].is_number(), "rfi.{k}: {}", r["rfi"]);
    }
    assert_eq!(keys(&r["opc"]), sorted(&["patches", "per_bin"]));
    assert_eq!(r["opc"]["per_bin"].as_array().unwrap().len(), 8);
    assert_eq!(keys(&r["opcr"]), sorted(&["mean", "runs"]));
    assert_eq!(r["opcr"]["runs"].as_array().unwrap().len(), 8);
    assert_eq!(keys(&r["slope"]), sorted(&["mean"]));
    assert_eq!(keys(&r["arc"]), sorted(&["mean", "positive", "negative"]));
    assert_eq!(r["mode"]["size"], "molar");
    // --only keeps only the named measures; --fix is reported in the mode.
    let o = run(&[
        "measure",
        p.to_str().unwrap(),
        "--json",
        "--only",
        "slope,dne",
        "--fix",
        "size,slope",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = &json_rows(&o.stdout)[0];
    assert!(r.get("rfi").is_none() && r.get("opc").is_none());
    assert!(r["slope"]["mean"].is_number() && r["dne"]["total"].is_number());
    assert_eq!(r["mode"]["size"], "centroid");
    assert_eq!(r["mode"]["slope"], "exact");
    assert_eq!(r["mode"]["kappa"], "molar");
}

#[test]
fn a_batch_goes_on_past_bad_meshes_and_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("teeth");
    std::fs::create_dir(&d).unwrap();
    save(&d, "a.ply", &bumpy());
    save(&d, "c.ply", &bumpy());
    write(&d, "b.ply", "ply\nformat ascii 1.0\nelement vertex 3\n");
    write(&d, "nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n");
    write(&d, "empty.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n");
    write(&d, "notes.txt", "not a mesh");
    let csv = dir.path().join("out.csv");
    let o = run(&[
        "measure",
        d.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--alpha",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    for bad in ["b.ply", "nan.obj", "empty.off"] {
        assert!(e.contains(bad), "stderr names {bad}: {e}");
    }
    assert!(e.contains("3 of 5 meshes"), "{e}");
    let table = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines.len(), 6, "{table}");
    assert!(lines[0].starts_with("mesh,faces,vertices,error,dne_total,"));
    let columns = lines[0].split(',').count();
    // Sorted: a.ply, b.ply, c.ply, empty.off, nan.obj.
    for (line, ok) in lines[1..].iter().zip([true, false, true, false, false]) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), columns, "{line}");
        assert_eq!(!cells[4].is_empty(), ok, "{line}");
        assert_eq!(cells[3].is_empty(), ok, "{line}");
    }
    // The same batch as JSON: failed rows carry the error and the file.
    let o = run(&["measure", d.to_str().unwrap(), "--json", "--only", "opc"]);
    assert_eq!(o.status.code(), Some(2));
    let rows = json_rows(&o.stdout);
    assert_eq!(rows.len(), 5);
    assert!(rows[1]["error"].as_str().unwrap().contains("b.ply"));
    assert!(rows[0]["opc"]["patches"].is_number());
}

#[test]
fn a_closed_mesh_measures_without_a_footprint() {
    let dir = tempfile::tempdir().unwrap();
    let p = save(dir.path(), "ball.ply", &icosphere(2));
    let o = run(&[
        "measure",
        p.to_str().unwrap(),
        "--json",
        "--boundary-discard",
        "none",
    ]);
    assert!(
        o.status.success(),
        "a measure error is not a mesh failure: {}",
        stderr(&o)
    );
    let r = &json_rows(&o.stdout)[0];
    assert!(r["dne"]["total"].as_f64().unwrap() > 0.0);
    assert!(
        r["rfi"]["error"]
            .as_str()
            .unwrap()
            .contains("closed surface"),
        "{}",
        r["rfi"]
    );
    assert!(stderr(&o).contains("closed surface"));
    // In CSV the RFI cells are empty and the error is in the row.
    let csv = dir.path().join("ball.csv");
    let o = run(&[
        "measure",
        p.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let table = std::fs::read_to_string(&csv).unwrap();
    let row: Vec<&str> = table.lines().nth(1).unwrap().split(',').collect();
    assert!(
        row[3].contains("rfi: the footprint of a closed surface"),
        "{table}"
    );
    assert_eq!(row[11], "", "rfi_rfi is empty: {table}");
}

#[test]
fn zero_area_faces_are_dropped_and_an_upside_down_mesh_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let m = bumpy();
    let mut faces = m.faces().to_vec();
    faces.push([0, 0, 1]);
    faces.push([2, 2, 2]);
    let p = save(
        dir.path(),
        "degenerate.ply",
        &Mesh::new(m.positions().to_vec(), faces).unwrap(),
    );
    let o = run(&[
        "measure",
        p.to_str().unwrap(),
        "--json",
        "--only",
        "dne,slope",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = &json_rows(&o.stdout)[0];
    assert_eq!(r["faces"], 24 * 20 * 2);
    assert!(
        r["warnings"][0]
            .as_str()
            .unwrap()
            .contains("2 zero-area faces"),
        "{r}"
    );
    // Turned upside down (winding kept): most normals point down.
    let flipped: Vec<DVec3> = m
        .positions()
        .iter()
        .map(|p| DVec3::new(p.x, -p.y, -p.z))
        .collect();
    let p = save(
        dir.path(),
        "down.ply",
        &Mesh::new(flipped, m.faces().to_vec()).unwrap(),
    );
    let o = run(&["measure", p.to_str().unwrap(), "--only", "slope"]);
    assert!(o.status.success());
    assert!(stderr(&o).contains("point down"), "{}", stderr(&o));
}

#[test]
fn bad_flags_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    let p = save(dir.path(), "bumpy.ply", &bumpy());
    let p = p.to_str().unwrap();
    for args in [
        vec!["measure", p, "--outliers", "100"],
        vec!["measure", p, "--alpha", "0"],
        vec!["measure", p, "--only", "volume"],
        vec!["measure", p, "--boundary-discard", "edge"],
        vec!["measure", p, "--map", "dne", "-o", "out.gif"],
        vec!["measure", "/nonexistent/tooth.ply"],
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}");
    }
}

#[test]
fn maps_render_png_with_legend_and_write_a_coloured_ply() {
    let dir = tempfile::tempdir().unwrap();
    let p = save(dir.path(), "bumpy.ply", &bumpy());
    for kind in ["dne", "opc", "slope", "arc"] {
        let out = dir.path().join(format!("{kind}.png"));
        let o = run(&[
            "measure",
            p.to_str().unwrap(),
            "--map",
            kind,
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{kind}: {}", stderr(&o));
        let (w, h, _, pixels) = decode_png(&out);
        assert_eq!(w, 1200);
        assert!(h > 600, "a legend strip below the two views");
        // Not a blank picture: many distinct colours.
        let mut colours: Vec<&[u8]> = pixels.chunks(3).collect();
        colours.sort();
        colours.dedup();
        assert!(colours.len() > 50, "{kind}: {} colours", colours.len());
    }
    let out = dir.path().join("opc.ply");
    let o = run(&[
        "measure",
        p.to_str().unwrap(),
        "--map",
        "opc",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(load_mesh(&out).unwrap().mesh.face_count(), 24 * 20 * 2);
    let header = std::fs::read(&out).unwrap();
    assert!(text(&header[..400]).contains("property uchar red"));
}

#[test]
fn scene_measure_jobs_write_json_beside_segmentations() {
    let dir = tempfile::tempdir().unwrap();
    save(dir.path(), "bumpy.ply", &bumpy());
    let scene = format!(
        "{SCENE_HEAD}
[[jobs]]
mesh = \"bumpy.ply\"
measure = [\"dne\", \"opc\"]
min_faces = 2
boundary_discard = \"leg\"

[[jobs]]
mesh = \"synthetic:molar\"
method = \"watershed\"
k = 3
"
    );
    let p = write(dir.path(), "s.toml", &scene);
    let out = dir.path().join("out");
    let o = run(&["render", p.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("bumpy.measure.json")).unwrap()).unwrap();
    assert!(json["dne"]["total"].is_number());
    assert_eq!(json["params"]["min_faces"], 2);
    assert_eq!(json["params"]["boundary_discard"], "leg");
    assert!(json.get("rfi").is_none());
    assert!(out.join("synthetic-molar.watershed-k3.seg").is_file());
    // The same numbers as the command line.
    let cli = run(&[
        "measure",
        dir.path().join("bumpy.ply").to_str().unwrap(),
        "--json",
        "--only",
        "dne,opc",
        "--min-faces",
        "2",
        "--boundary-discard",
        "leg",
    ]);
    let rows = json_rows(&cli.stdout);
    assert_eq!(rows[0]["dne"], json["dne"]);
    assert_eq!(rows[0]["opc"], json["opc"]);
}

#[test]
fn bad_measure_jobs_fail_check_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    save(dir.path(), "bumpy.ply", &bumpy());
    for (job, msg) in [
        ("mesh = \"bumpy.ply\"\nmeasure = [\"volume\"]", "volume"),
        (
            "mesh = \"bumpy.ply\"\nmeasure = [\"dne\"]\noutliers = 150",
            "outliers",
        ),
        (
            "mesh = \"bumpy.ply\"\nmeasure = [\"dne\"]\nk = 3",
            "`k` does not apply",
        ),
        (
            "mesh = \"bumpy.ply\"\nmeasure = [\"dne\"]\nmethod = \"lloyd\"",
            "not both",
        ),
        ("mesh = \"bumpy.ply\"", "needs `method`"),
        ("mesh = \"gone.ply\"\nmeasure = [\"dne\"]", "not found"),
        (
            "mesh = \"bumpy.ply\"\nmeasure = [\"dne\"]\nboundary_discard = \"rim\"",
            "rim",
        ),
    ] {
        let p = write(
            dir.path(),
            "bad.toml",
            &format!("{SCENE_HEAD}\n[[jobs]]\n{job}\n"),
        );
        let o = run(&["check", p.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{job}: {}", stderr(&o));
        assert!(stderr(&o).contains(msg), "{job}: {}", stderr(&o));
    }
}

#[test]
fn quiet_and_verbose_follow_the_conventions() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = save(dir.path(), "bumpy.ply", &bumpy());
    let csv = dir.path().join("rows.csv");
    let args = [
        "measure",
        mesh.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ];

    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(text(&o.stdout), "", "the status line belongs on stderr");
    assert!(stderr(&o).contains("wrote "), "{}", stderr(&o));
    assert!(
        !stderr(&o).contains("measured 1 mesh in"),
        "timings only with --verbose"
    );

    let mut quiet = args.to_vec();
    quiet.push("--quiet");
    let o = run(&quiet);
    assert!(o.status.success());
    assert_eq!(
        (text(&o.stdout), stderr(&o)),
        (String::new(), String::new())
    );
    assert!(csv.exists());

    let mut verbose = args.to_vec();
    verbose.push("--verbose");
    let o = run(&verbose);
    assert!(o.status.success());
    assert!(stderr(&o).contains("measured 1 mesh in"), "{}", stderr(&o));

    // The table is the result: stdout, even with --quiet.
    let o = run(&["measure", mesh.to_str().unwrap(), "--only", "dne", "-q"]);
    assert!(o.status.success());
    assert!(text(&o.stdout).contains("DNE "), "{}", text(&o.stdout));
}
