//! The mesh renderer: framing, back faces, segment colours and boundaries, highlight, layout,
//! and the default up axis of open caps.

use glam::DVec3;
use nimbus::mesh::{Mesh, Topology, load_mesh, read_seg, shapes};
use nimbus::render::mesh::{
    MeshScene, MeshStyle, RenderSettings, UpAxis, View, default_up, palette,
};

use super::data_dir;

fn render(m: &Mesh, style: &MeshStyle<'_>, view: View, w: u32, h: u32) -> nimbus::pixmap::Image {
    let t = Topology::new(m);
    MeshScene::new(m, &t, style)
        .unwrap()
        .render(view, w, h, &RenderSettings::default())
}

const BACKGROUND: [u8; 3] = [246, 246, 246];

#[test]
fn mesh_is_framed_and_background_shows_around_it() {
    let m = shapes::icosphere(2);
    let img = render(&m, &MeshStyle::default(), View::ISO, 64, 48);
    assert_eq!(
        (img.width(), img.height(), img.data().len()),
        (64, 48, 64 * 48 * 3)
    );
    assert_ne!(img.pixel(32, 24), BACKGROUND);
    assert_eq!(img.pixel(0, 0), BACKGROUND);
    assert_eq!(img.pixel(63, 47), BACKGROUND);
    // Tight framing: the sphere reaches close to the top and bottom edges (4% margin).
    let column: Vec<bool> = (0..48).map(|y| img.pixel(32, y) != BACKGROUND).collect();
    let first = column.iter().position(|&c| c).unwrap();
    assert!(first <= 4, "sphere starts at row {first}");
}

#[test]
fn back_faces_look_different_from_front_faces() {
    // A flat grid wound towards +z: from the top we see its front, from the bottom its back.
    let m = shapes::grid(4, 4, |_, _| 0.0);
    let style = MeshStyle {
        up: Some(UpAxis::PosZ),
        ..Default::default()
    };
    let top = render(&m, &style, View::TOP, 32, 32).pixel(16, 16);
    let bottom = render(&m, &style, View::BOTTOM, 32, 32).pixel(16, 16);
    // Front: warm ivory (red above blue); back: slate (blue above red).
    assert!(top[0] > top[2], "front {top:?}");
    assert!(bottom[2] > bottom[0], "back {bottom:?}");
}

#[test]
fn segments_get_colours_and_a_dark_boundary() {
    // Left and right halves of a 10×10 grid as two segments.
    let m = shapes::grid(10, 10, |_, _| 0.0);
    let labels: Vec<u32> = (0..m.face_count())
        .map(|f| u32::from(((f / 2) % 10) >= 5))
        .collect();
    let style = MeshStyle {
        labels: Some(&labels),
        up: Some(UpAxis::PosZ),
        ..Default::default()
    };
    let img = render(&m, &style, View::TOP, 100, 100);
    let (left, right) = (img.pixel(25, 50), img.pixel(75, 50));
    assert_ne!(left, right);
    // The boundary at x = 5 sits at the image centre: darker than both sides. The line is one
    // pixel wide, and here straddles two pixels, so each is only partly dark.
    let lum = |p: [u8; 3]| u32::from(p[0]) + u32::from(p[1]) + u32::from(p[2]);
    let darkest = (45..56).map(|x| lum(img.pixel(x, 50))).min().unwrap();
    assert!(
        darkest * 10 < lum(left).min(lum(right)) * 7,
        "no boundary line"
    );
    // And it is thin: a few pixels from it the colour is back to the segment's.
    assert_eq!(img.pixel(40, 50), left);
    assert_eq!(img.pixel(60, 50), right);
}

#[test]
fn adjacent_segments_never_share_a_colour() {
    // Every face its own segment: the hardest case, the dual graph itself.
    let m = shapes::icosphere(2);
    let t = Topology::new(&m);
    let labels: Vec<u32> = (0..m.face_count() as u32).collect();
    let c = palette::segment_coloring(&t, &labels, 12);
    for (a, b) in t.adjacent_face_pairs() {
        assert_ne!(c[a as usize], c[b as usize], "faces {a} and {b}");
    }
    // With only 2 colours allowed, more are added where needed, never a clash.
    let c = palette::segment_coloring(&t, &labels, 2);
    assert!(
        t.adjacent_face_pairs()
            .all(|(a, b)| c[a as usize] != c[b as usize])
    );
    assert!(c.iter().any(|&x| x >= 2));
}

