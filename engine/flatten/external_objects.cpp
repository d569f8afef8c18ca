// External objects other than the Modelica Standard Tables (standard_tables.cpp): a class that
// extends ExternalObject, whose constructor and destructor are external "C" functions. A
// component of it is an Integer handle; Obj(args) calls the constructor when the model is
// flattened (the arguments must be parameters or constants) and registers the object with its
// destructor (external_library.h), which runs when the process ends; functions that take the
// object get its pointer.
#include "engine/flatten/function_frame.h"

namespace pneumo::flat {

bool Library::compiledExternalObject(const lang::ClassDef& cls) {
  if (nativeExternalObject(cls)) return false;
  for (const lang::ExtendsClause& ext : cls.extends) {
    if (ext.base.str() != "ExternalObject") continue;
    for (const lang::ClassPtr& c : cls.classes) {
      if (c->name == "constructor" && c->external && c->external->language == "C") return true;
    }
  }
  return false;
}

namespace detail {

Value Flattener::compiledObject(const Expr& e, Scope scope, ClassDef* cls) {
  for (const lang::ClassPtr& c : cls->classes) {
    if (c->name == "constructor") return userCall(e, scope, c.get());
  }
  throw ModelError(e.loc, "'" + Library::fullName(cls) + "' has no constructor");
}

bool Flattener::isExternalObjectType(const ComponentRef& typeName, ClassDef* scope) {
  bool builtin = false;
  BaseType type = BaseType::Real;
  ClassDef* cls = resolveClass(typeName, scope, &builtin, &type);
  while (cls && !builtin && cls->isShort)
    cls = resolveClass(cls->shortBase.typeName, cls->parent, &builtin, &type);
  return cls && !builtin && Library::compiledExternalObject(*cls);
}

}  // namespace detail
}  // namespace pneumo::flat
