//! Where the chaos game draws: a [`Target`] is a grid of cells over one space (a raster seen
//! through a 2-D view window, a raster seen by a 3-D camera), the affine map from world
//! coordinates to the grid's, and a [`Locate`] that turns a walker's point in grid coordinates
//! into a cell index.
//!
//! The kernel ([`super::walk`]) is written once, generic over the target: the maps are
//! conjugated into grid coordinates once per frame, so a step is the map's multiply-adds and the
//! locator's few comparisons. A target with variants that change the inner loop (perspective or
//! not, fog or not) hands the kernel a locator per variant through [`Visit`], so each variant
//! is compiled on its own without a branch per point.

use glam::{DAffine2, DAffine3};

use super::chaos::LANES;
use super::lanes;
use super::walk::Walk;
use nimbus_base::rng::WyRand;
use nimbus_geom::geom::camera::Projection;
use nimbus_geom::geom::{Plane, Space, Space3};

/// Where the chaos game's points go, in one space: a [`Target`] grid of cells, or a
/// [`PointList`].
pub trait Sink: Sync {
    /// The space of the walkers.
    type Space: Walk;
}

/// A grid of cells over a space that the chaos game draws into.
pub trait Target: Sink {
    /// World coordinates to the grid's coordinates (maps are conjugated by it).
    fn to_grid(&self) -> <Self::Space as Space>::Map;
    /// The raster's width and height in cells.
    fn size(&self) -> (u32, u32);
    /// Hands `visit` this target's locator.
    fn locate<V: Visit<Self::Space>>(&self, visit: V) -> V::Output;
}

/// How a walker's point, in grid coordinates, becomes a cell. Copy: a walk keeps its locator
/// in a local, so its fields stay in registers.
pub trait Locate<P>: Sync + Copy {
    /// The cell index of `p`, or `dump` when it is not drawn (outside the grid, non-finite, or
    /// thinned by fog, for which it may draw from `rng`).
    fn cell(&self, p: P, rng: &mut WyRand, dump: u32) -> u32;
    /// Whether `cell` draws from the stream (fog); a locator that does not is also asked for
    /// all walkers at once.
    const DRAWS: bool = false;
    /// The cells of every walker, in walker order: `cell` of each.
    #[inline(always)]
    fn cells<S: Walk<Lane = P>>(
        &self,
        lanes: &S::Lanes,
        rng: &mut WyRand,
        dump: u32,
    ) -> [u32; LANES] {
        std::array::from_fn(|l| self.cell(S::get(lanes, l), rng, dump))
    }
    /// For a locator that draws one coin for each point that could be drawn (fog: the points
    /// on the raster) and none for the rest: every walker's cell before its coin (`dump` for
    /// those that do not draw), all at once; `None` for a locator that does not work so.
    #[inline(always)]
    fn cells_before_coin<S: Walk<Lane = P>>(
        &self,
        _lanes: &S::Lanes,
        _dump: u32,
    ) -> Option<[u32; LANES]> {
        None
    }
    /// Whether a point that drew the coin `r` (as `cell` draws it) is drawn.
    #[inline(always)]
    fn keeps(&self, _p: P, _r: u64) -> bool {
        true
    }
    /// `keeps` of every walker, walker `l` with the coin `coins[l]`.
    #[inline(always)]
    fn keeps_lanes<S: Walk<Lane = P>>(
        &self,
        lanes: &S::Lanes,
        coins: &[u64; LANES],
    ) -> [bool; LANES] {
        std::array::from_fn(|l| self.keeps(S::get(lanes, l), coins[l]))
    }
}

/// A computation generic over a target's locator (Rust closures cannot be generic).
pub trait Visit<S: Walk> {
    /// What it returns.
    type Output;
    /// Runs with `locator`.
    fn visit<L: Locate<S::Lane>>(self, locator: &L) -> Self::Output;
}

/// A 2-D raster: world coordinates through a view window's transform onto `width` x `height`
/// pixels, row-major, top row first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelView {
    /// World to pixel transform.
    pub world_to_pixel: DAffine2,
    /// Raster width in pixels (supersampling included).
    pub width: u32,
    /// Raster height in pixels.
    pub height: u32,
}

impl Sink for PixelView {
    type Space = Plane;
}

impl Target for PixelView {
    fn to_grid(&self) -> DAffine2 {
        self.world_to_pixel
    }
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
    fn locate<V: Visit<Plane>>(&self, visit: V) -> V::Output {
        visit.visit(&Pixels::new(self.width, self.height))
    }
}

