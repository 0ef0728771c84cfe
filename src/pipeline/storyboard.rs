//! Storyboards: frames spread over an animation, stacked as rows of side-by-side panels (the
//! layout of the paper's Figures 1 and 2).

use super::{Reporter, render_scene_frame};
use crate::pixmap::Image;
use crate::render::FrameSettings;
use crate::scene::Scene;
use crate::{Error, Result, Setting};

/// Renders `rows` frames spread evenly over the animation (first and last included), each as
/// a side-by-side row of `settings`' size, stacked into one image: the layout of the paper's
/// Figures 1 and 2. `settings` should have been resolved with the side-by-side layout.
///
/// # Errors
/// [`Error::Option`] for zero rows or more rows than frames; [`Error::Budget`] when the image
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
        return Err(Error::Option {
            option: Setting::Storyboard,
            message: "needs at least 1 row".into(),
        });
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
        return Err(Error::Option {
            option: Setting::Storyboard,
            message: format!("{rows} asks for more rows than there are frames: {what}"),
        });
    }
    let mut levels = Vec::new();
    let mut palette = Vec::new();
    for r in 0..rows {
        let i = if rows == 1 {
            count - 1
        } else {
            (r * (count - 1) + (rows - 1) / 2) / (rows - 1)
        };
        let (image, _) = render_scene_frame(scene, settings, i, reporter)?;
        let ix = image
            .indexed
            .ok_or_else(|| Error::Internal("storyboard rows must be indexed".into()))?;
        if r > 0 {
            // A dim line between rows.
            levels.extend(std::iter::repeat_n(64u8, settings.width as usize));
        }
        levels.extend_from_slice(&ix.levels);
        palette = ix.palette;
    }
    let height = u32::try_from(levels.len() / settings.width as usize)
        .map_err(|_| Error::Usage(format!("a storyboard of {rows} rows is too tall")))?;
    Ok(Image::from_levels(levels, settings.width, height, palette))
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
    let histograms = crate::render::histogram_memory(settings);
    if memory.saturating_add(histograms) > settings.max_memory {
        return Err(Error::Budget {
            what: what(),
            estimate: crate::render::human_bytes(memory.saturating_add(histograms)),
            limit: crate::render::human_bytes(settings.max_memory),
            budget: crate::Budget::Memory,
        });
    }
    let disk = pixels.saturating_mul(3);
    if disk > max_disk {
        return Err(Error::Budget {
            what: what(),
            estimate: crate::render::human_bytes(disk),
            limit: crate::render::human_bytes(max_disk),
            budget: crate::Budget::Disk,
        });
    }
    Ok(())
}
