// Shared options and the tool wrapper: see frag/cli.h.
#include "frag/cli.h"

#include <omp.h>

#include <iostream>

#include "frag/error.h"
#include "frag/progress.h"

namespace frag {

void add_common_options(CLI::App& app, CommonOptions& o, bool output_required, bool with_scene,
                        const std::string& output_help) {
  auto* out = app.add_option("-o,--output", o.output, output_help);
  if (output_required) out->required();
  if (with_scene)
    app.add_option("--scene", o.scene,
                   "scene file (TOML); default: the scene embedded in the input's run record");
  app.add_option("--threads", o.threads, "OpenMP threads (0: OpenMP's default)")->check(CLI::NonNegativeNumber);
  app.add_flag("--quiet", o.quiet, "no progress display or info messages on stderr");
  app.add_flag("--force", o.force, "overwrite an existing output");
}

void apply_common_options(const CommonOptions& o, RunRecord& rec) {
  if (o.threads > 0) omp_set_num_threads(o.threads);
  set_quiet(o.quiet);
  rec.threads = omp_get_max_threads();
  rec.add_option("output", o.output);
  rec.add_option("threads", std::to_string(rec.threads));
  rec.add_option("force", o.force ? "true" : "false");
}

namespace {
struct EarlyExit {
  int code;
};
}  // namespace

void parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);  // prints the help, or the error with a hint
    throw EarlyExit{rc == 0 ? 0 : static_cast<int>(ExitCode::usage)};
  }
}

int run_tool(const char* program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const EarlyExit& e) {
    return e.code;
  } catch (const CLI::ParseError& e) {
    std::cerr << program << ": error: " << e.what() << "\n(run '" << program << " --help' for the options)\n";
    return static_cast<int>(ExitCode::usage);
  } catch (const Error& e) {
    std::cerr << program << ": error: " << e.what() << '\n';
    return static_cast<int>(e.code());
  } catch (const std::bad_alloc&) {
    std::cerr << program << ": error: out of memory\n";
    return static_cast<int>(ExitCode::numerical);
  } catch (const std::exception& e) {
    std::cerr << program << ": internal error: " << e.what() << '\n';
    return static_cast<int>(ExitCode::internal);
  }
}

}  // namespace frag
