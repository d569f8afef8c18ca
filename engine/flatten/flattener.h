// The flattener's shared state, private to engine/flatten/: the instance tree,
// merged modifications, and the Flattener class whose passes live in one file
// each (listed at the declarations below). The public entry is flatten.h.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "engine/flatten/flat_model.h"
#include "engine/flatten/library.h"

namespace pneumo::flat::detail {

using lang::ClassDef;
using lang::ComponentRef;
using lang::ConnectorKind;
using lang::EquationKind;
using lang::EquationPtr;
using lang::Expr;
using lang::ExprKind;
using lang::ExprPtr;
using lang::ModelError;
using lang::SourceLoc;
using sym::Ex;
using sym::Op;

struct Instance;
struct Redeclaration;
struct ConnectionGraph;

// Where names in an expression are resolved: the instance whose components
// are visible, and the class (with its enclosing classes) the text is in.
struct Scope {
  Instance* inst = nullptr;
  ClassDef* lexical = nullptr;
};

// Thrown for a scalar subscript that changes during the simulation (x[i] with i a discrete
// variable); the readers that can choose the element at run time catch it, for the others it
// is the error.
struct RuntimeSubscript : ModelError {
  RuntimeSubscript(const lang::SourceLoc& loc, const std::string& message, const lang::Expr* s,
                   sym::Ex i, int n)
      : ModelError(loc, message), subscript(s), index(i), size(n) {}
  const lang::Expr* subscript;
  sym::Ex index;
  int size;
};

// A merged modification: value, attributes and nested element modifiers.
struct Mod {
  ExprPtr value;
  Scope scope;
  SourceLoc loc;
  bool final = false;
  // Written with 'each': the whole value goes to every element of an array component.
  bool each = false;
  // Element of the value this modification gives (1-based indices into its leading
  // dimensions), set when an array's modifier is split over its elements (arrays.cpp).
  std::vector<int> pick;
  std::vector<int> pickDims;  // the sizes of those dimensions
  std::map<std::string, Mod> sub;
  std::map<std::string, SourceLoc> subLoc;
  // redeclare of this element: its new declaration (redeclare.cpp).
  std::shared_ptr<const Redeclaration> redecl;
};

// redeclare Type c(...) or redeclare model Law = ... : the new declaration and where its names
// are looked up.
struct Redeclaration {
  const lang::ComponentClause* clause = nullptr;  // a component's new declaration
  ClassDef* cls = nullptr;                        // a class's new definition
  Scope scope;
  SourceLoc loc;
  bool final = false;
};

// What a class name of an instance stands for after a redeclaration, and the redeclaration
// (its class definition as written).
struct ClassBinding {
  ClassDef* cls = nullptr;
  const ClassDef* source = nullptr;
  bool final = false;
};

// Merging of modifications (instantiate.cpp): the outer wins; a modification as written.
Mod merge(const Mod& outer, const Mod& inner);
Mod toMod(const lang::Modification& m, Scope scope);

// One node of the instance tree.
struct Instance {
  std::string name;
  std::string path;
  Instance* parent = nullptr;
  ClassDef* cls = nullptr;  // long class of a composite instance
  ClassDef* declaredIn = nullptr;
  bool isBuiltin = false;
  BaseType builtin = BaseType::Real;
  ClassDef* enumClass = nullptr;
  std::string typeName;
  lang::Variability variability = lang::Variability::Continuous;
  lang::Causality causality = lang::Causality::None;
  ConnectorKind connector = ConnectorKind::None;
  bool isConnector = false;
  std::vector<std::unique_ptr<Instance>> children;
  std::map<std::string, Instance*> byName;
  Mod mod;
  SourceLoc loc;
  std::string description;
  std::vector<std::pair<EquationPtr, ClassDef*>> equations, initialEquations;
  std::vector<std::pair<const std::vector<lang::StatementPtr>*, ClassDef*>> algorithms,
      initialAlgorithms;
  int var = -1;
  // An array component: its elements (named x[1], x[2,1], ...) are the children, row-major.
  bool isArray = false;
  std::vector<int> dims;
  // Conditional components declared here (conditional.cpp): those not decided yet, and those
  // removed (condition false) with where their condition is written.
  std::set<std::string> undecided;
  std::map<std::string, SourceLoc> removed;
  // inner / outer (inner_outer.cpp): the inner elements this instance offers to the outer
  // declarations below it, and its outer elements (found in byName once resolved).
  std::map<std::string, Instance*> inners;
  std::set<std::string> outers;

