#include "codegen/tape_printer.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "engine/sym/function.h"
#include "engine/sym/table.h"

namespace pneumo::codegen {

using sym::Op;

std::string literal(double v) {
  if (std::isnan(v)) return "std::numeric_limits<double>::quiet_NaN()";
  if (std::isinf(v)) return v > 0 ? "HUGE_VAL" : "(-HUGE_VAL)";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  if (s[0] == '-') s = "(" + s + ")";
  return s;
}

std::string TableRegistry::name(const sym::Table* table) {
  auto [it, added] = ids_.try_emplace(table, static_cast<int>(order_.size()));
  if (added) order_.push_back(table);
  return "kTable" + std::to_string(it->second);
}

namespace {

std::string array(const std::string& name, const std::vector<double>& v) {
  std::string s = "static const double " + name + "[] = {";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i % 6 == 0) s += "\n    ";
    s += literal(v[i]) + (i + 1 < v.size() ? ", " : "");
  }
  return s + "};\n";
}

}  // namespace

std::string TableRegistry::definitions() const {
  std::string s;
  for (std::size_t k = 0; k < order_.size(); ++k) {
    const sym::Table& t = *order_[k];
    const std::string n = "kTable" + std::to_string(k);
    s += "// " + (t.label.empty() ? std::string("table") : t.label) + "\n";
    s += array(n + "X", t.x.empty() ? std::vector<double>{0.0} : t.x);
    s += array(n + "Y", t.y.empty() ? std::vector<double>{0.0} : t.y);
    s += array(n + "Z", t.z.empty() ? std::vector<double>{0.0} : t.z);
    s += "static const pneumo::rt::Table " + n + " = {" + std::to_string(t.x.size()) + ", " +
         std::to_string(t.y.size()) + ", " + n + "X, " + n + "Y, " + n + "Z, " +
         (t.twoDimensional ? "true" : "false");
    if (t.standard) {
      // A Modelica Standard Tables column: its slopes and settings (runtime/standard_tables.h).
      s = s.substr(0, s.rfind("static const pneumo::rt::Table")) +
          array(n + "D", t.d.empty() ? std::vector<double>{0.0} : t.d) +
          s.substr(s.rfind("static const pneumo::rt::Table"));
      s += ", true, " + (t.d.empty() ? std::string("nullptr") : n + "D") + ", " +
           std::to_string(t.smoothness) + ", " + std::to_string(t.extrapolation) + ", " +
           std::to_string(t.timeEvents) + ", " + literal(t.startTime) + ", " + literal(t.shiftTime);
    }
    s += "};\n";
  }
  return s;
}

void SharedScope::forget(const std::string& read) {
  for (auto it = names.begin(); it != names.end();) {
    auto deps = reads.find(it->second);
    if (deps != reads.end() && deps->second.count(read)) {
      reads.erase(deps);
      it = names.erase(it);
    } else {
      ++it;
    }
  }
}

std::string TapePrinter::expression(const sym::Tape& tape, const sym::Instr& in,
                                    const std::vector<std::string>& slot) {
  const std::string a = slot[in.a];
  const std::string b = sym::arity(in.op) >= 2 || sym::isTableOp(in.op) ? slot[in.b] : "";
  const std::string c = sym::arity(in.op) >= 3 && !sym::isTableOp(in.op) ? slot[in.c] : "";
  const sym::OpInfo& info = sym::opInfo(in.op);
  if (sym::isCallOp(in.op)) {
    const sym::TapeCall& call = tape.calls().at(in.c);
    if (!functions_) {
      throw std::runtime_error("the function '" + call.fn->name +
                               "' runs at simulation time (its loops or recursion end on "
                               "time-varying values), and this printer has no functions; "
                               "simulate the model with 'pneumo simulate'");
    }
    std::vector<std::string> args;
    for (std::uint32_t arg : call.argSlots) args.push_back(slot[arg]);
    return functions_->call(call.fn.get(), args, call.output);
  }
  if (sym::isTableOp(in.op)) {
    const sym::Table* t = tape.tables().at(in.c).get();
    return "pneumo::rt::tableEval(" + tables_.name(t) + ", " + std::to_string(info.tableKernel) +
           ", " + a + ", " + (info.arity == 2 ? b : std::string("0.0")) + ")";
  }
  if (info.family == sym::OpFamily::Leaf) throw std::logic_error("codegen: leaf handled above");
  // The op's C++ spelling (the expression the interpreter evaluates, ops.h) with the operands
  // a, b, c replaced by their expressions.
  std::string e;
  const char* p = info.cpp;
  while (*p != '\0') {
    const bool startsName = std::isalpha(static_cast<unsigned char>(*p)) || *p == '_';
    if (!startsName) {
      // A number's digits, exponent letters included, are not names.
      const bool number = std::isdigit(static_cast<unsigned char>(*p)) != 0;
      do {
        e += *p++;
      } while (number && (std::isalnum(static_cast<unsigned char>(*p)) || *p == '.'));
      continue;
    }
    const char* end = p;
    while (std::isalnum(static_cast<unsigned char>(*end)) || *end == '_' || *end == ':') ++end;
    const std::string name(p, end);
    e += name == "a" ? a : name == "b" ? b : name == "c" ? c : name;
    p = end;
  }
  return e;
}

