#pragma once
// Hand-built meshes and runs for the fragfind tests: a block of hexahedra (or
// quadrilaterals) with known spacing and density, written through run_file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "frag/h5.h"
#include "frag/mesh.h"
#include "frag/run_file.h"

namespace fragtest {

// A scratch folder per test (<temp>/<prefix>_<pid>_<test name>), removed at the end.
struct TempDir {
  std::filesystem::path p;
  explicit TempDir(const std::string& prefix = "fragfind_test") {
    p = std::filesystem::temp_directory_path() /
        (prefix + "_" + std::to_string(::getpid()) + "_" +
         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
  }
  ~TempDir() { std::filesystem::remove_all(p); }
  std::string operator/(const std::string& n) const { return (p / n).string(); }
};

// An nx x ny plate of quadrilaterals of side h from (x0, 0), one part
// "plate" of steel_4340; volumes and masses left to the caller.
inline frag::Mesh quad_plate(frag::MeshDomain domain, int nx, int ny, double h, double x0 = 0) {
  frag::Mesh m;
  m.type = frag::ElementType::quad4;
  m.domain = domain;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      m.x.insert(m.x.end(), {x0 + i * h, j * h, 0.0});
      m.node_id.push_back(static_cast<std::int64_t>(m.node_id.size()));
    }
  auto node = [&](int i, int j) { return static_cast<std::int64_t>(i + (nx + 1) * j); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      m.conn.insert(m.conn.end(), {node(i, j), node(i + 1, j), node(i + 1, j + 1), node(i, j + 1)});
      m.elem_id.push_back(static_cast<std::int64_t>(m.elem_id.size()));
      m.part.push_back(0);
      m.material.push_back(0);
      m.min_scaled_jacobian.push_back(1);
      m.aspect_ratio.push_back(1);
    }
  m.materials = {"steel_4340"};
  m.parts = {frag::PartInfo{"plate", "steel_4340", {0, 0, 0}, true, 0, 0, 0, 0}};
  return m;
}

// Density given to the block's elements (the tests check sums of element
// masses, so any value serves; the materials table is checked against the library).
inline constexpr double kRho = 7850.0;

// A block of nx x ny x nz hexahedra with edge lengths hx, hy, hz, corner at the
// origin; element (i, j, k) has row i + nx (j + ny k) and global id = row
// (unless permuted). Part 0 "casing" (steel_4340, debris), part 1 "fill"
// (composition_b, not debris) holds no element unless `fill_from_k` >= 0 (then
// the layers k >= fill_from_k are fill), part 2 "liner" (ofhc_copper) is empty.
struct Block {
  frag::Mesh mesh;
  int nx = 0, ny = 0, nz = 0;
  double hx = 0, hy = 0, hz = 0;
  std::int64_t elem(int i, int j, int k) const { return i + nx * (j + static_cast<std::int64_t>(ny) * k); }
  std::int64_t node(int i, int j, int k) const {
    return i + (nx + 1) * (j + static_cast<std::int64_t>(ny + 1) * k);
  }
};

inline Block make_block(int nx, int ny, int nz, double hx, double hy, double hz, int fill_from_k = -1) {
  Block b;
  b.nx = nx, b.ny = ny, b.nz = nz, b.hx = hx, b.hy = hy, b.hz = hz;
  frag::Mesh& m = b.mesh;
  m.type = frag::ElementType::hex8;
  m.domain = frag::MeshDomain::full3d;
  m.sector_angle = 2 * 3.14159265358979323846;
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        m.x.insert(m.x.end(), {i * hx, j * hy, k * hz});
        m.node_id.push_back(static_cast<std::int64_t>(m.node_id.size()));
      }
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::int64_t c[8] = {b.node(i, j, k),         b.node(i + 1, j, k),     b.node(i + 1, j + 1, k),
                                   b.node(i, j + 1, k),     b.node(i, j, k + 1),     b.node(i + 1, j, k + 1),
                                   b.node(i + 1, j + 1, k + 1), b.node(i, j + 1, k + 1)};
        m.conn.insert(m.conn.end(), c, c + 8);
        m.elem_id.push_back(static_cast<std::int64_t>(m.elem_id.size()));
        const bool fill = fill_from_k >= 0 && k >= fill_from_k;
        m.part.push_back(fill ? 1 : 0);
        m.material.push_back(fill ? 1 : 0);
        const double v = hx * hy * hz;
        m.volume.push_back(v);
        m.mass.push_back((fill ? 1630.0 : kRho) * v);
        m.min_scaled_jacobian.push_back(1.0);
        m.aspect_ratio.push_back(std::max({hx, hy, hz}) / std::min({hx, hy, hz}));
      }
  m.materials = {"steel_4340", "composition_b", "ofhc_copper"};
  frag::PartInfo casing{"casing", "steel_4340", {0, 0, 0}, true, 0, 0, 0, 0};
  frag::PartInfo fill{"fill", "composition_b", {0, 0, 0}, false, 0, 0, 0, 0};
  frag::PartInfo liner{"liner", "ofhc_copper", {0, 0, 0}, true, 0, 0, 0, 0};
  m.parts = {casing, fill, liner};
  return b;
}

