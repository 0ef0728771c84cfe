//! Rendering triangle meshes in software: an orthographic camera framed on the mesh, a
//! z-buffer rasterizer, headlight shading with distinct back faces, segment colours with
//! boundary lines, and several views side by side.
//!
//! Build a [`MeshScene`] once per mesh and style, then call [`MeshScene::render`] (one view)
//! or [`MeshScene::render_views`] (a row of views) as often as needed (e.g. per turntable
//! frame).

mod camera;
pub mod legend;
pub mod palette;
mod raster;

use glam::Vec3;

use nimbus_base::pixmap::Image;

pub use camera::{Framing, UpAxis, View, ViewParseError};

use nimbus_mesh::mesh::{
    Mesh, MeshError, Topology, face_areas, face_centroids, face_normals, vertex_normals,
};

/// How faces are coloured.
#[derive(Debug, Clone, Copy, Default)]
pub struct MeshStyle<'a> {
    /// A segment label per face (0..k-1, as [`nimbus_mesh::mesh::read_seg`] returns them): faces are
    /// coloured by segment, adjacent segments always in different colours, with dark lines
    /// along segment boundaries.
    pub labels: Option<&'a [u32]>,
    /// Show this segment in strong blue and the others in shades of pink (the paper's
    /// Figure 4). Needs `labels`.
    pub highlight: Option<u32>,
    /// Override the up axis; by default +z, or −z when the mesh is an open cap whose rim is
    /// above its surface (so "top" shows the side away from the rim).
    pub up: Option<UpAxis>,
    /// Colours per face (linear RGB in 0..1), overriding the segment colours; with `labels`
    /// the segment boundary lines are still drawn (e.g. patch outlines on a measure map).
    pub colors: Option<&'a [[f32; 3]]>,
}

/// Image settings for [`MeshScene::render`].
#[derive(Debug, Clone, Copy)]
pub struct RenderSettings {
    /// Samples per pixel along each axis (1 = no anti-aliasing; 2 is a good default).
    pub supersample: u32,
    /// How the mesh is fitted into the image.
    pub framing: Framing,
    /// Background colour.
    pub background: [u8; 3],
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            supersample: 2,
            framing: Framing::Tight,
            background: [246, 246, 246],
        }
    }
}

/// Colour of an uncoloured mesh's outside: a warm ivory, like enamel.
const IVORY: [f32; 3] = [0.93, 0.88, 0.78];
/// Colour of the inside (back faces) of an uncoloured mesh: slate blue, clearly not enamel.
const SLATE: [f32; 3] = [0.36, 0.44, 0.60];
/// Fraction of free space around the mesh.
const MARGIN: f32 = 0.04;

/// A mesh prepared for rendering: f32 geometry, normals, per-face colours, the up axis.
#[derive(Debug, Clone)]
pub struct MeshScene {
    positions: Vec<Vec3>,
    faces: Vec<[u32; 3]>,
    face_normals: Vec<Vec3>,
    vertex_normals: Vec<Vec3>,
    front: Vec<[f32; 3]>,
    back: Vec<[f32; 3]>,
    segments: Option<Vec<u32>>,
    up: UpAxis,
    center: Vec3,
    radius: f32,
}

