//! molaR 6.0's published values on its example tooth `Tooth` (`molar-chlorocebus.ply`).

use nimbus::measure::{self, MeasureName, Params, SizeRule, Surface};
use nimbus::mesh::{Topology, load_mesh};

use crate::mesh::data_dir;

fn close(got: f64, want: f64, rel: f64, what: &str) {
    assert!(
        ((got - want) / want).abs() <= rel,
        "{what}: got {got}, molaR {want} (relative error {:.2e})",
        ((got - want) / want).abs()
    );
}

#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn tooth_matches_molar_published_values() {
    let Some(dir) = data_dir("teeth") else { return };
    let mesh = load_mesh(&dir.join("molar-chlorocebus.ply")).unwrap().mesh;
    let topology = Topology::new(&mesh);
    let surface = Surface::new(&mesh, &topology, SizeRule::Molar);
    close(surface.size(), 144.8899, 1e-6, "molaR size S");
    let m = measure::measure(&surface, &Params::default(), &MeasureName::ALL);
    eprintln!("{m:?}");
    let dne = m.dne.unwrap().value().cloned().unwrap();
    close(dne.total, 183.9593, 1e-5, "DNE total");
    close(dne.convex, 136.605, 1e-5, "DNE convex");
    close(dne.concave, 47.35434, 1e-5, "DNE concave");
    close(dne.convex_area, 52.8, 1e-3, "convex area (3 s.f.)");
    close(dne.concave_area, 16.8, 3e-3, "concave area (3 s.f.)");
    assert_eq!(dne.boundary_faces, 233);
    assert_eq!(dne.outlier_faces, 10);
    let opc = m.opc.unwrap().value().cloned().unwrap();
    assert_eq!(opc.patches, 68);
    assert_eq!(opc.per_bin, [10, 9, 7, 7, 9, 6, 11, 9]);
    let opcr = m.opcr.unwrap().value().cloned().unwrap();
    assert_eq!(opcr.mean, 68.75);
    assert_eq!(opcr.runs, vec![68, 72, 69, 69, 66, 66, 76, 64]);
    // At the code's default alpha 0.075 (the note's check against molaR's own R code).
    let rfi = m.rfi.unwrap().value().cloned().unwrap();
    close(rfi.rfi, 0.5910642, 1e-6, "RFI at alpha 0.075");
    close(rfi.area_2d, 21.32324, 1e-6, "2-D area at alpha 0.075");
    let at_08 = Params {
        alpha: 0.08,
        ..Params::default()
    };
    let m = measure::measure(&surface, &at_08, &[MeasureName::Rfi]);
    let rfi = m.rfi.unwrap().value().cloned().unwrap();
    close(rfi.rfi, 0.5909791, 1e-6, "RFI");
    close(rfi.area_3d, 69.54166, 1e-5, "3-D area");
    close(rfi.area_2d, 21.32687, 1e-3, "2-D area");
    assert!(!rfi.alpha_warning);
}

fn tooth() -> Option<nimbus::mesh::Mesh> {
    let dir = data_dir("teeth")?;
    Some(load_mesh(&dir.join("molar-chlorocebus.ply")).unwrap().mesh)
}

#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn tooth_rfi_fails_and_warns_where_molar_does() {
    let Some(mesh) = tooth() else { return };
    let topology = Topology::new(&mesh);
    let surface = Surface::new(&mesh, &topology, SizeRule::Molar);
    for alpha in [0.060, 0.062, 0.065, 0.068, 0.070] {
        let r = measure::rfi::rfi(&surface, alpha);
        assert!(
            r.is_err(),
            "alpha {alpha}: molaR stops, got {:?}",
            r.map(|r| r.summary)
        );
    }
    let warned = measure::rfi::rfi(&surface, 0.072).unwrap().summary;
    assert!(warned.alpha_warning);
    close(warned.rfi, 0.568241, 1e-6, "RFI at 0.072");
    close(warned.area_2d, 22.3191, 5e-6, "2-D area at 0.072");
    for (alpha, area) in [(0.1, 21.33427), (0.5, 21.35981), (100.0, 21.72796)] {
        let r = measure::rfi::rfi(&surface, alpha).unwrap().summary;
        close(r.area_2d, area, 1e-6, &format!("2-D area at {alpha}"));
        assert!(!r.alpha_warning, "alpha {alpha}");
    }
}

#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn tooth_other_settings_match_molar() {
    let Some(mesh) = tooth() else { return };
    let topology = Topology::new(&mesh);
    let surface = Surface::new(&mesh, &topology, SizeRule::Molar);
    let leg = measure::dne::dne(
        &surface,
        &measure::DneParams {
            boundary: measure::BoundaryDiscard::Leg,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(leg.summary.boundary_faces, 107);
    let split = measure::dne::dne(
        &surface,
        &measure::DneParams {
            scope: measure::OutlierScope::Split,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(split.summary.outlier_faces, 11);
    // The vignette's per-face printout: density · 100/S of the first faces.
    let d = measure::dne::dne(&surface, &Default::default()).unwrap();
    let s = surface.size();
    let k = 100.0 / s;
    let printed: Vec<f64> = d.density[..5].iter().map(|e| e / (k * k) * k).collect();
    for (got, want) in printed
        .iter()
        .zip([9.616586, 15.03162, 7.660479, 19.86853, 20.11394])
    {
        close(*got, want, 1e-6, "printed density");
    }
    // Rotating by 45° shifts the bins by one.
    let rotated = measure::opc::opc(&surface, 45.0, &Default::default()).unwrap();
    assert_eq!(rotated.summary.per_bin, [9, 10, 9, 7, 7, 9, 6, 11]);
    // The winding flipped: the split is not an exact swap (kappa's doubled edge moves).
    let flipped = mesh.with_flipped(&vec![true; mesh.face_count()]);
    let ft = Topology::new(&flipped);
    let fs = Surface::new(&flipped, &ft, SizeRule::Molar);
    let f = measure::dne::dne(&fs, &Default::default()).unwrap().summary;
    close(f.convex, 47.81, 1e-3, "flipped convex");
    close(f.concave, 136.15, 1e-3, "flipped concave");
    close(f.total, 183.9593, 1e-5, "flipped total");
}

#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn tooth_size_quirk_follows_the_mesh_position() {
    let Some(mesh) = tooth() else { return };
    let moved: Vec<glam::DVec3> = mesh
        .positions()
        .iter()
        .map(|p| *p + glam::DVec3::new(5.0, 0.0, 0.0))
        .collect();
    let moved = nimbus::mesh::Mesh::new(moved, mesh.faces().to_vec()).unwrap();
    let t = Topology::new(&moved);
    let s = Surface::new(&moved, &t, SizeRule::Molar);
    close(s.size(), 353.13, 1e-4, "S after moving +5 in x");
    let r = measure::rfi::rfi(&s, 0.08).unwrap().summary;
    close(r.rfi, 0.5905376, 1e-6, "RFI after moving");
    // The corrected size does not move with the mesh.
    let t0 = Topology::new(&mesh);
    let a = Surface::new(&mesh, &t0, SizeRule::Centroid);
    let b = Surface::new(&moved, &t, SizeRule::Centroid);
    close(a.size(), 175.0909, 1e-6, "centroid size");
    let (ra, rb) = (
        measure::rfi::rfi(&a, 0.08).unwrap().summary.rfi,
        measure::rfi::rfi(&b, 0.08).unwrap().summary.rfi,
    );
    close(ra, rb, 1e-9, "RFI with the centroid size, moved");
}
