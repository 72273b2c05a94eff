// Shared options and the tool wrapper: see frag/cli.h.
#include "frag/cli.h"

#include "frag/buildinfo.h"

#include <omp.h>

#include <cerrno>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "frag/error.h"
#include "frag/h5.h"
#include "frag/progress.h"
#include "frag/scene.h"

namespace frag {

void add_common_options(CLI::App& app, CommonOptions& o, bool output_required, bool with_scene,
                        const std::string& output_help) {
  auto* out = app.add_option("-o,--output", o.output, output_help);
  if (output_required) out->required();
  if (with_scene)
    app.add_option("--scene", o.scene,
                   "scene file (TOML); default: the scene embedded in the input's run record");
  add_number_option(app, "--threads", o.threads, Range::closed(0, 4096), "OpenMP threads (0: OpenMP's default)");
  app.add_flag("--quiet", o.quiet, "no progress display or info messages on stderr");
  app.add_flag("--force", o.force, "overwrite an existing output");
}

CLI::Option* add_key_option(CLI::App& app, const std::string& name, double& value, const std::string& section,
                            const std::string& key, const std::string& help) {
  const KeySpec& ks = key_spec(section, key);
  return app.add_option_function<std::string>(
      name, [&value, &ks, name](const std::string& t) { value = option_number(t, ks, name); },
      help + " (" + ks.range.text() + ")");
}

CLI::Option* add_key_option(CLI::App& app, const std::string& name, long long& value, const std::string& section,
                            const std::string& key, const std::string& help) {
  const KeySpec& ks = key_spec(section, key);
  return app.add_option_function<std::string>(
      name, [&value, &ks, name](const std::string& t) { value = option_integer(t, ks, name); },
      help + " (" + ks.range.text() + ")");
}

CLI::Option* add_number_option(CLI::App& app, const std::string& name, double& value, const Range& range,
                               const std::string& help) {
  return app.add_option_function<std::string>(
      name, [&value, range, name](const std::string& t) { value = option_number(t, units::Dim::none, range, name); },
      help + " (" + range.text() + ")");
}

CLI::Option* add_number_option(CLI::App& app, const std::string& name, int& value, const Range& range,
                               const std::string& help) {
  Range r = range;
  if (!(r.min >= -2147483648.0)) r.min = -2147483648.0;
  if (!(r.max <= 2147483647.0)) r.max = 2147483647.0;
  return app.add_option_function<std::string>(
      name,
      [&value, r, name](const std::string& t) {
        double v = option_number(t, units::Dim::none, r, name);
        if (v != std::floor(v)) throw usage_error("option " + name + " '" + t + "': not an integer");
        value = static_cast<int>(v);
      },
      help + " (" + r.text() + ")");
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

double positional_number(const std::vector<std::string>& args, std::size_t i, double dflt, const char* what) {
  if (i >= args.size()) return dflt;
  double v = 0;
  std::size_t used = 0;
  try {
    v = std::stod(args[i], &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != args[i].size() || !std::isfinite(v) || !(v > 0))
    throw Error(ExitCode::usage, "argument " + std::to_string(i + 1) + " ('" + args[i] + "'): " + what +
                                     " must be a positive number");
  return v;
}

std::vector<std::string> positional_arguments(int argc, char** argv, const std::string& description,
                                              const std::vector<std::string>& names) {
  CLI::App app{description};
  std::vector<std::string> values(names.size());
  for (std::size_t i = 0; i < names.size(); ++i) app.add_option(names[i], values[i], names[i])->required();
  try {
    parse_command_line(app, argc, argv);
  } catch (const EarlyExit& e) {
    std::exit(e.code);
  }
  return values;
}

std::string version_line(const std::string& program) {
  return program + " " + buildinfo::version() + " (git " + buildinfo::git_hash() + ", " + buildinfo::compiler() + ")";
}

void parse_command_line(CLI::App& app, int argc, char** argv) {
  if (!app.get_version_ptr() && argc > 0)
    app.set_version_flag("--version", version_line(std::filesystem::path(argv[0]).filename().string()));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);  // prints the help, or the error with a hint
    throw EarlyExit{rc == 0 ? 0 : static_cast<int>(ExitCode::usage)};
  }
}

namespace {
// What a tool printed (its summary) must have reached stdout: a stdout that
// cannot be written (a full disk, /dev/full) is an output error.
int check_stdout(const char* program, int code) {
  errno = 0;
  std::cout.flush();
  const bool bad = !std::cout.good() | (std::fflush(stdout) != 0) | (std::ferror(stdout) != 0);
  if (!bad) return code;
  const int err = errno;
  std::cerr << program << ": error: cannot write the summary to standard output"
            << (err ? std::string(": ") + std::strerror(err) : std::string()) << '\n';
  return code == 0 ? static_cast<int>(ExitCode::output) : code;
}
}  // namespace

int run_tool(const char* program, const std::function<int()>& body) {
  // A file-size limit (ulimit -f) must end in a write error, not a kill.
  std::signal(SIGXFSZ, SIG_IGN);
  int code = 0;
  try {
    code = body();
  } catch (const EarlyExit& e) {
    code = e.code;
  } catch (const CLI::ParseError& e) {
    std::cerr << program << ": error: " << e.what() << "\n(run '" << program << " --help' for the options)\n";
    code = static_cast<int>(ExitCode::usage);
  } catch (const Error& e) {
    std::cerr << program << ": error: " << e.what() << '\n';
    code = static_cast<int>(e.code());
  } catch (const std::bad_alloc&) {
    std::cerr << program << ": error: out of memory\n";
    code = static_cast<int>(ExitCode::numerical);
  } catch (const std::exception& e) {
    std::cerr << program << ": internal error: " << e.what() << '\n';
    code = static_cast<int>(ExitCode::internal);
  }
  // Every HDF5 object closed, then the library, here and in this order (it has
  // no exit handler of its own); neither after a file's close failed.
  if (h5::close_everything()) H5close();
  return check_stdout(program, code);
}

}  // namespace frag