impl MeshScene {
    /// Prepares `mesh` (with its `topology`) for rendering in `style`.
    ///
    /// # Errors
    /// [`MeshError::Invalid`] when the labels do not match the face count or the highlighted
    /// segment does not exist.
    pub fn new(mesh: &Mesh, topology: &Topology, style: &MeshStyle<'_>) -> Result<Self, MeshError> {
        let nf = mesh.face_count();
        let (front, back, segments) = match style.labels {
            None => {
                if style.highlight.is_some() {
                    return Err(MeshError::Invalid(
                        "a highlighted segment needs a segmentation (labels)".into(),
                    ));
                }
                (vec![IVORY; nf], vec![SLATE; nf], None)
            }
            Some(labels) => {
                if labels.len() != nf {
                    return Err(MeshError::Invalid(format!(
                        "{} labels for a mesh of {nf} faces",
                        labels.len()
                    )));
                }
                let front = segment_colors(topology, labels, style.highlight)?;
                // The inside keeps a hint of the segment colour, but greyed and darkened.
                let back = front
                    .iter()
                    .map(|c| c.map(|v| 0.25 * v + 0.75 * 0.38))
                    .collect();
                (front, back, Some(labels.to_vec()))
            }
        };
        let (front, back) = match style.colors {
            None => (front, back),
            Some(colors) if colors.len() == nf => {
                let back = colors
                    .iter()
                    .map(|c| c.map(|v| 0.25 * v + 0.75 * 0.38))
                    .collect();
                (colors.to_vec(), back)
            }
            Some(colors) => {
                return Err(MeshError::Invalid(format!(
                    "{} face colours for a mesh of {nf} faces",
                    colors.len()
                )));
            }
        };
        // Centred and scaled to a unit radius in f64 before the f32 rasterizer sees it: a mesh
        // in any unit (1e-20 or 1e20) renders the same.
        let bounds = mesh.bounds();
        let centre = bounds.center();
        let scale = mesh
            .positions()
            .iter()
            .map(|p| (*p - centre).length())
            .fold(0.0f64, f64::max);
        let scale = if scale.is_finite() && scale > 0.0 {
            scale
        } else {
            1.0
        };
        let center = glam::Vec3::ZERO;
        let radius = 1.0f32;
        Ok(MeshScene {
            positions: mesh
                .positions()
                .iter()
                .map(|p| ((*p - centre) / scale).as_vec3())
                .collect(),
            faces: mesh.faces().to_vec(),
            face_normals: face_normals(mesh).iter().map(|n| n.as_vec3()).collect(),
            vertex_normals: vertex_normals(mesh).iter().map(|n| n.as_vec3()).collect(),
            front,
            back,
            segments,
            up: style.up.unwrap_or_else(|| default_up(mesh, topology)),
            center,
            radius,
        })
    }

    /// The up axis the views are relative to.
    pub fn up(&self) -> UpAxis {
        self.up
    }

    /// Renders one view into a `width × height` image.
    pub fn render(&self, view: View, width: u32, height: u32, settings: &RenderSettings) -> Image {
        let [right, up, forward] = view.basis(self.up);
        let (w, h) = (width.max(1) as f32, height.max(1) as f32);
        let avail = 1.0 - 2.0 * MARGIN;
        let (center, scale) = match settings.framing {
            Framing::Sphere => (self.center, avail * w.min(h) / (2.0 * self.radius)),
            Framing::Tight => {
                let (mut lo, mut hi) = (
                    glam::Vec2::splat(f32::INFINITY),
                    glam::Vec2::splat(f32::NEG_INFINITY),
                );
                for &p in &self.positions {
                    let q = glam::Vec2::new(p.dot(right), p.dot(up));
                    lo = lo.min(q);
                    hi = hi.max(q);
                }
                let size = (hi - lo).max(glam::Vec2::splat(1e-6 * self.radius.max(1e-30)));
                let mid = (lo + hi) * 0.5;
                // The world point projecting to the image centre; depth along `forward` is
                // irrelevant to an orthographic camera, so take the box centre's.
                let c = right * mid.x + up * mid.y + forward * self.center.dot(forward);
                (c, avail * (w / size.x).min(h / size.y))
            }
        };
        let surface = raster::Surface {
            positions: &self.positions,
            faces: &self.faces,
            face_normals: &self.face_normals,
            vertex_normals: &self.vertex_normals,
            front: &self.front,
            back: &self.back,
            segments: self.segments.as_deref(),
        };
        // A headlight, nudged up and to the left of the view axis so relief shows even when
        // looking straight at a surface.
        let light = (-forward + up * 0.3 - right * 0.2).normalize();
        let proj = raster::Projection {
            right,
            up,
            forward,
            center,
            scale,
            light,
        };
        let target = raster::Target {
            width: width.max(1) as usize,
            height: height.max(1) as usize,
            supersample: settings.supersample.clamp(1, 8) as usize,
            background: settings.background.map(|c| f32::from(c) / 255.0),
        };
        Image::rgb(
            width.max(1),
            height.max(1),
            raster::render(&surface, &proj, &target),
        )
    }