// A plane x = 0 (or y = 0) as a symmetry node set.
inline void add_symmetry_plane(Block& b, int axis, const std::string& name) {
  frag::NodeSet s;
  s.name = name;
  s.kind = "symmetry";
  s.normal = {0, 0, 0};
  s.normal[static_cast<std::size_t>(axis)] = -1;
  for (std::size_t n = 0; n < b.mesh.num_nodes(); ++n)
    if (b.mesh.x[3 * n + static_cast<std::size_t>(axis)] == 0.0) s.nodes.push_back(static_cast<std::int64_t>(n));
  b.mesh.nodesets.push_back(s);
}

// The mesh at rest: positions as in the mesh, zero velocities, all active.
inline frag::Snapshot rest_snapshot(const frag::Mesh& m, double time = 0, long long cycle = 0) {
  frag::Snapshot s;
  s.time = time;
  s.cycle = cycle;
  s.x = m.x;
  s.v.assign(m.x.size(), 0.0);
  s.status.assign(m.num_elements(), 0);
  s.particles.resize(0);
  return s;
}

// Converts element e into a particle at its centre with the mean velocity of its nodes.
inline void convert(const frag::Mesh& m, frag::Snapshot& s, std::int64_t e) {
  s.status[static_cast<std::size_t>(e)] = 1;
  frag::Particles one;
  one.resize(1);
  double c[3] = {0, 0, 0}, v[3] = {0, 0, 0};
  for (int k = 0; k < 8; ++k) {
    const auto n = static_cast<std::size_t>(m.conn[8 * static_cast<std::size_t>(e) + k]);
    for (int d = 0; d < 3; ++d) {
      c[d] += s.x[3 * n + d] / 8;
      v[d] += s.v[3 * n + d] / 8;
    }
  }
  for (int d = 0; d < 3; ++d) {
    one.x[d] = c[d];
    one.v[d] = v[d];
  }
  const auto ue = static_cast<std::size_t>(e);
  one.mass[0] = m.mass[ue];
  one.volume[0] = m.volume[ue];
  one.material[0] = m.material[ue];
  one.conversion_time[0] = s.time;
  one.conversion_strain_rate[0] = 1e5;
  one.source_element[0] = e;
  one.criterion[0] = 1;
  s.particles.push_back_from(one, 0);
}

// Writes a run file with the given snapshots (no run record).
inline void write_run(const std::string& path, const frag::Mesh& m, const std::vector<frag::Snapshot>& snaps) {
  auto f = frag::h5::File::create(path);
  frag::write_run_header(f, m, nullptr);
  for (const auto& s : snaps) frag::append_snapshot(f, s);
}

}  // namespace fragtest
