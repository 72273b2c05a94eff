// Outputs of stats: CSV, HDF5, gnuplot plots, summary (see report.h, docs/stats.md).
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "frag/buildinfo.h"
#include "frag/error.h"
#include "frag/h5.h"
#include "frag/output.h"
#include "stats/report.h"

namespace fs = std::filesystem;

namespace frag::stats {

namespace {

constexpr const char* stats_schema = "frag.stats";
constexpr int stats_schema_version = 1;

std::string num(double v) {
  if (!std::isfinite(v)) return "nan";
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// The plots made, with the data they need.
struct PlotSpec {
  std::string name;  // file stem: cumulative, top_n, spray, velocity_mass
};

std::vector<PlotSpec> plots(const Analysis& a) {
  std::vector<PlotSpec> p{{"cumulative"}, {"top_n"}};
  bool vel = false;
  for (int k = 0; k < n_populations; ++k) vel = vel || (a.runs[0].pop[k].present && !a.runs[0].pop[k].spray.number.empty());
  if (vel) {
    p.push_back({"spray"});
    p.push_back({"velocity_mass"});
  }
  return p;
}

// The population the fits and spray plots show: the last stage present.
int final_population(const RunResult& r) {
  for (int k = n_populations - 1; k >= 0; --k)
    if (r.pop[k].present) return k;
  return 0;
}

std::string quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

// ---- gnuplot scripts ----

std::string terminal(const std::string& fmt) {
  return fmt == "png" ? "set terminal pngcairo size 1000,700 enhanced font \"Sans,11\"\n"
                      : "set terminal svg size 1000,700 enhanced font \"Sans,11\" background \"white\"\n";
}

std::string cumulative_body(const Analysis& a, const StatsOptions& o) {
  const double sc = o.mass_scale();
  const std::string u = o.mass_unit;
  std::ostringstream s;
  s << "set datafile separator comma\nset logscale xy\nset grid\nset key top right\nset samples 1000\n";
  s << "set xlabel " << quote("mass m [" + u + "]") << "\nset ylabel \"N(>=m): pieces of mass m or more\"\n";
  const bool full = a.runs[0].pieces.mirror.copies > 1;
  s << "set title " << quote(std::string("Cumulative number above mass") + (full ? " (full cylinder, mirrored)" : "")) << "\n";
  const RunResult& r0 = a.runs[0];
  if (r0.element_mass > 0) {
    s << "ME = " << num(r0.element_mass * sc) << "\n";
    s << "set arrow 1 from ME, graph 0 to ME, graph 1 nohead dashtype 2 linecolor \"gray40\"\n";
    s << "set label 1 \"element mass\" at ME, graph 0.04 offset 0.5,0 textcolor \"gray40\"\n";
  }
  s << "LO = " << num(o.lower_mass * sc) << "\n";
  // Axes: the data's range (and the element mass), whole decades; counts from 1/2.
  double xlo = INFINITY, xhi = 0, yhi = 1;
  for (const auto& r : a.runs)
    for (int k = 0; k < n_populations; ++k)
      if (r.pop[k].present && !r.pop[k].curve.mass.empty()) {
        xlo = std::min(xlo, r.pop[k].curve.mass.back());
        xhi = std::max(xhi, r.pop[k].curve.mass.front());
        yhi = std::max(yhi, r.pop[k].curve.n_ge.back());
      }
  if (a.has_reference && !a.reference_curve.mass.empty()) {
    xlo = std::min(xlo, a.reference_curve.mass.back());
    xhi = std::max(xhi, a.reference_curve.mass.front());
    yhi = std::max(yhi, a.reference_curve.n_ge.back());
  }
  if (r0.element_mass > 0) xlo = std::min(xlo, r0.element_mass / 2);
  if (xhi > 0 && std::isfinite(xlo)) {
    const double x0 = std::pow(10, std::floor(std::log10(xlo * sc))), x1 = std::pow(10, std::ceil(std::log10(xhi * sc * 1.01)));
    s << "set xrange [" << num(x0) << ":" << num(x1) << "]\n";
    // the other unit on the top axis (grams for grains and kg, grains for grams)
    const std::string u2 = o.mass_unit == "g" ? "grain" : "g";
    const double f = (u2 == "g" ? 1e3 : 1 / units::grain) / sc;  // mass_unit -> u2
    s << "set logscale x2\nset x2range [" << num(x0 * f) << ":" << num(x1 * f) << "]\nset x2tics\nset xtics nomirror\n"
      << "set format x2 \"10^{%L}\"\nset x2label " << quote("mass [" + u2 + "]") << "\n";
    s << "HI = " << num(xhi * sc) << "\n";
  } else {
    s << "HI = 1e300\n";
  }
  s << "set yrange [0.5:" << num(std::pow(10, std::ceil(std::log10(yhi * 1.5)))) << "]\n";
  s << "set format x \"10^{%L}\"\nset format y \"10^{%L}\"\n";
  const int fk = final_population(r0);
  const PopulationResult& fp = r0.pop[fk];
  std::vector<std::string> items;
  const char* colors[n_populations] = {"#1f77b4", "#ff7f0e", "#2ca02c"};
  for (int k = 0; k < n_populations; ++k) {
    if (!r0.pop[k].present) continue;
    const std::string file = std::string("cumulative_") + population_key(k) + ".csv";
    if (a.ensemble && a.band_present[k]) {
      const std::string ef = std::string("ensemble_") + population_key(k) + ".csv";
      items.push_back(quote(ef) + " using 1:($3>0?$3:0.5):4 with filledcurves fillstyle transparent solid 0.2 noborder linecolor " +
                      quote(colors[k]) + " title " + quote(std::string(population_title(k)) + " min-max"));
      items.push_back(quote(ef) + " using 1:2 with lines linewidth 2 linecolor " + quote(colors[k]) + " title " +
                      quote(std::string(population_title(k)) + " median of " + std::to_string(a.runs.size()) + " runs"));
    } else {
      const char* width[n_populations] = {"4", "2.5", "1.5"};  // later stages drawn thinner, on top
      items.push_back(quote(file) + " using 2:($1==0?$3:1/0) with steps linewidth " + width[k] + " linecolor " + quote(colors[k]) +
                      " title " + quote(population_title(k)));
    }
  }
  if (a.has_reference)
    items.push_back("\"reference.csv\" using 1:2 with points pointtype 7 pointsize 0.8 linecolor \"black\" title " +
                    quote(o.reference_label));
  if (fp.mott.ok) {
    s << "MU = " << num(fp.mott.mu * sc) << "\nN0 = " << num(fp.mott.n0) << "\n";
    s << "MLO = " << num(fp.mott.lower * sc) << "\n";
    s << "mott(x) = x >= MLO && x <= HI ? N0*exp(-sqrt(x/MU)) : 1/0\n";
    char t[160];
    std::snprintf(t, sizeof t, "Mott fit, %s (mu = %.3g %s, above %.3g %s, KS p %.2g)", population_title(fk),
                  fp.mott.mu * sc, u.c_str(), fp.mott.lower * sc, u.c_str(), fp.mott_gof.p_value);
    items.push_back("mott(x) with lines dashtype 3 linewidth 2 linecolor \"#d62728\" title " + quote(t));
  }
  if (fp.power_law.ok) {
    s << "PB = " << num(fp.power_law.b) << "\nPN = " << num(fp.power_law.n_used) << "\n";
    s << "PLO = " << num(fp.power_law.lower * sc) << "\n";
    s << "plaw(x) = x >= PLO && x <= HI ? PN*(x/PLO)**(-PB) : 1/0\n";
    char t[160];
    std::snprintf(t, sizeof t, "power law fit, %s (b = %.3g, above %.3g %s, KS p %.2g)", population_title(fk),
                  fp.power_law.b, fp.power_law.lower * sc, u.c_str(), fp.power_law_gof.p_value);
    items.push_back("plaw(x) with lines dashtype 4 linewidth 2 linecolor \"#9467bd\" title " + quote(t));
  }
  s << "plot ";
  for (std::size_t i = 0; i < items.size(); ++i) s << (i ? ", \\\n     " : "") << items[i];
  s << "\n";
  return s.str();
}

std::string top_body(const Analysis& a, const StatsOptions& o) {
  std::ostringstream s;
  s << "set datafile separator comma\nset logscale y\nset grid\nset key top right\nset format y \"10^{%L}\"\n";
  s << "set xlabel \"rank\"\nset ylabel " << quote("mass [" + o.mass_unit + "]") << "\n";
  s << "set title " << quote("Top " + std::to_string(o.top_n) + " fragments by mass") << "\n";
  std::vector<std::string> items;
  for (std::size_t i = 0; i < a.runs.size(); ++i)
    items.push_back("\"top_n.csv\" using ($1==" + std::to_string(i) + "?$2:1/0):3 with linespoints pointtype 7 pointsize 0.6 title " +
                    quote(a.runs.size() == 1 ? std::string("fragments") : "fragments, run " + std::to_string(i)));
  if (a.has_reference)
    items.push_back("\"top_n.csv\" using ($1==-1?$2:1/0):3 with linespoints pointtype 5 pointsize 0.7 linecolor \"black\" title " +
                    quote(o.reference_label));
  s << "plot ";
  for (std::size_t i = 0; i < items.size(); ++i) s << (i ? ", \\\n     " : "") << items[i];
  s << "\n";
  return s.str();
}

std::string spray_body(const Analysis& a, const StatsOptions& o) {
  const int fk = final_population(a.runs[0]);
  std::ostringstream s;
  const std::string key = population_key(fk);
  s << "set datafile separator comma\nset grid\nset key top right\nset style fill solid 0.5\nset boxwidth "
    << num(o.zone_width_deg * 0.9) << "\n";
  s << "set xlabel \"polar angle of the velocity from +z [deg]\"\nset xrange [0:180]\nset xtics 0,"
    << num(std::max(10.0, o.zone_width_deg)) << ",180\n";
  s << "set ylabel \"pieces per zone\"\nset y2label \"mass per zone [kg]\"\nset y2tics\nset ytics nomirror\n";
  s << "set title " << quote(std::string("Spray, ") + population_title(fk) + ", run 0") << "\n";
  s << "plot \"spray.csv\" using (strcol(1) eq " << quote(key) << " && $2==0 ? ($3+$4)/2 : 1/0):5 with boxes title \"number\", \\\n"
    << "     \"spray.csv\" using (strcol(1) eq " << quote(key) << " && $2==0 ? ($3+$4)/2 : 1/0):6 axes x1y2 with linespoints pointtype 7 linewidth 2 title \"mass\"\n";
  return s.str();
}

std::string velocity_body(const Analysis& a, const StatsOptions& o) {
  std::ostringstream s;
  s << "set datafile separator comma\nset logscale x\nset grid\nset key top right\nset format x \"10^{%L}\"\n";
  s << "set xlabel " << quote("mass [" + o.mass_unit + "]") << "\nset ylabel \"speed [m/s]\"\n";
  s << "set title \"Speed against mass (mean and range per bin), run 0\"\n";
  std::vector<std::string> items;
  items.push_back("\"fragments_table.csv\" using ($1==0?$2:1/0):5 with points pointtype 6 pointsize 0.4 linecolor \"gray60\" "
                  "title \"each fragment\"");
  for (int k = 0; k < n_populations; ++k) {
    if (!a.runs[0].pop[k].present || a.runs[0].pop[k].velocity.number.empty()) continue;
    const std::string sel = "(strcol(1) eq " + quote(population_key(k)) + " && $2==0 ? sqrt($3*$4) : 1/0)";
    items.push_back("\"velocity_mass.csv\" using " + sel + ":6:7:8 with yerrorlines pointtype 7 title " +
                    quote(population_title(k)));
  }
  s << "plot ";
  for (std::size_t i = 0; i < items.size(); ++i) s << (i ? ", \\\n     " : "") << items[i];
  s << "\n";
  return s.str();
}

// Whether a plot has any point to show (gnuplot fails when every item of a
// plot is empty; an empty plot gets fixed ranges and a label instead).
bool plot_has_data(const std::string& name, const Analysis& a) {
  bool any = false;
  for (const auto& r : a.runs)
    for (int k = 0; k < n_populations; ++k) {
      const auto& p = r.pop[k];
      if (!p.present) continue;
      if (name == "cumulative") any = any || !p.curve.mass.empty();
      if (name == "top_n") any = any || (k == 0 && !p.top.mass.empty());
      if (name == "spray") any = any || !p.spray.number.empty();
      if (name == "velocity_mass") any = any || !p.velocity.number.empty();
    }
  if (a.has_reference && (name == "cumulative" || name == "top_n")) any = any || !a.reference_curve.mass.empty();
  return any;
}

std::string plot_body(const std::string& name, const Analysis& a, const StatsOptions& o) {
  std::string body = name == "cumulative" ? cumulative_body(a, o)
                     : name == "top_n"    ? top_body(a, o)
                     : name == "spray"    ? spray_body(a, o)
                                          : velocity_body(a, o);
  // every plot command starts with an invisible item, so that empty data files only warn
  const auto at = body.rfind("\nplot ");
  const std::size_t pos = at == std::string::npos ? 0 : at + 1;
  body.insert(pos + 5, "1/0 notitle, ");
  if (!plot_has_data(name, a))
    body.insert(pos, "set xrange [1:10]\nset yrange [1:10]\nset label 99 \"no pieces to show\" at graph 0.5, graph 0.5 center\n");
  return body;
}

// The whole script: one terminal and output per format, the body each time.
// `outputs` maps format -> output file name (relative to the folder).
std::string plot_script(const std::string& name, const Analysis& a, const StatsOptions& o,
                        const std::map<std::string, std::string>& outputs) {
  std::ostringstream s;
  s << "# " << name << " plot, written by stats " << buildinfo::version() << " (" << buildinfo::git_hash()
    << "); run record in stats.h5 /provenance.\n# Rerun in this folder: gnuplot " << name << ".gp\n";
  const std::string body = plot_body(name, a, o);
  for (const auto& f : o.plot_formats) {
    s << "reset\n" << terminal(f) << "set output " << quote(outputs.at(f)) << "\n" << body << "unset output\n";
  }
  return s.str();
}

// ---- CSV ----

std::string csv_cumulative(const Analysis& a, int k, const StatsOptions& o) {
  std::ostringstream s;
  s << "run,mass_" << o.mass_unit << ",n_ge\n";
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    const auto& c = a.runs[i].pop[k].curve;
    for (std::size_t j = 0; j < c.mass.size(); ++j) s << i << ',' << num(c.mass[j] * o.mass_scale()) << ',' << num(c.n_ge[j]) << '\n';
  }
  return s.str();
}

std::string csv_band(const Band& b, const StatsOptions& o) {
  std::ostringstream s;
  s << "mass_" << o.mass_unit << ",median,min,max\n";
  for (std::size_t j = 0; j < b.mass.size(); ++j)
    s << num(b.mass[j] * o.mass_scale()) << ',' << num(b.median[j]) << ',' << num(b.min[j]) << ',' << num(b.max[j]) << '\n';
  return s.str();
}

std::string csv_reference(const Analysis& a, const StatsOptions& o) {
  std::ostringstream s;
  s << "mass_" << o.mass_unit << ",n_ge\n";
  for (std::size_t j = 0; j < a.reference_curve.mass.size(); ++j)
    s << num(a.reference_curve.mass[j] * o.mass_scale()) << ',' << num(a.reference_curve.n_ge[j]) << '\n';
  return s.str();
}

std::string csv_top(const Analysis& a, const StatsOptions& o) {
  std::ostringstream s;
  s << "run,rank,mass_" << o.mass_unit << "\n";
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    const auto& t = a.runs[i].pop[0].top;
    for (std::size_t j = 0; j < t.rank.size(); ++j) s << i << ',' << num(t.rank[j]) << ',' << num(t.mass[j] * o.mass_scale()) << '\n';
  }
  if (a.has_reference)
    for (std::size_t j = 0; j < a.reference_top.rank.size(); ++j)
      s << -1 << ',' << num(a.reference_top.rank[j]) << ',' << num(a.reference_top.mass[j] * o.mass_scale()) << '\n';
  return s.str();
}

void fit_rows(std::ostringstream& s, const std::string& pop, long run, const MottFit& m, const PowerLawFit* pl,
              const PowerLawFit* csn, double sc, const GoodnessOfFit* mg = nullptr,
              const GoodnessOfFit* pg = nullptr) {
  auto p_of = [](const GoodnessOfFit* g) { return g && g->ok ? num(g->p_value) : std::string(); };
  if (m.ok)
    s << pop << ',' << run << ",mott," << num(m.lower * sc) << ',' << num(m.mu * sc) << ',' << num(m.mu_se * sc) << ','
      << num(m.n0) << ",,,,," << num(m.n_used) << ',' << num(m.n_eff) << ',' << (mg && mg->ok ? num(mg->ks) : "")
      << ',' << p_of(mg) << "\n";
  for (const PowerLawFit* f : {pl, csn}) {
    if (!f || !f->ok) continue;
    s << pop << ',' << run << ',' << (f == pl ? "power_law" : "power_law_ks") << ',' << num(f->lower * sc) << ",,,,"
      << num(f->alpha) << ',' << num(f->alpha_se) << ',' << num(f->b) << ',' << num(f->b_se) << ',' << num(f->n_used)
      << ',' << num(f->n_eff) << ',' << num(f->ks) << ',' << (f == pl ? p_of(pg) : std::string()) << '\n';
  }
}

std::string csv_fits(const Analysis& a, const StatsOptions& o) {
  std::ostringstream s;
  const std::string u = o.mass_unit;
  s << "population,run,model,lower_" << u << ",mu_" << u << ",mu_se_" << u
    << ",n0,alpha,alpha_se,b,b_se,n_used,n_eff,ks,ks_p\n";
  for (std::size_t i = 0; i < a.runs.size(); ++i)
    for (int k = 0; k < n_populations; ++k) {
      const auto& p = a.runs[i].pop[k];
      if (p.present)
        fit_rows(s, population_key(k), static_cast<long>(i), p.mott, &p.power_law, &p.power_law_csn, o.mass_scale(),
                 &p.mott_gof, &p.power_law_gof);
    }
  if (a.has_reference) fit_rows(s, "reference", -1, a.reference_mott, nullptr, nullptr, o.mass_scale());
  return s.str();
}

std::string csv_pileup(const Analysis& a, const StatsOptions& o) {
  std::ostringstream s;
  const std::string u = o.mass_unit;
  const double sc = o.mass_scale();
  s << "population,run,element_mass_" << u << ",observed,predicted,ratio,alpha,b,m_lo_" << u << ",n_tail\n";
  for (std::size_t i = 0; i < a.runs.size(); ++i)
    for (int k = 0; k < n_populations; ++k) {
      const auto& p = a.runs[i].pop[k];
      if (!p.present || !(p.pileup.element_mass > 0)) continue;
      const auto& q = p.pileup;
      s << population_key(k) << ',' << i << ',' << num(q.element_mass * sc) << ',' << num(q.observed) << ','
        << (q.ok ? num(q.predicted) : "nan") << ',' << (q.ok ? num(q.ratio) : "nan") << ','
        << (q.fit.ok ? num(q.fit.alpha) : "nan") << ',' << (q.fit.ok ? num(q.fit.b) : "nan") << ','
        << (q.fit.ok ? num(q.fit.lower * sc) : "nan") << ',' << num(q.fit.n_used) << '\n';
    }
  return s.str();
}

std::string csv_spray(const Analysis& a) {
  std::ostringstream s;
  s << "population,run,zone_lo_deg,zone_hi_deg,number,mass_kg\n";
  for (std::size_t i = 0; i < a.runs.size(); ++i)
    for (int k = 0; k < n_populations; ++k) {
      const auto& z = a.runs[i].pop[k].spray;
      for (std::size_t j = 0; j < z.number.size(); ++j)
        s << population_key(k) << ',' << i << ',' << num(z.lo_deg[j]) << ',' << num(z.hi_deg[j]) << ',' << num(z.number[j])
          << ',' << num(z.mass[j]) << '\n';
    }
  return s.str();
}

std::string csv_velocity(const Analysis& a, const StatsOptions& o) {
  std::ostringstream s;
  const std::string u = o.mass_unit;
  s << "population,run,mass_lo_" << u << ",mass_hi_" << u << ",number,mean_speed_m_per_s,min_speed_m_per_s,max_speed_m_per_s\n";
  for (std::size_t i = 0; i < a.runs.size(); ++i)
    for (int k = 0; k < n_populations; ++k) {
      const auto& v = a.runs[i].pop[k].velocity;
      for (std::size_t j = 0; j < v.number.size(); ++j)
        s << population_key(k) << ',' << i << ',' << num(v.mass_lo[j] * o.mass_scale()) << ','
          << num(v.mass_hi[j] * o.mass_scale()) << ',' << num(v.number[j]) << ',' << num(v.mean_speed[j]) << ','
          << num(v.min_speed[j]) << ',' << num(v.max_speed[j]) << '\n';
    }
  return s.str();
}

std::string csv_fragment_table(const Analysis& a, const StatsOptions& o) {
  std::ostringstream s;
  s << "run,mass_" << o.mass_unit << ",weight,symmetry_planes,speed_m_per_s,polar_angle_deg,presented_area_m2\n";
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    const auto& R = a.runs[i].pieces;
    const auto& p = R.fragments;
    const bool v = p.velocity.size() == 3 * p.size();
    const auto sp = v ? speeds(p.velocity) : std::vector<double>(p.size(), NAN);
    const auto th = v ? polar_angles_deg(p.velocity) : std::vector<double>(p.size(), NAN);
    for (std::size_t j = 0; j < p.size(); ++j)
      s << i << ',' << num(p.mass[j] * o.mass_scale()) << ',' << num(p.weight[j]) << ','
        << (j < R.fragment_planes.size() ? R.fragment_planes[j] : 0u) << ',' << num(sp[j]) << ',' << num(th[j]) << ','
        << num(j < R.fragment_presented_area.size() ? R.fragment_presented_area[j] : NAN) << '\n';
  }
  return s.str();
}

