//! Point clouds as PLY files (binary little-endian: `x y z` float, `red green blue` uchar),
//! which Blender and MeshLab open, written atomically.

use std::path::Path;

use glam::DVec3;

use nimbus_base::Result;
use nimbus_base::style::Rgb;

/// The PLY bytes of `points` with their colours.
pub fn encode_ply_points(points: &[(DVec3, Rgb)]) -> Vec<u8> {
    let header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment nimbus attractor points\nelement vertex {}\n\
         property float x\nproperty float y\nproperty float z\nproperty uchar red\n\
         property uchar green\nproperty uchar blue\nend_header\n",
        points.len()
    );
    let mut bytes = Vec::with_capacity(header.len() + 15 * points.len());
    bytes.extend_from_slice(header.as_bytes());
    for (p, c) in points {
        for v in [p.x, p.y, p.z] {
            bytes.extend_from_slice(&(v as f32).to_le_bytes());
        }
        bytes.extend_from_slice(&c.0);
    }
    bytes
}

/// Writes `points` to `path` as a PLY point cloud (atomically: no half-written file).
///
/// # Errors
/// [`nimbus_base::Error::Write`] when the file cannot be written.
pub fn write_ply_points(path: &Path, points: &[(DVec3, Rgb)]) -> Result<()> {
    nimbus_base::files::write_file_atomic(path, &encode_ply_points(points))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_and_body_sizes_match() {
        let pts = [(DVec3::new(1.0, -2.0, 0.5), Rgb([255, 128, 0])); 3];
        let bytes = encode_ply_points(&pts);
        let text = String::from_utf8_lossy(&bytes);
        let end = text.find("end_header\n").unwrap() + "end_header\n".len();
        assert!(text.contains("element vertex 3"));
        assert_eq!(bytes.len() - end, 3 * 15);
        assert_eq!(&bytes[end..end + 4], &1.0f32.to_le_bytes());
        assert_eq!(&bytes[end + 12..end + 15], &[255, 128, 0]);
    }
}
