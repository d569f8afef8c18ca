#include "codegen/split.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>
#include <unordered_map>

#include "codegen/templates.h"
#include "engine/lang/diagnostics.h"
#include "engine/structure/compiled_model.h"

namespace pneumo::codegen {

using lang::ModelError;
using sym::Ex;
using sym::SymbolId;

namespace {

bool under(const std::string& name, const std::string& prefix) {
  return name.size() > prefix.size() && name.compare(0, prefix.size(), prefix) == 0 &&
         name[prefix.size()] == '.';
}

// A top-level name for a channel: rig.theta_meas -> rig_theta_meas.
std::string channelName(std::string name) {
  std::replace(name.begin(), name.end(), '.', '_');
  return name;
}

bool isValue(const flat::Variable& v) {
  return v.variability == flat::Variability::Parameter ||
         v.variability == flat::Variability::Constant;
}

// What an expression reads: variables (values, derivatives, pre()), relations and samples,
// following relations and samples into their own expressions.
struct Reads {
  std::set<int> vars, relations, samples;
};

class Splitter {
 public:
  Splitter(const flat::Model& m, const std::string& controller, const std::string& plant)
      : m_(m), controller_(controller), plant_(plant) {}

  SplitModels run() {
    const std::size_t nv = m_.variables.size();
    isPlant_.assign(nv, false);
    bool anyPlant = false, anyController = false;
    for (std::size_t v = 0; v < nv; ++v) {
      isPlant_[v] = under(m_.variables[v].name, plant_);
      anyPlant = anyPlant || isPlant_[v];
      anyController = anyController || under(m_.variables[v].name, controller_);
    }
    if (!anyPlant) {
      throw ModelError(
          m_.loc, "codegen: --plant " + plant_ + ": model '" + m_.name + "' has no component '" +
                      plant_ + "'; name a component of the top level (for example --plant rig)");
    }
    if (!anyController) {
      throw ModelError(m_.loc, "codegen: --controller " + controller_ + ": model '" + m_.name +
                                   "' has no component '" + controller_ +
                                   "' outside the plant; name a component of the top level (for "
                                   "example --controller ctrl)");
    }
    if (under(controller_ + ".x", plant_) || controller_ == plant_) {
      throw ModelError(m_.loc, "codegen: the controller '" + controller_ +
                                   "' must not be part of the plant '" + plant_ + "'");
    }
    // Each equation, initial equation, assertion and when-clause to its side: mixed ones to
    // the controller side (they read the plant's measurements or drive its inputs).
    Part controllerSide, plantSide;
    auto place = [&](const Reads& r, auto push) {
      bool plantVar = false, otherVar = false;
      for (int v : r.vars) {
        if (isValue(m_.variables[v])) continue;
        (isPlant_[v] ? plantVar : otherVar) = true;
      }
      push(otherVar || !plantVar ? controllerSide : plantSide);
    };
    for (std::size_t i = 0; i < m_.equations.size(); ++i) {
      Reads r = readsOf({m_.equations[i].lhs, m_.equations[i].rhs});
      place(r, [&](Part& p) { p.equations.push_back(static_cast<int>(i)); });
    }
    for (std::size_t i = 0; i < m_.initialEquations.size(); ++i) {
      Reads r = readsOf({m_.initialEquations[i].lhs, m_.initialEquations[i].rhs});
      place(r, [&](Part& p) { p.initialEquations.push_back(static_cast<int>(i)); });
    }
    for (std::size_t i = 0; i < m_.assertions.size(); ++i) {
      Reads r = readsOf({m_.assertions[i].condition});
      place(r, [&](Part& p) { p.assertions.push_back(static_cast<int>(i)); });
    }
    for (std::size_t i = 0; i < m_.whenClauses.size(); ++i) {
      std::vector<Ex> roots;
      Reads r;
      addWhen(static_cast<int>(i), roots, r);
      Reads more = readsOf(roots);
      r.vars.insert(more.vars.begin(), more.vars.end());
      place(r, [&](Part& p) { p.whens.push_back(static_cast<int>(i)); });
    }
    // The boundary: plant variables the controller side reads or drives.
    const Reads controllerReads = readsOfPart(controllerSide);
    SplitModels out;
    std::set<int> measured, commanded;
    for (int v : controllerReads.vars) {
      const flat::Variable& var = m_.variables[v];
      if (!isPlant_[v] || isValue(var)) continue;
      if (var.causality == flat::Causality::Input) {
        commanded.insert(v);
      } else {
        measured.insert(v);
      }
    }
    if (commanded.empty()) {
      throw ModelError(m_.loc, "codegen: the controller side of '" + m_.name +
                                   "' drives none of the plant '" + plant_ +
                                   "''s inputs; the plant needs input connectors (RealInput) "
                                   "connected to the controller side");
    }
    for (int v : measured) out.measured.push_back(channelName(m_.variables[v].name));
    for (int v : commanded) out.commanded.push_back(channelName(m_.variables[v].name));
    // The controller: every variable outside the plant, the channels, parameters it uses.
    {
      std::set<int> keep(measured.begin(), measured.end());
      keep.insert(commanded.begin(), commanded.end());
      for (std::size_t v = 0; v < m_.variables.size(); ++v) {
        if (!isPlant_[v] && !isValue(m_.variables[v])) keep.insert(static_cast<int>(v));
      }
      std::unordered_map<int, Channel> channels;
      for (int v : measured) channels[v] = Channel::Input;
      for (int v : commanded) channels[v] = Channel::Output;
      out.controller = build(controllerSide, keep, channels, m_.name + "_controller");
    }
    // The plant: its own variables; its inputs are the commanded, its outputs the measured.
    {
      std::set<int> keep;
      for (std::size_t v = 0; v < m_.variables.size(); ++v) {
        if (isPlant_[v] && !isValue(m_.variables[v])) keep.insert(static_cast<int>(v));
      }
      std::unordered_map<int, Channel> channels;
      for (int v : measured) channels[v] = Channel::Output;
      for (int v : commanded) channels[v] = Channel::Input;
      out.plant = build(plantSide, keep, channels, m_.name + "_plant");
    }
    return out;
  }

