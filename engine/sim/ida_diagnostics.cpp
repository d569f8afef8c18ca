// Failure messages of the IDA driver a user can act on: IDA's flag and text, the unknowns with
// the largest local errors, structural and numerical singularity, and a likely cause.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <utility>

#include "engine/lang/number_text.h"
#include "engine/sim/ida_impl.h"

namespace pneumo::sim {
namespace {

// Names listed in one part of a message.
constexpr std::size_t kMaxNamesListed = 5;

// IDA's name of a return flag (IDAGetReturnFlagName returns malloc'ed memory).
std::string idaFlagName(int flag) {
  char* name = IDAGetReturnFlagName(flag);
  std::string result = name != nullptr ? name : "IDA flag " + std::to_string(flag);
  std::free(name);
  return result;
}

// IDA's name of a linear-solver-interface return flag (also malloc'ed).
std::string idaLsFlagName(int flag) {
  char* name = IDAGetLinReturnFlagName(flag);
  std::string result = name != nullptr ? name : "IDALS flag " + std::to_string(flag);
  std::free(name);
  return result;
}

// Joins up to kMaxNamesListed items with ", ", noting how many more there are.
std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < kMaxNamesListed; ++i) {
    if (i > 0) out += ", ";
    out += names[i];
  }
  if (names.size() > kMaxNamesListed) {
    out += " and " + std::to_string(names.size() - kMaxNamesListed) + " more";
  }
  return out;
}

// Maximum matching of equations (rows) to unknowns (columns) of a pattern; fills the unknowns
// and equations left unmatched. Iterative augmenting paths, so deep models cannot overflow.
void structuralDeficiency(const SparsePattern& p, std::vector<int>& freeColumns,
                          std::vector<int>& freeRows) {
  const int n = p.n;
  std::vector<int> rowMatch(n, -1);
  std::vector<int> rowStamp(n, -1);
  // One frame per column on the current path: the column, its next entry, and the row that led
  // to it (-1 for the root).
  struct Frame {
    int column;
    int next;
    int via;
  };
  std::vector<Frame> path;
  for (int c = 0; c < n; ++c) {
    path.assign(1, Frame{c, p.colPtr[c], -1});
    bool augmented = false;
    while (!path.empty() && !augmented) {
      Frame& top = path.back();
      if (top.next >= p.colPtr[top.column + 1]) {
        path.pop_back();
        continue;
      }
      const int r = p.rowIdx[top.next++];
      if (rowStamp[r] == c) continue;
      rowStamp[r] = c;
      if (rowMatch[r] < 0) {
        // Flip the matching along the path: each row gets the column that discovered it.
        rowMatch[r] = path.back().column;
        for (std::size_t k = path.size() - 1; k > 0; --k) {
          rowMatch[path[k].via] = path[k - 1].column;
        }
        augmented = true;
      } else {
        const int next = rowMatch[r];
        path.push_back(Frame{next, p.colPtr[next], r});
      }
    }
    if (!augmented) freeColumns.push_back(c);
  }
  for (int r = 0; r < n; ++r) {
    if (rowMatch[r] < 0) freeRows.push_back(r);
  }
}

}  // namespace

SolverError::SolverError(std::string msg, double time, std::vector<int> stalledUnknowns)
    : std::runtime_error(std::move(msg)), time_(time), stalled_(std::move(stalledUnknowns)) {}

void IdaSolver::Impl::checkSetup(int flag, const char* call) const {
  if (flag >= 0) return;
  std::string msg = "could not set up IDA (" + std::string(call) + "): " + idaFlagName(flag);
  if (!lastIdaMessage.empty()) msg += " (" + lastIdaMessage + ")";
  throw SolverError(msg, t);
}

void IdaSolver::Impl::checkLsSetup(int flag, const char* call) const {
  if (flag >= 0) return;
  std::string msg = "could not set up IDA (" + std::string(call) + "): " + idaLsFlagName(flag);
  if (!lastIdaMessage.empty()) msg += " (" + lastIdaMessage + ")";
  throw SolverError(msg, t);
}

std::string IdaSolver::Impl::equationText(int row) const {
  // The unknowns appearing in the equation, from the pattern.
  std::vector<std::string> names;
  for (int j = 0; j < n; ++j) {
    for (int k = pattern.colPtr[j]; k < pattern.colPtr[j + 1]; ++k) {
      if (pattern.rowIdx[k] == row) {
        names.push_back(system.variableName(j));
        break;
      }
    }
  }
  const std::string source = system.equationDescription(row);
  std::string text = source.empty() ? "equation " + std::to_string(row) : "equation " + source;
  if (!names.empty()) text += " (involving " + joinNames(names) + ")";
  return text;
}

