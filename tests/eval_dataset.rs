//! `nimbus eval --dataset DIR PRED_DIR`: a benchmark directory scored per mesh, per reference,
//! per category and overall; missing predictions listed; the chart.

use std::path::Path;

use crate::util::*;

/// An octahedron: 8 faces, 4 in the upper half and 4 in the lower.
const OCTAHEDRON: &str = "OFF\n6 8 0\n1 0 0\n-1 0 0\n0 1 0\n0 -1 0\n0 0 1\n0 0 -1\n\
    3 0 2 4\n3 2 1 4\n3 1 3 4\n3 3 0 4\n3 2 0 5\n3 1 2 5\n3 3 1 5\n3 0 3 5\n";

fn seg(labels: &[u32]) -> String {
    labels.iter().map(|l| format!("{l}\n")).collect()
}

/// Meshes 1 (Human) and 21 (Cup), two humans each; predictions for 1 and 21, none for 41.
fn benchmark(dir: &Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let data = dir.join("psb");
    let halves = seg(&[0, 0, 0, 0, 1, 1, 1, 1]);
    let quarters = seg(&[0, 0, 1, 1, 2, 2, 3, 3]);
    for id in ["1", "21", "41"] {
        std::fs::create_dir_all(data.join("off")).unwrap();
        std::fs::create_dir_all(data.join("seg").join(id)).unwrap();
        std::fs::write(data.join("off").join(format!("{id}.off")), OCTAHEDRON).unwrap();
        std::fs::write(
            data.join("seg").join(id).join(format!("{id}_0.seg")),
            &halves,
        )
        .unwrap();
        std::fs::write(
            data.join("seg").join(id).join(format!("{id}_1.seg")),
            &quarters,
        )
        .unwrap();
    }
    let pred = dir.join("pred");
    std::fs::create_dir(&pred).unwrap();
    std::fs::write(pred.join("1.seg"), &halves).unwrap();
    std::fs::write(pred.join("21.seg"), seg(&[0; 8])).unwrap();
    (data, pred)
}

