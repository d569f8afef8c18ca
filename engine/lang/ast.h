// Abstract syntax tree of the Modelica subset. Every node keeps its location.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/lang/diagnostics.h"

namespace pneumo::lang {

struct Expr;
using ExprPtr = std::shared_ptr<const Expr>;

// One part of a component reference: name[subscripts].
struct RefPart {
  std::string name;
  std::vector<ExprPtr> subscripts;
};

// A (possibly dotted) reference such as tank.port.p or Pneumo.Media.Air.R.
struct ComponentRef {
  std::vector<RefPart> parts;
  bool global = false;  // written with a leading dot
  SourceLoc loc;
  std::string str() const;
};

// Tuple: an output expression list (a, , b) on the left of '=' or ':='; args holds the parts
// (null for an omitted one).
enum class ExprKind {
  Number,
  String,
  Bool,
  Ref,
  Call,
  Unary,
  Binary,
  If,
  Array,
  Range,
  Colon,
  End,
  Matrix,  // [a, b; c, d]: rows of horizontally concatenated elements
  Tuple
};

enum class UnaryOp { Neg, Plus, Not };
enum class BinaryOp {
  Add,
  Sub,
  Mul,
  Div,
  Pow,
  Lt,
  Le,
  Gt,
  Ge,
  Eq,
  Ne,
  And,
  Or,
  // Element-wise .+ .- .* ./ .^ (on scalars the same as + - * / ^).
  ElemAdd,
  ElemSub,
  ElemMul,
  ElemDiv,
  ElemPow
};

struct NamedArg {
  std::string name;
  ExprPtr value;
};

// One iterator of a comprehension or reduction: name in range.
struct ForIterator {
  std::string name;
  ExprPtr range;
  SourceLoc loc;
};

struct Expr {
  ExprKind kind = ExprKind::Number;
  SourceLoc loc;
  // Number, String, Bool.
  double number = 0.0;
  bool isInteger = false;
  std::string text;
  bool boolean = false;
  // Ref, and the function name of a Call.
  ComponentRef ref;
  // Call arguments; Unary/Binary operands; Array elements; Range start, [step,] stop.
  std::vector<ExprPtr> args;
  std::vector<NamedArg> namedArgs;
  UnaryOp unaryOp = UnaryOp::Neg;
  BinaryOp binaryOp = BinaryOp::Add;
  // If: conditions[i] selects values[i]; values has one more entry (else).
  std::vector<ExprPtr> conditions;
  std::vector<ExprPtr> values;
  // Array: {expr for i in r, ...} (a comprehension); Call: sum(expr for i in r) (a reduction).
  std::vector<ForIterator> iterators;
  // Matrix: the rows of [a, b; c, d], each a list of elements.
  std::vector<std::vector<ExprPtr>> rows;
  // Height of the tree below and including this node (the parser limits it).
  std::uint32_t depth = 1;
};

struct Modification;

// One argument of a modification: [each] [final] name.path(mods) = value.
struct ComponentClause;
struct ClassDef;
struct ElementModifier {
  std::vector<std::string> path;
  std::shared_ptr<const Modification> mod;
  bool each = false;
  bool final = false;
  SourceLoc loc;
  // redeclare / replaceable element in a modification: the new component or short class
  // (parsed; an error when instantiated).
  bool redeclare = false;
  bool replaceable = false;
  std::shared_ptr<const ComponentClause> redeclaredComponent;
  std::shared_ptr<ClassDef> redeclaredClass;
};

// (args) = value, or either part alone.
struct Modification {
  std::vector<ElementModifier> args;
  ExprPtr value;
  SourceLoc loc;
  bool empty() const { return args.empty() && !value; }
};

enum class Variability { Continuous, Discrete, Parameter, Constant };
enum class Causality { None, Input, Output };
enum class ConnectorKind { None, Flow, Stream };

// name[dims](mods) = value "description" in a component clause.
struct ComponentDecl {
  std::string name;
  std::vector<ExprPtr> dims;
  Modification mod;
  std::string description;
  ExprPtr condition;  // "if cond" conditional component (rejected by flatten)
  SourceLoc loc;
};

// [prefixes] TypeName[dims] decl, decl, ...;
struct ComponentClause {
  Variability variability = Variability::Continuous;
  Causality causality = Causality::None;
  ConnectorKind connector = ConnectorKind::None;
  bool isFinal = false;
  bool isReplaceable = false;
  bool isRedeclare = false;
  bool isProtected = false;
  bool isInner = false;
  bool isOuter = false;
  ComponentRef typeName;
  std::vector<ExprPtr> dims;
  std::vector<ComponentDecl> decls;
  SourceLoc loc;
  // constrainedby Name(mods) of a replaceable component (parsed; redeclaration is not supported).
  std::optional<ComponentRef> constrainedBy;
  Modification constrainedByMod;
};

struct ExtendsClause {
  ComponentRef base;
  Modification mod;
  SourceLoc loc;
};

struct Equation;
using EquationPtr = std::shared_ptr<const Equation>;

enum class EquationKind { Simple, Connect, If, For, When, Call };

struct Equation {
  EquationKind kind = EquationKind::Simple;
  SourceLoc loc;
  // Simple: lhs = rhs. Call: lhs is the call expression.
  ExprPtr lhs, rhs;
  // Connect.
  ComponentRef a, b;
  // If and When: conditions[i] guards branches[i]; an else branch is branches.back()
  // when branches.size() == conditions.size() + 1.
  std::vector<ExprPtr> conditions;
  std::vector<std::vector<EquationPtr>> branches;
  // For: for iterator in range loop body end for.
  std::string iterator;
  ExprPtr range;
  std::string description;
};

// A statement of an algorithm section.
struct Statement;
using StatementPtr = std::shared_ptr<const Statement>;

enum class StatementKind { Assign, Call, If, For, While, When, Break, Return };

struct Statement {
  StatementKind kind = StatementKind::Assign;
  SourceLoc loc;
  // Assign: lhs := rhs (lhs a Ref or a Tuple). Call: lhs is the call expression.
  ExprPtr lhs, rhs;
  // If, When and While: conditions[i] guards branches[i]; an else branch is branches.back()
  // when branches.size() == conditions.size() + 1. For and While: the body is branches[0].
  std::vector<ExprPtr> conditions;
  std::vector<std::vector<StatementPtr>> branches;
  // For: for iterator in range loop body end for.
  std::string iterator;
  ExprPtr range;
};

// external "language" [output =] name(args) annotation(...); of a function.
struct ExternalDecl {
  std::string language = "C";
  std::string functionName;  // empty: the Modelica name of the function
  ExprPtr output;            // the output the C function returns, or null
  std::vector<ExprPtr> args;
  bool explicitCall = false;  // the call was written (else the default mapping)
  Modification annotation;
  SourceLoc loc;
};

enum class Restriction {
  Model,
  Block,
  Connector,
  Package,
  Record,
  Type,
  Function,
  Class,
  Optimization,
  Operator  // 'operator' classes (holding the functions of an operator record)
};
const char* restrictionName(Restriction r);

struct EnumLiteral {
  std::string name;
  std::string description;
  SourceLoc loc;
};

using ClassPtr = std::shared_ptr<ClassDef>;

// import A.B.C; (Qualified, alias C) import A.B.*; (Unqualified) import M = A.B; (Renaming)
enum class ImportKind { Qualified, Unqualified, Renaming };
struct ImportClause {
  ImportKind kind = ImportKind::Qualified;
  std::string alias;              // the name the import introduces (not for Unqualified)
  std::vector<std::string> path;  // the imported class (Unqualified: the package)
  SourceLoc loc;
};

// A construct that is read but not supported: an error only when a model uses the class.
struct DeferredConstruct {
  std::string what;  // e.g. "'expandable connector'"
  std::string hint;
  SourceLoc loc;
};

struct ClassDef {
  Restriction restriction = Restriction::Model;
  std::string name;
  std::string description;
  bool partial = false;
  bool encapsulated = false;
  bool expandable = false;
  bool isOperator = false;  // operator record, operator function
  bool isPure = false;      // pure function
  bool isImpure = false;    // impure function
  bool isReplaceable = false;
  bool isRedeclare = false;
  bool isClassExtends = false;  // class extends Name ... (extends the inherited class Name)
  bool isInner = false;
  bool isOuter = false;
  std::optional<ComponentRef> constrainedBy;
  SourceLoc loc;

