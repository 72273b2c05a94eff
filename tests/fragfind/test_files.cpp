// The run and fragments files through common (run_file, fragments_file), and
// fragfind whole: in process (run_fragfind) and as a program (exit codes, no
// output on bad input).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "frag/error.h"
#include "frag/fragments_file.h"
#include "frag/materials.h"
#include "frag/run_file.h"
#include "fragfind/driver.h"
#include "synthetic.h"

namespace fs = std::filesystem;
using namespace frag;

namespace {

using fragtest::TempDir;

// Two snapshots of a 6 x 2 x 2 casing block: t = 0 whole; t = 10 us with the
// columns i = 2 and 4 converted (3 fragments) and a damage field.
std::string write_cut_run(const TempDir& d, const std::string& name = "run.h5") {
  auto b = fragtest::make_block(6, 2, 2, 1e-3, 1e-3, 1e-3);
  auto s0 = fragtest::rest_snapshot(b.mesh, 0.0, 0);
  auto s1 = fragtest::rest_snapshot(b.mesh, 1e-5, 250);
  for (std::size_t n = 0; n < b.mesh.num_nodes(); ++n) s1.v[3 * n] = 100.0 + 10 * b.mesh.x[3 * n + 1] / 1e-3;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j) {
      fragtest::convert(b.mesh, s1, b.elem(2, j, k));
      fragtest::convert(b.mesh, s1, b.elem(4, j, k));
    }
  s1.damage.assign(b.mesh.num_elements(), 0.1);
  s1.strain_rate.assign(6 * b.mesh.num_elements(), 2.5e4);
  const std::string path = d / name;
  fragtest::write_run(path, b.mesh, {s0, s1});
  return path;
}

RunRecord test_record() {
  RunRecord r;
  r.program = "fragfind";
  r.command_line = "fragfind (test)";
  return r;
}

int run_exe(const std::string& args, const std::string& err_file) {
  const std::string cmd = std::string(FRAGFIND_EXE) + " " + args + " --quiet > /dev/null 2> " + err_file;
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string slurp(const std::string& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

TEST(RunFile, RoundTripOfMeshSnapshotsAndParticles) {
  TempDir d;
  const auto path = write_cut_run(d);
  auto f = h5::File::open_read(path);
  check_run_schema(f);
  const Mesh m = read_mesh(f.open_group("mesh"));
  EXPECT_EQ(m.num_elements(), 24u);
  const auto list = list_snapshots(f);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[1].time, 1e-5);
  EXPECT_EQ(list[1].cycle, 250);
  EXPECT_EQ(find_snapshot(list, 1e-5 * (1 + 1e-9), path), 1u);
  EXPECT_EQ(find_snapshot(list, 0.0, path), 0u);
  EXPECT_EQ(find_snapshot(list, 1.005e-5, path), 1u);  // within 1% of the spacing (10 us)
  EXPECT_THROW(find_snapshot(list, 1.02e-5, path), Error);
  const auto s = read_snapshot(f, 1, m, {{"nodes/position", "elements/damage", "particles"}});
  EXPECT_EQ(s.status.size(), 24u);
  EXPECT_EQ(s.damage, std::vector<double>(24, 0.1));
  EXPECT_EQ(s.strain_rate.size(), 6u * 24);
  EXPECT_TRUE(s.temperature.empty());
  ASSERT_EQ(s.particles.size(), 8u);
  EXPECT_EQ(s.particles.source_element[0], 2);
  EXPECT_EQ(s.particles.mass[0], m.mass[2]);
  // A requested field that is absent: an error naming the file and the dataset.
  try {
    read_snapshot(f, 1, m, {{"elements/temperature"}});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::bad_input);
    const std::string w = e.what();
    EXPECT_NE(w.find("elements/temperature"), std::string::npos) << w;
    EXPECT_NE(w.find("run.h5"), std::string::npos) << w;
  }
  // A time not in the file lists the times there.
  try {
    find_snapshot(list, 5e-6, path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::bad_input);
    EXPECT_NE(std::string(e.what()).find("1e-05"), std::string::npos) << e.what();
  }
}

