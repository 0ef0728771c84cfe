//! The boundary arcs of an α-hull, as R's `alphahull::ahull` finds them and as molaR's RFI
//! uses them: Delaunay edges that an empty disc of radius α touches from one side only, each
//! oriented so that its first end is reached by turning the disc's axis clockwise.
//!
//! Only the successful case is reproduced. Where `ahull` would have to trim an arc (and molaR
//! then indexes a cut point it does not have), where two boundary loops touch or where an
//! α-extreme point is left on no arc, molaR stops; so does this.

use glam::DVec2;

/// One boundary arc: the indices of its two ends and the disc it lies on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct HullArc {
    /// The end reached by turning the axis clockwise (`end1` in alphahull).
    pub(crate) end1: usize,
    /// The other end.
    pub(crate) end2: usize,
    /// The disc's centre.
    centre: DVec2,
    /// The disc's radius.
    radius: f64,
    /// Unit vector from the centre towards the chord's midpoint.
    axis: DVec2,
    /// Half the angle the arc spans, seen from the centre.
    half_angle: f64,
}

/// Why no footprint could be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum HullError {
    /// Fewer than three points, or all collinear.
    #[error("the footprint's points are collinear or fewer than three")]
    Degenerate,
    /// Two boundary loops touch at a point, or a point is left on no arc.
    #[error("alpha adjustment required ({0})")]
    AdjustAlpha(&'static str),
    /// `ahull` would trim an arc; molaR then fails with "subscript out of bounds".
    #[error("alpha adjustment required (an arc of the alpha hull would be trimmed)")]
    Trimmed,
}

/// What a Delaunay edge knows: its ends and the circumcentres on its two sides.
struct DelaunayEdge {
    ends: [usize; 2],
    /// Circumcentre of the first triangle.
    m1: DVec2,
    /// Circumcentre of the second triangle, or the far dummy point outside a hull edge.
    m2: DVec2,
    hull: bool,
}

/// The α-hull boundary arcs of `points`.
///
/// # Errors
/// [`HullError`] where molaR's RFI stops.
pub(crate) fn hull_arcs(points: &[DVec2], alpha: f64) -> Result<Vec<HullArc>, HullError> {
    let edges = delaunay_edges(points)?;
    let geometry: Vec<EdgeGeometry> = edges.iter().map(|e| EdgeGeometry::new(points, e)).collect();
    let extreme = alpha_extremes(points.len(), &edges, &geometry, alpha);
    let mut arcs = Vec::new();
    for (e, g) in edges.iter().zip(&geometry) {
        if extreme[e.ends[0]] && extreme[e.ends[1]] && g.in_alpha_shape(e, alpha) {
            if let Some(arc) = g.arc(points, e, alpha)? {
                arcs.push(arc);
            }
        }
    }
    check_closed_loops(&arcs, &extreme)?;
    if arcs_need_trimming(&arcs) {
        return Err(HullError::Trimmed);
    }
    Ok(arcs)
}

/// Every Delaunay edge once, with the circumcentres of the triangles on its sides.
fn delaunay_edges(points: &[DVec2]) -> Result<Vec<DelaunayEdge>, HullError> {
    let pts: Vec<delaunator::Point> = points
        .iter()
        .map(|p| delaunator::Point { x: p.x, y: p.y })
        .collect();
    let t = delaunator::triangulate(&pts);
    if t.triangles.is_empty() {
        return Err(HullError::Degenerate);
    }
    let centres: Vec<DVec2> = t
        .triangles
        .chunks_exact(3)
        .map(|c| circumcentre(points[c[0]], points[c[1]], points[c[2]]))
        .collect();
    let (lo, hi) = points.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let away = (hi - lo).max_element();
    let mut edges = Vec::with_capacity(t.halfedges.len() / 2 + t.hull.len());
    for (h, &twin) in t.halfedges.iter().enumerate() {
        let hull = twin == delaunator::EMPTY;
        if !hull && twin < h {
            continue;
        }
        let next = if h % 3 == 2 { h - 2 } else { h + 1 };
        let ends = [t.triangles[h], t.triangles[next]];
        let m1 = centres[h / 3];
        let m2 = if hull {
            dummy_point(points[ends[0]], points[ends[1]], points, &t, h, away)
        } else {
            centres[twin / 3]
        };
        edges.push(DelaunayEdge { ends, m1, m2, hull });
    }
    Ok(edges)
}