std::vector<double> IdaSolver::Impl::weightedLocalErrors() const {
  VectorPtr ele(N_VClone(yy.get()));
  VectorPtr ewt(N_VClone(yy.get()));
  if (!ele || !ewt) return {};
  if (IDAGetEstLocalErrors(mem.get(), ele.get()) != IDA_SUCCESS) return {};
  if (IDAGetErrWeights(mem.get(), ewt.get()) != IDA_SUCCESS) return {};
  const double* e = N_VGetArrayPointer(ele.get());
  const double* w = N_VGetArrayPointer(ewt.get());
  // NaN ranks first since it is the most telling.
  std::vector<double> weighted(n);
  for (int i = 0; i < n; ++i) {
    const double v = std::abs(e[i] * w[i]);
    weighted[i] = std::isnan(v) ? std::numeric_limits<double>::infinity() : v;
  }
  return weighted;
}

std::vector<int> IdaSolver::Impl::rankedByLocalError(const std::vector<double>& weighted) const {
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (weighted.size() != order.size()) return order;
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return weighted[a] > weighted[b]; });
  return order;
}

std::string IdaSolver::Impl::largestLocalErrors() const {
  const std::vector<double> weighted = weightedLocalErrors();
  if (weighted.empty()) return "";
  const double* y = N_VGetArrayPointer(yy.get());
  const std::vector<int> order = rankedByLocalError(weighted);
  const auto count = std::min<std::size_t>(3, order.size());
  std::string out;
  for (std::size_t k = 0; k < count; ++k) {
    const int i = order[k];
    // Zero estimates (e.g. after a failed residual) say nothing.
    if (!(weighted[i] > 0.0)) break;
    if (k > 0) out += ", ";
    out += system.variableName(i) + " (value " + lang::shortNumber(y[i]) + ", weighted error " +
           lang::shortNumber(weighted[i]) + ")";
  }
  return out;
}

std::string IdaSolver::Impl::singularCause() const {
  std::string cause = "the Jacobian is singular: check for a variable that no equation determines";
  // A structural defect names the unknowns and equations directly.
  std::vector<int> freeColumns;
  std::vector<int> freeRows;
  structuralDeficiency(pattern, freeColumns, freeRows);
  if (!freeColumns.empty()) {
    std::vector<std::string> names;
    for (int c : freeColumns) names.push_back(system.variableName(c));
    std::vector<std::string> rows;
    for (int r : freeRows) rows.push_back(equationText(r));
    return cause + " (structurally singular: no equation is left to determine " + joinNames(names) +
           ", while " + joinNames(rows) + (rows.size() == 1 ? " has" : " have") +
           " no unknown of its own left)";
  }
  // Otherwise KLU's first zero pivot points at an unknown.
  const auto* common = SUNLinSol_KLUGetCommon(ls.get());
  if (common->status == KLU_SINGULAR && common->singular_col >= 0 && common->singular_col < n) {
    cause += " (numerically singular here; the factorization found no pivot for " +
             system.variableName(static_cast<int>(common->singular_col)) + ")";
  } else {
    cause += " (numerically singular here)";
  }
  return cause + ", or for an equation whose dependence on the unknowns vanishes at this point";
}

