#pragma once
// A small CSV table for the tests' data files: '#' comments, one header line,
// numeric columns looked up by name.
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

struct CsvTable {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  const std::vector<double> col(const std::string& name) const {
    for (std::size_t c = 0; c < names.size(); ++c)
      if (names[c] == name) {
        std::vector<double> v;
        for (const auto& r : rows) v.push_back(r.at(c));
        return v;
      }
    throw std::runtime_error("no column " + name);
  }
  static CsvTable load(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read " + path);
    CsvTable t;
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::stringstream ss(line);
      std::string cell;
      std::vector<std::string> cells;
      while (std::getline(ss, cell, ',')) cells.push_back(cell);
      if (t.names.empty()) {
        t.names = cells;
        continue;
      }
      std::vector<double> r;
      for (const auto& c : cells) r.push_back(std::stod(c));
      t.rows.push_back(r);
    }
    return t;
  }
};

inline std::string data_path(const std::string& name) { return std::string(STATS_TEST_DATA) + "/" + name; }
