#include "codegen/code_text.h"

#include <algorithm>
#include <cctype>
#include <cstdio>

#include "engine/lang/number_text.h"

namespace pneumo::codegen::detail {

std::string str(std::size_t v) { return std::to_string(v); }
std::string str(int v) { return std::to_string(v); }
// Sizes of arrays: at least 1, so zero-sized models still compile.
std::string dim(std::size_t v) { return std::to_string(std::max<std::size_t>(v, 1)); }

// A C++ identifier from a dotted Modelica name: tank.port.p -> tank_port_p.
std::string identifier(const std::string& name) {
  std::string s;
  for (char ch : name) s += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  while (!s.empty() && s.back() == '_') s.pop_back();
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) s = "v_" + s;
  return s;
}

// Text that is safe inside a C++ string literal or a comment.
std::string escaped(const std::string& text) {
  std::string s;
  for (char ch : text) {
    if (ch == '"' || ch == '\\') s += '\\';
    if (ch == '\n') {
      s += "\\n";
      continue;
    }
    s += ch;
  }
  return s;
}
std::string commentSafe(std::string text) {
  for (std::size_t p; (p = text.find("*/")) != std::string::npos;) text.replace(p, 2, "* /");
  for (char& ch : text) {
    if (ch == '\n') ch = ' ';
  }
  return text;
}

// The runtime's Scheme enumerator of a --scheme name (empty: not a scheme).
std::string schemeEnumerator(const std::string& scheme) {
  if (scheme == "sdirk3") return "Sdirk3";
  if (scheme == "sdirk2") return "Sdirk2";
  if (scheme == "bdf2") return "Bdf2";
  if (scheme == "euler") return "ImplicitEuler";
  return "";
}

std::string schemeDescription(const std::string& scheme) {
  if (scheme == "sdirk3") return "3-stage order-3 L-stable SDIRK (Alexander)";
  if (scheme == "sdirk2") return "2-stage order-2 L-stable SDIRK (Alexander)";
  if (scheme == "bdf2") return "BDF2 (started by implicit Euler)";
  return "implicit Euler";
}

}  // namespace pneumo::codegen::detail
