//! Point clouds as PLY files (binary little-endian: `x y z` float, `red green blue` uchar),
//! which Blender and MeshLab open, written atomically and streamed: the points are written as
//! they come, so a cloud of any size needs no list of all its points in memory.

use std::io::Write;
use std::path::Path;

use nimbus_base::style::Rgb;
use nimbus_base::{Error, Result};

/// The PLY header of a cloud of `count` points.
fn header(count: u64) -> String {
    format!(
        "ply\nformat binary_little_endian 1.0\ncomment nimbus attractor points\nelement vertex \
         {count}\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n\
         property uchar green\nproperty uchar blue\nend_header\n"
    )
}

/// The points of a PLY file being written: [`PlyPoints::push`] appends one.
pub struct PlyPoints<'a> {
    w: &'a mut dyn Write,
    path: &'a Path,
    left: u64,
}

impl PlyPoints<'_> {
    /// Appends a point and its colour.
    ///
    /// # Errors
    /// [`Error::Write`] when the write fails; [`Error::Internal`] past the announced count.
    pub fn push(&mut self, p: [f32; 3], colour: Rgb) -> Result<()> {
        if self.left == 0 {
            return Err(Error::Internal(
                "more points than the PLY header announces".into(),
            ));
        }
        self.left -= 1;
        let mut record = [0u8; 15];
        for (i, v) in p.iter().enumerate() {
            record[4 * i..4 * i + 4].copy_from_slice(&v.to_le_bytes());
        }
        record[12..].copy_from_slice(&colour.0);
        self.w.write_all(&record).map_err(|source| Error::Write {
            path: self.path.to_path_buf(),
            source,
            user_fixable: false,
        })
    }
}

/// Writes a PLY point cloud of exactly `count` points, which `fill` pushes (atomically: no
/// half-written file, also when `fill` fails or pushes another number of points).
///
/// # Errors
/// [`Error::Write`] when the file cannot be written, [`Error::Internal`] when `fill` pushes
/// other than `count` points, and whatever `fill` returns.
pub fn write_ply_points(
    path: &Path,
    count: u64,
    fill: impl FnOnce(&mut PlyPoints<'_>) -> Result<()>,
) -> Result<()> {
    nimbus_base::files::write_atomic(path, |w| {
        w.write_all(header(count).as_bytes())
            .map_err(|source| Error::Write {
                path: path.to_path_buf(),
                source,
                user_fixable: false,
            })?;
        let mut points = PlyPoints {
            w,
            path,
            left: count,
        };
        fill(&mut points)?;
        if points.left != 0 {
            return Err(Error::Internal(format!(
                "{} of the {count} points the PLY header announces are missing",
                points.left
            )));
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_and_body_sizes_match() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.ply");
        write_ply_points(&path, 3, |pts| {
            for _ in 0..3 {
                pts.push([1.0, -2.0, 0.5], Rgb([255, 128, 0]))?;
            }
            Ok(())
        })
        .unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let text = String::from_utf8_lossy(&bytes);
        let end = text.find("end_header\n").unwrap() + "end_header\n".len();
        assert!(text.contains("element vertex 3"));
        assert_eq!(bytes.len() - end, 3 * 15);
        assert_eq!(&bytes[end..end + 4], &1.0f32.to_le_bytes());
        assert_eq!(&bytes[end + 12..end + 15], &[255, 128, 0]);
    }

    #[test]
    fn a_short_or_long_fill_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.ply");
        let short = write_ply_points(&path, 2, |pts| pts.push([0.0; 3], Rgb([0; 3])));
        assert!(matches!(short, Err(Error::Internal(_))), "{short:?}");
        let long = write_ply_points(&path, 1, |pts| {
            pts.push([0.0; 3], Rgb([0; 3]))?;
            pts.push([0.0; 3], Rgb([0; 3]))
        });
        assert!(matches!(long, Err(Error::Internal(_))), "{long:?}");
        assert!(!path.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