  Instance* find(const std::string& n) const {
    auto it = byName.find(n);
    return it == byName.end() ? nullptr : it->second;
  }
  std::string childNames() const {
    std::string s;
    for (const auto& c : children) s += (s.empty() ? "" : ", ") + c->name;
    return s.empty() ? "none" : s;
  }
};

// A typed expression value during translation.
struct Value {
  Ex ex = 0;
  BaseType type = BaseType::Real;
  std::string enumName;
};

inline const char* typeWord(BaseType t) { return baseTypeName(t); }

inline bool isNumeric(BaseType t) { return t == BaseType::Real || t == BaseType::Integer; }

// A value that may be a record: its scalar fields by dotted suffix ("" for a scalar value).
using FieldValues = std::map<std::string, Value>;

struct FunctionInfo;
struct ExternalCall;
class ExternalFunction;
struct FunctionFrame;
struct ProgramBuilder;
struct CompiledFunction;
struct FunctionVar;
// A name bound to a value while translating: a for-iterator, or an element of an array
// operand handed to a scalar rule (arrays.cpp).
struct Binding {
  std::string name;
  Value value;
};

// An array value: dims (empty for a scalar) and its elements, row-major.
struct ArrayValue {
  std::vector<int> dims;
  std::vector<Value> elems;
  bool scalar() const { return dims.empty(); }
};

// The value of a function's input or output, or of an assignment in an algorithm: a scalar
// (fields {"": v}), a record's scalar fields by dotted suffix, or an array.
struct LocalValue {
  FieldValues fields;
  bool isArray = false;
  ArrayValue array;
  // A String input's value, known when the model is translated.
  std::optional<std::string> text;
};

// Instances named by a reference with slices: dims of the selection and the instances.
struct InstanceArray {
  std::vector<int> dims;
  std::vector<Instance*> elems;
};

// A conditional component waiting for its condition (conditional.cpp): the declaration, the
// modification it gets, and its place among its siblings.
struct PendingConditional {
  Instance* inst = nullptr;
  ClassDef* cls = nullptr;
  const lang::ComponentClause* clause = nullptr;
  const lang::ComponentDecl* decl = nullptr;
  Mod mod;
  std::size_t position = 0;
};

// An outer element waiting for its inner (inner_outer.cpp).
struct PendingOuter {
  Instance* inst = nullptr;
  ClassDef* cls = nullptr;
  const lang::ComponentClause* clause = nullptr;
  const lang::ComponentDecl* decl = nullptr;
  bool resolved = false;
};

// A component declaration found in a class or its bases, before it is instantiated.
struct DeclaredElement {
  const lang::ComponentClause* clause = nullptr;
  const lang::ComponentDecl* decl = nullptr;
  ClassDef* owner = nullptr;
};

struct PendingConnect {
  ComponentRef a, b;
  Scope scope;
  SourceLoc loc;
  std::vector<Binding> bindings;  // the for-iterators around the connect()
};

class Flattener {
 public:
  Flattener(Library& lib, ClassDef* top) : lib_(lib), topClass_(top) {}

  // Flatten the top class: instantiate, translate, connect, read the annotations.
  Model run();

 private:
  // --- Driver (flatten.cpp): the order of the passes, experiment annotation
  void readExperiment();
  // No variable named time; pre() outside when-clauses only of discrete-time variables.
  void checkTimeAndPre();

  // --- Instantiation (instantiate.cpp): class lookup, modifiers, the instance tree
  ClassDef* resolveClass(const ComponentRef& typeName, ClassDef* scope, bool* builtin,
                         BaseType* type, Instance* inst = nullptr);
  void elaborateClass(Instance& inst, ClassDef* cls, Mod mod);
  void makeLeaf(Instance& inst, BaseType type, ClassDef* enumClass, const Mod& mod);
  void addElements(Instance& inst, ClassDef* cls, const Mod& mod);
  void addComponent(Instance& inst, ClassDef* cls, const lang::ComponentClause& clause,
                    const lang::ComponentDecl& decl, const Mod& mod);

