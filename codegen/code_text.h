// How values and names are spelled in the generated C++ (internal to the generator).
#pragma once

#include <cstddef>
#include <string>

namespace pneumo::codegen::detail {

std::string str(std::size_t v);
std::string str(int v);
// Sizes of arrays: at least 1, so zero-sized models still compile.
std::string dim(std::size_t v);
// A C++ identifier from a dotted Modelica name: tank.port.p -> tank_port_p.
std::string identifier(const std::string& name);
// Text that is safe inside a C++ string literal, or inside a /* */ comment on one line.
std::string escaped(const std::string& text);
std::string commentSafe(std::string text);
// The runtime's Scheme enumerator of a --scheme name (empty: not a scheme), and its description.
std::string schemeEnumerator(const std::string& scheme);
std::string schemeDescription(const std::string& scheme);

}  // namespace pneumo::codegen::detail
