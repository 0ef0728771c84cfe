//! `render --points-shard I/N`: one machine's share of a frame's points, as a histogram part for
//! `nimbus merge`; and the `auto` shards both shard flags take from a scheduler.

use std::sync::atomic::AtomicBool;

use super::common::Bar;
use super::render::{RenderArgs, one_frame};
use super::verbosity::status;

/// `spec` (`I/N` or `auto`) for the setting `option`, with `auto` read from this process's
/// environment.
pub(super) fn resolve(
    spec: &str,
    shards: Option<usize>,
    option: nimbus::Setting,
) -> anyhow::Result<(usize, usize)> {
    let var = |name: &str| std::env::var(name).ok();
    Ok(nimbus::pipeline::resolve_shard(spec, shards, option, &var)?)
}

/// Draws the share `spec` of the points of the frame `--frame` (or `--time`) names and writes
/// its part.
pub(super) fn render_part(
    args: &RenderArgs,
    scene: &nimbus::scene::Scene,
    spec: &str,
    interrupted: &'static AtomicBool,
) -> anyhow::Result<()> {
    let shard = resolve(spec, args.shards, nimbus::Setting::PointsShard)?;
    let frame = one_frame(args, scene, "--points-shard")?;
    if scene.curves().is_empty() {
        anyhow::bail!(nimbus::Error::Base(nimbus::Failure::Usage(format!(
            "--points-shard draws a cloud's points: {} has no curves",
            scene.path().display()
        ))));
    }
    let settings = nimbus::pipeline::frame_settings(scene, &args.common.overrides())?;
    let share = nimbus::render::ChunkShare {
        index: shard.0 as u32,
        count: shard.1 as u32,
    };
    let bar = Bar::new(share.points(settings.points), 1, interrupted);
    let written =
        nimbus::pipeline::render_part(scene, &settings, frame, shard, args.out_dir(), &bar);
    bar.finish();
    let path = written?;
    status!(
        "wrote {} (part {} of {} of frame {frame}: {} of its {} points)",
        path.display(),
        shard.0,
        shard.1,
        share.points(settings.points),
        settings.points
    );
    Ok(())
}
