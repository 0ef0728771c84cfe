//! Prints the two affine maps of the QBCIFS theorem for a curve, and checks them on its points.
//!
//! `cargo run --example qbcifs_maps -- x0 y0 x1 y1 x2 y2 [u]`
//! (default: the paper's stratus curve (-10,0),(0,1),(10,0) at u = 0.5).

use glam::DVec2;
use nimbus::geom::{QuadBezier, qbcifs_maps};

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let (pts, u) = match args.as_slice() {
        [x0, y0, x1, y1, x2, y2, rest @ ..] => (
            [*x0, *y0, *x1, *y1, *x2, *y2],
            rest.first().copied().unwrap_or(0.5),
        ),
        _ => ([-10.0, 0.0, 0.0, 1.0, 10.0, 0.0], 0.5),
    };
    let curve = QuadBezier::new(
        DVec2::new(pts[0], pts[1]),
        DVec2::new(pts[2], pts[3]),
        DVec2::new(pts[4], pts[5]),
    );
    let maps = match qbcifs_maps(&curve, u) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    println!(
        "curve P0 = {}, P1 = {}, P2 = {}, split at u = {u}",
        curve.p0, curve.p1, curve.p2
    );
    println!("maps obtained as: {:?}", maps.kind);
    for (name, w) in [("w1", maps.w1), ("w2", maps.w2)] {
        let m = w.matrix2;
        let t = w.translation;
        println!(
            "{name}(x, y) = ({:+.6} x {:+.6} y {:+.6}, {:+.6} x {:+.6} y {:+.6})",
            m.x_axis.x, m.y_axis.x, t.x, m.x_axis.y, m.y_axis.y, t.y
        );
    }
    let worst = (0..=100)
        .map(|i| {
            let t = f64::from(i) / 100.0;
            let b = curve.eval(t);
            let e1 = maps.w1.transform_point2(b).distance(curve.eval(u * t));
            let e2 = maps
                .w2
                .transform_point2(b)
                .distance(curve.eval(u + (1.0 - u) * t));
            e1.max(e2)
        })
        .fold(0.0, f64::max);
    println!("max |w1(B(t)) - B(ut)|, |w2(B(t)) - B(u + (1-u)t)| over 101 samples: {worst:.3e}");
}
