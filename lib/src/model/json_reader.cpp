#include "hstool/model/json_reader.hpp"

#include <map>
#include <memory>
#include <mutex>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hstool/core/error.hpp"

namespace hstool {

JsonView::JsonView(const Json& j, std::string file, std::string pointer)
    : JsonView(&j, std::move(file), std::move(pointer), std::make_shared<std::set<std::string>>()) {}

JsonView::JsonView(const Json* j, std::string file, std::string ptr, std::shared_ptr<std::set<std::string>> asked)
    : j_(j), file_(std::move(file)), ptr_(std::move(ptr)), asked_(std::move(asked)) {}

std::string JsonView::escape(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

void JsonView::fail(const std::string& message) const { throw InputError(file_, ptr_.empty() ? "/" : ptr_, message); }

void JsonView::failKey(const std::string& key, const std::string& message) const { throw InputError(file_, keyPtr(key), message); }

std::string jsonTypeName(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::boolean:
      return "a boolean";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float:
      return "a number";
    case Json::value_t::string:
      return "a string";
    case Json::value_t::array:
      return "an array";
    case Json::value_t::object:
      return "an object";
    default:
      return "a value of unexpected type";
  }
}

void JsonView::requireObject() const {
  if (!j_->is_object()) fail("expected an object, got " + jsonTypeName(*j_));
}

bool JsonView::has(const std::string& key) const {
  requireObject();
  asked_->insert(key);
  return j_->contains(key);
}

JsonView JsonView::at(const std::string& key) const {
  if (!has(key)) failKey(key, "required key is missing");
  return child(key);
}

std::optional<JsonView> JsonView::get(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return child(key);
}

JsonView JsonView::child(const std::string& key) const {
  return JsonView(&(*j_)[key], file_, keyPtr(key), std::make_shared<std::set<std::string>>());
}

void JsonView::allow(std::initializer_list<const char*> keys) const {
  for (const char* k : keys) asked_->insert(k);
}

void JsonView::allow(const std::vector<std::string>& keys) const {
  for (const auto& k : keys) asked_->insert(k);
}

void JsonView::finish() const {
  requireObject();
  std::vector<std::string> known(asked_->begin(), asked_->end());
  for (auto it = j_->begin(); it != j_->end(); ++it) {
    if (asked_->count(it.key())) continue;
    std::string msg = "unknown key '" + it.key() + "'";
    std::string near = closest(it.key(), known);
    if (!near.empty())
      msg += "; did you mean '" + near + "'?";
    else if (!known.empty()) {
      msg += "; expected one of:";
      for (const auto& k : known) msg += " " + k;
    }
    failKey(it.key(), msg);
  }
}

size_t JsonView::size() const {
  if (!j_->is_array()) fail("expected an array, got " + jsonTypeName(*j_));
  return j_->size();
}

JsonView JsonView::operator[](size_t i) const {
  size();
  return JsonView(&(*j_)[i], file_, ptr_ + "/" + std::to_string(i), std::make_shared<std::set<std::string>>());
}

double JsonView::number(Check c) const {
  if (!j_->is_number()) fail("expected a number, got " + jsonTypeName(*j_));
  double v = j_->get<double>();
  if (!std::isfinite(v)) fail("must be a finite number (got " + fmtNum(v) + ")");
  if (c == Check::Positive && !(v > 0)) fail("must be > 0 (got " + fmtNum(v) + ")");
  if (c == Check::NonNegative && !(v >= 0)) fail("must be >= 0 (got " + fmtNum(v) + ")");
  return v;
}

double JsonView::degrees() const {
  const double r = number() * M_PI / 180.0;
  if (!std::isfinite(r)) fail("out of range: " + fmtNum(number()) + " degrees is not a finite angle in radians");
  return r;
}

std::string JsonView::string() const {
  if (!j_->is_string()) fail("expected a string, got " + jsonTypeName(*j_));
  return j_->get<std::string>();
}

bool JsonView::boolean() const {
  if (!j_->is_boolean()) fail("expected true or false, got " + jsonTypeName(*j_));
  return j_->get<bool>();
}

int JsonView::integer(int lo, int hi) const {
  double v = number();
  if (v != std::floor(v) || v < lo || v > hi)
    fail("expected a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (got " + fmtNum(v) + ")");
  return static_cast<int>(v);
}

double JsonView::number(const std::string& key, Check c) const { return at(key).number(c); }

double JsonView::number(const std::string& key, double def, Check c) const {
  auto v = get(key);
  return v ? v->number(c) : def;
}

double JsonView::numberIn(const std::string& key, double def, double lo, double hi) const {
  auto v = get(key);
  if (!v) return def;
  double x = v->number();
  if (x < lo || x > hi) v->fail("must be in [" + fmtNum(lo) + ", " + fmtNum(hi) + "] (got " + fmtNum(x) + ")");
  return x;
}

std::string JsonView::string(const std::string& key) const { return at(key).string(); }

std::string JsonView::string(const std::string& key, const std::string& def) const {
  auto v = get(key);
  return v ? v->string() : def;
}

std::string JsonView::choice(const std::string& key, const std::vector<std::string>& choices, const std::string& def) const {
  auto v = get(key);
  if (!v) {
    if (def.empty()) failKey(key, "required key is missing");
    return def;
  }
  std::string s = v->string();
  if (std::find(choices.begin(), choices.end(), s) != choices.end()) return s;
  std::string msg = "unknown value '" + s + "'; expected one of:";
  for (const auto& c : choices) msg += " " + c;
  std::string near = closest(s, choices);
  if (!near.empty()) msg += " (did you mean '" + near + "'?)";
  v->fail(msg);
}

bool JsonView::boolean(const std::string& key, bool def) const {
  auto v = get(key);
  return v ? v->boolean() : def;
}

std::optional<double> JsonView::angle(const std::string& key) const {
  bool r = has(key), d = has(key + "_deg");
  if (r && d) failKey(key + "_deg", "give either '" + key + "' (rad) or '" + key + "_deg', not both");
  if (r) return at(key).number();
  if (d) return at(key + "_deg").degrees();
  return std::nullopt;
}

std::optional<std::vector<double>> JsonView::numbers(const std::string& key, size_t n, bool angle_alt) const {
  std::string k = key;
  double scale = 1.0;
  if (angle_alt) {
    bool r = has(key), d = has(key + "_deg");
    if (r && d) failKey(key + "_deg", "give either '" + key + "' (rad) or '" + key + "_deg', not both");
    if (d) {
      k = key + "_deg";
      scale = M_PI / 180.0;
    }
  }
  auto v = get(k);
  if (!v) return std::nullopt;
  size_t m = v->size();
  if (n != 0 && m != n) v->fail("expected an array of " + std::to_string(n) + " numbers, got " + std::to_string(m));
  std::vector<double> out(m);
  for (size_t i = 0; i < m; ++i) out[i] = scale == 1.0 ? (*v)[i].number() : (*v)[i].degrees();
  return out;
}

std::optional<Eigen::Vector3d> JsonView::vec3(const std::string& key) const {
  auto v = numbers(key, 3);
  if (!v) return std::nullopt;
  return Eigen::Vector3d((*v)[0], (*v)[1], (*v)[2]);
}

Eigen::Vector3d JsonView::vec3(const std::string& key, const Eigen::Vector3d& def) const {
  auto v = vec3(key);
  return v ? *v : def;
}

size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string closest(const std::string& word, const std::vector<std::string>& candidates) {
  // A candidate that starts with the word ("hand" -> "hand-fingers") is the best guess.
  if (word.size() >= 3)
    for (const auto& c : candidates)
      if (c.size() > word.size() && c.compare(0, word.size(), word) == 0) return c;
  std::string best;
  size_t bestd = std::max<size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    size_t d = editDistance(word, c);
    if (d < bestd) {
      bestd = d;
      best = c;
    }
  }
  return best;
}