  // --- Conditional components (conditional.cpp): decided once the instance tree stands
  bool deferConditional(Instance& inst, ClassDef* cls, const lang::ComponentClause& clause,
                        const lang::ComponentDecl& decl, const Mod& mod);
  void completeInstanceTree();
  void decideConditional(std::size_t k);
  void markConditionParameters();
  bool refersToRemoved(const ComponentRef& ref, Scope scope) const;
  std::string removedNote(const Instance* holder, const std::string& name) const;

  // --- inner / outer (inner_outer.cpp): outer elements resolved through the instance hierarchy
  bool declareInnerOuter(Instance& inst, ClassDef* cls, const lang::ComponentClause& clause,
                         const lang::ComponentDecl& decl, const Mod& mod);
  bool resolveOuters(bool last);
  void checkInnerFits(const Instance& inner, const Instance& user, ClassDef* outerType,
                      bool outerBuiltin, BaseType outerBase, const SourceLoc& loc);
  Instance* defaultInner(const PendingOuter& p, ClassDef* type);
  void bindOuterClasses(Instance& inst, ClassDef* cls);

  // --- Expandable connectors (expandable.cpp): what each bus holds, from the connect()s
  void elaborateExpandableConnectors();

  // --- Redeclarations (redeclare.cpp): replaceable classes and components, constrainedby, class
  // lookup that sees an instance's redeclared classes and inherited classes
  ClassDef* lookupClass(const ComponentRef& ref, Scope scope);
  ClassDef* lookupClass(const std::vector<std::string>& parts, Scope scope, bool global);
  std::vector<ClassDef*> scopeChain(ClassDef* lexical);
  ClassDef* partOfView(ClassDef* derived, ClassDef* base);
  ClassDef* classExtendsBase(ClassDef* cls);
  ClassDef* memberClass(ClassDef* cls, const std::string& name);
  ClassDef* inheritedClass(ClassDef* cls, const std::string& name);
  ClassDef* shortBaseOf(ClassDef* cls, bool* builtin, BaseType* type, Scope* scope);
  ClassDef* calledFunction(const ComponentRef& ref, Scope scope);
  Mod beginClassElements(Instance& inst, ClassDef* cls, const Mod& mod);
  void registerClassRedeclaration(Instance& inst, ClassDef* cls, const std::string& name,
                                  const Redeclaration& r);
  std::pair<const lang::ComponentClause*, const lang::ComponentDecl*> redeclaredElement(
      Instance& inst, ClassDef* cls, const lang::ComponentClause& clause,
      const lang::ComponentDecl& decl, const Mod& mod);
  void checkConstraint(ClassDef* candidate, ClassDef* constraint, const SourceLoc& loc,
                       const std::string& element);

  // --- Variables (variables.cpp): scalar variables, their attributes and bindings
  void createVariables(Instance& inst);
  void translateAttributes();
  Value bindingValue(Instance& leaf);
  // Integer and Boolean parameters with fixed = false (initial_parameters.cpp).
  bool declaredNotFixed(Instance& leaf);
  bool bindFromInitialEquation(std::size_t var);
  void bindDiscreteInitialParameters();
  void checkAssignable(const Instance& leaf, const Value& val, const SourceLoc& loc);

