//! `nimbus analyse IMAGE... | --scene SCENE [--frame F]`: the statistics real clouds are known
//! by (docs/clouds.md): the spectral slope of the brightness field, the outline's dimension,
//! the fill of the bounding box and the mirror score, per picture.

use std::path::PathBuf;

use clap::Args;
use nimbus::render::analyse::{
    Field2, Fit, box_counts, fill, mirror, outline_dimension, spectral_slope, spectrum,
};

/// Arguments of `nimbus analyse`.
#[derive(Debug, Args)]
pub(crate) struct AnalyseArgs {
    /// Pictures (PNG): each one's alpha, or its luminance's distance from the median (the sky).
    #[arg(required_unless_present = "scene")]
    images: Vec<PathBuf>,
    /// Analyse a scene's frame instead: rendered transparent, its opacity is the field.
    #[arg(long, conflicts_with = "images")]
    scene: Option<PathBuf>,
    /// The scene's frame (default: the last).
    #[arg(long, requires = "scene")]
    frame: Option<usize>,
    /// Print one JSON array with an object per picture.
    #[arg(long)]
    json: bool,
    /// Also draw the picture's log-log spectrum (with its fit and the -5/3 line) and its
    /// outline's box counts (with the 1.35 line) to OUT.png (one picture only).
    #[arg(long, value_name = "OUT.png")]
    plot: Option<PathBuf>,
}

/// One picture's statistics.
struct Stats {
    image: String,
    spectrum: Fit,
    outline: Fit,
    fill: f64,
    mirror: f64,
}

fn stats(image: String, field: &Field2) -> Stats {
    Stats {
        image,
        spectrum: spectral_slope(field),
        outline: outline_dimension(field),
        fill: fill(field),
        mirror: mirror(field),
    }
}

/// A scene's frame rendered with transparent output, as a field of its opacity.
fn scene_field(path: &std::path::Path, frame: Option<usize>) -> anyhow::Result<(String, Field2)> {
    use nimbus::pipeline::{Overrides, Silent, frame_settings, render_scene_frame};
    let scene = nimbus::scene::load_scene(path).map_err(nimbus::Error::from)?;
    let i = frame.unwrap_or_else(|| scene.frame_count().saturating_sub(1));
    nimbus::pipeline::FrameSelection::single(i).indices(scene.frame_count())?;
    let mut settings = frame_settings(&scene, &Overrides::default())?;
    settings.transparent = true;
    settings.layout = nimbus::style::Layout::Cloud;
    let (image, _) = render_scene_frame(&scene, &settings, i, &Silent)?;
    let samples = image.png().ok_or_else(|| {
        nimbus::Error::Base(nimbus::Failure::Internal(
            "a transparent render has no alpha".into(),
        ))
    })?;
    let (w, h, c) = (
        image.width() as usize,
        image.height() as usize,
        samples.channels,
    );
    let shift = if samples.bits == 16 { 8 } else { 0 };
    let bytes: Vec<u8> = samples.data.iter().map(|&v| (v >> shift) as u8).collect();
    let name = format!("{} (frame {i})", path.display());
    Ok((name, Field2::of_image(w, h, c, &bytes)))
}

/// The picture's two charts: its spectrum and its outline's box counts.
fn plot(field: &Field2, s: &Stats, out: &std::path::Path) -> anyhow::Result<()> {
    use nimbus::render::chart::{LogLog, loglog_chart};
    let e = spectrum(field);
    let spectrum: Vec<(f64, f64)> = (1..e.len()).map(|k| (k as f64, e[k])).collect();
    let boxes = box_counts(field);
    let image = loglog_chart(&[
        LogLog {
            title: "SPECTRUM E(K)",
            points: &spectrum,
            fit: (s.spectrum.slope, s.spectrum.range),
            reference: (-5.0 / 3.0, "REAL -5/3"),
        },
        LogLog {
            title: "OUTLINE BOXES N(SIZE)",
            points: &boxes,
            fit: (-s.outline.slope, s.outline.range),
            reference: (-1.35, "REAL -1.35"),
        },
    ]);
    nimbus::output::write_png(out, &image, nimbus::output::PngCompression::Small)?;
    Ok(())
}

pub(crate) fn run(args: &AnalyseArgs) -> anyhow::Result<()> {
    let count = args.images.len() + usize::from(args.scene.is_some());
    if args.plot.is_some() && count != 1 {
        anyhow::bail!(nimbus::Error::Base(nimbus::Failure::Usage(format!(
            "--plot draws one picture's charts, and {count} were given; give one IMAGE (or --scene)"
        ))));
    }
    let mut fields = Vec::new();
    if let Some(scene) = &args.scene {
        fields.push(scene_field(scene, args.frame)?);
    }
    for path in &args.images {
        let (w, h, c, data) = nimbus::output::read_picture(path).map_err(nimbus::Error::from)?;
        let field = Field2::of_image(w as usize, h as usize, c, &data);
        fields.push((path.display().to_string(), field));
    }
    let all: Vec<Stats> = fields.iter().map(|(n, f)| stats(n.clone(), f)).collect();
    if let (Some(out), Some((_, field))) = (&args.plot, fields.first()) {
        plot(field, &all[0], out)?;
    }
    if args.json {
        let rows: Vec<serde_json::Value> = all
            .iter()
            .map(|s| {
                serde_json::json!({
                    "image": s.image,
                    "spectral_slope": s.spectrum.slope,
                    "fit": { "range": s.spectrum.range, "r2": s.spectrum.r2 },
                    "outline_dimension": s.outline.slope,
                    "outline_fit": { "boxes": s.outline.range, "r2": s.outline.r2 },
                    "fill": s.fill,
                    "mirror": s.mirror,
                })
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    for s in &all {
        println!("{}", s.image);
        println!(
            "  spectral slope     {:.2}  (k {:.0}..{:.0} cycles per image, R² {:.3}; real clouds −5/3)",
            s.spectrum.slope, s.spectrum.range[0], s.spectrum.range[1], s.spectrum.r2
        );
        println!(
            "  outline dimension  {:.2}  (boxes {:.0}..{:.0} px, R² {:.3}; real clouds ≈ 1.35)",
            s.outline.slope, s.outline.range[0], s.outline.range[1], s.outline.r2
        );
        println!("  fill               {:.2}  (of the bounding box)", s.fill);
        println!(
            "  mirror             {:.2}  (1: exactly symmetric)",
            s.mirror
        );
    }
    Ok(())
}
