// Cumulative counts, ranks, mirroring and ensemble bands on hand-built sets.
#include <gtest/gtest.h>

#include <cstdint>

#include "csv_table.h"
#include "frag/error.h"
#include "stats/distribution.h"

using namespace frag::stats;

namespace {
Population hand_set() {
  const auto t = CsvTable::load(data_path("hand_set.csv"));
  Population p;
  const auto m = t.col("mass_grain"), w = t.col("weight");
  for (std::size_t i = 0; i < m.size(); ++i) p.add(from_grains(m[i]), w[i]);
  return p;
}
}  // namespace

TEST(Units, GrainIsTheAvoirdupoisGrain) {
  // 7000 grains make one avoirdupois pound, 0.45359237 kg (exact by definition).
  EXPECT_NEAR(to_grains(0.45359237), 7000.0, 1e-9);
  EXPECT_DOUBLE_EQ(from_grains(1.0), 6.479891e-5);
}

TEST(Cumulative, CountAboveIsExactOnAHandBuiltSet) {
  const Population p = hand_set();
  const auto e = CsvTable::load(data_path("hand_set_expected.csv"));
  const auto q = e.col("query_grain"), n = e.col("n_above");
  for (std::size_t i = 0; i < q.size(); ++i)
    EXPECT_EQ(count_above(p, from_grains(q[i])), n[i]) << "query " << q[i] << " grain";
}

TEST(Cumulative, StepCurveIsExactOnAHandBuiltSet) {
  const Cumulative c = cumulative(hand_set());
  const auto e = CsvTable::load(data_path("hand_set_steps.csv"));
  const auto m = e.col("mass_grain"), n = e.col("n_ge");
  ASSERT_EQ(c.mass.size(), m.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    EXPECT_NEAR(to_grains(c.mass[i]), m[i], 1e-12);
    EXPECT_EQ(c.n_ge[i], n[i]);
  }
}

TEST(Cumulative, GridCountsAgreeWithTheStepCurve) {
  const Population p = hand_set();
  const Cumulative c = cumulative(p);
  const auto g = count_at_least_on_grid(p, c.mass);
  for (std::size_t i = 0; i < g.size(); ++i) EXPECT_EQ(g[i], c.n_ge[i]);
  // between steps N(>=m) = N(>m)
  const std::vector<double> q{from_grains(0.2), from_grains(2), from_grains(7), from_grains(11)};
  const auto gq = count_at_least_on_grid(p, q);
  for (std::size_t i = 0; i < q.size(); ++i) EXPECT_EQ(gq[i], count_above(p, q[i]));
}

TEST(TopN, RanksFollowWeightsOnAHandBuiltSet) {
  const RankCurve r = top_n(hand_set(), 6);
  const auto e = CsvTable::load(data_path("hand_set_top.csv"));
  const auto rank = e.col("rank"), m = e.col("mass_grain");
  ASSERT_EQ(r.rank.size(), rank.size());
  for (std::size_t i = 0; i < rank.size(); ++i) {
    EXPECT_EQ(r.rank[i], rank[i]);
    EXPECT_NEAR(to_grains(r.mass[i]), m[i], 1e-12);
  }
  EXPECT_EQ(top_n(hand_set(), 50).rank.size(), 7u);  // only 7 ranks exist
}

TEST(Mirror, HandBuiltSectorPiecesBecomeFullCylinderPieces) {
  const auto t = CsvTable::load(data_path("mirror_cases.csv"));
  const auto deg = t.col("sector_deg"), m = t.col("mass_kg"), planes = t.col("planes"), fm = t.col("full_mass_kg"),
             fw = t.col("full_weight");
  for (std::size_t i = 0; i < deg.size(); ++i) {
    const double mass[1] = {m[i]};
    const std::uint32_t pl[1] = {static_cast<std::uint32_t>(planes[i])};
    const Population p = mirror_to_full(mass, pl, sector_geometry(deg[i] * frag::units::pi / 180));
    ASSERT_EQ(p.size(), 1u);
    EXPECT_DOUBLE_EQ(p.mass[0], fm[i]) << "row " << i;
    EXPECT_DOUBLE_EQ(p.weight[0], fw[i]) << "row " << i;
    // the full cylinder holds 360/angle times the sector's mass
    EXPECT_NEAR(p.total_mass(), m[i] * 360 / deg[i], 1e-12);
  }
}