#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn human_segmentations_colour_properly() {
    let Some(dir) = data_dir("psb") else { return };
    let m = load_mesh(&dir.join("off/1.off")).unwrap().mesh;
    let t = Topology::new(&m);
    for k in 0..3 {
        let labels = read_seg(&dir.join(format!("seg/1/1_{k}.seg")), m.face_count()).unwrap();
        let c = palette::segment_coloring(&t, &labels, 12);
        for (a, b) in t.adjacent_face_pairs() {
            let (la, lb) = (labels[a as usize], labels[b as usize]);
            if la != lb {
                assert_ne!(c[la as usize], c[lb as usize], "segments {la} and {lb}");
            }
        }
    }
}

#[test]
fn highlight_is_blue_and_the_rest_pink() {
    let m = shapes::grid(10, 10, |_, _| 0.0);
    let labels: Vec<u32> = (0..m.face_count())
        .map(|f| ((f / 2) % 10 / 4) as u32)
        .collect();
    let style = MeshStyle {
        labels: Some(&labels),
        highlight: Some(1),
        up: Some(UpAxis::PosZ),
        ..MeshStyle::default()
    };
    let img = render(&m, &style, View::TOP, 100, 100);
    let strong = img.pixel(55, 50); // column 5: segment 1
    let other = img.pixel(15, 50); // column 1: segment 0
    assert!(strong[2] > strong[0] + 60, "highlight {strong:?}");
    assert!(other[0] > other[2] && other[0] > other[1], "pink {other:?}");
    let t = Topology::new(&m);
    let bad = MeshStyle {
        labels: Some(&labels),
        highlight: Some(9),
        up: None,
        ..MeshStyle::default()
    };
    let e = MeshScene::new(&m, &t, &bad).unwrap_err();
    assert!(e.to_string().contains("segment 9"), "{e}");
}

#[test]
fn several_views_side_by_side() {
    let m = shapes::cube();
    let t = Topology::new(&m);
    let scene = MeshScene::new(&m, &t, &MeshStyle::default()).unwrap();
    let s = RenderSettings::default();
    let row = scene.render_views(&[View::TOP, View::ISO], 120, 50, &s);
    assert_eq!((row.width(), row.height()), (120, 50));
    let single = scene.render(View::ISO, 60, 50, &s);
    for y in 0..50 {
        for x in 0..60 {
            assert_eq!(row.pixel(60 + x, y), single.pixel(x, y));
        }
    }
}

/// The upper half of an icosphere: an open cap whose rim is at its bottom.
fn cap(upside_down: bool) -> Mesh {
    let s = shapes::icosphere(2);
    let sign = if upside_down { -1.0 } else { 1.0 };
    let faces: Vec<[u32; 3]> = s
        .faces()
        .iter()
        .copied()
        .filter(|f| f.iter().map(|&v| s.positions()[v as usize].z).sum::<f64>() > 0.0)
        .collect();
    let positions = s
        .positions()
        .iter()
        .map(|p| DVec3::new(p.x, sign * p.y, sign * p.z))
        .collect();
    Mesh::new(positions, faces).unwrap()
}

#[test]
fn default_top_looks_away_from_the_rim() {
    for (flip, want) in [(false, UpAxis::PosZ), (true, UpAxis::NegZ)] {
        let m = cap(flip);
        assert_eq!(default_up(&m, &Topology::new(&m)), want);
        // Either way the top view sees the outside of the cap (front faces, ivory).
        let p = render(&m, &MeshStyle::default(), View::TOP, 32, 32).pixel(16, 16);
        assert!(p[0] > p[2], "flip {flip}: {p:?}");
    }
    assert_eq!(
        default_up(&shapes::cube(), &Topology::new(&shapes::cube())),
        UpAxis::PosZ
    );
}

#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn shared_teeth_get_the_right_up_axis() {
    let Some(dir) = data_dir("teeth") else { return };
    for (file, want) in [
        ("molar-chlorocebus.ply", UpAxis::PosZ),
        ("ex_tooth1.ply", UpAxis::NegZ),
    ] {
        let m = load_mesh(&dir.join(file)).unwrap().mesh;
        assert_eq!(default_up(&m, &Topology::new(&m)), want, "{file}");
    }
}