 private:
  struct Part {
    std::vector<int> equations, initialEquations, assertions, whens;
  };
  enum class Channel { Input, Output };

  // A when-clause's conditions and action values into roots; the variables it assigns into r.
  void addWhen(int clause, std::vector<Ex>& roots, Reads& r) const {
    for (const flat::WhenBranch& b : m_.whenClauses[clause].branches) {
      roots.insert(roots.end(), b.conditions.begin(), b.conditions.end());
      for (const flat::WhenAction& a : b.actions) {
        roots.push_back(a.value);
        if (a.var >= 0) r.vars.insert(a.var);
      }
    }
  }

  Reads readsOf(const std::vector<Ex>& roots) const {
    Reads r;
    std::vector<Ex> todo = roots;
    while (!todo.empty()) {
      const Ex e = todo.back();
      todo.pop_back();
      for (SymbolId s : m_.graph.symbols(e)) {
        if (flat::isVarSymbol(s)) {
          r.vars.insert(static_cast<int>(flat::varOfSymbol(s)));
        } else if (flat::isPreSymbol(s)) {
          r.vars.insert(static_cast<int>(s - flat::kPreBase));
        } else if (flat::isRelationSymbol(s)) {
          const int k = static_cast<int>(s - flat::kRelationBase);
          if (r.relations.insert(k).second) {
            todo.push_back(m_.relations[k].a);
            todo.push_back(m_.relations[k].b);
          }
        } else if (flat::isSampleSymbol(s)) {
          const int k = static_cast<int>(s - flat::kSampleBase);
          if (r.samples.insert(k).second) {
            todo.push_back(m_.samples[k].start);
            todo.push_back(m_.samples[k].interval);
          }
        }
      }
    }
    return r;
  }

