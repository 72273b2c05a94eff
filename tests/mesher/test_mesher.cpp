// The mesher: counts, volumes and masses against the analytic geometry, element
// validity, topology (Euler characteristic, no orphan or duplicate nodes, a
// conforming interface), sectors, 2D domains, and every bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

#include "frag/error.h"
#include "frag/h5.h"
#include "frag/mesh.h"
#include "frag/record.h"
#include "frag/scene.h"
#include "mesher/mesher.h"

namespace fs = std::filesystem;
using namespace frag;
using frag::mesher::Options;

namespace {
constexpr double kPi = 3.14159265358979323846;
const double Ri = 0.0381, Ro = 0.05715, L = 0.203, Lc = 0.3554;

toml::table reference() { return toml::parse_file(std::string(MESHER_DATA_DIR) + "/reference.toml"); }
double ref(const char* key) { return reference()[key].value<double>().value(); }

// The Test 2 geometry (casing and charge with its end extensions) in a given domain.
std::string cylinder_scene(const std::string& size, const std::string& domain, bool with_charge = true,
                           int wall = 3, const std::string& extra = "") {
  std::string s = R"([scene]
name = "t"
[[part]]
name = "casing"
material = "armco_iron"
inner_radius = "38.1 mm"
outer_radius = "57.15 mm"
z_min = "0 mm"
z_max = "203 mm"
)";
  if (with_charge)
    s += R"([[part]]
name = "charge"
material = "composition_b"
outer_radius = "38.1 mm"
z_min = "-88.9 mm"
z_max = "266.5 mm"
)";
  s += "[mesh]\nsize = " + size + "\nwall_elements = " + std::to_string(wall) + "\n[domain]\n" + domain + "\n" + extra;
  return s;
}

Mesh build(const std::string& text, mesher::Plan* plan = nullptr) {
  Scene sc = Scene::parse(text, "test.toml");
  return mesher::build_mesh(sc, mesher::options_from_scene(sc), plan);
}

std::vector<double> part_sums(const Mesh& m, const std::vector<double>& v) {
  std::vector<double> s(m.parts.size(), 0.0);
  for (std::size_t e = 0; e < m.num_elements(); ++e) s[m.part[e]] += v[e];
  return s;
}

void expect_valid_elements(const Mesh& m) {
  const int npe = m.npe();
  std::size_t bad = 0;
  for (std::size_t e = 0; e < m.num_elements(); ++e) {
    double xyz[24], det[8];
    for (int k = 0; k < npe; ++k)
      for (int d = 0; d < 3; ++d) xyz[3 * k + d] = m.x[3 * m.conn[e * npe + k] + d];
    corner_jacobians(m.type, xyz, det);
    for (int k = 0; k < npe; ++k) bad += det[k] > 0 ? 0 : 1;
  }
  EXPECT_EQ(bad, 0u) << "non-positive corner Jacobians";
}

std::string tmpdir(const std::string& name) {
  auto d = fs::temp_directory_path() / ("frag_test_mesher_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d.string();
}

struct RunResult {
  int code;
  std::string err;
};
RunResult run_mesher(const std::string& args, const std::string& dir) {
  std::string errf = dir + "/stderr.txt";
  std::string cmd = std::string(MESHER_EXE) + " " + args + " >/dev/null 2>" + errf;
  int st = std::system(cmd.c_str());
  std::ifstream f(errf);
  std::stringstream ss;
  ss << f.rdbuf();
  fs::remove(errf);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, ss.str()};
}
}  // namespace

TEST(Mesher, PaperResolutionTest2MassesCountsAndValidity) {
  // The paper's resolution: 2 mm, ten elements through the wall.
  std::string text;
  {
    std::ifstream f(std::string(FRAG_SCENES_DIR) + "/mock_holt_test2.toml");
    std::stringstream ss;
    ss << f.rdbuf();
    text = ss.str();
  }
  mesher::Plan plan;
  Mesh m = build(text, &plan);
  EXPECT_EQ(m.num_elements(), plan.elements_kept);
  // Casing: 10 through the wall x elements around x 2 mm layers over 203 mm.
  std::size_t casing = 0;
  for (auto p : m.part) casing += p == 0 ? 1 : 0;
  EXPECT_EQ(casing, 10u * plan.elements_around * std::lround(0.203 / 0.002));
  auto mass = part_sums(m, m.mass);
  const double tol = ref("paper_resolution_tolerance");
  EXPECT_NEAR(mass[0] / ref("test2_casing_mass"), 1.0, tol) << "casing " << mass[0] << " kg";
  EXPECT_NEAR(mass[1] / ref("test2_charge_mass"), 1.0, tol) << "charge " << mass[1] << " kg";
  RecordProperty("casing_mass_kg", std::to_string(mass[0]));
  RecordProperty("charge_mass_kg", std::to_string(mass[1]));
  expect_valid_elements(m);
  for (double q : m.min_scaled_jacobian) ASSERT_GT(q, 0.3);
}