/// alphahull's far point outside a hull edge: from the edge's midpoint, `away/|edge|` along
/// the outward normal.
fn dummy_point(
    a: DVec2,
    b: DVec2,
    points: &[DVec2],
    t: &delaunator::Triangulation,
    h: usize,
    away: f64,
) -> DVec2 {
    let d = b - a;
    let v = DVec2::new(d.y, -d.x) / d.length_squared();
    let mid = (a + b) * 0.5;
    // The triangle's third corner lies inside: the outward normal points away from it.
    let third = points[t.triangles[h - h % 3 + (h % 3 + 2) % 3]];
    if v.dot(third - mid) > 0.0 {
        mid - away * v
    } else {
        mid + away * v
    }
}

fn circumcentre(a: DVec2, b: DVec2, c: DVec2) -> DVec2 {
    let (b, c) = (b - a, c - a);
    let d = 2.0 * (b.x * c.y - b.y * c.x);
    let (bb, cc) = (b.length_squared(), c.length_squared());
    a + DVec2::new(c.y * bb - b.y * cc, b.x * cc - c.x * bb) / d
}

/// α-extreme points: the ends of hull edges, and the corners of triangles whose
/// circumradius exceeds α.
fn alpha_extremes(
    n: usize,
    edges: &[DelaunayEdge],
    geometry: &[EdgeGeometry],
    alpha: f64,
) -> Vec<bool> {
    let mut extreme = vec![false; n];
    for (e, g) in edges.iter().zip(geometry) {
        if e.hull || g.r1 > alpha || g.r2 > alpha {
            extreme[e.ends[0]] = true;
            extreme[e.ends[1]] = true;
        }
    }
    extreme
}

/// The measurements alphahull's `complement` takes of one Delaunay edge.
struct EdgeGeometry {
    /// Distance from the first end to each circumcentre (the circumradii; the second is the
    /// distance to the dummy point on a hull edge).
    r1: f64,
    r2: f64,
    mid: DVec2,
    half: f64,
    /// Distance from the midpoint to each circumcentre.
    mid_m1: f64,
    mid_m2: f64,
    /// Unit vectors from each circumcentre to the midpoint (zero when they coincide).
    v1: DVec2,
    v2: DVec2,
    /// The midpoint lies strictly between the two circumcentres.
    between: bool,
}

impl EdgeGeometry {
    fn new(points: &[DVec2], e: &DelaunayEdge) -> Self {
        let (x1, x2) = (points[e.ends[0]], points[e.ends[1]]);
        let mid = (x1 + x2) * 0.5;
        let unit = |m: DVec2, d: f64| if d != 0.0 { (mid - m) / d } else { DVec2::ZERO };
        let (mid_m1, mid_m2) = (e.m1.distance(mid), e.m2.distance(mid));
        let strictly = |a: f64, b: f64, x: f64| (a < x && x < b) || (b < x && x < a);
        let between = if e.m1.x == e.m2.x {
            strictly(e.m1.y, e.m2.y, mid.y)
        } else {
            strictly(e.m1.x, e.m2.x, mid.x)
        };
        EdgeGeometry {
            r1: x1.distance(e.m1),
            r2: x1.distance(e.m2),
            mid,
            half: x1.distance(x2) * 0.5,
            mid_m1,
            mid_m2,
            v1: unit(e.m1, mid_m1),
            v2: unit(e.m2, mid_m2),
            between,
        }
    }

    /// Whether some empty disc of radius α passes through both ends.
    fn in_alpha_shape(&self, e: &DelaunayEdge, alpha: f64) -> bool {
        let r2 = if e.hull { f64::INFINITY } else { self.r2 };
        let gabriel = if self.between {
            self.half
        } else {
            f64::INFINITY
        };
        let lo = self.r1.min(r2).min(gabriel);
        let hi = if self.between {
            self.r1.max(r2).max(self.half)
        } else {
            self.r1.max(r2)
        };
        lo <= alpha && alpha <= hi
    }

