// Restart from every checkpoint (issue #16): a run with particles, the
// particle-mesh contact and (one variant) SPH motion keeps a copy of its work
// folder at each checkpoint; the run resumed from each copy must give a run
// file equal bit for bit, dataset by dataset and attribute by attribute, to
// the run never stopped (the provenance aside: date, command line).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <string>

#include "frag/error.h"
#include "frag/h5.h"
#include "frag/progress.h"
#include "frag/record.h"
#include "frag/run_file.h"
#include "frag/scene.h"
#include "h5_compare.h"
#include "solver/driver.h"
#include "solver_test_util.h"

namespace fs = std::filesystem;
using namespace frag::solver;

namespace {

// One thread for the test's runs (results do not depend on the thread count,
// test_determinism.cpp): the many short runs of these tests, on a machine
// whose cores ctest shares out, ran ten times slower on two.
struct OneThread {
  int before = omp_get_max_threads();
  OneThread() { omp_set_num_threads(1); }
  ~OneThread() { omp_set_num_threads(before); }
};

// A box of 6 x 6 x 8 elements of 0.5 mm, charge below z = 1.5 mm, iron
// above; symmetry at x = 0 and y = 0, the other faces free.
frag::Mesh restart_box() { return solver_test::plate_on_charge(6, 6, 8, 3e-3, 3e-3, 4e-3, 1.5e-3); }

// The same in axisymmetry: 6 x 8 quadrilaterals in (r, z) from the axis.
frag::Mesh restart_box_axi() {
  frag::Mesh m = solver_test::make_quad_box(frag::MeshDomain::axisymmetric, 6, 8, 0.0, 3e-3, 4e-3,
                                            {"armco_iron", "composition_b"},
                                            [](double, double z) { return z < 1.5e-3 ? 1 : 0; });
  m.parts[0].name = "plate";
  m.parts[1].name = "charge";
  for (auto& ns : m.nodesets)
    if (ns.kind == "symmetry" && ns.name != "ymin") ns.kind = "surface";
  return m;
}

// The test's scene with a checkpoint every `interval` and the extra [fracture] keys.
frag::Scene restart_scene(const std::string& interval, const std::string& extra_fracture_keys) {
  const std::string path = std::string(SOLVER_TEST_DATA) + "/restart_scene.toml";
  std::string text = frag::Scene::load(path).text();
  const std::string key = "checkpoint_interval = ";
  const auto k = text.find(key);
  text.replace(k, text.find('\n', k) - k, key + "\"" + interval + "\"");
  const std::string sec = "[fracture]\n";
  text.insert(text.find(sec) + sec.size(), extra_fracture_keys);
  return frag::Scene::parse(text, path);
}

// The spring energy of the contact at a kept checkpoint (its time history's
// last row; > 0: springs are loaded).
double spring_energy(const fs::path& work) {
  auto f = frag::h5::File::open_read((work / "checkpoint.h5").string());
  for (const auto& c : frag::read_run_history(f))
    if (c.name == "contact_energy") return c.values.empty() ? 0.0 : c.values.back();
  ADD_FAILURE() << "no contact_energy in the history of " << work;
  return 0;
}

// faces: a faces-mode run ([fracture] mode = "faces"), whose checkpoints
// must include some after nodes have split and nodes must split between
// checkpoints (so that restarts resume both before and after splits);
// otherwise the run must have particles and loaded contact springs.
void check_every_checkpoint(const frag::Mesh& mesh, const frag::Scene& scene, const std::string& tag,
                            bool faces = false, bool erodes = false) {
  const OneThread one;
  const fs::path dir = fs::temp_directory_path() / ("solver_restart_every_" + tag + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  frag::set_quiet(true);
  frag::RunRecord rec;
  rec.program = "solver";
  rec.scene_text = scene.text();
  rec.scene_source = scene.source();
  RunOptions a;
  a.input = scene.source();  // stands for the mesh file in the checks of the input
  a.output = (dir / "a.h5").string();
  a.quiet = true;
  a.keep_checkpoints = (dir / "kept").string();
  run(mesh, scene, rec, a);

  std::size_t n = 0, with_particles = 0, with_springs = 0, with_cracks = 0, with_eroded = 0;
  std::set<long long> node_counts;
  for (; fs::exists(dir / "kept" / std::to_string(n)); ++n) {
    const fs::path kept = dir / "kept" / std::to_string(n);
    {
      auto f = frag::h5::File::open_read((kept / "checkpoint.h5").string());
      const auto g = f.open_group("checkpoint");
      if (g.attr_int("num_particles") > 0) ++with_particles;
      if (g.attr_int("crack_nodes_added") > 0 && g.attr_int("crack_pairs_open") > 0) ++with_cracks;
      node_counts.insert(g.attr_int("num_nodes"));
      const auto status = g.read<std::uint8_t>("elements/status", frag::h5::Expect{{-1}, "flag"});
      if (std::count(status.begin(), status.end(), static_cast<std::uint8_t>(frag::ElementStatus::eroded)) > 0)
        ++with_eroded;
    }
    if (spring_energy(kept) > 0) ++with_springs;
    RunOptions b = a;
    b.keep_checkpoints.clear();
    b.output = (dir / ("b" + std::to_string(n) + ".h5")).string();
    fs::copy(kept, b.output + ".work", fs::copy_options::recursive);
    b.restart = true;
    run(mesh, scene, rec, b);
    const auto diff = solver_test::h5_differences(a.output, b.output);
    std::string list;
    for (std::size_t i = 0; i < diff.size() && i < 12; ++i) list += "\n  " + diff[i];
    EXPECT_TRUE(diff.empty()) << tag << ": resumed from checkpoint " << n << ", " << diff.size()
                              << " objects differ:" << list;
    fs::remove(b.output);
  }
  std::printf("%s: %zu checkpoints, %zu with particles, %zu with loaded contact springs, %zu with open cracks, %zu "
              "node counts, %zu with eroded elements\n",
              tag.c_str(), n, with_particles, with_springs, with_cracks, node_counts.size(), with_eroded);
  if (erodes) {
    EXPECT_GE(with_eroded, n / 2);
  }
  // The run is one that exercises what a restart must carry.
  EXPECT_GE(n, 8u);
  if (faces) {
    EXPECT_GE(with_cracks, 2u);
    EXPECT_GE(node_counts.size(), 3u);  // nodes split between checkpoints, more than once
  } else {
    EXPECT_GE(with_particles, n / 2);
    EXPECT_GE(with_springs, 2u);
  }
  fs::remove_all(dir);
}

}  // namespace

// The checkpoint intervals put checkpoints after cycles that converted
// elements under loaded springs (with the contact's `changed` flag missing
// from the checkpoint, the resumed runs differed: ballistic from checkpoint
// 4 of 9, SPH from 5 and 8 of 9, axisymmetric SPH from 8 of 11).
TEST(Restart, BitExactFromEveryCheckpointWithParticlesAndContact) {
  check_every_checkpoint(restart_box(), restart_scene("0.12 us", ""), "ballistic");
}

TEST(Restart, BitExactFromEveryCheckpointWithSphParticles) {
  check_every_checkpoint(restart_box(), restart_scene("0.12 us", "particle_motion = \"sph\"\n"), "sph");
}

TEST(Restart, AxisymmetricBitExactFromEveryCheckpointWithSphParticles) {
  check_every_checkpoint(restart_box_axi(), restart_scene("0.1 us", "particle_motion = \"sph\"\n"), "axi_sph");
}

// Faces mode (issue #14): the plate's iron fails at 1% plastic strain, so
// that cracks open along its faces while the charge converts (its geometric
// criterion); the node count, node ids, connectivity, constraints and the
// crack state change from checkpoint to checkpoint. Every dataset of the
// resumed runs' files (the snapshots' own nodes and connectivity, the open
// pairs, the histories with the cohesive terms) must equal the run never stopped.
TEST(Restart, FacesModeBitExactFromEveryCheckpointWithCracks) {
  const frag::Scene base = restart_scene("0.12 us", "mode = \"faces\"\n");
  const frag::Scene scene = frag::Scene::parse(
      base.text() + "\n[materials.armco_iron]\njc_D1 = 0.01\njc_D2 = 0.0\njc_D3 = 0.0\n", base.source());
  check_every_checkpoint(restart_box(), scene, "faces", true);
}

// The same with distorted_solids = "erode": the plate's elements that the
// shock compresses below min_volume_ratio erode (their mass carried by the
// elements round them, elements/carried) while cracks split nodes; the
// carried masses, the eroded energy and the nodes' merged mass and velocity
// must come back from every checkpoint. With damage_per_direction too: the
// spent damage, three values per element, comes back.
TEST(Restart, FacesModeWithErosionBitExactFromEveryCheckpoint) {
  const frag::Scene base =
      restart_scene("0.12 us", "mode = \"faces\"\ndistorted_solids = \"erode\"\ndamage_per_crack = true\ndamage_per_direction = true\n");
  const frag::Scene scene = frag::Scene::parse(
      base.text() + "\n[materials.armco_iron]\njc_D1 = 0.01\njc_D2 = 0.0\njc_D3 = 0.0\n", base.source());
  check_every_checkpoint(restart_box(), scene, "faces_erode", true, true);
}

// --restart with another scene (issue #16): only the keys of
// restart_changeable_keys() may differ. A run stopped after a checkpoint and
// resumed with a later end time, another output time after the checkpoint and
// another checkpoint interval gives the run file of the new scene run
// without a stop; every other change is refused, naming the key and the
// scene, and leaves the work folder as it was.
TEST(Restart, SceneMayChangeOnlyEndOutputAndCheckpointTimes) {
  const OneThread one;
  const fs::path dir = fs::temp_directory_path() / ("solver_restart_scene_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  frag::set_quiet(true);
  const frag::Mesh mesh = restart_box();
  const std::string base = restart_scene("0.2 us", "").text();
  // The scene's text with the [solver] key `key` set to `value`.
  auto with = [&](std::string text, const std::string& key, const std::string& value) {
    const auto k = text.find("\n" + key + " = ");
    if (k == std::string::npos) {
      const std::string sec = "[solver]\n";
      text.insert(text.find(sec) + sec.size(), key + " = " + value + "\n");
    } else {
      text.replace(k + 1, text.find('\n', k + 1) - k - 1, key + " = " + value);
    }
    return text;
  };
  const std::string a_text = with(with(base, "end_time", "\"0.8 us\""), "output_times", "[\"0 us\", \"0.4 us\"]");
  const std::string b_text = with(with(with(a_text, "end_time", "\"1.2 us\""), "output_times",
                                       "[\"0 us\", \"0.4 us\", \"1.0 us\"]"),
                                  "checkpoint_interval", "\"0.3 us\"");
  auto scene = [&](const std::string& text, const std::string& name) {
    return frag::Scene::parse(text, (dir / name).string());
  };
  const frag::Scene sa = scene(a_text, "a.toml"), sb = scene(b_text, "b.toml");
  auto record = [](const frag::Scene& s) {
    frag::RunRecord r;
    r.program = "solver";
    r.scene_text = s.text();
    r.scene_source = s.source();
    return r;
  };
  RunOptions o;
  o.input = std::string(SOLVER_TEST_DATA) + "/restart_scene.toml";  // stands for the mesh file (its checksum)
  o.quiet = true;
  o.output = (dir / "b_uninterrupted.h5").string();
  run(mesh, sb, record(sb), o);

  o.output = (dir / "a_then_b.h5").string();
  o.stop_after = 0.5e-6;  // the last checkpoint at 0.4 us, two snapshots written
  ASSERT_TRUE(run(mesh, sa, record(sa), o).stopped);
  o.stop_after = -1;
  o.restart = true;
  const fs::path work = o.output + ".work";
  fs::copy(work, dir / "work_copy", fs::copy_options::recursive);

  // Refused: each names the key and the scene, exit code 3 (bad input).
  auto refused = [&](const std::string& text, const std::vector<std::string>& keys) {
    const frag::Scene sc = scene(text, "other.toml");
    try {
      run(mesh, sc, record(sc), o);
      ADD_FAILURE() << "a restart with " << keys.front() << " changed was accepted";
    } catch (const frag::Error& e) {
      EXPECT_EQ(e.code(), frag::ExitCode::bad_input) << e.what();
      const std::string m = e.what();
      std::printf("refused: %s\n", m.c_str());
      EXPECT_NE(m.find((dir / "other.toml").string()), std::string::npos) << m;
      for (const auto& k : keys) EXPECT_NE(m.find(k), std::string::npos) << "no " << k << " in: " << m;
    }
    // the work folder as it was: the checkpoint untouched
    EXPECT_TRUE(solver_test::h5_differences((work / "checkpoint.h5").string(),
                                            (dir / "work_copy" / "checkpoint.h5").string(), {})
                    .empty());
  };
  refused(with(b_text, "dt_factor", "0.5"), {"[solver] dt_factor"});
  refused(with(b_text, "history_interval", "2"), {"[solver] history_interval"});
  {
    std::string t = b_text;
    t.insert(t.find("min_volume_ratio = 0.95"), "max_aspect_ratio = 4\n");
    t.replace(t.find("min_volume_ratio = 0.95"), 23, "min_volume_ratio = 0.9");
    refused(t, {"[fracture] min_volume_ratio", "[fracture] max_aspect_ratio"});
  }
  refused(b_text + "\n[materials.armco_iron]\njc_A = 2.0e8\n", {"[materials.armco_iron] jc_A"});
  {
    std::string t = b_text;
    t.replace(t.find("name = \"charge\""), 15, "name = \"explosive\"");
    refused(t, {"[[part]] #2 name"});
  }
  refused(with(with(b_text, "output_times", "[\"0 us\"]"), "end_time", "\"0.3 us\""), {"[solver] end_time"});
  refused(with(b_text, "output_times", "[\"0 us\", \"0.35 us\", \"1.0 us\"]"), {"[solver] output_times"});
  // The same scene in other words (units, a default written out) is no change.
  EXPECT_TRUE(frag::scene_differences(sa, scene(with(with(a_text, "end_time", "8e-7"), "dt_growth", "1.2"), "c.toml"))
                  .empty());

  // Accepted: the new end, output times and checkpoint interval.
  const RunSummary s = run(mesh, sb, record(sb), o);
  EXPECT_EQ(s.snapshots, 4u);  // 0, 0.4, 1.0 and the new end time 1.2 us
  const auto diff = solver_test::h5_differences((dir / "b_uninterrupted.h5").string(), o.output);
  std::string list;
  for (std::size_t i = 0; i < diff.size() && i < 12; ++i) list += "\n  " + diff[i];
  EXPECT_TRUE(diff.empty()) << diff.size() << " objects differ:" << list;
  fs::remove_all(dir);
}