TEST(Mesher, VolumesWithinTheChordDeficitAtAnyResolution) {
  for (std::string size : {"\"12 mm\"", "\"7 mm\"", "\"4.5 mm\""}) {
    for (std::string dom : {"kind = \"full3d\"", "kind = \"sector\"\nsector_angle = \"45 deg\"",
                            "kind = \"sector\"\nsector_angle = \"120 deg\""}) {
      mesher::Plan plan;
      Mesh m = build(cylinder_scene(size, dom), &plan);
      double frac = m.sector_angle / (2 * kPi);
      double N = plan.elements_around / frac;  // elements around the full circle
      double deficit = std::pow(2 * kPi / N, 2) / 6;
      auto vol = part_sums(m, m.volume);
      double v_casing = kPi * (Ro * Ro - Ri * Ri) * L * frac, v_charge = kPi * Ri * Ri * Lc * frac;
      const double slack = ref("chord_slack");
      for (auto [v, exact] : {std::pair{vol[0], v_casing}, std::pair{vol[1], v_charge}}) {
        EXPECT_LE(v, exact * (1 + slack)) << size << " " << dom;
        EXPECT_GE(v, exact * (1 - deficit - slack)) << size << " " << dom << " deficit " << deficit;
      }
      expect_valid_elements(m);
    }
  }
}

TEST(Mesher, TopologyEulerCharacteristicNoOrphansNoDuplicatesConformingInterface) {
  // A filled cylinder is a solid ball topologically (chi = 1); a tube alone a solid torus (chi = 0).
  Mesh m = build(cylinder_scene("\"6 mm\"", "kind = \"full3d\""));
  auto t = mesher::topology(m, 1e-7);
  EXPECT_EQ(t.euler(), 1);
  EXPECT_EQ(t.orphan_nodes, 0u);
  EXPECT_EQ(t.duplicate_nodes, 0u);
  EXPECT_EQ(t.overshared_faces, 0u);
  // Conforming wall-fill interface: no surface face lies on r = Ri where the casing is.
  std::size_t on_interface = 0;
  for (auto& f : mesher::boundary_faces(m)) {
    double r = 0, z = 0;
    for (auto n : f) {
      r += std::hypot(m.x[3 * n], m.x[3 * n + 1]) / 4;
      z += m.x[3 * n + 2] / 4;
    }
    if (std::fabs(r - Ri) < 2e-3 && z > 0 && z < L) ++on_interface;
  }
  EXPECT_EQ(on_interface, 0u);
  Mesh tube = build(cylinder_scene("\"6 mm\"", "kind = \"full3d\"", false));
  EXPECT_EQ(mesher::topology(tube, 1e-7).euler(), 0);
  Mesh sector = build(cylinder_scene("\"6 mm\"", "kind = \"sector\"\nsector_angle = \"90 deg\""));
  auto ts = mesher::topology(sector, 1e-7);
  EXPECT_EQ(ts.euler(), 1);
  EXPECT_EQ(ts.duplicate_nodes, 0u);
}

TEST(Mesher, SectorMassTimesKEqualsTheFullMesh) {
  // Sizes chosen so that sector and full cylinder put nodes at the same angles:
  // the element masses then add up to the same polygonal volume.
  const double rref = Ri;  // the mesher sizes the divisions around at the bore
  for (int k : {8, 3}) {
    double h = k == 8 ? rref * kPi / 32 : rref * kPi / 24;
    std::string size = std::to_string(h);
    Mesh full = build(cylinder_scene(size, "kind = \"full3d\""));
    Mesh sec = build(cylinder_scene(size, "kind = \"sector\"\nsector_angle = \"" + std::to_string(360.0 / k) + " deg\""));
    auto mf = part_sums(full, full.mass), ms = part_sums(sec, sec.mass);
    for (int p = 0; p < 2; ++p) EXPECT_NEAR(k * ms[p] / mf[p], 1.0, 1e-12) << "k = " << k << " part " << p;
  }
}

