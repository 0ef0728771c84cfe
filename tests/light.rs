//! Lit scenes (docs/light.md) end to end: the `light` block in RON and TOML with its checks,
//! lit 2-D and 3-D frames (the same bytes for any thread count, transparent alpha), unlit
//! scenes unchanged, and the density volume as OpenVDB.

use crate::util::*;

/// Three cubics of a small 3-D cloud.
const CUBICS: &str = r#"(name: "a", keyframes: [(time: 0, control: [(-5, 0, 0), (-2, 3, 2), (2, -1, 3), (5, 0, 0)])]),
        (name: "b", keyframes: [(time: 0, control: [(-5, 0, 4), (-1, -2, 1), (1, 3, 0), (5, 0, 4)])]),
        (name: "c", keyframes: [(time: 0, control: [(-5, 0, 0), (0, 1, 1), (0, -1, 3), (5, 0, 4)])]),"#;

/// The paper's four stratus curves (a 2-D cloud).
const STRATUS: &str = r#"(name: "top", keyframes: [(time: 0, p0: (-10, 0), p1: (0, 1), p2: (10, 0))]),
        (name: "bottom", keyframes: [(time: 0, p0: (-10, -3), p1: (0, -4), p2: (10, -3))]),
        (name: "fall", keyframes: [(time: 0, p0: (-10, 0), p1: (0, -1.5), p2: (10, -3))]),
        (name: "rise", keyframes: [(time: 0, p0: (-10, -3), p1: (0, -1.5), p2: (10, 0))]),"#;

fn lit(curves: &str, light: &str) -> String {
    ron_scene(&format!("    light: ({light}),"), curves)
}

fn render_frame(scene: &std::path::Path, out: &std::path::Path, extra: &[&str]) -> Vec<u8> {
    let mut args = vec!["--frame", "0", "--threads"];
    args.extend_from_slice(extra);
    render_ok(scene, out, "96x64", "200000", &args);
    let png = out.join(format!(
        "{}_00000.png",
        scene.file_stem().unwrap().to_string_lossy()
    ));
    std::fs::read(png).unwrap()
}

#[test]
fn lit_frames_are_the_same_bytes_for_one_two_and_three_threads() {
    let dir = tempfile::tempdir().unwrap();
    for (name, curves) in [("space.ron", CUBICS), ("plane.ron", STRATUS)] {
        let scene = write(dir.path(), name, &lit(curves, "volume: 48, octaves: 3"));
        let one = render_frame(&scene, &dir.path().join("1"), &["1"]);
        let two = render_frame(&scene, &dir.path().join("2"), &["2"]);
        assert_eq!(one, two, "{name}");
        // More threads than cores are capped (with a warning); the bytes do not change either.
        let three = render_frame(&scene, &dir.path().join("3"), &["3"]);
        assert_eq!(one, three, "{name}");
    }
}

#[test]
fn a_lit_frame_shows_the_sky_and_a_shaded_cloud() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(
        dir.path(),
        "s.ron",
        &lit(
            STRATUS,
            r##"volume: 64, sky: (zenith: "#203870", horizon: "#c0d0e0"), sun: (azimuth: 90, elevation: 30)"##,
        ),
    );
    let out = dir.path().join("o");
    render_ok(&scene, &out, "96x64", "300000", &["--frame", "0"]);
    let (w, h, channels, px) = decode_png(&out.join("s_00000.png"));
    assert_eq!((w, h, channels), (96, 64, 3));
    let at = |x: u32, y: u32| {
        let i = ((y * w + x) * 3) as usize;
        [px[i], px[i + 1], px[i + 2]]
    };
    // The sky: bluer at the top corner than at the bottom one, no cloud there.
    let (top, bottom) = (at(0, 0), at(0, h - 1));
    assert!(top[2] > top[0] && bottom[0] > top[0], "{top:?} {bottom:?}");
    // The cloud differs from the sky behind it somewhere in the middle rows.
    let row = h / 2;
    let sky = at(0, row);
    let differs = (0..w).filter(|&x| at(x, row) != sky).count();
    assert!(differs > 20, "{differs} pixels of the middle row are cloud");
}

#[test]
fn a_transparent_lit_frame_has_the_cloud_s_opacity_as_alpha() {
    let dir = tempfile::tempdir().unwrap();
    let text = lit(CUBICS, "volume: 48").replace(
        "canvas: (size: (64, 32), supersample: 1)",
        "canvas: (size: (64, 32), supersample: 1, transparent: true)",
    );
    let scene = write(dir.path(), "t.ron", &text);
    let out = dir.path().join("o");
    render_ok(&scene, &out, "96x64", "200000", &["--frame", "0"]);
    let (_, _, channels, px) = decode_png(&out.join("t_00000.png"));
    assert_eq!(channels, 4);
    let alpha: Vec<u8> = px.chunks(4).map(|p| p[3]).collect();
    // Corners see only sky: transparent; the cloud's core is nearly opaque.
    assert_eq!(alpha[0], 0);
    assert!(alpha.iter().any(|&a| a > 200), "no opaque pixel");
    assert!(alpha.iter().any(|&a| a > 0 && a < 200), "no soft edge");
}