TEST(Mirror, SummaryCountsAndMassAreKeptForASector) {
  const std::vector<double> m{1, 2, 3, 0.5, 0.25};
  const std::vector<std::uint32_t> pl{0, 1, 2, 3, 0};
  MirrorSummary s;
  const Population p = mirror_to_full(m, pl, sector_geometry(frag::units::pi / 2), &s);
  EXPECT_EQ(s.k, 4);
  EXPECT_EQ(s.interior, 2u);
  EXPECT_EQ(s.one_plane, 2u);
  EXPECT_EQ(s.two_planes, 1u);
  EXPECT_NEAR(p.total_mass(), 4 * 6.75, 1e-12);
  EXPECT_NE(s.how().find("360/4"), std::string::npos);
}

TEST(Mirror, AxialPlaneHalvesTheLength) {
  // A 90 degree sector of half the length (plane 2 normal to the axis): 8 copies.
  MirrorGeometry g = sector_geometry(frag::units::pi / 2);
  g.axial_planes = 4;
  const std::vector<double> m{1, 1, 1, 1};
  const std::vector<std::uint32_t> pl{0, 4, 5, 7};
  const Population p = mirror_to_full(m, pl, g);
  EXPECT_EQ(g.copies(), 8);
  EXPECT_EQ(p.mass, (std::vector<double>{1, 2, 4, 8}));    // interior; axial; axial + one side; ring x 2
  EXPECT_EQ(p.weight, (std::vector<double>{8, 4, 2, 1}));
  EXPECT_NEAR(p.total_mass(), 8 * 4, 1e-12);
}

TEST(Mirror, RejectsInconsistentInput) {
  const std::vector<double> m{1};
  const std::vector<std::uint32_t> pl{1}, bit2{4};
  // a full cylinder has no symmetry plane to touch
  EXPECT_THROW(mirror_to_full(m, pl, sector_geometry(2 * frag::units::pi)), frag::Error);
  // a plane the model does not have
  EXPECT_THROW(mirror_to_full(m, bit2, sector_geometry(frag::units::pi / 2)), frag::Error);
  // 100 degrees does not divide the circle
  EXPECT_THROW(sector_geometry(100 * frag::units::pi / 180), frag::Error);
  // one flag per piece
  const std::vector<std::uint32_t> two{0, 0};
  EXPECT_THROW(mirror_to_full(m, two, sector_geometry(frag::units::pi / 2)), frag::Error);
  try {
    sector_geometry(100 * frag::units::pi / 180);
  } catch (const frag::Error& e) {
    EXPECT_EQ(e.code(), frag::ExitCode::bad_input);
    EXPECT_NE(std::string(e.what()).find("360"), std::string::npos);
  }
}

TEST(Ensemble, MedianAndBandOnACommonGrid) {
  // Three runs: N(>=m) at 1, 2, 3 kg is (3,2,1), (5,1,0), (4,4,4).
  std::vector<Population> runs(3);
  runs[0] = unit_population(std::vector<double>{1, 2, 3});
  runs[1] = unit_population(std::vector<double>{1, 1, 1, 1, 2});
  runs[2] = unit_population(std::vector<double>{3, 3, 3, 3});
  const std::vector<double> grid{1, 2, 3};
  const Band b = ensemble_band(runs, grid);
  EXPECT_EQ(b.median, (std::vector<double>{4, 2, 1}));
  EXPECT_EQ(b.min, (std::vector<double>{3, 1, 0}));
  EXPECT_EQ(b.max, (std::vector<double>{5, 4, 4}));
  // an even number of runs: mean of the two middle values
  const Band b2 = ensemble_band(std::span<const Population>(runs.data(), 2), grid);
  EXPECT_EQ(b2.median, (std::vector<double>{4, 1.5, 0.5}));
}

TEST(Ensemble, LogGridEndsAndSpacing) {
  const auto g = log_grid(1e-5, 1e-1, 5);
  ASSERT_EQ(g.size(), 5u);
  EXPECT_DOUBLE_EQ(g.front(), 1e-5);
  EXPECT_DOUBLE_EQ(g.back(), 1e-1);
  EXPECT_NEAR(g[2], 1e-3, 1e-15);
  EXPECT_THROW(log_grid(0, 1, 5), frag::Error);
}
