//! Float grids as OpenVDB files (file format 224, as OpenVDB 10 writes it and the OpenVDB inside
//! Blender and Houdini reads it): one grid of type `Tree_float_5_4_3`, a fog volume, stored
//! uncompressed, written atomically.
//!
//! The tree is OpenVDB's standard one: a root holding 4096³-voxel upper nodes (32³ children
//! each), 128³-voxel lower nodes (16³ children each) and 8³-voxel leaves. Only leaves that hold a
//! non-zero value are written, and only voxels whose value is > 0 are active. Every node numbers
//! its children and voxels with z fastest and x slowest (`x << 2d | y << d | z`), and the reader
//! attaches the buffers to the leaves in that order, so the leaves are gathered by that number
//! (`BTreeMap`s), not in the dense grid's x-fastest order; the same grid always gives the same
//! bytes, and the file's UUID is a hash of them rather than random.

use std::collections::BTreeMap;
use std::io::{self, Write};
use std::path::Path;

use nimbus_base::{Error, Result};
use sha2::{Digest, Sha256};

/// A dense float grid in world units: value index = (k * ny + j) * nx + i for voxel (i, j, k),
/// the centre of voxel (i, j, k) at origin + voxel_size * (i, j, k).
pub struct DenseGrid<'a> {
    /// Voxels along x, y and z.
    pub dims: [u32; 3],
    /// The side of a voxel, in world units.
    pub voxel_size: f64,
    /// The world position of the centre of voxel (0, 0, 0).
    pub origin: [f64; 3],
    /// The values, x fastest, then y, then z.
    pub values: &'a [f32],
}

/// `OPENVDB_MAGIC`, stored as a 64-bit integer.
const MAGIC: i64 = 0x5644_4220;
/// File format 224 (multi-pass I/O), what OpenVDB 10 writes; later releases still read it.
const FILE_VERSION: u32 = 224;
/// The OpenVDB release whose writer this layout follows (and which reads it back in the tests).
const LIBRARY_VERSION: [u32; 2] = [10, 0];
/// Magic, versions, the has-offsets flag and the UUID's 36 characters.
const HEADER_LEN: u64 = 8 + 4 + 4 + 4 + 1 + 36;
/// Written before each node's values (`NO_MASK_AND_ALL_VALS`): all of them follow, uncompressed.
const ALL_VALUES: u8 = 6;
/// Log2 of the children per axis of a leaf (its voxels), a lower node and an upper node.
const LEAF_LOG2: u32 = 3;
const LOWER_LOG2: u32 = 4;
const UPPER_LOG2: u32 = 5;
/// Log2 of the voxels per axis that a leaf, a lower node and an upper node span.
const LEAF_SPAN: u32 = LEAF_LOG2;
const LOWER_SPAN: u32 = LEAF_SPAN + LOWER_LOG2;
const UPPER_SPAN: u32 = LOWER_SPAN + UPPER_LOG2;

/// The number of the child of a node (children `2^log2` per axis, each spanning `2^child_span`
/// voxels) that holds index coordinate `c`: z fastest, as OpenVDB numbers mask bits and values.
fn child_offset(c: [i32; 3], child_span: u32, log2: u32) -> usize {
    let axis = |v: i32| ((v >> child_span) & ((1 << log2) - 1)) as usize;
    (axis(c[0]) << (2 * log2)) | (axis(c[1]) << log2) | axis(c[2])
}

/// Sets bit `n` of a node mask: 64-bit words, bit n in word n / 64, as OpenVDB's `NodeMask`.
fn set_bit(mask: &mut [u64], n: usize) {
    mask[n >> 6] |= 1 << (n & 63);
}

/// A leaf: its active voxels and its 512 values, z fastest.
struct Leaf {
    mask: [u64; 8],
    values: Box<[f32; 512]>,
}

/// The written leaves by upper node origin, then lower node number, then leaf number: the
/// order in which the root (sorted by origin, x first) and each node list their children.
type Tree = BTreeMap<[i32; 3], BTreeMap<usize, BTreeMap<usize, Leaf>>>;

/// The active voxels' count and index-space bounding box (OpenVDB's empty box when none).
struct Active {
    count: u64,
    min: [i32; 3],
    max: [i32; 3],
}

