// A checked, path-tracking view over nlohmann::json.
//
// Every read names the file and the JSON pointer on failure, keys that are never asked for are
// reported by finish() as unknown (with a did-you-mean), and non-finite numbers are refused.
#pragma once
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace hstool {

using Json = nlohmann::json;
using OJson = nlohmann::ordered_json;

enum class Check { Any, Positive, NonNegative };

class JsonView {
 public:
  JsonView(const Json& j, std::string file, std::string pointer = "");

  const Json& raw() const { return *j_; }
  const std::string& file() const { return file_; }
  const std::string& pointer() const { return ptr_; }
  [[noreturn]] void fail(const std::string& message) const;
  /// Error about a key of this object (present or missing).
  [[noreturn]] void failKey(const std::string& key, const std::string& message) const;

  bool isObject() const { return j_->is_object(); }
  bool isArray() const { return j_->is_array(); }
  bool isString() const { return j_->is_string(); }
  bool isNumber() const { return j_->is_number(); }

  // ---- object access (this must be an object; checked on construction by requireObject) ----
  void requireObject() const;
  bool has(const std::string& key) const;                     ///< present; also marks the key as known
  JsonView at(const std::string& key) const;                  ///< required member
  std::optional<JsonView> get(const std::string& key) const;  ///< optional member
  /// Marks keys as known without reading them (e.g. documentation fields like "source").
  void allow(std::initializer_list<const char*> keys) const;
  void allow(const std::vector<std::string>& keys) const;
  /// Unknown keys (never asked for) are errors, with a did-you-mean from the keys that were asked for.
  void finish() const;

  // ---- array access ----
  size_t size() const;  ///< requires an array
  JsonView operator[](size_t i) const;

  // ---- scalars (this node) ----
  double number(Check c = Check::Any) const;
  /// A number in degrees, returned in radians; refused when the conversion overflows.
  double degrees() const;
  std::string string() const;
  bool boolean() const;
  int integer(int lo, int hi) const;

  // ---- scalars (members) ----
  double number(const std::string& key, Check c = Check::Any) const;
  double number(const std::string& key, double def, Check c = Check::Any) const;
  double numberIn(const std::string& key, double def, double lo, double hi) const;
  std::string string(const std::string& key) const;
  std::string string(const std::string& key, const std::string& def) const;
  /// A string from a fixed set; the message lists the choices.
  std::string choice(const std::string& key, const std::vector<std::string>& choices, const std::string& def = "") const;
  bool boolean(const std::string& key, bool def) const;

  /// An angle given as `key` (radians) or `key_deg` (degrees), not both.
  std::optional<double> angle(const std::string& key) const;
  /// A list of numbers of length n (n = 0: any length); `key_deg` variant when deg_alt.
  std::optional<std::vector<double>> numbers(const std::string& key, size_t n = 0, bool angle_alt = false) const;
  Eigen::Vector3d vec3(const std::string& key, const Eigen::Vector3d& def) const;
  std::optional<Eigen::Vector3d> vec3(const std::string& key) const;

  JsonView child(const std::string& key) const;  ///< view of an existing member without marking

 private:
  JsonView(const Json* j, std::string file, std::string ptr, std::shared_ptr<std::set<std::string>> asked);
  static std::string escape(const std::string& key);
  std::string keyPtr(const std::string& key) const { return ptr_ + "/" + escape(key); }

  const Json* j_;
  std::string file_, ptr_;
  std::shared_ptr<std::set<std::string>> asked_;  ///< keys asked for on this object
};

/// Levenshtein distance (for did-you-mean).
size_t editDistance(const std::string& a, const std::string& b);
/// Closest candidate within a small edit distance, or "".
std::string closest(const std::string& word, const std::vector<std::string>& candidates);

/// "unknown link 'x'; did you mean 'y'?" (the suggestion only when one is close).
std::string unknownName(const std::string& kind, const std::string& name, const std::vector<std::string>& candidates);

/// Human-readable JSON type name for messages.
std::string jsonTypeName(const Json& j);

/// Input limits (docs/formats.md, "Limits"): a JSON document nested deeper than kMaxJsonDepth
/// (objects and arrays) and a JSON input file larger than kMaxJsonFileBytes are refused before they
/// are built, so no recursion over a hostile document can exhaust the stack or the memory.
inline constexpr int kMaxJsonDepth = 64;
inline constexpr size_t kMaxJsonFileBytes = 16u << 20;  // 16 MiB

/// Parses JSON text checked for what nlohmann accepts silently: duplicate keys in an object (the
/// last would win) and nesting deeper than kMaxJsonDepth. InputError(file, pointer, ...) naming the
/// pointer of the offending key or value, prefixed by `pointer`; malformed text is "not valid JSON".
Json parseJsonChecked(const std::string& text, const std::string& file, const std::string& pointer = "");

/// Reads and parses a JSON file (parseJsonChecked); InputError on unreadable, empty, oversized or
/// malformed files and on directories.
Json readJsonFile(const std::string& path);

/// Reads a whole text file of at most max_bytes; InputError naming the file when it cannot be
/// opened, is a directory, or is larger (what names the kind of file in the message).
std::string readTextFile(const std::string& path, size_t max_bytes, const std::string& what);

/// While an instance lives, readJsonFile parses each path once and returns copies afterwards (sweeps
/// load the same scenario and robot files for every grid point). The files must not change meanwhile.
class JsonFileCache {
 public:
  JsonFileCache();
  ~JsonFileCache();
  JsonFileCache(const JsonFileCache&) = delete;
  JsonFileCache& operator=(const JsonFileCache&) = delete;
};

}  // namespace hstool