    /// Renders `views` side by side into one `width × height` image (each view gets an equal
    /// share of the width).
    pub fn render_views(
        &self,
        views: &[View],
        width: u32,
        height: u32,
        settings: &RenderSettings,
    ) -> Image {
        let n = views.len().max(1) as u32;
        let width = width.max(n);
        let mut out = Image::rgb(
            width,
            height.max(1),
            vec![0; (width * height.max(1) * 3) as usize],
        );
        let mut x0 = 0;
        for (i, &view) in views.iter().enumerate() {
            let x1 = width * (i as u32 + 1) / n;
            let tile = self.render(view, x1 - x0, out.height(), settings);
            for y in 0..out.height() {
                let src = (y * tile.width() * 3) as usize;
                let dst = ((y * width + x0) * 3) as usize;
                out.data_mut()[dst..dst + (tile.width() * 3) as usize]
                    .copy_from_slice(&tile.data()[src..src + (tile.width() * 3) as usize]);
            }
            x0 = x1;
        }
        out
    }
}

/// The colour each face gets in a segmentation render, as 8-bit RGB: the colours a coloured
/// PLY export should carry so that it matches the picture.
///
/// # Errors
/// [`MeshError::Invalid`] when the labels do not match the face count or `highlight` names a
/// segment that does not exist.
pub fn face_colors(
    topology: &Topology,
    labels: &[u32],
    highlight: Option<u32>,
) -> Result<Vec<[u8; 3]>, MeshError> {
    if labels.len() != topology.face_count() {
        return Err(MeshError::Invalid(format!(
            "{} labels for a mesh of {} faces",
            labels.len(),
            topology.face_count()
        )));
    }
    let colors = segment_colors(topology, labels, highlight)?;
    Ok(colors
        .iter()
        .map(|c| c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8))
        .collect())
}

/// Per-face colours for a segmentation (see [`MeshStyle`]).
fn segment_colors(
    topology: &Topology,
    labels: &[u32],
    highlight: Option<u32>,
) -> Result<Vec<[f32; 3]>, MeshError> {
    let k = labels.iter().max().map_or(0, |&m| m + 1);
    // Labels index per-segment tables; one past the face count cannot be a dense numbering
    // and would make those tables huge.
    if k as usize > labels.len() {
        return Err(MeshError::Invalid(format!(
            "segment label {} is not below the face count {}: number segments 0..k-1 (read_seg does)",
            k - 1,
            labels.len()
        )));
    }
    if let Some(h) = highlight {
        if h >= k {
            return Err(MeshError::Invalid(format!(
                "segment {h} does not exist: the segmentation has segments 0..{}",
                k.saturating_sub(1)
            )));
        }
    }
    // Fewer shades than colours: shades of one hue must stay far enough apart to tell.
    let available = if highlight.is_some() { 4 } else { 12 };
    let coloring = palette::segment_coloring(topology, labels, available);
    let per_segment: Vec<[f32; 3]> = match highlight {
        None => coloring.iter().map(|&c| palette::qualitative(c)).collect(),
        Some(h) => {
            let shades = coloring.iter().max().map_or(1, |&m| m + 1).max(available);
            coloring
                .iter()
                .enumerate()
                .map(|(s, &c)| {
                    if s as u32 == h {
                        palette::HIGHLIGHT
                    } else {
                        palette::pink_shade(c, shades)
                    }
                })
                .collect()
        }
    };
    Ok(labels.iter().map(|&l| per_segment[l as usize]).collect())
}

/// +z, unless the mesh is open and its rim lies above its surface's centre along z (a cap
/// stored upside down): then −z, so "top" looks at the side away from the rim.
pub fn default_up(mesh: &Mesh, topology: &Topology) -> UpAxis {
    let rim: Vec<u32> = topology
        .boundary_loops()
        .iter()
        .flatten()
        .copied()
        .collect();
    if rim.is_empty() {
        return UpAxis::PosZ;
    }
    let rim_z = rim
        .iter()
        .map(|&v| mesh.positions()[v as usize].z)
        .sum::<f64>()
        / rim.len() as f64;
    let areas = face_areas(mesh);
    let total: f64 = areas.iter().sum();
    let surface_z = if total > 0.0 {
        face_centroids(mesh)
            .iter()
            .zip(&areas)
            .map(|(c, a)| c.z * a)
            .sum::<f64>()
            / total
    } else {
        mesh.bounds().center().z
    };
    if rim_z > surface_z {
        UpAxis::NegZ
    } else {
        UpAxis::PosZ
    }
}