std::string unknownName(const std::string& kind, const std::string& name, const std::vector<std::string>& candidates) {
  std::string near = closest(name, candidates);
  return "unknown " + kind + " '" + name + "'" + (near.empty() ? "" : "; did you mean '" + near + "'?");
}

namespace {
std::mutex g_cache_mutex;
int g_cache_users = 0;
std::map<std::string, std::shared_ptr<const Json>> g_cache;
Json readJsonFileUncached(const std::string& path);
}  // namespace

JsonFileCache::JsonFileCache() {
  std::lock_guard<std::mutex> lock(g_cache_mutex);
  ++g_cache_users;
}
JsonFileCache::~JsonFileCache() {
  std::lock_guard<std::mutex> lock(g_cache_mutex);
  if (--g_cache_users == 0) g_cache.clear();
}

Json readJsonFile(const std::string& path) {
  std::shared_ptr<const Json> hit;
  {
    std::lock_guard<std::mutex> lock(g_cache_mutex);
    if (g_cache_users > 0) {
      auto it = g_cache.find(path);
      if (it != g_cache.end()) hit = it->second;
    }
  }
  if (hit) return *hit;  // the copy outside the lock
  Json j = readJsonFileUncached(path);
  std::lock_guard<std::mutex> lock(g_cache_mutex);
  if (g_cache_users > 0) g_cache.emplace(path, std::make_shared<const Json>(j));
  return j;
}

