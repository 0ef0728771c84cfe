//! `nimbus info MESH [--json]`: counts and properties of a mesh.

use std::path::PathBuf;

use clap::Args;
use nimbus::mesh::{MeshInfo, Topology, load_mesh};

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
    let file = load_mesh(&args.mesh).map_err(nimbus::Error::from)?;
    let topology = Topology::new(&file.mesh);
    let info = MeshInfo::new(&file.mesh, &topology, file.polygons, file.triangulated);
    if args.json {
        let mut value = serde_json::to_value(&info)?;
        if let Some(obj) = value.as_object_mut() {
            obj.insert("file".into(), args.mesh.display().to_string().into());
            obj.insert("format".into(), serde_json::to_value(file.format)?);
        }
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        println!(
            "file                   {} ({:?})",
            args.mesh.display(),
            file.format
        );
        println!("{info}");
    }
    Ok(())
}