/// Depth fog: the weight of a point halves every `halving` world units beyond `reference`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fog {
    /// Depth (along the view direction) at which points have full weight.
    pub reference: f64,
    /// Distance over which the weight halves (> 0).
    pub halving: f64,
}

/// A raster seen by a 3-D camera: points are projected (orthographically, or in perspective
/// with one reciprocal) onto `width` x `height` pixels, density being emission along the line
/// of sight, optionally thinned by depth fog.
///
/// Fog: a point at depth z is drawn with probability 2^(-(z - reference) / halving) (capped at
/// 1), decided by one more draw from the chunk's stream and computed with basic arithmetic
/// only, so fogged frames stay byte-identical across machines and thread counts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraView {
    /// The camera's projection onto this raster.
    pub projection: Projection,
    /// Optional depth fog.
    pub fog: Option<Fog>,
    /// Raster width in pixels (supersampling included).
    pub width: u32,
    /// Raster height in pixels.
    pub height: u32,
}

impl Sink for CameraView {
    type Space = Space3;
}

impl Target for CameraView {
    fn to_grid(&self) -> DAffine3 {
        self.projection.to_clip()
    }
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
    fn locate<V: Visit<Space3>>(&self, visit: V) -> V::Output {
        let pixels = Pixels::new(self.width, self.height);
        let near = self.projection.near().max(-f64::from(f32::MAX)) as f32;
        let (fog_ref, fog_rate) = self.fog.map_or((0.0, 0.0), |f| {
            (f.reference as f32, (1.0 / f.halving) as f32)
        });
        macro_rules! go {
            ($p:literal, $f:literal) => {
                visit.visit(&Seen::<$p, $f> {
                    pixels,
                    near,
                    fog_ref,
                    fog_rate,
                })
            };
        }
        match (self.projection.perspective(), self.fog.is_some()) {
            (false, false) => go!(false, false),
            (false, true) => go!(false, true),
            (true, false) => go!(true, false),
            (true, true) => go!(true, true),
        }
    }
}

/// The points themselves, in world coordinates, with their colours (a point cloud for a PLY
/// file): see [`super::run_points`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PointList<S>(std::marker::PhantomData<S>);

impl<S> PointList<S> {
    /// The point list of space `S`.
    pub fn new() -> Self {
        Self(std::marker::PhantomData)
    }
}

impl<S: Walk> Sink for PointList<S> {
    type Space = S;
}

/// The pixel of a point already in pixel coordinates.
#[derive(Debug, Clone, Copy)]
pub(super) struct Pixels {
    pub(super) w: u32,
    pub(super) wf: f32,
    pub(super) hf: f32,
}

impl Pixels {
    pub(super) fn new(w: u32, h: u32) -> Self {
        Self {
            w,
            wf: w as f32,
            hf: h as f32,
        }
    }

    /// Whether (x, y) is on the raster; NaN fails every comparison, so a non-finite point is not.
    #[inline(always)]
    pub(super) fn inside(&self, x: f32, y: f32) -> bool {
        x >= 0.0 && x < self.wf && y >= 0.0 && y < self.hf
    }

    #[inline(always)]
    pub(super) fn index(&self, x: f32, y: f32) -> u32 {
        (y as u32) * self.w + (x as u32)
    }
}

impl Locate<[f32; 2]> for Pixels {
    #[inline(always)]
    fn cell(&self, [x, y]: [f32; 2], _rng: &mut WyRand, dump: u32) -> u32 {
        if self.inside(x, y) {
            self.index(x, y)
        } else {
            dump
        }
    }

    #[inline(always)]
    fn cells<S: Walk<Lane = [f32; 2]>>(
        &self,
        lanes: &S::Lanes,
        _: &mut WyRand,
        dump: u32,
    ) -> [u32; LANES] {
        lanes::pixel_cells(self, S::column(lanes, 0), S::column(lanes, 1), None, dump)
    }
}

/// A camera's pixel of a point in its homogeneous pixel coordinates, for one projection
/// (`PERSPECTIVE`) and fog (`FOG`).
#[derive(Debug, Clone, Copy)]
pub(super) struct Seen<const PERSPECTIVE: bool, const FOG: bool> {
    pub(super) pixels: Pixels,
    pub(super) near: f32,
    pub(super) fog_ref: f32,
    pub(super) fog_rate: f32,
}