  // --- Expressions (expressions.cpp): translation to the symbolic graph, name lookup, structural
  // evaluation
  bool isParameterSymbol(sym::SymbolId s) const;
  bool isTimeVarying(Ex e) const;
  bool isBooleanParameterCondition(Ex e) const;
  double evaluateStructural(Ex e, const SourceLoc& loc, const std::string& what);
  Value translate(const Expr& e, Scope scope);
  void requireNumeric(const Value& v, const SourceLoc& loc, const std::string& what);
  void requireType(const Value& v, BaseType t, const SourceLoc& loc, const std::string& what);
  Value translateBinary(const Expr& e, Scope scope);
  Value leafValue(Instance& leaf, const SourceLoc& loc);
  Instance* resolveInstance(const ComponentRef& ref, Scope scope, std::size_t* consumed);
  Value translateRef(const ComponentRef& ref, Scope scope);
  Value translateFixedRef(const ComponentRef& ref, Scope scope);
  // Run-time subscripts (array_expressions.cpp): the element a time-varying subscript picks.
  Value selectElement(const RuntimeSubscript& rs, const ComponentRef& ref, Scope scope,
                      const std::function<Value(const ComponentRef&)>& at);
  std::optional<Value> classConstant(const ComponentRef& ref, Scope scope);
  std::optional<Value> constantOf(ClassDef* cls, const std::string& name, const SourceLoc& loc,
                                  ClassDef* partOf = nullptr);

  // --- Built-in functions (builtins.cpp): calls, der(), pre(), CSV tables
  Value translateCall(const Expr& e, Scope scope);
  static std::string builtinName(const ClassDef& fn);
  std::pair<std::string, SourceLoc> stringValue(const Expr& e, Scope scope, int depth = 0);
  // --- Modelica Standard Tables run natively (standard_tables.cpp)
  struct StandardTable {
    bool timeTable = true;
    std::vector<std::vector<double>> rows;
    std::vector<double> x;
    std::vector<int> columns;
    int smoothness = 1, extrapolation = 2, timeEvents = 1;
    double startTime = -1.0e300, shiftTime = 0.0;
    std::string label;
    SourceLoc loc;
    std::map<int, std::uint32_t> graphTables;
    bool rangeAsserted = false;
  };
  Value externalObjectCall(const Expr& e, Scope scope, ClassDef* cls);
  bool nativeExternal(const FunctionInfo& info, const std::string& cName, const Expr& call);
  // An external "C" function compiled and loaded (external_c.cpp): sets its outputs in frame_.
  void externalC(const FunctionInfo& info, const Expr& call);
  // The C call of an external clause: its annotations and libraries (external_c.cpp).
  void describeExternalCall(const FunctionInfo& info, ExternalCall& c,
                            std::vector<std::string>* libraryDirs);
  // An external object compiled from C (external_objects.cpp): Obj(args) made now, its handle.
  Value compiledObject(const Expr& e, Scope scope, ClassDef* cls);
  bool isExternalObjectType(const ComponentRef& typeName, ClassDef* scope);
  std::shared_ptr<const ExternalFunction> objectDestructor(const FunctionInfo& ctor,
                                                           const SourceLoc& loc);
  std::map<const void*, std::shared_ptr<sym::FunctionProgram>> externalPrograms_;
  std::uint32_t standardColumn(double handle, double icol, const SourceLoc& loc);
  void requireInRange(double handle, Ex abscissa, const Expr& call);
  std::vector<std::vector<double>> readTableFile(const std::string& path, const std::string& name,
                                                 const SourceLoc& loc);
  std::vector<StandardTable> standardTables_;
  // --- String expressions known when the model is translated (strings.cpp)
  bool structuralCondition(const Expr& e, Scope scope);
  bool instantiationCondition(const Expr& e, Scope scope, const std::string& what);
  bool stringCondition(const Expr& e, Scope scope, const std::function<bool(const Expr&)>& other);
  bool mentionsString(const Expr& e, Scope scope);
  std::string stringOfValue(const Expr& call, Scope scope);
  bool isStringExpression(const Expr& e, Scope scope);
  const std::string* frameString(const Expr& e) const;
  std::string instanceName(const Expr& call, Scope scope);
  std::string resolveFile(const std::string& name, const SourceLoc& loc);
  std::vector<std::vector<double>> readCsv(const std::string& path, const SourceLoc& loc,
                                           bool gridHeader = false);
  static void requireIncreasing(const std::vector<double>& v, const std::string& what,
                                const SourceLoc& loc);
  Value tableCall(const Expr& e, Scope scope, const std::string& builtin);
  std::size_t preVariable(const Expr& arg, Scope scope);
  Value translateDer(const Expr& arg, Scope scope);