std::string csv_balance(const Analysis& a) {
  std::ostringstream s;
  s << "run,initial_kg,fragments_kg,particles_kg,lumped_kg,recovered_kg,recovered_over_initial,above_lower_kg,"
       "above_lower_over_initial\n";
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    const auto& b = a.runs[i].balance;
    s << i << ',' << num(b.initial) << ',' << num(b.fragments) << ',' << num(b.particles) << ',' << num(b.lumped) << ','
      << num(b.recovered) << ',' << (b.initial > 0 ? num(b.ratio) : "nan") << ',' << num(b.above_lower) << ','
      << (b.initial > 0 ? num(b.ratio_above_lower) : "nan") << '\n';
  }
  return s.str();
}

std::string csv_distances(const Analysis& a, const StatsOptions& o) {
  std::ostringstream s;
  s << "population,run,ks_distance,ks_at_mass_" << o.mass_unit
    << ",ks_p_value,n_eff_model,n_eff_reference,top_ranks,mean_ln_top_ratio,geometric_mean_top_ratio\n";
  for (std::size_t i = 0; i < a.runs.size(); ++i)
    for (int k = 0; k < n_populations; ++k) {
      const auto& p = a.runs[i].pop[k];
      if (!p.present) continue;
      s << population_key(k) << ',' << i << ',' << num(p.ks.d) << ',' << num(p.ks.at_mass * o.mass_scale()) << ','
        << num(p.ks.p_value) << ',' << num(p.ks.n_a) << ',' << num(p.ks.n_b) << ',' << p.top_ratio.ranks << ','
        << num(p.top_ratio.mean_ln_ratio) << ',' << num(std::exp(p.top_ratio.mean_ln_ratio)) << '\n';
    }
  return s.str();
}