    /// The complement discs on one side: (centre, radius, axis, half-angle), radius < 0
    /// marking the outer half-plane of a hull edge.
    fn side(&self, first: bool, e: &DelaunayEdge, alpha: f64) -> Vec<(DVec2, f64, DVec2, f64)> {
        let (m, r, d_m, v, r_other, d_other) = if first {
            (e.m1, self.r1, self.mid_m1, self.v1, self.r2, self.mid_m2)
        } else {
            (e.m2, self.r2, self.mid_m2, self.v2, self.r1, self.mid_m1)
        };
        let open = if first || !e.hull { r > alpha } else { true };
        let aux = alpha * alpha - self.half * self.half;
        let mut rows = Vec::new();
        if (first || !e.hull) && r > alpha {
            rows.push((m, r, v, (self.half / d_m).atan()));
        }
        if open && aux > 0.0 {
            let a1 = aux.sqrt();
            if self.between || alpha - a1 < r_other - d_other {
                rows.push((self.mid - a1 * v, alpha, v, (self.half / a1).atan()));
            }
        }
        if !first && e.hull {
            rows.push((DVec2::ZERO, -1.0, DVec2::ZERO, 0.0));
        }
        rows
    }

    /// The arc of this α-shape edge: none when complement discs lie on both sides (or none),
    /// else the smallest disc of the one side that has them.
    fn arc(
        &self,
        points: &[DVec2],
        e: &DelaunayEdge,
        alpha: f64,
    ) -> Result<Option<HullArc>, HullError> {
        let (one, two) = (self.side(true, e, alpha), self.side(false, e, alpha));
        let rows = match (one.is_empty(), two.is_empty()) {
            (false, true) => one,
            (true, false) => two,
            _ => return Ok(None),
        };
        let Some(&(centre, radius, axis, half_angle)) = rows
            .iter()
            .filter(|r| r.1 > 0.0)
            .min_by(|a, b| a.1.total_cmp(&b.1))
        else {
            return Err(HullError::AdjustAlpha("no disc bounds a hull edge"));
        };
        // alphahull's `rotation` turns clockwise.
        let (s, c) = half_angle.sin_cos();
        let turned = DVec2::new(c * axis.x + s * axis.y, -s * axis.x + c * axis.y);
        let [i, j] = e.ends;
        let (end1, end2) = if (points[i] - self.mid).dot(turned) > 0.0 {
            (i, j)
        } else {
            (j, i)
        };
        Ok(Some(HullArc {
            end1,
            end2,
            centre,
            radius,
            axis,
            half_angle,
        }))
    }
}

/// molaR's checks on the arcs: no point starts two arcs (touching loops) and every
/// α-extreme point lies on an arc (else `ahull` adds a zero-length arc).
fn check_closed_loops(arcs: &[HullArc], extreme: &[bool]) -> Result<(), HullError> {
    let mut starts = vec![false; extreme.len()];
    let mut on_arc = vec![false; extreme.len()];
    for a in arcs {
        if std::mem::replace(&mut starts[a.end1], true) {
            return Err(HullError::AdjustAlpha("two boundary loops touch"));
        }
        on_arc[a.end1] = true;
        on_arc[a.end2] = true;
    }
    if extreme.iter().zip(&on_arc).any(|(&x, &on)| x && !on) {
        return Err(HullError::AdjustAlpha(
            "an alpha-extreme point lies on no arc",
        ));
    }
    Ok(())
}

/// Whether `ahull`'s trimming pass would cut any arc: for two arcs whose circles cross at two
/// points, the part of one circle inside the other disc lies within the first arc (with
/// alphahull's allowances at a shared end).
fn arcs_need_trimming(arcs: &[HullArc]) -> bool {
    let mut order: Vec<usize> = (0..arcs.len()).collect();
    order.sort_by(|&a, &b| arcs[a].centre.x.total_cmp(&arcs[b].centre.x));
    let reach = 2.0 * arcs.iter().map(|a| a.radius).fold(0.0, f64::max);
    for (k, &w) in order.iter().enumerate() {
        for &j in &order[k + 1..] {
            if arcs[j].centre.x - arcs[w].centre.x > reach {
                break;
            }
            if trims(&arcs[w], &arcs[j]) || trims(&arcs[j], &arcs[w]) {
                return true;
            }
        }
    }
    false
}

