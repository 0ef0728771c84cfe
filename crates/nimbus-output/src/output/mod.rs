//! Output: frame naming, PNG, GIF, PLY and OpenVDB encoding, histogram parts (written atomically through
//! [`nimbus_base::files`]).

mod assemble;
mod gif;
mod manifest;
mod nhist;
mod ply;
mod png;
mod quantise;
mod vdb;
mod video;

pub use assemble::{assemble_gif, read_picture};
pub use gif::{
    GIF_MAX_FPS, GIF_MIN_FPS, GifFrame, GifPixels, GifSequence, GifSpec, encode_gif, gif_delays,
    gif_fps_problem, write_gif,
};
pub use manifest::{Manifest, sha256_hex};
pub use nhist::{
    BLOCK_CELLS, ColourCells, LayerCells, LayerHeader, LayerSums, NHIST_FORMAT, Part, PartHeader,
    write_part,
};
pub use ply::{PlyPoints, write_ply_points};
pub use png::{
    PngCompression, PngImage, encode_image, encode_png, encode_png_with_text, write_png,
};
pub use quantise::{DEFAULT_SPEED, Quantised, quantise};
pub use vdb::{DenseGrid, write_vdb};
pub use video::{VideoFormat, VideoStream, check_ffmpeg, encode_video};

/// The file name of frame `index` of a scene whose file stem is `stem`: `<stem>_NNNNN.png`,
/// zero-padded to 5 digits, 0-based.
pub fn frame_file_name(stem: &str, index: usize) -> String {
    format!("{stem}_{index:05}.png")
}
