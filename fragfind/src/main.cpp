// fragfind run.h5 -o fragments.h5: the fragments of a run at one or more
// output times (docs/formats.md, "Fragments").
#include "frag/cli.h"
#include "frag/error.h"
#include "fragfind/driver.h"

int main(int argc, char** argv) {
  return frag::run_tool("fragfind", [&] {
    // 1. Options, each declared once.
    CLI::App app{"fragfind: fragments as connected components of the remaining elements of a run"};
    frag::CommonOptions common;
    frag::fragfind::Options o;
    double threshold = 0;
    app.add_option("run", o.input,
                   "run file (run.h5, written by solver), or an Exodus II results file (.exo, .e, .ex2, .exoII)")
        ->required();
    frag::add_common_options(app, common, false, true, "output file (fragments.h5; required unless --export-exodus)");
    app.add_option("--time", o.times,
                   "output time to process, e.g. \"20 us\" (repeat for several; default: the last snapshot)")
        ->allow_extra_args(false);
    app.add_option("--connectivity", o.connectivity,
                   "what two elements of one fragment share: face, edge or node (default: scene, else face)")
        ->check(CLI::IsMember({"face", "edge", "node"}));
    auto* thr = frag::add_key_option(app, "--damage-threshold", threshold, "fragfind", "damage_threshold",
                                     "an element with damage >= X counts as broken (needs the damage field; default: "
                                     "scene, else 1 and converted elements only)");
    double crack_open = 1.0;
    auto* copen = frag::add_key_option(app, "--crack-open", crack_open, "fragfind", "crack_open",
                                       "faces mode: a broken face holds its elements together until every node pair "
                                       "of it has opened to d_max/delta_c >= X (default: scene, else 1)");
    app.add_option("--lump-below", o.lump_below,
                   "lump fragments lighter than this mass (e.g. \"1 grain\") into one class");
    app.add_option("--obb", o.obb, "CGAL optimal oriented box: none, all or above:N (at least N elements)");
    app.add_option("--csv", o.csv, "also write the fragment table as CSV to this file");
    app.add_option("--parts", o.parts, "debris selection: a part name (repeat for several; default: the parts flagged debris)")
        ->allow_extra_args(false);
    app.add_option("--materials", o.materials, "debris selection: a material name (repeat for several)")
        ->allow_extra_args(false);
    app.add_flag("--no-hulls", o.no_hulls, "skip the convex hulls (volume, area, presented area are NaN)");
    // Exodus II input: the time step and the variables (docs/formats.md, "Exodus II").
    app.add_option("--step", o.steps, "Exodus II input: time step to process, from 1 (repeat for several; default: the last)")
        ->allow_extra_args(false)
        ->check(CLI::Range(1LL, static_cast<long long>(1) << 40));
    auto& n = o.exodus;
    auto* od = app.add_option("--exodus-damage", n.damage,
                              "Exodus II input: element failure variable, broken when >= --damage-threshold (default DAMAGE)");
    auto* os = app.add_option("--exodus-status", n.status,
                              "Exodus II input: element variable, nonzero = element removed, broken (default STATUS)");
    auto* om = app.add_option("--exodus-mass", n.mass, "Exodus II input: element mass variable (default MASS)");
    auto* orho = app.add_option("--exodus-density", n.density,
                                "Exodus II input: element density variable, mass = density x volume at the first "
                                "step when there is no mass variable (default DENSITY)");
    std::vector<std::string> vel, disp;
    auto* ov = app.add_option("--exodus-velocity", vel, "Exodus II input: nodal velocity variables X,Y[,Z] (default VELX,VELY,VELZ)")
                   ->delimiter(',')
                   ->expected(2, 3);
    auto* ou = app.add_option("--exodus-displacement", disp,
                              "Exodus II input: nodal displacement variables X,Y[,Z], added to the coordinates "
                              "(default DISPX,DISPY,DISPZ when present)")
                   ->delimiter(',')
                   ->expected(2, 3);
    app.add_option("--export-exodus", o.export_exodus,
                   "instead of finding fragments: write the run's snapshot (--time, default the last) to this "
                   "Exodus II file");
    frag::parse_command_line(app, argc, argv);
    if (common.output.empty() && o.export_exodus.empty())
      throw frag::usage_error("--output is required (or --export-exodus FILE)");
    if (!common.output.empty() && !o.export_exodus.empty())
      throw frag::usage_error("--output and --export-exodus: give one of them");
    n.damage_given = od->count() > 0;
    n.status_given = os->count() > 0;
    n.mass_given = om->count() > 0;
    n.density_given = orho->count() > 0;
    n.velocity_given = ov->count() > 0;
    n.displacement_given = ou->count() > 0;
    for (std::size_t i = 0; i < vel.size(); ++i) n.velocity[i] = vel[i];
    for (std::size_t i = 0; i < disp.size(); ++i) n.displacement[i] = disp[i];

    // 2. Record, then run.
    auto rec = frag::RunRecord::start("fragfind", argc, argv);
    frag::apply_common_options(common, rec);
    o.output = common.output;
    o.scene = common.scene;
    o.force = common.force;
    if (*thr) o.damage_threshold = threshold;
    if (*copen) o.crack_open = crack_open;
    return frag::fragfind::run_fragfind(o, rec);
  });
}
