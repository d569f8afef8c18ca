#include "engine/flatten/flat_model.h"

#include <sstream>

namespace pneumo::flat {

const char* baseTypeName(BaseType t) {
  switch (t) {
    case BaseType::Real: return "Real";
    case BaseType::Integer: return "Integer";
    case BaseType::Boolean: return "Boolean";
    case BaseType::String: return "String";
    case BaseType::Enumeration: return "enumeration";
  }
  return "Real";
}

int Model::find(const std::string& n) const {
  for (std::size_t i = 0; i < variables.size(); ++i) {
    if (variables[i].name == n) return static_cast<int>(i);
  }
  return -1;
}

std::string Model::symbolName(sym::SymbolId s) const {
  if (s == kTimeSymbol) return "time";
  if (s == kInitialSymbol) return "initial()";
  if (isPreSymbol(s)) return "pre(" + variables[s - kPreBase].name + ")";
  if (isInStreamSymbol(s)) return "inStream(" + variables[s - kInStreamBase].name + ")";
  if (isRelationSymbol(s)) {
    const Relation& r = relations[s - kRelationBase];
    auto name = [this](sym::SymbolId x) { return symbolName(x); };
    return graph.toString(r.a, name) + " " + sym::opName(r.op) + " " + graph.toString(r.b, name);
  }
  if (s == kStartTimeSymbol) return "startTime";
  if (s == kFinalTimeSymbol) return "finalTime";
  if (isAtStartSymbol(s)) return variables[s - kAtStartBase].name + "(startTime)";
  if (isAtFinalSymbol(s)) return variables[s - kAtFinalBase].name + "(finalTime)";
  if (isSampleSymbol(s)) {
    const Sample& smp = samples[s - kSampleBase];
    auto name = [this](sym::SymbolId x) { return symbolName(x); };
    return "sample(" + graph.toString(smp.start, name) + ", " + graph.toString(smp.interval, name) + ")";
  }
  const std::string& n = variables[varOfSymbol(s)].name;
  return isDerSymbol(s) ? "der(" + n + ")" : n;
}

namespace {

const char* variabilityPrefix(Variability v) {
  switch (v) {
    case Variability::Constant: return "constant ";
    case Variability::Parameter: return "parameter ";
    case Variability::Discrete: return "discrete ";
    case Variability::Continuous: return "";
  }
  return "";
}

}  // namespace

std::string Model::toText() const {
  std::ostringstream out;
  auto name = [this](sym::SymbolId s) { return symbolName(s); };
  out << "model " << this->name << "\n";
  // Declarations with their attributes.
  for (const Variable& v : variables) {
    out << "  " << variabilityPrefix(v.variability);
    if (v.isFlow) out << "flow ";
    if (v.isStream) out << "stream ";
    if (v.causality == Causality::Input) out << "input ";
    if (v.causality == Causality::Output) out << "output ";
    out << (v.type == BaseType::Enumeration ? v.enumName : baseTypeName(v.type)) << " " << v.name;
    std::vector<std::string> attrs;
    if (!v.unit.empty()) attrs.push_back("unit = \"" + v.unit + "\"");
    if (!v.displayUnit.empty()) attrs.push_back("displayUnit = \"" + v.displayUnit + "\"");
    if (v.start) attrs.push_back("start = " + graph.toString(*v.start, name));
    if (v.fixed) attrs.push_back(std::string("fixed = ") + (*v.fixed ? "true" : "false"));
    if (v.min) attrs.push_back("min = " + graph.toString(*v.min, name));
    if (v.max) attrs.push_back("max = " + graph.toString(*v.max, name));
    if (v.nominal) attrs.push_back("nominal = " + graph.toString(*v.nominal, name));
    if (!attrs.empty()) {
      out << "(";
      for (std::size_t i = 0; i < attrs.size(); ++i) out << (i ? ", " : "") << attrs[i];
      out << ")";
    }
    bool isValue = v.variability == Variability::Parameter || v.variability == Variability::Constant;
    if (v.binding && isValue) out << " = " << graph.toString(*v.binding, name);
    if (!v.description.empty()) out << " \"" << v.description << "\"";
    out << ";\n";
  }
  if (!initialEquations.empty()) {
    out << "initial equation\n";
    for (const Equation& eq : initialEquations) {
      out << "  " << graph.toString(eq.lhs, name) << " = " << graph.toString(eq.rhs, name) << ";\n";
    }
  }
  out << "equation\n";
  for (const Equation& eq : equations) {
    out << "  " << graph.toString(eq.lhs, name) << " = " << graph.toString(eq.rhs, name) << ";";
    if (!eq.kind.empty() || !eq.origin.empty()) {
      out << "  // ";
      if (!eq.kind.empty()) out << eq.kind << (eq.origin.empty() ? "" : ", ");
      if (!eq.origin.empty()) out << eq.origin;
    }
    out << "\n";
  }
  for (const Assertion& a : assertions) {
    out << "  assert(" << graph.toString(a.condition, name) << ", \"" << a.message << "\");\n";
  }
  out << "end " << this->name << ";\n";
  return out.str();
}

}  // namespace pneumo::flat
