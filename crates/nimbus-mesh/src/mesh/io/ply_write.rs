//! PLY writing, by hand: a header and flat arrays in ascii or binary of either endianness,
//! with optional colours per face (MeshLab) or, on unwelded faces, per vertex (Blender).
//! `ply-rs-bw`'s writer wants every element as one dynamic type, which is slower and no
//! simpler for two fixed layouts.

use std::io::Write;
use std::path::Path;

use crate::mesh::Mesh;

/// The encoding of a written PLY file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlyEncoding {
    /// Text, one element per line.
    Ascii,
    /// Binary, little endian (the usual choice).
    #[default]
    BinaryLittleEndian,
    /// Binary, big endian.
    BinaryBigEndian,
}

/// What [`write_ply`] writes besides positions and faces.
#[derive(Debug, Clone, Copy, Default)]
pub struct PlyWriteOptions<'a> {
    /// The encoding.
    pub encoding: PlyEncoding,
    /// One RGB colour per face, written as face properties `red green blue` (MeshLab reads
    /// them) or, with `unwelded`, as vertex colours.
    pub face_colors: Option<&'a [[u8; 3]]>,
    /// Give every face its own three vertices, so per-face colours can be stored as vertex
    /// colours (Blender's importer reads only those). The mesh falls apart topologically.
    pub unwelded: bool,
}

/// Little helper so ascii and both binary orders share one writer.
struct Out<'w> {
    w: &'w mut dyn Write,
    encoding: PlyEncoding,
}

impl Out<'_> {
    fn f32(&mut self, v: f32) -> std::io::Result<()> {
        match self.encoding {
            PlyEncoding::Ascii => write!(self.w, "{v} "),
            PlyEncoding::BinaryLittleEndian => self.w.write_all(&v.to_le_bytes()),
            PlyEncoding::BinaryBigEndian => self.w.write_all(&v.to_be_bytes()),
        }
    }

    fn u8(&mut self, v: u8) -> std::io::Result<()> {
        match self.encoding {
            PlyEncoding::Ascii => write!(self.w, "{v} "),
            _ => self.w.write_all(&[v]),
        }
    }

    fn i32(&mut self, v: i32) -> std::io::Result<()> {
        match self.encoding {
            PlyEncoding::Ascii => write!(self.w, "{v} "),
            PlyEncoding::BinaryLittleEndian => self.w.write_all(&v.to_le_bytes()),
            PlyEncoding::BinaryBigEndian => self.w.write_all(&v.to_be_bytes()),
        }
    }

    fn end(&mut self) -> std::io::Result<()> {
        match self.encoding {
            PlyEncoding::Ascii => self.w.write_all(b"\n"),
            _ => Ok(()),
        }
    }

    fn rgb(&mut self, c: [u8; 3]) -> std::io::Result<()> {
        c.iter().try_for_each(|&v| self.u8(v))
    }
}

/// Writes `mesh` as PLY into `w` (see [`PlyWriteOptions`]). Coordinates are written as
/// `float`.
///
/// # Errors
/// The writer's I/O error; `InvalidInput` when `face_colors` does not have one entry per face.
pub fn encode_ply(
    w: &mut dyn Write,
    mesh: &Mesh,
    opts: &PlyWriteOptions<'_>,
) -> std::io::Result<()> {
    if let Some(c) = opts.face_colors {
        if c.len() != mesh.face_count() {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!("{} colours for {} faces", c.len(), mesh.face_count()),
            ));
        }
    }
    let format = match opts.encoding {
        PlyEncoding::Ascii => "ascii",
        PlyEncoding::BinaryLittleEndian => "binary_little_endian",
        PlyEncoding::BinaryBigEndian => "binary_big_endian",
    };
    let colors = opts.face_colors;
    let nv = if opts.unwelded {
        3 * mesh.face_count()
    } else {
        mesh.vertex_count()
    };
    let rgb_props = "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    write!(w, "ply\nformat {format} 1.0\ncomment written by nimbus\n")?;
    write!(
        w,
        "element vertex {nv}\nproperty float x\nproperty float y\nproperty float z\n"
    )?;
    if opts.unwelded && colors.is_some() {
        w.write_all(rgb_props.as_bytes())?;
    }
    write!(
        w,
        "element face {}\nproperty list uchar int vertex_indices\n",
        mesh.face_count()
    )?;
    if !opts.unwelded && colors.is_some() {
        w.write_all(rgb_props.as_bytes())?;
    }
    w.write_all(b"end_header\n")?;
    let mut out = Out {
        w,
        encoding: opts.encoding,
    };
    let vertex = |out: &mut Out<'_>, p: glam::DVec3| -> std::io::Result<()> {
        out.f32(p.x as f32)?;
        out.f32(p.y as f32)?;
        out.f32(p.z as f32)
    };
    if opts.unwelded {
        for (f, face) in mesh.faces().iter().enumerate() {
            for &v in face {
                vertex(&mut out, mesh.positions()[v as usize])?;
                if let Some(c) = colors {
                    out.rgb(c[f])?;
                }
                out.end()?;
            }
        }
    } else {
        for &p in mesh.positions() {
            vertex(&mut out, p)?;
            out.end()?;
        }
    }
    for (f, face) in mesh.faces().iter().enumerate() {
        out.u8(3)?;
        let corners = if opts.unwelded {
            let b = 3 * f as u32;
            [b, b + 1, b + 2]
        } else {
            *face
        };
        for v in corners {
            out.i32(v as i32)?;
        }
        if let (false, Some(c)) = (opts.unwelded, colors) {
            out.rgb(c[f])?;
        }
        out.end()?;
    }
    Ok(())
}

/// Writes `mesh` as PLY to `path` atomically.
///
/// # Errors
/// [`nimbus_base::Error::Write`] when the file cannot be written or `face_colors` has the wrong
/// length.
pub fn write_ply(path: &Path, mesh: &Mesh, opts: &PlyWriteOptions<'_>) -> nimbus_base::Result<()> {
    nimbus_base::files::write_atomic(path, |w| {
        encode_ply(w, mesh, opts).map_err(|source| nimbus_base::Error::Write {
            path: path.to_path_buf(),
            user_fixable: source.kind() == std::io::ErrorKind::InvalidInput,
            source,
        })
    })
}
