// String expressions known when the model is translated: String(x) in assert messages and
// table names, string comparison and Modelica.Utilities.Strings.isEmpty in the conditions that
// choose between strings (if tableOnFile then tableName else "NoName").
#include <cctype>
#include <cstdio>
#include <functional>

#include "engine/flatten/flattener.h"
#include "engine/flatten/function_frame.h"

namespace pneumo::flat::detail {

// True when e is a string: a literal, a String component, String(x), a join or a choice of those.
bool Flattener::isStringExpression(const Expr& e, Scope scope) {
  switch (e.kind) {
    case ExprKind::String:
      return true;
    case ExprKind::Ref: {
      if (frameString(e)) return true;
      // Only a String component counts; a reference that is no scalar component is not one.
      std::size_t consumed = 0;
      try {
        Instance* inst = resolveInstance(e.ref, scope, &consumed);
        return inst && inst->isBuiltin && inst->builtin == BaseType::String;
      } catch (const ModelError&) {
        return false;
      }
    }
    case ExprKind::Call:
      return (e.ref.parts.size() == 1 &&
              (e.ref.parts[0].name == "String" || e.ref.parts[0].name == "getInstanceName")) ||
             (!e.ref.parts.empty() && e.ref.parts.back().name == "substring" && e.args.size() == 3);
    case ExprKind::Binary:
      return e.binaryOp == lang::BinaryOp::Add && isStringExpression(*e.args[0], scope);
    case ExprKind::If:
      return isStringExpression(*e.values.back(), scope);
    default:
      return false;
  }
}

// The value of a String input of the function being run, when e names one.
const std::string* Flattener::frameString(const Expr& e) const {
  if (!frame_ || e.kind != ExprKind::Ref || e.ref.global || e.ref.parts.size() != 1 ||
      !e.ref.parts[0].subscripts.empty())
    return nullptr;
  auto it = frame_->strings.find(e.ref.parts[0].name);
  return it == frame_->strings.end() ? nullptr : &it->second;
}

// getInstanceName() (Modelica 3.6, 3.7.4.6): the simulated class's own name followed by the
// path of the instance the call is written in ("Vehicle.engine.controller"); in a function,
// the instance that calls it.
std::string Flattener::instanceName(const Expr& call, Scope scope) {
  if (!call.args.empty() || !call.namedArgs.empty())
    throw ModelError(call.loc, "getInstanceName() takes no arguments");
  const std::string path = scope.inst ? scope.inst->path : (frame_ ? frame_->where : "");
  return path.empty() ? topClass_->name : topClass_->name + "." + path;
}

// The truth value of a condition known when the model is translated; string comparisons and
// isEmpty() are evaluated on the strings, everything else as a parameter expression.
bool Flattener::structuralCondition(const Expr& e, Scope scope) {
  return stringCondition(e, scope, [&](const Expr& other) {
    Value v = translate(other, scope);
    requireType(v, BaseType::Boolean, other.loc, "the condition");
    return evaluateStructural(v.ex, other.loc, "the condition") != 0.0;
  });
}

// The same while instantiating (a conditional component's condition terminalConnection <> "D").
bool Flattener::instantiationCondition(const Expr& e, Scope scope, const std::string& what) {
  return stringCondition(
      e, scope, [&](const Expr& other) { return instantiationValue(other, scope, what) != 0.0; });
}

// A condition with string comparisons and isEmpty() decided on the strings; its other parts
// by other.
bool Flattener::stringCondition(const Expr& e, Scope scope,
                                const std::function<bool(const Expr&)>& other) {
  if (!mentionsString(e, scope)) return other(e);
  if (e.kind == ExprKind::Unary && e.unaryOp == lang::UnaryOp::Not)
    return !stringCondition(*e.args[0], scope, other);
  if (e.kind == ExprKind::Binary && e.binaryOp == lang::BinaryOp::And)
    return stringCondition(*e.args[0], scope, other) && stringCondition(*e.args[1], scope, other);
  if (e.kind == ExprKind::Binary && e.binaryOp == lang::BinaryOp::Or)
    return stringCondition(*e.args[0], scope, other) || stringCondition(*e.args[1], scope, other);
  if (e.kind == ExprKind::Binary &&
      (e.binaryOp == lang::BinaryOp::Eq || e.binaryOp == lang::BinaryOp::Ne) &&
      (isStringExpression(*e.args[0], scope) || isStringExpression(*e.args[1], scope))) {
    const bool same = stringValue(*e.args[0], scope).first == stringValue(*e.args[1], scope).first;
    return e.binaryOp == lang::BinaryOp::Eq ? same : !same;
  }
  // Modelica.Utilities.Strings.isEmpty(s): s has no characters other than white space.
  if (e.kind == ExprKind::Call && !e.ref.parts.empty() && e.ref.parts.back().name == "isEmpty" &&
      e.args.size() == 1 && isStringExpression(*e.args[0], scope)) {
    for (char c : stringValue(*e.args[0], scope).first) {
      if (!std::isspace(static_cast<unsigned char>(c))) return false;
    }
    return true;
  }
  return other(e);
}

// True when a string comparison or isEmpty() is part of the condition e.
bool Flattener::mentionsString(const Expr& e, Scope scope) {
  if (e.kind == ExprKind::Unary) return mentionsString(*e.args[0], scope);
  if (e.kind == ExprKind::Binary &&
      (e.binaryOp == lang::BinaryOp::And || e.binaryOp == lang::BinaryOp::Or))
    return mentionsString(*e.args[0], scope) || mentionsString(*e.args[1], scope);
  if (e.kind == ExprKind::Binary &&
      (e.binaryOp == lang::BinaryOp::Eq || e.binaryOp == lang::BinaryOp::Ne))
    return isStringExpression(*e.args[0], scope) || isStringExpression(*e.args[1], scope);
  return e.kind == ExprKind::Call && !e.ref.parts.empty() && e.ref.parts.back().name == "isEmpty" &&
         e.args.size() == 1 && isStringExpression(*e.args[0], scope);
}

// String(x [, significantDigits | format]) as text: numbers known now are printed as
// Modelica prints them (%.6g by default); an expression that varies is shown as its formula in
// braces.
std::string Flattener::stringOfValue(const Expr& call, Scope scope) {
  if (call.args.empty()) throw ModelError(call.loc, "String() takes the value to print");
  if (isStringExpression(*call.args[0], scope)) return stringValue(*call.args[0], scope).first;
  int digits = 6;
  std::string format;
  for (const lang::NamedArg& na : call.namedArgs) {
    if (na.name == "significantDigits") {
      Value d = translate(*na.value, scope);
      digits = static_cast<int>(evaluateStructural(d.ex, na.value->loc, "significantDigits"));
    } else if (na.name == "format") {
      format = stringValue(*na.value, scope).first;
    } else if (na.name != "minimumLength" && na.name != "leftJustified") {
      throw ModelError(na.value->loc, "String() has no argument '" + na.name +
                                          "'; its arguments are significantDigits, minimumLength, "
                                          "leftJustified and format");
    }
  }
  Value v = translate(*call.args[0], scope);
  sym::Graph& g = model_.graph;
  double x = 0.0;
  if (!g.isConst(v.ex, &x)) {
    auto name = [this](sym::SymbolId s) { return model_.symbolName(s); };
    std::string braced(1, '{');
    braced.append(g.toString(v.ex, name)).push_back('}');
    return braced;
  }
  if (v.type == BaseType::Boolean) return x != 0.0 ? "true" : "false";
  char buf[64];
  if (v.type == BaseType::Integer || v.type == BaseType::Enumeration) {
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(x));
  } else if (!format.empty()) {
    // format is a C conversion without '%' ("12.4e", ".3f"): only those that print a double.
    const char conv = format.back();
    if (std::string("eEfFgG").find(conv) == std::string::npos ||
        format.find_first_not_of("0123456789.-+ #eEfFgG") != std::string::npos) {
      throw ModelError(call.loc, "String(x, format = \"" + format +
                                     "\"): the format must print a Real, e.g. \"8.3f\" or \"g\"");
    }
    std::snprintf(buf, sizeof buf, ("%" + format).c_str(), x);
  } else {
    std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  }
  return buf;
}

}  // namespace pneumo::flat::detail
