//! The software rasterizer: a z-buffer of face ids at the supersampled resolution, then a
//! resolve pass that shades each sample (Lambert plus ambient, headlight, smooth normals),
//! draws segment boundaries where neighbouring samples belong to different segments, and
//! averages samples down to pixels.
//!
//! Storing face ids rather than colours (deferred shading) is what makes the boundary lines
//! cheap: they are a comparison of neighbouring samples, independent of triangle sizes.

use glam::{Vec2, Vec3};
use rayon::prelude::*;

/// No face covers this sample.
const EMPTY: u32 = u32::MAX;
/// Rows of samples per parallel band.
const BAND: usize = 16;

/// Everything the rasterizer needs about the mesh, prepared once per scene.
pub(super) struct Surface<'a> {
    pub(crate) positions: &'a [Vec3],
    pub(crate) faces: &'a [[u32; 3]],
    pub(crate) face_normals: &'a [Vec3],
    pub(crate) vertex_normals: &'a [Vec3],
    /// Front-face colour of each face.
    pub(crate) front: &'a [[f32; 3]],
    /// Back-face colour of each face.
    pub(crate) back: &'a [[f32; 3]],
    /// Segment of each face, when boundaries are drawn.
    pub(crate) segments: Option<&'a [u32]>,
}

/// A camera ready to project: basis, world point at the image centre, samples per unit.
pub(super) struct Projection {
    pub(crate) right: Vec3,
    pub(crate) up: Vec3,
    pub(crate) forward: Vec3,
    pub(crate) center: Vec3,
    pub(crate) scale: f32,
    /// Unit vector towards the light (near the eye direction: a headlight).
    pub(crate) light: Vec3,
}

/// Rendering parameters of one image.
pub(super) struct Target {
    pub(crate) width: usize,
    pub(crate) height: usize,
    pub(crate) supersample: usize,
    pub(crate) background: [f32; 3],
}

const AMBIENT: f32 = 0.22;
const DIFFUSE: f32 = 0.78;
/// How dark segment boundary lines are (a factor on the shaded colour).
const LINE: f32 = 0.15;