  Reads readsOfPart(const Part& p) const {
    std::vector<Ex> roots;
    Reads r;
    for (int i : p.equations) {
      roots.push_back(m_.equations[i].lhs);
      roots.push_back(m_.equations[i].rhs);
    }
    for (int i : p.initialEquations) {
      roots.push_back(m_.initialEquations[i].lhs);
      roots.push_back(m_.initialEquations[i].rhs);
    }
    for (int i : p.assertions) roots.push_back(m_.assertions[i].condition);
    for (int i : p.whens) addWhen(i, roots, r);
    Reads more = readsOf(roots);
    r.vars.insert(more.vars.begin(), more.vars.end());
    r.relations = more.relations;
    r.samples = more.samples;
    return r;
  }

  // The attribute expressions of a variable (binding, start, bounds, nominal).
  static std::vector<Ex> attributes(const flat::Variable& v) {
    std::vector<Ex> roots;
    for (const auto* a : {&v.binding, &v.start, &v.min, &v.max, &v.nominal, &v.initialGuess}) {
      if (*a) roots.push_back(**a);
    }
    return roots;
  }

  flat::Model build(const Part& part, std::set<int> keep,
                    const std::unordered_map<int, Channel>& channels, const std::string& name) {
    // Everything the part reads, and the parameters the kept variables' attributes need.
    Reads reads = readsOfPart(part);
    for (int v : reads.vars) {
      if (isValue(m_.variables[v])) keep.insert(v);
    }
    std::vector<int> todo(keep.begin(), keep.end());
    while (!todo.empty()) {
      const int v = todo.back();
      todo.pop_back();
      Reads a = readsOf(attributes(m_.variables[v]));
      for (int w : a.vars) {
        if (keep.count(w)) continue;
        if (!isValue(m_.variables[w])) {
          throw ModelError(m_.variables[v].loc, "codegen: cannot split '" + m_.name +
                                                    "': an attribute of '" + m_.variables[v].name +
                                                    "' uses '" + m_.variables[w].name +
                                                    "' from the other side of the split");
        }
        keep.insert(w);
        todo.push_back(w);
      }
      reads.relations.insert(a.relations.begin(), a.relations.end());
      reads.samples.insert(a.samples.begin(), a.samples.end());
    }
    flat::Model s;
    s.name = name;
    s.loc = m_.loc;
    s.graph = m_.graph;
    s.experiment = m_.experiment;
    // New indices; symbols of the kept variables, relations and samples move to them.
    std::unordered_map<int, int> index;
    for (int v : keep) {
      index[v] = static_cast<int>(s.variables.size());
      flat::Variable var = m_.variables[v];
      auto c = channels.find(v);
      if (c != channels.end()) {
        var.name = channelName(var.name);
        var.causality =
            c->second == Channel::Input ? flat::Causality::Input : flat::Causality::Output;
        var.topLevelInput = c->second == Channel::Input;
        if (var.topLevelInput) var.binding.reset();
      }
      s.variables.push_back(var);
    }
    std::unordered_map<SymbolId, Ex> map;
    for (const auto& [old, now] : index) {
      map[flat::valueSymbol(old)] = s.graph.symbol(flat::valueSymbol(now));
      map[flat::derSymbol(old)] = s.graph.symbol(flat::derSymbol(now));
      map[flat::preSymbol(old)] = s.graph.symbol(flat::preSymbol(now));
    }
    std::vector<int> relations(reads.relations.begin(), reads.relations.end());
    std::vector<int> samples(reads.samples.begin(), reads.samples.end());
    for (std::size_t k = 0; k < relations.size(); ++k)
      map[flat::relationSymbol(relations[k])] = s.graph.symbol(flat::relationSymbol(k));
    for (std::size_t k = 0; k < samples.size(); ++k)
      map[flat::sampleSymbol(samples[k])] = s.graph.symbol(flat::sampleSymbol(k));
    auto moved = [&](Ex e) { return s.graph.substitute(e, map); };
    for (flat::Variable& v : s.variables) {
      for (auto* a : {&v.binding, &v.start, &v.min, &v.max, &v.nominal, &v.initialGuess}) {
        if (*a) *a = moved(**a);
      }
    }
    for (int k : relations) {
      flat::Relation r = m_.relations[k];
      r.a = moved(r.a);
      r.b = moved(r.b);
      s.relations.push_back(r);
    }
    for (int k : samples) {
      flat::Sample smp = m_.samples[k];
      smp.start = moved(smp.start);
      smp.interval = moved(smp.interval);
      s.samples.push_back(smp);
    }
    for (int i : part.equations) {
      flat::Equation e = m_.equations[i];
      e.lhs = moved(e.lhs);
      e.rhs = moved(e.rhs);
      s.equations.push_back(e);
    }
    for (int i : part.initialEquations) {
      flat::Equation e = m_.initialEquations[i];
      e.lhs = moved(e.lhs);
      e.rhs = moved(e.rhs);
      s.initialEquations.push_back(e);
    }
    for (int i : part.assertions) {
      flat::Assertion a = m_.assertions[i];
      a.condition = moved(a.condition);
      s.assertions.push_back(a);
    }
    for (int i : part.whens) {
      flat::WhenClause w = m_.whenClauses[i];
      for (flat::WhenBranch& b : w.branches) {
        for (Ex& c : b.conditions) c = moved(c);
        for (flat::WhenAction& a : b.actions) {
          a.value = moved(a.value);
          if (a.var >= 0) a.var = index.at(a.var);
        }
      }
      s.whenClauses.push_back(w);
    }
    return s;
  }

