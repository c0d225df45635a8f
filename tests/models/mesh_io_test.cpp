// Mesh files through assimp: OBJ, PLY and STL give the same closed box; bad files are InputErrors.

#include <tactex/models/error.hpp>
#include <tactex/models/mesh_io.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace tactex {
namespace {

const TriangleMesh& referenceBox() {
  static const TriangleMesh box = makeBox({0.2, 0.1, 0.05});
  return box;
}

void writePly(const TriangleMesh& m, const fs::path& path) {
  std::ofstream out(path);
  out << "ply\nformat ascii 1.0\nelement vertex " << m.vertices.size() << "\nproperty float x\nproperty float y\n"
      << "property float z\nelement face " << m.triangles.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& v : m.vertices) out << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& t : m.triangles) out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
}

void writeStl(const TriangleMesh& m, const fs::path& path) {
  std::ofstream out(path);
  out << "solid box\n";
  for (const auto& t : m.triangles) {
    out << " facet normal 0 0 0\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const auto& v = m.vertices[t[k]];
      out << "   vertex " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
    }
    out << "  endloop\n endfacet\n";
  }
  out << "endsolid box\n";
}

TEST(MeshIo, ObjPlyAndStlLoadTheSameClosedBox) {
  const fs::path dir = test::scratchFolder("meshes");
  writeObj(referenceBox(), (dir / "box.obj").string());
  writePly(referenceBox(), dir / "box.ply");
  writeStl(referenceBox(), dir / "box.stl");
  for (const char* name : {"box.obj", "box.ply", "box.stl"}) {
    const TriangleMesh mesh = loadMesh((dir / name).string());
    EXPECT_EQ(mesh.triangles.size(), 12u) << name;
    EXPECT_TRUE(isClosedManifold(mesh)) << name << ": duplicate vertices must be joined";
    EXPECT_NEAR(signedVolume(mesh), 0.2 * 0.1 * 0.05, 1e-8) << name;
  }
  // Scale multiplies coordinates (e.g. a mesh in millimetres).
  EXPECT_NEAR(signedVolume(loadMesh((dir / "box.obj").string(), 10.0)), 1000 * 0.2 * 0.1 * 0.05, 1e-5);
}

TEST(MeshIo, PiecesKeepEveryMeshOfTheFile) {
  const fs::path dir = test::scratchFolder("pieces");
  std::ofstream out(dir / "two.obj");
  out << "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
      << "o b\nv 2 0 0\nv 3 0 0\nv 2 1 0\nv 2 0 1\nf 5 7 6\nf 5 6 8\nf 5 8 7\nf 6 7 8\n";
  out.close();
  const auto pieces = loadMeshPieces((dir / "two.obj").string());
  ASSERT_EQ(pieces.size(), 2u);
  for (const auto& p : pieces) EXPECT_NEAR(signedVolume(p), 1.0 / 6.0, 1e-9);
  EXPECT_EQ(loadMesh((dir / "two.obj").string()).triangles.size(), 8u);
}

TEST(MeshIo, MissingCorruptAndEmptyFilesAreInputErrorsNamingTheFile) {
  const fs::path dir = test::scratchFolder("bad");
  std::ofstream(dir / "garbage.stl") << "\x01\x02 this is not a mesh";
  std::ofstream(dir / "empty.obj") << "# nothing\n";
  for (const char* name : {"missing.obj", "garbage.stl", "empty.obj"}) {
    const std::string path = (dir / name).string();
    try {
      loadMesh(path);
      ADD_FAILURE() << name << " loaded";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(loadMesh((dir / "missing.obj").string(), -1.0), InputError);
}

}  // namespace
}  // namespace tactex
