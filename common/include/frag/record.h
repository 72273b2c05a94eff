#pragma once
// The run record: how an output was made. Written into every output file as
// the group /provenance (attributes), and read back so that a later stage can
// recover the scene an input was made from.
//
// Attributes of /provenance:
//   program, version, git_hash, compiler, flags   (strings)
//   date                                          (ISO 8601 UTC)
//   command_line                                  (string)
//   options                                       (string: resolved options, one "key = value" a line)
//   scene_text                                    (string: the whole scene TOML the run was made from)
//   scene_source                                  (string: the scene file's path, or "embedded:<input>")
//   seed                                          (integer; -1 when the program draws no random numbers)
//   threads                                       (integer)
// Group /provenance/inputs: one subgroup per input, 0, 1, ..., with attributes
//   path, sha256, schema.
// Group /provenance/history: the provenance groups of the inputs, copied, so a
//   file says how its whole chain was made (history/0 is input 0's record).
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "frag/h5.h"

namespace frag {

std::string sha256_file(const std::string& path);     // hex digest; bad_input error if unreadable
std::string sha256_hex(const void* data, std::size_t n);

struct RunRecord {
  std::string program;
  std::string command_line;
  std::vector<std::pair<std::string, std::string>> options;  // resolved, in declaration order
  std::string scene_text;
  std::string scene_source;
  long long seed = -1;
  int threads = 1;
  struct Input {
    std::string path;
    std::string sha256;
    std::string schema;
  };
  std::vector<Input> inputs;

  // Fills program, version facts and command line.
  static RunRecord start(const std::string& program, int argc, char** argv);
  void add_option(const std::string& key, const std::string& value) { options.emplace_back(key, value); }
  void add_option(const std::string& key, const char* value) { options.emplace_back(key, value); }
  template <class T>
    requires std::is_integral_v<T>
  void add_option(const std::string& key, T value) { options.emplace_back(key, std::to_string(value)); }
  // Floating-point values keep all their digits (%.17g).
  void add_option(const std::string& key, double value);
  // Records the input's path, checksum and schema (read from the file).
  void add_input(const std::string& path);
  // Writes /provenance into `root` (and copies the inputs' records into /provenance/history).
  void write(const h5::Group& root) const;
  // The resolved options as printed on stderr at start-up ("key = value" lines).
  std::string options_text() const;
};

// The scene text and source recorded in a file's /provenance (bad_input if absent).
std::string recorded_scene_text(const h5::Group& root);

}  // namespace frag
