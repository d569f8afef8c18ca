// Built-in functions: the calls the language provides (math, events, noEvent,
// pre/edge/change, der) and the CSV table functions interpolateCsv and interpolateCsv2D.
#include <algorithm>
#include <cmath>

#include "engine/flatten/arrays.h"
#include "engine/flatten/flattener.h"
#include "engine/lang/csv_table.h"
#include "engine/lang/input_file.h"
#include "engine/sym/table.h"

namespace pneumo::flat::detail {

Value Flattener::translateCall(const Expr& e, Scope scope) {
  sym::Graph& g = model_.graph;
  std::string fn = e.ref.str();
  auto argCount = [&](std::size_t n) {
    if (e.args.size() != n || !e.namedArgs.empty()) {
      throw ModelError(e.loc, fn + "() takes " + std::to_string(n) + " argument" +
                                  (n == 1 ? "" : "s") + ", found " +
                                  std::to_string(e.args.size() + e.namedArgs.size()));
    }
  };
  auto numericArg = [&](std::size_t i) {
    Value v = translate(*e.args[i], scope);
    requireNumeric(v, e.args[i]->loc, fn + "()");
    return v;
  };
  static const std::map<std::string, Op> unary = {
      {"sqrt", Op::Sqrt}, {"exp", Op::Exp},   {"log", Op::Log},   {"log10", Op::Log10},
      {"sin", Op::Sin},   {"cos", Op::Cos},   {"tan", Op::Tan},   {"asin", Op::Asin},
      {"acos", Op::Acos}, {"atan", Op::Atan}, {"sinh", Op::Sinh}, {"cosh", Op::Cosh},
      {"tanh", Op::Tanh}, {"abs", Op::Abs},   {"sign", Op::Sign}, {"floor", Op::Floor},
      {"ceil", Op::Ceil}};
  if (auto it = unary.find(fn); it != unary.end()) {
    argCount(1);
    Value a = numericArg(0);
    BaseType t =
        (fn == "abs" && a.type == BaseType::Integer) || fn == "sign" ? a.type : BaseType::Real;
    if (fn == "sign") t = BaseType::Integer;
    return {g.make(it->second, a.ex), t, ""};
  }
  if (optimizationContext_ && e.args.size() == 1 && e.namedArgs.empty() && !unary.count(fn)) {
    if (std::optional<Value> v = pointValue(e, scope)) return *v;
  }
  if (fn == "atan2" || fn == "min" || fn == "max") {
    argCount(2);
    Value a = numericArg(0);
    Value b = numericArg(1);
    Op op = fn == "atan2" ? Op::Atan2 : fn == "min" ? Op::Min : Op::Max;
    BaseType t = (fn != "atan2" && a.type == BaseType::Integer && b.type == BaseType::Integer)
                     ? BaseType::Integer
                     : BaseType::Real;
    return {g.make(op, a.ex, b.ex), t, ""};
  }
  // Integer division: div truncates toward zero, mod is floored, rem keeps the sign of x.
  if (fn == "div" || fn == "mod" || fn == "rem") {
    argCount(2);
    Value x = numericArg(0);
    Value y = numericArg(1);
    BaseType t = x.type == BaseType::Integer && y.type == BaseType::Integer ? BaseType::Integer
                                                                            : BaseType::Real;
    Ex q = g.div(x.ex, y.ex);
    Ex truncated = g.mul(g.make(Op::Sign, q), g.make(Op::Floor, g.make(Op::Abs, q)));
    if (fn == "div") return {truncated, t, ""};
    if (fn == "mod") return {g.sub(x.ex, g.mul(g.make(Op::Floor, q), y.ex)), t, ""};
    return {g.sub(x.ex, g.mul(truncated, y.ex)), t, ""};
  }
  // Integer(E.literal): the literal's ordinal (1 for the first).
  if (fn == "Integer") {
    argCount(1);
    Value a = translate(*e.args[0], scope);
    if (a.type != BaseType::Enumeration) {
      throw ModelError(e.args[0]->loc,
                       "Integer() takes an enumeration value; use integer() to round a Real down");
    }
    return {a.ex, BaseType::Integer, ""};
  }
  if (fn == "noEvent") {
    argCount(1);
    return withoutEvents([&] { return translate(*e.args[0], scope); });
  }
  if (fn == "smooth") {
    argCount(2);
    return withoutEvents([&] { return translate(*e.args[1], scope); });
  }
  if (fn == "inStream" || fn == "actualStream") {
    argCount(1);
    std::size_t consumed = 0;
    Instance* inst = e.args[0]->kind == ExprKind::Ref
                         ? resolveInstance(e.args[0]->ref, scope, &consumed)
                         : nullptr;
    if (!inst || !inst->isBuiltin || inst->connector != ConnectorKind::Stream) {
      throw ModelError(e.args[0]->loc, fn + "() takes a stream variable of a connector, e.g. " +
                                           fn + "(port.h_outflow)");
    }
    Ex in = g.symbol(inStreamSymbol(static_cast<std::size_t>(inst->var)));
    if (fn == "inStream") return {in, BaseType::Real, ""};
    // actualStream: the incoming value while the flow enters, the own outflow value otherwise.
    Instance* flowVar = nullptr;
    for (auto& sibling : inst->parent->children) {
      if (sibling->isBuiltin && sibling->connector == ConnectorKind::Flow) flowVar = sibling.get();
    }
    if (!flowVar) throw ModelError(e.loc, "actualStream() needs a connector with a flow variable");
    Ex flow = g.symbol(valueSymbol(static_cast<std::size_t>(flowVar->var)));
    Ex own = g.symbol(valueSymbol(static_cast<std::size_t>(inst->var)));
    return {g.ifElse(g.make(Op::Gt, flow, g.zero()), in, own), BaseType::Real, ""};
  }
  if (fn == "pre") {
    argCount(1);
    return {g.symbol(preSymbol(preVariable(*e.args[0], scope))), translate(*e.args[0], scope).type,
            ""};
  }
  if (fn == "edge") {
    argCount(1);
    Value b = translate(*e.args[0], scope);
    requireType(b, BaseType::Boolean, e.args[0]->loc, "edge()");
    Ex pre = g.symbol(preSymbol(preVariable(*e.args[0], scope)));
    return {g.make(Op::And, b.ex, g.make(Op::Not, pre)), BaseType::Boolean, ""};
  }
  if (fn == "change") {
    argCount(1);
    Value v = translate(*e.args[0], scope);
    Ex pre = g.symbol(preSymbol(preVariable(*e.args[0], scope)));
    return {g.make(Op::Ne, v.ex, pre), BaseType::Boolean, ""};
  }
  if (fn == "initial") {
    argCount(0);
    return {g.symbol(kInitialSymbol), BaseType::Boolean, ""};
  }
  if (fn == "terminal") {
    argCount(0);
    return {g.zero(), BaseType::Boolean, ""};
  }
  if (fn == "sample") {
    argCount(2);
    Value start = numericArg(0);
    Value interval = numericArg(1);
    if (isTimeVarying(start.ex) || isTimeVarying(interval.ex)) {
      throw ModelError(
          e.loc, "sample(start, interval) needs parameter expressions for start and interval");
    }
    model_.samples.push_back({start.ex, interval.ex, e.loc});
    return {g.symbol(sampleSymbol(model_.samples.size() - 1)), BaseType::Boolean, ""};
  }
  if (fn == "homotopy") {
    // Both expressions are kept: simulation uses actual, initialisation may blend them.
    const Expr* actual = e.args.size() >= 1 ? e.args[0].get() : nullptr;
    const Expr* simplified = e.args.size() >= 2 ? e.args[1].get() : nullptr;
    for (const auto& na : e.namedArgs) {
      if (na.name == "actual")
        actual = na.value.get();
      else if (na.name == "simplified")
        simplified = na.value.get();
      else
        throw ModelError(e.loc, "homotopy() has no argument '" + na.name + "'");
    }
    if (!actual || !simplified)
      throw ModelError(e.loc, "homotopy() needs the arguments 'actual' and 'simplified'");
    Value a = translate(*actual, scope);
    Value b = translate(*simplified, scope);
    requireNumeric(a, actual->loc, "homotopy()");
    requireNumeric(b, simplified->loc, "homotopy()");
    return {g.make(Op::Homotopy, a.ex, b.ex), BaseType::Real, ""};
  }
  if (fn == "der") {
    argCount(1);
    return translateDer(*e.args[0], scope);
  }
  if (fn == "integer") {
    argCount(1);
    return {g.make(Op::Floor, numericArg(0).ex), BaseType::Integer, ""};
  }
  if (fn == "reinit")
    throw ModelError(e.loc, "reinit() is only allowed as a statement inside a when-equation");
  if (fn == "cardinality") return translateCardinality(e, scope);
  if (fn.rfind("Connections.", 0) == 0) return connectionsCall(e, scope);
  static const std::set<std::string> unsupported = {"delay", "spatialDistribution"};
  if (unsupported.count(fn)) throw ModelError(e.loc, fn + "() is not supported by pneumo");
  ClassDef* cls = calledFunction(e.ref, scope);
  if (cls && cls->restriction == lang::Restriction::Function) {
    std::string builtin = builtinName(*cls);
    if (builtin == "interpolateCsv" || builtin == "interpolateCsv2D")
      return tableCall(e, scope, builtin);
    return userCall(e, scope, cls);
  }
  if (cls && Library::nativeExternalObject(*cls)) return externalObjectCall(e, scope, cls);
  if (cls && Library::compiledExternalObject(*cls)) return compiledObject(e, scope, cls);
  if (cls && cls->restriction == lang::Restriction::Record) {
    throw ModelError(e.loc, "the record constructor '" + fn +
                                "(...)' gives a record; use it where a record is expected, e.g. "
                                "r = " +
                                fn + "(...)");
  }
  if (!e.ref.global) {
    std::vector<std::string> parts;
    for (const auto& p : e.ref.parts) parts.push_back(p.name);
    if (std::string note = lib_.encapsulationNote(scope.lexical, parts); !note.empty())
      throw ModelError(e.loc, "unknown function '" + fn + "'" + note);
  }
  throw ModelError(e.loc, "unknown function '" + fn +
                              "'; built-in functions are sqrt, exp, log, log10, sin, cos, tan, "
                              "asin, acos, atan, atan2, sinh, cosh, tanh, abs, sign, min, max, "
                              "floor, ceil, integer, noEvent, smooth, homotopy, der");
}

// The __pneumo_builtin annotation of a function declaration, or "".
std::string Flattener::builtinName(const ClassDef& fn) {
  for (const lang::ElementModifier& arg : fn.annotation.args) {
    if (arg.path.size() == 1 && arg.path[0] == "__pneumo_builtin" && arg.mod->value &&
        arg.mod->value->kind == ExprKind::String) {
      return arg.mod->value->text;
    }
  }
  return "";
}

// A String argument: a literal, or a String parameter (followed to its value).
std::pair<std::string, SourceLoc> Flattener::stringValue(const Expr& e, Scope scope, int depth) {
  if (depth > 50) throw ModelError(e.loc, "the string value refers to itself");
  if (e.kind == ExprKind::String) return {e.text, e.loc};
  if (const std::string* text = frameString(e)) return {*text, e.loc};
  if (e.kind == ExprKind::Call && e.ref.str() == "getInstanceName")
    return {instanceName(e, scope), e.loc};
  std::size_t consumed = 0;
  Instance* inst = e.kind == ExprKind::Ref ? resolveInstance(e.ref, scope, &consumed) : nullptr;
  if (inst && inst->isBuiltin && inst->builtin == BaseType::String && inst->mod.value) {
    return stringValue(*inst->mod.value, inst->mod.scope, depth + 1);
  }
  // A String parameter without a value takes its start value, as numeric parameters do.
  if (inst && inst->isBuiltin && inst->builtin == BaseType::String) {
    auto start = inst->mod.sub.find("start");
    if (start != inst->mod.sub.end() && start->second.value)
      return stringValue(*start->second.value, start->second.scope, depth + 1);
  }
  // a + b joins strings.
  if (e.kind == ExprKind::Binary && e.binaryOp == lang::BinaryOp::Add) {
    return {stringValue(*e.args[0], scope, depth + 1).first +
                stringValue(*e.args[1], scope, depth + 1).first,
            e.loc};
  }
  // if c then s1 else s2, with c known when the model is translated.
  if (e.kind == ExprKind::If) {
    for (std::size_t i = 0; i < e.conditions.size(); ++i) {
      if (structuralCondition(*e.conditions[i], scope))
        return stringValue(*e.values[i], scope, depth + 1);
    }
    return stringValue(*e.values.back(), scope, depth + 1);
  }
  if (e.kind == ExprKind::Call && e.ref.parts.size() == 1 && e.ref.parts[0].name == "String")
    return {stringOfValue(e, scope), e.loc};
  // Modelica.Utilities.Strings.substring(s, startIndex, endIndex): characters start..end.
  if (e.kind == ExprKind::Call && !e.ref.parts.empty() && e.ref.parts.back().name == "substring" &&
      e.args.size() == 3 && e.namedArgs.empty()) {
    const std::string text = stringValue(*e.args[0], scope, depth + 1).first;
    auto index = [&](const Expr& x) {
      Value v = translate(x, scope);
      requireNumeric(v, x.loc, "the index of substring()");
      return evaluateStructural(v.ex, x.loc, "the index of substring()");
    };
    const double first = index(*e.args[1]);
    const double last = index(*e.args[2]);
    const double size = static_cast<double>(text.size());
    if (first != std::floor(first) || last != std::floor(last) || first < 1 || first > size ||
        last < first || last > size) {
      throw ModelError(e.loc, "substring(\"" + text + "\", " + formatNumber(first) + ", " +
                                  formatNumber(last) + "): the indices must satisfy 1 <= " +
                                  "startIndex <= endIndex <= " + std::to_string(text.size()));
    }
    return {text.substr(static_cast<std::size_t>(first) - 1,
                        static_cast<std::size_t>(last - first) + 1),
            e.loc};
  }
  throw ModelError(e.loc,
                   "expected a string (a literal, a String parameter with a value, String(x), "
                   "or strings joined with '+')");
}

// File named in a model: modelica://Pkg/path, absolute, or relative to the file naming it.
std::string Flattener::resolveFile(const std::string& name, const SourceLoc& loc) {
  const std::string scheme = "modelica://";
  if (name.rfind(scheme, 0) == 0) {
    std::string rest = name.substr(scheme.size());
    std::size_t slash = rest.find('/');
    std::string package = rest.substr(0, slash);
    ClassDef* top = lib_.topLevel(package.substr(0, package.find('.')));
    if (!top || top->directory.empty())
      throw ModelError(loc,
                       "cannot resolve '" + name + "': no library folder for '" + package + "'");
    return top->directory + (slash == std::string::npos ? "" : rest.substr(slash));
  }
  if (!name.empty() && name[0] == '/') return name;
  std::string dir = loc.file ? loc.file->path : "";
  std::size_t cut = dir.rfind('/');
  return cut == std::string::npos ? name : dir.substr(0, cut + 1) + name;
}

// Rows of numbers from a CSV file (a non-numeric first line is a header); rows of a 1-D table
// may differ in width (tableCall checks the column it reads). With gridHeader, the first row is a
// 2-D table's breakpoint row, whose first cell is a label, and all rows are as wide as it.
std::vector<std::vector<double>> Flattener::readCsv(const std::string& path, const SourceLoc& loc,
                                                    bool gridHeader) {
  const lang::SourceFile* file = nullptr;
  try {
    file = lib_.sources().add(path, lang::readInputFile(path, "a CSV table"));
  } catch (const ModelError& e) {
    throw ModelError(loc, "cannot open the table file '" + path + "': " + e.message());
  }
  lang::CsvTable table;
  try {
    table = lang::readCsvTable(*file, {.header = lang::CsvHeader::IfNotNumeric,
                                       .cornerLabel = gridHeader,
                                       .raggedRows = !gridHeader});
  } catch (const ModelError& e) {
    throw ModelError(e.loc(), e.message(), {{loc, "the table is read here"}});
  }
  if (table.rows.size() < 2)
    throw ModelError(loc, "the table file '" + path + "' needs at least two rows of numbers");
  return std::move(table.rows);
}

void Flattener::requireIncreasing(const std::vector<double>& v, const std::string& what,
                                  const SourceLoc& loc) {
  for (std::size_t i = 1; i < v.size(); ++i) {
    if (!(v[i] > v[i - 1]))
      throw ModelError(loc,
                       what + " must be strictly increasing (entry " + std::to_string(i + 1) + ")");
  }
}

Value Flattener::tableCall(const Expr& e, Scope scope, const std::string& builtin) {
  sym::Graph& g = model_.graph;
  bool twoD = builtin == "interpolateCsv2D";
  std::vector<std::string> names = twoD ? std::vector<std::string>{"fileName", "x", "y"}
                                        : std::vector<std::string>{"fileName", "column", "x"};
  std::vector<const Expr*> args(3, nullptr);
  for (std::size_t i = 0; i < e.args.size() && i < 3; ++i) args[i] = e.args[i].get();
  for (const auto& na : e.namedArgs) {
    auto it = std::find(names.begin(), names.end(), na.name);
    if (it == names.end())
      throw ModelError(e.loc, builtin + "() has no argument '" + na.name + "'");
    args[static_cast<std::size_t>(it - names.begin())] = na.value.get();
  }
  if (e.args.size() > 3 || !args[0] || !args[1] || !args[2]) {
    throw ModelError(e.loc,
                     builtin + "() takes (" + names[0] + ", " + names[1] + ", " + names[2] + ")");
  }
  auto [fileName, fileLoc] = stringValue(*args[0], scope);
  std::string path = resolveFile(fileName, fileLoc);
  if (!twoD) {
    Value col = translate(*args[1], scope);
    int column = static_cast<int>(evaluateStructural(col.ex, args[1]->loc, "the table column"));
    std::string key = path + "#" + std::to_string(column);
    auto it = tableIds_.find(key);
    if (it == tableIds_.end()) {
      std::vector<std::vector<double>> rows = readCsv(path, fileLoc);
      sym::Table t;
      t.label = "\"" + fileName + "\", " + std::to_string(column);
      for (const auto& row : rows) {
        if (column < 2 || static_cast<std::size_t>(column) > row.size()) {
          throw ModelError(args[1]->loc, "column " + std::to_string(column) +
                                             " does not exist in '" + path + "' (rows have " +
                                             std::to_string(row.size()) +
                                             " columns; column 1 is the abscissa)");
        }
        t.x.push_back(row[0]);
        t.y.push_back(row[static_cast<std::size_t>(column) - 1]);
      }
      requireIncreasing(t.x, "the first column of '" + path + "'", fileLoc);
      it = tableIds_.emplace(key, g.addTable(std::move(t))).first;
    }
    Value x = translate(*args[2], scope);
    requireNumeric(x, args[2]->loc, builtin + "()");
    return {g.lookup(Op::Table1D, it->second, x.ex), BaseType::Real, ""};
  }
  std::string key = path + "#2D";
  auto it = tableIds_.find(key);
  if (it == tableIds_.end()) {
    std::vector<std::vector<double>> rows = readCsv(path, fileLoc, true);
    sym::Table t;
    t.twoDimensional = true;
    t.label = "\"" + fileName + "\"";
    t.y.assign(rows[0].begin() + 1, rows[0].end());
    for (std::size_t r = 1; r < rows.size(); ++r) {
      t.x.push_back(rows[r][0]);
      t.z.insert(t.z.end(), rows[r].begin() + 1, rows[r].end());
    }
    if (t.x.size() < 2 || t.y.size() < 2)
      throw ModelError(fileLoc, "a 2-D table needs at least two rows and two columns of values");
    requireIncreasing(t.x, "the first column of '" + path + "'", fileLoc);
    requireIncreasing(t.y, "the first row of '" + path + "'", fileLoc);
    it = tableIds_.emplace(key, g.addTable(std::move(t))).first;
  }
  Value x = translate(*args[1], scope);
  Value y = translate(*args[2], scope);
  requireNumeric(x, args[1]->loc, builtin + "()");
  requireNumeric(y, args[2]->loc, builtin + "()");
  return {g.lookup(Op::Table2D, it->second, x.ex, y.ex), BaseType::Real, ""};
}

// The variable under pre(), edge() or change(): a plain reference to a variable.
std::size_t Flattener::preVariable(const Expr& arg, Scope scope) {
  // An element of an array argument (pre(x) of an array, element by element).
  if (const Value* bound = arg.kind == ExprKind::Ref ? boundName(arg.ref) : nullptr) {
    const sym::Node& n = model_.graph.node(bound->ex);
    if (n.op == Op::Symbol && isVarSymbol(n.symbol) && !isDerSymbol(n.symbol)) {
      const Variable& v = model_.variables[varOfSymbol(n.symbol)];
      if (v.variability != lang::Variability::Parameter &&
          v.variability != lang::Variability::Constant)
        return varOfSymbol(n.symbol);
    }
    throw ModelError(arg.loc, "pre(), edge() and change() take variables, e.g. pre(n)");
  }
  std::size_t consumed = 0;
  Instance* inst = arg.kind == ExprKind::Ref ? resolveInstance(arg.ref, scope, &consumed) : nullptr;
  if (!inst || !inst->isBuiltin) {
    throw ModelError(arg.loc, "pre(), edge() and change() take a variable, e.g. pre(n)");
  }
  const Variable& v = model_.variables[inst->var];
  if (v.variability == lang::Variability::Parameter ||
      v.variability == lang::Variability::Constant) {
    throw ModelError(arg.loc, "pre() of the parameter '" + v.name + "' is the parameter itself");
  }
  return static_cast<std::size_t>(inst->var);
}

// der(expr): the derivative symbol of a variable, or the chain rule over expr.
Value Flattener::translateDer(const Expr& arg, Scope scope) {
  sym::Graph& g = model_.graph;
  Value inner = translate(arg, scope);
  if (inner.type != BaseType::Real) {
    throw ModelError(arg.loc,
                     std::string("der() needs a Real argument, found ") + typeWord(inner.type));
  }
  Ex result = g.zero();
  for (sym::SymbolId s : g.symbols(inner.ex)) {
    if (s == kTimeSymbol) {
      result = g.add(result, g.diff(inner.ex, s));
      continue;
    }
    if (!isVarSymbol(s)) continue;
    if (isDerSymbol(s))
      throw ModelError(
          arg.loc, "der(der(...)) is not supported: introduce a variable for the first derivative");
    const Variable& v = model_.variables[varOfSymbol(s)];
    if (v.variability == lang::Variability::Parameter ||
        v.variability == lang::Variability::Constant)
      continue;
    if (v.type != BaseType::Real)
      throw ModelError(
          arg.loc, "der() of the " + std::string(typeWord(v.type)) + " variable '" + v.name + "'");
    result = g.add(result, g.mul(g.diff(inner.ex, s), g.symbol(derSymbol(varOfSymbol(s)))));
  }
  return {result, BaseType::Real, ""};
}

}  // namespace pneumo::flat::detail
