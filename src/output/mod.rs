//! Output: frame naming, PNG and GIF encoding (written atomically through [`crate::files`]).

mod assemble;
pub mod gif;
pub mod manifest;
mod ply;
mod png;
pub mod quantise;

pub use assemble::assemble_gif;
pub use gif::{GifSequence, gif_delays};
pub use ply::{encode_ply_points, write_ply_points};
pub use png::{PngCompression, encode_image, encode_png, write_image, write_png};

use std::path::{Path, PathBuf};

/// The file name of frame `index` of a scene whose file stem is `stem`: `<stem>_NNNNN.png`,
/// zero-padded to 5 digits, 0-based.
pub fn frame_file_name(stem: &str, index: usize) -> String {
    format!("{stem}_{index:05}.png")
}

/// The path of frame `index` in `dir`.
pub fn frame_path(dir: &Path, stem: &str, index: usize) -> PathBuf {
    dir.join(frame_file_name(stem, index))
}