/// Renders `surface` through `proj` into an RGB8 buffer of `target.width × target.height`.
pub(super) fn render(surface: &Surface<'_>, proj: &Projection, target: &Target) -> Vec<u8> {
    let ss = target.supersample.max(1);
    let (ws, hs) = (target.width * ss, target.height * ss);
    // Sample coordinates: x right, y down, sample centres at +0.5.
    let half = Vec2::new(ws as f32, hs as f32) * 0.5;
    let scale = proj.scale * ss as f32;
    let screen: Vec<Vec3> = surface
        .positions
        .iter()
        .map(|&p| {
            let d = p - proj.center;
            Vec3::new(
                half.x + d.dot(proj.right) * scale,
                half.y - d.dot(proj.up) * scale,
                d.dot(proj.forward),
            )
        })
        .collect();
    let (depth, ids) = rasterize(&screen, surface.faces, ws, hs);
    drop(depth);
    // Segment of each sample, so boundary tests read one buffer in order instead of
    // chasing face ids into the label table.
    let seg_buf: Option<Vec<u32>> = surface.segments.map(|seg| {
        ids.par_iter()
            .map(|&f| if f == EMPTY { EMPTY } else { seg[f as usize] })
            .collect()
    });
    let resolver = Resolver {
        surface,
        screen: &screen,
        ids: &ids,
        segs: seg_buf.as_deref(),
        ws,
        hs,
        eye: -proj.forward,
        light: proj.light,
        radius: (ss / 2).max(1),
        background: target.background,
    };
    let mut out = vec![0u8; target.width * target.height * 3];
    out.par_chunks_mut(target.width * 3)
        .enumerate()
        .for_each(|(py, row)| {
            for px in 0..target.width {
                let c = resolver.pixel(px, py, ss);
                for k in 0..3 {
                    row[px * 3 + k] = (c[k].clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
                }
            }
        });
    out
}

/// Fills the z-buffer in horizontal bands, in parallel: each face is first filed under the
/// bands its screen rows touch.
fn rasterize(screen: &[Vec3], faces: &[[u32; 3]], ws: usize, hs: usize) -> (Vec<f32>, Vec<u32>) {
    let bands = hs.div_ceil(BAND);
    let mut bins: Vec<Vec<u32>> = vec![Vec::new(); bands];
    for (f, face) in faces.iter().enumerate() {
        let [a, b, c] = face.map(|v| screen[v as usize]);
        let ymin = a.y.min(b.y).min(c.y);
        let ymax = a.y.max(b.y).max(c.y);
        let xmin = a.x.min(b.x).min(c.x);
        let xmax = a.x.max(b.x).max(c.x);
        if ymax < 0.0 || xmax < 0.0 || ymin > hs as f32 || xmin > ws as f32 {
            continue;
        }
        let b0 = (ymin.max(0.0) as usize / BAND).min(bands - 1);
        let b1 = (ymax.max(0.0) as usize / BAND).min(bands - 1);
        for bin in &mut bins[b0..=b1] {
            bin.push(f as u32);
        }
    }
    let mut depth = vec![f32::INFINITY; ws * hs];
    let mut ids = vec![EMPTY; ws * hs];
    depth
        .par_chunks_mut(BAND * ws)
        .zip(ids.par_chunks_mut(BAND * ws))
        .zip(bins.par_iter())
        .enumerate()
        .for_each(|(band, ((depth, ids), bin))| {
            let y0 = band * BAND;
            let rows = depth.len() / ws;
            for &f in bin {
                let [a, b, c] = faces[f as usize].map(|v| screen[v as usize]);
                raster_triangle(a, b, c, f, y0, rows, ws, depth, ids);
            }
        });
    (depth, ids)
}

/// Twice the signed area of (a, b, p).
fn edge(a: Vec3, b: Vec3, px: f32, py: f32) -> f32 {
    (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x)
}

/// Scan-converts one triangle into the band of `rows` rows starting at row `y0`. Both
/// windings are drawn (back faces must show), with barycentric coordinates normalised by the
/// signed area so "inside" is the same test for either.
#[allow(clippy::too_many_arguments)]
fn raster_triangle(
    a: Vec3,
    b: Vec3,
    c: Vec3,
    f: u32,
    y0: usize,
    rows: usize,
    ws: usize,
    depth: &mut [f32],
    ids: &mut [u32],
) {
    let area = edge(a, b, c.x, c.y);
    if area.abs() < 1e-9 {
        return;
    }
    let inv = 1.0 / area;
    let x_lo = (a.x.min(b.x).min(c.x) - 0.5).ceil().max(0.0) as usize;
    let x_hi = ((a.x.max(b.x).max(c.x) - 0.5).floor()).min(ws as f32 - 1.0);
    let y_lo = ((a.y.min(b.y).min(c.y) - 0.5).ceil().max(y0 as f32)) as usize;
    let y_hi = ((a.y.max(b.y).max(c.y) - 0.5).floor()).min((y0 + rows) as f32 - 1.0);
    if x_hi < 0.0 || y_hi < 0.0 {
        return;
    }
    let (x_hi, y_hi) = (x_hi as usize, y_hi as usize);
    if x_hi < x_lo || y_hi < y_lo {
        return;
    }
    // Barycentric weights change linearly: step them along each row.
    let d0 = Vec2::new(-(c.y - b.y), c.x - b.x) * inv;
    let d1 = Vec2::new(-(a.y - c.y), a.x - c.x) * inv;
    const TOLERANCE: f32 = -1e-5;
    for y in y_lo..=y_hi {
        let py = y as f32 + 0.5;
        let px = x_lo as f32 + 0.5;
        let w0_lo = edge(b, c, px, py) * inv;
        let w1_lo = edge(c, a, px, py) * inv;
        // Only the pixels of the row inside the triangle (give or take a pixel): a sliver's
        // bounding box can be the whole image, and a fan of slivers would cost faces x pixels.
        let Some((xs, xe)) = row_span(
            [
                (w0_lo, d0.x),
                (w1_lo, d1.x),
                (1.0 - w0_lo - w1_lo, -d0.x - d1.x),
            ],
            TOLERANCE,
            x_hi - x_lo,
        ) else {
            continue;
        };
        let steps = xs as f32;
        let mut w0 = w0_lo + d0.x * steps;
        let mut w1 = w1_lo + d1.x * steps;
        let row = (y - y0) * ws;
        for x in x_lo + xs..=x_lo + xe {
            let w2 = 1.0 - w0 - w1;
            if w0 >= TOLERANCE && w1 >= TOLERANCE && w2 >= TOLERANCE {
                let z = w0 * a.z + w1 * b.z + w2 * c.z;
                let i = row + x;
                if z < depth[i] {
                    depth[i] = z;
                    ids[i] = f;
                }
            }
            w0 += d0.x;
            w1 += d1.x;
        }
    }
}

/// The offsets `0..=last` along a row where every weight `w + d * offset` may be at least
/// `tolerance`, widened by a pixel on each side for rounding; `None` when there are none.
fn row_span(weights: [(f32, f32); 3], tolerance: f32, last: usize) -> Option<(usize, usize)> {
    let (mut lo, mut hi) = (0.0f32, last as f32);
    for (w, d) in weights {
        if d.abs() < 1e-12 {
            if w < tolerance - 1e-4 {
                return None;
            }
            continue;
        }
        let cross = (tolerance - w) / d;
        if d > 0.0 {
            lo = lo.max(cross.floor() - 1.0);
        } else {
            hi = hi.min(cross.ceil() + 1.0);
        }
    }
    if !(lo.is_finite() && hi.is_finite()) || lo > hi {
        return None;
    }
    Some((lo.max(0.0) as usize, (hi.min(last as f32)) as usize))
}

/// Shades samples and averages them into pixels.
struct Resolver<'a> {
    surface: &'a Surface<'a>,
    screen: &'a [Vec3],
    ids: &'a [u32],
    /// Segment per sample, when boundaries are drawn.
    segs: Option<&'a [u32]>,
    ws: usize,
    hs: usize,
    eye: Vec3,
    light: Vec3,
    /// Distance (in samples) at which a different segment makes a boundary sample.
    radius: usize,
    background: [f32; 3],
}

