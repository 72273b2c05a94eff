// Options of the [stats] section and the reference-data CSV (see report.h).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include "frag/error.h"
#include "frag/h5.h"
#include "stats/report.h"

namespace frag::stats {

double StatsOptions::mass_scale() const {
  if (mass_unit == "grain") return 1 / units::grain;
  if (mass_unit == "g") return 1e3;
  return 1.0;
}

StatsOptions stats_options(const Section& s, const std::string& scene_dir) {
  StatsOptions o;
  const auto bad = [&](const std::string& key, const std::string& what) {
    return input_error(s.where() + ", key " + key + ": " + what);
  };
  o.reference_path = s.string("reference_data");
  if (!o.reference_path.empty() && std::filesystem::path(o.reference_path).is_relative() && !scene_dir.empty())
    o.reference_path = (std::filesystem::path(scene_dir) / o.reference_path).string();
  o.reference_label = s.string("reference_label");
  o.lower_mass = s.number("lower_mass");
  if (!(o.lower_mass > 0) || !std::isfinite(o.lower_mass)) throw bad("lower_mass", "expected a positive mass");
  o.top_n = static_cast<int>(s.integer("top_n"));
  if (o.top_n < 1) throw bad("top_n", "expected at least 1");
  if (s.has("element_mass")) {
    o.element_mass = s.number("element_mass");
    if (!(*o.element_mass > 0)) throw bad("element_mass", "expected a positive mass");
  }
  o.full_cylinder = s.boolean("full_cylinder");
  o.grid_points = static_cast<int>(s.integer("grid_points"));
  if (o.grid_points < 2) throw bad("grid_points", "expected at least 2");
  o.zone_width_deg = s.number("polar_zone_width") * 180 / units::pi;
  const double nz = 180 / o.zone_width_deg;
  if (!(o.zone_width_deg > 0) || std::abs(nz - std::round(nz)) > 1e-6 * nz)
    throw bad("polar_zone_width", "expected a width that divides 180 deg");
  o.bins_per_decade = static_cast<int>(s.integer("velocity_bins_per_decade"));
  if (o.bins_per_decade < 1) throw bad("velocity_bins_per_decade", "expected at least 1");
  const long long fm = s.integer("fit_min_count");
  if (fm < 2) throw bad("fit_min_count", "expected at least 2");
  o.fit_min_count = static_cast<std::size_t>(fm);
  o.fit_lower = s.string("fit_lower");
  o.pile_up_factor = s.number("pile_up_factor");            // range checked where the key is declared
  o.fit_bootstrap = static_cast<int>(s.integer("fit_bootstrap"));
  o.mass_unit = s.string("mass_unit");
  o.plot_formats = s.string_list("plot_formats");
  for (const auto& f : o.plot_formats)
    if (f != "png" && f != "svg") throw bad("plot_formats", "'" + f + "' is not one of png, svg");
  return o;
}

namespace {
std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}
}  // namespace

Population read_reference_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw input_error("reference data '" + path + "': cannot read the file");
  std::string line;
  int lineno = 0, mass_col = -1, count_col = -1;
  double scale = 0;
  bool cumulative = false;
  std::vector<std::string> header;
  std::vector<double> mass, count;
  const auto where = [&](const std::string& what) {
    return input_error("reference data '" + path + "', line " + std::to_string(lineno) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++lineno;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(t);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(trim(c));
    if (header.empty()) {
      header = cells;
      for (int i = 0; i < static_cast<int>(cells.size()); ++i) {
        const std::string& h = cells[i];
        double sc = h == "mass_grain" ? units::grain : h == "mass_g" ? 1e-3 : h == "mass_kg" ? 1.0 : 0.0;
        if (sc > 0) {
          if (mass_col >= 0) throw where("two mass columns");
          mass_col = i, scale = sc;
        }
        if (h == "count" || h == "n_ge") {
          if (count_col >= 0) throw where("two count columns ('count' and 'n_ge')");
          count_col = i, cumulative = h == "n_ge";
        }
      }
      if (mass_col < 0) throw where("the header has no mass column; expected one of mass_grain, mass_g, mass_kg");
      if (count_col < 0) throw where("the header has no count column; expected 'count' or 'n_ge'");
      continue;
    }
    if (cells.size() != header.size())
      throw where(std::to_string(cells.size()) + " fields; the header has " + std::to_string(header.size()));
    const auto num = [&](int col) {
      const std::string& f = cells[col];
      std::size_t used = 0;
      double v = 0;
      try {
        v = std::stod(f, &used);
      } catch (...) {
        used = 0;
      }
      if (used != f.size() || f.empty() || !std::isfinite(v))
        throw where("field '" + header[col] + "' = '" + f + "' is not a finite number");
      return v;
    };
    const double m = num(mass_col), n = num(count_col);
    if (!(m > 0)) throw where("field '" + header[mass_col] + "' must be positive");
    if (n < 0) throw where("field '" + header[count_col] + "' must not be negative");
    mass.push_back(m * scale);
    count.push_back(n);
  }
  if (header.empty()) throw input_error("reference data '" + path + "': empty file (no header)");
  if (mass.empty()) throw input_error("reference data '" + path + "': no data rows");
  Population p;
  if (!cumulative) {
    for (std::size_t i = 0; i < mass.size(); ++i)
      if (count[i] > 0) p.add(mass[i], count[i]);
    return p;
  }
  // Cumulative: sort by decreasing mass; n_ge must not decrease; counts are the steps.
  std::vector<std::size_t> idx(mass.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return mass[a] > mass[b]; });
  double prev = 0;
  for (std::size_t i : idx) {
    if (count[i] < prev - 1e-9 * prev)
      throw input_error("reference data '" + path + "': column n_ge decreases towards smaller masses (" +
                        std::to_string(count[i]) + " below " + std::to_string(prev) +
                        "); a cumulative count must grow as the mass falls");
    if (count[i] > prev) p.add(mass[i], count[i] - prev);
    prev = std::max(prev, count[i]);
  }
  return p;
}

Population read_reference(const std::string& path, bool full_cylinder) {
  if (!h5::File::is_hdf5(path)) return read_reference_csv(path);  // (which names an unreadable file)
  const RunPieces r = load_run(path, scene_for_stage("", path), full_cylinder);
  return r.has_subgrid ? r.subgrid : r.with_particles();
}

}  // namespace frag::stats