  const flat::Model& m_;
  std::string controller_, plant_;
  std::vector<bool> isPlant_;
};

void writeText(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write '" + path.string() + "' (is the device full?)");
}

}  // namespace

SplitModels splitModel(const flat::Model& model, const std::string& controller,
                       const std::string& plant) {
  return Splitter(model, controller, plant).run();
}

Result generateSplit(const flat::Model& model, const Options& options, const std::string& directory,
                     const InitialPointFn& initialPointOf) {
  SplitModels split = splitModel(model, options.controller, options.plant);
  std::string base = options.name.empty() ? model.name : options.name;
  for (char& ch : base)
    ch = std::isalnum(static_cast<unsigned char>(ch))
             ? static_cast<char>(std::tolower(static_cast<unsigned char>(ch)))
             : '_';
  const std::filesystem::path dir(directory);
  Options c = options, p = options;
  c.name = base + "_controller";
  p.name = base + "_plant";
  c.fmu = false;
  const structure::CompiledModel controller =
      structure::compileStructure(std::move(split.controller));
  const structure::CompiledModel plant = structure::compileStructure(std::move(split.plant));
  Result rc = generate(controller, c, (dir / "controller").string(), initialPointOf(controller));
  Result rp = generate(plant, p, (dir / "plant").string(), initialPointOf(plant));
  Result r;
  r.name = base;
  r.directory = directory;
  r.step = rc.step;
  for (const std::string& f : rc.files) r.files.push_back("controller/" + f);
  for (const std::string& f : rp.files) r.files.push_back("plant/" + f);
  std::string channels;
  for (const std::string& s : split.measured) channels += (channels.empty() ? "" : ", ") + s;
  r.notes.push_back(
      "controller " + options.controller +
      " (and what the top level computes around it) in controller/, its device inputs: " +
      channels);
  channels.clear();
  for (const std::string& s : split.commanded) channels += (channels.empty() ? "" : ", ") + s;
  r.notes.push_back("plant " + options.plant +
                    " in plant/, its inputs (the controller's outputs): " + channels);
  for (const std::string& n : rc.notes) r.notes.push_back("controller: " + n);
  for (const std::string& n : rp.notes) r.notes.push_back("plant: " + n);
  // The coupled SIL: the plant steps on the held commands, the controller samples its new outputs.
  const std::vector<std::pair<std::string, std::string>> placeholders = {{"TEMPLATE_NAME", base}};
  writeText(dir / (base + "_cosim.cpp"), filledTemplate("cosim_main.cpp", placeholders));
  writeText(dir / "CMakeLists.txt", filledTemplate("split_cmakelists.txt", placeholders));
  r.files.push_back(base + "_cosim.cpp");
  r.files.push_back("CMakeLists.txt");
  return r;
}

}  // namespace pneumo::codegen
