//! Collision meshes: STL (binary or ASCII, by `stl_io`) and Wavefront OBJ (by `tobj`, faces
//! triangulated), chosen by the file's extension. Vertices are scaled per axis as the URDF's
//! `scale` says.

use crate::geometry::Mesh;
use std::path::Path;

/// Reads the mesh at `path`, scaled by `scale`; the error says what is wrong with the file.
pub fn read(path: &Path, scale: [f64; 3]) -> Result<Mesh, String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let bytes =
        std::fs::read(path).map_err(|e| format!("cannot read '{}': {e}", path.display()))?;
    let scaled = |v: [f64; 3]| [v[0] * scale[0], v[1] * scale[1], v[2] * scale[2]];
    let mesh = match ext.as_str() {
        "stl" => {
            let m = stl_io::read_stl(&mut std::io::Cursor::new(&bytes))
                .map_err(|e| format!("'{}' is not a valid STL file: {e}", path.display()))?;
            Mesh {
                vertices: m
                    .vertices
                    .iter()
                    .map(|v| scaled([v.0[0] as f64, v.0[1] as f64, v.0[2] as f64]))
                    .collect(),
                triangles: m
                    .faces
                    .iter()
                    .map(|f| f.vertices.map(|i| i as u32))
                    .collect(),
            }
        }
        "obj" => {
            let options = tobj::LoadOptions {
                triangulate: true,
                single_index: true,
                ..Default::default()
            };
            let (models, _) =
                tobj::load_obj_buf(&mut std::io::Cursor::new(&bytes), &options, |_| {
                    Err(tobj::LoadError::GenericFailure)
                })
                .map_err(|e| format!("'{}' is not a valid OBJ file: {e}", path.display()))?;
            let mut mesh = Mesh {
                vertices: Vec::new(),
                triangles: Vec::new(),
            };
            for m in &models {
                let base = mesh.vertices.len() as u32;
                for p in m.mesh.positions.chunks_exact(3) {
                    mesh.vertices
                        .push(scaled([p[0] as f64, p[1] as f64, p[2] as f64]));
                }
                for t in m.mesh.indices.chunks_exact(3) {
                    mesh.triangles.push([base + t[0], base + t[1], base + t[2]]);
                }
            }
            mesh
        }
        _ => {
            return Err(format!(
                "'{}': format '.{ext}' is not read, expected an STL (.stl) or OBJ (.obj) file",
                path.display()
            ))
        }
    };
    crate::geometry::check_mesh(&mesh).map_err(|e| format!("'{}': {e}", path.display()))?;
    Ok(mesh)
}
