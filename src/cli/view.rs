//! `nimbus view MESH -o OUT [--labels SEG] [--views top,iso] [--size WxH] [--turntable N]
//! [--highlight S] [--up AXIS]`: a picture of a mesh, plain or coloured by a segmentation, or
//! (with a `.ply` output) the mesh itself with the picture's per-face colours.

use std::path::PathBuf;

use clap::Args;

use super::common::choice;
use super::verbosity::status;
use nimbus::mesh::{PlyWriteOptions, Topology, load_mesh, read_seg, write_ply};
use nimbus::output::{PngCompression, write_png};
use nimbus::pipeline::write_turntable;
use nimbus::render::mesh::{MeshScene, MeshStyle, RenderSettings, UpAxis, View, face_colors};
use nimbus::style::Rgb;

/// Arguments of `nimbus view`.
#[derive(Debug, Args)]
pub(crate) struct ViewArgs {
    /// The mesh file (.ply, .obj, .stl, .off).
    mesh: PathBuf,
    /// Output: .png; .gif with --turntable; or .ply, the mesh with the segment colours
    /// (face colours for MeshLab, or vertex colours with --unwelded for Blender).
    #[arg(short, long)]
    output: PathBuf,
    /// A segmentation to colour by (.seg: one label per face per line).
    #[arg(long)]
    labels: Option<PathBuf>,
    /// Comma-separated views side by side (at most 64): top, bottom, front, back, left, right,
    /// iso, or AZIMUTH:ELEVATION in degrees. `front` looks from -y (z up) whichever way the
    /// model faces: a model facing +y shows its back there.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "top",
        allow_hyphen_values = true
    )]
    views: Vec<View>,
    /// Size of the whole image, WIDTHxHEIGHT, each side at most 8192; views share the width.
    /// By default each view is 800x800, smaller when more than ten views would pass 8192.
    #[arg(long, value_parser = parse_view_size)]
    size: Option<(u32, u32)>,
    /// Write a GIF of N frames orbiting the mesh (at the first view's elevation).
    #[arg(long, value_name = "N")]
    turntable: Option<u32>,
    /// Seconds for one turn of the turntable (the GIF's speed).
    #[arg(long, value_name = "S", default_value_t = 4.0, requires = "turntable")]
    turn_seconds: f64,
    /// Background colour: #rrggbb, #rgb or a CSS name (default a light grey, #f6f6f6).
    #[arg(long, value_parser = parse_colour)]
    background: Option<Rgb>,
    /// Show segment S strongly and the others in shades of one hue.
    #[arg(long, value_name = "S")]
    highlight: Option<u32>,
    /// The up axis (x, y, z, -x, -y, -z); by default z, flipped for caps stored upside down.
    #[arg(long, allow_hyphen_values = true, value_parser = choice::<UpAxis>(UP_AXES))]
    up: Option<UpAxis>,
    /// With a .ply output: give each face its own vertices and store colours per vertex.
    #[arg(long)]
    unwelded: bool,
    /// Samples per pixel along each axis, 1..=8.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=8))]
    supersample: u32,
}

/// The names `--up` takes.
const UP_AXES: &[&str] = &["x", "y", "z", "-x", "-y", "-z"];

/// The largest side of a mesh picture.
const MAX_VIEW_SIDE: u32 = 8192;

/// The most views one picture shows side by side.
const MAX_VIEWS: usize = 64;

/// Parses `WIDTHxHEIGHT` for a mesh picture.
fn parse_view_size(s: &str) -> Result<(u32, u32), String> {
    super::common::parse_size(s, MAX_VIEW_SIDE)
}

/// Parses a colour flag.
fn parse_colour(s: &str) -> Result<Rgb, String> {
    Rgb::parse(s).ok_or_else(|| {
        let names = nimbus::style::CSS_COLOURS.iter().map(|(n, _)| *n);
        let hint = nimbus::names::suggest(s, names).map_or(String::new(), |h| format!("; {h}"));
        format!("expected #rrggbb, #rgb or a CSS colour name such as `white`, got `{s}`{hint}")
    })
}

/// Renders the picture or animation.
pub(crate) fn run(args: &ViewArgs) -> anyhow::Result<()> {
    let usage = |m: String| nimbus::Error::Base(nimbus::Failure::Usage(m));
    let ext = args
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match (ext.as_deref(), args.turntable) {
        (Some("png"), None) | (Some("gif"), Some(_)) | (Some("ply"), None) => {}
        (Some("gif"), None) => return Err(usage("a .gif output needs --turntable N".into()).into()),
        (_, Some(_)) => {
            return Err(usage("--turntable writes a .gif; name the output *.gif".into()).into());
        }
        _ => {
            return Err(usage(format!(
                "{}: the output must be a .png",
                args.output.display()
            ))
            .into());
        }
    }
    if args.views.len() > MAX_VIEWS {
        return Err(usage(format!(
            "--views takes at most {MAX_VIEWS} views side by side, got {}",
            args.views.len()
        ))
        .into());
    }
    if args.highlight.is_some() && args.labels.is_none() {
        return Err(usage("--highlight needs a segmentation (--labels)".into()).into());
    }
    let file = load_mesh(&args.mesh).map_err(nimbus::Error::from)?;
    let topology = Topology::new(&file.mesh);
    let labels = match &args.labels {
        Some(p) => Some(read_seg(p, file.mesh.face_count()).map_err(nimbus::Error::from)?),
        None => None,
    };
    if ext.as_deref() == Some("ply") {
        let colors = match &labels {
            Some(l) => {
                Some(face_colors(&topology, l, args.highlight).map_err(nimbus::Error::from)?)
            }
            None => None,
        };
        let opts = PlyWriteOptions {
            face_colors: colors.as_deref(),
            unwelded: args.unwelded,
            ..Default::default()
        };
        write_ply(&args.output, &file.mesh, &opts)?;
        status!("wrote {}", args.output.display());
        return Ok(());
    }
    let style = MeshStyle {
        labels: labels.as_deref(),
        highlight: args.highlight,
        up: args.up,
        ..MeshStyle::default()
    };
    let scene = MeshScene::new(&file.mesh, &topology, &style).map_err(nimbus::Error::from)?;
    let tiles = if args.turntable.is_some() {
        1
    } else {
        args.views.len().max(1) as u32
    };
    // Square views of 800 pixels, narrower when they would pass the largest side together.
    let side = 800.min(MAX_VIEW_SIDE / tiles);
    let (w, h) = args.size.unwrap_or((side * tiles, side));
    let defaults = RenderSettings::default();
    let settings = RenderSettings {
        supersample: args.supersample,
        background: args.background.map_or(defaults.background, |c| c.0),
        ..defaults
    };
    match args.turntable {
        None => {
            let img = scene.render_views(&args.views, w, h, &settings);
            write_png(&args.output, &img, PngCompression::Small)?;
        }
        Some(n) => {
            let start = args.views.first().copied().unwrap_or(View::ISO);
            let turn = (n, args.turn_seconds);
            write_turntable(&args.output, &scene, start, turn, (w, h), &settings)?;
        }
    }
    status!("wrote {} (up {})", args.output.display(), scene.up());
    Ok(())
}
