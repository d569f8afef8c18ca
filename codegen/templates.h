// The source templates of the generated programs (codegen/templates/): the SIL, real-time,
// FMU and co-simulation mains and the CMakeLists.txt texts, embedded in the build as the
// runtime headers are (codegen/embed.cmake).
//
// A template is a file that compiles (or, for CMake text, reads) as it stands: its placeholders
// are identifiers of the form TEMPLATE_X, and its leading lines that begin with "//:" or "#:"
// describe the template and are not part of the output.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace pneumo::codegen {

// The templates as embedded in this build: ("templates/FILE", text).
const std::vector<std::pair<std::string, std::string>>& templateFiles();

// The text of codegen/templates/FILE without its "//:" or "#:" preamble, each placeholder of
// values replaced by its text (in one pass: replaced text is not searched again). Throws
// std::logic_error when there is no such template.
std::string filledTemplate(const std::string& file,
                           const std::vector<std::pair<std::string, std::string>>& values);

}  // namespace pneumo::codegen
