// The stats program end to end on synthetic fragments.h5 / debris.h5 files
// written with the schema owners' writers: outputs, plots (valid PNG and SVG
// carrying the expected curves), ensembles, reference data, and bad input.
#include <gsl/gsl_rng.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <bit>
#include <map>
#include <unistd.h>
#include <sys/wait.h>

#include "csv_table.h"
#include "frag/debris_file.h"
#include "frag/fragments_file.h"
#include "frag/h5.h"
#include "frag/record.h"
#include "frag/units.h"

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The default scene (a 45 degree sector) with a [stats] section appended.
std::string scene_text(const std::string& stats_section = "") {
  return read_text(fs::path(FRAG_SOURCE_DIR) / "scenes" / "default.toml") + "\n[stats]\n" + stats_section + "\n";
}

constexpr double me = frag::units::grain;  // element mass of the synthetic runs [kg]
constexpr double mu = 3e-3;                // Mott mass of the synthetic fragments [kg]

struct Synthetic {
  std::size_t interior = 0, one_plane = 0, both = 0;  // sector fragments by planes touched
  std::size_t particles = 0;
};

// n fragments drawn from a Mott law (m = mu (ln 1/U)^2, above one element),
// every 10th touching the start plane, every 10th+1 the end plane, every 50th+2
// both; np particles of one element mass; velocities about 1 km/s, polar
// angle uniform in 60..120 deg.
// power_law: instead m = 2 m_e U^(-1/0.8), a power law of density exponent 1.8 above 2 m_e.
frag::FragmentSet synthetic_set(unsigned long seed, std::size_t n, std::size_t np, Synthetic* info,
                                bool power_law = false) {
  std::unique_ptr<gsl_rng, void (*)(gsl_rng*)> r(gsl_rng_alloc(gsl_rng_mt19937), gsl_rng_free);
  gsl_rng_set(r.get(), seed);
  std::vector<double> masses;
  while (masses.size() < n) {
    const double u = gsl_rng_uniform_pos(r.get()), l = std::log(1 / u);
    if (power_law)
      masses.push_back(2 * me * std::pow(u, -1 / 0.8));
    else if (mu * l * l >= 2 * me)
      masses.push_back(mu * l * l);
  }
  std::sort(masses.rbegin(), masses.rend());
  frag::FragmentSet s;
  s.time = 60e-6;
  s.fragments.resize(n);
  auto velocity = [&](double* v) {
    const double th = (60 + 60 * gsl_rng_uniform(r.get())) * frag::units::pi / 180, sp = 1000 * (0.9 + 0.2 * gsl_rng_uniform(r.get()));
    const double ph = gsl_rng_uniform(r.get()) * frag::units::pi / 4;
    v[0] = sp * std::sin(th) * std::cos(ph);
    v[1] = sp * std::sin(th) * std::sin(ph);
    v[2] = sp * std::cos(th);
  };
  Synthetic syn;
  double total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    auto& F = s.fragments;
    F.id[i] = static_cast<std::int64_t>(i);
    F.mass[i] = masses[i];
    F.n_elements[i] = std::max<std::int64_t>(1, std::llround(masses[i] / me));
    velocity(&F.velocity[3 * i]);
    const std::uint32_t p = (i % 50 == 2) ? 3u : (i % 10 == 0) ? 1u : (i % 10 == 1) ? 2u : 0u;
    F.symmetry_planes[i] = p;
    F.mirrored_mass[i] = masses[i] * std::pow(2.0, std::popcount(p));
    F.material[i] = 0;
    (p == 0 ? syn.interior : p == 3 ? syn.both : syn.one_plane)++;
    total += masses[i];
  }
  s.particles.resize(np);
  for (std::size_t i = 0; i < np; ++i) {
    s.particles.mass[i] = me;
    s.particles.material[i] = 0;
    s.particles.source_element[i] = -1;
    velocity(&s.particles.v[3 * i]);
    total += me;
  }
  syn.particles = np;
  s.initial_debris_mass = total * 1.002;  // a little mass was lost (not recovered)
  s.materials.name = {"armco_iron"};
  s.materials.density = {7870};
  s.materials.sound_speed = {4570};
  const double c = std::cos(frag::units::pi / 4), sn = std::sin(frag::units::pi / 4);
  frag::SymmetryPlane a{"symmetry_start", {0, 0, 0}, {0, -1, 0}}, b{"symmetry_end", {0, 0, 0}, {-sn, c, 0}};
  s.symmetry_planes = {a, b};
  s.selection = {"casing"};
  if (info) *info = syn;
  return s;
}