impl<const PERSPECTIVE: bool, const FOG: bool> Locate<[f32; 3]> for Seen<PERSPECTIVE, FOG> {
    const DRAWS: bool = FOG;

    #[inline(always)]
    fn cells<S: Walk<Lane = [f32; 3]>>(
        &self,
        lanes: &S::Lanes,
        rng: &mut WyRand,
        dump: u32,
    ) -> [u32; LANES] {
        if FOG {
            // (Never asked: a fogged locator draws, so it is given one walker at a time.)
            return std::array::from_fn(|l| self.cell(S::get(lanes, l), rng, dump));
        }
        self.geometric_cells::<S>(lanes, dump)
    }

    #[inline(always)]
    fn cells_before_coin<S: Walk<Lane = [f32; 3]>>(
        &self,
        lanes: &S::Lanes,
        dump: u32,
    ) -> Option<[u32; LANES]> {
        FOG.then(|| self.geometric_cells::<S>(lanes, dump))
    }

    #[inline(always)]
    fn keeps_lanes<S: Walk<Lane = [f32; 3]>>(
        &self,
        lanes: &S::Lanes,
        coins: &[u64; LANES],
    ) -> [bool; LANES] {
        if !FOG {
            return [true; LANES];
        }
        lanes::fog_keeps(S::column(lanes, 2), coins, self.fog_ref, self.fog_rate)
    }

    #[inline(always)]
    fn keeps(&self, [_, _, z]: [f32; 3], r: u64) -> bool {
        !FOG || nimbus_base::rng::unit_f32(r) < exp2_neg((z - self.fog_ref) * self.fog_rate)
    }

    #[inline(always)]
    fn cell(&self, [x, y, z]: [f32; 3], rng: &mut WyRand, dump: u32) -> u32 {
        let (px, py) = if PERSPECTIVE {
            let inv = 1.0 / z;
            (x * inv, y * inv)
        } else {
            (x, y)
        };
        let mut inside = self.pixels.inside(px, py);
        if PERSPECTIVE {
            inside &= z > self.near;
        }
        if FOG && inside {
            inside = self.keeps([x, y, z], rng.next_u64());
        }
        if inside {
            self.pixels.index(px, py)
        } else {
            dump
        }
    }
}

impl<const PERSPECTIVE: bool, const FOG: bool> Seen<PERSPECTIVE, FOG> {
    /// Every walker's pixel on the raster (in front of the near plane), before any fog.
    #[inline(always)]
    fn geometric_cells<S: Walk<Lane = [f32; 3]>>(
        &self,
        lanes: &S::Lanes,
        dump: u32,
    ) -> [u32; LANES] {
        let (xs, ys) = (S::column(lanes, 0), S::column(lanes, 1));
        if PERSPECTIVE {
            lanes::perspective_cells(&self.pixels, xs, ys, S::column(lanes, 2), self.near, dump)
        } else {
            lanes::pixel_cells(&self.pixels, xs, ys, None, dump)
        }
    }
}

/// 2^(-d), 1 for d <= 0: the fog weight from basic IEEE arithmetic only (a platform's `log2` or
/// `exp2` may round differently, which would break byte-identical frames across machines).
/// Relative error below 2e-5, far under the coin's resolution that matters for a weight.
#[inline(always)]
pub(crate) fn exp2_neg(d: f32) -> f32 {
    if d.is_nan() || d >= 126.0 {
        return 0.0;
    }
    if d <= 0.0 {
        return 1.0;
    }
    let k = d as u32;
    let x = (d - k as f32) * std::f32::consts::LN_2;
    // e^(-x) on [0, ln 2] by its Taylor polynomial to degree 6, in Estrin's form: the terms
    // pair up and the powers are shared, so the chain of dependent operations is four deep
    // instead of Horner's twelve.
    let x2 = x * x;
    let x4 = x2 * x2;
    let p = (1.0 - x)
        + x2 * (0.5 - x * (1.0 / 6.0))
        + x4 * ((1.0 / 24.0 - x * (1.0 / 120.0)) + x2 * (1.0 / 720.0));
    p * f32::from_bits((127 - k) << 23)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fog_weight_halves_per_halving_distance() {
        for d in [0.0f32, 0.3, 1.0, 2.5, 7.9, 20.0] {
            let want = (-d).exp2();
            assert!((exp2_neg(d) - want).abs() <= 2e-5 * want, "d {d}");
        }
        assert_eq!(exp2_neg(-3.0), 1.0);
        assert_eq!(exp2_neg(200.0), 0.0);
        assert_eq!(exp2_neg(f32::NAN), 0.0);
    }

    #[test]
    fn pixels_take_points_on_the_raster_only() {
        let px = Pixels::new(4, 3);
        let mut rng = WyRand::new(1);
        assert_eq!(px.cell([0.0, 0.0], &mut rng, 99), 0);
        assert_eq!(px.cell([3.9, 2.9], &mut rng, 99), 11);
        for outside in [[4.0, 0.0], [-0.1, 1.0], [1.0, 3.0], [f32::NAN, 1.0]] {
            assert_eq!(px.cell(outside, &mut rng, 99), 99, "{outside:?}");
        }
    }

    #[test]
    fn a_perspective_camera_drops_points_behind_its_near_plane() {
        let seen = Seen::<true, false> {
            pixels: Pixels::new(8, 8),
            near: 1.0,
            fog_ref: 0.0,
            fog_rate: 0.0,
        };
        let mut rng = WyRand::new(1);
        // (4, 4) at depth 2 is pixel (2, 2); the same point behind the eye is dropped.
        assert_eq!(seen.cell([4.0, 4.0, 2.0], &mut rng, 99), 2 * 8 + 2);
        assert_eq!(seen.cell([-4.0, -4.0, -2.0], &mut rng, 99), 99);
    }
}

