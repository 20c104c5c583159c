#include <deque>
#include <utility>

#include "rtwave/accel/blas.h"

namespace rtwave {

uint32_t appendBlasRecords(const Blas& blas, std::vector<BlasRecord>& records) {
  const uint32_t root = uint32_t(records.size());
  records.push_back({});
  // (node in blas.nodes, its record): breadth first, so each node's children become one run.
  std::deque<std::pair<uint32_t, uint32_t>> queue{{0u, root}};
  while (!queue.empty()) {
    const auto [index, record] = queue.front();
    queue.pop_front();
    const BvhWideNode& wide = blas.nodes[index];
    BlasNode node;
    static_cast<WideChildren&>(node) = wide;
    node.firstChild = uint32_t(records.size());
    for (uint32_t c = 0; c < kBlasWidth; ++c) {
      const uint8_t meta = wide.meta[c];
      if (meta == kWideEmpty) continue;
      if (meta == 0) {
        queue.emplace_back(wide.ref[c], uint32_t(records.size()));
        records.push_back({});
        continue;
      }
      for (uint32_t t = 0; t < meta; ++t) {
        BlasRecord leaf;
        leaf.triangle = blas.triangles[wide.ref[c] + t];
        records.push_back(leaf);
      }
    }
    records[record].node = node;
  }
  return root;
}

}  // namespace rtwave
