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
fn tooth_matches_molar_published_values() {
    let Some(dir) = data_dir("teeth") else { return };
    let mesh = load_mesh(&dir.join("molar-chlorocebus.ply")).unwrap().mesh;
    let topology = Topology::new(&mesh);
    let surface = Surface::new(&mesh, &topology, SizeRule::Molar);
    close(surface.size, 144.8899, 1e-6, "molaR size S");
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