  // --- User functions and algorithms (functions.cpp, function_records.cpp, algorithms.cpp,
  // algorithm_when.cpp): calls inlined by symbolic execution of the algorithm, record values and
  // constructors, algorithm sections of models
  const FunctionInfo& functionInfo(ClassDef* fn, const SourceLoc& loc);
  std::vector<LocalValue> callFunction(const Expr& call, Scope scope, ClassDef* fn);
  std::vector<LocalValue> runFunction(const Expr& call, ClassDef* fn,
                                      const std::vector<std::optional<LocalValue>>& args);
  Value userCall(const Expr& call, Scope scope, ClassDef* fn);
  FieldValues recordValue(const Expr& e, Scope scope);
  ClassDef* resolveValueType(const ComponentRef& typeName, ClassDef* scope, BaseType* type,
                             std::string* enumName);
  void recordFields(ClassDef* rec, const std::string& prefix,
                    std::vector<std::pair<std::string, BaseType>>& out);
  std::vector<int> recordFieldDims(const std::vector<ExprPtr>& dims, ClassDef* rec,
                                   const std::string& field);
  void addFieldArrays(FunctionInfo& info, const FunctionVar& v);
  void instanceFields(Instance& inst, const std::string& prefix,
                      std::vector<std::pair<std::string, Instance*>>& out);
  bool isRecordTarget(const ComponentRef& ref, Scope scope);
  void recordBindingToFields(ClassDef* rec, Mod& mod, Instance* recordInst);
  std::optional<Value> frameValue(const ComponentRef& ref, Scope scope);
  void execute(const std::vector<lang::StatementPtr>& body, Scope scope, Ex& alive, Ex* broke);
  void executeAssign(const lang::Statement& st, Scope scope, Ex alive);
  void assignRuntimeSubscript(const RuntimeSubscript& rs, const ComponentRef& target,
                              const LocalValue& assigned, Scope scope, Ex alive,
                              const SourceLoc& loc);
  void insertAssignedPaths(const ComponentRef& ref, Scope scope, std::set<std::string>& paths);
  void executeWhen(const lang::Statement& st, Scope scope, Ex alive);
  void mergeWhenStatement(WhenClause clause, const std::set<int>& assigned, FunctionFrame& f);
  void assignLocal(const ComponentRef& target, const LocalValue& value, Scope scope, Ex alive,
                   const SourceLoc& loc);
  // Arrays in functions (function_arrays.cpp): sizes of a function's array variables, element
  // selection by subscripts and slices, reads and whole-array results of calls.
  const FunctionVar* frameArrayVar(const ComponentRef& ref, Scope scope) const;
  std::vector<int> functionVarDims(const FunctionVar& v, const ArrayValue* binding);
  std::vector<std::string> frameSelection(const ComponentRef& ref, const FunctionVar& v,
                                          Scope scope, std::vector<int>* keptDims);
  ArrayValue frameArray(const ComponentRef& ref, const FunctionVar& v, Scope scope);
  ClassDef* userFunctionOf(const Expr& call, Scope scope);
  bool returnsArray(ClassDef* fn, const SourceLoc& loc);
  ArrayValue arrayCall(const Expr& call, Scope scope, ClassDef* fn);
  Value algorithmLeafValue(Instance& leaf, const SourceLoc& loc);
  std::vector<Value> loopValues(const Expr& range, Scope scope);
  bool addRecordEquation(const lang::Equation& eq, Scope scope, std::vector<Equation>& out);
  // Functions run at simulation time (function_programs.cpp): a call whose algorithm cannot be
  // unrolled compiles the function into a program (loops and branches on time-varying values
  // become steps) and calls it; its outputs are call nodes.
  std::vector<LocalValue> runtimeCall(const Expr& call, ClassDef* fn,
                                      const std::vector<std::optional<LocalValue>>& args,
                                      const std::string& where);
  void compileAssert(const lang::Statement& st, Scope scope, Ex alive);
  void flushFrame(std::vector<std::uint32_t> extraSlots = {}, std::vector<Ex> extraValues = {});
  std::uint32_t newSlot();
  Ex slotSymbol(std::uint32_t slot);
  void compileWhile(const lang::Statement& st, Scope scope, Ex& alive);
  bool compileIf(const lang::Statement& st, Scope scope, Ex alive);
  void addAlgorithm(const std::vector<lang::StatementPtr>& body, Scope scope,
                    std::vector<Equation>& out);
  Value externalBuiltin(const FunctionInfo& info, Scope scope);

