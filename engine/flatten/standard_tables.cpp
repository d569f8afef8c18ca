// The Modelica Standard Tables run natively (pneumo compiles no C): the external objects
// ExternalCombiTimeTable and ExternalCombiTable1D are made here from their constructor's
// arguments (the table inline or from a text file in the MSL's "#1" format), and the
// ModelicaStandardTables_* functions the blocks call become table lookups of the expression
// graph (ops StdTable..StdTableNextEvent, evaluated by runtime/tape_ops.h), with exact
// derivatives. An external object is an Integer handle in the flattened model.
#include <algorithm>
#include <cctype>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "engine/flatten/flattener.h"
#include "engine/flatten/function_frame.h"
#include "engine/lang/csv_table.h"
#include "engine/lang/input_file.h"
#include "engine/sym/table.h"

namespace pneumo::flat::detail {

namespace {

// The constructor C functions implemented here, by the external object they make.
const std::map<std::string, bool> kTableConstructors = {
    {"ModelicaStandardTables_CombiTimeTable_init2", true},
    {"ModelicaStandardTables_CombiTable1D_init2", false}};

// Slopes at the breakpoints for the cubic smoothnesses (Modelica.Blocks.Types.Smoothness):
// 2 Akima, 4 Fritsch-Butland, 5 Steffen.
std::vector<double> hermiteSlopes(const std::vector<double>& x, const std::vector<double>& y,
                                  int smoothness) {
  const std::size_t n = x.size();
  std::vector<double> h(n - 1), m(n - 1), d(n);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h[i] = x[i + 1] - x[i];
    m[i] = (y[i + 1] - y[i]) / h[i];
  }
  if (n == 2) return {m[0], m[0]};
  auto sign = [](double v) { return v > 0.0 ? 1.0 : v < 0.0 ? -1.0 : 0.0; };
  if (smoothness == 2) {
    // Akima: secants extended by two on each side (parabolic end condition).
    std::vector<double> s(n + 3);
    for (std::size_t i = 0; i + 1 < n; ++i) s[i + 2] = m[i];
    s[1] = 2.0 * s[2] - s[3];
    s[0] = 2.0 * s[1] - s[2];
    s[n + 1] = 2.0 * s[n] - s[n - 1];
    s[n + 2] = 2.0 * s[n + 1] - s[n];
    for (std::size_t i = 0; i < n; ++i) {
      // Point i lies between secants s[i+1] (left) and s[i+2] (right).
      const double w1 = std::fabs(s[i + 3] - s[i + 2]), w2 = std::fabs(s[i + 1] - s[i]);
      d[i] =
          w1 + w2 > 0.0 ? (w1 * s[i + 1] + w2 * s[i + 2]) / (w1 + w2) : 0.5 * (s[i + 1] + s[i + 2]);
    }
    return d;
  }
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double ml = m[i - 1], mr = m[i], hl = h[i - 1], hr = h[i];
    if (smoothness == 4) {
      // Fritsch-Butland: a weighted harmonic mean of the secants, 0 at an extremum.
      d[i] = ml * mr <= 0.0 ? 0.0 : 3.0 * (hl + hr) / ((2.0 * hr + hl) / ml + (hr + 2.0 * hl) / mr);
    } else {
      // Steffen: the parabola's slope, limited to keep the segments monotone.
      const double p = (ml * hr + mr * hl) / (hl + hr);
      d[i] = (sign(ml) + sign(mr)) * std::min({std::fabs(ml), std::fabs(mr), 0.5 * std::fabs(p)});
    }
  }
  // The ends: the three-point slope, limited to the monotone range.
  auto end = [&](double h0, double h1, double m0, double m1) {
    const double p = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
    if (p * m0 <= 0.0) return 0.0;
    if (smoothness == 4 && m0 * m1 <= 0.0 && std::fabs(p) > 3.0 * std::fabs(m0)) return 3.0 * m0;
    if (smoothness == 5 && std::fabs(p) > 2.0 * std::fabs(m0)) return 2.0 * m0;
    return p;
  };
  d[0] = end(h[0], h[1], m[0], m[1]);
  d[n - 1] = end(h[n - 2], h[n - 3], m[n - 2], m[n - 3]);
  return d;
}

}  // namespace

