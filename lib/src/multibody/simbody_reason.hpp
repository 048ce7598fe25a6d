// Internal (lib/src only): the reason of a Simbody exception, without its file/line headers.
#pragma once
#include <string>

namespace hstool {

// Simbody reports its failures as SimTK::Exception (a std::exception) whose text is a chain of
// "SimTK Exception thrown at FILE:LINE:" headers, "... apparently because:" and "Error detected by
// Simbody method NAME(): " prefixes and "(Required condition '...' was not met.)": keep the innermost
// reason only.
inline std::string simbodyReason(const std::string& what) {
  std::string msg = what;
  const std::string because = "because:";
  if (auto pos = msg.rfind(because); pos != std::string::npos) msg = msg.substr(pos + because.size());
  for (const std::string head : {"SimTK Exception thrown at", "Error detected by Simbody method"}) {
    for (auto pos = msg.find(head); pos != std::string::npos; pos = msg.find(head)) {
      auto end = msg.find(": ", pos + head.size());  // FILE:LINE: or NAME(): up to the colon and space
      if (auto nl = msg.find('\n', pos); nl != std::string::npos && (end == std::string::npos || nl < end)) end = nl;
      msg.erase(pos, end == std::string::npos ? std::string::npos : end + 1 - pos);
    }
  }
  const std::string cond = "(Required condition", met = "was not met.)";
  for (auto pos = msg.find(cond); pos != std::string::npos; pos = msg.find(cond)) {
    const auto end = msg.find(met, pos);
    msg.erase(pos, end == std::string::npos ? std::string::npos : end + met.size() - pos);
  }
  std::string out;
  for (char c : msg) {
    if (c == '\n' || c == '\t' || c == '\r') c = ' ';
    if (!(c == ' ' && (out.empty() || out.back() == ' '))) out += c;
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out.empty() ? "an internal error of the multibody engine" : out;
}

}  // namespace hstool