std::vector<std::string> TapePrinter::print(const sym::Tape& tape, const BankReader& read,
                                            std::string& out, const std::string& indent,
                                            SharedScope* shared) {
  // The current expression held by each work slot.
  std::vector<std::string> slot(tape.workSize());
  std::vector<std::string> outputs;
  if (!shared) {
    printRange(tape, 0, tape.instructions().size(), read, out, indent, slot);
    for (std::uint32_t s : tape.outputSlots()) outputs.push_back(slot[s]);
    return outputs;
  }
  // With a shared scope: the bank reads each slot's expression depends on.
  std::vector<std::set<std::string>> depends(tape.workSize());
  const std::vector<double>& constants = tape.constants();
  const auto& code = tape.instructions();
  for (std::size_t i = 0; i < code.size(); ++i) {
    const sym::Instr& in = code[i];
    if (in.op == Op::Const) {
      slot[in.dst] = literal(constants[in.a]);
      depends[in.dst].clear();
      continue;
    }
    if (in.op == Op::Symbol) {
      slot[in.dst] = read(in.b, in.c);
      depends[in.dst] = {slot[in.dst]};
      continue;
    }
    const std::string e = expression(tape, in, slot);
    std::set<std::string> deps = depends[in.a];
    if (sym::arity(in.op) >= 2 || sym::isTableOp(in.op))
      deps.insert(depends[in.b].begin(), depends[in.b].end());
    if (sym::arity(in.op) >= 3 && !sym::isTableOp(in.op))
      deps.insert(depends[in.c].begin(), depends[in.c].end());
    auto known = shared->names.find(e);
    if (known != shared->names.end()) {
      slot[in.dst] = known->second;
      depends[in.dst] = std::move(deps);
      continue;
    }
    const std::string name = shared->prefix + std::to_string(i);
    out += indent + "const double " + name + " = " + e + ";\n";
    shared->names[e] = name;
    shared->reads[name] = deps;
    slot[in.dst] = name;
    depends[in.dst] = std::move(deps);
  }
  for (std::uint32_t s : tape.outputSlots()) outputs.push_back(slot[s]);
  return outputs;
}

void TapePrinter::printRange(const sym::Tape& tape, std::size_t begin, std::size_t end,
                             const BankReader& read, std::string& out, const std::string& indent,
                             std::vector<std::string>& slot) {
  const std::vector<double>& constants = tape.constants();
  const auto& code = tape.instructions();
  for (std::size_t i = begin; i < end; ++i) {
    const sym::Instr& in = code[i];
    if (in.op == Op::Const) {
      slot[in.dst] = literal(constants[in.a]);
    } else if (in.op == Op::Symbol) {
      slot[in.dst] = read(in.b, in.c);
    } else {
      const std::string name = std::string("v").append(std::to_string(i));
      out += indent + "const double " + name + " = " + expression(tape, in, slot) + ";\n";
      slot[in.dst] = name;
    }
  }
}

}  // namespace pneumo::codegen
