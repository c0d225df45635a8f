#pragma once
// Mesh files through assimp: OBJ, PLY, STL. Assimp stays inside mesh_io.cpp.

#include <tactex/models/mesh.hpp>

#include <string>
#include <vector>

namespace tactex {

/// All meshes of the file merged into one, vertices multiplied by `scale`. Throws InputError naming
/// the file when it is missing, unreadable, or has no triangles.
TriangleMesh loadMesh(const std::string& path, double scale = 1.0);

/// Every mesh of the file as its own piece (for convex decompositions such as YCB's collision_vhacd.obj).
std::vector<TriangleMesh> loadMeshPieces(const std::string& path, double scale = 1.0);

/// Writes an ASCII OBJ (atomically: temporary name, then rename).
void writeObj(const TriangleMesh& mesh, const std::string& path);

}  // namespace tactex
