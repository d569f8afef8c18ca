// The programs and the build from the templates (templates.h): NAME_sil.cpp, NAME_rt.cpp,
// CMakeLists.txt, and with --fmu the FMI wrapper and modelDescription.xml (fmu.h).
#include <algorithm>

#include "codegen/fmu.h"
#include "codegen/generator.h"
#include "codegen/templates.h"

namespace pneumo::codegen::detail {

void Generator::emitSil() {
  put(name_ + "_sil.cpp", filledTemplate("sil_main.cpp", placeholders()));
}

void Generator::emitRt() { put(name_ + "_rt.cpp", filledTemplate("rt_main.cpp", placeholders())); }

void Generator::emitCmake() {
  std::string s = filledTemplate("model_cmakelists.txt", placeholders());
  if (opt_.fmu) s += filledTemplate("fmu_cmakelists.txt", placeholders());
  put("CMakeLists.txt", s);
}

void Generator::emitFmu() {
  FmuSpec spec;
  spec.name = name_;
  spec.modelName = fm_.name;
  spec.description = "";
  spec.step = step_;
  spec.start = start_;
  spec.stop = stop_;
  for (std::size_t v = 0; v < nv_; ++v) {
    const flat::Variable& var = fm_.variables[v];
    FmuVariable fv;
    fv.name = var.name;
    fv.description = var.description;
    fv.unit = var.unit;
    fv.type = var.type == flat::BaseType::Real      ? FmuType::Real
              : var.type == flat::BaseType::Boolean ? FmuType::Boolean
              : var.type == flat::BaseType::String  ? FmuType::String
                                                    : FmuType::Integer;
    const VarInfo& info = cm_.varInfo[v];
    const int slot = info.parameter;
    if (info.role == VarRole::Parameter) {
      if (kind_[slot] == ParamKind::Field) {
        fv.causality = "parameter";
        fv.variability = "fixed";
        fv.start = defaults_[slot];
        fv.field = field_[slot];
      } else if (var.variability == flat::Variability::Constant) {
        fv.causality = "local";
        fv.variability = "constant";
        fv.start = defaults_[slot];
      } else {
        fv.causality = "calculatedParameter";
        fv.variability = "fixed";
      }
    } else if (info.role == VarRole::Input) {
      fv.causality = "input";
      fv.variability = var.type == flat::BaseType::Real ? "continuous" : "discrete";
      fv.start = defaults_[slot];
      const std::vector<int> inputs = topLevel(flat::Causality::Input);
      fv.input = static_cast<int>(std::find(inputs.begin(), inputs.end(), static_cast<int>(v)) -
                                  inputs.begin());
    } else {
      const bool output =
          var.causality == flat::Causality::Output && var.name.find('.') == std::string::npos;
      fv.causality = output ? "output" : "local";
      fv.variability = info.role == VarRole::Discrete || var.type != flat::BaseType::Real
                           ? "discrete"
                           : "continuous";
    }
    if (fv.type == FmuType::String) fv.start.reset();
    spec.variables.push_back(fv);
  }
  for (const auto& [path, text] : fmuFiles(spec, result_.files)) put(path, text);
}

std::vector<std::pair<std::string, std::string>> Generator::placeholders() const {
  return {{"TEMPLATE_NAME", name_}, {"TEMPLATE_MODEL", fm_.name}};
}

}  // namespace pneumo::codegen::detail
