//! Turntables: frames orbiting the up axis, written as a looping GIF.

use std::path::Path;

use crate::output::{GifFrame, GifPixels, GifSpec, write_gif};
use crate::render::mesh::{Framing, MeshScene, RenderSettings, View};

/// Most frames a turntable may have.
pub const MAX_TURNTABLE_FRAMES: u32 = 720;

/// The view of frame `i` of `n` on an orbit starting at `start`. A start looking (nearly)
/// straight down or up is tilted to 30°, since orbiting there would only spin the picture.
pub fn turntable_view(start: View, i: u32, n: u32) -> View {
    let elevation = if start.elevation.abs() > 80.0 {
        30.0
    } else {
        start.elevation
    };
    View {
        azimuth: start.azimuth + 360.0 * i as f32 / n.max(1) as f32,
        elevation,
    }
}

/// Renders an `n`-frame orbit of `scene` from `start`, one turn in `seconds`, and writes it as
/// a looping GIF. The camera frames the bounding sphere so the scale holds still.
///
/// # Errors
/// [`crate::Failure::Usage`] when `n` is 0 or above [`MAX_TURNTABLE_FRAMES`] or `seconds` is not
/// a positive time of at most an hour; the errors of [`write_gif`].
pub fn write_turntable(
    path: &Path,
    scene: &MeshScene,
    start: View,
    (n, seconds): (u32, f64),
    (width, height): (u32, u32),
    settings: &RenderSettings,
) -> crate::Result<()> {
    if n == 0 || n > MAX_TURNTABLE_FRAMES {
        return Err(crate::Error::Base(crate::Failure::Usage(format!(
            "a turntable needs 1..={MAX_TURNTABLE_FRAMES} frames, not {n}"
        ))));
    }
    let orbit = RenderSettings {
        framing: Framing::Sphere,
        ..*settings
    };
    if !(seconds.is_finite() && seconds > 0.0 && seconds <= 3600.0) {
        return Err(crate::Error::Base(crate::Failure::Usage(format!(
            "a turn must take between 0 and 3600 seconds, not {seconds}"
        ))));
    }
    // GIF delays are in 1/100 s, 2 to 65535: browsers slow down anything faster, and a delay
    // past the field's range would be cut. A turn that needs either is refused, not bent.
    let per_frame = (seconds * 100.0 / f64::from(n)).round();
    if !(2.0..=65535.0).contains(&per_frame) {
        return Err(crate::Error::Base(crate::Failure::Usage(format!(
            "a turn of {seconds} s over {n} frames shows each frame for {per_frame} hundredths \
             of a second; a GIF shows a frame for 2 to 65535: give more seconds or fewer frames"
        ))));
    }
    let delay = per_frame as u16;
    let frames = (0..n).map(|i| {
        let img = scene.render(turntable_view(start, i, n), width, height, &orbit);
        Ok(GifFrame {
            pixels: GifPixels::Rgb(img.into_data()),
            delay,
        })
    });
    let spec = GifSpec {
        width,
        height,
        palette: None,
        rgb_speed: 10,
    };
    write_gif(path, &spec, frames)?;
    Ok(())
}
