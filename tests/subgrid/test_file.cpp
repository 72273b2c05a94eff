// The debris file (write, read back, checks), the [subgrid] scene keys with
// command-line overrides, and the subgrid program end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "frag/debris_file.h"
#include "frag/error.h"
#include "frag/fragments_file.h"
#include "frag/record.h"
#include "frag/scene.h"
#include "subgrid/params.h"
#include "synthetic.h"

namespace fs = std::filesystem;
using namespace frag::subgrid;

namespace {
std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
const std::string scene_path = std::string(SUBGRID_TEST_DATA) + "/scene_subgrid.toml";

fs::path scratch_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("frag_subgrid_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

frag::FragmentSet to_set(const sgtest::Synthetic& s) {
  frag::FragmentSet set;
  set.time = 1e-4;
  set.initial_debris_mass = 1.0;
  auto& f = set.fragments;
  f.resize(s.f_mass.size());
  for (std::size_t i = 0; i < s.f_mass.size(); ++i) {
    f.id[i] = static_cast<std::int64_t>(i);
    f.mass[i] = s.f_mass[i];
    f.n_elements[i] = s.f_n[i];
    f.aspect_ratio[i] = s.f_aspect[i];
    f.material[i] = s.f_mat[i];
    f.mirrored_mass[i] = s.f_mass[i];
    f.symmetry_planes[i] = i % 3 == 0 ? 1u : 0u;
    for (int k = 0; k < 3; ++k) f.center[3 * i + k] = s.f_x[3 * i + k], f.velocity[3 * i + k] = s.f_v[3 * i + k];
  }
  auto& p = set.particles;
  p.resize(s.p_mass.size());
  for (std::size_t i = 0; i < s.p_mass.size(); ++i) {
    p.mass[i] = s.p_mass[i];
    p.material[i] = s.p_mat[i];
    p.internal_energy[i] = s.p_e[i];
    p.relative_kinetic_energy[i] = s.p_rke[i];
    p.volume[i] = s.p_mass[i] / sgtest::rho_iron;
    p.source_element[i] = static_cast<std::int64_t>(i);
    for (int k = 0; k < 3; ++k) p.x[3 * i + k] = s.p_x[3 * i + k], p.v[3 * i + k] = s.p_v[3 * i + k];
    for (int k = 0; k < 6; ++k) p.conversion_strain_rate[6 * i + k] = s.p_d[6 * i + k];
  }
  set.materials.name = {"armco_iron"};
  set.materials.density = {sgtest::rho_iron};
  set.materials.sound_speed = {sgtest::c0_iron};
  frag::SymmetryPlane pl;
  pl.name = "symmetry_start";
  pl.normal[1] = -1;
  set.symmetry_planes.push_back(pl);
  return set;
}

void write_fragments_file(const std::string& path, const frag::FragmentSet& set, const std::string& scene_text) {
  auto f = frag::h5::File::create(path);
  frag::write_fragments_schema(f);
  frag::write_fragment_set(f, set);
  frag::RunRecord rec;
  rec.program = "test_subgrid";
  rec.scene_text = scene_text;
  rec.scene_source = scene_path;
  rec.write(f);
}

sgtest::Synthetic small_synthetic(unsigned long seed, std::size_t nf = 300, std::size_t np = 1500) {
  sgtest::Rng g(seed);
  sgtest::Synthetic s;
  s.add_fragments(g, nf, 2.0, 4 * sgtest::element_mass);
  s.add_particles(g, np, sgtest::rate_for_mass(sgtest::element_mass / 20), 0.5);
  return s;
}

int run(const std::string& args) {
  const std::string cmd = std::string(SUBGRID_EXE) + " " + args + " > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
}  // namespace

TEST(SceneKeys, ScenePlusOverridesResolveWithUnits) {
  const frag::Scene sc = frag::Scene::load(scene_path);
  const frag::Section& sec = sc.section("subgrid");
  std::vector<std::pair<std::string, std::string>> rec;
  Params p = resolve_params(sec, sc.seed(), {}, &rec);
  EXPECT_DOUBLE_EQ(p.split.grady.fracture_toughness, 80e6);  // from the scene, with its unit
  EXPECT_DOUBLE_EQ(p.split.grady.alpha, std::sqrt(12.0));    // default
  EXPECT_DOUBLE_EQ(p.split.grady.shape_factor, 0.5236);
  EXPECT_EQ(p.split.rate_measure, RateMeasure::equivalent);
  EXPECT_EQ(p.split.max_children, 500u);
  EXPECT_EQ(p.split.seed, 42u);  // the scene's seed
  EXPECT_FALSE(p.exponent.has_value());
  EXPECT_FALSE(p.density.has_value());
  EXPECT_EQ(p.split.velocity, VelocityOption::inherit);
  EXPECT_EQ(rec.size(), frag::scene_spec("subgrid").keys.size());
  // Overrides win, with units where the key has a dimension.
  p = resolve_params(sec, sc.seed(),
                     {{"fracture_toughness", "120 MPa m^1/2"}, {"density", "7850"}, {"sound_speed", "4.6 km/s"},
                      {"power_law_exponent", "1.8"}, {"seed", "9"}, {"velocity", "spread"},
                      {"rate_measure", "volumetric"}, {"fit_min_elements", "3"}});
  EXPECT_DOUBLE_EQ(p.split.grady.fracture_toughness, 120e6);
  EXPECT_DOUBLE_EQ(*p.density, 7850);
  EXPECT_DOUBLE_EQ(*p.sound_speed, 4600);
  EXPECT_DOUBLE_EQ(*p.exponent, 1.8);
  EXPECT_EQ(p.split.seed, 9u);
  EXPECT_EQ(p.split.velocity, VelocityOption::spread);
  EXPECT_EQ(p.split.rate_measure, RateMeasure::volumetric);
  EXPECT_EQ(p.fit_min_elements, 3);
  // Bad values are usage errors naming the option.
  auto usage = [&](const std::string& k, const std::string& v, const std::string& what) {
    try {
      resolve_params(sec, sc.seed(), {{k, v}});
      ADD_FAILURE() << k << " = " << v;
    } catch (const frag::Error& e) {
      EXPECT_EQ(e.code(), frag::ExitCode::usage) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  usage("fracture_toughness", "12 m", "--fracture-toughness");
  usage("power_law_exponent", "0.9", "power_law_exponent");
  usage("max_children", "0", "--max-children");
  usage("max_children", "ten", "--max-children");
  usage("velocity", "fast", "fast");
  usage("no_such_key", "1", "no_such_key");
}

TEST(SceneKeys, UnknownOrBadSceneKeyIsBadInput) {
  std::string text = read_text(scene_path);
  try {
    frag::Scene::parse(text + "cap = 3\n", "t.toml");
    FAIL();
  } catch (const frag::Error& e) {
    EXPECT_EQ(e.code(), frag::ExitCode::bad_input);
    EXPECT_NE(std::string(e.what()).find("cap"), std::string::npos);
  }
  std::string bad = text;
  bad.replace(bad.find("equivalent"), 10, "strongest");
  EXPECT_THROW(frag::Scene::parse(bad, "t.toml"), frag::Error);
}

TEST(DebrisFile, WritesAndReadsBackEveryGroup) {
  const fs::path dir = scratch_dir("roundtrip");
  const sgtest::Synthetic s = small_synthetic(21);
  const frag::FragmentSet set = to_set(s);
  const std::string in = (dir / "fragments.h5").string();
  write_fragments_file(in, set, read_text(scene_path));
  const frag::FragmentSet back = frag::read_fragments(frag::h5::File::open_read(in));
  Params prm;
  prm.split.velocity = VelocityOption::spread;
  const frag::DebrisFile d = run_subgrid(back, prm, "file '" + in + "'");
  EXPECT_EQ(d.debris.symmetry_planes[0], 1u);
  EXPECT_EQ(d.debris.symmetry_planes[1], 0u);
  const std::string out = (dir / "debris.h5").string();
  {
    auto f = frag::h5::File::create(out);
    frag::write_debris(f, d);
  }
  const frag::DebrisFile r = frag::read_debris(out);
  EXPECT_EQ(r.debris.kind, d.debris.kind);
  EXPECT_EQ(r.debris.source, d.debris.source);
  EXPECT_EQ(r.debris.mass, d.debris.mass);
  EXPECT_EQ(r.debris.position, d.debris.position);
  EXPECT_EQ(r.debris.velocity, d.debris.velocity);
  EXPECT_EQ(r.debris.material, d.debris.material);
  EXPECT_EQ(r.debris.symmetry_planes, d.debris.symmetry_planes);
  EXPECT_EQ(r.particles.status, d.particles.status);
  EXPECT_EQ(r.particles.first_piece, d.particles.first_piece);
  EXPECT_EQ(r.particles.spread_energy, d.particles.spread_energy);
  EXPECT_EQ(r.fit.alpha, d.fit.alpha);
  EXPECT_EQ(r.fit.exponent_source, "fitted");
  EXPECT_EQ(r.fit.n_used, d.fit.n_used);
  EXPECT_EQ(r.rate_distribution.counts, d.rate_distribution.counts);
  EXPECT_EQ(r.grady_mass_distribution.edges, d.grady_mass_distribution.edges);
  EXPECT_EQ(r.conservation.mass_out, d.conservation.mass_out);
  EXPECT_EQ(r.conservation.momentum_in, d.conservation.momentum_in);
  EXPECT_EQ(r.conservation.transferred, d.conservation.transferred);
  EXPECT_EQ(r.counts.by_status, d.counts.by_status);
  EXPECT_EQ(r.parameters.fracture_toughness, 100e6);
  EXPECT_EQ(r.parameters.velocity, "spread");
  EXPECT_EQ(r.materials.name, std::vector<std::string>{"armco_iron"});
  ASSERT_EQ(r.symmetry_planes.size(), 1u);
  EXPECT_EQ(r.symmetry_planes[0].name, "symmetry_start");
  // A file of another schema is refused, naming the file.
  try {
    frag::read_debris(in);
    FAIL();
  } catch (const frag::Error& e) {
    EXPECT_EQ(e.code(), frag::ExitCode::bad_input);
    EXPECT_NE(std::string(e.what()).find("fragments.h5"), std::string::npos);
  }
  fs::remove_all(dir);
}

TEST(Program, RunsEndToEndWithRecordAndExitCodes) {
  const fs::path dir = scratch_dir("program");
  const sgtest::Synthetic s = small_synthetic(22);
  const std::string in = (dir / "fragments.h5").string(), out = (dir / "debris.h5").string();
  write_fragments_file(in, to_set(s), read_text(scene_path));
  // The scene embedded in the input ([subgrid] K_f 80 MPa m^1/2), one override.
  ASSERT_EQ(run(in + " -o " + out + " --quiet --max-children 50"), 0);
  frag::DebrisFile d = frag::read_debris(out);
  EXPECT_EQ(d.parameters.fracture_toughness, 80e6);
  EXPECT_EQ(d.parameters.max_children, 50);
  EXPECT_EQ(d.parameters.seed, 42);
  EXPECT_LE(d.conservation.mass_rel_error, 1e-12);
  {
    auto f = frag::h5::File::open_read(out);
    auto p = f.open_group("provenance");
    EXPECT_EQ(p.attr_string("program"), "subgrid");
    EXPECT_EQ(p.attr_int("seed"), 42);
    EXPECT_NE(p.attr_string("options").find("subgrid.max_children = 50"), std::string::npos);
    EXPECT_NE(p.attr_string("scene_text").find("[subgrid]"), std::string::npos);
  }
  // Same input and seed: the same debris; another seed: other debris.
  const std::string out2 = (dir / "debris2.h5").string(), out3 = (dir / "debris3.h5").string();
  ASSERT_EQ(run(in + " -o " + out2 + " --quiet --max-children 50 --threads 1"), 0);
  EXPECT_EQ(frag::read_debris(out2).debris.mass, d.debris.mass);
  ASSERT_EQ(run(in + " -o " + out3 + " --quiet --max-children 50 --seed 43"), 0);
  EXPECT_NE(frag::read_debris(out3).debris.mass, d.debris.mass);
  // The output exists: refused (5) without --force; then accepted with it.
  EXPECT_EQ(run(in + " -o " + out + " --quiet"), 5);
  EXPECT_EQ(run(in + " -o " + out + " --quiet --force --scene " + scene_path), 0);
  // Usage errors (2): a bad option value, an unknown option.
  EXPECT_EQ(run(in + " -o " + (dir / "x.h5").string() + " --velocity fast"), 2);
  EXPECT_EQ(run(in + " -o " + (dir / "x.h5").string() + " --no-such-option"), 2);
  EXPECT_FALSE(fs::exists(dir / "x.h5"));
  // Bad input (3): not a fragments file; a missing file.
  EXPECT_EQ(run(out + " -o " + (dir / "y.h5").string() + " --scene " + scene_path), 3);
  EXPECT_EQ(run((dir / "none.h5").string() + " -o " + (dir / "y.h5").string() + " --scene " + scene_path), 3);
  EXPECT_FALSE(fs::exists(dir / "y.h5"));
  // Too few fragments to fit (3), no output; fine with --power-law-exponent.
  const sgtest::Synthetic few = small_synthetic(23, 4, 200);
  const std::string in_few = (dir / "few.h5").string();
  write_fragments_file(in_few, to_set(few), read_text(scene_path));
  EXPECT_EQ(run(in_few + " -o " + (dir / "z.h5").string()), 3);
  EXPECT_FALSE(fs::exists(dir / "z.h5"));
  EXPECT_EQ(run(in_few + " -o " + (dir / "z.h5").string() + " --quiet --power-law-exponent 1.9"), 0);
  EXPECT_EQ(frag::read_debris((dir / "z.h5").string()).fit.exponent_source, "given");
  fs::remove_all(dir);
}