#[cfg(test)]
mod camera_tests {
    use glam::{DVec2, DVec3};

    use super::*;
    use crate::render::{ChaosJob, Histogram, NoProgress, ViewWindow, run_chaos};
    use nimbus_geom::geom::camera::Camera;
    use nimbus_geom::geom::space::{SpaceCurve, SpaceCurveSpec};
    use nimbus_geom::geom::{ColourMap, CurveSpec, Ifs, QuadBezier};

    fn cubic(name: &str, p: [[f64; 3]; 4]) -> SpaceCurveSpec {
        SpaceCurveSpec {
            name: name.into(),
            curve: SpaceCurve::Cubic(p.map(DVec3::from)),
            u: 0.45,
            weight: 1.0,
            colours: [[1.0; 3]; 2],
            blend: 0.5,
        }
    }

    fn cloud() -> Ifs<Space3> {
        Ifs::pool(&[
            cubic(
                "a",
                [
                    [-5.0, 0.0, 0.0],
                    [-2.0, 3.0, 2.0],
                    [2.0, -1.0, 3.0],
                    [5.0, 0.0, 0.0],
                ],
            ),
            cubic(
                "b",
                [
                    [-5.0, 0.0, 4.0],
                    [-1.0, -2.0, 1.0],
                    [1.0, 3.0, 0.0],
                    [5.0, 0.0, 4.0],
                ],
            ),
            cubic(
                "c",
                [
                    [-5.0, 0.0, 0.0],
                    [0.0, 1.0, 1.0],
                    [0.0, -1.0, 3.0],
                    [5.0, 0.0, 4.0],
                ],
            ),
        ])
        .unwrap()
    }

    fn camera(fov: f64) -> Camera {
        Camera {
            target: DVec3::new(0.0, 0.0, 2.0),
            azimuth: 30.0,
            elevation: 20.0,
            distance: 25.0,
            fov,
            width: 14.0,
        }
    }