namespace {

/// A SAX pass that sees what the DOM parser does not report: duplicate keys and deep nesting.
class CheckingSax {
 public:
  std::string error_ptr, error_msg;

  bool null() { return value(); }
  bool boolean(bool) { return value(); }
  bool number_integer(Json::number_integer_t) { return value(); }
  bool number_unsigned(Json::number_unsigned_t) { return value(); }
  bool number_float(Json::number_float_t, const Json::string_t&) { return value(); }
  bool string(Json::string_t&) { return value(); }
  bool binary(Json::binary_t&) { return value(); }
  bool start_object(std::size_t) { return open(true); }
  bool start_array(std::size_t) { return open(false); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }
  bool key(Json::string_t& k) {
    Frame& f = frames_.back();
    f.key = k;
    if (!f.keys.insert(k).second) {
      error_ptr = f.ptr + "/" + escapeKey(k);
      error_msg = "duplicate key '" + k + "' (each key may appear once in an object; a second value would silently replace the first)";
      return false;
    }
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) { return false; }

 private:
  struct Frame {
    bool object = false;
    std::string ptr, key;
    size_t next = 0;
    std::set<std::string> keys;
  };
  std::vector<Frame> frames_;

  static std::string escapeKey(const std::string& key) {
    std::string out;
    for (char c : key) out += c == '~' ? std::string("~0") : c == '/' ? std::string("~1") : std::string(1, c);
    return out;
  }
  /// The pointer of the value that starts now.
  std::string here() {
    if (frames_.empty()) return "";
    Frame& f = frames_.back();
    if (f.object) return f.ptr + "/" + escapeKey(f.key);
    return f.ptr + "/" + std::to_string(f.next++);
  }
  bool value() {
    here();
    return true;
  }
  bool open(bool object) {
    std::string p = here();
    if (static_cast<int>(frames_.size()) >= kMaxJsonDepth) {
      error_ptr = p.empty() ? "/" : p;
      error_msg =
          "nested deeper than " + std::to_string(kMaxJsonDepth) + " levels of objects and arrays (hs-tool's limit, docs/formats.md)";
      return false;
    }
    frames_.push_back(Frame{object, p, "", 0, {}});
    return true;
  }
  bool close() {
    frames_.pop_back();
    return true;
  }
};

Json readJsonFileUncached(const std::string& path) {
  std::string text = readTextFile(path, kMaxJsonFileBytes, "JSON file");
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) throw InputError(path, "", "file is empty; expected a JSON object");
  return parseJsonChecked(text, path);
}
}  // namespace

Json parseJsonChecked(const std::string& text, const std::string& file, const std::string& pointer) {
  try {
    CheckingSax sax;
    if (!Json::sax_parse(text, &sax) && !sax.error_msg.empty())
      throw InputError(file, pointer + (sax.error_ptr == "/" && !pointer.empty() ? "" : sax.error_ptr), sax.error_msg);
    return Json::parse(text);  // the SAX pass found nothing; a syntax error is reported here with its place
  } catch (const Json::parse_error& e) {
    // nlohmann's message carries line and column.
    std::string what = e.what();
    auto pos = what.find("parse error");
    throw InputError(file, pointer, "not valid JSON: " + (pos == std::string::npos ? what : what.substr(pos)));
  } catch (const Json::exception& e) {  // e.g. a number that overflows a double
    throw InputError(file, pointer, std::string("not valid JSON for hs-tool: ") + e.what());
  }
}

std::string readTextFile(const std::string& path, size_t max_bytes, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "", "is a directory; expected a " + what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open file for reading");
  std::string text;
  char buf[65536];
  while (in) {
    in.read(buf, sizeof buf);
    text.append(buf, static_cast<size_t>(in.gcount()));
    if (text.size() > max_bytes)
      throw InputError(path, "",
                       "larger than " + std::to_string(max_bytes >> 20) + " MiB, hs-tool's limit for a " + what + " (docs/formats.md)");
  }
  if (in.bad()) throw InputError(path, "", "read failed");
  return text;
}

}  // namespace hstool
