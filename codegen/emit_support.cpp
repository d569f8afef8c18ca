// Printing helpers: how tapes read the banks, tapes as statements, lists of variables, LU types.
#include <algorithm>
#include <stdexcept>

#include "codegen/code_text.h"
#include "codegen/generator.h"

namespace pneumo::codegen::detail {

BankReader Generator::reader(const Banks& b) {
  return [this, b](std::uint32_t bank, std::uint32_t index) -> std::string {
    switch (bank) {
      case structure::kBankScalars:
        return index == 0 ? "t" : index == 1 ? b.cj : "initial_";
      case structure::kBankY:
        return b.y + "[" + str(static_cast<std::size_t>(index)) + "] /* " +
               commentSafe(unknownName(index)) + " */";
      case structure::kBankYp:
        return b.yp + "[" + str(static_cast<std::size_t>(index)) + "] /* der(" +
               commentSafe(unknownName(index)) + ") */";
      case structure::kBankDiscreteState:
        return "p_[" + str(static_cast<std::size_t>(index)) + "] /* " +
               commentSafe(fm_.variables[cm_.parameterVar[index]].name) + " */";
      case structure::kBankPre:
        return "pre_[" + str(static_cast<std::size_t>(index)) + "] /* pre(" +
               commentSafe(fm_.variables[index].name) + ") */";
      case structure::kBankRelations:
        return "rel_[" + str(static_cast<std::size_t>(index)) + "]";
      case structure::kBankSamples:
        return "smp_[" + str(static_cast<std::size_t>(index)) + "]";
      default:
        throw std::logic_error("codegen: unknown tape bank");
    }
  };
}

std::string Generator::printTape(
    const sym::Tape& tape, const Banks& banks, const std::string& indent,
    const std::function<std::string(std::size_t, const std::string&)>& assign,
    SharedScope* shared) {
  std::string out;
  std::vector<std::string> outputs = printer_.print(tape, reader(banks), out, indent, shared);
  for (std::size_t i = 0; i < outputs.size(); ++i) out += indent + assign(i, outputs[i]) + "\n";
  return out;
}

sym::Tape Generator::tapeOf(const std::vector<sym::Ex>& roots) const {
  return sym::Tape::lower(fm_.graph, roots,
                          [this](sym::SymbolId s) { return structure::slotOf(cm_, s); });
}

std::vector<int> Generator::logColumns() const {
  std::vector<int> cols;
  for (std::size_t v = 0; v < nv_; ++v) {
    if (cm_.varInfo[v].role != VarRole::Parameter) cols.push_back(static_cast<int>(v));
  }
  return cols;
}

std::vector<int> Generator::topLevel(flat::Causality c) const {
  std::vector<int> vars;
  for (std::size_t v = 0; v < nv_; ++v) {
    const flat::Variable& var = fm_.variables[v];
    if (c == flat::Causality::Input
            ? cm_.varInfo[v].role == VarRole::Input
            : var.causality == c && var.name.find('.') == std::string::npos) {
      vars.push_back(static_cast<int>(v));
    }
  }
  return vars;
}

std::string Generator::intList(const std::vector<int>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return v.empty() ? "0" : s;
}

std::string Generator::stepLuType() const {
  return stepDense_ ? "pneumo::rt::DenseLu<kNumUnknowns>"
                    : "pneumo::rt::SparseLuDenseFallback<kNumUnknowns, " + str(stepLu_.nnzLu) + ">";
}

std::string Generator::initLuType() const {
  return dense(st_.size()) ? "pneumo::rt::DenseLu<kInitSize>"
                           : "pneumo::rt::SparseLu<kInitSize, " + str(initLu_.nnzLu) + ">";
}

}  // namespace pneumo::codegen::detail