frag::RunRecord record(const std::string& scene) {
  frag::RunRecord rec;
  rec.program = "test_stats";
  rec.command_line = "test_stats";
  rec.scene_text = scene;
  rec.scene_source = "test";
  return rec;
}

void write_fragments(const fs::path& p, const frag::FragmentSet& s, const std::string& scene) {
  auto f = frag::h5::File::create(p.string());
  frag::write_fragments_schema(f);
  frag::write_fragment_set(f, s);
  record(scene).write(f);
}

// A debris file from the set: fragments unchanged, every other particle split
// into 8 children of masses in proportion 1:2:...:8 (all below m_e/4), the others whole.
void write_debris_file(const fs::path& p, const frag::FragmentSet& s, const std::string& scene,
                       const std::string& made_from = "") {
  frag::DebrisFile d;
  d.parameters.fracture_toughness = 100e6;
  d.parameters.grady_alpha = std::sqrt(12.0);
  d.fit.exponent_source = "given";
  d.fit.alpha = 1.8;
  d.fit.b = 0.8;
  for (std::size_t i = 0; i < s.fragments.size(); ++i)
    d.debris.push(frag::PieceKind::fragment, static_cast<std::int64_t>(i), s.fragments.mass[i], &s.fragments.center[3 * i],
                  &s.fragments.velocity[3 * i], NAN, 1, 0, s.fragments.symmetry_planes[i]);
  d.particles.resize(s.particles.size());
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    const double* x = &s.particles.x[3 * i];
    const double* v = &s.particles.v[3 * i];
    d.particles.first_piece[i] = static_cast<std::int64_t>(d.debris.size());
    if (i % 2) {
      d.particles.status[i] = static_cast<std::uint8_t>(frag::ParticleStatus::whole_mean_mass);
      d.particles.piece_count[i] = 1;
      d.debris.push(frag::PieceKind::particle, static_cast<std::int64_t>(i), s.particles.mass[i], x, v, 0, NAN, 0);
      continue;
    }
    d.particles.status[i] = static_cast<std::uint8_t>(frag::ParticleStatus::split);
    d.particles.piece_count[i] = 8;
    double w[8], sum = 0;
    for (int c = 0; c < 8; ++c) sum += (w[c] = c + 1.0);
    for (int c = 0; c < 8; ++c)
      d.debris.push(frag::PieceKind::child, static_cast<std::int64_t>(i), s.particles.mass[i] * w[c] / sum, x, v, 0, NAN, 0);
  }
  d.materials = s.materials;
  d.symmetry_planes = s.symmetry_planes;
  auto f = frag::h5::File::create(p.string());
  frag::write_debris(f, d);
  if (made_from.empty()) f.set_attr("initial_debris_mass", s.initial_debris_mass);
  frag::RunRecord rec = record(scene);
  if (!made_from.empty()) rec.add_input(made_from);
  rec.write(f);
}

struct ProgramResult {
  int code;
  std::string out;  // stdout and stderr
};
ProgramResult run_stats(const std::string& args, const std::string& env = "") {
  const fs::path log = fs::temp_directory_path() / ("stats_test_log_" + std::to_string(::getpid()));
  const std::string cmd = env + " " + std::string(STATS_EXE) + " " + args + " > " + log.string() + " 2>&1";
  const int st = std::system(cmd.c_str());
  ProgramResult r{WIFEXITED(st) ? WEXITSTATUS(st) : -1, read_text(log)};
  fs::remove(log);
  return r;
}

class StatsProgram : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("stats_test_" + std::to_string(::getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    if (!std::getenv("STATS_TEST_KEEP")) fs::remove_all(dir);
  }
  std::string p(const std::string& name) const { return (dir / name).string(); }
};