// The text file format of the MSL tables: "#1", then "double name(rows, columns)" and the rows,
// numbers separated by blanks, tabs, commas or semicolons; '#' starts a comment.
std::vector<std::vector<double>> Flattener::readTableFile(const std::string& path,
                                                          const std::string& name,
                                                          const SourceLoc& loc) {
  if (path.size() > 4 && path.compare(path.size() - 4, 4, ".mat") == 0) {
    throw ModelError(loc, "the table file '" + path +
                              "' is a MATLAB file, which pneumo does not read: save the table as "
                              "text ('#1', then 'double " +
                              name + "(rows, columns)' and the rows)");
  }
  std::string text;
  try {
    text = lang::readInputFile(path, "a table file");
  } catch (const lang::ModelError& e) {
    throw ModelError(loc, "cannot open the table file '" + path + "': " + e.message());
  }
  std::istringstream in(text);
  std::string line;
  int lineNo = 0;
  bool headerSeen = false;
  long rows = -1, cols = -1;
  std::vector<std::vector<double>> out;
  auto fail = [&](const std::string& what) {
    throw ModelError(loc, path + ":" + std::to_string(lineNo) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++lineNo;
    line = line.substr(0, line.find('#', lineNo == 1 ? 2 : 0));
    if (lineNo == 1) {
      if (line.rfind("#1", 0) != 0) fail("a table file starts with the line '#1'");
      headerSeen = true;
      continue;
    }
    std::istringstream words(line);
    std::string first;
    if (!(words >> first)) continue;
    if (first == "double" || first == "float") {
      if (rows >= 0 && static_cast<long>(out.size()) == rows) break;  // the next matrix
      std::string decl;
      std::getline(words, decl);
      decl.erase(std::remove_if(decl.begin(), decl.end(),
                                [](char c) { return std::isspace(static_cast<unsigned char>(c)); }),
                 decl.end());
      const std::size_t open = decl.find('(');
      if (open == std::string::npos ||
          std::sscanf(decl.c_str() + open, "(%ld,%ld)", &rows, &cols) != 2) {
        fail("expected 'double name(rows, columns)'");
      }
      if (decl.substr(0, open) != name) {
        rows = -1;  // another matrix: skip its rows
        cols = -2;
      }
      continue;
    }
    if (cols == -2 || rows < 0) continue;
    std::replace_if(
        line.begin(), line.end(),
        [](char c) { return c == ',' || c == ';' || c == '\t' || c == '\r'; }, ' ');
    std::vector<double> row;
    std::istringstream nums(line);
    std::string w;
    while (nums >> w) {
      double v = 0.0;
      if (!lang::parseFiniteNumber(w, v)) fail("'" + w + "' is not a number");
      row.push_back(v);
    }
    if (static_cast<long>(row.size()) != cols) {
      fail("the row has " + std::to_string(row.size()) + " numbers, the matrix '" + name +
           "' declares " + std::to_string(cols) + " columns");
    }
    if (static_cast<long>(out.size()) < rows) out.push_back(std::move(row));
  }
  if (!headerSeen || out.empty()) {
    throw ModelError(loc, "the table file '" + path + "' has no matrix named '" + name +
                              "' (declared as 'double " + name + "(rows, columns)')");
  }
  if (static_cast<long>(out.size()) != rows) {
    throw ModelError(loc, "the table '" + name + "' in '" + path + "' declares " +
                              std::to_string(rows) + " rows and has " + std::to_string(out.size()));
  }
  return out;
}

}  // namespace pneumo::flat::detail

