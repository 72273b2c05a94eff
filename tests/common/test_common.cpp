// The shared library: HDF5 access, atomic outputs, run record, units, scenes, materials.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common_test_util.h"
#include "frag/error.h"
#include "frag/h5.h"
#include "frag/materials.h"
#include "frag/output.h"
#include "frag/record.h"
#include "frag/scene.h"
#include "frag/units.h"

namespace fs = std::filesystem;
using namespace frag;

namespace {
std::string tmpdir() { return common_test::tmpdir("common"); }
using common_test::message_of;
const char* kScene = R"(
[scene]
name = "t"
[[part]]
name = "casing"
material = "armco_iron"
inner_radius = "38.1 mm"
outer_radius = "57.15 mm"
z_min = 0.0
z_max = "203 mm"
[mesh]
size = "2 mm"
)";
}  // namespace

TEST(H5, RoundTripTypesUnitsAndShapes) {
  std::string p = tmpdir() + "/rt.h5";
  std::vector<double> x = {1, 2, 3, 4, 5, 6};
  std::vector<std::int64_t> i = {-1, 0, 7};
  std::vector<std::uint8_t> u = {0, 1, 255};
  {
    auto f = h5::File::create(p);
    f.set_schema("frag.test", 3);
    auto g = f.create_group("a/b");
    g.write_rows("x", x, 3, "m");
    g.write("i", i, "index");
    g.write("u", u, "flag");
    g.write_strings("s", {"alpha", "", "gamma"});
    g.set_attr("t", 1.5);
    g.set_attr("n", 42);
    g.set_attr("name", "hello");
  }
  auto f = h5::File::open_read(p);
  f.check_schema("frag.test", 3);
  auto g = f.open_group("a/b");
  std::vector<std::size_t> d;
  EXPECT_EQ(g.read<double>("x", {{-1, 3}, "m"}, &d), x);
  EXPECT_EQ(d, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(g.read<std::int64_t>("i"), i);
  EXPECT_EQ(g.read<std::uint8_t>("u"), u);
  EXPECT_EQ(g.read_strings("s"), (std::vector<std::string>{"alpha", "", "gamma"}));
  EXPECT_EQ(g.units("x"), "m");
  EXPECT_DOUBLE_EQ(g.attr_double("t"), 1.5);
  EXPECT_EQ(g.attr_int("n"), 42);
  EXPECT_EQ(g.attr_string("name"), "hello");
  EXPECT_TRUE(f.has("a/b/x"));
  EXPECT_FALSE(f.has("a/c/x"));
}

TEST(H5, LargeDatasetsAreChunkedAndCompressed) {
  std::string p = tmpdir() + "/big.h5";
  std::vector<double> x(300000, 1.0);  // compresses to almost nothing
  {
    auto f = h5::File::create(p);
    f.write_rows("x", x, 3, "m");
  }
  EXPECT_LT(fs::file_size(p), x.size() * sizeof(double) / 20);
  EXPECT_EQ(h5::File::open_read(p).read<double>("x"), x);
}

TEST(H5, ErrorsNameTheFileDatasetAndExpectation) {
  std::string p = tmpdir() + "/err.h5";
  {
    auto f = h5::File::create(p);
    f.set_schema("frag.mesh", 1);
    f.write("v", std::vector<double>{1, 2}, "m/s");
  }
  auto f = h5::File::open_read(p);
  std::string m = message_of([&] { f.check_schema("frag.run", 1); });
  EXPECT_NE(m.find(p), std::string::npos);
  EXPECT_NE(m.find("frag.mesh"), std::string::npos);
  EXPECT_NE(m.find("frag.run"), std::string::npos);
  m = message_of([&] { f.check_schema("frag.mesh", 2); });
  EXPECT_NE(m.find("version 1"), std::string::npos);
  m = message_of([&] { f.read<double>("missing"); });
  EXPECT_NE(m.find("/missing"), std::string::npos);
  EXPECT_NE(m.find("missing dataset"), std::string::npos);
  m = message_of([&] { f.read<double>("v", {{-1, 3}, ""}); });
  EXPECT_NE(m.find("n x 3"), std::string::npos);
  m = message_of([&] { f.read<double>("v", {{}, "m"}); });
  EXPECT_NE(m.find("expected units 'm'"), std::string::npos);
  m = message_of([&] { f.read<std::int64_t>("v"); });
  EXPECT_NE(m.find("int64"), std::string::npos);
  m = message_of([] { h5::File::open_read("/nonexistent/x.h5"); });
  EXPECT_NE(m.find("does not exist"), std::string::npos);
  std::ofstream(tmpdir() + "/not.h5") << "text";
  m = message_of([] { h5::File::open_read(tmpdir() + "/not.h5"); });
  EXPECT_NE(m.find("not an HDF5 file"), std::string::npos);
}

TEST(AtomicOutput, NoFileWhenNotCommittedAndNoSilentOverwrite) {
  std::string p = tmpdir() + "/out.h5";
  fs::remove(p);
  std::string temp;
  try {
    AtomicOutput out(p, false);
    temp = out.temp_path();
    auto f = h5::File::create(out.temp_path());
    EXPECT_TRUE(fs::exists(temp));
    throw std::runtime_error("interrupted");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(fs::exists(p));
  EXPECT_FALSE(fs::exists(temp));
  {
    AtomicOutput out(p, false);
    { auto f = h5::File::create(out.temp_path()); }
    out.commit();
  }
  EXPECT_TRUE(fs::exists(p));
  EXPECT_NE(message_of([&] { AtomicOutput out(p, false); }).find("exists; use --force"), std::string::npos);
  try {
    AtomicOutput out(p, false);
    FAIL() << "overwrote without --force";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::output);
  }
  EXPECT_NO_THROW(AtomicOutput(p, true));
  try {
    AtomicOutput out(p, true, {p});
    FAIL() << "accepted its input as output";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("never modifies its input"), std::string::npos);
  }
}

