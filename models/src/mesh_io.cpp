#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/mesh_io.hpp>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <filesystem>
#include <fstream>
#include <iomanip>

namespace fs = std::filesystem;

namespace tactex {

namespace {

const aiScene* importScene(Assimp::Importer& importer, const std::string& path) {
  if (!fs::exists(path)) throw InputError(path, "mesh file not found");
  if (!fs::is_regular_file(path)) throw InputError(path, "mesh path is not a regular file");
  // Triangulate polygons and merge duplicated vertices; no normals or UVs are needed.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS, aiComponent_NORMALS | aiComponent_TEXCOORDS |
                                                          aiComponent_COLORS | aiComponent_MATERIALS |
                                                          aiComponent_TEXTURES);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_RemoveComponent |
                aiProcess_SortByPType);
  if (scene == nullptr) throw InputError(path, std::string("cannot read mesh: ") + importer.GetErrorString());
  if (scene->mNumMeshes == 0) throw InputError(path, "file holds no mesh");
  return scene;
}

TriangleMesh convert(const aiMesh& in, double scale) {
  TriangleMesh out;
  out.vertices.reserve(in.mNumVertices);
  for (unsigned i = 0; i < in.mNumVertices; ++i) {
    const aiVector3D& v = in.mVertices[i];
    out.vertices.emplace_back(static_cast<float>(v.x * scale), static_cast<float>(v.y * scale),
                              static_cast<float>(v.z * scale));
  }
  for (unsigned f = 0; f < in.mNumFaces; ++f) {
    const aiFace& face = in.mFaces[f];
    if (face.mNumIndices != 3) continue;  // points and lines carry no surface
    out.triangles.emplace_back(static_cast<int>(face.mIndices[0]), static_cast<int>(face.mIndices[1]),
                               static_cast<int>(face.mIndices[2]));
  }
  return out;
}

void checkScale(const std::string& path, double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale)) throw InputError(path, "mesh scale must be positive");
}

}  // namespace

TriangleMesh loadMesh(const std::string& path, double scale) {
  checkScale(path, scale);
  Assimp::Importer importer;
  const aiScene* scene = importScene(importer, path);
  TriangleMesh mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) append(mesh, convert(*scene->mMeshes[m], scale));
  if (const std::string problem = mesh.validate(); !problem.empty()) throw InputError(path, problem);
  return mesh;
}

std::vector<TriangleMesh> loadMeshPieces(const std::string& path, double scale) {
  checkScale(path, scale);
  Assimp::Importer importer;
  const aiScene* scene = importScene(importer, path);
  std::vector<TriangleMesh> pieces;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    TriangleMesh piece = convert(*scene->mMeshes[m], scale);
    if (piece.empty()) continue;
    if (const std::string problem = piece.validate(); !problem.empty())
      throw InputError(path, "piece " + std::to_string(m) + ": " + problem);
    pieces.push_back(std::move(piece));
  }
  if (pieces.empty()) throw InputError(path, "file holds no triangles");
  return pieces;
}

void writeObj(const TriangleMesh& mesh, const std::string& path) {
  writeFileAtomically(
      path,
      [&](std::ostream& out) {
        out << std::setprecision(9);
        for (const auto& v : mesh.vertices) out << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
        for (const auto& t : mesh.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
      },
      false);
}

}  // namespace tactex