/// The leaf of `grid` whose first voxel is `origin`, if it holds a non-zero value; counts its
/// active voxels into `active`.
fn leaf_at(grid: &DenseGrid<'_>, origin: [i32; 3], active: &mut Active) -> Option<Leaf> {
    let [nx, ny, nz] = grid.dims.map(|d| d as usize);
    let mut leaf = Leaf {
        mask: [0; 8],
        values: Box::new([0.0; 512]),
    };
    let mut any = false;
    for n in 0..512 {
        // The inverse of child_offset(c, 0, LEAF_LOG2).
        let c = [
            origin[0] + (n >> 6),
            origin[1] + ((n >> 3) & 7),
            origin[2] + (n & 7),
        ];
        let [i, j, k] = c.map(|v| v as usize);
        if i >= nx || j >= ny || k >= nz {
            continue;
        }
        let v = grid.values[(k * ny + j) * nx + i];
        if v == 0.0 {
            continue;
        }
        any = true;
        leaf.values[n as usize] = v;
        if v > 0.0 {
            set_bit(&mut leaf.mask, n as usize);
            active.count += 1;
            for (a, &v) in c.iter().enumerate() {
                active.min[a] = active.min[a].min(v);
                active.max[a] = active.max[a].max(v);
            }
        }
    }
    any.then_some(leaf)
}

/// The leaves of `grid` that hold a non-zero value, and its active voxels.
fn gather(grid: &DenseGrid<'_>) -> (Tree, Active) {
    let mut tree = Tree::new();
    let mut active = Active {
        count: 0,
        min: [i32::MAX; 3],
        max: [i32::MIN; 3],
    };
    // The checked dims keep every coordinate within i32.
    let [nx, ny, nz] = grid.dims.map(|d| d as i32);
    for z in (0..nz).step_by(8) {
        for y in (0..ny).step_by(8) {
            for x in (0..nx).step_by(8) {
                let c = [x, y, z];
                if let Some(leaf) = leaf_at(grid, c, &mut active) {
                    let upper = c.map(|v| v & !((1 << UPPER_SPAN) - 1));
                    tree.entry(upper)
                        .or_default()
                        .entry(child_offset(c, LOWER_SPAN, UPPER_LOG2))
                        .or_default()
                        .insert(child_offset(c, LEAF_SPAN, LOWER_LOG2), leaf);
                }
            }
        }
    }
    (tree, active)
}

/// A byte sink that knows its position in the file (for the grid descriptor's offsets).
struct Sink<W: Write> {
    w: W,
    pos: u64,
}

impl<W: Write> Sink<W> {
    fn bytes(&mut self, b: &[u8]) -> io::Result<()> {
        self.pos += b.len() as u64;
        self.w.write_all(b)
    }

    fn u32(&mut self, v: u32) -> io::Result<()> {
        self.bytes(&v.to_le_bytes())
    }

    /// A string as OpenVDB's `writeString`: a 32-bit length, then the bytes.
    fn string(&mut self, s: &str) -> io::Result<()> {
        self.u32(s.len() as u32)?;
        self.bytes(s.as_bytes())
    }

    /// Fixed-size values one after the other (coordinates, vectors, mask words).
    fn each<const N: usize>(&mut self, items: impl IntoIterator<Item = [u8; N]>) -> io::Result<()> {
        items.into_iter().try_for_each(|b| self.bytes(&b))
    }

    fn mask(&mut self, words: &[u64]) -> io::Result<()> {
        self.each(words.iter().map(|w| w.to_le_bytes()))
    }

    fn floats(&mut self, values: &[f32]) -> io::Result<()> {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.bytes(&bytes)
    }

    /// One metadata entry: name, type name, value size, value.
    fn meta(&mut self, name: &str, type_name: &str, value: &[u8]) -> io::Result<()> {
        self.string(name)?;
        self.string(type_name)?;
        self.u32(value.len() as u32)?;
        self.bytes(value)
    }

    /// The topology of an internal node: child mask, value mask (no active tiles), then all
    /// its values (tiles and child slots alike: all 0), whose children follow.
    fn internal(&mut self, log2: u32, children: impl Iterator<Item = usize>) -> io::Result<()> {
        let size = 1usize << (3 * log2);
        let mut child_mask = vec![0u64; size / 64];
        children.for_each(|n| set_bit(&mut child_mask, n));
        self.mask(&child_mask)?;
        self.mask(&vec![0; size / 64])?;
        self.bytes(&[ALL_VALUES])?;
        self.bytes(&vec![0; 4 * size])
    }
}