TEST(Record, Sha256KnownVectors) {
  // FIPS 180-2 examples.
  EXPECT_EQ(sha256_hex("abc", 3), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("", 0), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  std::string m = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  EXPECT_EQ(sha256_hex(m.data(), m.size()), "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Record, WrittenAndReadBackWithInputsAndHistory) {
  std::string d = tmpdir();
  std::string in = d + "/in.h5", out = d + "/out.h5", scene = d + "/s.toml";
  std::ofstream(scene) << kScene;
  {
    auto f = h5::File::create(in);
    f.set_schema("frag.mesh", 1);
    RunRecord r;
    r.program = "first";
    r.scene_text = kScene;
    r.write(f);
  }
  RunRecord r;
  r.program = "second";
  r.scene_text = kScene;
  r.scene_source = scene;
  r.seed = 7;
  r.add_option("alpha", 2.5);
  r.add_input(in);
  r.add_input(scene);
  {
    auto f = h5::File::create(out);
    r.write(f);
  }
  auto f = h5::File::open_read(out);
  auto p = f.open_group("provenance");
  EXPECT_EQ(p.attr_string("program"), "second");
  EXPECT_EQ(p.attr_int("seed"), 7);
  EXPECT_NE(p.attr_string("options").find("alpha = 2.5"), std::string::npos);
  EXPECT_FALSE(p.attr_string("git_hash").empty());
  EXPECT_FALSE(p.attr_string("compiler").empty());
  EXPECT_EQ(f.open_group("provenance/inputs/0").attr_string("sha256"), sha256_file(in));
  EXPECT_EQ(f.open_group("provenance/inputs/0").attr_string("schema"), "frag.mesh");
  EXPECT_EQ(f.open_group("provenance/inputs/1").attr_string("schema"), "");
  EXPECT_EQ(f.open_group("provenance/history/0/record").attr_string("program"), "first");
  EXPECT_EQ(recorded_scene_text(f), kScene);
}

TEST(Units, QuantitiesWithUnitsAndDimensionChecks) {
  using units::Dim;
  EXPECT_DOUBLE_EQ(units::parse_quantity("38.1 mm", Dim::length, "k"), 0.0381);
  EXPECT_DOUBLE_EQ(units::parse_quantity("7.98 km/s", Dim::velocity, "k"), 7980);
  EXPECT_DOUBLE_EQ(units::parse_quantity("29.5 GPa", Dim::pressure, "k"), 29.5e9);
  EXPECT_DOUBLE_EQ(units::parse_quantity("10 us", Dim::time, "k"), 1e-5);
  EXPECT_DOUBLE_EQ(units::parse_quantity("1 grain", Dim::mass, "k"), 6.479891e-5);
  EXPECT_DOUBLE_EQ(units::parse_quantity("100 MPa m^1/2", Dim::toughness, "k"), 1e8);
  EXPECT_NEAR(units::parse_quantity("45 deg", Dim::angle, "k"), units::pi / 4, 1e-15);
  std::string m = message_of([] { units::parse_quantity("57.15 kg", Dim::length, "key part[0].outer_radius"); });
  EXPECT_NE(m.find("outer_radius"), std::string::npos);
  EXPECT_NE(m.find("is a mass, expected a length"), std::string::npos);
  m = message_of([] { units::parse_quantity("3 furlongs", Dim::length, "k"); });
  EXPECT_NE(m.find("unknown unit 'furlongs'"), std::string::npos);
}

TEST(Materials, LibraryHoldsTheReferenceValuesWithSources) {
  auto lib = MaterialLibrary::builtin();
  const Material& fe = lib.get("armco_iron");
  // docs/materials.md: paper Tables 2 and 3 (modified damage set).
  EXPECT_EQ(fe.density, 7890);
  EXPECT_EQ(fe.jc_A, 175e6);
  EXPECT_EQ(fe.jc_B, 380e6);
  EXPECT_EQ(fe.jc_n, 0.32);
  EXPECT_EQ(fe.jc_D1, 0.15);
  EXPECT_EQ(fe.jc_D3, -1.5);
  EXPECT_NE(fe.sources.at("jc_A").find("[paper]"), std::string::npos);
  const Material& orig = lib.get("armco_iron_jc_original");
  EXPECT_EQ(orig.jc_D1, -2.20);
  EXPECT_EQ(orig.jc_A, 175e6);  // inherited from its base
  const Material& cb = lib.get("composition_b");
  EXPECT_TRUE(cb.is_explosive());
  EXPECT_EQ(cb.detonation_velocity, 7980);
  for (auto n : {"ofhc_copper", "steel_4340", "ideal_gas"}) EXPECT_TRUE(lib.has(n)) << n;
  std::string m = message_of([&] { lib.get("unobtainium"); });
  EXPECT_NE(m.find("unknown material 'unobtainium'"), std::string::npos);
}

TEST(Scene, ParsesUnitsDefaultsAndOverrides) {
  std::string text = std::string(kScene) + "[materials.armco_iron]\njc_A = 200.0e6\n";
  Scene s = Scene::parse(text, "t.toml");
  ASSERT_EQ(s.parts().size(), 1u);
  EXPECT_DOUBLE_EQ(s.parts()[0].outer_radius, 0.05715);
  EXPECT_DOUBLE_EQ(s.section("mesh").number("size"), 0.002);
  EXPECT_EQ(s.section("mesh").integer("wall_elements"), 10);  // default
  EXPECT_EQ(s.materials().get("armco_iron").jc_A, 200e6);
  EXPECT_NE(s.materials().get("armco_iron").sources.at("jc_A").find("scene override"), std::string::npos);
  EXPECT_EQ(s.domain(), MeshDomain::full3d);
  EXPECT_TRUE(s.parts()[0].debris);
}

TEST(Scene, BadInputsNameTheFileAndKey) {
  auto err = [](const std::string& t) { return message_of([&] { Scene::parse(t, "bad.toml"); }); };
  std::string base(kScene);
  auto replace = [&](const std::string& a, const std::string& b) {
    std::string t = base;
    t.replace(t.find(a), a.size(), b);
    return t;
  };
  std::string m = err(base + "[mesh2]\n");
  EXPECT_NE(m.find("bad.toml"), std::string::npos);
  EXPECT_NE(m.find("unknown section 'mesh2'"), std::string::npos);
  m = err(replace("z_min = 0.0", "z_min = 0.0\ncolour = \"red\""));
  EXPECT_NE(m.find("unknown key 'colour'"), std::string::npos);
  m = err(replace("z_min = 0.0\n", ""));
  EXPECT_NE(m.find("missing key 'z_min'"), std::string::npos);
  m = err(replace("\"57.15 mm\"", "\"57.15 kg\""));
  EXPECT_NE(m.find("outer_radius"), std::string::npos);
  EXPECT_NE(m.find("expected a length"), std::string::npos);
  m = err(replace("\"57.15 mm\"", "true"));
  EXPECT_NE(m.find("outer_radius"), std::string::npos);
  m = err(replace("\"57.15 mm\"", "\"30 mm\""));
  EXPECT_NE(m.find("inner_radius"), std::string::npos);
  EXPECT_NE(m.find("must be below outer_radius"), std::string::npos);
  m = err(replace("armco_iron", "unobtainium"));
  EXPECT_NE(m.find("unknown material 'unobtainium'"), std::string::npos);
  m = err("[scene\nname=1");
  EXPECT_NE(m.find("line 1"), std::string::npos);
  m = message_of([] { Scene::load("/nonexistent/scene.toml"); });
  EXPECT_NE(m.find("cannot read"), std::string::npos);
}

// Issue #15, section 4: every vector key follows one convention, the
// domain's coordinates ((x, y, z) in 3D, the mesh's (r, z) or (x, y) in 2D);
// a vector that means nothing in the domain is an input error naming the file
// and the key, never silently zeroed.
TEST(Scene, VectorsFollowTheDomainsCoordinates) {
  auto with = [](const std::string& domain, const std::string& extra) {
    return std::string(kScene) + "[[part]]\nname = \"charge\"\nmaterial = \"composition_b\"\nouter_radius = \"38.1 mm\"\n"
                                 "z_min = \"-20 mm\"\nz_max = \"203 mm\"\n" + extra + "[domain]\n" + domain + "\n";
  };
  const std::string axi = "kind = \"axisymmetric\"";
  const std::string plane = "kind = \"plane_strain\"\nsector_angle = \"360 deg\"\nsection_z = \"100 mm\"";
  // 2D: two numbers, or three with the third 0, in the mesh's coordinates.
  Scene a = Scene::parse(with(axi, "velocity = [0.0, -100.0]\n[[boundary]]\nkind = \"rigid_wall\"\n"
                                   "point = [0.0, \"-20 mm\"]\nnormal = [0.0, -1.0, 0.0]\n"),
                         "a.toml");
  EXPECT_EQ(a.parts()[1].velocity, (std::array<double, 3>{0.0, -100.0, 0.0}));
  EXPECT_EQ(a.boundaries()[0].normal, (std::array<double, 3>{0.0, -1.0, 0.0}));
  EXPECT_EQ(a.boundaries()[0].point, (std::array<double, 3>{0.0, -0.02, 0.0}));
  // The default initiation point, on the axis at the charge's z_min face: (r, z) = (0, z_min).
  EXPECT_EQ(a.initiation_point(), (std::array<double, 3>{0.0, -0.02, 0.0}));
  EXPECT_EQ(Scene::parse(with("kind = \"full3d\"", ""), "b.toml").initiation_point(),
            (std::array<double, 3>{0.0, 0.0, -0.02}));
  EXPECT_EQ(Scene::parse(with(plane, ""), "c.toml").initiation_point(), (std::array<double, 3>{0.0, 0.0, 0.0}));
  Scene given = Scene::parse(with(axi, "[explosive]\ninitiation_point = [\"5 mm\", \"-20 mm\"]\n"), "d.toml");
  EXPECT_EQ(given.initiation_point(), (std::array<double, 3>{0.005, -0.02, 0.0}));
  // A vector written as 2 or 3 numbers resolves to the same recorded value.
  EXPECT_TRUE(scene_differences(Scene::parse(with(axi, "velocity = [0.0, -100.0]\n"), "e.toml"),
                                Scene::parse(with(axi, "velocity = [0.0, -100.0, 0.0]\n"), "f.toml"))
                  .empty());

  auto err = [&](const std::string& domain, const std::string& extra) {
    return message_of([&] { Scene::parse(with(domain, extra), "bad.toml"); });
  };
  auto refused = [](const std::string& m, const std::string& key) {
    return m.find("bad.toml") != std::string::npos && m.find("key '" + key + "'") != std::string::npos;
  };
  const std::string wall = "[[boundary]]\nkind = \"rigid_wall\"\npoint = [0.0, 0.0]\nnormal = ";
  // The issue's cases: a 3D-style velocity [0, 0, -v] on an axisymmetric part, a wall normal [0, 0, -1] in 2D.
  std::string m = err(axi, "velocity = [0.0, 0.0, -100.0]\n");
  EXPECT_TRUE(refused(m, "velocity")) << m;
  EXPECT_NE(m.find("(r, z)"), std::string::npos) << m;
  for (const auto& d : {axi, plane}) {
    m = err(d, wall + "[0.0, 0.0, -1.0]\n");
    EXPECT_TRUE(refused(m, "normal")) << m;
    m = err(d, wall + "[0.0, 0.0]\n");  // no component in the plane
    EXPECT_TRUE(refused(m, "normal")) << m;
    m = err(d, wall + "[0.0, 1.0]\nvelocity = [0.0, 0.0, 5.0]\n");
    EXPECT_TRUE(refused(m, "velocity")) << m;
  }
  m = err(plane, "[explosive]\ninitiation_point = [0.0, 0.0, \"100 mm\"]\n");  // the old 3D-style point
  EXPECT_TRUE(refused(m, "initiation_point")) << m;
  m = err(axi, "[explosive]\ninitiation_point = [\"-1 mm\", 0.0]\n");  // r < 0
  EXPECT_TRUE(refused(m, "initiation_point")) << m;
  // 3D: three numbers.
  m = err("kind = \"full3d\"", "velocity = [0.0, -100.0]\n");
  EXPECT_TRUE(refused(m, "velocity")) << m;
  m = err("kind = \"full3d\"", "velocity = [0.0, -100.0, 0.0, 1.0]\n");
  EXPECT_TRUE(refused(m, "velocity")) << m;
}

TEST(Scene, DocumentationMatchesTheDeclarations) {
  std::ifstream f(std::string(FRAG_DOCS_DIR) + "/scene.md");
  ASSERT_TRUE(f) << "docs/scene.md is missing: run 'mesher --scene-doc > docs/scene.md'";
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(ss.str(), scene_doc()) << "docs/scene.md is out of date: run 'mesher --scene-doc > docs/scene.md'";
}

TEST(H5, NoHandleOutlivesItsScopeOnErrorPaths) {
  std::string p = tmpdir() + "/leak.h5";
  {
    auto f = h5::File::create(p);
    f.set_schema("frag.mesh", 1);
    f.write("v", std::vector<double>{1, 2}, "m");
  }
  for (int i = 0; i < 3; ++i) {
    try {
      auto f = h5::File::open_read(p);
      auto g = f.open_group("/");
      g.read<double>("v", {{-1, 3}, ""});  // wrong shape: throws with the dataset open
    } catch (const Error&) {
    }
    try {
      auto f = h5::File::open_read(p);
      f.check_schema("frag.run", 1);
    } catch (const Error&) {
    }
  }
  EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0);
}

// A killed run leaves NAME.tmp.PID beside its output; --force removes the
// temporaries whose process is gone and leaves a live process's alone.
TEST(AtomicOutput, ForceRemovesTemporariesOfDeadProcessesOnly) {
  const std::string dir = tmpdir() + "/stale";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string p = dir + "/out.h5";
  auto touch = [](const std::string& f) { std::ofstream(f) << "x"; };
  const std::string dead = p + ".tmp.999999999";  // above any pid_max: no such process
  const std::string live = p + ".tmp." + std::to_string(::getppid());
  const std::string other = dir + "/other.h5.tmp.999999999";
  touch(dead);
  touch(live);
  touch(other);
  {
    AtomicOutput out(p, false);  // without --force nothing is removed
  }
  EXPECT_TRUE(std::filesystem::exists(dead));
  {
    AtomicOutput out(p, true);
    std::ofstream(out.temp_path()) << "new";
    out.commit();
  }
  EXPECT_FALSE(std::filesystem::exists(dead));
  EXPECT_TRUE(std::filesystem::exists(live));   // its process (the test's parent) is alive
  EXPECT_TRUE(std::filesystem::exists(other));  // another output's
  EXPECT_TRUE(std::filesystem::exists(p));
}

// Side files (the XDMF beside an output) follow the rules of outputs.
TEST(AtomicOutput, SideFilesAreNeverTheOutputOrAnInputNorOverwrittenWithoutForce) {
  const std::string dir = tmpdir() + "/side";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  EXPECT_EQ(side_file_path(dir + "/run.h5", "_particles", ".xdmf"), dir + "/run_particles.xdmf");
  // -o m.xdmf: the side file is m.xdmf.xdmf, never the output itself.
  EXPECT_EQ(side_file_path(dir + "/m.xdmf", "", ".xdmf"), dir + "/m.xdmf.xdmf");
  EXPECT_THROW(check_side_file(dir + "/m.xdmf", dir + "/m.xdmf", true, {}), frag::Error);
  // fragfind f.xdmf -o f.h5: the side file would be the input.
  const std::string in = dir + "/f.xdmf";
  std::ofstream(in) << "<Xdmf/>";
  EXPECT_THROW(check_side_file(side_file_path(dir + "/f.h5", "", ".xdmf"), dir + "/f.h5", true, {in}), frag::Error);
  // An existing side file is kept without --force.
  const std::string side = dir + "/g.xdmf";
  std::ofstream(side) << "old";
  EXPECT_NE(message_of([&] { check_side_file(side, dir + "/g.h5", false, {}); }).find("use --force"),
            std::string::npos);
  EXPECT_NO_THROW(check_side_file(side, dir + "/g.h5", true, {}));
  EXPECT_NO_THROW(check_side_file(dir + "/new.xdmf", dir + "/new.h5", false, {}));
}
