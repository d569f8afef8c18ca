#include "engine/lang/parser.h"

#include <string>

#include "engine/lang/parser_impl.h"

namespace pneumo::lang {

const char* restrictionName(Restriction r) {
  switch (r) {
    case Restriction::Model: return "model";
    case Restriction::Block: return "block";
    case Restriction::Connector: return "connector";
    case Restriction::Package: return "package";
    case Restriction::Record: return "record";
    case Restriction::Type: return "type";
    case Restriction::Function: return "function";
    case Restriction::Class: return "class";
    case Restriction::Optimization: return "optimization";
    case Restriction::Operator: return "operator";
  }
  return "class";
}

std::string ComponentRef::str() const {
  std::string s = global ? "." : "";
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i) s += '.';
    s += parts[i].name;
    if (!parts[i].subscripts.empty()) s += "[...]";
  }
  return s;
}

StoredDefinition parseFile(const SourceFile& file) {
  return detail::Parser(file).storedDefinition();
}

ExprPtr parseExpression(const SourceFile& file) { return detail::Parser(file).wholeExpression(); }

}  // namespace pneumo::lang
