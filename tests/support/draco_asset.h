// Draco meshes the tests and the fuzz seeds build with libdraco's own mesh builder.
#pragma once

#include <draco/mesh/triangle_soup_mesh_builder.h>

#include <memory>

namespace rtwave::test {

// `faces` triangles in a row with `attributes` generic int32 vec4 attributes, all zero: a stream of a
// few kB (constant data compresses to nearly nothing) that decodes to faces x attributes x 48 bytes
// and more. `position` is the POSITION attribute's id in `mesh`.
struct WideAttributeMesh {
  std::unique_ptr<draco::Mesh> mesh;
  int position = 0;
};

inline WideAttributeMesh wideAttributeMesh(int faces, int attributes) {
  draco::TriangleSoupMeshBuilder builder;
  builder.Start(faces);
  WideAttributeMesh out;
  out.position = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  std::vector<int> generic;
  for (int a = 0; a < attributes; ++a) generic.push_back(builder.AddAttribute(draco::GeometryAttribute::GENERIC, 4, draco::DT_INT32));
  const int32_t zero[4] = {0, 0, 0, 0};
  for (int f = 0; f < faces; ++f) {
    const float p[3][3] = {{float(f), 0, 0}, {float(f) + 1, 0, 0}, {float(f), 1, 0}};
    builder.SetAttributeValuesForFace(out.position, draco::FaceIndex(f), p[0], p[1], p[2]);
    for (int a : generic) builder.SetAttributeValuesForFace(a, draco::FaceIndex(f), zero, zero, zero);
  }
  out.mesh = builder.Finalize();
  return out;
}

}  // namespace rtwave::test
