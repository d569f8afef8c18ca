// The structure of one initialisation (initial_problem.h): which rows take part (start values or
// a steady state), matching, redundancy and determinacy errors, BLT blocks, the compact pattern
// and the notes naming rows and columns.
#include <algorithm>
#include <functional>
#include <span>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "engine/structure/blt.h"
#include "engine/structure/compiled_model.h"
#include "engine/structure/initial_problem.h"
#include "engine/structure/matching.h"
#include "engine/structure/pass_names.h"

namespace pneumo::structure {

namespace {

std::string clip(std::string text) {
  if (text.size() > 120) text = text.substr(0, 117) + "...";
  return text;
}

std::string equationText(const flat::Model& fm, const flat::Equation& e) {
  auto name = [&fm](SymbolId s) { return fm.symbolName(s); };
  return clip(fm.graph.toString(e.lhs, name) + " = " + fm.graph.toString(e.rhs, name));
}

std::string count(std::size_t n, const char* word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

// Finds an augmenting path from equation e and flips it; false when there is none.
bool augment(const Incidence& inc, Matching& m, int e, std::vector<int>& mark, int stamp) {
  struct Frame {
    int eq;
    std::size_t next;
    int via;  // column that led here (matched to eq before the flip)
  };
  std::vector<Frame> stack{{e, 0, -1}};
  while (!stack.empty()) {
    Frame& f = stack.back();
    if (f.next == inc.adj[f.eq].size()) {
      stack.pop_back();
      continue;
    }
    int c = inc.adj[f.eq][f.next++];
    if (mark[c] == stamp) continue;
    mark[c] = stamp;
    if (m.eqOfVar[c] >= 0) {
      stack.push_back({m.eqOfVar[c], 0, c});
      continue;
    }
    // Free column: every equation on the path takes the column below it.
    for (std::size_t i = stack.size(); i-- > 0;) {
      m.varOfEq[stack[i].eq] = c;
      m.eqOfVar[c] = stack[i].eq;
      c = stack[i].via;
    }
    ++m.size;
    return true;
  }
  return false;
}

}  // namespace

std::string initialColumnName(const CompiledModel& model, int column) {
  int n = model.pattern.n;
  if (column < n) return model.flat.variables[model.unknownVar[column]].name;
  if (column < 2 * n) return "der(" + model.flat.variables[model.unknownVar[column - n]].name + ")";
  return model.flat.variables[model.parameterVar[model.initial.slotOfColumn(n, column)]].name;
}

Note initialColumnNote(const CompiledModel& model, int column) {
  int n = model.pattern.n;
  if (column >= 2 * n) {
    const flat::Variable& v =
        model.flat.variables[model.parameterVar[model.initial.slotOfColumn(n, column)]];
    if (model.initial.isDiscreteColumn(n, column))
      return {v.loc, "'" + v.name + "': discrete variable '" + v.name + "' declared here"};
    return {v.loc, "parameter '" + v.name + "' (fixed = false) declared here"};
  }
  const flat::Variable& v = model.flat.variables[model.unknownVar[column % std::max(n, 1)]];
  std::string message = "'";
  message += initialColumnName(model, column);
  message += "': variable '" + v.name + "' declared here";
  return {v.loc, message};
}

// Rows: DAE residuals, initial residuals, then n start rows and n steady rows.
Note initialRowNote(const CompiledModel& model, int row) {
  const flat::Model& fm = model.flat;
  int n = model.pattern.n;
  int numRows = model.initial.numRows(n);
  if (row < n) {
    int origin =
        row < static_cast<int>(model.residualOrigin.size()) ? model.residualOrigin[row] : -1;
    if (origin < 0 || origin >= static_cast<int>(fm.equations.size())) {
      std::string message = "residual ";
      message += std::to_string(row + 1);
      message += " of the DAE (a derived equation)";
      return {fm.loc, message};
    }
    const flat::Equation& e = fm.equations[origin];
    std::string where = e.origin.empty() ? "" : " in " + e.origin;
    if (!e.kind.empty()) where += " (" + e.kind + ")";
    return {e.loc, "equation '" + equationText(fm, e) + "'" + where};
  }
  if (row < numRows) {
    const InitialResidual& r = model.initial.residuals[row - n];
    if (r.kind == InitialKind::Equation) {
      const flat::Equation& e = fm.initialEquations[r.index];
      return {e.loc, "initial equation '" + equationText(fm, e) + "'" +
                         (e.origin.empty() ? "" : " in " + e.origin)};
    }
    const flat::Variable& v = fm.variables[r.index];
    auto name = [&fm](SymbolId s) { return fm.symbolName(s); };
    std::string start = v.start ? fm.graph.toString(*v.start, name) : "0";
    return {v.loc, "'" + v.name + "' has fixed = true: " + v.name + " = " + clip(start) +
                       " (its start value)"};
  }
  int k = (row - numRows) % std::max(n, 1);
  const flat::Variable& v = fm.variables[model.unknownVar[k]];
  if (row - numRows < n) {
    return {
        v.loc,
        "state '" + v.name +
            "' has neither fixed = true nor an initial equation, so it starts at its start value"};
  }
  return {v.loc, "steady state (--init steady): der(" + v.name + ") = 0"};
}

InitialPattern initialPattern(const CompiledModel& model, const InitialStructure& st) {
  const InitialProblem& ip = model.initial;
  const int n = model.pattern.n;
  const int m = st.size();
  std::vector<int> rowPos(static_cast<std::size_t>(ip.numRows(n)), -1);
  std::vector<int> colPos(static_cast<std::size_t>(ip.numColumns(n)), -1);
  for (std::size_t i = 0; i < st.rows.size(); ++i) rowPos[st.rows[i]] = static_cast<int>(i);
  for (int j = 0; j < m; ++j) colPos[st.columns[j]] = j;
  struct Nz {
    int col, row, src;
  };
  std::vector<Nz> nz;
  for (std::size_t k = 0; k < ip.entryRow.size(); ++k) {
    int r = rowPos[ip.entryRow[k]], c = colPos[ip.entryCol[k]];
    if (r >= 0 && c >= 0) nz.push_back({c, r, static_cast<int>(k)});
  }
  int row = static_cast<int>(st.rows.size());
  for (int k : st.startRows) nz.push_back({colPos[k], row++, -1});
  for (int k : st.steadyRows) nz.push_back({colPos[n + k], row++, -1});
  std::sort(nz.begin(), nz.end(), [](const Nz& a, const Nz& b) {
    return a.col != b.col ? a.col < b.col : a.row < b.row;
  });
  InitialPattern p;
  p.colPtr.assign(static_cast<std::size_t>(m) + 1, 0);
  for (const Nz& e : nz) {
    ++p.colPtr[e.col + 1];
    p.rowIdx.push_back(e.row);
    p.colOf.push_back(e.col);
    p.source.push_back(e.src);
  }
  for (int j = 0; j < m; ++j) p.colPtr[j + 1] += p.colPtr[j];
  return p;
}

namespace {

// The over- or under-determined error for the rows of inc under maximum matching m.
ModelError determinacyError(const CompiledModel& model, const InitialStructure& st,
                            const Incidence& inc, const Matching& m,
                            const std::vector<int>& virtualRow, bool steady) {
  const flat::Model& fm = model.flat;
  const int n = model.pattern.n;
  // Competing equations and undetermined unknowns, with their source lines.
  DulmageMendelsohn dm = dulmageMendelsohn(inc, m);
  // Initial equations, start values and steady rows first: the DAE's own equations are context.
  for (std::vector<int>* list : {&dm.overEquations, &dm.underEquations}) {
    std::stable_partition(list->begin(), list->end(), [&](int e) { return virtualRow[e] >= n; });
  }
  auto columnList = [&](const std::vector<int>& cols) {
    std::string names;
    for (std::size_t k = 0; k < cols.size() && k < kMaxListed; ++k) {
      names += (k ? ", " : "") + initialColumnName(model, st.columns[cols[k]]);
    }
    if (cols.size() > kMaxListed) names += ", ...";
    return names;
  };
  bool over = !dm.overEquations.empty(), under = !dm.underVariables.empty();
  std::ostringstream msg;
  std::vector<Note> notes;
  msg << "the initialisation of model '" << fm.name << "' is "
      << (over && under ? "over- and under-determined"
          : over        ? "over-determined"
                        : "under-determined")
      << ": ";
  if (over) {
    if (dm.overVariables.empty()) {
      msg << count(dm.overEquations.size(), "equation")
          << (dm.overEquations.size() == 1 ? " involves" : " involve")
          << " no unknown of the initialisation (only parameters, constants or time)";
    } else {
      msg << count(dm.overEquations.size(), "equation") << " compete for "
          << count(dm.overVariables.size(), "unknown") << " (" << columnList(dm.overVariables)
          << ")";
    }
    for (std::size_t k = 0; k < dm.overEquations.size() && k < kMaxListed; ++k) {
      notes.push_back(initialRowNote(model, virtualRow[dm.overEquations[k]]));
    }
    if (dm.overEquations.size() > kMaxListed) {
      notes.push_back(
          {{}, "... and " + std::to_string(dm.overEquations.size() - kMaxListed) + " more"});
    }
  }
  if (under) {
    if (over) {
      msg << ", and ";
    } else {
      msg << count(inc.numEquations, "equation") << " for " << count(inc.numVariables, "unknown")
          << "; ";
    }
    std::size_t missing = dm.underVariables.size() - dm.underEquations.size();
    if (missing == dm.underVariables.size()) {
      msg << "nothing determines " << columnList(dm.underVariables);
    } else {
      msg << missing << (missing == 1 ? " more equation is" : " more equations are")
          << " needed to determine " << columnList(dm.underVariables);
    }
    for (std::size_t k = 0; k < dm.underVariables.size() && k < kMaxListed; ++k) {
      notes.push_back(initialColumnNote(model, st.columns[dm.underVariables[k]]));
    }
    for (std::size_t k = 0; k < dm.underEquations.size() && k < kMaxListed; ++k) {
      Note note = initialRowNote(model, virtualRow[dm.underEquations[k]]);
      note.message = "involved: " + note.message;
      notes.push_back(note);
    }
  }
  if (steady) msg << " (--init steady sets der(x) = 0 for every state)";
  if (over)
    msg << "; remove an initial equation, or set fixed = false on a start value that another "
           "equation already determines";
  if (under)
    msg << "; add an initial equation, give a start value with fixed = true, or make a parameter "
           "fixed = true";
  return ModelError(fm.loc, msg.str(), notes);
}

// The BLT blocks of the compact system (rows, start rows, steady rows) of a square structure.
// Rows are matched on their Jacobian entries; the order also follows what they read with a zero
// derivative (rowReads: a condition on a variable computed by another block).
std::vector<InitialStructure::Block> causalBlocks(const std::vector<std::vector<int>>& rowAdj,
                                                  const std::vector<std::vector<int>>& rowReads,
                                                  const InitialStructure& st,
                                                  const std::vector<int>& compact, int n) {
  Incidence inc;
  for (int r : st.rows) inc.adj.push_back(rowAdj[r]);
  for (int k : st.startRows) inc.adj.push_back({compact[k]});
  for (int k : st.steadyRows) inc.adj.push_back({compact[n + k]});
  inc.numEquations = static_cast<int>(inc.adj.size());
  inc.numVariables = st.size();
  Matching m = maximumMatching(inc);
  for (std::size_t i = 0; i < st.rows.size(); ++i) {
    const std::vector<int>& reads = rowReads[st.rows[i]];
    inc.adj[i].insert(inc.adj[i].end(), reads.begin(), reads.end());
  }
  std::vector<InitialStructure::Block> blocks;
  for (BltBlock& b : bltDecomposition(inc, m))
    blocks.push_back({std::move(b.equations), std::move(b.variables)});
  return blocks;
}

}  // namespace

InitialStructure analyzeInitial(const CompiledModel& model, bool steady) {
  const InitialProblem& ip = model.initial;
  if (!ip.unsupported.empty()) throw ModelError(ip.unsupportedLoc, ip.unsupported);
  const int n = model.pattern.n;
  const int numRows = ip.numRows(n);
  InitialStructure st;
  // Unknowns: y, the states' derivatives, the free parameters.
  std::vector<int> compact(static_cast<std::size_t>(ip.numColumns(n)), -1);
  auto addColumn = [&](int c) {
    compact[c] = static_cast<int>(st.columns.size());
    st.columns.push_back(c);
  };
  for (int k = 0; k < n; ++k) addColumn(k);
  for (int k = 0; k < n; ++k) {
    if (model.differential[k]) addColumn(n + k);
  }
  for (int c = 2 * n; c < ip.numColumns(n); ++c) addColumn(c);
  std::vector<std::vector<int>> rowAdj(numRows), rowReads(numRows);
  for (std::size_t k = 0; k < ip.entryRow.size(); ++k) {
    if (compact[ip.entryCol[k]] >= 0) rowAdj[ip.entryRow[k]].push_back(compact[ip.entryCol[k]]);
  }
  for (std::size_t k = 0; k < ip.readRow.size(); ++k) {
    if (compact[ip.readCol[k]] >= 0) rowReads[ip.readRow[k]].push_back(compact[ip.readCol[k]]);
  }
  // Mandatory rows: F, initial equations, fixed starts (not of states when steady), der(x) = 0.
  std::vector<bool> fixedState(n, false);
  std::vector<int> initialRows;
  for (std::size_t i = 0; i < ip.residuals.size(); ++i) {
    const InitialResidual& r = ip.residuals[i];
    if (steady && r.stateUnknown >= 0) continue;
    if (r.stateUnknown >= 0) fixedState[r.stateUnknown] = true;
    initialRows.push_back(n + static_cast<int>(i));
  }
  // Matched in priority order: the DAE, the steady rows, initial equations, fixed start values.
  // A row that finds no unknown left is structurally redundant with those before it.
  std::stable_partition(initialRows.begin(), initialRows.end(),
                        [&](int r) { return ip.residuals[r - n].kind == InitialKind::Equation; });
  Incidence inc;
  std::vector<int> virtualRow;  // equation of inc -> row in initialRowNote numbering
  for (int r = 0; r < n; ++r) {
    inc.adj.push_back(rowAdj[r]);
    virtualRow.push_back(r);
  }
  if (steady) {
    for (int k = 0; k < n; ++k) {
      if (!model.differential[k]) continue;
      st.steadyRows.push_back(k);
      inc.adj.push_back({compact[n + k]});
      virtualRow.push_back(numRows + n + k);
    }
  }
  inc.numEquations = static_cast<int>(inc.adj.size());
  inc.numVariables = static_cast<int>(st.columns.size());
  Matching m = maximumMatching(inc);
  std::vector<int> mark(st.columns.size(), -1);
  int stamp = 0;
  // Adds row `adj` to inc and augments; false (row removed again) when it finds no unknown.
  auto tryRow = [&](std::vector<int> adj, int virtualNumber, bool keepUnmatched) {
    inc.adj.push_back(std::move(adj));
    m.varOfEq.push_back(-1);
    ++inc.numEquations;
    virtualRow.push_back(virtualNumber);
    if (augment(inc, m, inc.numEquations - 1, mark, stamp++)) return true;
    if (!keepUnmatched) {
      inc.adj.pop_back();
      m.varOfEq.pop_back();
      --inc.numEquations;
      virtualRow.pop_back();
    }
    return false;
  };
  std::vector<int> unmatchedRows;
  for (int r : initialRows) {
    if (!tryRow(rowAdj[r], r, true)) unmatchedRows.push_back(r);
  }
  // Start values for states that nothing else fixes, as far as they are needed.
  if (!steady) {
    for (int k = 0; k < n && m.size < inc.numVariables; ++k) {
      if (!model.differential[k] || fixedState[k]) continue;
      if (tryRow({compact[k]}, numRows + k, false)) st.startRows.push_back(k);
    }
  }
  const bool regular = m.size == inc.numVariables;
  if (!regular || !unmatchedRows.empty()) {
    ModelError error = determinacyError(model, st, inc, m, virtualRow, steady);
    if (!regular) throw error;
    // Every unknown is determined without the unmatched rows: they are checked at the solution.
    st.redundantRows = unmatchedRows;
    st.redundantError = error.message();
    st.redundantNotes = error.notes();
  }
  // The kept rows in their system order.
  for (int r = 0; r < n; ++r) st.rows.push_back(r);
  for (std::size_t i = 0; i < ip.residuals.size(); ++i) {
    int r = n + static_cast<int>(i);
    if (std::find(initialRows.begin(), initialRows.end(), r) == initialRows.end()) continue;
    if (std::find(unmatchedRows.begin(), unmatchedRows.end(), r) != unmatchedRows.end()) continue;
    st.rows.push_back(r);
  }
  st.blocks = causalBlocks(rowAdj, rowReads, st, compact, n);
  return st;
}

}  // namespace pneumo::structure
