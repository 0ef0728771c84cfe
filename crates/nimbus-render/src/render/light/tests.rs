//! Known answers of the light model: Beer–Lambert through a box, the first-order thin slab,
//! the energy bound, the dark base, the silver lining, a red sun, and thread counts.

use glam::DVec3;

use super::*;

/// A volume of extinction `sigma(centre of voxel)` on an `n`-voxel cube of side `side` at the
/// origin.
fn analytic(n: usize, side: f64, sigma: impl Fn(DVec3) -> f64) -> Volume {
    let grid = VoxelBox {
        dims: [n; 3],
        origin: DVec3::ZERO,
        voxel: side / n as f64,
    };
    let mut values = Vec::with_capacity(n * n * n);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let c = grid.origin + grid.voxel * (DVec3::new(i as f64, j as f64, k as f64) + 0.5);
                values.push(sigma(c) as f32);
            }
        }
    }
    Volume {
        sigma: Field { grid, values },
        tint: None,
    }
}

fn plain_light(to_sun: DVec3) -> Lighting {
    Lighting {
        to_sun: to_sun.normalize(),
        sun: [1.0; 3],
        ambient: [0.0; 3],
        zenith: [0.3, 0.5, 0.9],
        horizon: [0.3, 0.5, 0.9],
        albedo: 1.0,
        phase: Phase {
            forward: 0.8,
            backward: -0.3,
            mix: 0.7,
        },
        octaves: 1,
    }
}

/// Parallel rays down -z over the square [0, side]^2 on a `w` x `w` raster.
fn face_on(side: f64, w: u32) -> Rays {
    Rays::Parallel {
        corner: DVec3::new(0.0, side, 10.0),
        dx: DVec3::new(side / f64::from(w), 0.0, 0.0),
        dy: DVec3::new(0.0, -side / f64::from(w), 0.0),
        dir: DVec3::NEG_Z,
    }
}

#[test]
fn a_uniform_box_with_albedo_zero_passes_the_sky_times_beer_lambert() {
    for (sigma, depth) in [(0.5, 1.0), (2.0, 1.0), (1.0, 4.0), (3.0, 2.0)] {
        let side = 4.0;
        let v = analytic(16, side, |p| if p.z < depth { sigma } else { 0.0 });
        // The box is the slab z < depth of a 16^3 grid whose voxels are side / 16 = 0.25:
        // depth is a whole number of voxels.
        let mut light = plain_light(DVec3::Z);
        light.albedo = 0.0;
        let m = shade(&v, &light, DVec3::Z, &face_on(side, 8), (8, 8), 1).unwrap();
        let want = (-sigma * depth).exp();
        for (l, t) in m.radiance.iter().zip(&m.transmittance) {
            assert_eq!(*l, [0.0; 3]);
            assert!(
                (f64::from(*t) - want).abs() < 1e-3,
                "sigma d {}: T {t} vs {want}",
                sigma * depth
            );
        }
        let (_, colour) = tone_lit(&m, &light, 1.0, (8, 8), false);
        let sky = filmic(0.5 * want) as f32;
        assert!((colour[0][1] - sky).abs() < 2e-3);
    }
}

#[test]
fn an_optically_thin_slab_scatters_sun_times_albedo_times_sigma_d_times_the_phase() {
    let (side, depth) = (4.0, 1.0);
    let sigma = 0.01 / depth;
    let v = analytic(16, side, |p| if p.z < depth { sigma } else { 0.0 });
    // The sun normal to the slab: from behind the viewer (back-scatter, theta = 180 degrees)
    // and from behind the slab (forward, theta = 0).
    for to_sun in [DVec3::Z, DVec3::NEG_Z] {
        let mut light = plain_light(to_sun);
        light.albedo = 0.9;
        let m = shade(&v, &light, DVec3::Z, &face_on(side, 8), (8, 8), 1).unwrap();
        let cos = to_sun.dot(DVec3::NEG_Z);
        let want = 0.9 * 0.01 * light.phase.eval(cos, 1.0);
        for l in &m.radiance {
            let got = f64::from(l[0]);
            assert!(
                (got / want - 1.0).abs() < 0.02,
                "sun {to_sun}: {got} vs {want}"
            );
        }
    }
}

/// A ball of extinction falling off from its centre: a cloud with a core and thin edges.
fn ball(n: usize, peak: f64) -> Volume {
    let c = DVec3::splat(4.0);
    analytic(n, 8.0, move |p| {
        let r = p.distance(c) / 3.0;
        if r < 1.0 { peak * (1.0 - r * r) } else { 0.0 }
    })
}

/// A side view of the ball: parallel rays along +y.
fn side_view(w: u32) -> Rays {
    Rays::Parallel {
        corner: DVec3::new(0.0, -5.0, 8.0),
        dx: DVec3::new(8.0 / f64::from(w), 0.0, 0.0),
        dy: DVec3::new(0.0, 0.0, -8.0 / f64::from(w)),
        dir: DVec3::Y,
    }
}

#[test]
fn single_scattering_never_exceeds_sun_times_phase_peak_times_opacity() {
    let v = ball(32, 3.0);
    for to_sun in [
        DVec3::Z,
        DVec3::new(1.0, 1.0, 0.2),
        DVec3::new(0.0, 1.0, 0.1),
        DVec3::NEG_Y,
    ] {
        let light = plain_light(to_sun);
        let m = shade(&v, &light, DVec3::Z, &side_view(24), (24, 24), 1).unwrap();
        let peak = light.phase.peak() as f32;
        for (l, t) in m.radiance.iter().zip(&m.transmittance) {
            assert!(
                l[0] <= peak * (1.0 - t) * 1.0001 + 1e-7,
                "{} > {}",
                l[0],
                peak * (1.0 - t)
            );
        }
    }
}