/// Everything after the header: file metadata, the grid descriptor with `offsets` (where the
/// grid, its buffers and its end start), and the grid. Returns the offsets it found.
fn body<W: Write>(
    s: &mut Sink<W>,
    name: &str,
    grid: &DenseGrid<'_>,
    (tree, active): &(Tree, Active),
    offsets: [u64; 3],
) -> io::Result<[u64; 3]> {
    s.u32(1)?;
    s.meta("creator", "string", b"nimbus")?;
    s.u32(1)?; // grid count
    s.string(name)?;
    s.string("Tree_float_5_4_3")?;
    s.string("")?; // no instance parent
    s.each(offsets.map(u64::to_le_bytes))?;
    let grid_pos = s.pos;
    s.u32(0)?; // compression flags: none, so no per-leaf compression metadata either

    // The grid's metadata, sorted by name as OpenVDB's MetaMap keeps it; the bounding box and
    // voxel count are the statistics OpenVDB adds, which tools show without loading the tree.
    let vec3i = |v: [i32; 3]| v.map(i32::to_le_bytes).concat();
    s.u32(7)?;
    s.meta("class", "string", b"fog volume")?;
    s.meta("file_bbox_max", "vec3i", &vec3i(active.max))?;
    s.meta("file_bbox_min", "vec3i", &vec3i(active.min))?;
    s.meta("file_compression", "string", b"none")?;
    s.meta("file_voxel_count", "int64", &active.count.to_le_bytes())?;
    s.meta("is_saved_as_half_float", "bool", &[0])?;
    s.meta("name", "string", name.as_bytes())?;

    // Index (i, j, k) maps to origin + voxel_size * (i, j, k). The map stores, after the
    // translation and the scale, the values it derives from the scale (voxel size, 1 / s,
    // 1 / s², 1 / 2s): the reader takes them as they are.
    s.string("UniformScaleTranslateMap")?;
    let d = grid.voxel_size;
    for v in [
        grid.origin,
        [d; 3],
        [d; 3],
        [1.0 / d; 3],
        [1.0 / (d * d); 3],
        [0.5 / d; 3],
    ] {
        s.each(v.map(f64::to_le_bytes))?;
    }

    // Topology: buffer count, background, root tiles (none), root children, each node's masks.
    s.u32(1)?;
    s.floats(&[0.0])?;
    s.u32(0)?;
    s.u32(tree.len() as u32)?;
    for (origin, lowers) in tree {
        s.each(origin.map(i32::to_le_bytes))?;
        s.internal(UPPER_LOG2, lowers.keys().copied())?;
        for leaves in lowers.values() {
            s.internal(LOWER_LOG2, leaves.keys().copied())?;
            leaves.values().try_for_each(|leaf| s.mask(&leaf.mask))?;
        }
    }

    // Buffers: each leaf again, in the same order, with its values.
    let block_pos = s.pos;
    for leaf in tree
        .values()
        .flat_map(|l| l.values())
        .flat_map(|l| l.values())
    {
        s.mask(&leaf.mask)?;
        s.bytes(&[ALL_VALUES])?;
        s.floats(&leaf.values[..])?;
    }
    Ok([grid_pos, block_pos, s.pos])
}

/// The file's UUID in its 36-character text form, from the SHA-256 of the bytes after it
/// (marked as an RFC 9562 version 8, "custom", UUID).
fn uuid(digest: &[u8]) -> String {
    let mut b = [0u8; 16];
    b.copy_from_slice(&digest[..16]);
    b[6] = (b[6] & 0x0f) | 0x80;
    b[8] = (b[8] & 0x3f) | 0x80;
    let dash = |n| if [4, 6, 8, 10].contains(&n) { "-" } else { "" };
    b.iter()
        .enumerate()
        .map(|(n, v)| format!("{}{v:02x}", dash(n)))
        .collect()
}

/// Checks that `grid` and `name` can be written.
fn check(name: &str, grid: &DenseGrid<'_>) -> Result<()> {
    let count = grid
        .dims
        .iter()
        .try_fold(1usize, |n, &d| n.checked_mul(d as usize));
    if count != Some(grid.values.len()) {
        return Err(Error::Internal(format!(
            "a {:?} VDB grid needs {count:?} values, not {}",
            grid.dims,
            grid.values.len()
        )));
    }
    if grid.dims.iter().any(|&d| d > i32::MAX as u32) {
        return Err(Error::Usage(format!(
            "a VDB grid of {:?} voxels exceeds OpenVDB's 32-bit coordinates",
            grid.dims
        )));
    }
    let finite = grid.origin.iter().all(|v| v.is_finite()) && grid.voxel_size.is_finite();
    if !(finite && grid.voxel_size > 0.0) {
        return Err(Error::Usage(format!(
            "a VDB grid needs a finite voxel size > 0 and a finite origin, not {} and {:?}",
            grid.voxel_size, grid.origin
        )));
    }
    // OpenVDB renames grids without a name, and reads "\x1e" as the start of a numeric suffix.
    if name.is_empty() || name.contains('\x1e') {
        return Err(Error::Usage(format!("{name:?} cannot name a VDB grid")));
    }
    Ok(())
}