TEST(FragmentsFile, RoundTrip) {
  TempDir d;
  FragmentSet s;
  s.time = 3e-5;
  s.cycle = 9;
  s.initial_debris_mass = 2.0;
  s.fragments.resize(2);
  s.fragments.mass = {1.5, 0.25};
  s.fragments.id = {0, 1};
  s.fragments.inertia[6 + 3] = -0.125;
  s.fragments.obb_lengths[0] = std::nan("");
  s.particles.resize(1);
  s.particles.mass[0] = 0.25;
  s.materials = {{"steel_4340"}, {7830}, {4578}};
  s.symmetry_planes.push_back({"symmetry_start", {0, 0, 0}, {0, -1, 0}});
  s.lumped.mass_limit = 0.1;
  s.lumped.momentum[2] = 4;
  s.element_fragment = {0, 0, 1, -1, -2};
  {
    auto f = h5::File::create(d / "f.h5");
    write_fragments_schema(f);
    write_fragment_set(f, s);
  }
  auto f = h5::File::open_read(d / "f.h5");
  const auto r = read_fragments(f);
  EXPECT_EQ(r.fragments.mass, s.fragments.mass);
  EXPECT_EQ(r.fragments.inertia, s.fragments.inertia);
  EXPECT_TRUE(std::isnan(r.fragments.obb_lengths[0]));
  EXPECT_EQ(r.element_fragment, s.element_fragment);
  EXPECT_EQ(r.materials.density, s.materials.density);
  EXPECT_EQ(r.symmetry_planes[0].normal[1], -1);
  EXPECT_EQ(r.lumped.momentum[2], 4);
  EXPECT_EQ(r.particles.mass, s.particles.mass);
}

TEST(Driver, WritesFragmentsXdmfCsvAndTheChangesBetweenTimes) {
  TempDir d;
  const auto run = write_cut_run(d);
  fragfind::Options o;
  o.input = run;
  o.output = d / "fragments.h5";
  o.csv = d / "fragments.csv";
  o.times = {"0", "10 us"};
  ASSERT_EQ(fragfind::run_fragfind(o, test_record()), 0);
  auto f = h5::File::open_read(o.output);
  const auto s = read_fragments(f);
  EXPECT_EQ(s.time, 1e-5);
  ASSERT_EQ(s.fragments.size(), 3u);
  EXPECT_EQ(s.particles.size(), 8u);
  // The materials table is the library's reference density and sound speed.
  const auto lib = MaterialLibrary::builtin();
  EXPECT_EQ(s.materials.name[0], "steel_4340");
  EXPECT_EQ(s.materials.density[0], lib.get("steel_4340").density);
  EXPECT_EQ(s.materials.sound_speed[0], lib.get("steel_4340").c0);
  // Two times: at t = 0 one fragment, the parent of the three at 10 us.
  auto t0 = read_fragment_set(f.open_group("times/000000"));
  EXPECT_EQ(t0.fragments.size(), 1u);
  auto parent = f.open_group("times/000001").read<std::int64_t>("parent");
  EXPECT_EQ(parent, std::vector<std::int64_t>(3, 0));
  EXPECT_TRUE(f.has("provenance"));
  EXPECT_TRUE(fs::exists(d / "fragments.xdmf"));
  EXPECT_NE(slurp(d / "fragments.xdmf").find("fragments.h5:/element_fragment"), std::string::npos);
  // ParaView's view of it: meshio reads the XDMF file (grid, cells, the fragment field).
  if (std::system("/usr/bin/python3 -c 'import meshio' > /dev/null 2>&1") == 0) {
    const std::string py = d / "check.py", res = d / "meshio.txt";
    std::ofstream(py) << "import meshio, sys\n"
                         "r = meshio.xdmf.TimeSeriesReader(sys.argv[1])\n"
                         "pts, cells = r.read_points_cells()\n"
                         "t, pd, cd = r.read_data(0)\n"
                         "f = cd['fragment'][0]\n"
                         "print(len(pts), len(cells[0].data), t, int(max(f)), int(min(f)))\n";
    ASSERT_EQ(std::system(("/usr/bin/python3 " + py + " " + (d / "fragments.xdmf") + " > " + res).c_str()), 0);
    std::istringstream in(slurp(res));
    long long npts = 0, ncells = 0, fmax = 0, fmin = 0;
    double t = 0;
    in >> npts >> ncells >> t >> fmax >> fmin;
    EXPECT_EQ(npts, 7 * 3 * 3);  // (6+1) x (2+1) x (2+1) nodes
    EXPECT_EQ(ncells, 24);
    EXPECT_EQ(t, 1e-5);
    EXPECT_EQ(fmax, 2);   // three fragments
    EXPECT_EQ(fmin, -1);  // and converted elements
  }
  const auto csv = slurp(o.csv);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
  // The output exists: a second run without --force is refused, the file kept.
  EXPECT_THROW(fragfind::run_fragfind(o, test_record()), Error);
  EXPECT_TRUE(fs::exists(o.output));
}