TEST(Mesher, SymmetryPlanesAxisAndProbeNodeSets) {
  Mesh m = build(cylinder_scene("\"6 mm\"", "kind = \"sector\"\nsector_angle = \"45 deg\"", true, 3,
                                "[[probe]]\nname = \"p\"\nz = \"100 mm\"\n"));
  for (std::string name : {"symmetry_start", "symmetry_end"}) {
    const NodeSet* s = m.find_nodeset(name);
    ASSERT_NE(s, nullptr) << name;
    EXPECT_EQ(s->kind, "symmetry");
    EXPECT_FALSE(s->nodes.empty());
    for (auto n : s->nodes) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d += m.x[3 * n + k] * s->normal[k];
      EXPECT_NEAR(d, 0.0, 1e-9);
    }
    // Outward: every node of the mesh lies on the inner side.
    for (std::size_t i = 0; i < m.num_nodes(); ++i) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d += m.x[3 * i + k] * s->normal[k];
      ASSERT_LE(d, 1e-9);
    }
  }
  const NodeSet* p = m.find_nodeset("probe_p");
  ASSERT_NE(p, nullptr);
  EXPECT_NEAR(p->value, 0.1, 0.003 + 1e-9);  // the nearest layer of 6 mm layers
  for (auto n : p->nodes) {
    EXPECT_NEAR(std::hypot(m.x[3 * n], m.x[3 * n + 1]), Ro, 1e-9);
    EXPECT_DOUBLE_EQ(m.x[3 * n + 2], p->value);
  }
  const NodeSet* axis = m.find_nodeset("axis");
  ASSERT_NE(axis, nullptr);
  EXPECT_FALSE(axis->nodes.empty());
}

TEST(Mesher, TwoDimensionalDomains) {
  // Axisymmetric r-z: each rectangle's ring volume is exact (Pappus), so the parts are exact.
  Mesh a = build(cylinder_scene("\"4 mm\"", "kind = \"axisymmetric\""));
  EXPECT_EQ(a.type, ElementType::quad4);
  auto va = part_sums(a, a.volume);
  EXPECT_NEAR(va[0] / (kPi * (Ro * Ro - Ri * Ri) * L), 1.0, 1e-12);
  EXPECT_NEAR(va[1] / (kPi * Ri * Ri * Lc), 1.0, 1e-12);
  expect_valid_elements(a);
  EXPECT_EQ(mesher::topology(a, 1e-7).euler(), 1);  // a disc
  // Plane strain at mid-length: the cross-section, area per metre within the chord deficit.
  mesher::Plan plan;
  Mesh p = build(cylinder_scene("\"4 mm\"", "kind = \"plane_strain\"\nsector_angle = \"360 deg\"\nsection_z = \"100 mm\""), &plan);
  auto vp = part_sums(p, p.volume);
  double deficit = std::pow(2 * kPi / plan.elements_around, 2) / 6;
  EXPECT_LE(vp[0], kPi * (Ro * Ro - Ri * Ri));
  EXPECT_GE(vp[0], kPi * (Ro * Ro - Ri * Ri) * (1 - deficit - 1e-3));
  expect_valid_elements(p);
  EXPECT_EQ(mesher::topology(p, 1e-7).euler(), 1);
  // In the charge's extension only the charge is there.
  Mesh e = build(cylinder_scene("\"4 mm\"", "kind = \"plane_strain\"\nsector_angle = \"90 deg\"\nsection_z = \"-50 mm\""));
  for (auto q : e.part) EXPECT_EQ(q, 1);
}