namespace pneumo::flat {

bool Library::nativeExternalObject(const lang::ClassDef& cls) {
  for (const lang::ExtendsClause& ext : cls.extends) {
    if (ext.base.str() != "ExternalObject") continue;
    for (const lang::ClassPtr& c : cls.classes) {
      if (c->name == "constructor" && c->external &&
          detail::kTableConstructors.count(c->external->functionName))
        return true;
    }
  }
  return false;
}

}  // namespace pneumo::flat

namespace pneumo::flat::detail {

// ExternalCombiTimeTable(...) or ExternalCombiTable1D(...): the table, made now.
Value Flattener::externalObjectCall(const Expr& e, Scope scope, ClassDef* cls) {
  ClassDef* ctor = nullptr;
  for (const lang::ClassPtr& c : cls->classes) {
    if (c->name == "constructor") ctor = c.get();
  }
  const FunctionInfo& info = functionInfo(ctor, e.loc);
  const bool timeTable = kTableConstructors.at(ctor->external->functionName);
  const std::string name = Library::fullName(cls);
  // The arguments by input name (defaults from the constructor).
  std::map<std::string, std::pair<const Expr*, Scope>> arg;
  if (e.args.size() > info.inputs.size())
    throw ModelError(e.loc, "'" + name + "' takes " + std::to_string(info.inputs.size()) +
                                " arguments, found " + std::to_string(e.args.size()));
  for (std::size_t i = 0; i < e.args.size(); ++i)
    arg[info.vars[info.inputs[i]].name] = {e.args[i].get(), scope};
  for (const lang::NamedArg& na : e.namedArgs) arg[na.name] = {na.value.get(), scope};
  for (std::size_t k : info.inputs) {
    const FunctionVar& v = info.vars[k];
    if (!arg.count(v.name) && v.binding)
      arg[v.name] = {v.binding.get(), Scope{nullptr, v.declaredIn}};
    if (!arg.count(v.name))
      throw ModelError(e.loc, "missing input '" + v.name + "' of '" + name + "'");
  }
  auto number = [&](const std::string& input) {
    auto [x, s] = arg.at(input);
    Value v = translate(*x, s);
    return evaluateStructural(v.ex, x->loc, "the input '" + input + "' of '" + name + "'");
  };
  auto numbers = [&](const std::string& input, std::vector<int>* dims) {
    auto [x, s] = arg.at(input);
    ArrayValue a = translateArray(*x, s);
    std::vector<double> out;
    for (const Value& v : a.elems)
      out.push_back(
          evaluateStructural(v.ex, x->loc, "the input '" + input + "' of '" + name + "'"));
    *dims = a.dims;
    return out;
  };
  StandardTable t;
  t.timeTable = timeTable;
  t.loc = e.loc;
  const std::string tableName =
      stringValue(*arg.at("tableName").first, arg.at("tableName").second).first;
  const std::string fileName =
      stringValue(*arg.at("fileName").first, arg.at("fileName").second).first;
  std::vector<std::vector<double>> rows;
  if (tableName != "NoName" && !tableName.empty()) {
    if (fileName == "NoName" || fileName.empty()) {
      throw ModelError(e.loc, "the table '" + tableName + "' of '" + scope.inst->path +
                                  "' is to be read from a file, but no fileName is given");
    }
    rows = readTableFile(resolveFile(fileName, arg.at("fileName").first->loc), tableName, e.loc);
  } else {
    std::vector<int> dims;
    std::vector<double> flat = numbers("table", &dims);
    if (dims.size() != 2 || dims[0] == 0 || dims[1] == 0)
      throw ModelError(arg.at("table").first->loc, "the table of '" + scope.inst->path +
                                                       "' is empty: give table = [x, y1, ...]");
    for (int r = 0; r < dims[0]; ++r)
      rows.emplace_back(flat.begin() + r * dims[1], flat.begin() + (r + 1) * dims[1]);
  }
  std::vector<int> colDims;
  for (double c : numbers("columns", &colDims)) t.columns.push_back(static_cast<int>(c));
  t.smoothness = static_cast<int>(number("smoothness"));
  t.extrapolation = static_cast<int>(number("extrapolation"));
  if (timeTable) {
    t.startTime = number("startTime");
    t.shiftTime = number("shiftTime");
    t.timeEvents = static_cast<int>(number("timeEvents"));
  }
  const std::size_t width = rows[0].size();
  for (int c : t.columns) {
    if (c < 2 || static_cast<std::size_t>(c) > width) {
      throw ModelError(e.loc, "column " + std::to_string(c) + " of the table of '" +
                                  scope.inst->path + "' does not exist: the table has " +
                                  std::to_string(width) + " columns, the first holds " +
                                  (timeTable ? "time" : "the abscissa"));
    }
  }
  const bool cubic = t.smoothness == 2 || t.smoothness == 4 || t.smoothness == 5;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (r > 0 && (rows[r][0] < rows[r - 1][0] || (cubic && rows[r][0] == rows[r - 1][0]))) {
      throw ModelError(e.loc, "the first column of the table of '" + scope.inst->path +
                                  "' must be " + (cubic ? "strictly increasing" : "increasing") +
                                  ", but row " + std::to_string(r + 1) + " has " +
                                  std::to_string(rows[r][0]) + " after " +
                                  std::to_string(rows[r - 1][0]) +
                                  (cubic ? " (repeated points are allowed only for linear and "
                                           "constant segments)"
                                         : ""));
    }
    t.x.push_back(rows[r][0]);
  }
  t.rows = std::move(rows);
  t.label = scope.inst->path;
  standardTables_.push_back(std::move(t));
  return {model_.graph.constant(static_cast<double>(standardTables_.size())), BaseType::Integer,
          ""};
}