  // Short class definition: type Name = [prefixes] Base[dims](mods);
  bool isShort = false;
  ComponentClause shortBase;  // typeName, dims, prefixes and (in decls[0].mod) modifiers
  // Enumeration: type Name = enumeration(a, b, c);
  bool isEnumeration = false;
  std::vector<EnumLiteral> literals;

  // Long class body, in order of appearance.
  std::vector<ComponentClause> components;
  std::vector<ExtendsClause> extends;
  std::vector<ClassPtr> classes;
  std::vector<EquationPtr> equations;
  std::vector<EquationPtr> initialEquations;
  std::vector<EquationPtr> constraints;  // Optimica constraint section
  // Algorithm sections, each one list of statements.
  std::vector<std::vector<StatementPtr>> algorithms;
  std::vector<std::vector<StatementPtr>> initialAlgorithms;
  std::optional<ExternalDecl> external;  // function with an external clause
  Modification annotation;
  Modification classModification;  // optimization Name(objective = ...), class extends Name(...)
  std::vector<ImportClause> imports;
  // Constructs outside the supported subset, in the order read (see DeferredConstruct).
  std::vector<DeferredConstruct> deferred;

  // Set by the loader: enclosing class, and the folder of a directory package.
  ClassDef* parent = nullptr;
  std::string directory;
  bool childrenScanned = false;
};

// One file: [within Name;] classes.
struct StoredDefinition {
  std::optional<ComponentRef> within;
  std::vector<ClassPtr> classes;
};

}  // namespace pneumo::lang
