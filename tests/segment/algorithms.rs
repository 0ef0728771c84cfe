//! The algorithms on shapes whose right answer is known, and on bad input.

use glam::DVec3;
use nimbus::mesh::{Mesh, shapes, synthetic};
use nimbus::segment::bottom_up::{self, BottomUpParams, Score};
use nimbus::segment::is_canonical;
use nimbus::segment::lloyd::{self, Centre, Init, LloydParams};
use nimbus::segment::top_down::{self, TopDownParams};
use nimbus::segment::watershed::{self, Height, MarkerRule, WatershedParams};
use nimbus::segment::{Distance, Method, SegmentError, SegmentMesh};

use super::{segments_connected, two_blobs};

/// Every method with k = `k`.
fn all_methods(k: usize) -> Vec<Method> {
    let mut v = vec![
        Method::BottomUp(BottomUpParams {
            k: Some(k),
            ..Default::default()
        }),
        Method::BottomUp(BottomUpParams {
            k: Some(k),
            score: Score::PlaneFit,
            ..Default::default()
        }),
        Method::Watershed(WatershedParams {
            k: Some(k),
            ..Default::default()
        }),
    ];
    for d in [Distance::Geometric, Distance::Geodesic, Distance::Angular] {
        v.push(Method::TopDown(TopDownParams::new(k, d)));
        v.push(Method::Lloyd(LloydParams::new(k, d)));
        v.push(Method::Lloyd(LloydParams {
            init: Init::Farthest,
            centre: Centre::Snap,
            ..LloydParams::new(k, d)
        }));
    }
    v
}