/// Writes `grid` as an OpenVDB file holding one float grid named `name` (atomically, through
/// [`nimbus_base::files::write_atomic`]).
///
/// # Errors
/// [`Error::Internal`] when the values do not fill `dims`; [`Error::Usage`] for an empty name, a
/// voxel size that is not finite and > 0 or a grid too large for OpenVDB; [`Error::Write`] when
/// the file cannot be written.
pub fn write_vdb(path: &Path, name: &str, grid: &DenseGrid<'_>) -> Result<()> {
    check(name, grid)?;
    let tree = gather(grid);
    let write_err = |source| Error::Write {
        path: path.to_path_buf(),
        source,
        user_fixable: false,
    };
    // Two passes over the same bytes: the first hashes them and finds the offsets, which the
    // grid descriptor holds before the grid itself; the second writes them.
    let mut probe = Sink {
        w: Sha256::new(),
        pos: HEADER_LEN,
    };
    let offsets = body(&mut probe, name, grid, &tree, [0; 3]).map_err(write_err)?;
    let uuid = uuid(&probe.w.finalize());
    nimbus_base::files::write_atomic(path, |w| {
        let mut s = Sink { w, pos: 0 };
        let header = |s: &mut Sink<_>| -> io::Result<()> {
            s.bytes(&MAGIC.to_le_bytes())?;
            s.u32(FILE_VERSION)?;
            s.u32(LIBRARY_VERSION[0])?;
            s.u32(LIBRARY_VERSION[1])?;
            s.bytes(&[1])?; // the grid descriptor holds the grid's offsets
            s.bytes(uuid.as_bytes())
        };
        header(&mut s).map_err(write_err)?;
        let written = body(&mut s, name, grid, &tree, offsets).map_err(write_err)?;
        debug_assert_eq!(written, offsets, "both passes write the same bytes");
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(dims: [u32; 3], values: &[f32]) -> DenseGrid<'_> {
        let (voxel_size, origin) = (0.5, [1.0, -2.0, 3.0]);
        DenseGrid {
            dims,
            voxel_size,
            origin,
            values,
        }
    }

    /// The string that `Sink::string` wrote at `pos`, and the position after it.
    fn string_at(bytes: &[u8], pos: usize) -> (&str, usize) {
        let len = u32::from_le_bytes(bytes[pos..pos + 4].try_into().unwrap()) as usize;
        let end = pos + 4 + len;
        (std::str::from_utf8(&bytes[pos + 4..end]).unwrap(), end)
    }

    #[test]
    fn nodes_number_children_z_fastest_in_little_endian_words() {
        let leaf = |c| child_offset(c, 0, LEAF_LOG2);
        assert_eq!(
            [[0, 0, 1], [0, 1, 0], [1, 0, 0], [15, 7, 7]].map(leaf),
            [1, 8, 64, 511]
        );
        let lower = |c| child_offset(c, LEAF_SPAN, LOWER_LOG2);
        assert_eq!(
            [[0, 0, 8], [0, 8, 0], [8, 0, 0], [130, 0, 8]].map(lower),
            [1, 16, 256, 1]
        );
        let upper = |c| child_offset(c, LOWER_SPAN, UPPER_LOG2);
        assert_eq!(
            [[0, 0, 128], [128, 0, 0], [4095, 0, 0]].map(upper),
            [1, 1024, 31 << 10]
        );

        let mut mask = [0u64; 8];
        [0, 63, 64, 83, 511]
            .iter()
            .for_each(|&n| set_bit(&mut mask, n));
        let mut s = Sink {
            w: Vec::new(),
            pos: 0,
        };
        s.mask(&mask).unwrap();
        assert_eq!(
            (s.w.len(), s.w.iter().map(|b| b.count_ones()).sum()),
            (64, 5)
        );
        assert_eq!(
            [s.w[0], s.w[7], s.w[8], s.w[10], s.w[63]],
            [1, 0x80, 1, 0x08, 0x80]
        );
    }

    #[test]
    fn leaves_follow_the_nodes_numbering_not_the_dense_order() {
        let mut values = vec![0.0; 136 * 136 * 9];
        let at = |[i, j, k]: [usize; 3]| (k * 136 + j) * 136 + i;
        for c in [[0, 0, 8], [0, 8, 0], [8, 0, 0], [0, 128, 0], [128, 0, 0]] {
            values[at(c)] = 1.0;
        }
        values[at([1, 2, 3])] = -1.0; // kept in its leaf, inactive
        let (tree, active) = gather(&grid([136, 136, 9], &values));
        assert_eq!(tree.keys().collect::<Vec<_>>(), [&[0, 0, 0]]);
        let order: Vec<(usize, usize)> = tree[&[0, 0, 0]]
            .iter()
            .flat_map(|(&lower, leaves)| leaves.keys().map(move |&leaf| (lower, leaf)))
            .collect();
        assert_eq!(
            order,
            [(0, 0), (0, 1), (0, 16), (0, 256), (32, 0), (1024, 0)]
        );
        assert_eq!(
            (active.count, active.min, active.max),
            (5, [0; 3], [128, 128, 8])
        );
        let first = &tree[&[0, 0, 0]][&0][&0];
        assert_eq!((first.mask, first.values[64 + 16 + 3]), ([0; 8], -1.0));
    }

    #[test]
    fn the_offsets_point_into_the_file_and_the_bytes_repeat() {
        let dir = tempfile::tempdir().unwrap();
        let mut values = vec![0.0; 4 * 5 * 6];
        values[(3 * 5 + 2) * 4 + 1] = 0.5; // voxel (1, 2, 3), number 83 of its leaf
        let path = dir.path().join("a.vdb");
        write_vdb(&path, "density", &grid([4, 5, 6], &values)).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(
            bytes[..12],
            [&MAGIC.to_le_bytes()[..], &FILE_VERSION.to_le_bytes()].concat()
        );
        let id = std::str::from_utf8(&bytes[21..57]).unwrap();
        assert_eq!(
            id.split('-').map(str::len).collect::<Vec<_>>(),
            [8, 4, 4, 4, 12]
        );

        // The file metadata (one string), the grid count, then the grid descriptor.
        let (key, pos) = string_at(&bytes, 57 + 4);
        let (_, pos) = string_at(&bytes, pos);
        let (name, pos) = string_at(&bytes, pos + 4 + "nimbus".len() + 4);
        let (ty, pos) = string_at(&bytes, pos);
        let (parent, pos) = string_at(&bytes, pos);
        assert_eq!(
            [key, name, ty, parent],
            ["creator", "density", "Tree_float_5_4_3", ""]
        );
        let offset = |n: usize| u64::from_le_bytes(bytes[pos + 8 * n..][..8].try_into().unwrap());
        let [grid_pos, block_pos, end_pos] = [0, 1, 2].map(|n| offset(n) as usize);
        assert_eq!((grid_pos, end_pos), (pos + 24, bytes.len()));
        // Compression none, then the grid's 7 metadata entries.
        assert_eq!(bytes[grid_pos..grid_pos + 8], [0, 0, 0, 0, 7, 0, 0, 0]);
        // One leaf's buffer: its mask (bit 83 set), the layout byte, its 512 values.
        assert_eq!(end_pos - block_pos, 64 + 1 + 4 * 512);
        assert_eq!(
            (bytes[block_pos + 10], bytes[block_pos + 64]),
            (0x08, ALL_VALUES)
        );
        assert_eq!(bytes[block_pos + 65 + 4 * 83..][..4], 0.5f32.to_le_bytes());

        let again = dir.path().join("b.vdb");
        write_vdb(&again, "density", &grid([4, 5, 6], &values)).unwrap();
        assert_eq!(std::fs::read(&again).unwrap(), bytes);
        values[0] = 0.25;
        write_vdb(&again, "density", &grid([4, 5, 6], &values)).unwrap();
        assert_ne!(&std::fs::read(&again).unwrap()[21..57], id.as_bytes());

        // An empty grid ends with the tree's buffer count, background, no tiles, no children.
        write_vdb(&again, "density", &grid([3, 3, 3], &[0.0; 27])).unwrap();
        let bytes = std::fs::read(&again).unwrap();
        assert_eq!(
            bytes[bytes.len() - 16..],
            [[1, 0, 0, 0], [0; 4], [0; 4], [0; 4]].concat()
        );
    }

    #[test]
    fn a_bad_grid_or_name_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.vdb");
        let short = write_vdb(&path, "density", &grid([2, 2, 2], &[1.0; 7]));
        assert!(matches!(short, Err(Error::Internal(_))), "{short:?}");
        let unnamed = write_vdb(&path, "", &grid([1, 1, 1], &[1.0]));
        assert!(matches!(unnamed, Err(Error::Usage(_))), "{unnamed:?}");
        let flat = DenseGrid {
            voxel_size: 0.0,
            ..grid([1, 1, 1], &[1.0])
        };
        let flat = write_vdb(&path, "density", &flat);
        assert!(matches!(flat, Err(Error::Usage(_))), "{flat:?}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