TEST(Mesher, BadInputsGiveTheirErrorAndLeaveNoFile) {
  std::string dir = tmpdir("bad");
  std::string good = cylinder_scene("\"12 mm\"", "kind = \"full3d\"");
  auto with = [&](const std::string& a, const std::string& b) {
    std::string t = good;
    auto pos = t.find(a);
    EXPECT_NE(pos, std::string::npos) << a;
    t.replace(pos, a.size(), b);
    return t;
  };
  struct Case {
    std::string name, text, expect;
    int code;
  };
  std::vector<Case> cases = {
      {"missing_key", with("z_max = \"203 mm\"\n", ""), "missing key 'z_max'", 3},
      {"unknown_key", with("[mesh]\n", "[mesh]\nresolution = 3\n"), "unknown key 'resolution'", 3},
      {"wrong_units", with("\"57.15 mm\"", "\"57.15 kg\""), "expected a length", 3},
      {"wrong_type", with("wall_elements = 3", "wall_elements = \"three\""), "expected an integer", 3},
      {"inner_not_below_outer", with("\"57.15 mm\"", "\"38.1 mm\""), "must be below outer_radius", 3},
      {"unknown_material", with("armco_iron", "unobtainium"), "unknown material 'unobtainium'", 3},
      {"memory_over_limit", with("size = \"12 mm\"", "size = \"0.1 mm\""), "needs an estimated", 3},
      {"bad_toml", "[scene\n", "line 1", 3},
  };
  for (auto& c : cases) {
    std::string scene = dir + "/" + c.name + ".toml", out = dir + "/" + c.name + ".h5";
    std::ofstream(scene) << c.text;
    auto r = run_mesher(scene + " -o " + out, dir);
    EXPECT_EQ(r.code, c.code) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(scene), std::string::npos) << c.name << " does not name the file: " << r.err;
  }
  // Unreadable files.
  auto r = run_mesher(dir + "/does_not_exist.toml -o " + dir + "/x.h5", dir);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("cannot read"), std::string::npos) << r.err;
  r = run_mesher(dir + " -o " + dir + "/x.h5", dir);  // a folder
  EXPECT_EQ(r.code, 3) << r.err;
  // Usage errors.
  r = run_mesher("--no-such-option", dir);
  EXPECT_EQ(r.code, 2) << r.err;
  // Nothing was left behind: no output and no temporary file.
  for (auto& f : fs::directory_iterator(dir))
    EXPECT_EQ(f.path().extension(), ".toml") << "left behind: " << f.path();
  // An existing output is not overwritten without --force, and is left intact.
  std::string scene = dir + "/ok.toml", out = dir + "/ok.h5";
  std::ofstream(scene) << good;
  ASSERT_EQ(run_mesher(scene + " -o " + out, dir).code, 0);
  auto size = fs::file_size(out);
  auto time = fs::last_write_time(out);
  r = run_mesher(scene + " -o " + out, dir);
  EXPECT_EQ(r.code, 5);
  EXPECT_NE(r.err.find("--force"), std::string::npos);
  EXPECT_EQ(fs::file_size(out), size);
  EXPECT_EQ(fs::last_write_time(out), time);
  EXPECT_EQ(run_mesher(scene + " -o " + out + " --force", dir).code, 0);
}

TEST(Mesher, FileRoundTripAndRunRecord) {
  std::string dir = tmpdir("rt");
  std::string scene = dir + "/s.toml", out = dir + "/m.h5";
  std::ofstream(scene) << cylinder_scene("\"12 mm\"", "kind = \"sector\"\nsector_angle = \"90 deg\"");
  ASSERT_EQ(run_mesher(scene + " -o " + out + " --force", dir).code, 0);
  EXPECT_TRUE(fs::exists(dir + "/m.xdmf"));
  auto f = h5::File::open_read(out);
  f.check_schema("frag.mesh", 1);
  Mesh m = read_mesh(f);
  Scene sc = Scene::load(scene);
  Mesh direct = mesher::build_mesh(sc, mesher::options_from_scene(sc));
  EXPECT_EQ(m.x, direct.x);
  EXPECT_EQ(m.conn, direct.conn);
  EXPECT_EQ(m.mass, direct.mass);
  EXPECT_EQ(m.nodesets.size(), direct.nodesets.size());
  auto p = f.open_group("provenance");
  EXPECT_EQ(p.attr_string("program"), "mesher");
  EXPECT_EQ(p.attr_string("scene_source"), scene);
  EXPECT_EQ(recorded_scene_text(f), sc.text());
  EXPECT_EQ(f.open_group("provenance/inputs/0").attr_string("sha256").size(), 64u);
}
