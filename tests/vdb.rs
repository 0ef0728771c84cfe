//! `output::write_vdb`: OpenVDB itself reads the file back, through Debian's python3-openvdb.
//! Skipped with a message when the module is missing, required in CI (.ci/run installs it).

use std::io::Write;
use std::path::Path;
use std::process::Command;

use nimbus::output::{DenseGrid, write_vdb};

/// Debian's interpreter, which python3-openvdb installs into (a `python3` earlier on PATH, such
/// as a pyenv build, does not have the module).
pub(crate) const PYTHON: &str = "/usr/bin/python3";

/// Reads the grid `density` of the file argv[1] and prints what the test checks, as JSON, with
/// the values and active states at the coordinates in argv[2]. `{module}` is OpenVDB's Python
/// module: `pyopenvdb` in older releases (Debian 12 has OpenVDB 10), `openvdb` in newer ones.
const READ_BACK: &str = r#"
import json, sys
import {module} as vdb
grid = vdb.read(sys.argv[1], "density")
acc = grid.getAccessor()
coords = [tuple(c) for c in json.loads(sys.argv[2])]
print(json.dumps({
    "name": grid.name,
    "class": grid.gridClass,
    "voxel_size": list(grid.transform.voxelSize()),
    "active": grid.activeVoxelCount(),
    "bbox": [list(c) for c in grid.evalActiveVoxelBoundingBox()],
    "world_000": list(grid.transform.indexToWorld((0, 0, 0))),
    "values": [acc.getValue(c) for c in coords],
    "on": [acc.isValueOn(c) for c in coords],
}))
"#;

/// The OpenVDB module that /usr/bin/python3 imports; `None` (after saying so) when there is
/// none, which fails the test in CI.
pub(crate) fn openvdb_module() -> Option<&'static str> {
    let imports = |m: &str| {
        Command::new(PYTHON)
            .args(["-c", &format!("import {m}")])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    let module = ["pyopenvdb", "openvdb"].into_iter().find(|m| imports(m));
    if module.is_none() {
        assert!(
            std::env::var_os("CI").is_none(),
            "{PYTHON} cannot import pyopenvdb or openvdb in CI: install the Debian package \
             python3-openvdb (.ci/run does when it is root)"
        );
        // Straight to stderr, not eprintln!, which the test harness captures from passing tests.
        let _ = writeln!(
            std::io::stderr(),
            "skipped: python3-openvdb not installed (apt-get install python3-openvdb)"
        );
    }
    module
}

/// 20 x 13 x 9 voxels: a Gaussian blob (cut to 0 below 1e-3), three isolated positive voxels
/// (two at opposite corners) and one negative voxel, which is stored but inactive.
fn pattern() -> ([u32; 3], Vec<f32>) {
    let dims = [20, 13, 9];
    let [nx, ny, nz] = dims.map(|d| d as usize);
    let mut values = vec![0.0f32; nx * ny * nz];
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let d = [i as f64 - 9.5, j as f64 - 6.0, k as f64 - 4.0];
                let g = (-(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) / (2.0 * 2.5 * 2.5)).exp();
                if g >= 1e-3 {
                    values[(k * ny + j) * nx + i] = g as f32;
                }
            }
        }
    }
    for ([i, j, k], v) in [
        ([0, 0, 0], 2.0),
        ([19, 12, 8], 3.0),
        ([17, 1, 7], 0.75),
        ([1, 11, 2], -0.5),
    ] {
        values[(k * ny + j) * nx + i] = v;
    }
    (dims, values)
}

#[test]
fn openvdb_reads_back_the_grid() {
    let Some(module) = openvdb_module() else {
        return;
    };
    let (dims, values) = pattern();
    let grid = DenseGrid {
        dims,
        voxel_size: 0.25,
        origin: [-1.5, 2.0, 0.5],
        values: &values,
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cloud.vdb");
    write_vdb(&path, "density", &grid).unwrap();

    let probes: [[usize; 3]; 8] = [
        [9, 6, 4],
        [10, 6, 4],
        [7, 5, 3],
        [0, 0, 0],
        [19, 12, 8],
        [17, 1, 7],
        [1, 11, 2],
        [19, 0, 0],
    ];
    let v = read_back(module, &path, &probes);
    println!("{v}");

    let index = |[i, j, k]: [usize; 3]| (k * 13 + j) * 20 + i;
    let active = values.iter().filter(|&&v| v > 0.0).count();
    assert_eq!(v["name"], "density");
    assert_eq!(v["class"], "fog volume");
    assert_eq!(v["voxel_size"], serde_json::json!([0.25, 0.25, 0.25]));
    assert_eq!(v["active"], active);
    assert_eq!(v["bbox"], serde_json::json!([[0, 0, 0], [19, 12, 8]]));
    assert_eq!(v["world_000"], serde_json::json!([-1.5, 2.0, 0.5]));
    for (n, &c) in probes.iter().enumerate() {
        let want = values[index(c)];
        let got = v["values"][n].as_f64().unwrap();
        assert!(
            (got - f64::from(want)).abs() <= 1e-6,
            "{c:?}: {got} != {want}"
        );
        assert_eq!(v["on"][n], want > 0.0, "{c:?}: active state of {want}");
    }
}

/// What OpenVDB reads from `path`, with the values at `probes`.
fn read_back(module: &str, path: &Path, probes: &[[usize; 3]]) -> serde_json::Value {
    let o = Command::new(PYTHON)
        .args(["-c", &READ_BACK.replace("{module}", module)])
        .arg(path)
        .arg(serde_json::to_string(probes).unwrap())
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "OpenVDB cannot read the file: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}
