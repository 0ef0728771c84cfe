//! `nimbus measure MESH --map dne|opc|slope|arc -o OUT.png|OUT.ply`: one measure's per-face
//! values as colours, rendered from two views with a legend, or written as a coloured PLY.

use std::path::Path;

use crate::measure::{self, MeasureError, Params, Surface};
use crate::mesh::{PlyWriteOptions, Topology, load_mesh, write_ply};
use crate::output::{PngCompression, write_png};
use crate::render::mesh::legend::{LegendItem, sample, with_legend};
use crate::render::mesh::{MeshScene, MeshStyle, RenderSettings, View, palette};
use crate::{Error, Result};

/// Which per-face values a map shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapKind {
    /// DNE energy density on a log scale, convex and concave in two ramps.
    Dne,
    /// OPC bins in 8 colours with patch outlines.
    Opc,
    /// Slope in degrees.
    Slope,
    /// ARC, negative to positive.
    Arc,
}

/// Faces that carry no value (discarded or outliers).
const NEUTRAL: [f32; 3] = [0.72, 0.72, 0.72];
const CONVEX: [[f32; 3]; 3] = [[1.0, 0.93, 0.6], [0.97, 0.55, 0.2], [0.6, 0.05, 0.05]];
const CONCAVE: [[f32; 3]; 3] = [[0.8, 0.95, 1.0], [0.3, 0.6, 0.9], [0.05, 0.12, 0.5]];
const SLOPE: [[f32; 3]; 5] = [
    [0.27, 0.0, 0.33],
    [0.23, 0.32, 0.55],
    [0.13, 0.57, 0.55],
    [0.37, 0.79, 0.38],
    [0.99, 0.91, 0.14],
];
const DIVERGING: [[f32; 3]; 5] = [
    [0.13, 0.25, 0.65],
    [0.55, 0.7, 0.9],
    [0.95, 0.95, 0.95],
    [0.95, 0.6, 0.5],
    [0.7, 0.1, 0.1],
];

/// Per-face colours and the legend of one map.
struct Map {
    colors: Vec<[f32; 3]>,
    outlines: Option<Vec<u32>>,
    title: String,
    legend: Vec<LegendItem>,
}

/// Writes the map of `kind` for the mesh at `mesh_path` to `out` (.png or .ply).
///
/// # Errors
/// The mesh cannot be read, the measure fails on it, or the output cannot be written;
/// [`crate::Failure::Usage`] for an output that is neither .png nor .ply.
pub fn write_map(mesh_path: &Path, kind: MapKind, out: &Path, params: &Params) -> Result<()> {
    let ext = out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("png" | "ply")) {
        return Err(Error::Base(crate::Failure::Usage(format!(
            "{}: a map is written as .png or .ply",
            out.display()
        ))));
    }
    let file = load_mesh(mesh_path)?;
    let failed = |source| Error::Measure {
        mesh: mesh_path.to_path_buf(),
        source,
    };
    let mesh = measure::clean(&file.mesh).map_err(failed)?.mesh;
    let topology = Topology::new(&mesh);
    let surface = Surface::new(&mesh, &topology, params.fixes.size);
    let map = build(&surface, kind, params).map_err(failed)?;
    if ext.as_deref() == Some("ply") {
        let rgb: Vec<[u8; 3]> = map
            .colors
            .iter()
            .map(|c| c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8))
            .collect();
        // Each face gets its own vertices carrying its colour: Blender reads only vertex
        // colours, MeshLab reads both.
        let opts = PlyWriteOptions {
            face_colors: Some(&rgb),
            unwelded: true,
            ..Default::default()
        };
        return Ok(write_ply(out, &mesh, &opts)?);
    }
    let style = MeshStyle {
        labels: map.outlines.as_deref(),
        colors: Some(&map.colors),
        ..MeshStyle::default()
    };
    let scene = MeshScene::new(&mesh, &topology, &style)?;
    let views = scene.render_views(
        &[View::TOP, View::ISO],
        1200,
        600,
        &RenderSettings::default(),
    );
    let img = with_legend(&views, &map.title, &map.legend);
    Ok(write_png(out, &img, PngCompression::Small)?)
}