impl Resolver<'_> {
    /// The average colour of pixel (px, py)'s `ss × ss` samples. When one face covers them
    /// all (the usual case inside a triangle) it is shaded once, at the pixel centre.
    fn pixel(&self, px: usize, py: usize, ss: usize) -> [f32; 3] {
        let (x0, y0) = (px * ss, py * ss);
        let first = self.ids[y0 * self.ws + x0];
        let uniform = (y0..y0 + ss).all(|y| {
            self.ids[y * self.ws + x0..y * self.ws + x0 + ss]
                .iter()
                .all(|&f| f == first)
        });
        let mut acc = [0.0f32; 3];
        let shared = (uniform && first != EMPTY).then(|| {
            let centre = ((x0 as f32) + ss as f32 * 0.5, (y0 as f32) + ss as f32 * 0.5);
            self.surface_color(first as usize, centre)
        });
        for sy in y0..y0 + ss {
            for sx in x0..x0 + ss {
                let f = self.ids[sy * self.ws + sx];
                let mut c = if f == EMPTY {
                    self.background
                } else if let Some(c) = shared {
                    c
                } else {
                    self.surface_color(f as usize, (sx as f32 + 0.5, sy as f32 + 0.5))
                };
                if f != EMPTY && self.on_boundary(sx, sy) {
                    c = c.map(|v| v * LINE);
                }
                for k in 0..3 {
                    acc[k] += c[k];
                }
            }
        }
        let n = (ss * ss) as f32;
        acc.map(|v| v / n)
    }

    /// Whether a sample lies next to a sample of another segment.
    fn on_boundary(&self, sx: usize, sy: usize) -> bool {
        let Some(segs) = self.segs else { return false };
        let (ws, hs, r) = (self.ws, self.hs, self.radius);
        let mine = segs[sy * ws + sx];
        let differs = |x: usize, y: usize| {
            let g = segs[y * ws + x];
            g != EMPTY && g != mine
        };
        (sx >= r && differs(sx - r, sy))
            || (sx + r < ws && differs(sx + r, sy))
            || (sy >= r && differs(sx, sy - r))
            || (sy + r < hs && differs(sx, sy + r))
    }

    /// The shaded colour of face `fi` at sample position `(px, py)`.
    fn surface_color(&self, fi: usize, (px, py): (f32, f32)) -> [f32; 3] {
        let s = self.surface;
        let face_n = s.face_normals[fi];
        let front = face_n.dot(self.eye) >= 0.0;
        // Smooth normal from the corners' normals at this point's barycentric position.
        let [ia, ib, ic] = s.faces[fi];
        let [a, b, c] = [ia, ib, ic].map(|v| self.screen[v as usize]);
        let area = edge(a, b, c.x, c.y);
        let mut n = face_n;
        if area.abs() > 1e-9 {
            let w0 = edge(b, c, px, py) / area;
            let w1 = edge(c, a, px, py) / area;
            let w2 = 1.0 - w0 - w1;
            let vn = s.vertex_normals[ia as usize] * w0
                + s.vertex_normals[ib as usize] * w1
                + s.vertex_normals[ic as usize] * w2;
            // Where corner normals disagree with the face (creases, bad winding), stay flat.
            if vn.dot(face_n) > 0.2 {
                n = vn.normalize_or_zero();
            }
        }
        if !front {
            n = -n;
        }
        let light = AMBIENT + DIFFUSE * n.dot(self.light).max(0.0);
        let base = if front { s.front[fi] } else { s.back[fi] };
        base.map(|c| c * light)
    }
}