// ---- HDF5 ----

void write_h5(const std::string& path, const Analysis& a, const StatsOptions& o, const RunRecord& rec) {
  auto f = h5::File::create(path);
  f.set_schema(stats_schema, stats_schema_version);
  f.set_attr("mass_unit_of_csv", o.mass_unit);
  f.set_attr("lower_mass", o.lower_mass);
  f.set_attr("top_n", static_cast<long long>(o.top_n));
  auto runs = f.create_group("runs");
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    const auto& r = a.runs[i];
    auto g = runs.create_group(std::to_string(i));
    g.set_attr("path", r.path);
    g.set_attr("schema", r.pieces.schema);
    g.set_attr("element_mass", r.element_mass);
    g.set_attr("mirroring", r.pieces.mirror.how());
    g.set_attr("copies", r.pieces.mirror.copies);
    if (!r.pieces.subgrid_note.empty()) g.set_attr("subgrid", r.pieces.subgrid_note);
    auto mb = g.create_group("mass_balance");
    mb.set_attr("initial", r.balance.initial);
    mb.set_attr("fragments", r.balance.fragments);
    mb.set_attr("particles", r.balance.particles);
    mb.set_attr("lumped", r.balance.lumped);
    mb.set_attr("recovered", r.balance.recovered);
    mb.set_attr("above_lower", r.balance.above_lower);
    for (int k = 0; k < n_populations; ++k) {
      const auto& p = r.pop[k];
      if (!p.present) continue;
      auto gp = g.create_group(population_key(k));
      gp.write("cumulative_mass", p.curve.mass, "kg");
      gp.write("cumulative_n_ge", p.curve.n_ge, "count");
      gp.write("top_rank", p.top.rank, "1");
      gp.write("top_mass", p.top.mass, "kg");
      gp.write("piece_mass", r.population[k].mass, "kg");
      gp.write("piece_weight", r.population[k].weight, "count");
      auto ft = gp.create_group("fits");
      ft.set_attr("mott_ok", static_cast<long long>(p.mott.ok));
      ft.set_attr("mott_lower", p.mott.lower);
      ft.set_attr("mott_mu", p.mott.mu);
      ft.set_attr("mott_mu_se", p.mott.mu_se);
      ft.set_attr("mott_n0", p.mott.n0);
      ft.set_attr("mott_n_eff", p.mott.n_eff);
      ft.set_attr("mott_ks", p.mott_gof.ks);
      ft.set_attr("mott_ks_p", p.mott_gof.p_value);
      ft.set_attr("power_law_ks_p", p.power_law_gof.p_value);
      ft.set_attr("fit_lower", p.fit_lower);
      for (const auto* pl : {&p.power_law, &p.power_law_csn}) {
        const std::string pre = pl == &p.power_law ? "power_law_" : "power_law_ks_";
        ft.set_attr(pre + "ok", static_cast<long long>(pl->ok));
        ft.set_attr(pre + "lower", pl->lower);
        ft.set_attr(pre + "alpha", pl->alpha);
        ft.set_attr(pre + "alpha_se", pl->alpha_se);
        ft.set_attr(pre + "b", pl->b);
        ft.set_attr(pre + "n_used", pl->n_used);
        ft.set_attr(pre + "n_eff", pl->n_eff);
        ft.set_attr(pre + "ks", pl->ks);
      }
      auto pu = gp.create_group("pileup");
      pu.set_attr("element_mass", p.pileup.element_mass);
      pu.set_attr("observed", p.pileup.observed);
      pu.set_attr("predicted", p.pileup.predicted);
      pu.set_attr("ratio", p.pileup.ok ? p.pileup.ratio : NAN);
      if (!p.spray.number.empty()) {
        auto sp = gp.create_group("spray");
        std::vector<double> lo, hi;
        for (double d : p.spray.lo_deg) lo.push_back(d * units::pi / 180);
        for (double d : p.spray.hi_deg) hi.push_back(d * units::pi / 180);
        sp.write("zone_lo", lo, "rad");
        sp.write("zone_hi", hi, "rad");
        sp.write("number", p.spray.number, "count");
        sp.write("mass", p.spray.mass, "kg");
        auto vm = gp.create_group("velocity_by_mass");
        vm.write("mass_lo", p.velocity.mass_lo, "kg");
        vm.write("mass_hi", p.velocity.mass_hi, "kg");
        vm.write("number", p.velocity.number, "count");
        vm.write("mean_speed", p.velocity.mean_speed, "m/s");
        vm.write("min_speed", p.velocity.min_speed, "m/s");
        vm.write("max_speed", p.velocity.max_speed, "m/s");
      }
      if (a.has_reference) {
        auto d = gp.create_group("distance");
        d.set_attr("ks_distance", p.ks.d);
        d.set_attr("ks_at_mass", p.ks.at_mass);
        d.set_attr("ks_p_value", p.ks.p_value);
        d.set_attr("top_ranks", static_cast<long long>(p.top_ratio.ranks));
        d.set_attr("mean_ln_top_ratio", p.top_ratio.mean_ln_ratio);
      }
    }
  }
  if (a.ensemble) {
    auto e = f.create_group("ensemble");
    for (int k = 0; k < n_populations; ++k) {
      if (!a.band_present[k]) continue;
      auto g = e.create_group(population_key(k));
      g.write("mass", a.band[k].mass, "kg");
      g.write("median", a.band[k].median, "count");
      g.write("min", a.band[k].min, "count");
      g.write("max", a.band[k].max, "count");
    }
  }
  if (a.has_reference) {
    auto g = f.create_group("reference");
    g.set_attr("path", o.reference_path);
    g.set_attr("label", o.reference_label);
    g.write("cumulative_mass", a.reference_curve.mass, "kg");
    g.write("cumulative_n_ge", a.reference_curve.n_ge, "count");
    g.write("top_rank", a.reference_top.rank, "1");
    g.write("top_mass", a.reference_top.mass, "kg");
    g.set_attr("mott_mu", a.reference_mott.mu);
    g.set_attr("mott_mu_se", a.reference_mott.mu_se);
  }
  rec.write(f);
  f.close();  // checked: a write that failed in the flush is an output error
}