  // --- Equations (equations.cpp): equation sections, when, if, assert
  void collectEquations(Instance& inst);
  void addEquation(const lang::Equation& eq, Scope scope, std::vector<Equation>& out, bool initial);
  void addWhen(const lang::Equation& eq, Scope scope);
  WhenAction whenAction(const lang::Equation& eq, Scope scope);
  // The actions of one statement of a when-branch: arrays assigned element by element,
  // for-loops unrolled (arrays.cpp).
  void whenActions(const lang::Equation& eq, Scope scope, std::vector<WhenAction>& out);
  void whenTupleActions(const lang::Equation& eq, Scope scope, std::vector<WhenAction>& out);
  void addAssertion(const Expr& call, Scope scope);
  std::string assertMessage(const Expr& msg, Scope scope);
  bool assertionLevelIsWarning(const Expr* level);
  void addIfEquation(const lang::Equation& eq, Scope scope, std::vector<Equation>& out,
                     bool initial);

  // --- cardinality() (cardinality.cpp): connect() occurrences of a connector
  void countConnections();
  Value translateCardinality(const Expr& e, Scope scope);
  // Translate an if-clause's condition or an assert's, where cardinality() is allowed.
  template <typename F>
  Value inCardinalityContext(F translateInner) {
    ++cardinalityContext_;
    Value v = translateInner();
    --cardinalityContext_;
    return v;
  }

  // --- Connections (connections.cpp): connection sets, potential and flow equations
  void connectorLeaves(Instance& c, const std::string& prefix,
                       std::vector<std::pair<std::string, Instance*>>& out);
  InstanceArray connectorOf(const ComponentRef& ref, Scope scope, bool* outside);
  std::size_t findSet(std::size_t k);
  void generateConnections();
  // Visits the equations of every instance as the model's structure selects them: `leaf` gets
  // each equation `relevant` accepts that is not a for- or if-equation; for-equations are
  // unrolled with their iterator bound, if-equations entered in the branch whose condition
  // `holds` (nullopt: the condition varies in time, and the if-equation is skipped).
  void walkStructuralEquations(
      const std::function<bool(const lang::Equation&)>& relevant,
      const std::function<std::optional<bool>(const Expr& condition, Scope)>& holds,
      const std::function<void(const lang::Equation&, Scope)>& leaf);

  // --- Overconstrained connections (overconstrained.cpp): the virtual connection graph of
  // overdetermined records, its spanning trees, Connections operators, equalityConstraint
  bool isOverdetermined(Instance& inst);
  void overdeterminedParts(Instance& c, const std::string& prefix,
                           std::vector<std::pair<std::string, Instance*>>& out);
  Instance* connectionsArgument(const Expr& call, std::size_t k, Scope scope);
  void connectionsStatement(const lang::Equation& eq, Scope scope);
  void buildConnectionGraph();
  Value connectionsCall(const Expr& e, Scope scope);
  void requireGraphFor(Instance& a);
  std::set<const Instance*> brokenLeaves(Instance& a, Instance& b);
  void addEqualityConstraints();

  // --- Stream variables (streams.cpp): inStream() of the stream connection sets
  struct StreamSums {
    // Sums of w_k h_k and of w_k over members [0, i) (prefix) and [i, n) (suffix).
    std::vector<Ex> weightedPrefix, weightPrefix, weightedSuffix, weightSuffix;
  };
  std::pair<Ex, Ex> streamOutflow(std::size_t k, int depth);
  const StreamSums& streamSums(std::size_t set, int depth);
  std::optional<Ex> mixOfOthers(std::size_t key, int depth);
  Ex inStreamValue(std::size_t var, int depth);
  Ex outsideStreamValue(std::size_t key);
  void addOutsideStreamEquations();
  std::size_t flowOfStream(std::size_t v);
  void resolveInStreams();

