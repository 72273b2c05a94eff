// The whole computation over the runs, and the one-screen summary (see report.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "stats/report.h"

namespace frag::stats {

const char* population_key(int k) {
  static const char* keys[n_populations] = {"fragments", "with_particles", "subgrid"};
  return keys[k];
}
const char* population_title(int k) {
  static const char* titles[n_populations] = {"fragments", "fragments + particles", "after sub-grid"};
  return titles[k];
}

double StatsOptions::fit_lower_mass(double m_e) const {
  return fit_lower == "above_pile_up" && m_e > 0 ? std::max(lower_mass, pile_up_factor * m_e) : lower_mass;
}

namespace {
PopulationResult analyse_population(const Population& p, const StatsOptions& o, double m_e, const Population* ref) {
  PopulationResult r;
  r.present = true;
  r.curve = cumulative(p);
  r.top = top_n(p, o.top_n);
  r.power_law_csn = fit_power_law_csn(p, o.lower_mass, o.fit_min_count);
  if (o.fit_lower == "ks") {
    r.mott = fit_mott_ks(p, o.lower_mass, o.fit_min_count);
    r.power_law = r.power_law_csn;
    r.fit_lower = r.mott.lower;
  } else {
    r.fit_lower = o.fit_lower_mass(m_e);
    r.mott = fit_mott(p, r.fit_lower);
    r.power_law = fit_power_law(p, r.fit_lower);
  }
  // Seeded by the fit's own numbers: the same inputs give the same p-values.
  r.mott_gof = mott_goodness_of_fit(p, r.mott, o.fit_bootstrap, 2013);
  r.power_law_gof = power_law_goodness_of_fit(p, r.power_law, o.fit_bootstrap, 2013);
  if (m_e > 0) r.pileup = pile_up(p, m_e, o.fit_min_count);
  if (p.velocity.size() == 3 * p.size()) {
    r.spray = spray_zones(polar_angles_deg(p.velocity), p, o.zone_width_deg);
    r.velocity = velocity_by_mass(p, speeds(p.velocity), o.bins_per_decade);
  }
  if (ref) {
    r.ks = ks_distance(p, *ref, o.lower_mass);
    r.top_ratio = top_log_ratio(p, *ref, o.top_n);
  }
  return r;
}
}  // namespace

Analysis analyse(std::vector<RunPieces> runs, const StatsOptions& o, const Population* reference) {
  Analysis a;
  a.ensemble = runs.size() > 1;
  if (reference) {
    a.has_reference = true;
    a.reference = *reference;
    a.reference_curve = cumulative(a.reference);
    a.reference_top = top_n(a.reference, o.top_n);
    a.reference_mott = fit_mott(a.reference, o.lower_mass);
  }
  for (auto& pieces : runs) {
    RunResult r;
    r.path = pieces.path;
    r.element_mass = o.element_mass ? *o.element_mass : pieces.element_mass;
    const Population with = pieces.with_particles();
    const Population* pops[n_populations] = {&pieces.fragments, &with, pieces.has_subgrid ? &pieces.subgrid : nullptr};
    for (int k = 0; k < n_populations; ++k)
      if (pops[k]) {
        r.pop[k] = analyse_population(*pops[k], o, r.element_mass, reference);
        r.population[k] = *pops[k];
      }
    r.balance = mass_balance(pieces.initial_mass, pieces.fragments, pieces.particles, o.lower_mass, pieces.lumped_mass);
    if (pieces.lump_limit > o.lower_mass)
      a.notes.push_back(pieces.path + ": fragments below " + std::to_string(pieces.lump_limit / units::grain) +
                        " grain were lumped by fragfind: N(>m) is complete only above that mass");
    r.pieces = std::move(pieces);
    a.runs.push_back(std::move(r));
  }
  if (a.ensemble) {
    for (int k = 0; k < n_populations; ++k) {
      std::vector<Population> members;
      double lo = INFINITY, hi = 0;
      for (const auto& r : a.runs) {
        if (!r.pop[k].present) continue;
        const Population& q = r.population[k];
        for (double m : q.mass)
          if (m > 0) lo = std::min(lo, m), hi = std::max(hi, m);
        members.push_back(q);
      }
      if (members.size() < 2 || !(hi > lo)) continue;
      const auto grid = log_grid(lo, hi, o.grid_points);
      a.band[k] = ensemble_band(members, grid);
      a.band_present[k] = true;
    }
  }
  // Notes: how the full-cylinder figures were made, the element mass, the domain.
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    const auto& r = a.runs[i];
    if (i == 3) {  // one screen: the rest are in stats.h5
      a.notes.push_back("(notes of " + std::to_string(a.runs.size() - 3) + " more runs: see stats.h5 /runs)");
      break;
    }
    const std::string pre = a.runs.size() > 1 ? r.path + ": " : "";
    a.notes.push_back(pre + r.pieces.mirror.how());
    if (!r.pieces.domain_note.empty()) a.notes.push_back(pre + r.pieces.domain_note);
    if (!r.pieces.subgrid_note.empty()) a.notes.push_back(pre + r.pieces.subgrid_note);
    a.notes.push_back(pre + "element mass " + std::to_string(r.element_mass / units::grain) + " grain (" +
                      (o.element_mass ? std::string("[stats] element_mass") : r.pieces.element_mass_source) + ")");
    if (r.balance.initial <= 0) a.notes.push_back(pre + "initial mass unknown: the input does not record it");
  }
  return a;
}

