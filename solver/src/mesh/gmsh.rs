//! TEMPORARY placeholder until the gmsh reader lands (being written now).
use super::ConformingMesh;
use crate::error::MeshError;
pub fn read(path: &std::path::Path) -> Result<ConformingMesh, MeshError> {
    Err(MeshError::Read { file: path.to_path_buf(), reason: "gmsh reader not yet built".into() })
}
