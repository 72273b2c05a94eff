// Exodus II through fragfind: a run's snapshot exported (--export-exodus) and
// read back gives the fragments of the run itself (the round trip), also for
// a snapshot whose mesh has split along crack faces. The independent writer
// (the netCDF4 module) is checked by check_exodus_independent.py.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "frag/error.h"
#include "frag/fragments_file.h"
#include "fragfind/driver.h"
#include "fragfind/exodus.h"
#include "synthetic.h"

namespace fs = std::filesystem;
using namespace frag;

namespace {

using fragtest::TempDir;

RunRecord record() {
  RunRecord r;
  r.program = "fragfind";
  r.command_line = "fragfind (test)";
  return r;
}

// A 6 x 3 x 3 block, layers k = 2 of the fill part (not debris), moved and
// spun: column i = 2 converted, column i = 4 damaged past 1, so the casing
// is in three pieces; nodes jittered so that no two masses or sums tie.
fragtest::Block cut_block(frag::Snapshot& s) {
  auto b = fragtest::make_block(6, 3, 3, 1e-3, 1.2e-3, 0.9e-3, 2);
  s = fragtest::rest_snapshot(b.mesh, 2e-5, 400);
  for (std::size_t n = 0; n < b.mesh.num_nodes(); ++n) {
    const double* x = &b.mesh.x[3 * n];
    s.x[3 * n] += 1e-4 * std::sin(7.0 * n) + 3e-4;
    s.x[3 * n + 1] += 1e-4 * std::cos(3.0 * n);
    s.v[3 * n] = 100 + 2e4 * x[1];
    s.v[3 * n + 1] = -50 + 1e4 * x[2] * std::sin(1.0 * n);
    s.v[3 * n + 2] = 30 * std::cos(5.0 * n);
  }
  s.damage.assign(b.mesh.num_elements(), 0.0);
  for (std::size_t e = 0; e < b.mesh.num_elements(); ++e) s.damage[e] = 0.4 + 0.1 * std::sin(1.0 * e);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j) {
      fragtest::convert(b.mesh, s, b.elem(2, j, k));
      s.damage[static_cast<std::size_t>(b.elem(4, j, k))] = 1.0;
    }
  s.pressure.assign(b.mesh.num_elements(), 1e8);
  return b;
}

// Fragments of `input` (run.h5 or .exo) with default parameters.
FragmentSet fragments_of(const TempDir& d, const std::string& input, const std::string& out_name) {
  fragfind::Options o;
  o.input = input;
  o.output = d / out_name;
  EXPECT_EQ(fragfind::run_fragfind(o, record()), 0);
  return read_fragments(h5::File::open_read(o.output));
}

std::string export_exodus(const TempDir& d, const std::string& run) {
  fragfind::Options o;
  o.input = run;
  o.export_exodus = d / "snapshot.exo";
  EXPECT_EQ(fragfind::run_fragfind(o, record()), 0);
  return o.export_exodus;
}

// The same fragments: count, elements, masses, momenta; positions to round-off
// (the export stores initial coordinates and displacements).
void expect_same(const FragmentSet& a, const FragmentSet& b) {
  ASSERT_EQ(a.fragments.size(), b.fragments.size());
  const auto& fa = a.fragments;
  const auto& fb = b.fragments;
  for (std::size_t i = 0; i < fa.size(); ++i) {
    EXPECT_EQ(fa.n_elements[i], fb.n_elements[i]) << i;
    EXPECT_EQ(fa.first_element[i], fb.first_element[i]) << i;
    EXPECT_NEAR(fa.mass[i], fb.mass[i], 1e-15 * fa.mass[i]) << i;
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(fa.velocity[3 * i + c], fb.velocity[3 * i + c], 1e-12 * (1 + std::abs(fa.velocity[3 * i + c])));
      EXPECT_NEAR(fa.center[3 * i + c], fb.center[3 * i + c], 1e-15);
    }
    EXPECT_NEAR(fa.kinetic_energy[i], fb.kinetic_energy[i], 1e-12 * fa.kinetic_energy[i]) << i;
  }
  EXPECT_EQ(a.element_fragment, b.element_fragment);
  EXPECT_NEAR(a.initial_debris_mass, b.initial_debris_mass, 1e-15 * a.initial_debris_mass);
  EXPECT_EQ(a.selection, b.selection);
  EXPECT_EQ(a.time, b.time);
}

}  // namespace

TEST(Exodus, ExportedSnapshotGivesTheRunsFragments) {
  TempDir d;
  Snapshot s;
  auto b = cut_block(s);
  const std::string run = d / "run.h5";
  fragtest::write_run(run, b.mesh, {fragtest::rest_snapshot(b.mesh), s});
  const auto direct = fragments_of(d, run, "direct.h5");
  ASSERT_EQ(direct.fragments.size(), 3u);  // by construction: columns 0-1, 3, 5 of the casing layers
  EXPECT_EQ(direct.fragments.n_elements[0], 2 * 3 * 2);
  const auto exo = export_exodus(d, run);
  {
    fragfind::ExodusReader r(exo, {});
    EXPECT_EQ(r.mesh().num_elements(), b.mesh.num_elements());
    EXPECT_EQ(r.mesh().parts.size(), 2u);  // the parts with elements: casing and fill
    EXPECT_TRUE(r.mesh().parts[0].debris);
    EXPECT_FALSE(r.mesh().parts[1].debris);  // the DEBRIS block property
    ASSERT_EQ(r.steps().size(), 1u);
    EXPECT_EQ(r.steps()[0].time, s.time);
  }
  const auto back = fragments_of(d, exo, "from_exodus.h5");
  expect_same(direct, back);
  // Damaged elements stay broken through DAMAGE, converted ones through STATUS.
  EXPECT_NEAR(back.broken_element_mass, direct.broken_element_mass, 1e-15 * direct.broken_element_mass);
  EXPECT_GT(direct.broken_element_mass, 0);
}