std::string summary_text(const Analysis& a, const StatsOptions& o) {
  std::ostringstream s;
  const double sc = o.mass_scale();
  const std::string u = o.mass_unit;
  char b[512];
  s << "stats: " << a.runs.size() << (a.runs.size() == 1 ? " run" : " runs (ensemble)") << ", masses in " << u
    << ", fits above " << (o.fit_lower == "above_pile_up"
                               ? "the larger of " + std::to_string(o.lower_mass * sc) + " " + u + " and " +
                                     std::to_string(o.pile_up_factor) + " element masses"
                               : o.fit_lower == "ks" ? std::string("a bound chosen by KS for each fit")
                                                     : std::to_string(o.lower_mass * sc) + " " + u)
    << " (KS p-values: " << (o.fit_bootstrap > 0 ? std::to_string(o.fit_bootstrap) + "-sample parametric bootstrap" : std::string("asymptotic")) << ")\n";
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    const auto& r = a.runs[i];
    s << "run " << i << ": " << r.path << "\n";
    for (int k = 0; k < n_populations; ++k) {
      const auto& p = r.pop[k];
      if (!p.present) continue;
      const double n = p.curve.n_ge.empty() ? 0 : p.curve.n_ge.back();
      const double heaviest = p.curve.mass.empty() ? 0 : p.curve.mass.front();
      std::snprintf(b, sizeof b, "  %-22s N %-9.6g heaviest %-9.4g %s", population_title(k), n, heaviest * sc,
                    u.c_str());
      s << b;
      if (p.mott.ok)
        std::snprintf(b, sizeof b, "  Mott mu %.4g +- %.2g %s (above %.3g %s, KS p %.2g)", p.mott.mu * sc,
                      p.mott.mu_se * sc, u.c_str(), p.mott.lower * sc, u.c_str(), p.mott_gof.p_value);
      else
        std::snprintf(b, sizeof b, "  Mott: %s", p.mott.note.c_str());
      s << b;
      if (p.power_law.ok) {
        std::snprintf(b, sizeof b, "  b %.3g +- %.2g (above %.3g %s, KS p %.2g)", p.power_law.b, p.power_law.b_se,
                      p.power_law.lower * sc, u.c_str(), p.power_law_gof.p_value);
        s << b;
      }
      if (p.pileup.ok) {
        std::snprintf(b, sizeof b, "  pile-up %.3g", p.pileup.ratio);
        s << b;
      }
      s << "\n";
      if (a.has_reference && p.ks.ok) {
        std::snprintf(b, sizeof b, "  %-22s KS D %.3g (p %.2g) vs %s; top-%d mass ratio %.3g\n", "", p.ks.d,
                      p.ks.p_value, o.reference_label.c_str(), p.top_ratio.ranks, std::exp(p.top_ratio.mean_ln_ratio));
        s << b;
      }
    }
    const auto& m = r.balance;
    if (m.initial > 0)
      std::snprintf(b, sizeof b, "  mass recovered %.5g kg of %.5g kg initial (%.2f%%), %.2f%% in pieces >= %.3g %s\n",
                    m.recovered, m.initial, 100 * m.ratio, 100 * m.ratio_above_lower, o.lower_mass * sc, u.c_str());
    else
      std::snprintf(b, sizeof b, "  mass recovered %.5g kg (initial unknown)\n", m.recovered);
    s << b;
  }
  if (a.has_reference) {
    std::snprintf(b, sizeof b, "reference %s: N %.6g", o.reference_label.c_str(), a.reference.total_weight());
    s << b;
    if (a.reference_mott.ok) {
      std::snprintf(b, sizeof b, ", Mott mu %.4g +- %.2g %s", a.reference_mott.mu * sc, a.reference_mott.mu_se * sc,
                    u.c_str());
      s << b;
    }
    s << "\n";
  }
  for (const auto& n : a.notes) s << "note: " << n << "\n";
  return s.str();
}

}  // namespace frag::stats