std::vector<std::string> data_names(const Analysis& a) {
  std::vector<std::string> n;
  for (int k = 0; k < n_populations; ++k)
    if (a.runs[0].pop[k].present) n.push_back(std::string("cumulative_") + population_key(k) + ".csv");
  for (int k = 0; k < n_populations; ++k)
    if (a.band_present[k]) n.push_back(std::string("ensemble_") + population_key(k) + ".csv");
  if (a.has_reference) n.push_back("reference.csv");
  for (const char* f : {"fragments_table.csv", "top_n.csv", "fits.csv", "pileup.csv", "spray.csv", "velocity_mass.csv", "mass_balance.csv"})
    n.push_back(f);
  if (a.has_reference) n.push_back("distances.csv");
  n.push_back("stats.h5");
  n.push_back("summary.txt");
  return n;
}

}  // namespace

std::vector<std::string> output_names(const Analysis& a, const StatsOptions& o) {
  auto n = data_names(a);
  if (!o.plot_formats.empty())
    for (const auto& p : plots(a)) {
      n.push_back(p.name + ".gp");
      for (const auto& f : o.plot_formats) n.push_back(p.name + "." + f);
    }
  return n;
}

void run_gnuplot(const std::string& dir, const std::string& script_path) {
  const char* env = std::getenv("GNUPLOT");
  const std::string prog = env && *env ? env : "gnuplot";
  const std::string log = script_path + ".log";
  const pid_t pid = ::fork();
  if (pid < 0) throw output_error("cannot start gnuplot: fork failed");
  if (pid == 0) {
    if (::chdir(dir.c_str()) != 0) ::_exit(126);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    ::execlp(prog.c_str(), prog.c_str(), script_path.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw output_error("cannot wait for gnuplot");
  }
  std::string messages;
  {
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    messages = ss.str();
    if (messages.size() > 2000) messages = "..." + messages.substr(messages.size() - 2000);
  }
  std::error_code ec;
  fs::remove(log, ec);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (code == 127)
      throw output_error("cannot run '" + prog +
                         "' (not found: install gnuplot, set GNUPLOT to its path, or set [stats] plot_formats = [])");
    throw output_error("gnuplot failed on '" + script_path + "' (exit " + std::to_string(code) + "): " + messages);
  }
}