TEST(Driver, ProgramExitCodesAndNoOutputOnBadInput) {
  TempDir d;
  const auto run = write_cut_run(d);
  const std::string out = d / "out.h5", err = d / "err.txt";
  // good
  ASSERT_EQ(run_exe(run + " -o " + out, err), 0) << slurp(err);
  ASSERT_TRUE(fs::exists(out));
  fs::remove(out);
  fs::remove(d / "out.xdmf");
  fs::remove(d / "out_particles.xdmf");

  // a time not in the file
  EXPECT_EQ(run_exe(run + " -o " + out + " --time '7 us'", err), 3);
  EXPECT_NE(slurp(err).find("no snapshot at time"), std::string::npos) << slurp(err);
  EXPECT_FALSE(fs::exists(out));

  // an empty selection (a part without elements)
  EXPECT_EQ(run_exe(run + " -o " + out + " --parts liner", err), 3);
  EXPECT_NE(slurp(err).find("selects no element"), std::string::npos) << slurp(err);
  EXPECT_FALSE(fs::exists(out));

  // a bad --obb value: a usage error
  EXPECT_EQ(run_exe(run + " -o " + out + " --obb above:x", err), 2);
  EXPECT_NE(slurp(err).find("above:N"), std::string::npos) << slurp(err);
  EXPECT_FALSE(fs::exists(out));

  // an unknown part: a usage error
  EXPECT_EQ(run_exe(run + " -o " + out + " --parts nosuch", err), 2);
  EXPECT_FALSE(fs::exists(out));

  // a damage threshold asked for, on a snapshot without the damage field
  EXPECT_EQ(run_exe(run + " -o " + out + " --time 0 --damage-threshold 0.5", err), 3);
  EXPECT_NE(slurp(err).find("elements/damage"), std::string::npos) << slurp(err);
  EXPECT_FALSE(fs::exists(out));

  // a missing dataset
  const auto broken = write_cut_run(d, "broken.h5");
  {
    auto f = h5::File::open_rw(broken);
    H5Ldelete(f.id(), "/snapshots/000001/nodes/velocity", H5P_DEFAULT);
  }
  EXPECT_EQ(run_exe(broken + " -o " + out, err), 3);
  EXPECT_NE(slurp(err).find("nodes/velocity"), std::string::npos) << slurp(err);
  EXPECT_NE(slurp(err).find("broken.h5"), std::string::npos) << slurp(err);
  EXPECT_FALSE(fs::exists(out));

  // a wrong schema, then a wrong version
  const auto wrong = write_cut_run(d, "wrong.h5");
  {
    auto f = h5::File::open_rw(wrong);
    f.set_schema("frag.mesh", 1);
  }
  EXPECT_EQ(run_exe(wrong + " -o " + out, err), 3);
  EXPECT_NE(slurp(err).find("frag.run"), std::string::npos) << slurp(err);
  {
    auto f = h5::File::open_rw(wrong);
    f.set_schema("frag.run", 2);
  }
  EXPECT_EQ(run_exe(wrong + " -o " + out, err), 3);
  EXPECT_NE(slurp(err).find("wrong.h5"), std::string::npos) << slurp(err);
  EXPECT_FALSE(fs::exists(out));

  // not HDF5 at all
  { std::ofstream(d / "text.h5") << "not hdf5\n"; }
  EXPECT_EQ(run_exe(d / "text.h5" + " -o " + out, err), 3);
  EXPECT_FALSE(fs::exists(out));

  // nothing but inputs and the error text are left (no temporary files)
  for (auto& e : fs::directory_iterator(d.p)) {
    const auto n = e.path().filename().string();
    EXPECT_TRUE(n == "run.h5" || n == "broken.h5" || n == "wrong.h5" || n == "text.h5" || n == "err.txt") << n;
  }
}

