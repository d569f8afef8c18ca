// Functions run at simulation time. A call whose algorithm cannot be unrolled into an
// expression (a while-loop or an if on time-varying values that a loop or recursion depends on)
// compiles the function, once per signature, into a sym::FunctionProgram: the algorithm is
// executed symbolically as for inlining, over symbols that stand for the program's slots, and
// where a loop or branch must be decided at run time, the frame's current values are stored
// into their slots (one parallel Assign step) and the loop or branch becomes jumps. The call's
// outputs are then call nodes of the graph (Graph::call), differentiated through the program's
// tangent program.
#include <algorithm>
#include <optional>

#include "engine/flatten/arrays.h"
#include "engine/flatten/function_frame.h"

namespace pneumo::flat::detail {

namespace {

using Step = sym::FunctionProgram::Step;

// True when the statements contain a break or return (which a branch compiled as jumps does
// not handle; such an if stays a merge of both branches).
bool endsPaths(const std::vector<lang::StatementPtr>& body) {
  for (const lang::StatementPtr& st : body) {
    if (st->kind == lang::StatementKind::Break || st->kind == lang::StatementKind::Return)
      return true;
    for (const auto& branch : st->branches) {
      if (endsPaths(branch)) return true;
    }
  }
  return false;
}

}  // namespace

std::uint32_t Flattener::newSlot() { return program_->nextSlot++; }

Ex Flattener::slotSymbol(std::uint32_t slot) { return model_.graph.symbol(kSlotBase + slot); }

// Stores every current value of the innermost frame into its slot, with the extra assignments,
// in one step (all values read before any slot is written); the frame then holds the slots.
void Flattener::flushFrame(std::vector<std::uint32_t> extraSlots, std::vector<Ex> extraValues) {
  FunctionFrame& f = *frame_;
  Step step;
  for (auto& [key, v] : f.env) {
    auto [it, added] = f.slots.try_emplace(key, 0);
    if (added) it->second = newSlot();
    const Ex s = slotSymbol(it->second);
    if (v.ex != s) {
      step.targets.push_back(it->second);
      step.values.push_back(v.ex);
      v.ex = s;
    }
  }
  for (std::size_t i = 0; i < extraSlots.size(); ++i) {
    step.targets.push_back(extraSlots[i]);
    step.values.push_back(extraValues[i]);
  }
  if (!step.targets.empty()) program_->steps.push_back(std::move(step));
}

// while c loop ... end while, decided at run time: the frame in slots, then
//   L: unless (running and c) goto E; body; running := alive after the body; goto L; E:
// A return in the body clears running and sets `returned`; a break clears running only.
void Flattener::compileWhile(const lang::Statement& st, Scope scope, Ex& alive) {
  sym::Graph& g = model_.graph;
  auto& steps = program_->steps;
  const std::uint32_t running = newSlot(), returned = newSlot();
  // The condition the loop runs under, when it is not known to hold.
  Ex guard = g.one();
  if (!g.isConst(alive)) {
    const std::uint32_t s = newSlot();
    flushFrame({running, returned, s}, {alive, g.zero(), alive});
    guard = slotSymbol(s);
  } else {
    flushFrame({running, returned}, {alive, g.zero()});
  }
  const std::size_t head = steps.size();
  Value c = translate(*st.conditions[0], scope);
  requireType(c, BaseType::Boolean, st.conditions[0]->loc, "a while-condition");
  const std::size_t test = steps.size();
  steps.push_back(
      Step{Step::Kind::JumpUnless, {}, {g.make(Op::And, slotSymbol(running), c.ex)}, 0});
  Ex bodyAlive = g.one(), broken = g.zero();
  execute(st.branches[0], scope, bodyAlive, &broken);
  const Ex returnedNow = g.make(Op::And, g.make(Op::Not, bodyAlive), g.make(Op::Not, broken));
  flushFrame({running, returned}, {bodyAlive, g.make(Op::Or, slotSymbol(returned), returnedNow)});
  steps.push_back(Step{Step::Kind::Jump, {}, {}, static_cast<std::uint32_t>(head)});
  steps[test].jump = static_cast<std::uint32_t>(steps.size());
  alive =
      g.isZero(returnedNow) ? guard : g.make(Op::And, guard, g.make(Op::Not, slotSymbol(returned)));
}

// if c1 then ... elseif c2 then ... else ... end if on time-varying conditions, as jumps (so a
// branch not taken costs nothing, and a recursion under a condition ends): the frame in slots,
// each branch run from the same slots, and every branch's values stored into them at its end.
// False (nothing done) when a branch has a break or return: the if is then merged.
bool Flattener::compileIf(const lang::Statement& st, Scope scope, Ex alive) {
  for (const auto& branch : st.branches) {
    if (endsPaths(branch)) return false;
  }
  sym::Graph& g = model_.graph;
  auto& steps = program_->steps;
  FunctionFrame& f = *frame_;
  Ex guard = g.one();
  if (!g.isConst(alive)) {
    const std::uint32_t s = newSlot();
    flushFrame({s}, {alive});
    guard = slotSymbol(s);
  } else {
    flushFrame();
  }
  const FieldValues entry = f.env;
  std::vector<std::size_t> toEnd;
  // What the branches leave: every variable in its slot.
  FieldValues merged = entry;
  auto branch = [&](const std::vector<lang::StatementPtr>& body) {
    f.env = entry;
    Ex a = g.one();
    execute(body, scope, a, nullptr);
    flushFrame();
    for (const auto& [key, v] : f.env) merged.emplace(key, v);
  };
  for (std::size_t i = 0; i < st.conditions.size(); ++i) {
    f.env = entry;
    Value c = translate(*st.conditions[i], scope);
    requireType(c, BaseType::Boolean, st.conditions[i]->loc, "an if-condition");
    const std::size_t test = steps.size();
    steps.push_back(Step{Step::Kind::JumpUnless, {}, {g.make(Op::And, guard, c.ex)}, 0});
    branch(st.branches[i]);
    toEnd.push_back(steps.size());
    steps.push_back(Step{Step::Kind::Jump, {}, {}, 0});
    steps[test].jump = static_cast<std::uint32_t>(steps.size());
  }
  if (st.branches.size() > st.conditions.size()) {
    const std::size_t test = steps.size();
    steps.push_back(Step{Step::Kind::JumpUnless, {}, {guard}, 0});
    branch(st.branches.back());
    steps[test].jump = static_cast<std::uint32_t>(steps.size());
  }
  for (std::size_t k : toEnd) steps[k].jump = static_cast<std::uint32_t>(steps.size());
  // (A path that did not assign a variable leaves its slot as it was.)
  f.env = std::move(merged);
  return true;
}

// assert(c, message, level) in a function run at simulation time: a slot, set to 1 when the
// program starts, that each pass through the assert ands with c (where the pass is alive). The
// slot becomes a program output, and each call from the model a model assertion on it, so it
// is checked where the model's own assertions are (at every output point).
void Flattener::compileAssert(const lang::Statement& st, Scope scope, Ex alive) {
  sym::Graph& g = model_.graph;
  const Expr& call = *st.lhs;
  if (call.args.size() > 3) throw ModelError(call.loc, "assert() takes a condition and a message");
  Value c = translate(*call.args[0], scope);
  requireType(c, BaseType::Boolean, call.args[0]->loc, "assert()");
  double known = 0;
  if (g.isConst(c.ex, &known) && known != 0) return;
  ProgramBuilder& b = *program_;
  auto [it, added] = b.assertOf.try_emplace(&st, b.asserts.size());
  if (added) {
    const Expr* msg = call.args.size() > 1 ? call.args[1].get() : nullptr;
    const Expr* level = call.args.size() > 2 ? call.args[2].get() : nullptr;
    for (const auto& na : call.namedArgs) {
      if (na.name == "message") msg = na.value.get();
      if (na.name == "level") level = na.value.get();
    }
    ProgramAssert pa;
    pa.slot = newSlot();
    pa.message = "assertion in a function failed";
    if (msg && msg->kind == ExprKind::String) pa.message = msg->text;
    pa.loc = st.loc;
    pa.warning = assertionLevelIsWarning(level);
    b.asserts.push_back(std::move(pa));
  }
  const Ex ok = slotSymbol(b.asserts[it->second].slot);
  const Ex holds =
      g.isConst(alive, &known) && known != 0 ? c.ex : g.make(Op::Or, g.make(Op::Not, alive), c.ex);
  b.steps.push_back(
      Step{Step::Kind::Assign, {b.asserts[it->second].slot}, {g.make(Op::And, ok, holds)}, 0});
}

// The call's outputs as call nodes of the function's program for this signature.
std::vector<LocalValue> Flattener::runtimeCall(const Expr& call, ClassDef* fn,
                                               const std::vector<std::optional<LocalValue>>& args,
                                               const std::string& where) {
  sym::Graph& g = model_.graph;
  const FunctionInfo& info = functionInfo(fn, call.loc);
  // The signature, the arguments the program takes (in order) and the inputs as the program
  // sees them: its input slots, or constants it is specialised for.
  std::string key = info.name;
  std::vector<Ex> actual;
  std::vector<std::optional<LocalValue>> symbolic(args.size());
  auto take = [&](Value& v) {
    double x = 0;
    if (v.type != BaseType::Real && g.isConst(v.ex, &x)) {
      key += "|=" + formatNumber(x);
      return;
    }
    key += "|s";
    actual.push_back(v.ex);
    v.ex = g.symbol(kSlotBase + static_cast<sym::SymbolId>(actual.size() - 1));
  };
  for (std::size_t k = 0; k < args.size(); ++k) {
    if (!args[k]) {
      key += "|default";
      continue;
    }
    LocalValue lv = *args[k];
    for (auto& [field, v] : lv.fields) {
      key += "|" + field;
      take(v);
    }
    if (lv.isArray) {
      key += "|" + sizeText(lv.array.dims);
      for (Value& v : lv.array.elems) take(v);
    }
    symbolic[k] = std::move(lv);
  }
  std::shared_ptr<CompiledFunction>& compiled = compiled_[key];
  if (!compiled) {
    compiled = std::make_shared<CompiledFunction>();
    compiled->program = std::make_shared<sym::FunctionProgram>();
    std::shared_ptr<CompiledFunction> keep = compiled;
    // The outputs' shapes when the declarations give them (scalars and records), so that a
    // recursive call can be made before the body is complete.
    bool declared = true;
    for (std::size_t k : info.outputs) declared = declared && info.vars[k].dims.empty();
    std::uint32_t index = 0;
    if (declared) {
      for (std::size_t k : info.outputs) {
        const FunctionVar& v = info.vars[k];
        LocalValue out;
        if (!v.record) out.fields[""] = Value{0, v.type, v.enumName};
        for (const auto& [field, t] : v.fields) out.fields[field] = Value{0, t, ""};
        // Numbered in the FieldValues' (sorted) order, the order the outputs are stored in.
        for (auto& [field, x] : out.fields) x.ex = static_cast<Ex>(index++);
        keep->outputs.push_back(std::move(out));
      }
      keep->shaped = true;
    }
    // Its inputs and (when declared) outputs are counted already, for the calls made in it.
    for (std::uint32_t i = 0; i < actual.size(); ++i) keep->program->inputSlots.push_back(i);
    keep->program->outputSlots.assign(index, 0);
    keep->program->name = info.name;
    ProgramBuilder builder;
    builder.nextSlot = static_cast<std::uint32_t>(actual.size());
    ProgramBuilder* saved = program_;
    program_ = &builder;
    struct Restore {
      ProgramBuilder*& slot;
      ProgramBuilder* saved;
      ~Restore() { slot = saved; }
    } restore{program_, saved};
    // Step 0 sets the asserts' slots to 1 (dropped when the function has none).
    builder.steps.push_back(Step{});
    std::vector<LocalValue> outs;
    try {
      outs = runFunction(call, fn, symbolic);
    } catch (const NotUnrollable& nu) {
      throw ModelError(nu.loc, "'" + info.name + "' runs at simulation time, which needs " +
                                   nu.what() +
                                   "; that is not supported yet in such functions (while-loops "
                                   "and if-statements are)");
    }
    // The outputs into their slots, the last step.
    Step last;
    std::vector<std::uint32_t> outputSlots;
    std::vector<LocalValue> shape;
    auto output = [&](const Value& v) {
      const std::uint32_t s = builder.nextSlot++;
      last.targets.push_back(s);
      last.values.push_back(v.ex);
      outputSlots.push_back(s);
      return Value{static_cast<Ex>(outputSlots.size() - 1), v.type, v.enumName};
    };
    for (const LocalValue& out : outs) {
      LocalValue sh;
      for (const auto& [field, v] : out.fields) sh.fields[field] = output(v);
      if (out.isArray) {
        sh.isArray = true;
        sh.array.dims = out.array.dims;
        for (const Value& v : out.array.elems) sh.array.elems.push_back(output(v));
      }
      shape.push_back(std::move(sh));
    }
    if (keep->shaped) {
      // The declared order (fields sorted as in a FieldValues) is the order used here too.
      for (std::size_t i = 0; i < shape.size(); ++i) {
        for (const auto& [field, v] : shape[i].fields) {
          if (!keep->outputs[i].fields.count(field) || keep->outputs[i].fields.at(field).ex != v.ex)
            throw ModelError(call.loc,
                             "'" + info.name + "': its outputs do not match their declarations");
        }
      }
    }
    keep->outputs = std::move(shape);
    keep->shaped = true;
    for (ProgramAssert pa : builder.asserts) {
      builder.steps[0].targets.push_back(pa.slot);
      builder.steps[0].values.push_back(g.one());
      pa.slot = static_cast<std::uint32_t>(output({slotSymbol(pa.slot), BaseType::Boolean, ""}).ex);
      keep->asserts.push_back(std::move(pa));
    }
    if (builder.asserts.empty()) {
      builder.steps.erase(builder.steps.begin());
      for (Step& st : builder.steps) {
        if (st.kind != Step::Kind::Assign) --st.jump;
      }
    }
    builder.steps.push_back(std::move(last));
    // The steps' expressions into the program's own graph, the slot symbols as its symbols.
    sym::FunctionProgram& prog = *keep->program;
    prog.name = info.name;
    std::vector<Ex> roots;
    for (const Step& st : builder.steps)
      roots.insert(roots.end(), st.values.begin(), st.values.end());
    std::vector<Ex> copied = sym::copyExpressions(g, roots, prog.graph, [&](sym::SymbolId s) {
      if (s < kSlotBase || s >= kSlotBase + builder.nextSlot) {
        throw ModelError(call.loc, "'" + info.name +
                                       "' runs at simulation time but reads a variable of the "
                                       "model; a function may read only its inputs");
      }
      return prog.graph.symbol(s - kSlotBase);
    });
    std::size_t next = 0;
    for (Step& st : builder.steps) {
      for (Ex& v : st.values) v = copied[next++];
    }
    prog.steps = std::move(builder.steps);
    prog.numSlots = builder.nextSlot;
    prog.inputSlots.clear();
    for (std::uint32_t i = 0; i < actual.size(); ++i) prog.inputSlots.push_back(i);
    prog.outputSlots = std::move(outputSlots);
    prog.graph.disownCallsOf(&prog);
    prog.finish();
  }
  if (!compiled->shaped) {
    throw ModelError(call.loc, "'" + info.name +
                                   "' calls itself at simulation time and has array outputs, "
                                   "which is not supported yet");
  }
  // The call's outputs: one call node per output value.
  std::vector<LocalValue> outs = compiled->outputs;
  // The argument list is made at the first output (as a single call would make it).
  std::optional<Ex> list;
  auto node = [&](Value& v) {
    if (!list) list = g.argumentList(actual);
    v.ex = g.callOnList(compiled->program, static_cast<std::uint32_t>(v.ex), actual.size(), *list);
  };
  for (LocalValue& out : outs) {
    for (auto& [field, v] : out.fields) node(v);
    for (Value& v : out.array.elems) node(v);
  }
  // Its asserts, checked as the model's own (a recursive call inside the program is not: its
  // asserts are not known while the program is built).
  if (!program_) {
    for (const ProgramAssert& pa : compiled->asserts) {
      const Ex holds = g.call(compiled->program, pa.slot, actual);
      const bool known =
          std::any_of(model_.assertions.begin(), model_.assertions.end(), [&](const Assertion& a) {
            return a.condition == holds && a.loc.file == pa.loc.file && a.loc.line == pa.loc.line &&
                   a.loc.col == pa.loc.col;
          });
      if (!known) model_.assertions.push_back({holds, pa.message, pa.loc, where, pa.warning});
    }
  }
  return outs;
}

}  // namespace pneumo::flat::detail