// The graph table of column icol (1-based, as the blocks count their outputs) of table handle.
std::uint32_t Flattener::standardColumn(double handle, double icol, const SourceLoc& loc) {
  const std::size_t h = static_cast<std::size_t>(handle);
  if (h < 1 || h > standardTables_.size())
    throw ModelError(loc, "the table object is not one made by its constructor");
  StandardTable& t = standardTables_[h - 1];
  const int k = static_cast<int>(icol);
  if (k < 1 || k > static_cast<int>(t.columns.size())) {
    throw ModelError(loc, "output " + std::to_string(k) + " of the table of '" + t.label +
                              "' does not exist: columns has " + std::to_string(t.columns.size()) +
                              " entries");
  }
  if (auto it = t.graphTables.find(k); it != t.graphTables.end()) return it->second;
  sym::Table col;
  col.label = t.label + " column " + std::to_string(t.columns[k - 1]);
  col.standard = true;
  col.x = t.x;
  for (const std::vector<double>& row : t.rows) col.y.push_back(row[t.columns[k - 1] - 1]);
  col.smoothness = t.smoothness;
  col.extrapolation = t.extrapolation;
  col.timeEvents = t.timeEvents;
  if (t.timeTable) {
    col.startTime = t.startTime;
    col.shiftTime = t.shiftTime;
  }
  if ((t.smoothness == 2 || t.smoothness == 4 || t.smoothness == 5) && col.x.size() >= 2)
    col.d = hermiteSlopes(col.x, col.y, t.smoothness);
  const std::uint32_t id = model_.graph.addTable(std::move(col));
  t.graphTables[k] = id;
  return id;
}