std::string IdaSolver::Impl::likelyCause(int flag, double tt, bool initial) const {
  // Causes the callbacks observed come first; several may apply.
  std::vector<std::string> causes;
  long linFlag = 0;
  if (IDAGetLastLinFlag(mem.get(), &linFlag) != IDALS_SUCCESS) linFlag = 0;
  if (flag == IDA_LSETUP_FAIL || flag == IDA_LSOLVE_FAIL || linFlag != 0) {
    causes.push_back(singularCause());
  }
  if (nonFiniteResidual) {
    causes.push_back(
        "a residual evaluated to NaN or Inf (division by zero, sqrt or log of a negative "
        "number?): " +
        equationText(nonFiniteEquation) + " at t = " + timeText(nonFiniteTime));
  }
  if (nonFiniteJacobian) {
    causes.push_back("the Jacobian entry of " + equationText(nonFiniteRow) + " with respect to " +
                     system.variableName(nonFiniteColumn) +
                     " evaluated to NaN or Inf at t = " + timeText(nonFiniteJacobianTime));
  }
  if (!causes.empty()) {
    std::string out = causes.front();
    for (std::size_t i = 1; i < causes.size(); ++i) out += "; also " + causes[i];
    return out;
  }
  const std::string near = " near t = " + timeText(tt);
  switch (flag) {
    case IDA_TOO_MUCH_WORK: {
      // A collapsed step size points at a discontinuity or singularity, not at a long run.
      double h = 0.0;
      if (IDAGetCurrentStep(mem.get(), &h) != IDA_SUCCESS) h = 0.0;
      const double span = std::max(std::abs(callTarget - callStart), std::abs(tt));
      const std::string steps = "more than " + std::to_string(options.maxSteps) +
                                " steps were needed before the next output time";
      if (warningsInCall > 0 || std::abs(h) <= 1e-12 * span) {
        return steps + " because the step size collapsed to h = " + lang::shortNumber(h) +
               ": the model may have a singularity or a discontinuity not handled as an "
               "event" +
               near;
      }
      return steps + " (last step size h = " + lang::shortNumber(h) +
             "): the model may chatter, oscillate fast or be very stiff" + near +
             "; if it is just a long interval, request outputs more often or raise the step "
             "limit";
    }
    case IDA_TOO_MUCH_ACC:
      return "the tolerances are too tight for double precision" + near +
             ": loosen the relative or absolute tolerance";
    case IDA_ERR_FAIL:
      return "the step size fell below the minimum: the model may have a singularity or a "
             "discontinuity not handled as an event" +
             near;
    case IDA_CONV_FAIL:
    case IDA_NLS_FAIL:
      if (initial) {
        return "Newton's method did not converge: the start values may be too far from a "
               "consistent solution (give better start values for the algebraic variables), or "
               "the DAE may be of higher index";
      }
      return "Newton's method failed to converge even with tiny steps: the model may have a "
             "singularity or a discontinuity not handled as an event" +
             near + ", or its Jacobian may be wrong";
    case IDA_LINESEARCH_FAIL:
      return "the line search could not reduce the residuals: the start values are too far from "
             "a consistent solution; give better start values for the algebraic variables";
    case IDA_NO_RECOVERY:
      return "the residual or Jacobian kept failing recoverably while searching for consistent "
             "values; check the start values";
    case IDA_BAD_EWT:
      return "an error weight became non-positive: an unknown became NaN or Inf, or an absolute "
             "tolerance is zero for an unknown that is zero";
    case IDA_RES_FAIL:
    case IDA_REP_RES_ERR:
    case IDA_FIRST_RES_FAIL:
      return "the residual function failed repeatedly";
    case IDA_ILL_INPUT:
    case IDA_BAD_T:
      return "an input to the solver was rejected (see IDA's message)";
    default:
      return "an internal solver failure (see IDA's message)";
  }
}

void IdaSolver::Impl::fail(int flag, double tt, bool initial) const {
  std::string msg = initial ? "could not find consistent initial values at t = " + timeText(tt)
                            : "IDA failed at t = " + timeText(tt);
  msg += ": " + idaFlagName(flag);
  if (!lastIdaMessage.empty()) msg += " (" + lastIdaMessage + ")";
  // The local errors tell which unknowns limit the step, unless the linear solver failed.
  long linFlag = 0;
  if (IDAGetLastLinFlag(mem.get(), &linFlag) != IDALS_SUCCESS) linFlag = 0;
  if (!initial && linFlag == 0 &&
      (flag == IDA_ERR_FAIL || flag == IDA_CONV_FAIL || flag == IDA_TOO_MUCH_WORK ||
       flag == IDA_TOO_MUCH_ACC)) {
    const std::string errors = largestLocalErrors();
    if (!errors.empty()) msg += "; largest local errors: " + errors;
  }
  msg += "; likely cause: " + likelyCause(flag, tt, initial);
  // A collapsed step may be a solution branch of the algebraic unknowns that ended: the caller
  // may look for another one (Run::jumpAlgebraic).
  std::vector<int> stalled;
  if (!initial && (flag == IDA_CONV_FAIL || flag == IDA_ERR_FAIL))
    stalled = rankedByLocalError(weightedLocalErrors());
  throw SolverError(msg, tt, std::move(stalled));
}

}  // namespace pneumo::sim