// PNG: 8 signature bytes, then the IHDR chunk (length 13) with width and height.
void expect_png(const fs::path& f, unsigned width, unsigned height) {
  const std::string b = read_text(f);
  ASSERT_GT(b.size(), 33u) << f;
  EXPECT_EQ(b.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << f;
  EXPECT_EQ(b.substr(12, 4), "IHDR") << f;
  const auto be32 = [&](std::size_t o) {
    return (unsigned(static_cast<unsigned char>(b[o])) << 24) | (unsigned(static_cast<unsigned char>(b[o + 1])) << 16) |
           (unsigned(static_cast<unsigned char>(b[o + 2])) << 8) | unsigned(static_cast<unsigned char>(b[o + 3]));
  };
  EXPECT_EQ(be32(8), 13u);
  EXPECT_EQ(be32(16), width);
  EXPECT_EQ(be32(20), height);
  EXPECT_NE(b.find("IEND"), std::string::npos) << f << " is truncated";
}

// SVG: parses as XML (Debian's python3) with an <svg> root; returns the text.
std::string expect_svg(const fs::path& f) {
  const std::string cmd = "/usr/bin/python3 -c \"import sys, xml.etree.ElementTree as E; r = E.parse(sys.argv[1]).getroot(); "
                          "sys.exit(0 if r.tag.endswith('svg') else 1)\" " + f.string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << f << " is not a valid SVG document";
  return read_text(f);
}

// The rows of a CSV with text columns, by column name.
std::vector<std::map<std::string, std::string>> string_rows(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::vector<std::string> names;
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::vector<std::string> cells;
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (names.empty()) {
      names = cells;
      continue;
    }
    std::map<std::string, std::string> r;
    for (std::size_t i = 0; i < cells.size() && i < names.size(); ++i) r[names[i]] = cells[i];
    rows.push_back(r);
  }
  return rows;
}

double last_n_ge(const fs::path& csv, int run) {
  const auto t = CsvTable::load(csv.string());
  double n = 0;
  const auto r = t.col("run"), c = t.col("n_ge");
  for (std::size_t i = 0; i < r.size(); ++i)
    if (r[i] == run) n = c[i];
  return n;
}

}  // namespace