void write_outputs(const std::string& dir, const Analysis& a, const StatsOptions& o, const RunRecord& rec, bool force,
                   const std::vector<std::string>& inputs) {
  // 1. The folder is written as a whole: every file into a temporary folder
  //    beside it, put in place of the old folder at the end (frag/output.h);
  //    anything that fails on the way, the plots included, leaves the old
  //    folder as it was.
  const std::vector<std::string> names = output_names(a, o);
  FolderOutput out(dir, force, names, inputs);
  const auto put = [&](const std::string& n, const std::string& text) {
    write_file(out.temp_path(n), text, (fs::path(dir) / n).string());
  };

  // 2. Data files.
  for (int k = 0; k < n_populations; ++k) {
    if (a.runs[0].pop[k].present) put(std::string("cumulative_") + population_key(k) + ".csv", csv_cumulative(a, k, o));
    if (a.band_present[k]) put(std::string("ensemble_") + population_key(k) + ".csv", csv_band(a.band[k], o));
  }
  if (a.has_reference) {
    put("reference.csv", csv_reference(a, o));
    put("distances.csv", csv_distances(a, o));
  }
  put("top_n.csv", csv_top(a, o));
  put("fragments_table.csv", csv_fragment_table(a, o));
  put("fits.csv", csv_fits(a, o));
  put("pileup.csv", csv_pileup(a, o));
  put("spray.csv", csv_spray(a));
  put("velocity_mass.csv", csv_velocity(a, o));
  put("mass_balance.csv", csv_balance(a));
  put("summary.txt", summary_text(a, o));
  write_h5(out.temp_path("stats.h5"), a, o, rec);

  // 3. Plots: gnuplot runs in the temporary folder, on its CSV files; the
  //    script it ran is the one kept.
  std::error_code ec;
  for (const auto& p : plots(a)) {
    if (o.plot_formats.empty()) break;
    std::map<std::string, std::string> finals;
    for (const auto& f : o.plot_formats) finals[f] = p.name + "." + f;
    const std::string script = out.temp_path(p.name + ".gp");
    put(p.name + ".gp", plot_script(p.name, a, o, finals));
    run_gnuplot(out.temp_dir(), fs::absolute(script).string());
    for (const auto& f : o.plot_formats) {
      const std::string t = out.temp_path(finals[f]);
      if (!fs::exists(t, ec) || fs::file_size(t, ec) == 0)
        throw output_error("gnuplot wrote no '" + finals[f] + "' for '" + dir + "'");
    }
  }
  // 4. The folder in place (its summary.txt says it is complete: make's target).
  out.commit();
}

}  // namespace frag::stats