// A ModelicaStandardTables_* function the MSL calls: its value as a table lookup, assigned to
// the function's output. False for a C function not implemented here.
bool Flattener::nativeExternal(const FunctionInfo& info, const std::string& cName,
                               const Expr& call) {
  const std::string prefix = "ModelicaStandardTables_";
  if (cName.rfind(prefix, 0) != 0) return false;
  const std::string fn = cName.substr(prefix.size());
  const lang::ExternalDecl& ext = *info.external;
  sym::Graph& g = model_.graph;
  std::vector<Ex> a;
  for (const ExprPtr& x : ext.args) a.push_back(translate(*x, Scope{nullptr, info.cls}).ex);
  auto constArg = [&](std::size_t i) {
    double v = 0.0;
    if (i >= a.size() || !g.isConst(a[i], &v))
      throw ModelError(call.loc, "'" + info.name +
                                     "': the table object and the column must be "
                                     "known when the model is translated");
    return v;
  };
  auto column = [&]() { return standardColumn(constArg(0), constArg(1), call.loc); };
  const Ex never = g.constant(DBL_MAX);
  Ex out = 0;
  const bool time = fn.rfind("CombiTimeTable_", 0) == 0;
  const bool oneD = fn.rfind("CombiTable1D_", 0) == 0;
  if (!time && !oneD) return false;
  const std::string what = fn.substr(fn.find('_') + 1);
  if (what == "getValue") {
    out = g.lookup(Op::StdTable, column(), a.at(2), time ? a.at(3) : never);
    requireInRange(constArg(0), a.at(2), call);
  } else if (what == "getDerValue") {
    const std::size_t der = time ? 5 : 3;
    out = g.mul(g.lookup(Op::StdTableDer, column(), a.at(2), time ? a.at(3) : never), a.at(der));
  } else if (what == "getDer2Value") {
    const std::size_t der = time ? 5 : 3;
    const std::uint32_t c = column();
    const Ex t = a.at(2), e = time ? a.at(3) : never;
    out = g.add(g.mul(g.lookup(Op::StdTableDer2, c, t, e), g.mul(a.at(der), a.at(der))),
                g.mul(g.lookup(Op::StdTableDer, c, t, e), a.at(der + 1)));
  } else if (what == "nextTimeEvent") {
    out = g.lookup(Op::StdTableNextEvent, standardColumn(constArg(0), 1, call.loc), a.at(1));
  } else if (what == "minimumTime" || what == "minimumAbscissa" || what == "maximumTime" ||
             what == "maximumAbscissa") {
    const StandardTable& t = standardTables_.at(static_cast<std::size_t>(constArg(0)) - 1);
    out = g.constant(what.rfind("minimum", 0) == 0 ? t.x.front() : t.x.back());
  } else {
    return false;
  }
  if (info.outputs.size() != 1)
    throw ModelError(call.loc, "'" + info.name + "' must have one output");
  frame_->env[info.vars[info.outputs[0]].name] = {out, BaseType::Real, ""};
  return true;
}

// Extrapolation = NoExtrapolation: an assertion that the abscissa stays in the table.
void Flattener::requireInRange(double handle, Ex abscissa, const Expr& call) {
  StandardTable& t = standardTables_.at(static_cast<std::size_t>(handle) - 1);
  if (t.extrapolation != 4 || t.rangeAsserted) return;
  t.rangeAsserted = true;
  sym::Graph& g = model_.graph;
  const double shift = t.timeTable ? t.shiftTime : 0.0;
  Ex inside = g.make(Op::And, g.make(Op::Ge, abscissa, g.constant(t.x.front() + shift)),
                     g.make(Op::Le, abscissa, g.constant(t.x.back() + shift)));
  if (t.timeTable && t.startTime > -1.0e300)
    inside = g.make(Op::Or, inside, g.make(Op::Lt, abscissa, g.constant(t.startTime)));
  std::ostringstream msg;
  msg << "extrapolation error: the " << (t.timeTable ? "time" : "abscissa")
      << " left the table of '" << t.label << "' (" << t.x.front() + shift << " .. "
      << t.x.back() + shift << ") and extrapolation = NoExtrapolation";
  model_.assertions.push_back({inside, msg.str(), call.loc, t.label, false});
}

}  // namespace pneumo::flat::detail