#[test]
fn the_light_block_in_toml_renders_like_ron() {
    let dir = tempfile::tempdir().unwrap();
    let ron = write(
        dir.path(),
        "r.ron",
        &lit(
            STRATUS,
            r##"volume: 40, sun: (azimuth: 60, elevation: 20), sun_colour: "#ffe0c0", extinction: 0.8, phase: (forward: 0.7, backward: -0.2, mix: 0.6)"##,
        ),
    );
    let curve = |name: &str, p: [[f64; 2]; 3]| {
        format!(
            "[[curves]]\nname = \"{name}\"\n[[curves.keyframes]]\ntime = 0\np0 = {:?}\np1 = {:?}\np2 = {:?}\n",
            p[0], p[1], p[2]
        )
    };
    let toml = format!(
        "[canvas]\nsize = [64, 32]\nsupersample = 1\n[render]\npoints = 20000\nseed = 3\n\
         [light]\nvolume = 40\nsun = {{ azimuth = 60, elevation = 20 }}\nsun_colour = \"#ffe0c0\"\n\
         extinction = 0.8\nphase = {{ forward = 0.7, backward = -0.2, mix = 0.6 }}\n{}{}{}{}",
        curve("top", [[-10.0, 0.0], [0.0, 1.0], [10.0, 0.0]]),
        curve("bottom", [[-10.0, -3.0], [0.0, -4.0], [10.0, -3.0]]),
        curve("fall", [[-10.0, 0.0], [0.0, -1.5], [10.0, -3.0]]),
        curve("rise", [[-10.0, -3.0], [0.0, -1.5], [10.0, 0.0]]),
    );
    let toml = write(dir.path(), "r.toml", &toml);
    render_frame(&ron, &dir.path().join("a"), &["1"]);
    render_frame(&toml, &dir.path().join("b"), &["1"]);
    // The same pixels (the files differ in the scene hash they carry).
    let a = decode_png(&dir.path().join("a/r_00000.png"));
    let b = decode_png(&dir.path().join("b/r_00000.png"));
    assert_eq!(a, b);
}

#[test]
fn bad_light_fields_point_at_the_value_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    for (light, says) in [
        ("albedo: 1.5", "must lie in [0, 1]"),
        ("phase: (forward: 1.0)", "strictly between -1 and 1"),
        ("volume: 4", "light.volume must be 8..=1024"),
        ("octaves: 0", "light.octaves must be 1..=8"),
        ("sun: (elevation: 95)", "elevation must lie in [-90, 90]"),
        ("smoothing: 40", "smoothing must lie in [0, 32]"),
        ("glow: 2", "glow"),
        ("thickness: 2", "2-D scene's slab"),
        (
            "keyframes: [(time: 2, albedo: 0.5), (time: 1, albedo: 0.6)]",
            "keyframe times must increase",
        ),
        ("keyframes: [(time: 1, volume: 32)]", "set once"),
        ("time: 1", "belongs in a keyframe"),
        (
            "turbulence: (amount: 5)",
            "turbulence.amount must lie in [0, 4]",
        ),
        (
            "turbulence: (roughness: 1.0)",
            "turbulence.roughness must lie strictly",
        ),
        ("turbulence: (scale: 0)", "positive finite"),
        (
            "keyframes: [(time: 1, turbulence: (seed: 3))]",
            "`turbulence.seed`",
        ),
    ] {
        let text = lit(CUBICS, light);
        let scene = write(dir.path(), "bad.ron", &text);
        let r = run(&["check", scene.to_str().unwrap()]);
        let err = stderr(&r);
        assert_eq!(r.status.code(), Some(2), "{light}: {err}");
        assert!(err.contains(says), "{light}: {err}");
        // Every message is located: bad.ron:LINE:COL, on the light's line (line 4).
        assert!(err.contains("bad.ron:4:"), "{light}: {err}");
    }
}

