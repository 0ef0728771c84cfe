//! PLY reading through `ply-rs-bw`: ascii and binary of either endianness, with any extra
//! elements and properties skipped. (Writing is in `ply_write`.)
//!
//! The reader drives the crate one element at a time over an in-memory cursor, so an error can
//! name the element (vertex or face number) and its line (ascii) or byte offset (binary).

use std::io::{BufRead, Cursor};
use std::path::Path;

use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{
    BeginList, ElementDef, Encoding, Property, PropertyAccess, PropertyAccessResult, PropertyType,
};

use crate::mesh::builder::MeshBuilder;
use crate::mesh::{MeshError, Position};

/// One vertex as the parser hands it over: only the coordinates are kept.
struct PlyVertex([f64; 3]);

impl PropertyAccess for PlyVertex {
    fn new() -> Self {
        PlyVertex([f64::NAN; 3])
    }

    fn set_property(&mut self, name: &str, property: Property) -> PropertyAccessResult {
        let slot = match name {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => return PropertyAccessResult::Ignored,
        };
        self.0[slot] = match property {
            Property::Float(v) => f64::from(v),
            Property::Double(v) => v,
            Property::Char(v) => f64::from(v),
            Property::UChar(v) => f64::from(v),
            Property::Short(v) => f64::from(v),
            Property::UShort(v) => f64::from(v),
            Property::Int(v) => f64::from(v),
            Property::UInt(v) => f64::from(v),
            _ => return PropertyAccessResult::UnsupportedType,
        };
        PropertyAccessResult::Set
    }
}

/// One face: its index list, kept in whichever integer type the file uses. The common `int`
/// and `uint` lists are filled in place; the narrower ones arrive through setters.
#[derive(Default)]
struct PlyFace {
    signed: Vec<i32>,
    unsigned: Vec<u32>,
}

fn is_index_list(name: &str) -> bool {
    name == "vertex_indices" || name == "vertex_index"
}

impl PlyFace {
    fn indices(&self) -> impl Iterator<Item = i64> + '_ {
        self.signed
            .iter()
            .map(|&i| i64::from(i))
            .chain(self.unsigned.iter().map(|&i| i64::from(i)))
    }

    fn set_widened(
        &mut self,
        name: &str,
        values: impl Iterator<Item = i32>,
    ) -> PropertyAccessResult {
        if is_index_list(name) {
            self.signed = values.collect();
            PropertyAccessResult::Set
        } else {
            PropertyAccessResult::Ignored
        }
    }
}

impl PropertyAccess for PlyFace {
    fn new() -> Self {
        PlyFace::default()
    }

    fn begin_list_int(&mut self, name: &str, _len: usize) -> BeginList<'_, i32> {
        if is_index_list(name) {
            BeginList::Fill(&mut self.signed)
        } else {
            BeginList::UseSetter
        }
    }

    fn begin_list_uint(&mut self, name: &str, _len: usize) -> BeginList<'_, u32> {
        if is_index_list(name) {
            BeginList::Fill(&mut self.unsigned)
        } else {
            BeginList::UseSetter
        }
    }

    fn set_list_uchar(&mut self, name: &str, value: Vec<u8>) -> PropertyAccessResult {
        self.set_widened(name, value.into_iter().map(i32::from))
    }

    fn set_list_char(&mut self, name: &str, value: Vec<i8>) -> PropertyAccessResult {
        self.set_widened(name, value.into_iter().map(i32::from))
    }

    fn set_list_ushort(&mut self, name: &str, value: Vec<u16>) -> PropertyAccessResult {
        self.set_widened(name, value.into_iter().map(i32::from))
    }

    fn set_list_short(&mut self, name: &str, value: Vec<i16>) -> PropertyAccessResult {
        self.set_widened(name, value.into_iter().map(i32::from))
    }
}

/// An element nimbus does not use (edges, materials, ...): parsed and dropped.
struct Skipped;

impl PropertyAccess for Skipped {
    fn new() -> Self {
        Skipped
    }
}

/// What a failed element read was.
struct ElementAt<'a> {
    kind: &'a str,
    index: usize,
    count: usize,
    at: Position,
}

/// Turns the crate's error for one element into ours.
fn element_error(path: &Path, el: &ElementAt<'_>, e: &ply_rs_bw::parser::ParseError) -> MeshError {
    if e.kind() == std::io::ErrorKind::UnexpectedEof {
        MeshError::Truncated {
            path: path.to_path_buf(),
            at: el.at,
            element: format!("{} {}", el.kind, el.index),
            kind: plural(el.kind),
            expected: el.count,
        }
    } else {
        MeshError::malformed(
            path,
            el.at,
            format!("{} {}: {}", el.kind, el.index, first_line(e)),
        )
    }
}

/// "vertex" → "vertices", "face" → "faces": for messages about element counts.
fn plural(kind: &str) -> String {
    match kind {
        "vertex" => "vertices".into(),
        other => format!("{other}s"),
    }
}

