//! The curvature estimators against the analytic meshes of `$NIMBUS_DATA/curvature`:
//! Rusinkiewicz with the bar its README proposes (at or below the reference implementation's
//! errors), and the k-ring quadric fit against the README's libigl quadric rows.

use std::path::Path;

use nimbus::mesh::curvature::{Curvature, principal_curvatures, quadric_curvatures};
use nimbus::mesh::{Topology, load_mesh};

use crate::mesh::data_dir;

/// The analytic (k1, k2) stored per vertex after x, y, z (binary little-endian floats).
fn truth(path: &Path) -> Vec<(f64, f64)> {
    let bytes = std::fs::read(path).unwrap();
    let end = b"end_header\n";
    let h = bytes.windows(end.len()).position(|w| w == end).unwrap() + end.len();
    let header = std::str::from_utf8(&bytes[..h]).unwrap();
    let nv: usize = header
        .lines()
        .find_map(|l| l.strip_prefix("element vertex "))
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let f = |o: usize| f64::from(f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap()));
    (0..nv)
        .map(|i| (f(h + 20 * i + 12), f(h + 20 * i + 16)))
        .collect()
}

/// (k1 RMS, k1 max, k2 RMS, k2 max) of the relative errors, as the README defines them.
fn errors(name: &str) -> Option<[f64; 4]> {
    errors_of(name, "rusinkiewicz", principal_curvatures)
}

/// [`errors`] of the quadric fit over `rings` rings.
fn quadric_errors(name: &str, rings: usize) -> Option<[f64; 4]> {
    errors_of(name, &format!("quadric r{rings}"), |m| {
        quadric_curvatures(m, &Topology::new(m), rings)
    })
}

fn errors_of(
    name: &str,
    method: &str,
    estimate: impl Fn(&nimbus::mesh::Mesh) -> Curvature,
) -> Option<[f64; 4]> {
    let path = data_dir("curvature")?.join(name);
    let mesh = load_mesh(&path).unwrap().mesh;
    let t = truth(&path);
    let c = estimate(&mesh);
    let (mut s1, mut m1, mut s2, mut m2) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (v, &(a, b)) in t.iter().enumerate() {
        let scale = a.abs().max(b.abs());
        let e1 = (c.k1[v] - a).abs() / scale;
        let e2 = (c.k2[v] - b).abs() / scale;
        s1 += e1 * e1;
        s2 += e2 * e2;
        m1 = m1.max(e1);
        m2 = m2.max(e2);
    }
    let n = t.len() as f64;
    let e = [(s1 / n).sqrt(), m1, (s2 / n).sqrt(), m2];
    eprintln!(
        "{name} {method}: k1 RMS {:.3e} max {:.3e}, k2 RMS {:.3e} max {:.3e}",
        e[0], e[1], e[2], e[3]
    );
    Some(e)
}

/// Checks `errors(name)` against the reference row (k1 RMS, k1 max, k2 RMS, k2 max), with 2 %
/// slack for float rounding.
fn at_or_below(name: &str, reference: [f64; 4]) {
    let Some(e) = errors(name) else { return };
    for (i, (&got, &bar)) in e.iter().zip(&reference).enumerate() {
        assert!(
            got <= bar * 1.02,
            "{name}: error {i} is {got:.3e}, over the bar {bar:.3e}"
        );
    }
}

#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn sphere_within_float_rounding() {
    let Some(e) = errors("sphere_ico5.ply") else {
        return;
    };
    assert!(e[0] <= 2e-5 && e[2] <= 2e-5, "{e:?}");
    // The worst vertex at or below the reference implementation's.
    assert!(e[1] <= 1.98e-5 * 1.02 && e[3] <= 2.21e-5 * 1.02, "{e:?}");
}

#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn fine_torus_at_or_below_the_reference() {
    at_or_below(
        "torus_R2_r0.5_512x128.ply",
        [2.96e-05, 7.82e-05, 9.25e-05, 2.11e-04],
    );
}

#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn ellipsoid_at_or_below_the_reference() {
    at_or_below(
        "ellipsoid_3_2_1.ply",
        [9.30e-03, 1.20e-01, 1.05e-03, 6.84e-03],
    );
}

#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn jittered_torus_at_or_below_the_reference() {
    at_or_below(
        "torus_R2_r0.5_128x32_jitter0.3.ply",
        [2.42e-02, 1.14e-01, 2.96e-02, 1.73e-01],
    );
}

/// Checks `quadric_errors(name, rings)` against the README's libigl row for the same ring
/// count, within `slack` (a fraction).
fn quadric_near(name: &str, rings: usize, reference: [f64; 4], slack: f64) {
    let Some(e) = quadric_errors(name, rings) else {
        return;
    };
    for (i, (&got, &bar)) in e.iter().zip(&reference).enumerate() {
        assert!(
            got <= bar * (1.0 + slack),
            "{name} r{rings}: error {i} is {got:.3e}, over libigl's {bar:.3e}"
        );
    }
}

// The quadric fit is a different estimator from libigl's (its own frame and neighbour
// filter), but it fits the same surface over the same rings, so its errors should match the
// README's libigl rows: within 2 % on the regular meshes (float rounding), 10 % on the
// jittered torus.
#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn quadric_fit_on_the_sphere_matches_libigl() {
    quadric_near(
        "sphere_ico5.ply",
        5,
        [7.25e-03, 7.76e-03, 6.23e-03, 7.70e-03],
        0.02,
    );
    quadric_near(
        "sphere_ico5.ply",
        2,
        [1.40e-03, 1.51e-03, 1.13e-03, 1.51e-03],
        0.02,
    );
}

#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn quadric_fit_on_the_ellipsoid_and_tori_matches_libigl() {
    quadric_near(
        "ellipsoid_3_2_1.ply",
        5,
        [1.10e-02, 3.25e-02, 4.87e-03, 2.13e-02],
        0.02,
    );
    quadric_near(
        "torus_R2_r0.5_512x128.ply",
        5,
        [1.18e-02, 1.24e-02, 1.51e-03, 3.32e-03],
        0.02,
    );
    quadric_near(
        "torus_R2_r0.5_128x32_jitter0.3.ply",
        5,
        [2.03e-01, 2.35e-01, 2.28e-02, 6.18e-02],
        0.10,
    );
}

/// The watershed's height is the same whichever way a closed mesh is wound: on the torus
/// (where k1 and k2 differ) the inward copy's k2·R must equal the outward one's, not −k1·R.
/// (The labels are not compared: the torus is symmetric, so float noise decides ties.)
#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn watershed_height_ignores_the_winding() {
    use nimbus::segment::SegmentMesh;
    use nimbus::segment::watershed::{self, Height, WatershedParams};
    let Some(dir) = data_dir("curvature") else {
        return;
    };
    let torus = load_mesh(&dir.join("torus_R2_r0.5_128x32.ply"))
        .unwrap()
        .mesh;
    let inward = torus.with_flipped(&vec![true; torus.face_count()]);
    for height in [Height::MinCurvature, Height::Mean] {
        let p = WatershedParams {
            k: Some(4),
            height,
            ..Default::default()
        };
        let a = watershed::segment(&SegmentMesh::new(&torus), &p).unwrap();
        let b = watershed::segment(&SegmentMesh::new(&inward), &p).unwrap();
        for (x, y) in a.mean_curvature.iter().zip(&b.mean_curvature) {
            assert!((x - y).abs() < 1e-9, "{height:?}: {x} vs {y}");
        }
    }
}
