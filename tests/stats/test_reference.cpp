// The reference-data CSV (docs/stats.md): both forms, and errors that name the line.
#include <gtest/gtest.h>

#include "csv_table.h"
#include "frag/error.h"
#include "stats/report.h"

using namespace frag::stats;

TEST(ReferenceCsv, CountsAndCumulativeFormsGiveTheSamePieces) {
  const Population c = read_reference_csv(data_path("reference_cumulative.csv"));
  // {2 g x 1, 1 g x 2, 0.5 g x 3}
  ASSERT_EQ(c.size(), 3u);
  EXPECT_DOUBLE_EQ(c.mass[0], 2e-3);
  EXPECT_EQ(c.weight, (std::vector<double>{1, 2, 3}));
  const Population s = read_reference_csv(data_path("reference_synthetic.csv"));
  EXPECT_EQ(s.total_weight(), 231);
  EXPECT_DOUBLE_EQ(s.mass[0], 400 * frag::units::grain);
}

TEST(ReferenceCsv, ErrorsNameTheFileAndLine) {
  const auto code_and_text = [](const std::string& f) -> std::pair<frag::ExitCode, std::string> {
    try {
      read_reference_csv(data_path(f));
    } catch (const frag::Error& e) {
      return {e.code(), e.what()};
    }
    return {frag::ExitCode::ok, ""};
  };
  auto [c1, t1] = code_and_text("reference_bad_number.csv");
  EXPECT_EQ(c1, frag::ExitCode::bad_input);
  EXPECT_NE(t1.find("line 3"), std::string::npos) << t1;
  EXPECT_NE(t1.find("abc"), std::string::npos) << t1;
  auto [c2, t2] = code_and_text("reference_no_mass.csv");
  EXPECT_EQ(c2, frag::ExitCode::bad_input);
  EXPECT_NE(t2.find("mass_grain"), std::string::npos) << t2;
  auto [c3, t3] = code_and_text("reference_cumulative_decreasing.csv");
  EXPECT_EQ(c3, frag::ExitCode::bad_input);
  EXPECT_NE(t3.find("n_ge"), std::string::npos) << t3;
  auto [c4, t4] = code_and_text("no_such_file.csv");
  EXPECT_EQ(c4, frag::ExitCode::bad_input);
}
