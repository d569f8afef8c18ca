#include "codegen/templates.h"

#include <stdexcept>

namespace pneumo::codegen {

namespace {

// The template's text after its leading "//:" or "#:" lines.
std::string withoutPreamble(const std::string& text) {
  std::size_t p = 0;
  while (text.compare(p, 3, "//:") == 0 || text.compare(p, 2, "#:") == 0) {
    const std::size_t end = text.find('\n', p);
    p = end == std::string::npos ? text.size() : end + 1;
  }
  return text.substr(p);
}

}  // namespace

std::string filledTemplate(const std::string& file,
                           const std::vector<std::pair<std::string, std::string>>& values) {
  const std::string key = "templates/" + file;
  const std::string* text = nullptr;
  for (const auto& [path, content] : templateFiles()) {
    if (path == key) text = &content;
  }
  if (!text) throw std::logic_error("codegen: no embedded template '" + key + "'");
  const std::string in = withoutPreamble(*text);
  std::string out;
  out.reserve(in.size());
  for (std::size_t p = 0; p < in.size();) {
    bool replaced = false;
    for (const auto& [placeholder, value] : values) {
      if (in.compare(p, placeholder.size(), placeholder) == 0) {
        out += value;
        p += placeholder.size();
        replaced = true;
        break;
      }
    }
    if (!replaced) out += in[p++];
  }
  return out;
}

}  // namespace pneumo::codegen
