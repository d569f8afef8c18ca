#include "engine/flatten/flat_model.h"

#include <cstdio>
#include <cstdlib>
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

// A number as the shortest text that reads back to it.
std::string numberText(double v) {
  char buf[32];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

// An annotation value as written: literals and names ("..." for anything else).
std::string annotationValueText(const lang::Expr& e) {
  switch (e.kind) {
    case lang::ExprKind::Number: return numberText(e.number);
    case lang::ExprKind::String: return "\"" + e.text + "\"";
    case lang::ExprKind::Bool: return e.boolean ? "true" : "false";
    case lang::ExprKind::Ref: return e.ref.str();
    case lang::ExprKind::Unary:
      if (e.unaryOp == lang::UnaryOp::Neg && e.args.size() == 1) {
        std::string text = "-";
        text += annotationValueText(*e.args[0]);
        return text;
      }
      return "...";
    default: return "...";
  }
}

std::string modifierText(const lang::ElementModifier& m) {
  std::string key;
  for (const std::string& part : m.path) key += (key.empty() ? "" : ".") + part;
  std::string args;
  for (const lang::ElementModifier& a : m.mod->args)
    args += (args.empty() ? "" : ", ") + modifierText(a);
  if (!args.empty()) key += "(" + args + ")";
  if (m.mod->value) key += " = " + annotationValueText(*m.mod->value);
  return key;
}

// The class modification of an optimization: objective, objectiveIntegrand, startTime, finalTime.
std::string optimizationHeader(const Model& m) {
  auto name = [&m](sym::SymbolId s) { return m.symbolName(s); };
  const Optimization& opt = m.optimization;
  std::vector<std::string> args;
  if (opt.objective) args.push_back("objective = " + m.graph.toString(*opt.objective, name));
  if (opt.objectiveIntegrand)
    args.push_back("objectiveIntegrand = " + m.graph.toString(*opt.objectiveIntegrand, name));
  if (opt.startTime) args.push_back("startTime = " + m.graph.toString(*opt.startTime, name));
  std::vector<std::string> attrs;
  if (opt.finalTimeFree) attrs.push_back("free = true");
  if (opt.finalTimeMin) attrs.push_back("min = " + m.graph.toString(*opt.finalTimeMin, name));
  if (opt.finalTimeMax) attrs.push_back("max = " + m.graph.toString(*opt.finalTimeMax, name));
  if (opt.finalTimeGuess)
    attrs.push_back("initialGuess = " + m.graph.toString(*opt.finalTimeGuess, name));
  std::string finalTime = "finalTime";
  if (!attrs.empty()) {
    finalTime += "(";
    for (std::size_t i = 0; i < attrs.size(); ++i) finalTime += (i ? ", " : "") + attrs[i];
    finalTime += ")";
  }
  if (opt.finalTime) finalTime += " = " + m.graph.toString(*opt.finalTime, name);
  if (opt.finalTime || !attrs.empty()) args.push_back(finalTime);
  std::string text;
  for (std::size_t i = 0; i < args.size(); ++i) text += (i ? ", " : "") + args[i];
  return text;
}

}  // namespace

std::string Model::toText() const {
  std::ostringstream out;
  auto name = [this](sym::SymbolId s) { return symbolName(s); };
  if (optimization.present) {
    out << "optimization " << this->name << "(" << optimizationHeader(*this) << ")\n";
  } else {
    out << "model " << this->name << "\n";
  }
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
    if (v.free) attrs.push_back("free = true");
    if (v.initialGuess) attrs.push_back("initialGuess = " + graph.toString(*v.initialGuess, name));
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
  // The optimization's constraints, with the class that states them when it is not this one.
  if (!optimization.constraints.empty()) {
    out << "constraint\n";
    for (const OptimizationConstraint& c : optimization.constraints) {
      const char* op = c.op == sym::Op::Le ? " <= " : c.op == sym::Op::Ge ? " >= " : " = ";
      out << "  " << graph.toString(c.lhs, name) << op << graph.toString(c.rhs, name) << ";";
      if (!c.origin.empty() && c.origin != this->name) out << "  // " << c.origin;
      out << "\n";
    }
  }
  // Annotations that change results: experiment, and the optimiser's mesh settings.
  std::vector<std::string> annotations;
  std::vector<std::string> experimentArgs;
  if (experiment.startTime)
    experimentArgs.push_back("StartTime = " + numberText(*experiment.startTime));
  if (experiment.stopTime)
    experimentArgs.push_back("StopTime = " + numberText(*experiment.stopTime));
  if (experiment.interval)
    experimentArgs.push_back("Interval = " + numberText(*experiment.interval));
  if (experiment.tolerance)
    experimentArgs.push_back("Tolerance = " + numberText(*experiment.tolerance));
  if (!experimentArgs.empty()) {
    std::string e = "experiment(";
    for (std::size_t i = 0; i < experimentArgs.size(); ++i)
      e += (i ? ", " : "") + experimentArgs[i];
    annotations.push_back(e + ")");
  }
  if (!optimization.settings.empty()) {
    std::string e = "__pneumo(";
    for (std::size_t i = 0; i < optimization.settings.size(); ++i)
      e += (i ? ", " : "") + modifierText(optimization.settings[i]);
    annotations.push_back(e + ")");
  }
  if (!annotations.empty()) {
    out << "  annotation(";
    for (std::size_t i = 0; i < annotations.size(); ++i) out << (i ? ", " : "") << annotations[i];
    out << ");\n";
  }
  out << "end " << this->name << ";\n";
  return out.str();
}

}  // namespace pneumo::flat
