#pragma once
// Helpers of the common library's tests: a scratch folder per test program
// and process, and the message of the frag::Error a call throws.
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>

#include "frag/error.h"

namespace common_test {

// <temp>/frag_test_<name>_<pid>, created.
inline std::string tmpdir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("frag_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

// What f throws as a frag::Error, or "" when it throws nothing.
inline std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const frag::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace common_test
