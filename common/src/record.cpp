// The run record: see frag/record.h.
#include "frag/record.h"

#include <omp.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>

#include "frag/buildinfo.h"
#include "frag/error.h"

namespace frag {
namespace {

// SHA-256 (FIPS 180-4), for the input checksums of the run record.
class Sha256 {
 public:
  Sha256() { reset(); }
  void update(const unsigned char* p, std::size_t n) {
    while (n > 0) {
      std::size_t take = std::min(n, 64 - fill_);
      std::copy(p, p + take, buf_.begin() + static_cast<long>(fill_));
      fill_ += take;
      p += take;
      n -= take;
      bits_ += 8ull * take;
      if (fill_ == 64) {
        block(buf_.data());
        fill_ = 0;
      }
    }
  }
  std::string hex() {
    std::uint64_t bits = bits_;
    unsigned char pad = 0x80;
    update(&pad, 1);
    unsigned char zero = 0;
    while (fill_ != 56) update(&zero, 1);
    unsigned char len[8];
    for (int i = 0; i < 8; ++i) len[i] = static_cast<unsigned char>(bits >> (56 - 8 * i));
    update(len, 8);
    char out[65];
    for (int i = 0; i < 8; ++i) std::snprintf(out + 8 * i, 9, "%08x", h_[i]);
    return std::string(out, 64);
  }

 private:
  static std::uint32_t rotr(std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }
  void reset() {
    h_ = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
    fill_ = 0;
    bits_ = 0;
  }
  void block(const unsigned char* p) {
    static const std::uint32_t k[64] = {
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
        0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
        0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
        0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
        0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
        0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
        0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
        0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};
    std::uint32_t w[64];
    for (int i = 0; i < 16; ++i)
      w[i] = (std::uint32_t(p[4 * i]) << 24) | (std::uint32_t(p[4 * i + 1]) << 16) |
             (std::uint32_t(p[4 * i + 2]) << 8) | std::uint32_t(p[4 * i + 3]);
    for (int i = 16; i < 64; ++i) {
      std::uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
      std::uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
      w[i] = w[i - 16] + s0 + w[i - 7] + s1;
    }
    std::uint32_t a = h_[0], b = h_[1], c = h_[2], d = h_[3], e = h_[4], f = h_[5], g = h_[6], h = h_[7];
    for (int i = 0; i < 64; ++i) {
      std::uint32_t S1 = rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25);
      std::uint32_t ch = (e & f) ^ (~e & g);
      std::uint32_t t1 = h + S1 + ch + k[i] + w[i];
      std::uint32_t S0 = rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22);
      std::uint32_t mj = (a & b) ^ (a & c) ^ (b & c);
      std::uint32_t t2 = S0 + mj;
      h = g; g = f; f = e; e = d + t1; d = c; c = b; b = a; a = t1 + t2;
    }
    h_[0] += a; h_[1] += b; h_[2] += c; h_[3] += d; h_[4] += e; h_[5] += f; h_[6] += g; h_[7] += h;
  }
  std::array<std::uint32_t, 8> h_;
  std::array<unsigned char, 64> buf_{};
  std::size_t fill_ = 0;
  std::uint64_t bits_ = 0;
};

std::string utc_now() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

// Copies every attribute and subgroup of `src` into `dst` (for /provenance/history).
void copy_group(const h5::Group& src, const h5::Group& dst) {
  H5Ocopy(src.id(), ".", dst.id(), "record", H5P_DEFAULT, H5P_DEFAULT);
}

}  // namespace

std::string sha256_hex(const void* data, std::size_t n) {
  Sha256 s;
  s.update(static_cast<const unsigned char*>(data), n);
  return s.hex();
}

std::string sha256_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw input_error("file '" + path + "': cannot read (for its checksum)");
  Sha256 s;
  std::vector<char> buf(1 << 20);
  while (f) {
    f.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    s.update(reinterpret_cast<const unsigned char*>(buf.data()), static_cast<std::size_t>(f.gcount()));
  }
  return s.hex();
}

RunRecord RunRecord::start(const std::string& program, int argc, char** argv) {
  RunRecord r;
  r.program = program;
  std::ostringstream cl;
  for (int i = 0; i < argc; ++i) cl << (i ? " " : "") << argv[i];
  r.command_line = cl.str();
  r.threads = omp_get_max_threads();
  return r;
}

void RunRecord::add_input(const std::string& path) {
  Input in;
  in.path = path;
  in.sha256 = sha256_file(path);
  try {
    auto f = h5::File::open_read(path);
    in.schema = f.has_attr("schema") ? f.attr_string("schema") : "";
  } catch (const Error&) {
    in.schema = "";  // not HDF5 (a scene file, a CSV)
  }
  inputs.push_back(in);
}

void RunRecord::add_option(const std::string& key, double value) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", value);
  options.emplace_back(key, buf);
}

std::string RunRecord::options_text() const {
  std::ostringstream s;
  for (auto& [k, v] : options) s << k << " = " << v << '\n';
  return s.str();
}

void RunRecord::write(const h5::Group& root) const {
  auto p = root.create_group("provenance");
  p.set_attr("program", program);
  p.set_attr("version", buildinfo::version());
  p.set_attr("git_hash", buildinfo::git_hash());
  p.set_attr("compiler", buildinfo::compiler());
  p.set_attr("flags", buildinfo::flags());
  p.set_attr("date", utc_now());
  p.set_attr("command_line", command_line);
  p.set_attr("options", options_text());
  p.set_attr("scene_text", scene_text);
  p.set_attr("scene_source", scene_source);
  p.set_attr("seed", seed);
  p.set_attr("threads", static_cast<long long>(threads));
  auto ins = p.create_group("inputs");
  auto hist = p.create_group("history");
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    auto g = ins.create_group(std::to_string(i));
    g.set_attr("path", inputs[i].path);
    g.set_attr("sha256", inputs[i].sha256);
    g.set_attr("schema", inputs[i].schema);
    if (inputs[i].schema.empty()) continue;
    auto f = h5::File::open_read(inputs[i].path);
    if (!f.has("provenance")) continue;
    auto src = f.open_group("provenance");
    auto dst = hist.create_group(std::to_string(i));
    copy_group(src, dst);
  }
}

std::string recorded_scene_text(const h5::Group& root) {
  if (!root.has("provenance"))
    throw input_error("file '" + root.file_name() + "': no /provenance group, so no embedded scene; give --scene");
  auto p = root.open_group("provenance");
  if (!p.has_attr("scene_text") || p.attr_string("scene_text").empty())
    throw input_error("file '" + root.file_name() + "': /provenance has no scene_text; give --scene");
  return p.attr_string("scene_text");
}

}  // namespace frag