/// alphahull's test for arc `w` against arc `j`.
fn trims(w: &HullArc, j: &HullArc) -> bool {
    let Some((inside_w, inside_j)) = crossing(w, j) else {
        return false;
    };
    let (t1, t2) = (-w.half_angle, w.half_angle);
    let (b1, b2) = inside_w;
    let close = |x: f64, y: f64| ((x - y) / 2.0).abs() < 1e-5;
    if w.end1 == j.end2 {
        (t1 < b1 && b1 < b2 && b2 < t2) || (b1 < t1 && t1 < b2 && b2 < t2 && close(t1, b1))
    } else if w.end2 == j.end1 {
        (t1 < b1 && b1 < b2 && b2 < t2) || (t1 < b1 && b1 < t2 && t2 < b2 && close(t2, b2))
    } else if w.end1 == j.end1 || w.end2 == j.end2 {
        false
    } else {
        let (c1, c2) = inside_j;
        let inner = |a: f64, b: f64, h: f64| -h < a && a < b && b < h;
        inner(b1, b2, w.half_angle) && inner(c1, c2, j.half_angle)
    }
}

/// Where the circles of `w` and `j` cross at two points: on each circle, the interval of
/// angles (relative to that arc's axis) that lies inside the other disc.
#[allow(clippy::type_complexity)]
fn crossing(w: &HullArc, j: &HullArc) -> Option<((f64, f64), (f64, f64))> {
    let (r1, r2) = (w.radius, j.radius);
    let d = w.centre.distance(j.centre);
    if d == 0.0 || d >= r1 + r2 || d <= (r1 - r2).abs() {
        return None;
    }
    let d1 = (d * d - r2 * r2 + r1 * r1) / (2.0 * d);
    let (th1, th2) = ((d1 / r1).acos(), ((d - d1) / r2).acos());
    let towards = (j.centre - w.centre) / d;
    let relative = |axis: DVec2, v: DVec2| {
        // The angle of v measured from axis, in (−π, π].
        let along = axis.dot(v);
        let across = axis.perp_dot(v);
        across.atan2(along)
    };
    let a = relative(w.axis, towards);
    let b = relative(j.axis, -towards);
    Some(((a - th1, a + th1), (b - th2, b + th2)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A regular 12-gon of radius 10 around jittered interior points.
    fn polygon_with_interior() -> Vec<DVec2> {
        let mut p: Vec<DVec2> = (0..12)
            .map(|i| {
                let a = f64::from(i) * std::f64::consts::TAU / 12.0 + 0.1;
                DVec2::new(10.0 * a.cos(), 10.0 * a.sin())
            })
            .collect();
        for (x, y) in [
            (0.3, 0.2),
            (-2.1, 1.7),
            (3.3, -2.9),
            (-1.2, -4.1),
            (4.4, 3.9),
        ] {
            p.push(DVec2::new(x, y));
        }
        p
    }

    #[test]
    fn a_large_alpha_gives_the_convex_hull_as_one_loop() {
        let p = polygon_with_interior();
        let arcs = hull_arcs(&p, 1e4).unwrap();
        assert_eq!(arcs.len(), 12);
        let mut starts: Vec<usize> = arcs.iter().map(|a| a.end1).collect();
        starts.sort_unstable();
        assert_eq!(
            starts,
            (0..12).collect::<Vec<_>>(),
            "each hull vertex starts one arc"
        );
        for a in &arcs {
            assert!(a.end1 < 12 && a.end2 < 12);
            // Neighbours on the polygon, all arcs turning the same way round the loop.
            assert_eq!(
                (a.end1 + 12 - a.end2) % 12,
                (arcs[0].end1 + 12 - arcs[0].end2) % 12
            );
            assert!(matches!((a.end1 + 12 - a.end2) % 12, 1 | 11), "{a:?}");
            assert!((a.radius - 1e4).abs() < 1e-6);
        }
    }

    #[test]
    fn an_alpha_below_the_spacing_isolates_points_and_fails_as_molar_does() {
        let p = polygon_with_interior();
        assert!(matches!(
            hull_arcs(&p, 0.01),
            Err(HullError::AdjustAlpha(_))
        ));
    }

    #[test]
    fn collinear_points_have_no_hull() {
        let p: Vec<DVec2> = (0..5)
            .map(|i| DVec2::new(f64::from(i), 2.0 * f64::from(i)))
            .collect();
        assert_eq!(hull_arcs(&p, 1.0), Err(HullError::Degenerate));
    }
}
