// Writes src/materials/albedo_tables_data.cpp: the microfacet albedo tables (albedo_tables.h).
//   make_albedo_tables > src/materials/albedo_tables_data.cpp
// Regenerate whenever microfacet.cpp or the tables' layout change; rtwave_render_tests checks that
// the checked-in entries are the computed ones.
#include <cstdio>
#include <vector>

#include "materials/albedo_tables.h"

int main() {
  using namespace rtwave::albedo;
  std::vector<float> t(kTableFloats);
  computeTables(t.data(), 256, 128);
  std::printf("// Written by tools/make_albedo_tables (quadrature: 256^2 points per 2D entry, 128^2 per glass\n"
              "// entry). Do not edit: regenerate.\n"
              "#include \"materials/albedo_tables.h\"\n\nnamespace rtwave::albedo {\nnamespace {\n"
              "const float kTables[kTableFloats] = {\n");
  for (size_t i = 0; i < t.size(); ++i) std::printf("%s%.9g,%s", i % 8 ? " " : "    ", double(t[i]), i % 8 == 7 ? "\n" : "");
  std::printf("};\n}  // namespace\n\nstd::span<const float> tables() {\n  return kTables;\n}\n\n}  // namespace rtwave::albedo\n");
  return 0;
}