TEST(Driver, TheSceneRecordedInTheRunOrGivenSetsTheParameters) {
  TempDir d;
  // The run records the default scene with a [fragfind] section added.
  const std::string base = slurp(std::string(FRAG_SOURCE_DIR) + "/scenes/default.toml");
  ASSERT_FALSE(base.empty());
  RunRecord rec = test_record();
  rec.scene_text = base + "\n[fragfind]\nconnectivity = \"node\"\nlump_below = \"1 g\"\n";
  rec.scene_source = "default.toml + [fragfind]";
  auto b = fragtest::make_block(2, 2, 2, 1e-3, 1e-3, 1e-3);
  auto s = fragtest::rest_snapshot(b.mesh, 1e-5, 3);
  for (std::size_t e = 0; e < s.status.size(); ++e) s.status[e] = 1;
  s.status[static_cast<std::size_t>(b.elem(0, 0, 0))] = 0;  // two elements touching at a node
  s.status[static_cast<std::size_t>(b.elem(1, 1, 1))] = 0;
  const std::string run = d / "run.h5";
  {
    auto f = h5::File::create(run);
    write_run_header(f, b.mesh, &rec);
    append_snapshot(f, s);
  }
  fragfind::Options o;
  o.input = run;
  o.output = d / "a.h5";
  ASSERT_EQ(fragfind::run_fragfind(o, test_record()), 0);
  {
    const auto r = read_fragments(h5::File::open_read(o.output));
    EXPECT_EQ(r.connectivity, "node");
    EXPECT_EQ(r.lumped.mass_limit, 1e-3);
    EXPECT_EQ(r.fragments.size(), 0u);  // 2 elements of 7.85 mg: one fragment below 1 g, lumped
    EXPECT_EQ(r.lumped.count, 1);
    EXPECT_EQ(r.lumped.n_elements, 2);
  }
  // The command line overrides the scene.
  o.output = d / "b.h5";
  o.connectivity = "face";
  o.lump_below = "0";
  ASSERT_EQ(fragfind::run_fragfind(o, test_record()), 0);
  {
    const auto r = read_fragments(h5::File::open_read(o.output));
    EXPECT_EQ(r.connectivity, "face");
    EXPECT_EQ(r.fragments.size(), 2u);
    // the output records the scene it was made from
    auto pg = h5::File::open_read(o.output).open_group("provenance");
    EXPECT_NE(pg.attr_string("scene_text").find("[fragfind]"), std::string::npos);
  }
  // A scene file given with --scene replaces the recorded one.
  const std::string scene = d / "edge.toml";
  std::ofstream(scene) << base << "\n[fragfind]\nconnectivity = \"edge\"\n";
  o.output = d / "c.h5";
  o.connectivity.clear();
  o.scene = scene;
  ASSERT_EQ(fragfind::run_fragfind(o, test_record()), 0);
  EXPECT_EQ(read_fragments(h5::File::open_read(o.output)).connectivity, "edge");
}
