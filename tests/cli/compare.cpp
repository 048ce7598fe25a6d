// hs-compare: compares an hs-tool output with an expected file, numbers within a tolerance.
//
//   hs-compare EXPECTED ACTUAL [--rel R] [--abs A]
//   hs-compare EXPECTED ACTUAL --regen     rewrite EXPECTED's values from ACTUAL, keeping its keys
//
// JSON (expected file ends in .json): the expected document is a *subset* of the actual one:
// every key of an expected object must exist in the actual object, arrays must have the same
// length, numbers agree within |a - e| <= A + R*|e|, strings/booleans exactly. An expected file
// therefore holds only the values that have an independent reference (closed form, paper number,
// hand calculation), named in a "_reference" key, which is skipped.
// CSV (anything else): same number of rows and columns; a cell "*" in the expected file matches
// anything; numeric cells within tolerance, other cells exactly.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

double g_rel = 1e-6, g_abs = 1e-9;
int g_fail = 0;

void report(const std::string& where, const std::string& what) {
  if (++g_fail <= 20) std::cerr << "mismatch at " << where << ": " << what << "\n";
}

bool numbersClose(double e, double a) { return std::abs(a - e) <= g_abs + g_rel * std::abs(e); }

void compareJson(const nlohmann::json& e, const nlohmann::json& a, const std::string& path) {
  if (e.is_object()) {
    if (!a.is_object()) return report(path, "expected an object");
    for (auto it = e.begin(); it != e.end(); ++it) {
      if (it.key() == "_reference") continue;
      if (!a.contains(it.key())) {
        report(path + "/" + it.key(), "missing in actual output");
        continue;
      }
      compareJson(it.value(), a[it.key()], path + "/" + it.key());
    }
  } else if (e.is_array()) {
    if (!a.is_array() || a.size() != e.size()) return report(path, "expected an array of " + std::to_string(e.size()));
    for (size_t i = 0; i < e.size(); ++i) compareJson(e[i], a[i], path + "/" + std::to_string(i));
  } else if (e.is_number()) {
    if (!a.is_number()) return report(path, "expected a number, got " + a.dump());
    double ev = e.get<double>(), av = a.get<double>();
    if (!numbersClose(ev, av)) report(path, "expected " + e.dump() + ", got " + a.dump());
  } else if (e != a) {
    report(path, "expected " + e.dump() + ", got " + a.dump());
  }
}

std::vector<std::vector<std::string>> readCsv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) {
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::string cell;
    bool q = false;
    for (char c : line) {
      if (c == '"')
        q = !q;
      else if (c == ',' && !q) {
        cells.push_back(cell);
        cell.clear();
      } else
        cell += c;
    }
    cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

bool parseNumber(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end && *end == '\0';
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    std::cerr << "hs-compare: cannot read " << path << "\n";
    std::exit(2);
  }
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Fills the values of the expected structure from the actual document (keys and "_reference" kept).
nlohmann::ordered_json regenerate(const nlohmann::ordered_json& e, const nlohmann::json& a) {
  if (e.is_object() && a.is_object()) {
    nlohmann::ordered_json out = nlohmann::ordered_json::object();
    for (auto it = e.begin(); it != e.end(); ++it)
      out[it.key()] = (it.key() == "_reference" || !a.contains(it.key())) ? it.value() : regenerate(it.value(), a[it.key()]);
    return out;
  }
  if (e.is_array() && a.is_array() && e.size() == a.size()) {
    nlohmann::ordered_json out = nlohmann::ordered_json::array();
    for (size_t i = 0; i < e.size(); ++i) out.push_back(regenerate(e[i], a[i]));
    return out;
  }
  return nlohmann::ordered_json(a);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: hs-compare EXPECTED ACTUAL [--rel R] [--abs A]\n";
    return 2;
  }
  std::string expected = argv[1], actual = argv[2];
  if (argc == 4 && std::string(argv[3]) == "--regen") {
    std::string et = slurp(expected), at = slurp(actual);
    std::ofstream out;
    if (expected.size() > 5 && expected.substr(expected.size() - 5) == ".json") {
      auto e = nlohmann::ordered_json::parse(et);
      auto a = nlohmann::json::parse(at);
      std::string text = regenerate(e, a).dump(2) + "\n";
      out.open(expected);
      out << text;
    } else {
      auto er = readCsv(et), ar = readCsv(at);
      std::string text;
      for (size_t r = 0; r < ar.size(); ++r) {
        for (size_t c = 0; c < ar[r].size(); ++c) {
          bool keep = r < er.size() && c < er[r].size() && er[r][c] == "*";
          text += (c ? "," : "") + (keep ? std::string("*") : ar[r][c]);
        }
        text += "\n";
      }
      out.open(expected);
      out << text;
    }
    return out ? 0 : 2;
  }
  for (int i = 3; i + 1 < argc; i += 2) {
    std::string k = argv[i];
    if (k == "--rel")
      g_rel = std::atof(argv[i + 1]);
    else if (k == "--abs")
      g_abs = std::atof(argv[i + 1]);
    else {
      std::cerr << "hs-compare: unknown option " << k << "\n";
      return 2;
    }
  }
  std::string et = slurp(expected), at = slurp(actual);
  bool json = expected.size() > 5 && expected.substr(expected.size() - 5) == ".json";
  if (json) {
    nlohmann::json e, a;
    try {
      e = nlohmann::json::parse(et);
    } catch (const std::exception& x) {
      std::cerr << "bad expected JSON: " << x.what() << "\n";
      return 2;
    }
    try {
      a = nlohmann::json::parse(at);
    } catch (const std::exception& x) {
      std::cerr << "actual output is not JSON: " << x.what() << "\n";
      return 1;
    }
    compareJson(e, a, "");
  } else {
    auto er = readCsv(et), ar = readCsv(at);
    if (er.size() != ar.size()) report("rows", "expected " + std::to_string(er.size()) + " rows, got " + std::to_string(ar.size()));
    for (size_t r = 0; r < er.size() && r < ar.size(); ++r) {
      if (er[r].size() != ar[r].size()) {
        report("row " + std::to_string(r + 1), "column count differs");
        continue;
      }
      for (size_t c = 0; c < er[r].size(); ++c) {
        const std::string &ec = er[r][c], &ac = ar[r][c];
        if (ec == "*") continue;
        double ev, av;
        std::string where = "row " + std::to_string(r + 1) + " col " + std::to_string(c + 1);
        if (parseNumber(ec, ev) && parseNumber(ac, av)) {
          if (!numbersClose(ev, av)) report(where, "expected " + ec + ", got " + ac);
        } else if (ec != ac) {
          report(where, "expected '" + ec + "', got '" + ac + "'");
        }
      }
    }
  }
  if (g_fail) {
    std::cerr << g_fail << " mismatch(es) between " << expected << " and " << actual << "\n";
    return 1;
  }
  return 0;
}
