// The events in NAME_model.cpp: when-clauses, the event iteration and the projection after events.
#include <algorithm>
#include <stdexcept>

#include "codegen/code_text.h"
#include "codegen/generator.h"

namespace pneumo::codegen::detail {

std::string Generator::emitWhen() {
  const CompiledModel::Events& ev = cm_.events;
  std::string s =
      "// The when-clauses: a branch fires when one of its conditions became true since the "
      "last\n"
      "// event; only the first such branch of a clause. True when a value changed.\n";
  s += "inline bool Model::fireWhen(double t) {\n  (void)t;\n  bool changed = false;\n";
  int reinit = 0;
  for (std::size_t c = 0; c < ev.clauses.size(); ++c) {
    const flat::WhenClause& clause = fm_.whenClauses[c];
    s += "  // when-clause " + str(c) + " (" + commentSafe(clause.loc.str()) +
         (clause.origin.empty() ? "" : ", in " + commentSafe(clause.origin)) + ")\n";
    for (std::size_t b = 0; b < ev.clauses[c].size(); ++b) {
      const auto& branch = ev.clauses[c][b];
      std::string cond;
      for (int k = branch.firstCondition; k < branch.firstCondition + branch.numConditions; ++k) {
        cond += (cond.empty() ? "" : " || ") + std::string("(when_[") + str(k) +
                "] != 0.0 && mem_[" + str(k) + "] == 0.0)";
      }
      if (cond.empty()) cond = "false";
      s += std::string(b == 0 ? "  if (" : "  } else if (") + cond + ") {\n";
      // The actions share one scope: what an earlier action computed (the reference, sin and
      // cos of time) is reused until a value it read is assigned.
      SharedScope scope;
      int action = 0;
      for (const auto& a : branch.actions) {
        const std::string what = a.var >= 0 ? fm_.variables[a.var].name : std::string();
        scope.prefix = std::string("a").append(str(action++)).append("_v");
        switch (a.kind) {
          case flat::WhenAction::Kind::Assign: {
            s += "    // " + commentSafe(what) + " := ...\n";
            s += printTape(
                a.value, Banks{}, "    ",
                [&](std::size_t, const std::string& e) {
                  return "if (p_[" + str(a.slot) + "] != " + e + ") {\n      p_[" + str(a.slot) +
                         "] = " + e + ";\n      changed = true;\n    }";
                },
                &scope);
            const std::string written =
                reader(Banks{})(structure::kBankDiscreteState, static_cast<std::uint32_t>(a.slot));
            scope.forget(written);
            break;
          }
          case flat::WhenAction::Kind::Reinit:
            s += "    // reinit(" + commentSafe(what) + ", ...), applied after this round\n";
            s += printTape(
                a.value, Banks{}, "    ",
                [&](std::size_t, const std::string& e) {
                  return "reinitSlot_[numPendingReinits_] = " + str(a.slot) +
                         ";\n    reinitValue_[numPendingReinits_++] = " + e +
                         ";\n    changed = true;";
                },
                &scope);
            ++reinit;
            break;
          case flat::WhenAction::Kind::Assert:
            s += "    // assert(" + commentSafe(a.message) + ")\n";
            whenAssertMessages_.push_back(a.message);
            s += printTape(
                a.value, Banks{}, "    ",
                [&](std::size_t, const std::string& e) {
                  return "if (" + e +
                         " == 0.0 && error_ == Error::None) {\n      error_ = Error::Assertion;\n"
                         "      errorIndex_ = " +
                         str(fm_.assertions.size() + whenAssertMessages_.size()) + ";\n    }";
                },
                &scope);
            break;
          case flat::WhenAction::Kind::Terminate:
            s += "    // terminate(" + commentSafe(a.message) + ")\n    terminated_ = true;\n";
            break;
        }
      }
    }
    if (!ev.clauses[c].empty()) s += "  }\n";
  }
  s += "  return changed;\n}\n\n";
  return s;
}

std::string Generator::emitEvent() {
  std::string s;
  s += "// Event iteration at t_: pre() := values, relations, when-clauses, until nothing "
       "changes.\n"
       "// smp_ holds the samples due now. True when the continuous integration must restart.\n";
  s += "// relationsFresh: relLiteral_ already holds the relations at this instant's "
       "tRelations.\n";
  s += "inline bool Model::handleEvent(bool initial, bool relationsFresh) {\n";
  s += "  initial_ = initial ? 1.0 : 0.0;\n";
  s += "  // At an instant after the start, relations take the values just after it.\n";
  s += "  const double tRelations = initial ? t_ : t_ + " + literal(kTimeNudge) + " * h_;\n";
  s += "  bool restart = false, settled = false;\n";
  s += "  for (int it = 0; it < kMaxEventIterations && !settled; ++it) {\n";
  s += "    refreshPre();\n";
  if (relationsReadPre_) {
    s += "    (void)relationsFresh;\n    bool changed = updateRelations(tRelations);\n";
  } else {
    s += "    // The relations read no pre(): the values the caller computed stand in round 0.\n";
    s += "    bool changed = updateRelations(tRelations, it == 0 && relationsFresh);\n";
  }
  s += "    conditions(t_, when_);\n";
  s += "    // At the initial event the memory holds the conditions without initial() and "
       "samples.\n";
  s += "    if (initial && it == 0) {\n";
  s += "      double saved[kNumSamples > 0 ? kNumSamples : 1];\n";
  s += "      for (int k = 0; k < kNumSamples; ++k) {\n        saved[k] = smp_[k];\n        "
       "smp_[k] = 0.0;\n      }\n";
  s += "      initial_ = 0.0;\n      conditions(t_, mem_);\n      initial_ = 1.0;\n";
  s += "      for (int k = 0; k < kNumSamples; ++k) smp_[k] = saved[k];\n    }\n";
  s += "    numPendingReinits_ = 0;\n";
  s += "    changed = fireWhen(t_) || changed;\n";
  s += "    for (int c = 0; c < kNumConditions; ++c) mem_[c] = when_[c];\n";
  s += "    // reinit() takes effect after the round, so every value used the left limit.\n";
  s += "    for (int q = 0; q < numPendingReinits_; ++q) y_[reinitSlot_[q]] = reinitValue_[q];\n";
  s += "    restart = restart || changed;\n";
  s += "    settled = !changed;\n";
  if (!confirmRound_) {
    s += "    // The relations and when-conditions read no pre() and nothing the when-clauses "
         "assign or\n"
         "    // reinit: a second round would find them as they are and fire nothing, so only "
         "pre() follows.\n";
    s += "    if (changed && !initial) {\n      refreshPre();\n      settled = true;\n    }\n";
  }
  s += "  }\n";
  s += "  if (!settled && error_ == Error::None) error_ = Error::EventIteration;\n";
  s += "  // After the instant: samples and initial() are false again; remember the conditions.\n";
  s += "  for (int k = 0; k < kNumSamples; ++k) smp_[k] = 0.0;\n";
  s += "  initial_ = 0.0;\n";
  s += "  conditions(t_, mem_);\n";
  s += "  return restart;\n}\n\n";
  return s;
}

std::string Generator::emitProjection() {
  std::string s;
  s += "// After an event: y' of the states and the algebraic unknowns made consistent with the "
       "new\n"
       "// discrete state, the states held, by the fixed number of Newton iterations. The matrix "
       "is\n"
       "// dF/dy' in state columns and dF/dy in algebraic ones (from the Jacobian at cj = 0 and "
       "1).\n";
  s += "void Model::projectConsistent(int iterations) {\n";
  s += "  for (int it = 0; it < iterations && it < pneumo::rt::kMaxNewtonIterations; ++it) {\n";
  s += "    residual(t_, y_, yp_, res_);\n";
  s += "    jacobian(t_, y_, yp_, 0.0, jac0_);\n";
  s += "    jacobian(t_, y_, yp_, 1.0, jac1_);\n";
  s += "    for (int k = 0; k < kNumUnknowns; ++k) {\n";
  s += "      for (int q = kColPtr[k]; q < kColPtr[k + 1]; ++q) {\n";
  s += "        jac1_[q] = kDifferential[k] ? jac1_[q] - jac0_[q] : jac0_[q];\n      }\n";
  s += "    }\n";
  s += "    if (!projLu_.factor(jac1_)) return;\n";
  s += "    projLu_.solve(res_);\n";
  s += "    for (int k = 0; k < kNumUnknowns; ++k) {\n";
  s += "      if (kDifferential[k]) {\n        yp_[k] -= res_[k];\n      } else {\n        y_[k] "
       "-= res_[k];\n      }\n";
  s += "    }\n  }\n}\n\n";
  return s;
}

}  // namespace pneumo::codegen::detail