#[test]
fn cube_bottom_up_finds_its_six_faces() {
    let cube = shapes::cube();
    let sm = SegmentMesh::new(&cube);
    for p in [
        BottomUpParams {
            threshold: Some(0.5),
            ..Default::default()
        },
        BottomUpParams {
            k: Some(6),
            ..Default::default()
        },
        BottomUpParams {
            k: Some(6),
            score: Score::PlaneFit,
            ..Default::default()
        },
    ] {
        let s = bottom_up::segment(&sm, &p).unwrap();
        assert_eq!(s.count(), 6, "{p:?}");
        // The cube's faces are listed as consecutive triangle pairs.
        assert_eq!(
            s.labels(),
            vec![0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5],
            "{p:?}"
        );
    }
    // Threshold 0: only exactly coplanar pairs (score 0) merge, and every pair on a face is.
    let s = bottom_up::segment(
        &sm,
        &BottomUpParams {
            threshold: Some(0.0),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(s.count(), 6);
    // Threshold 1 merges across the right angles too.
    let s = bottom_up::segment(
        &sm,
        &BottomUpParams {
            threshold: Some(1.0),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(s.count(), 1);
}

#[test]
fn flipped_face_is_scored_as_if_oriented() {
    let cube = shapes::cube();
    let mut flip = vec![false; 12];
    flip[3] = true;
    let m = cube.with_flipped(&flip);
    let sm = SegmentMesh::new(&m);
    let s = bottom_up::segment(
        &sm,
        &BottomUpParams {
            threshold: Some(0.5),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(s.count(), 6);
}

#[test]
fn two_blobs_split_into_their_components() {
    let m = two_blobs(2);
    let sm = SegmentMesh::new(&m);
    let half = m.face_count() / 2;
    let expect: Vec<u32> = (0..m.face_count()).map(|f| u32::from(f >= half)).collect();
    for method in all_methods(2) {
        let s = method.run(&sm).unwrap();
        assert_eq!(s.labels(), expect, "{method:?}");
    }
    // Merges never cross components: asking for one segment still leaves two.
    let s = bottom_up::segment(
        &sm,
        &BottomUpParams {
            k: Some(1),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(s.labels(), expect);
}

#[test]
fn geodesic_methods_with_fewer_segments_than_components_label_everything() {
    let m = two_blobs(1);
    let sm = SegmentMesh::new(&m);
    for method in [
        Method::TopDown(TopDownParams::new(1, Distance::Geodesic)),
        Method::Lloyd(LloydParams::new(1, Distance::Geodesic)),
    ] {
        let s = method.run(&sm).unwrap();
        assert_eq!(s.count(), 1, "{method:?}");
        assert!(s.labels().iter().all(|&l| l == 0));
    }
}

#[test]
fn labels_are_canonical_and_runs_deterministic() {
    let m = synthetic::molar(&synthetic::MolarShape {
        rings: 14,
        ..Default::default()
    });
    let sm = SegmentMesh::new(&m);
    for method in all_methods(5) {
        let a = method.run(&sm).unwrap();
        let b = method.run(&SegmentMesh::new(&m)).unwrap();
        assert_eq!(a, b, "{method:?}");
        assert_eq!(a.labels().len(), m.face_count());
        assert!(is_canonical(a.labels()), "{method:?}");
        assert_eq!(a.count(), 5, "{method:?}");
    }
}

#[test]
fn lloyd_energy_never_increases() {
    let m = shapes::grid(30, 20, |x, y| (x * 0.3).sin() + (y * 0.2).cos());
    let sm = SegmentMesh::new(&m);
    for (seed, init) in [
        (0, Init::Random),
        (1, Init::PlusPlus),
        (7, Init::Random),
        (0, Init::Farthest),
    ] {
        let r = lloyd::run(
            &sm,
            &LloydParams {
                iterations: 50,
                init,
                seed,
                ..LloydParams::new(7, Distance::Geometric)
            },
        )
        .unwrap();
        assert!(r.energies.len() >= 2);
        for w in r.energies.windows(2) {
            assert!(w[1] <= w[0] * (1.0 + 1e-12), "{:?}", r.energies);
        }
        // It converged before 50 rounds: the last round changed nothing.
        assert!(r.rounds < 50, "{} rounds", r.rounds);
    }
    // N = 0 is the assignment to the initial faces alone.
    let r0 = lloyd::run(
        &sm,
        &LloydParams {
            iterations: 0,
            ..LloydParams::new(7, Distance::Geometric)
        },
    )
    .unwrap();
    assert_eq!((r0.rounds, r0.energies.len()), (0, 1));
}

#[test]
fn innermost_centres_split_a_strip_into_equal_halves() {
    // Centres move to the face farthest from their cluster's boundary, the middle of each
    // run of the strip, so from any start two clusters settle on the two halves.
    let m = shapes::grid(40, 2, |_, _| 0.0);
    let sm = SegmentMesh::new(&m);
    for seed in 0..5 {
        let p = LloydParams {
            iterations: 100,
            seed,
            centre: Centre::Inner,
            ..LloydParams::new(2, Distance::Geodesic)
        };
        let s = lloyd::segment(&sm, &p).unwrap();
        let c = sm.centroids();
        let left = s.labels()[0];
        for (x, &l) in c.iter().zip(s.labels()) {
            // One cell of slack either side of x = 20.
            if x.x < 19.0 {
                assert_eq!(l, left, "seed {seed}");
            } else if x.x > 21.0 {
                assert_ne!(l, left, "seed {seed}");
            }
        }
    }
}

#[test]
fn geodesic_segments_are_connected() {
    // A long strip cut into six pieces along the dual graph.
    let m = shapes::grid(40, 4, |x, _| 0.0 * x);
    let sm = SegmentMesh::new(&m);
    for method in [
        Method::Lloyd(LloydParams::new(6, Distance::Geodesic)),
        Method::TopDown(TopDownParams::new(6, Distance::Geodesic)),
        Method::Lloyd(LloydParams::new(6, Distance::Angular)),
        Method::TopDown(TopDownParams::new(6, Distance::Angular)),
    ] {
        let s = method.run(&sm).unwrap();
        assert!(segments_connected(&m, s.labels()), "{method:?}");
    }
}

/// A strip, flat for x < 20, rising at slope 1.5 beyond: the grid is wound towards +z, so the
/// crease at x = 20 is concave (the surface turns towards its normal).
fn strip_with_a_concave_crease() -> Mesh {
    shapes::grid(30, 4, |x, _| if x > 20.0 { 1.5 * (x - 20.0) } else { 0.0 })
}

#[test]
fn angular_distance_cuts_at_the_concave_crease() {
    let m = strip_with_a_concave_crease();
    let sm = SegmentMesh::new(&m);
    let c = sm.centroids();
    let cut_at_crease = |labels: &[u32]| {
        let flat = labels[c.iter().position(|p| p.x < 20.0).unwrap()];
        c.iter()
            .zip(labels)
            .all(|(p, &l)| (p.x < 20.0) == (l == flat))
    };
    for method in [
        Method::TopDown(TopDownParams::new(2, Distance::Angular)),
        Method::Lloyd(LloydParams {
            init: Init::PlusPlus,
            ..LloydParams::new(2, Distance::Angular)
        }),
    ] {
        let s = method.run(&sm).unwrap();
        assert_eq!(s.count(), 2);
        assert!(cut_at_crease(s.labels()), "{method:?}: {:?}", s.labels());
    }
    // The plain geodesic distance ignores the crease: its cut falls where the path lengths
    // balance, so the test above is not passed by any two-way split.
    let s = top_down::segment(&sm, &TopDownParams::new(2, Distance::Geodesic)).unwrap();
    assert!(!cut_at_crease(s.labels()));
}

#[test]
fn angular_distance_is_not_fooled_by_a_few_flipped_faces() {
    // Every 7th face wound the other way: the orientation repair flips them back (the fewest
    // flips), so the crease still reads concave and the cut is the same.
    let m = strip_with_a_concave_crease();
    let faces: Vec<[u32; 3]> = (m.faces().iter().enumerate())
        .map(|(f, &[a, b, c])| if f % 7 == 3 { [a, c, b] } else { [a, b, c] })
        .collect();
    let flipped = Mesh::new(m.positions().to_vec(), faces).unwrap();
    let p = TopDownParams::new(2, Distance::Angular);
    let a = top_down::segment(&SegmentMesh::new(&m), &p).unwrap();
    let b = top_down::segment(&SegmentMesh::new(&flipped), &p).unwrap();
    assert_eq!(a.labels(), b.labels());
}

#[test]
fn top_down_on_a_strip_starts_in_the_middle_and_goes_to_the_ends() {
    let m = shapes::grid(21, 1, |_, _| 0.0);
    let sm = SegmentMesh::new(&m);
    for d in [Distance::Geometric, Distance::Geodesic] {
        let r = top_down::run(&sm, &TopDownParams::new(3, d)).unwrap();
        assert!(r.exact_first);
        let c = sm.centroids();
        let xs: Vec<f64> = r.representatives.iter().map(|&f| c[f as usize].x).collect();
        // The middle cell (x in 10..11) first, then the two ends.
        assert!(xs[0] > 10.0 && xs[0] < 11.0, "{d}: {xs:?}");
        assert!(xs[1..].iter().any(|&x| x < 1.0), "{d}: {xs:?}");
        assert!(xs[1..].iter().any(|&x| x > 20.0), "{d}: {xs:?}");
    }
}

#[test]
fn sampled_first_pick_is_close_to_the_exact_one() {
    let m = synthetic::molar(&synthetic::MolarShape {
        rings: 16,
        ..Default::default()
    });
    let sm = SegmentMesh::new(&m);
    for d in [Distance::Geometric, Distance::Geodesic, Distance::Angular] {
        let exact = top_down::first_pick(&sm, d, true, 24, 6, 0);
        let approx = top_down::first_pick(&sm, d, false, 24, 6, 0);
        let sum = |f: u32| top_down::distance_sum(&sm, d, f, &mut Vec::new());
        let (se, sa) = (sum(exact), sum(approx));
        assert!(sa >= se - 1e-9);
        // The bench measures under 1 % on the real meshes; this small coarse cap is harder.
        assert!(sa <= se * 1.05, "{d}: exact {se}, sampled {sa}");
    }
}

fn l_of(r: &watershed::WatershedResult, f: usize) -> u32 {
    r.segmentation.labels()[f]
}

#[test]
fn watershed_separates_two_bumps() {
    let bump =
        |x: f64, y: f64, cx: f64| 4.0 * (-((x - cx).powi(2) + (y - 8.0).powi(2)) / 6.0).exp();
    let m = shapes::grid(32, 16, |x, y| bump(x, y, 8.0) + bump(x, y, 24.0));
    let sm = SegmentMesh::new(&m);
    // The threshold rule on H: markers are the convex caps above one threshold.
    let r = watershed::segment(
        &sm,
        &WatershedParams {
            k: Some(2),
            markers: MarkerRule::Threshold,
            height: Height::Mean,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(r.segmentation.count(), 2);
    assert_eq!(r.markers, 2);
    // Faces at the two peaks (cells (8, 8) and (24, 8)) are in different basins.
    let face_at = |i: usize, j: usize| 2 * (j * 32 + i);
    let l = r.segmentation.labels();
    assert_ne!(l[face_at(8, 8)], l[face_at(24, 8)]);
    // Each peak's convex cap is in its own basin.
    assert_eq!(l[face_at(7, 8)], l[face_at(8, 8)]);
    assert_eq!(l[face_at(25, 8)], l[face_at(24, 8)]);
    // The markers sit on the bumps, not in the valley.
    assert_ne!(r.face_markers.labels()[face_at(8, 8)], 0);
    assert_eq!(r.face_markers.labels()[face_at(16, 8)], 0);
    // The default persistence rule: the two peaks seed the basins, and each peak's marker is
    // its region above the saddle between them (the other's, here the whole rest of the grid
    // above that level, includes the valley).
    let r = watershed::segment(
        &sm,
        &WatershedParams {
            k: Some(2),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(r.markers, 2);
    assert_eq!(r.segmentation.count(), 2);
    assert_ne!(l_of(&r, face_at(8, 8)), l_of(&r, face_at(24, 8)));
    assert_eq!(l_of(&r, face_at(7, 8)), l_of(&r, face_at(8, 8)));
    assert_eq!(l_of(&r, face_at(25, 8)), l_of(&r, face_at(24, 8)));
    let fm = r.face_markers.labels();
    assert_ne!(fm[face_at(8, 8)], fm[face_at(24, 8)]);
    assert!(
        r.threshold < 0.0,
        "the saddle is in the concave ring: {}",
        r.threshold
    );
    // The same with basin merging from the finest markers.
    let merged = watershed::segment(
        &sm,
        &WatershedParams {
            k: Some(2),
            merge: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(merged.segmentation.count(), 2);
    assert_ne!(
        merged.segmentation.labels()[face_at(8, 8)],
        merged.segmentation.labels()[face_at(24, 8)]
    );
}

#[test]
fn a_plane_has_no_markers_and_is_one_basin() {
    let m = shapes::grid(6, 6, |_, _| 0.0);
    let sm = SegmentMesh::new(&m);
    let r = watershed::segment(&sm, &WatershedParams::default()).unwrap();
    assert_eq!(r.markers, 0);
    assert_eq!(r.segmentation.count(), 1);
}

#[test]
fn bad_parameters_are_errors() {
    let m = shapes::cube();
    let sm = SegmentMesh::new(&m);
    for k in [0, 13] {
        for method in all_methods(k) {
            let e = method.run(&sm).unwrap_err();
            assert_eq!(e, SegmentError::BadK { k, faces: 12 }, "{method:?}");
        }
    }
    for t in [-0.1, 2.5, f64::NAN] {
        let e = bottom_up::segment(
            &sm,
            &BottomUpParams {
                threshold: Some(t),
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("threshold"), "{e}");
    }
    let e = watershed::segment(
        &sm,
        &WatershedParams {
            threshold: Some(f64::INFINITY),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(matches!(e, SegmentError::OutOfRange { .. }), "{e}");
    let e = bottom_up::segment(
        &sm,
        &BottomUpParams {
            score: Score::PlaneFit,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(matches!(e, SegmentError::Invalid(_)), "{e}");
}

#[test]
fn degenerate_faces_get_valid_labels() {
    // A grid with one vertex moved onto its neighbour's position: two zero-area faces, and a
    // sliver triangle with a repeated vertex.
    let g = shapes::grid(6, 6, |x, y| 0.1 * x * y);
    let mut p = g.positions().to_vec();
    p[8] = p[9];
    let mut f = g.faces().to_vec();
    f.push([3, 3, 4]);
    let m = Mesh::new(p, f).unwrap();
    let sm = SegmentMesh::new(&m);
    assert!(sm.normals().contains(&DVec3::ZERO));
    for method in all_methods(4) {
        let s = method.run(&sm).unwrap();
        assert_eq!(s.labels().len(), m.face_count());
        assert!(is_canonical(s.labels()), "{method:?}");
        assert!(
            s.count() >= 1 && s.count() <= 5,
            "{method:?}: {}",
            s.count()
        );
    }
}

#[test]
fn k_equal_to_the_face_count_gives_one_face_per_segment() {
    let m = shapes::tetrahedron();
    let sm = SegmentMesh::new(&m);
    for method in all_methods(4) {
        let s = method.run(&sm).unwrap();
        // Watershed cannot find 4 convex regions on a tetrahedron's 4 vertices; the others
        // reach exactly k.
        if !matches!(method, Method::Watershed(_)) {
            assert_eq!(s.labels(), vec![0, 1, 2, 3], "{method:?}");
        }
    }
}

#[test]
fn face_graph_distances_match_the_mesh_dual_graph() {
    // The segmentation's Dijkstra orders its queue by f32 keys; distances must still be exact.
    let m = synthetic::molar(&synthetic::MolarShape {
        rings: 20,
        ..Default::default()
    });
    let sm = SegmentMesh::new(&m);
    let t = nimbus::mesh::Topology::new(&m);
    let reference = nimbus::mesh::DualGraph::new(&m, &t).distances_from(&[0, 1234]);
    let ours = sm.graph().distances_from(&[0, 1234]);
    for (a, b) in ours.iter().zip(&reference) {
        assert!((a - b).abs() <= 1e-12 * b.max(1.0), "{a} vs {b}");
    }
}

#[test]
fn watershed_curvature_is_convex_positive_whatever_the_winding() {
    let sphere = shapes::icosphere(3);
    let inward = sphere.with_flipped(&vec![true; sphere.face_count()]);
    for m in [&sphere, &inward] {
        let sm = SegmentMesh::new(m);
        let r = watershed::segment(&sm, &WatershedParams::default()).unwrap();
        // The unit sphere has k2·R = H·R = 1 everywhere.
        assert!(
            r.mean_curvature.iter().all(|&h| (h - 1.0).abs() < 0.05),
            "{:?}",
            &r.mean_curvature[..3]
        );
    }
}

#[test]
fn watershed_and_quadric_fit_ignore_the_thread_count() {
    use nimbus::mesh::curvature::quadric_curvatures;
    use nimbus::segment::watershed::CurvatureEstimate;
    let m = synthetic::molar(&synthetic::MolarShape::default());
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let sm = SegmentMesh::new(&m);
            let c = quadric_curvatures(&m, sm.topology(), 3);
            let labels: Vec<Vec<u32>> = [CurvatureEstimate::Tensor, CurvatureEstimate::Quadric(3)]
                .into_iter()
                .map(|curvature| {
                    let p = WatershedParams {
                        k: Some(6),
                        curvature,
                        ..Default::default()
                    };
                    watershed::segment(&sm, &p)
                        .unwrap()
                        .segmentation
                        .into_labels()
                })
                .collect();
            (c.k1, c.k2, labels)
        })
    };
    let (a, b) = (run(1), run(3));
    assert!(
        a.0.iter()
            .zip(&b.0)
            .all(|(x, y)| x.to_bits() == y.to_bits())
    );
    assert!(
        a.1.iter()
            .zip(&b.1)
            .all(|(x, y)| x.to_bits() == y.to_bits())
    );
    assert_eq!(a.2, b.2);
}

#[test]
fn bottom_up_threshold_of_negative_zero_is_zero() {
    // A threshold of 0 merges only exactly coplanar neighbours: a cube keeps its six sides.
    // −0 used to compare by its bits as the largest threshold of all and merge everything.
    let cube = shapes::cube();
    let sm = SegmentMesh::new(&cube);
    for score in [Score::Normal, Score::PlaneFit] {
        let at = |t: f64| {
            bottom_up::segment(
                &sm,
                &BottomUpParams {
                    threshold: Some(t),
                    score,
                    ..Default::default()
                },
            )
            .unwrap()
        };
        let zero = at(0.0);
        assert_eq!(at(-0.0), zero, "{score:?}");
        assert!(zero.count() > 1, "{score:?}: {}", zero.count());
    }
}
