#pragma once
// A Prometheus text exposition (format 0.0.4), parsed and checked the way a
// scraper reads it: every line a HELP, a TYPE or a sample; one HELP and one
// TYPE per family, before its samples, which come together; label syntax.

#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "splitloop/core/error.hpp"

namespace splitloop::test {

/// A Prometheus text exposition, parsed and checked against the format.
struct Exposition {
  std::map<std::string, double> samples;     // "name{labels}" -> value
  std::map<std::string, std::string> types;  // family -> type
  std::vector<std::string> errors;

  explicit Exposition(const std::string& text) {
    static const std::regex sample(
        R"(^([a-zA-Z_:][a-zA-Z0-9_:]*)(\{([a-zA-Z_][a-zA-Z0-9_]*="[^"\\]*")(,[a-zA-Z_][a-zA-Z0-9_]*="[^"\\]*")*\})? ([-+]?[0-9.eE+-]+|\+Inf|NaN)$)");
    static const std::regex help(R"(^# HELP ([a-zA-Z_:][a-zA-Z0-9_:]*) .+$)");
    static const std::regex type(
        R"(^# TYPE ([a-zA-Z_:][a-zA-Z0-9_:]*) (counter|gauge|histogram)$)");
    std::istringstream in(text);
    std::string line, family;
    std::set<std::string> helped, closed;
    std::smatch m;
    while (std::getline(in, line)) {
      if (std::regex_match(line, m, help)) {
        if (!helped.insert(m[1]).second) errors.push_back("HELP twice: " + line);
      } else if (std::regex_match(line, m, type)) {
        if (!helped.count(m[1])) errors.push_back("TYPE before HELP: " + line);
        if (types.count(m[1])) errors.push_back("TYPE twice: " + line);
        if (!family.empty()) closed.insert(family);
        family = m[1];
        types[family] = m[2];
      } else if (std::regex_match(line, m, sample)) {
        std::string name = m[1];
        for (const char* suffix : {"_bucket", "_sum", "_count"})
          if (types[family] == "histogram" && name == family + suffix) name = family;
        if (name != family) errors.push_back("sample outside its family: " + line);
        if (closed.count(name)) errors.push_back("family split: " + line);
        const std::string key = line.substr(0, line.rfind(' '));
        if (samples.count(key)) errors.push_back("sample twice: " + line);
        samples[key] = std::stod(line.substr(line.rfind(' ') + 1));
      } else {
        errors.push_back("not exposition format: " + line);
      }
    }
  }
  double at(const std::string& key) const {
    const auto it = samples.find(key);
    if (it == samples.end()) throw Error("no sample " + key);
    return it->second;
  }
};

}  // namespace splitloop::test
