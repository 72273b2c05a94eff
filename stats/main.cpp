// stats: cumulative fragment-mass distributions, fits, reference data, spray
// and plots from one or more fragments.h5 / debris.h5 (an ensemble when
// there are several); docs/physics.md, "stats"; docs/stats.md.
//
//   stats run/fragments.h5 [run2/debris.h5 ...] -o DIR [--scene scene.toml] [--force]
//
// Exit codes (frag/error.h): 0 ok, 2 usage, 3 bad input (a file that is not
// a fragments or debris file, a bad [stats] key, bad reference data),
// 5 output (DIR holds the files already, without --force; gnuplot failed).
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "frag/cli.h"
#include "frag/error.h"
#include "frag/progress.h"
#include "frag/record.h"
#include "frag/scene.h"
#include "stats/report.h"

int main(int argc, char** argv) {
  return frag::run_tool("stats", [&]() -> int {
    // 1. Options: the inputs and the common options (-o is the output folder).
    CLI::App app{"stats: distributions, fits and plots of fragments.h5 / debris.h5 files"};
    std::vector<std::string> inputs;
    app.add_option("inputs", inputs, "fragments or debris files (several: an ensemble)")->required();
    frag::CommonOptions common;
    frag::add_common_options(app, common, true, true, "output folder (created; CSV, HDF5, PNG, SVG, summary.txt)");
    frag::parse_command_line(app, argc, argv);
    auto rec = frag::RunRecord::start("stats", argc, argv);
    frag::apply_common_options(common, rec);

    // 2. Inputs exist; the scene (--scene, else the one embedded in the first input) and its [stats].
    for (const auto& in : inputs)
      if (!std::filesystem::is_regular_file(in)) throw frag::input_error("input '" + in + "': no such file");
    const frag::Scene scene = frag::scene_for_stage(common.scene, inputs[0]);
    const std::string scene_dir =
        common.scene.empty() ? std::string() : std::filesystem::path(common.scene).parent_path().string();
    const frag::stats::StatsOptions opt = frag::stats::stats_options(scene.section("stats"), scene_dir);
    rec.scene_text = scene.text();
    rec.scene_source = scene.source();
    for (std::size_t i = 0; i < inputs.size(); ++i) rec.add_option("input_" + std::to_string(i), inputs[i]);
    for (const auto& [k, v] : scene.section("stats").resolved()) rec.add_option(k, v);
    frag::info("stats: resolved options\n" + rec.options_text());

    // 3. Read every input (and the reference data) before anything is written;
    //    a fragments file with the debris file made from it is one run.
    std::vector<std::string> input_notes;
    const std::vector<frag::stats::RunInput> run_inputs = frag::stats::distinct_runs(inputs, &input_notes);
    std::vector<frag::stats::RunPieces> runs;
    for (const auto& in : run_inputs)
      runs.push_back(frag::stats::load_run(in.path, scene, opt.full_cylinder, in.made_from));
    for (const auto& in : inputs) rec.add_input(in);
    frag::stats::Population reference;
    if (!opt.reference_path.empty()) {
      reference = frag::stats::read_reference(opt.reference_path, opt.full_cylinder);
      rec.add_input(opt.reference_path);
    }

    // 4. Compute.
    frag::stats::Analysis a =
        frag::stats::analyse(std::move(runs), opt, opt.reference_path.empty() ? nullptr : &reference);
    a.notes.insert(a.notes.begin(), input_notes.begin(), input_notes.end());

    // 5. Write (every target checked first; each file renamed when complete).
    std::vector<std::string> all_inputs = inputs;
    if (!opt.reference_path.empty()) all_inputs.push_back(opt.reference_path);
    frag::stats::write_outputs(common.output, a, opt, rec, common.force, all_inputs);

    // 6. Summary on stdout.
    std::fputs(frag::stats::summary_text(a, opt).c_str(), stdout);
    std::printf("stats: wrote %s\n", common.output.c_str());
    return 0;
  });
}