/// Mean radiance of rows `rows` where the ball is opaque enough to be cloud.
fn mean_rows(m: &Marched, rows: std::ops::Range<u32>) -> f64 {
    let mut acc = (0.0, 0);
    for y in rows {
        for x in 0..m.width {
            let i = (y * m.width + x) as usize;
            if m.transmittance[i] < 0.5 {
                acc.0 += f64::from(m.radiance[i][0]);
                acc.1 += 1;
            }
        }
    }
    acc.0 / f64::from(acc.1.max(1))
}

#[test]
fn the_sun_overhead_darkens_the_base_of_a_thick_cloud() {
    let v = ball(32, 4.0);
    let mut light = plain_light(DVec3::Z);
    light.octaves = 4;
    light.ambient = [0.3; 3];
    let m = shade(&v, &light, DVec3::Z, &side_view(48), (48, 48), 1).unwrap();
    // The ball spans rows 6..42 (radius 3 of 8 units over 48 rows).
    let (top, base) = (mean_rows(&m, 6..18), mean_rows(&m, 30..42));
    assert!(base < 0.5 * top, "base {base} vs top {top}");
}

#[test]
fn the_sun_behind_the_cloud_makes_its_thin_rim_brighter_than_its_core() {
    let v = ball(48, 2.0);
    // Low, on the far side: the view rays go +y, the sun is toward +y and a little up.
    let light = plain_light(DVec3::new(0.0, 1.0, 0.15));
    let m = shade(&v, &light, DVec3::Z, &side_view(64), (64, 64), 1).unwrap();
    let (mut rim, mut core) = ((0.0, 0), (0.0, 0));
    for (l, t) in m.radiance.iter().zip(&m.transmittance) {
        let t = f64::from(*t);
        if (0.6..0.95).contains(&t) {
            rim = (rim.0 + f64::from(l[0]), rim.1 + 1);
        } else if t < 0.05 {
            core = (core.0 + f64::from(l[0]), core.1 + 1);
        }
    }
    assert!(
        rim.1 > 20 && core.1 > 20,
        "rim {} core {} pixels",
        rim.1,
        core.1
    );
    let (rim, core) = (rim.0 / f64::from(rim.1), core.0 / f64::from(core.1));
    assert!(rim > 1.5 * core, "rim {rim} vs core {core}");
}

#[test]
fn a_red_sun_reddens_the_lit_side() {
    let v = ball(32, 3.0);
    let mut light = plain_light(DVec3::new(-1.0, -1.0, 0.5));
    light.ambient = [0.02; 3];
    light.octaves = 4;
    let white = shade(&v, &light, DVec3::Z, &side_view(32), (32, 32), 1).unwrap();
    light.sun = [1.0, 0.3, 0.1];
    let red = shade(&v, &light, DVec3::Z, &side_view(32), (32, 32), 1).unwrap();
    // The lit side: pixels of the cloud brighter under the white sun than its median pixel.
    let mut cloud: Vec<f32> = (0..white.radiance.len())
        .filter(|&i| white.transmittance[i] < 0.5)
        .map(|i| white.radiance[i][1])
        .collect();
    cloud.sort_by(f32::total_cmp);
    let median = cloud[cloud.len() / 2];
    let lit: Vec<usize> = (0..white.radiance.len())
        .filter(|&i| white.transmittance[i] < 0.5 && white.radiance[i][1] > median)
        .collect();
    assert!(lit.len() > 20);
    let mut ratio = 0.0;
    for &i in &lit {
        let (w, r) = (white.radiance[i], red.radiance[i]);
        assert!(
            (w[0] - w[1]).abs() < 1e-6 * w[0].max(1e-6),
            "grey under a white sun"
        );
        assert!(r[0] > r[1] && r[1] > r[2], "pixel {i}: {r:?}");
        ratio += f64::from(r[0] / r[1]);
    }
    // Grey skylight keeps some of each pixel neutral; the sunlight turns the side red.
    let ratio = ratio / lit.len() as f64;
    assert!(ratio > 2.0, "mean red / green {ratio}");
}

#[test]
fn one_two_and_three_threads_shade_the_same_bytes() {
    let v = ball(40, 3.0);
    let mut light = plain_light(DVec3::new(0.4, -0.6, 0.7));
    light.octaves = 3;
    light.ambient = [0.2, 0.3, 0.5];
    let rays = side_view(40);
    let one = shade(&v, &light, DVec3::Z, &rays, (40, 40), 1).unwrap();
    assert_eq!(
        one,
        shade(&v, &light, DVec3::Z, &rays, (40, 40), 2).unwrap()
    );
    assert_eq!(
        one,
        shade(&v, &light, DVec3::Z, &rays, (40, 40), 3).unwrap()
    );
}

#[test]
fn the_light_rig_holds_keyframes_and_clamps_what_a_spline_overshoots() {
    let a = LightState::defaults(10.0);
    let mut b = a;
    b.elevation = 80.0;
    b.albedo = 1.0;
    let rig = LightRig::new(
        vec![(0.0, a, Ease::Linear), (2.0, b, Ease::Smooth)],
        64,
        2,
        None,
    );
    assert_eq!(rig.at(0.0), a);
    assert_eq!(rig.at(5.0), b);
    let mid = rig.at(1.0);
    assert!(mid.elevation > a.elevation && mid.elevation < b.elevation);
    assert!(mid.albedo <= 1.0);
    assert_eq!(rig.coarser(16).volume, 16);
}