  // --- Arrays (arrays.cpp, array_builtins.cpp): dimensions, subscripts, array expressions,
  // array equations and for-equations, all scalarised here
  double instantiationValue(const Expr& e, Scope scope, const std::string& what, int depth = 0);
  std::vector<int> declaredDims(const lang::ComponentClause& clause,
                                const lang::ComponentDecl& decl, Scope scope);
  void addArrayComponent(Instance& inst, ClassDef* cls, const lang::ComponentClause& clause,
                         const lang::ComponentDecl& decl, const Mod& effective,
                         std::vector<int> dims);
  void markDimensionParameters();
  // Sizes and values at instantiation from elements declared later and whole arrays
  // (array_shapes.cpp).
  std::optional<DeclaredElement> declarationOf(ClassDef* cls, const std::string& name, int depth);
  const Expr* elementBinding(Instance& inst, const DeclaredElement& d, Scope* where);
  std::optional<double> laterElementValue(const ComponentRef& ref, Scope scope,
                                          const std::string& what, int depth);
  std::optional<std::vector<int>> instantiationShape(const Expr& e, Scope scope,
                                                     const std::string& what, int depth);
  std::vector<double> instantiationElements(const Expr& e, Scope scope, const std::string& what,
                                            int depth);
  const Value* boundName(const ComponentRef& ref) const;
  bool mayBeArray(const Expr& e, Scope scope);
  bool knownScalar(const Expr& e, Scope scope);
  InstanceArray resolveArrayRef(const ComponentRef& ref, Scope scope);
  std::vector<int> subscriptIndices(const Expr& s, int size, Scope scope, bool* sliced,
                                    const std::string& what);
  ArrayValue translateArray(const Expr& e, Scope scope);
  ArrayValue translateArrayBinary(const Expr& e, Scope scope);
  ArrayValue translateArrayCall(const Expr& e, Scope scope);
  ArrayValue translateConstructor(const Expr& e, Scope scope);
  ArrayValue translateMatrix(const Expr& e, Scope scope);
  ArrayValue applyElementwise(const Expr& e, Scope scope);
  std::vector<Value> rangeValues(const Expr& range, Scope scope, const std::string& what);
  template <typename F>
  void forEachIteration(const std::vector<lang::ForIterator>& its, std::size_t k, Scope scope,
                        F body);
  Value translateScalar(const Expr& e, Scope scope, const std::string& what);
  Value modValue(const Mod& m, const std::string& what);
  void addArrayEquation(const lang::Equation& eq, Scope scope, std::vector<Equation>& out);
  void addForEquation(const lang::Equation& eq, Scope scope, std::vector<Equation>& out,
                      bool initial);
  std::string arrayWhere(Scope scope) const;

  // --- Optimization problems (optimica.cpp): objective, constraints, free parameters
  std::optional<Value> pointValue(const Expr& e, Scope scope);
  Ex optimizationExpr(const Expr& e, Scope scope, const std::string& what);
  Ex optimizationParameter(const Expr& e, const std::string& what);
  void readOptimization();

  // Translate with relations as plain values that generate no events: noEvent(), smooth(),
  // when-branches, assertions and optimization expressions.
  template <typename F>
  Value withoutEvents(F translateInner) {
    ++noEventDepth_;
    Value v = translateInner();
    --noEventDepth_;
    return v;
  }