#[test]
fn turbulence_erodes_the_cloud_by_its_seed_alone() {
    let dir = tempfile::tempdir().unwrap();
    let scene = |name: &str, light: &str| write(dir.path(), name, &lit(STRATUS, light));
    let calm = scene("calm.ron", "volume: 48");
    let rough = scene(
        "rough.ron",
        "volume: 48, turbulence: (amount: 1.5, scale: 2, seed: 4)",
    );
    let other = scene(
        "other.ron",
        "volume: 48, turbulence: (amount: 1.5, scale: 2, seed: 5)",
    );
    let a = render_frame(&calm, &dir.path().join("a"), &["1"]);
    let b = render_frame(&rough, &dir.path().join("b"), &["1"]);
    let b2 = render_frame(&rough, &dir.path().join("b2"), &["2"]);
    let c = render_frame(&other, &dir.path().join("c"), &["1"]);
    assert_ne!(a, b, "turbulence changes the frame");
    assert_eq!(
        b, b2,
        "the same seed gives the same bytes on any thread count"
    );
    assert_ne!(b, c, "another seed erodes elsewhere");
    // Erosion only takes density away: the eroded cloud lets more of the sky through (summed
    // alpha of transparent renders).
    let opaque = |name: &str, light: &str| {
        let text = lit(STRATUS, light).replacen("canvas: (", "canvas: (transparent: true, ", 1);
        let path = write(dir.path(), name, &text);
        let out = dir.path().join(name.replace(".ron", ""));
        render_frame(&path, &out, &["1"]);
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let (_, _, channels, data) = decode_png(&out.join(format!("{stem}_00000.png")));
        data.chunks(channels)
            .map(|px| u32::from(*px.last().unwrap()))
            .sum::<u32>()
    };
    let calm_alpha = opaque("tc.ron", "volume: 48");
    let rough_alpha = opaque("tr.ron", "volume: 48, turbulence: (amount: 1.5, scale: 2)");
    assert!(
        rough_alpha < calm_alpha,
        "erosion thins the cloud: {rough_alpha} vs {calm_alpha}"
    );
}

#[test]
fn an_unlit_scene_renders_as_before_and_a_light_changes_it() {
    let dir = tempfile::tempdir().unwrap();
    let plain = write(dir.path(), "p.ron", &ron_scene("", STRATUS));
    let lit_scene = write(dir.path(), "p2.ron", &lit(STRATUS, "volume: 32"));
    let a = render_frame(&plain, &dir.path().join("a"), &["1"]);
    let b = render_frame(&lit_scene, &dir.path().join("b"), &["1"]);
    // The unlit frame is grey (one channel); the lit one has a coloured sky.
    let (_, _, ca, _) = decode_png(&dir.path().join("a/p_00000.png"));
    let (_, _, cb, _) = decode_png(&dir.path().join("b/p2_00000.png"));
    assert_eq!((ca, cb), (1, 3));
    assert_ne!(a, b);
}

#[test]
fn the_density_volume_is_written_as_openvdb_and_read_back_by_openvdb() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(
        dir.path(),
        "v.ron",
        &lit(CUBICS, "volume: 40, extinction: 2.5"),
    );
    let vdb = dir.path().join("v.vdb");
    let r = run(&[
        "render",
        scene.to_str().unwrap(),
        "--frame",
        "0",
        "--volume",
        vdb.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(std::fs::metadata(&vdb).unwrap().len() > 1000);
    // Without a light there is no volume to write: exit 2, nothing written.
    let plain = write(dir.path(), "u.ron", &ron_scene("", CUBICS));
    let none = dir.path().join("u.vdb");
    let r = run(&[
        "render",
        plain.to_str().unwrap(),
        "--frame",
        "0",
        "--volume",
        none.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("no `light` block"));
    assert!(!none.exists());
    let Some(module) = crate::vdb::openvdb_module() else {
        return;
    };
    let out = std::process::Command::new(crate::vdb::PYTHON)
        .args([
            "-c",
            &format!(
                "import {module} as vdb\n\
             g = vdb.read({:?}, 'density')\nlo, hi = g.evalActiveVoxelBoundingBox()\n\
             print(g.name, g.transform.voxelSize()[0], hi[0] - lo[0] + 1, g.activeVoxelCount(), \
             g.gridClass)",
                vdb.to_str().unwrap()
            ),
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let f: Vec<&str> = text.split_whitespace().collect();
    assert_eq!(f[0], "density", "{text}");
    // The cloud spans about 10 world units along x, the box's longest side: 40 voxels of it
    // (a little less, the box keeps room for the smoothing), each 1/40 of the box.
    let voxel: f64 = f[1].parse().unwrap();
    assert!(voxel > 10.0 / 40.0 && voxel < 14.0 / 40.0, "{text}");
    let span: usize = f[2].parse().unwrap();
    assert!((30..=40).contains(&span), "{text}");
    assert!(f[3].parse::<u64>().unwrap() > 1000, "{text}");
}

#[test]
fn a_lit_volume_over_the_memory_budget_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "m.ron", &lit(CUBICS, "volume: 1024"));
    let out = dir.path().join("o");
    let r = run(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--frame",
        "0",
        "--max-memory",
        "64M",
    ]);
    let err = stderr(&r);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(
        err.contains("light.volume 1024") && err.contains("--max-memory"),
        "{err}"
    );
    assert!(entries(&out).iter().all(|f| !f.ends_with(".png")));
}
