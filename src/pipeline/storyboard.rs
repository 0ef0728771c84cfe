//! Storyboards: frames spread over an animation, stacked as rows of side-by-side panels (the
//! layout of the paper's Figures 1 and 2).

use super::{Reporter, render_scene_frame};
use crate::pixmap::{Image, Indexed};
use crate::render::FrameSettings;
use crate::scene::Scene;
use crate::{Error, Result, Setting};

/// Renders `rows` frames spread evenly over the animation (first and last included), each as
/// a side-by-side row of `settings`' size, stacked into one image: the layout of the paper's
/// Figures 1 and 2. `settings` should have been resolved with the side-by-side layout.
///
/// # Errors
/// [`crate::Failure::Option`] for zero rows or more rows than frames; [`crate::Failure::Budget`] when the image
/// would exceed `settings.max_memory` in memory or `max_disk` on disk; the errors of
/// [`render_scene_frame`].
pub fn render_storyboard(
    scene: &Scene,
    settings: &FrameSettings,
    rows: usize,
    max_disk: u64,
    reporter: &dyn Reporter,
) -> Result<Image> {
    if rows == 0 {
        return Err(Error::Base(crate::Failure::Option {
            option: Setting::Storyboard,
            message: "needs at least 1 row".into(),
        }));
    }
    check_budgets(settings, rows, max_disk)?;
    let count = scene.frame_count();
    // More rows than frames would repeat frames: out of range, like `--frame` past the end.
    if rows > count {
        let what = if count == 1 {
            "the scene is a still (1 frame)".to_string()
        } else {
            format!("the animation has {count} frames")
        };
        return Err(Error::Base(crate::Failure::Option {
            option: Setting::Storyboard,
            message: format!("{rows} asks for more rows than there are frames: {what}"),
        }));
    }
    let mut images = Vec::with_capacity(rows);
    for r in 0..rows {
        let i = if rows == 1 {
            count - 1
        } else {
            (r * (count - 1) + (rows - 1) / 2) / (rows - 1)
        };
        images.push(render_scene_frame(scene, settings, i, reporter)?.0);
    }
    Ok(stack(&images, settings.width))
}

/// Level of the dim line between rows, out of 255.
const SEPARATOR: u8 = 64;

/// Rows stacked top to bottom with a dim line between them: indexed when every row is indexed
/// with one palette (grey scenes), RGB otherwise.
fn stack(images: &[Image], width: u32) -> Image {
    let palette = images[0].indexed().map(Indexed::palette);
    let indexed = images
        .iter()
        .all(|im| im.indexed().map(Indexed::palette) == palette && palette.is_some());
    let row_px = width as usize;
    if let (true, Some(palette)) = (indexed, palette) {
        let mut levels = Vec::new();
        for (r, im) in images.iter().enumerate() {
            if r > 0 {
                levels.extend(std::iter::repeat_n(SEPARATOR, row_px));
            }
            levels.extend_from_slice(im.indexed().expect("checked").levels());
        }
        let height = (levels.len() / row_px) as u32;
        return Image::from_levels(levels, width, height, palette.to_vec());
    }
    let mut data = Vec::new();
    for (r, im) in images.iter().enumerate() {
        if r > 0 {
            data.extend(std::iter::repeat_n(SEPARATOR, row_px * 3));
        }
        match im.channels() {
            1 => data.extend(im.data().iter().flat_map(|&v| [v; 3])),
            _ => data.extend_from_slice(im.data()),
        }
    }
    let height = (data.len() / (row_px * 3)) as u32;
    Image::rgb(width, height, data)
}

/// Refuses a storyboard whose image (its rows, one byte per pixel while stacking, then RGB)
/// would exceed the memory budget on top of a frame's histograms, or whose PNG (at most its
/// uncompressed size) would exceed the disk budget: both grow with the number of rows.
fn check_budgets(settings: &FrameSettings, rows: usize, max_disk: u64) -> Result<()> {
    crate::render::check_memory(settings)?;
    let what = || {
        format!(
            "a storyboard of {rows} rows of {}x{} pixels",
            settings.width, settings.height
        )
    };
    let pixels = (rows as u64)
        .saturating_mul(u64::from(settings.height) + 1)
        .saturating_mul(u64::from(settings.width));
    let memory = pixels.saturating_mul(4);
    let histograms = crate::render::histogram_memory(settings)
        .saturating_add(crate::render::filter_memory(settings));
    if memory.saturating_add(histograms) > settings.max_memory {
        return Err(Error::Base(crate::Failure::Budget {
            what: what(),
            estimate: crate::render::human_bytes(memory.saturating_add(histograms)),
            limit: crate::render::human_bytes(settings.max_memory),
            budget: crate::Budget::Memory,
        }));
    }
    let disk = pixels.saturating_mul(3);
    if disk > max_disk {
        return Err(Error::Base(crate::Failure::Budget {
            what: what(),
            estimate: crate::render::human_bytes(disk),
            limit: crate::render::human_bytes(max_disk),
            budget: crate::Budget::Disk,
        }));
    }
    Ok(())
}