TEST_F(StatsProgram, OneSectorRunGivesFullCylinderFilesAndPlots) {
  Synthetic syn;
  write_fragments(p("fragments.h5"), synthetic_set(1, 400, 300, &syn), scene_text());
  const ProgramResult r = run_stats(p("fragments.h5") + " -o " + p("out") + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const fs::path out = dir / "out";
  for (const char* f : {"cumulative_fragments.csv", "cumulative_with_particles.csv", "fragments_table.csv", "top_n.csv", "fits.csv", "pileup.csv",
                        "spray.csv", "velocity_mass.csv", "mass_balance.csv", "stats.h5", "summary.txt", "cumulative.gp",
                        "cumulative.png", "cumulative.svg", "top_n.png", "top_n.svg", "spray.png", "spray.svg",
                        "velocity_mass.png", "velocity_mass.svg"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << "temporary left: " << e.path();
  // Full cylinder of a 45 degree sector: interior pieces count 8 times, halves 4, rings once.
  const double full = 8.0 * syn.interior + 4.0 * syn.one_plane + 1.0 * syn.both;
  EXPECT_EQ(last_n_ge(out / "cumulative_fragments.csv", 0), full);
  EXPECT_EQ(last_n_ge(out / "cumulative_with_particles.csv", 0), full + 8.0 * syn.particles);
  // Mass balance: recovered / initial = 1/1.002 by construction.
  const auto mb = CsvTable::load((out / "mass_balance.csv").string());
  EXPECT_NEAR(mb.col("recovered_over_initial")[0], 1 / 1.002, 1e-9);
  // Plots.
  for (const char* f : {"cumulative.png", "top_n.png", "spray.png", "velocity_mass.png"}) expect_png(out / f, 1000, 700);
  const std::string svg = expect_svg(out / "cumulative.svg");
  for (const char* title : {"fragments", "fragments + particles", "Mott fit", "power law fit", "element mass", "full cylinder"})
    EXPECT_NE(svg.find(title), std::string::npos) << "cumulative.svg lacks '" << title << "'";
  EXPECT_NE(expect_svg(out / "top_n.svg").find("Top 50 fragments"), std::string::npos);
  const std::string spray = expect_svg(out / "spray.svg");
  EXPECT_NE(spray.find("number"), std::string::npos);
  EXPECT_NE(spray.find("mass"), std::string::npos);
  EXPECT_NE(expect_svg(out / "velocity_mass.svg").find("each fragment"), std::string::npos);
  // the fragment table has one row per modelled fragment, weights as mirrored
  const auto ft = CsvTable::load((out / "fragments_table.csv").string());
  EXPECT_EQ(ft.rows.size(), syn.interior + syn.one_plane + syn.both);
  double w = 0;
  for (double x : ft.col("weight")) w += x;
  EXPECT_EQ(w, full);
  // HDF5: schema and run record.
  auto f = frag::h5::File::open_read((out / "stats.h5").string());
  f.check_schema("frag.stats", 1);
  EXPECT_TRUE(f.has("provenance"));
  EXPECT_EQ(f.open_group("runs/0/fragments").units("cumulative_mass"), "kg");
  // Summary on stdout names the mirroring and the Mott fit.
  EXPECT_NE(r.out.find("Mott mu"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("360/8"), std::string::npos) << r.out;
}

TEST_F(StatsProgram, MottFitOfTheRunRecoversTheDrawnMass) {
  // Full-cylinder mirroring off: the pieces as drawn.
  // The draw keeps m >= 2 grain (2 m_e): the fit is truncated there too.
  write_fragments(p("fragments.h5"), synthetic_set(3, 2000, 0, nullptr),
                  scene_text("full_cylinder = false\nmass_unit = \"g\"\nlower_mass = \"2 grain\""));
  const ProgramResult r = run_stats(p("fragments.h5") + " -o " + p("out") + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(dir / "out" / "fits.csv");
  std::string line;
  std::getline(in, line);
  bool found = false;
  while (std::getline(in, line)) {
    if (line.rfind("fragments,0,mott,", 0) != 0) continue;
    std::stringstream ss(line);
    std::vector<std::string> c;
    std::string x;
    while (std::getline(ss, x, ',')) c.push_back(x);
    const double mu_g = std::stod(c[4]), se_g = std::stod(c[5]);
    EXPECT_NEAR(mu_g, mu * 1e3, 3 * se_g);
    found = true;
  }
  EXPECT_TRUE(found);
}

TEST_F(StatsProgram, EnsembleWithReferenceData) {
  const std::string ref = std::string(STATS_TEST_DATA) + "/reference_synthetic.csv";
  const std::string scene = scene_text("reference_data = \"" + ref + "\"\nreference_label = \"synthetic test\"\ntop_n = 20");
  write_fragments(p("a.h5"), synthetic_set(11, 300, 200, nullptr), scene);
  write_fragments(p("b.h5"), synthetic_set(12, 300, 200, nullptr), scene);
  write_fragments(p("c.h5"), synthetic_set(13, 300, 200, nullptr), scene);
  const ProgramResult r = run_stats(p("a.h5") + " " + p("b.h5") + " " + p("c.h5") + " -o " + p("out") + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const fs::path out = dir / "out";
  for (const char* f : {"ensemble_fragments.csv", "ensemble_with_particles.csv", "reference.csv", "distances.csv"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  const std::string svg = expect_svg(out / "cumulative.svg");
  for (const char* t : {"median of 3 runs", "min-max", "synthetic test"})
    EXPECT_NE(svg.find(t), std::string::npos) << "cumulative.svg lacks '" << t << "'";
  EXPECT_NE(expect_svg(out / "top_n.svg").find("synthetic test"), std::string::npos);
  // The band holds the median; the reference's total count is the CSV's.
  const auto band = CsvTable::load((out / "ensemble_fragments.csv").string());
  const auto med = band.col("median"), lo = band.col("min"), hi = band.col("max");
  for (std::size_t i = 0; i < med.size(); ++i) {
    EXPECT_LE(lo[i], med[i]);
    EXPECT_LE(med[i], hi[i]);
  }
  const auto rc = CsvTable::load((out / "reference.csv").string());
  EXPECT_EQ(rc.col("n_ge").back(), 231);
  EXPECT_NE(r.out.find("KS D"), std::string::npos) << r.out;
}

TEST_F(StatsProgram, DebrisFileAddsTheSubgridCurveAndLowersThePileUp) {
  frag::FragmentSet s = synthetic_set(21, 400, 2000, nullptr, true);
  write_debris_file(p("debris.h5"), s, scene_text());
  const ProgramResult r = run_stats(p("debris.h5") + " -o " + p("out") + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const fs::path out = dir / "out";
  EXPECT_TRUE(fs::is_regular_file(out / "cumulative_subgrid.csv"));
  EXPECT_NE(expect_svg(out / "cumulative.svg").find("after sub-grid"), std::string::npos);
  // Pile-up: fragments on a power law above 2 m_e (density exponent 1.8 in the
  // sector; mirroring the plane-touching ones steepens the full-cylinder law a
  // little) predict about 1e4 pieces in [m_e/2, 2 m_e]; 2000 x 8 particles of
  // one element mass pile up there; splitting half of them into children
  // below m_e/2 halves the observed count against the same fit.
  std::ifstream in(out / "pileup.csv");
  std::string line;
  std::map<std::string, double> ratio;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<std::string> c;
    std::string x;
    while (std::getline(ss, x, ',')) c.push_back(x);
    ratio[c[0]] = std::stod(c[5]);
  }
  ASSERT_TRUE(ratio.count("with_particles") && ratio.count("subgrid"));
  EXPECT_GT(ratio["with_particles"], 1.25);
  EXPECT_NEAR(ratio["subgrid"] / ratio["with_particles"], 0.5, 1e-9);  // same fit, half the observed count
  // all the mass is there: recovered / initial = 1/1.002
  const auto mb = CsvTable::load((out / "mass_balance.csv").string());
  EXPECT_NEAR(mb.col("recovered_over_initial")[0], 1 / 1.002, 1e-9);
  EXPECT_NE(r.out.find("K_f = 100 MPa"), std::string::npos) << r.out;
}

TEST_F(StatsProgram, FragmentsWithTheirDebrisFileAreOneRun) {
  const frag::FragmentSet s = synthetic_set(31, 200, 100, nullptr);
  write_fragments(p("fragments.h5"), s, scene_text());
  write_debris_file(p("debris.h5"), s, scene_text(), p("fragments.h5"));
  const ProgramResult r = run_stats(p("fragments.h5") + " " + p("debris.h5") + " -o " + p("out") + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_FALSE(fs::exists(dir / "out" / "ensemble_fragments.csv")) << "one run, not an ensemble of two";
  EXPECT_TRUE(fs::exists(dir / "out" / "cumulative_subgrid.csv"));
  EXPECT_NE(r.out.find("counted once"), std::string::npos) << r.out;
  // the initial mass comes from the fragments file when the debris file has none
  EXPECT_EQ(r.out.find("initial mass unknown"), std::string::npos) << r.out;
  const auto mb = CsvTable::load((dir / "out" / "mass_balance.csv").string());
  EXPECT_NEAR(mb.col("recovered_over_initial")[0], 1 / 1.002, 1e-9);
}

TEST_F(StatsProgram, OneFragmentsFileWithTwoDebrisFilesMadeFromIt) {
  // The sensitivity study: one fragments file, sub-grid run twice on it (two
  // K_f). Each debris file is its own run and each finds its fragments file
  // (the initial mass comes from there); the fragments file is counted once.
  const frag::FragmentSet s = synthetic_set(33, 200, 100, nullptr);
  write_fragments(p("fragments.h5"), s, scene_text());
  write_debris_file(p("debris_a.h5"), s, scene_text(), p("fragments.h5"));
  write_debris_file(p("debris_b.h5"), s, scene_text(), p("fragments.h5"));
  const ProgramResult r = run_stats(p("fragments.h5") + " " + p("debris_a.h5") + " " + p("debris_b.h5") + " -o " +
                                    p("out") + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.find("initial mass unknown"), std::string::npos) << r.out;
  const auto mb = CsvTable::load((dir / "out" / "mass_balance.csv").string());
  ASSERT_EQ(mb.col("recovered_over_initial").size(), 2u) << "two runs: the two debris files";
  for (double x : mb.col("recovered_over_initial")) EXPECT_NEAR(x, 1 / 1.002, 1e-9);
}

TEST_F(StatsProgram, RunsWithFewOrNoPiecesStillGiveEveryFile) {
  // No fragments at all (everything converted), and nothing at all.
  write_fragments(p("particles_only.h5"), synthetic_set(41, 0, 30, nullptr), scene_text());
  write_fragments(p("empty.h5"), synthetic_set(42, 0, 0, nullptr), scene_text());
  for (const char* in : {"particles_only.h5", "empty.h5"}) {
    const std::string out = std::string("out_") + in;
    const ProgramResult r = run_stats(p(in) + " -o " + p(out) + " --quiet");
    ASSERT_EQ(r.code, 0) << in << ": " << r.out;
    for (const char* f : {"cumulative.png", "cumulative.svg", "top_n.svg", "fits.csv", "stats.h5"})
      EXPECT_TRUE(fs::is_regular_file(dir / out / f)) << in << ": " << f;
    expect_svg(dir / out / "cumulative.svg");
  }
}

TEST_F(StatsProgram, BadInputsGiveClearErrorsAndNoOutput) {
  write_fragments(p("good.h5"), synthetic_set(1, 50, 10, nullptr), scene_text());
  {  // missing input
    const ProgramResult r = run_stats(p("missing.h5") + " -o " + p("out"));
    EXPECT_EQ(r.code, 3) << r.out;
    EXPECT_NE(r.out.find("missing.h5"), std::string::npos) << r.out;
  }
  {  // not HDF5
    std::ofstream(p("text.h5")) << "not hdf5\n";
    const ProgramResult r = run_stats(p("text.h5") + " -o " + p("out") + " --scene " + (fs::path(FRAG_SOURCE_DIR) / "scenes" / "default.toml").string());
    EXPECT_EQ(r.code, 3) << r.out;
    EXPECT_NE(r.out.find("text.h5"), std::string::npos) << r.out;
  }
  {  // HDF5 of another schema
    auto f = frag::h5::File::create(p("other.h5"));
    f.set_schema("frag.mesh", 1);
    record(scene_text()).write(f);
  }
  {
    const ProgramResult r = run_stats(p("good.h5") + " " + p("other.h5") + " -o " + p("out"));
    EXPECT_EQ(r.code, 3) << r.out;
    EXPECT_NE(r.out.find("frag.mesh"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("other.h5"), std::string::npos) << r.out;
  }
  {  // bad reference data: the message names the file and the line
    const std::string scene = p("bad_ref.toml");
    std::ofstream(scene) << scene_text("reference_data = \"" + std::string(STATS_TEST_DATA) + "/reference_bad_number.csv\"");
    const ProgramResult r = run_stats(p("good.h5") + " -o " + p("out") + " --scene " + scene);
    EXPECT_EQ(r.code, 3) << r.out;
    EXPECT_NE(r.out.find("reference_bad_number.csv', line 3"), std::string::npos) << r.out;
  }
  {  // a bad [stats] value names the key
    const std::string scene = p("bad_key.toml");
    std::ofstream(scene) << scene_text("top_n = 0");
    const ProgramResult r = run_stats(p("good.h5") + " -o " + p("out") + " --scene " + scene);
    EXPECT_EQ(r.code, 3) << r.out;
    EXPECT_NE(r.out.find("top_n"), std::string::npos) << r.out;
  }
  {  // no inputs: usage
    const ProgramResult r = run_stats("-o " + p("out"));
    EXPECT_EQ(r.code, 2) << r.out;
  }
  EXPECT_FALSE(fs::exists(dir / "out")) << "a failed run left its output folder";
}

TEST_F(StatsProgram, ExistingOutputsAreKeptWithoutForce) {
  write_fragments(p("good.h5"), synthetic_set(1, 50, 10, nullptr), scene_text());
  ASSERT_EQ(run_stats(p("good.h5") + " -o " + p("out") + " --quiet").code, 0);
  const std::string before = read_text(dir / "out" / "fits.csv");
  std::ofstream(dir / "out" / "fits.csv", std::ios::app) << "# marker\n";
  const ProgramResult r = run_stats(p("good.h5") + " -o " + p("out") + " --quiet");
  EXPECT_EQ(r.code, 5) << r.out;
  EXPECT_NE(r.out.find("--force"), std::string::npos) << r.out;
  EXPECT_EQ(read_text(dir / "out" / "fits.csv"), before + "# marker\n");
  EXPECT_EQ(run_stats(p("good.h5") + " -o " + p("out") + " --quiet --force").code, 0);
  EXPECT_EQ(read_text(dir / "out" / "fits.csv"), before);
}

TEST_F(StatsProgram, FailingGnuplotIsAnOutputErrorAndLeavesNoPlot) {
  write_fragments(p("good.h5"), synthetic_set(1, 50, 10, nullptr), scene_text());
  const ProgramResult r = run_stats(p("good.h5") + " -o " + p("out") + " --quiet", "GNUPLOT=/bin/false");
  EXPECT_EQ(r.code, 5) << r.out;
  EXPECT_NE(r.out.find("gnuplot failed"), std::string::npos) << r.out;
  // The folder is committed as a whole (issue #16): nothing of it, and no temporary folder beside it.
  EXPECT_FALSE(fs::exists(dir / "out")) << "an unfinished folder must not look finished";
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << "temporary left: " << e.path();
  const ProgramResult m = run_stats(p("good.h5") + " -o " + p("out2") + " --quiet", "GNUPLOT=/nonexistent/gnuplot");
  EXPECT_EQ(m.code, 5) << m.out;
  EXPECT_NE(m.out.find("plot_formats"), std::string::npos) << m.out;
  // with no plots asked for, gnuplot is not needed
  const std::string scene = p("no_plots.toml");
  std::ofstream(scene) << scene_text("plot_formats = []");
  const ProgramResult n = run_stats(p("good.h5") + " -o " + p("out3") + " --quiet --scene " + scene, "GNUPLOT=/nonexistent/gnuplot");
  EXPECT_EQ(n.code, 0) << n.out;
  EXPECT_TRUE(fs::exists(dir / "out3" / "summary.txt"));
  EXPECT_FALSE(fs::exists(dir / "out3" / "cumulative.png"));
}

// The reference may be another run (e.g. the same scene on a finer mesh): a
// fragments file read with its own embedded scene and mirrored like the
// inputs. A run compared with itself is at KS distance 0 with every rank's
// mass ratio 1 (its fragments with particles against the reference's), and
// the reference counts the same full-cylinder pieces; a
// run whose fragments are drawn from another law is far from it.
TEST_F(StatsProgram, ReferenceMayBeAnotherRun) {
  Synthetic syn;
  write_fragments(p("ref.h5"), synthetic_set(21, 300, 200, &syn), scene_text());
  const std::string scene = scene_text("reference_data = \"" + p("ref.h5") + "\"\nreference_label = \"finer mesh\"");
  write_fragments(p("same.h5"), synthetic_set(21, 300, 200, nullptr), scene);
  const ProgramResult r = run_stats(p("same.h5") + " -o " + p("out") + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto d = string_rows(dir / "out" / "distances.csv");
  ASSERT_EQ(d.size(), 2u);  // fragments, fragments + particles: the reference is the second
  ASSERT_EQ(d[1].at("population"), "with_particles");
  EXPECT_EQ(std::stod(d[1].at("ks_distance")), 0.0);
  EXPECT_EQ(std::stod(d[1].at("mean_ln_top_ratio")), 0.0);
  EXPECT_GT(std::stod(d[0].at("ks_distance")), 0.0);  // the fragments alone lack the particles
  const auto rc = CsvTable::load((dir / "out" / "reference.csv").string());
  EXPECT_EQ(rc.col("n_ge").back(), 8.0 * syn.interior + 4.0 * syn.one_plane + 1.0 * syn.both + 8.0 * syn.particles);
  EXPECT_NE(r.out.find("vs finer mesh"), std::string::npos) << r.out;

  // Fragments three times as heavy: the KS test rejects the same population.
  frag::FragmentSet heavy = synthetic_set(22, 300, 200, nullptr);
  for (std::size_t i = 0; i < heavy.fragments.size(); ++i) {
    heavy.fragments.mass[i] *= 3;
    heavy.fragments.mirrored_mass[i] *= 3;
  }
  write_fragments(p("heavy.h5"), heavy, scene);
  const ProgramResult h = run_stats(p("heavy.h5") + " -o " + p("out2") + " --quiet");
  ASSERT_EQ(h.code, 0) << h.out;
  const auto dh = string_rows(dir / "out2" / "distances.csv");
  ASSERT_EQ(dh.at(0).at("population"), "fragments");
  EXPECT_GT(std::stod(dh.at(0).at("ks_distance")), 0.3);
  EXPECT_LT(std::stod(dh.at(0).at("ks_p_value")), 1e-3);
}