#[test]
fn a_benchmark_directory_is_scored_per_category_with_missing_meshes_listed() {
    let dir = tempfile::tempdir().unwrap();
    let (data, pred) = benchmark(dir.path());
    let (d, p) = (data.to_str().unwrap(), pred.to_str().unwrap());
    let o = run(&["eval", "--dataset", d, p]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    for needle in ["Human", "Cup", "overall"] {
        assert!(out.contains(needle), "{needle}: {out}");
    }
    // What is missing is a warning, on stderr: stdout is the table alone.
    assert!(!out.contains("missing"), "{out}");
    assert!(
        stderr(&o).contains("warning: missing predictions (1) in"),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).ends_with(": 41\n"), "{}", stderr(&o));

    let o = run(&["eval", "--dataset", d, p, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["missing"], serde_json::json!(["41"]));
    let m = &v["meshes"][0];
    assert_eq!(
        (m["id"].as_str(), m["category"].as_str()),
        (Some("1"), Some("Human"))
    );
    assert_eq!(m["reference_count"], 2);
    let per = m["per_reference"].as_array().unwrap();
    assert_eq!(per.len(), 2);
    assert_eq!(per[0]["reference"], "1_0.seg");
    // The prediction is the first human exactly: no disagreement with it.
    assert_eq!(per[0]["RI"], 0.0);
    assert!(per[1]["RI"].as_f64().unwrap() > 0.0);
    for key in ["RI", "CD", "HD", "Rm", "Rf", "GCE", "LCE", "GCEf", "LCEf"] {
        assert!(per[1].get(key).is_some(), "{key}");
    }
    // One segment against halves and quarters: the Cup's error is the larger.
    let cat = |name: &str| {
        v["categories"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name)
            .unwrap()["mean"]["RI"]
            .as_f64()
            .unwrap()
    };
    assert!(cat("Cup") > cat("Human"));
    assert_eq!(v["overall"]["meshes"], 2);
}

#[test]
fn the_chart_has_a_bar_per_category_and_the_human_baseline() {
    let dir = tempfile::tempdir().unwrap();
    let (data, pred) = benchmark(dir.path());
    let png = dir.path().join("chart.png");
    let o = run(&[
        "eval",
        "--dataset",
        data.to_str().unwrap(),
        pred.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
        "--metric",
        "RI",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // Halves against quarters, the one pair of humans.
    let human = v["meshes"][0]["human"]["RI"].as_f64().unwrap();
    assert!(human > 0.0, "{human}");
    let (w, h, channels, px) = decode_png(&png);
    assert!(w > 600 && h > 100 && channels == 3, "{w}x{h}");
    let count = |rgb: [u8; 3]| px.chunks(3).filter(|p| *p == rgb).count();
    assert!(count(nimbus::render::chart::VALUE_COLOUR) > 100);
    assert!(count(nimbus::render::chart::BASELINE_COLOUR) > 100);
    let o = run(&[
        "eval",
        "--dataset",
        data.to_str().unwrap(),
        pred.to_str().unwrap(),
        "--metric",
        "XX",
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn single_mesh_json_counts_its_references() {
    let dir = tempfile::tempdir().unwrap();
    let (data, _) = benchmark(dir.path());
    let mesh = data.join("off/1.off");
    let refs = data.join("seg/1");
    let (a, b) = (refs.join("1_0.seg"), refs.join("1_1.seg"));
    let args = [
        mesh.to_str().unwrap(),
        a.to_str().unwrap(),
        a.to_str().unwrap(),
        b.to_str().unwrap(),
    ];
    let o = run(&[&["eval"][..], &args, &["--json"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["reference_count"], 2);
    assert!(v["RI"].as_f64().unwrap() > 0.0);
}

#[test]
fn scoring_nothing_is_an_error_that_names_what_is_missing() {
    let dir = tempfile::tempdir().unwrap();
    let (data, _) = benchmark(dir.path());
    let d = data.to_str().unwrap();
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let chart = dir.path().join("chart.png");
    let e = empty.to_str().unwrap();
    for extra in [
        vec![],
        vec!["--json"],
        vec!["--plot", chart.to_str().unwrap()],
    ] {
        let mut args = vec!["eval", "--dataset", d, e];
        args.extend(extra.iter().copied());
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(
            err.contains("a prediction for none of the 3 meshes") && err.contains("1, 21, 41"),
            "{err}"
        );
        assert!(o.stdout.is_empty(), "{args:?}");
    }
    assert!(!chart.exists());

    // Predictions that are not files are errors that say what they are, not "missing".
    let odd = dir.path().join("odd");
    std::fs::create_dir_all(odd.join("1.seg")).unwrap();
    let o = run(&["eval", "--dataset", d, odd.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("1.seg"), "{}", stderr(&o));
    std::fs::remove_dir(odd.join("1.seg")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", odd.join("1.seg")).unwrap();
    let o = run(&["eval", "--dataset", d, odd.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
}

#[test]
fn segment_outputs_are_scored_as_they_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let (data, _) = benchmark(dir.path());
    let pred = dir.path().join("watershed");
    // The obvious loop: one `segment -o PRED` per mesh, then `eval --dataset DIR PRED`.
    for id in ["1", "21", "41"] {
        let mesh = data.join("off").join(format!("{id}.off"));
        let o = run(&[
            "segment",
            mesh.to_str().unwrap(),
            "--method",
            "watershed",
            "--k",
            "2",
            "-o",
            pred.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert!(pred.join("1.watershed-k2.seg").is_file());
    let (d, p) = (data.to_str().unwrap(), pred.to_str().unwrap());
    let o = run(&["eval", "--dataset", d, p, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["overall"]["meshes"], 3, "{v}");
    assert_eq!(v["missing"], serde_json::json!([]));
    assert!(!stderr(&o).contains("missing"), "{}", stderr(&o));

    // A second method's outputs in the same folder: which one is meant is not guessed.
    let mesh = data.join("off").join("21.off");
    let o = run(&[
        "segment",
        mesh.to_str().unwrap(),
        "--method",
        "lloyd",
        "--k",
        "2",
        "-o",
        p,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&["eval", "--dataset", d, p]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("2 predictions for mesh 21")
            && err.contains("21.lloyd-geometric-k2")
            && err.contains("21.watershed-k2.seg"),
        "{err}"
    );
}