TEST(Exodus, ExportOfASplitMeshSnapshot) {
  // Faces mode: the snapshot has its own nodes; the elements i >= 3 took
  // copies of the nodes at x = 3h, so the casing is in two pieces.
  TempDir d;
  auto b = fragtest::make_block(6, 2, 2, 1e-3, 1e-3, 1e-3);
  auto s = fragtest::rest_snapshot(b.mesh, 1e-5, 100);
  s.node_id = b.mesh.node_id;
  s.conn = b.mesh.conn;
  std::int64_t next = static_cast<std::int64_t>(b.mesh.num_nodes());
  std::map<std::int64_t, std::int64_t> copy;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 3; i < 6; ++i) {
        const auto e = static_cast<std::size_t>(b.elem(i, j, k));
        for (int c = 0; c < 8; ++c) {
          auto& n = s.conn[8 * e + c];
          if (b.mesh.x[3 * static_cast<std::size_t>(n)] != 3e-3) continue;
          if (!copy.count(n)) {
            copy[n] = next++;
            s.node_id.push_back(1000 + n);
            for (int q = 0; q < 3; ++q) s.x.push_back(b.mesh.x[3 * static_cast<std::size_t>(n) + q] + (q == 0 ? 2e-4 : 0));
            s.v.insert(s.v.end(), {50.0, 0.0, 0.0});
          }
          n = copy[n];
        }
      }
  const std::string run = d / "run.h5";
  fragtest::write_run(run, b.mesh, {s});
  const auto direct = fragments_of(d, run, "direct.h5");
  ASSERT_EQ(direct.fragments.size(), 2u);
  const auto exo = export_exodus(d, run);
  {
    fragfind::ExodusReader r(exo, {});
    EXPECT_EQ(r.mesh().num_nodes(), s.node_id.size());
    // The copies start where their originals were: the displacement carries the opening.
    const auto back = r.read_step(0);
    ASSERT_EQ(back.x.size(), s.x.size());
    for (std::size_t i = 0; i < s.x.size(); ++i) EXPECT_NEAR(back.x[i], s.x[i], 1e-18);
  }
  expect_same(direct, fragments_of(d, exo, "from_exodus.h5"));
}

TEST(Exodus, OptionsThatDoNotFitTheInputAreRefused) {
  TempDir d;
  Snapshot s;
  auto b = cut_block(s);
  const std::string run = d / "run.h5";
  fragtest::write_run(run, b.mesh, {s});
  fragfind::Options o;
  o.input = run;
  o.output = d / "f.h5";
  o.steps = {1};  // --step is for Exodus II inputs
  try {
    fragfind::run_fragfind(o, record());
    FAIL() << "--step on a run file was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::usage);
  }
  const auto exo = export_exodus(d, run);
  fragfind::Options x;
  x.input = exo;
  x.export_exodus = d / "again.exo";  // an Exodus II input is not exported
  EXPECT_THROW(fragfind::run_fragfind(x, record()), Error);
  x.export_exodus.clear();
  x.output = d / "g.h5";
  x.exodus.damage = "NOSUCH";
  x.exodus.damage_given = true;
  try {
    fragfind::run_fragfind(x, record());
    FAIL() << "a missing variable was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::bad_input);
    EXPECT_NE(std::string(e.what()).find("NOSUCH"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("snapshot.exo"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(d / "g.h5"));
}

TEST(Exodus, QuadMeshRoundTrip) {
  // 2D: a 4 x 2 plate of quadrilaterals (QUAD4 blocks, two coordinates), the
  // column i = 1 converted: two pieces of 2 and 4 elements, through the export.
  TempDir d;
  const int nx = 4, ny = 2;
  const double h = 1e-3;
  Mesh m = fragtest::quad_plate(MeshDomain::axisymmetric, nx, ny, h, 0.05);  // ring masses: the export's MASS keeps them
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double r = 0.05 + (i + 0.5) * h;
      m.volume.push_back(2 * 3.14159265358979323846 * r * h * h);
      m.mass.push_back(fragtest::kRho * m.volume.back());
    }
  auto s = fragtest::rest_snapshot(m, 5e-6, 10);
  for (std::size_t n = 0; n < m.num_nodes(); ++n) s.v[3 * n] = 200 + 1e5 * m.x[3 * n + 1];
  for (int j = 0; j < ny; ++j) s.status[static_cast<std::size_t>(1 + nx * j)] = 1;
  const std::string run = d / "run.h5";
  fragtest::write_run(run, m, {s});
  const auto direct = fragments_of(d, run, "direct.h5");
  ASSERT_EQ(direct.fragments.size(), 2u);
  EXPECT_EQ(direct.fragments.n_elements[0], 4);
  const auto exo = export_exodus(d, run);
  {
    fragfind::ExodusReader r(exo, {});
    EXPECT_EQ(r.mesh().type, ElementType::quad4);
    EXPECT_EQ(r.mesh().num_nodes(), m.num_nodes());
  }
  expect_same(direct, fragments_of(d, exo, "from_exodus.h5"));
}