    fn job<'a>(
        ifs: &'a Ifs<Space3>,
        cam: &Camera,
        points: u64,
        threads: usize,
    ) -> ChaosJob<'a, CameraView> {
        ChaosJob {
            maps: ifs.maps(),
            probabilities: ifs.probabilities(),
            target: CameraView {
                projection: cam.projection(96, 64),
                fog: None,
                width: 96,
                height: 64,
            },
            colours: None,
            points,
            warmup: 40,
            seed: 3,
            frame: 0,
            threads,
        }
    }

    #[test]
    fn same_histogram_for_any_thread_count() {
        let ifs = cloud();
        for fov in [0.0, 35.0] {
            let cam = camera(fov);
            let one = run_chaos(&job(&ifs, &cam, 600_000, 1), &NoProgress).unwrap();
            let two = run_chaos(&job(&ifs, &cam, 600_000, 2), &NoProgress).unwrap();
            let three = run_chaos(&job(&ifs, &cam, 600_000, 3), &NoProgress).unwrap();
            assert_eq!(one, two);
            assert_eq!(one, three);
            assert!(one.total() > 500_000, "fov {fov}: {} inside", one.total());
            let mut j = job(&ifs, &cam, 600_000, 1);
            j.frame = 1;
            assert_ne!(run_chaos(&j, &NoProgress).unwrap(), one);
        }
    }

    #[test]
    fn colour_sums_are_the_same_for_any_thread_count_and_carry_the_maps_colours() {
        let ifs = cloud();
        let colours: Vec<ColourMap> = (0..ifs.maps().len())
            .map(|i| {
                ColourMap::new(
                    if i % 2 == 0 {
                        [1.0, 0.0, 0.0]
                    } else {
                        [0.0, 0.0, 1.0]
                    },
                    1.0,
                )
            })
            .collect();
        let cam = camera(35.0);
        let mut j = job(&ifs, &cam, 400_000, 1);
        j.colours = Some(&colours);
        let one = run_chaos(&j, &NoProgress).unwrap();
        j.threads = 3;
        assert_eq!(run_chaos(&j, &NoProgress).unwrap(), one);
        // Counts match the counting kernel's; with blend 1 every hit is pure red or pure blue.
        j.colours = None;
        let counts = run_chaos(&j, &NoProgress).unwrap();
        assert_eq!(counts.counts, one.counts);
        let sums = one.colour.as_ref().unwrap();
        let sums: Vec<[u64; 3]> = sums.iter().collect();
        let (r, b): (u64, u64) = sums.iter().fold((0, 0), |(r, b), s| (r + s[0], b + s[2]));
        assert_eq!(sums.iter().map(|s| s[1]).sum::<u64>(), 0);
        assert_eq!(r + b, 255 * one.total());
        assert!(r > one.total() * 255 / 4 && b > one.total() * 255 / 4);
    }

    /// A single non-planar cubic, whose attractor is the curve itself.
    fn one_cubic() -> SpaceCurveSpec {
        cubic(
            "one",
            [
                [-4.0, 1.0, 0.0],
                [-1.0, 5.0, 3.0],
                [2.0, -3.0, 4.0],
                [4.0, 0.0, 1.0],
            ],
        )
    }

    #[test]
    fn a_point_list_of_one_curve_lies_on_the_curve_and_repeats() {
        let spec = one_cubic();
        let ifs = Ifs::pool(std::slice::from_ref(&spec)).unwrap();
        let job = ChaosJob {
            maps: ifs.maps(),
            probabilities: ifs.probabilities(),
            target: PointList::<Space3>::new(),
            points: 300_000,
            warmup: 40,
            seed: 3,
            frame: 2,
            threads: 1,
            colours: None,
        };
        let list = |job: &ChaosJob<'_, PointList<Space3>>| {
            let mut all = Vec::new();
            crate::render::run_points(job, &NoProgress, &mut |points, _| {
                all.extend_from_slice(points);
                Ok(())
            })
            .unwrap();
            all
        };
        let points = list(&job);
        // Every point: a chunk's worth of batches, in order, with nothing left out.
        assert_eq!(points.len(), 300_000);
        assert_eq!(points, list(&job));
        // The attractor of one curve's two maps is the curve (f32 walkers: within 1e-4 of it).
        let tol = 1e-4 * spec.curve.diameter();
        for p in points.iter().step_by(997) {
            let p = DVec3::from(p.map(f64::from));
            assert!(spec.curve.distance_to(p) < tol, "{p} is off the curve");
        }
        // An error from the consumer stops the walk and comes back.
        let err = crate::render::run_points(&job, &NoProgress, &mut |_, _| {
            Err(nimbus_base::Error::Usage("stop".into()))
        });
        assert!(matches!(err, Err(nimbus_base::Error::Usage(_))));
    }

    #[test]
    fn one_curve_stays_within_a_pixel_of_its_projection() {
        let spec = one_cubic();
        let ifs = Ifs::pool(std::slice::from_ref(&spec)).unwrap();
        for fov in [0.0, 40.0] {
            let cam = camera(fov);
            let j = job(&ifs, &cam, 200_000, 1);
            let h = run_chaos(&j, &NoProgress).unwrap();
            let polyline: Vec<DVec2> = (0..=4000)
                .map(|i| {
                    j.target
                        .projection
                        .project(spec.curve.eval(f64::from(i) / 4000.0))
                        .unwrap()
                })
                .collect();
            assert!(h.hit_pixels() > 50);
            for (i, &c) in h.counts.iter().enumerate() {
                if c == 0 {
                    continue;
                }
                let centre = DVec2::new((i % 96) as f64 + 0.5, (i / 96) as f64 + 0.5);
                let d = polyline
                    .iter()
                    .map(|q| q.distance(centre))
                    .fold(f64::INFINITY, f64::min);
                // A point within a pixel of the curve lands in a pixel whose centre is at most
                // 1 + sqrt(2)/2 away (plus the polyline's sampling error, far below that).
                assert!(
                    d < 1.0 + std::f64::consts::FRAC_1_SQRT_2,
                    "fov {fov}: pixel {i} is {d} px off"
                );
            }
        }
    }

    #[test]
    fn a_2d_cloud_at_z_0_seen_face_on_lights_the_2d_pixels() {
        let flat = |p: [(f64, f64); 3], name: &str| CurveSpec {
            name: name.into(),
            curve: QuadBezier::new(p[0].into(), p[1].into(), p[2].into()),
            u: 0.5,
            weight: 1.0,
            colours: [[1.0; 3]; 2],
            blend: 0.5,
        };
        let curves = [
            flat([(-10.0, 0.0), (0.0, 1.0), (10.0, 0.0)], "top"),
            flat([(-10.0, -3.0), (0.0, -4.0), (10.0, -3.0)], "bottom"),
            flat([(-10.0, 0.0), (0.0, -1.5), (10.0, -3.0)], "fall"),
            flat([(-10.0, -3.0), (0.0, -1.5), (10.0, 0.0)], "rise"),
        ];
        let two = Ifs::pool(&curves).unwrap();
        let lifted: Vec<SpaceCurveSpec> = curves
            .iter()
            .map(|c| SpaceCurveSpec {
                name: c.name.clone(),
                curve: SpaceCurve::Quadratic(c.curve.points().map(|p| p.extend(0.0))),
                u: c.u,
                weight: c.weight,
                colours: c.colours,
                blend: c.blend,
            })
            .collect();
        let three = Ifs::pool(&lifted).unwrap();
        let (w, h) = (160, 64);
        let view = ViewWindow::from_centre_width(DVec2::new(0.0, -1.5), 24.0, w, h);
        let h2 = run_chaos(
            &ChaosJob {
                maps: two.maps(),
                probabilities: two.probabilities(),
                target: PixelView {
                    world_to_pixel: view.world_to_pixel(w, h),
                    width: w,
                    height: h,
                },
                points: 400_000,
                warmup: 40,
                seed: 5,
                frame: 0,
                threads: 1,
                colours: None,
            },
            &NoProgress,
        )
        .unwrap();
        let cam = Camera {
            target: DVec3::new(0.0, -1.5, 0.0),
            azimuth: 0.0,
            elevation: 90.0,
            distance: 10.0,
            fov: 0.0,
            width: 24.0,
        };
        let h3 = run_chaos(
            &ChaosJob {
                maps: three.maps(),
                probabilities: three.probabilities(),
                target: CameraView {
                    projection: cam.projection(w, h),
                    fog: None,
                    width: w,
                    height: h,
                },
                colours: None,
                points: 400_000,
                warmup: 40,
                seed: 5,
                frame: 0,
                threads: 1,
            },
            &NoProgress,
        )
        .unwrap();
        assert_eq!(h2.total(), h3.total());
        let lit = |hist: &Histogram| hist.counts.iter().map(|&c| c > 0).collect::<Vec<_>>();
        let (a, b) = (lit(&h2), lit(&h3));
        let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        let both = a.iter().filter(|&&x| x).count();
        // Same lit pixels, up to f32 rounding of walkers near pixel edges.
        assert!(differ * 200 <= both, "{differ} of {both} lit pixels differ");
    }

    #[test]
    fn fog_thins_far_points_only() {
        let ifs = cloud();
        let cam = camera(35.0);
        let plain = run_chaos(&job(&ifs, &cam, 400_000, 1), &NoProgress).unwrap();
        let mut j = job(&ifs, &cam, 400_000, 2);
        j.target.fog = Some(Fog {
            reference: 20.0,
            halving: 3.0,
        });
        let fogged = run_chaos(&j, &NoProgress).unwrap();
        j.threads = 1;
        assert_eq!(run_chaos(&j, &NoProgress).unwrap(), fogged);
        assert!(fogged.total() < plain.total() * 9 / 10);
        assert!(fogged.total() > plain.total() / 10);
    }
}
