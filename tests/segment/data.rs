//! Runs on the shared real data (`$NIMBUS_DATA`): the teeth and the benchmark meshes.

use nimbus::mesh::{load_mesh, read_seg};
use nimbus::segment::bottom_up::{BottomUpParams, Score};
use nimbus::segment::is_canonical;
use nimbus::segment::lloyd::LloydParams;
use nimbus::segment::metrics::{EvalMesh, RandIndex};
use nimbus::segment::top_down::TopDownParams;
use nimbus::segment::watershed::WatershedParams;
use nimbus::segment::{Distance, Method, SegmentMesh};

use crate::mesh::data_dir;

#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn every_algorithm_segments_the_real_teeth() {
    let Some(dir) = data_dir("teeth") else { return };
    for name in ["molar-chlorocebus.ply", "ex_tooth1.ply"] {
        let mesh = load_mesh(&dir.join(name)).unwrap().mesh;
        let sm = SegmentMesh::new(&mesh);
        for method in [
            Method::BottomUp(BottomUpParams {
                k: Some(10),
                score: Score::PlaneFit,
                ..Default::default()
            }),
            Method::TopDown(TopDownParams::new(10, Distance::Geodesic)),
            Method::Watershed(WatershedParams {
                k: Some(10),
                ..Default::default()
            }),
            Method::Lloyd(LloydParams::new(10, Distance::Geometric)),
        ] {
            let s = method.run(&sm).unwrap();
            assert_eq!(s.count(), 10, "{name} {method:?}");
            assert!(is_canonical(s.labels()));
            // No giant segment: the largest holds under half the faces.
            let mut sizes = vec![0usize; s.count()];
            for &l in s.labels() {
                sizes[l as usize] += 1;
            }
            let big = sizes.iter().max().unwrap();
            assert!(*big < mesh.face_count() / 2, "{name} {method:?}: {sizes:?}");
        }
    }
}

#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn paper_normal_score_leaves_a_giant_segment_on_a_tooth() {
    // The paper's observation, and the reason for the plane-fit score.
    let Some(dir) = data_dir("teeth") else { return };
    let mesh = load_mesh(&dir.join("molar-chlorocebus.ply")).unwrap().mesh;
    let sm = SegmentMesh::new(&mesh);
    let s = Method::BottomUp(BottomUpParams {
        k: Some(10),
        ..Default::default()
    })
    .run(&sm)
    .unwrap();
    let mut sizes = vec![0usize; s.count()];
    for &l in s.labels() {
        sizes[l as usize] += 1;
    }
    assert!(
        *sizes.iter().max().unwrap() > mesh.face_count() * 9 / 10,
        "{sizes:?}"
    );
}

#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn psb_humans_score_as_the_notes_say() {
    let Some(dir) = data_dir("psb") else { return };
    let mesh = load_mesh(&dir.join("off/341.off")).unwrap().mesh;
    let n = mesh.face_count();
    let humans: Vec<Vec<u32>> = (0..)
        .map(|i| dir.join(format!("seg/341/341_{i}.seg")))
        .take_while(|p| p.exists())
        .map(|p| read_seg(&p, n).unwrap())
        .collect();
    assert_eq!(humans.len(), 14);
    let e = EvalMesh::new(&mesh);
    // None and Every against the humans (0.718 and 0.282 on Bearing, by an evaluator checked
    // against the benchmark's segEval).
    let none = e.score_all(&vec![0; n], &humans, RandIndex::Benchmark);
    let every = e.score_all(
        &(0..n as u32).collect::<Vec<_>>(),
        &humans,
        RandIndex::Benchmark,
    );
    assert!((none.ri - 0.718).abs() < 5e-4, "{}", none.ri);
    assert!((every.ri - 0.282).abs() < 5e-4, "{}", every.ri);
    // segEval's normalisation for even N: the two add up to (N−1)/(N−2), not 1.
    let nf = n as f64;
    assert!((none.ri + every.ri - (nf - 1.0) / (nf - 2.0)).abs() < 1e-12);
    assert_eq!(none.cd, None);
    assert!(none.rm.abs() < 1e-12);
    let s = e.score(&humans[0], &humans[0], RandIndex::Benchmark);
    assert_eq!((s.ri, s.cd), (0.0, Some(0.0)));
    assert!(s.hd.abs() < 1e-12);
}