/// The crate's messages quote the whole offending line after a newline; the first line is the
/// useful part.
fn first_line(e: &ply_rs_bw::parser::ParseError) -> String {
    let s = e.to_string();
    s.lines().next().unwrap_or_default().to_string()
}

/// The crate prefixes messages with "Line N: "; the position says that already.
fn without_line_prefix(s: &str) -> &str {
    match s.split_once(": ") {
        Some((head, rest)) if head.starts_with("Line ") => rest,
        _ => s,
    }
}

/// Reads elements of one kind, one at a time, in whatever encoding the header declares.
struct ElementReader<'b> {
    cursor: Cursor<&'b [u8]>,
    encoding: Encoding,
    /// Lines consumed so far, header included (ascii only).
    line: usize,
    text: String,
}

impl ElementReader<'_> {
    /// Where the next element starts: its line (ascii) or byte offset (binary).
    fn next_position(&self) -> Position {
        match self.encoding {
            Encoding::Ascii => Position::Line(self.line + 1),
            _ => Position::Byte(self.cursor.position()),
        }
    }

    fn read<E: PropertyAccess>(
        &mut self,
        parser: &Parser<E>,
        def: &ElementDef,
    ) -> Result<E, ply_rs_bw::parser::ParseError> {
        match self.encoding {
            Encoding::BinaryLittleEndian => {
                parser.read_little_endian_element(&mut self.cursor, def)
            }
            Encoding::BinaryBigEndian => parser.read_big_endian_element(&mut self.cursor, def),
            Encoding::Ascii => {
                self.text.clear();
                let n = self.cursor.read_line(&mut self.text)?;
                if n == 0 {
                    return Err(std::io::Error::from(std::io::ErrorKind::UnexpectedEof).into());
                }
                self.line += 1;
                parser.read_ascii_element(self.text.trim_end(), def)
            }
        }
    }
}

/// Checks that the vertex element has coordinates and the face element an index list.
fn check_header(path: &Path, def: &ElementDef) -> Result<(), MeshError> {
    let at = Position::File;
    match def.name.as_str() {
        "vertex" => {
            for axis in ["x", "y", "z"] {
                if !def.properties.contains_key(axis) {
                    return Err(MeshError::malformed(
                        path,
                        at,
                        format!("the vertex element has no property {axis:?}"),
                    ));
                }
            }
        }
        "face" => {
            let list = def.properties.values().find(|p| is_index_list(&p.name));
            match list.map(|p| &p.data_type) {
                Some(PropertyType::List(_, _)) => {}
                Some(_) => {
                    return Err(MeshError::malformed(
                        path,
                        at,
                        "the face element's vertex_indices is not a list",
                    ));
                }
                None => {
                    return Err(MeshError::malformed(
                        path,
                        at,
                        "the face element has no vertex_indices list",
                    ));
                }
            }
        }
        _ => {}
    }
    Ok(())
}

/// Reads a PLY file's vertices and faces.
pub(super) fn read(path: &Path, bytes: &[u8]) -> Result<MeshBuilder, MeshError> {
    let mut cursor = Cursor::new(bytes);
    let header = {
        let mut reader = Reader::new(&mut cursor);
        Parser::<Skipped>::new()
            .read_header(&mut reader)
            .map_err(|e| {
                MeshError::malformed(
                    path,
                    e.line().map_or(Position::File, Position::Line),
                    format!("bad PLY header: {}", without_line_prefix(&first_line(&e))),
                )
            })?
    };
    let header_lines = bytes[..cursor.position() as usize]
        .iter()
        .filter(|&&b| b == b'\n')
        .count();
    let count_of = |name: &str| header.elements.get(name).map_or(0, |d| d.count);
    let nv = count_of("vertex");
    let mut builder = MeshBuilder::new(path, nv, count_of("face"));
    let mut reader = ElementReader {
        cursor,
        encoding: header.encoding,
        line: header_lines,
        text: String::new(),
    };
    let (vp, fp, sp) = (
        Parser::<PlyVertex>::new(),
        Parser::<PlyFace>::new(),
        Parser::<Skipped>::new(),
    );
    for def in header.elements.values() {
        check_header(path, def)?;
        for index in 0..def.count {
            let el = ElementAt {
                kind: def.name.as_str(),
                index,
                count: def.count,
                at: reader.next_position(),
            };
            match def.name.as_str() {
                "vertex" => {
                    let v = reader
                        .read(&vp, def)
                        .map_err(|e| element_error(path, &el, &e))?;
                    builder.push_vertex(v.0, el.at)?;
                }
                "face" => {
                    let f = reader
                        .read(&fp, def)
                        .map_err(|e| element_error(path, &el, &e))?;
                    builder.push_polygon(f.indices(), nv, el.at)?;
                }
                _ => {
                    reader
                        .read(&sp, def)
                        .map_err(|e| element_error(path, &el, &e))?;
                }
            }
        }
    }
    Ok(builder)
}
