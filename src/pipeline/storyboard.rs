//! Storyboards: frames spread over an animation, stacked as rows of side-by-side panels (the
//! layout of the paper's Figures 1 and 2).

use super::{Reporter, render_scene_frame};
use crate::pixmap::Image;
use crate::render::FrameSettings;
use crate::scene::Scene;
use crate::{Error, Result};

/// Renders `rows` frames spread evenly over the animation (first and last included), each as
/// a side-by-side row of `settings`' size, stacked into one image: the layout of the paper's
/// Figures 1 and 2. `settings` should have been resolved with the side-by-side layout.
///
/// # Errors
/// [`Error::Usage`] for zero rows; the errors of [`render_scene_frame`].
pub fn render_storyboard(
    scene: &Scene,
    settings: &FrameSettings,
    rows: usize,
    reporter: &dyn Reporter,
) -> Result<Image> {
    if rows == 0 {
        return Err(Error::Usage("--storyboard needs at least 1 row".into()));
    }
    let count = scene.frame_count();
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
            .ok_or_else(|| Error::Usage("storyboard rows must be indexed".into()))?;
        if r > 0 {
            // A dim line between rows.
            levels.extend(std::iter::repeat_n(64u8, settings.width as usize));
        }
        levels.extend_from_slice(&ix.levels);
        palette = ix.palette;
    }
    let height = (levels.len() / settings.width as usize) as u32;
    Ok(Image::from_levels(levels, settings.width, height, palette))
}
