//! Every metric on a four-face case computed by hand, and the benchmark's identities.

use nimbus::mesh::shapes;
use nimbus::segment::metrics::{EvalMesh, RandIndex, rand_error};

/// A 2×1 grid: four triangles of area 1/2. Faces 0, 1 are the left square, 2, 3 the right.
fn four() -> EvalMesh {
    EvalMesh::new(&shapes::grid(2, 1, |_, _| 0.0))
}

const S1: [u32; 4] = [0, 0, 1, 1];
const S2: [u32; 4] = [0, 0, 0, 1];

#[test]
fn rand_index_with_the_benchmark_quirk_and_exact() {
    let e = four();
    // Pairs that disagree: (2,3) together in S1 only, (0,2) and (1,2) together in S2 only.
    // D = 3; segEval divides by N·⌊(N−1)/2⌋ = 4, the textbook by C(4,2) = 6.
    let s = e.score(&S1, &S2, RandIndex::Benchmark);
    assert!((s.ri - 0.75).abs() < 1e-12, "{}", s.ri);
    let s = e.score(&S1, &S2, RandIndex::Exact);
    assert!((s.ri - 0.5).abs() < 1e-12, "{}", s.ri);
    // Label values do not matter.
    let s = e.score(&[7, 7, 3, 3], &[9, 9, 9, 2], RandIndex::Exact);
    assert!((s.ri - 0.5).abs() < 1e-12);
    // The Rand-only path used by parameter sweeps gives the same numbers.
    assert!((rand_error(&S1, &S2, RandIndex::Benchmark) - 0.75).abs() < 1e-12);
    assert!((rand_error(&[7, 7, 3, 3], &[9, 9, 9, 2], RandIndex::Exact) - 0.5).abs() < 1e-12);
    let two = [S2.to_vec(), S1.to_vec()];
    let mean = e.rand_error_all(&S1, &two, RandIndex::Benchmark);
    assert!((mean - 0.375).abs() < 1e-12, "{mean}");
}

#[test]
fn hamming_missing_and_false_alarm_rates() {
    let s = four().score(&S1, &S2, RandIndex::Benchmark);
    // Intersections: (0,0) area 1, (1,0) 1/2, (1,1) 1/2 of a total 2.
    // Rm = (2 − (1 + 1/2)) / 2, Rf = (2 − (1 + 1/2)) / 2.
    assert!((s.rm - 0.25).abs() < 1e-12, "{}", s.rm);
    assert!((s.rf - 0.25).abs() < 1e-12, "{}", s.rf);
    assert!((s.hd - 0.25).abs() < 1e-12, "{}", s.hd);
}

#[test]
fn consistency_errors() {
    let s = four().score(&S1, &S2, RandIndex::Benchmark);
    // E12 per face: 0, 0, 1/2, 1/2 (sum 1); E21: 1/3, 1/3, 2/3, 0 (sum 4/3).
    // GCE = min(1, 4/3) / 4; LCE = (0 + 0 + 1/2 + 0) / 4. Equal areas: both flavours agree.
    for (g, l) in [(s.gce, s.lce), (s.gce_f, s.lce_f)] {
        assert!((g - 0.25).abs() < 1e-12, "{g}");
        assert!((l - 0.125).abs() < 1e-12, "{l}");
    }
    // One segment on either side forces both to 0.
    let s = four().score(&[0; 4], &S2, RandIndex::Benchmark);
    assert_eq!((s.gce, s.lce), (0.0, 0.0));
}

#[test]
fn cut_discrepancy_pooled_over_both_cuts() {
    let e = four();
    let s = e.score(&S1, &S2, RandIndex::Benchmark);
    // Cut vertices: C1 = {1, 4} (the middle edge), C2 = {1, 4, 5}. Distances: vertex 5 is one
    // edge from C1, all others 0; pooled mean 1/5. R = (√5 + √17) / 12.
    let r = (5f64.sqrt() + 17f64.sqrt()) / 12.0;
    let cd = s.cd.unwrap();
    assert!((cd - 0.2 / r).abs() < 1e-12, "{cd}");
    // No cut on one side: undefined.
    assert_eq!(e.score(&[0; 4], &S2, RandIndex::Benchmark).cd, None);
    assert_eq!(e.score(&S1, &S1, RandIndex::Benchmark).cd, Some(0.0));
}

#[test]
fn none_plus_every_is_one() {
    let m = shapes::icosphere(2);
    let e = EvalMesh::new(&m);
    let n = m.face_count() as u32;
    let human: Vec<u32> = (0..n).map(|f| f % 5).collect();
    // Every pair disagrees with exactly one of the two, so the errors add up to C(N, 2) over
    // the normaliser: 1 for the textbook index, (N−1)/(N−2) for segEval's with N even.
    let nf = f64::from(n);
    for (ri, sum) in [
        (RandIndex::Exact, 1.0),
        (RandIndex::Benchmark, (nf - 1.0) / (nf - 2.0)),
    ] {
        let none = e.score(&vec![0; n as usize], &human, ri).ri;
        let every = e.score(&(0..n).collect::<Vec<_>>(), &human, ri).ri;
        assert!((none + every - sum).abs() < 1e-12, "{none} + {every}");
    }
    // Identical segmentations score 0 everywhere.
    let s = e.score(&human, &human, RandIndex::Benchmark);
    assert_eq!(s.ri, 0.0);
    assert!(s.hd.abs() < 1e-12 && s.gce.abs() < 1e-12 && s.lce.abs() < 1e-12);
}

#[test]
fn averages_over_references() {
    let e = four();
    let refs = vec![S2.to_vec(), S1.to_vec()];
    let s = e.score_all(&S1, &refs, RandIndex::Exact);
    assert!((s.ri - 0.25).abs() < 1e-12);
    // CD: 0.2 / R against S2, 0 against itself.
    let r = (5f64.sqrt() + 17f64.sqrt()) / 12.0;
    assert!((s.cd.unwrap() - 0.1 / r).abs() < 1e-12);
}