fn build(surface: &Surface<'_>, kind: MapKind, params: &Params) -> Result<Map, MeasureError> {
    match kind {
        MapKind::Dne => dne_map(surface, params),
        MapKind::Opc => opc_map(surface, params),
        MapKind::Slope => {
            let s = measure::slope::slope(surface, params.fixes.slope)?;
            Ok(Map {
                colors: s
                    .angle
                    .iter()
                    .map(|&a| sample(&SLOPE, (a / 90.0) as f32))
                    .collect(),
                outlines: None,
                title: format!("slope, mean {:.2} deg", s.summary.mean),
                legend: vec![LegendItem::Ramp(
                    SLOPE.to_vec(),
                    "0".into(),
                    ">=90 deg".into(),
                )],
            })
        }
        MapKind::Arc => {
            let a = measure::arc::arc(surface, params.boundary, params.arc_range);
            let top = percentile_abs(&a.value, 0.99).max(f64::MIN_POSITIVE);
            let colors = a
                .value
                .iter()
                .map(|&c| {
                    if c == 0.0 {
                        NEUTRAL
                    } else {
                        sample(&DIVERGING, (0.5 + 0.5 * c / top) as f32)
                    }
                })
                .collect();
            Ok(Map {
                colors,
                outlines: None,
                title: format!("arc, mean {:.4}", a.summary.mean),
                legend: vec![
                    LegendItem::Ramp(
                        DIVERGING.to_vec(),
                        format!("{:.3}", -top),
                        format!("{top:.3}"),
                    ),
                    LegendItem::Swatch(NEUTRAL, "zeroed".into()),
                ],
            })
        }
    }
}

/// DNE density on a log scale between the 1st and 99th percentile of the non-zero faces.
fn dne_map(surface: &Surface<'_>, params: &Params) -> Result<Map, MeasureError> {
    let d = measure::dne::dne(surface, &params.dne())?;
    let mut logs: Vec<f64> = d
        .density
        .iter()
        .filter(|&&e| e > 0.0)
        .map(|e| e.log10())
        .collect();
    logs.sort_by(f64::total_cmp);
    let (lo, hi) = if logs.is_empty() {
        (0.0, 1.0)
    } else {
        let at = |p: f64| logs[((logs.len() - 1) as f64 * p).round() as usize];
        (at(0.01), at(0.99).max(at(0.01) + 1e-9))
    };
    let colors = d
        .density
        .iter()
        .zip(&d.convex)
        .map(|(&e, &convex)| {
            if e <= 0.0 {
                return NEUTRAL;
            }
            let t = ((e.log10() - lo) / (hi - lo)) as f32;
            sample(if convex { &CONVEX } else { &CONCAVE }, t)
        })
        .collect();
    let (a, b) = (
        format!("{:.3}", 10f64.powf(lo)),
        format!("{:.3}", 10f64.powf(hi)),
    );
    Ok(Map {
        colors,
        outlines: None,
        title: format!("dne {:.4} (log density)", d.summary.total),
        legend: vec![
            LegendItem::Ramp(CONVEX.to_vec(), format!("convex {a}"), b.clone()),
            LegendItem::Ramp(CONCAVE.to_vec(), format!("concave {a}"), b),
            LegendItem::Swatch(NEUTRAL, "zeroed".into()),
        ],
    })
}

/// OPC bins in 8 colours, uncounted patches faded, patch outlines drawn.
fn opc_map(surface: &Surface<'_>, params: &Params) -> Result<Map, MeasureError> {
    let o = measure::opc::opc(surface, params.rotation, &params.patches)?;
    let bin_color = |b: u8| palette::qualitative(u32::from(b));
    let colors = o
        .bin
        .iter()
        .zip(&o.patch)
        .map(|(&b, &p)| {
            let c = bin_color(b);
            if o.counted[p as usize] {
                c
            } else {
                c.map(|v| 0.35 * v + 0.65 * 0.85)
            }
        })
        .collect();
    let mut legend: Vec<LegendItem> = (0..8u8)
        .map(|b| {
            let from = -180 + 45 * i32::from(b);
            LegendItem::Swatch(
                bin_color(b),
                format!("{from}..{} ({})", from + 45, o.summary.per_bin[b as usize]),
            )
        })
        .collect();
    legend.push(LegendItem::Swatch([0.85; 3], "not counted".into()));
    Ok(Map {
        colors,
        outlines: Some(o.patch.clone()),
        title: format!("opc {}", o.summary.patches),
        legend,
    })
}

fn percentile_abs(values: &[f64], p: f64) -> f64 {
    let mut a: Vec<f64> = values
        .iter()
        .map(|v| v.abs())
        .filter(|v| *v > 0.0)
        .collect();
    if a.is_empty() {
        return 0.0;
    }
    a.sort_by(f64::total_cmp);
    a[((a.len() - 1) as f64 * p).round() as usize]
}
