//! `nimbus info MESH [--json]`: counts and properties of a mesh.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use nimbus::mesh::{MeshFormat, MeshInfo, Topology, load_mesh};

use super::verbosity::detail;

/// Arguments of `nimbus info`.
#[derive(Debug, Args)]
pub(crate) struct InfoArgs {
    /// The mesh file (.ply, .obj, .stl, .off).
    mesh: PathBuf,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// Prints the summary of one mesh.
pub(crate) fn run(args: &InfoArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let file = load_mesh(&args.mesh).map_err(nimbus::Error::from)?;
    detail!(
        "read {} in {:.1} ms",
        args.mesh.display(),
        start.elapsed().as_secs_f64() * 1e3
    );
    let start = Instant::now();
    let topology = Topology::new(&file.mesh);
    let info = MeshInfo::new(&file.mesh, &topology, file.polygons, file.triangulated);
    detail!(
        "topology and properties in {:.1} ms",
        start.elapsed().as_secs_f64() * 1e3
    );
    if args.json {
        let mut value = serde_json::to_value(&info)?;
        if let Some(obj) = value.as_object_mut() {
            obj.insert("file".into(), args.mesh.display().to_string().into());
            obj.insert("format".into(), serde_json::to_value(file.format)?);
        }
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        let format = match file.format {
            MeshFormat::Ply => "PLY",
            MeshFormat::Obj => "OBJ",
            MeshFormat::Stl => "STL",
            MeshFormat::Off => "OFF",
        };
        println!("file                   {} ({format})", args.mesh.display());
        println!("{info}");
    }
    Ok(())
}