  Library& lib_;
  ClassDef* topClass_;
  Model model_;
  Instance root_;
  std::vector<Instance*> leaves_;
  std::vector<PendingConnect> connects_;
  std::vector<std::size_t> parentSet_;
  std::unordered_map<int, Value> bindingCache_;
  std::unordered_set<int> bindingInProgress_;
  std::unordered_set<std::size_t> evalGuard_;
  std::map<std::string, Value> constantCache_;
  std::set<std::string> constantGuard_;
  int inheritDepth_ = 0;
  // cardinality(): the counts by connector, made on first use; where it may be used.
  std::map<const Instance*, int> connectionCount_;
  bool connectionsCounted_ = false;
  int countingConnections_ = 0;
  int cardinalityContext_ = 0;
  // The connection graph of overdetermined records (built on first need), whether a
  // Connections operator was met, and whether the graph is being built.
  std::shared_ptr<ConnectionGraph> graph_;
  bool overconstrainedSeen_ = false;
  int buildingGraph_ = 0;
  int noEventDepth_ = 0;
  // Set while translating an optimization's objective and constraints (finalTime, x(finalTime)).
  bool optimizationContext_ = false;
  std::vector<std::pair<EquationPtr, ClassDef*>> constraints_;
  std::map<Ex, std::size_t> relationIndex_;
  std::map<std::size_t, std::vector<std::size_t>> streamSets_;
  std::unordered_map<std::size_t, std::size_t> streamSetOf_;
  std::unordered_map<std::size_t, Ex> inStreamMemo_;
  std::unordered_map<std::size_t, StreamSums> streamSums_;
  struct OutsideStream {
    std::size_t key;
    SourceLoc loc;
    std::string origin;
  };
  std::vector<OutsideStream> outsideStreams_;
  std::map<std::string, std::uint32_t> tableIds_;
  // User functions: what each declares, the frame of the algorithm being executed, call depth.
  std::map<ClassDef*, std::shared_ptr<FunctionInfo>> functions_;
  FunctionFrame* frame_ = nullptr;
  int callDepth_ = 0;
  // The program being built while a function is compiled (null otherwise), the functions
  // being executed (innermost last), and the compiled functions by signature.
  ProgramBuilder* program_ = nullptr;
  // The assertions that run-time subscripts added (an if-expression guards them by its branch).
  std::vector<std::size_t> subscriptAssertions_;
  std::vector<const ClassDef*> running_;
  std::map<std::string, std::shared_ptr<CompiledFunction>> compiled_;
  // Names bound while translating (for-iterators, elements of array operands), innermost last.
  std::vector<Binding> bindings_;
  // Sizes of the dimensions whose subscripts are being read, for 'end'.
  std::vector<int> endSizes_;
  // Parameters that gave an array dimension (structural once variables exist).
  std::vector<Instance*> dimensionParams_;
  // Parameters declared after the arrays whose sizes they gave: (instance, element name).
  std::vector<std::pair<Instance*, std::string>> laterDimensionParams_;
  int placeholderCount_ = 0;
  // Conditional components and outer elements waiting for the whole instance tree, the
  // declarations being admitted past those checks, and the parameters that decide conditions.
  std::vector<PendingConditional> conditionals_;
  std::map<Instance*, std::size_t> admittedConditionals_;
  const lang::ComponentDecl* admittingConditional_ = nullptr;
  std::vector<PendingOuter> outers_;
  const lang::ComponentDecl* admittingInner_ = nullptr;
  std::vector<std::pair<Instance*, std::string>> conditionParams_;

  // Redeclarations (redeclare.cpp): the classes whose elements each instance holds, its
  // redeclared class elements by name, short classes made by a redeclaration (their base and
  // the scope of their modifiers), component types fixed by a redeclaration, inherited classes
  // re-rooted in the class that inherits them.
  std::map<const Instance*, std::set<const ClassDef*>> elementClasses_;
  std::map<const Instance*, std::map<std::string, ClassBinding>> classRedecls_;
  std::map<const ClassDef*, Scope> shortRedecls_;
  // A re-rooted class: after the class it was re-rooted in, lookup goes on here.
  std::map<const ClassDef*, ClassDef*> rerootResume_;
  std::map<std::pair<const ClassDef*, const ClassDef*>, ClassDef*> views_;
  std::map<const ComponentRef*, ClassDef*> redeclaredTypes_;
  std::map<std::pair<const ClassDef*, std::string>, ClassDef*> inheritedClasses_;
  std::vector<std::shared_ptr<ClassDef>> madeClasses_;
  std::vector<std::shared_ptr<lang::ComponentClause>> madeClauses_;
  std::vector<std::shared_ptr<lang::ComponentDecl>> madeDecls_;
};

}  // namespace pneumo::flat::detail
