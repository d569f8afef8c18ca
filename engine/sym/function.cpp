#include "engine/sym/function.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "engine/sym/table.h"

namespace pneumo::sym {

void FunctionProgram::finish() {
  tapes_.clear();
  tapes_.reserve(steps.size());
  const auto slotOf = [](SymbolId s) { return InputSlot{0, s}; };
  for (const Step& step : steps) {
    tapes_.push_back(step.kind == Step::Kind::Jump ? Tape()
                                                   : Tape::lower(graph, step.values, slotOf));
  }
  if (!native) code_.compile(*this, tapes_);
}

double FunctionProgram::evaluate(const double* args, std::uint32_t output) const {
  if (native) return evaluateNative(args, output);
  return code_.run(args, nullptr, output, kMaxSteps, kMaxDepth);
}

double FunctionProgram::evaluateGathered(const double* values, const std::uint32_t* index,
                                         std::uint32_t output) const {
  if (!native) return code_.run(values, index, output, kMaxSteps, kMaxDepth);
  thread_local std::vector<double> args;
  if (args.size() < numInputs()) args.resize(numInputs());
  for (std::size_t k = 0; k < numInputs(); ++k) args[k] = values[index[k]];
  return evaluateNative(args.data(), output);
}

std::shared_ptr<const FunctionProgram> FunctionProgram::tangent() const {
  if (tangent_) return tangent_;
  if (native) return nativeTangent();
  // Registered before it is built: a recursive function's tangent calls itself.
  auto t = std::make_shared<FunctionProgram>();
  tangent_ = t;
  t->name = "der(" + name + ")";
  t->graph = graph;
  const std::uint32_t n = numSlots;
  t->numSlots = 2 * n;
  t->inputSlots = inputSlots;
  for (std::uint32_t s : inputSlots) t->inputSlots.push_back(n + s);
  for (std::uint32_t s : outputSlots) t->outputSlots.push_back(n + s);
  Graph& g = t->graph;
  // The derivative of an expression of the slots along their tangents (slot n + s).
  const auto tangentOf = [&](Ex v) {
    Ex d = g.zero();
    for (SymbolId s : g.symbols(v)) {
      if (s >= n) continue;
      const Ex partial = g.diff(v, s);
      if (!g.isZero(partial)) d = g.add(d, g.mul(partial, g.symbol(n + s)));
    }
    return d;
  };
  for (const Step& step : steps) {
    Step ts = step;
    if (step.kind == Step::Kind::Assign) {
      for (std::size_t i = 0; i < step.targets.size(); ++i) {
        ts.targets.push_back(n + step.targets[i]);
        ts.values.push_back(tangentOf(step.values[i]));
      }
    }
    t->steps.push_back(std::move(ts));
  }
  t->graph.disownCallsOf(t.get());
  t->graph.disownCallsOf(this);
  t->finish();
  return t;
}

double FunctionProgram::evaluateNative(const double* args, std::uint32_t output) const {
  thread_local std::vector<double> outputs;
  if (outputs.size() < numOutputs()) outputs.resize(numOutputs());
  if (!native(args, outputs.data())) return std::numeric_limits<double>::quiet_NaN();
  return outputs[output];
}

// Native code has no expressions to differentiate: the tangent is the central difference
// (f(x + h dx) - f(x - h dx)) / 2h, h scaled to the arguments and to the direction.
std::shared_ptr<const FunctionProgram> FunctionProgram::nativeTangent() const {
  auto t = std::make_shared<FunctionProgram>();
  t->name = "der(" + name + ")";
  const std::size_t n = numInputs(), m = numOutputs();
  for (std::uint32_t k = 0; k < 2 * n; ++k) t->inputSlots.push_back(k);
  t->outputSlots = outputSlots;
  t->numSlots = static_cast<std::uint32_t>(std::max(2 * n, m));
  // Buffers of this tangent's own (a tangent of a tangent has others).
  t->native = [f = native, n, m, x = std::vector<double>(n), up = std::vector<double>(m),
               down = std::vector<double>(m)](const double* args, double* dy) mutable {
    double scale = 1.0, length = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      scale = std::max(scale, std::fabs(args[k]));
      length = std::max(length, std::fabs(args[n + k]));
    }
    if (length == 0.0) {
      std::fill(dy, dy + m, 0.0);
      return true;
    }
    const double h = std::cbrt(std::numeric_limits<double>::epsilon()) * scale / length;
    for (std::size_t k = 0; k < n; ++k) x[k] = args[k] + h * args[n + k];
    if (!f(x.data(), up.data())) return false;
    for (std::size_t k = 0; k < n; ++k) x[k] = args[k] - h * args[n + k];
    if (!f(x.data(), down.data())) return false;
    for (std::size_t i = 0; i < m; ++i) dy[i] = (up[i] - down[i]) / (2.0 * h);
    return true;
  };
  tangent_ = t;
  return t;
}

std::vector<Ex> copyExpressions(const Graph& src, std::span<const Ex> roots, Graph& dst,
                                const std::function<Ex(SymbolId)>& symbolOf) {
  std::unordered_map<Ex, Ex> image;
  std::unordered_map<std::uint32_t, std::uint32_t> tableOf;
  for (Ex x : src.topoOrder(roots)) {
    const Node& n = src.node(x);
    Ex r = 0;
    if (n.op == Op::Const) {
      r = dst.constant(n.value);
    } else if (n.op == Op::Symbol) {
      r = symbolOf(n.symbol);
    } else if (isTableOp(n.op)) {
      auto [it, added] = tableOf.try_emplace(n.symbol, 0);
      if (added) it->second = dst.addTable(src.table(n.symbol));
      r = dst.lookup(n.op, it->second, image.at(n.a), arity(n.op) == 2 ? image.at(n.b) : 0);
    } else if (isCallOp(n.op)) {
      std::vector<Ex> args;
      for (Ex node : src.callArgumentNodes(x)) args.push_back(image.at(src.node(node).a));
      const CallTarget& target = src.callTarget(n.symbol);
      r = dst.call(target.fn, target.output, args);
    } else if (arity(n.op) == 1) {
      r = dst.make(n.op, image.at(n.a));
    } else if (arity(n.op) == 2) {
      r = dst.make(n.op, image.at(n.a), image.at(n.b));
    } else {
      r = dst.ifElse(image.at(n.a), image.at(n.b), image.at(n.c));
    }
    image[x] = r;
  }
  std::vector<Ex> out;
  for (Ex e : roots) out.push_back(image.at(e));
  return out;
}

}  // namespace pneumo::sym
