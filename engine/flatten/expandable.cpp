// Expandable connectors (Modelica 3.6, section 9.1.3), as signal buses use them: before the
// variables are made, the connect() equations decide what each bus holds. A connect() to a
// member of a bus (bus.name or bus.sub.name) makes that member a connector of the bus: a
// declared member is kept, an undeclared one is added with the type of the other side. Buses
// connected to each other hold the union of their members. A declared member that no
// connection uses is removed, as the specification says (it is not part of the bus).
#include <algorithm>
#include <functional>
#include <set>

#include "engine/flatten/flattener.h"

namespace pneumo::flat::detail {

namespace {

bool isExpandable(const Instance* inst) {
  return inst && !inst->isBuiltin && inst->isConnector && inst->cls && inst->cls->expandable;
}

// The connect() equations written in an instance, with the instance they are resolved in.
void collectConnects(Instance& inst,
                     std::vector<std::pair<const lang::Equation*, Instance*>>& out) {
  std::function<void(const lang::Equation&)> visit = [&](const lang::Equation& eq) {
    if (eq.kind == EquationKind::Connect) {
      out.push_back({&eq, &inst});
    } else if (eq.kind == EquationKind::If || eq.kind == EquationKind::For) {
      for (const auto& branch : eq.branches)
        for (const EquationPtr& inner : branch) visit(*inner);
    }
  };
  for (const auto& [eq, cls] : inst.equations) visit(*eq);
  for (auto& child : inst.children) collectConnects(*child, out);
}

// The instance a connect() argument names, or null (subscripted names are left to the
// connection pass). *bus and *member are set when the last part is a member of an expandable
// connector, declared or not (then the result is null and *member is its name).
// Every member of a bus the name passes through goes into *members.
Instance* resolveSide(const ComponentRef& ref, Instance* scope, Instance** bus, std::string* member,
                      std::vector<Instance*>* members) {
  *bus = nullptr;
  member->clear();
  Instance* cur = scope;
  for (std::size_t i = 0; i < ref.parts.size(); ++i) {
    if (!ref.parts[i].subscripts.empty()) return nullptr;
    Instance* next = cur->find(ref.parts[i].name);
    if (i > 0 && isExpandable(cur) && i + 1 == ref.parts.size()) {
      *bus = cur;
      *member = ref.parts[i].name;
    }
    if (!next) return nullptr;
    if (i > 0 && isExpandable(cur)) members->push_back(next);
    cur = next;
  }
  return cur;
}

// A member added to bus for a connection to other (a scalar signal).
Instance* addMember(Instance& bus, const std::string& name, const Instance& other,
                    const SourceLoc& loc) {
  auto member = std::make_unique<Instance>();
  member->name = name;
  member->path = bus.path.empty() ? name : bus.path + "." + name;
  member->parent = &bus;
  member->declaredIn = bus.cls;
  member->isBuiltin = true;
  member->builtin = other.builtin;
  member->enumClass = other.enumClass;
  member->typeName = other.typeName;
  member->variability = other.variability;
  member->isConnector = true;
  member->loc = loc;
  Instance* raw = member.get();
  bus.byName[name] = raw;
  bus.children.push_back(std::move(member));
  return raw;
}

}  // namespace

void Flattener::elaborateExpandableConnectors() {
  std::vector<std::pair<const lang::Equation*, Instance*>> connects;
  collectConnects(root_, connects);
  std::set<Instance*> used;
  // Buses joined by connect(bus, bus): a union of members, by their paths.
  std::map<Instance*, Instance*> setOf;
  std::function<Instance*(Instance*)> rootOf = [&](Instance* b) {
    auto it = setOf.find(b);
    if (it == setOf.end() || it->second == b) return b;
    return it->second = rootOf(it->second);
  };
  for (const auto& [eq, scope] : connects) {
    Instance *busA = nullptr, *busB = nullptr;
    std::string memberA, memberB;
    std::vector<Instance*> passed;
    Instance* a = resolveSide(eq->a, scope, &busA, &memberA, &passed);
    Instance* b = resolveSide(eq->b, scope, &busB, &memberB, &passed);
    used.insert(passed.begin(), passed.end());
    // A member not declared: it takes the other side's type (a scalar signal).
    auto addIfMissing = [&](Instance*& side, Instance* bus, const std::string& member,
                            Instance* other, const ComponentRef& ref) {
      if (side || !bus) return;
      if (!other) return;
      if (!other->isBuiltin) {
        throw ModelError(
            ref.loc, "connect(): '" + ref.str() +
                         "' is not declared in the expandable connector '" + bus->path +
                         "' and the other side is a connector with components ('" + other->path +
                         "'); declare '" + member + "' in " + Library::fullName(bus->cls) +
                         " (a sub-bus), or connect its signals one by one");
      }
      side = addMember(*bus, member, *other, ref.loc);
    };
    addIfMissing(a, busA, memberA, b, eq->a);
    addIfMissing(b, busB, memberB, a, eq->b);
    for (auto [side, bus] : {std::pair{a, busA}, std::pair{b, busB}}) {
      if (!side || !bus) continue;
      used.insert(side);
      // A scalar member of a bus is a connector once something is connected to it.
      if (side->isBuiltin) side->isConnector = true;
    }
    if (isExpandable(a) && isExpandable(b)) {
      used.insert(a);
      used.insert(b);
      Instance *ra = rootOf(a), *rb = rootOf(b);
      setOf.emplace(a, a);
      setOf.emplace(b, b);
      if (ra != rb) setOf[rootOf(rb)] = rootOf(ra);
    }
  }
  // Connected buses hold the same members: what one has used, every other gets (added with
  // the same type when it lacks it), until nothing changes (sub-buses gain members too).
  for (bool changed = true; changed;) {
    changed = false;
    std::map<Instance*, std::vector<Instance*>> sets;
    for (const auto& [bus, parent] : setOf) sets[rootOf(bus)].push_back(bus);
    for (auto& [root, buses] : sets) {
      std::map<std::string, Instance*> members;
      for (Instance* bus : buses) {
        for (auto& child : bus->children) {
          if (used.count(child.get()) && !members.count(child->name))
            members[child->name] = child.get();
        }
      }
      for (Instance* bus : buses) {
        for (const auto& [name, model] : members) {
          Instance* mine = bus->find(name);
          if (!mine) {
            if (!model->isBuiltin) {
              throw ModelError(model->loc, "the sub-bus '" + model->path +
                                               "' is connected to a bus that does not declare '" +
                                               name + "' (" + bus->path +
                                               "); declare it in both expandable connectors");
            }
            mine = addMember(*bus, name, *model, model->loc);
          }
          if (used.insert(mine).second) changed = true;
          if (mine->isBuiltin) mine->isConnector = true;
          // A sub-bus in two connected buses: the two are connected.
          if (isExpandable(mine) && isExpandable(model) && rootOf(mine) != rootOf(model)) {
            setOf.emplace(mine, mine);
            setOf.emplace(model, model);
            setOf[rootOf(mine)] = rootOf(model);
            changed = true;
          }
        }
      }
    }
  }

  // Declared members nothing is connected to are not part of their bus; members in name order,
  // so that connected buses list theirs alike.
  std::function<void(Instance&)> prune = [&](Instance& inst) {
    if (isExpandable(&inst)) {
      auto& kids = inst.children;
      kids.erase(std::remove_if(kids.begin(), kids.end(),
                                [&](const std::unique_ptr<Instance>& c) {
                                  if (used.count(c.get())) return false;
                                  inst.byName.erase(c->name);
                                  return true;
                                }),
                 kids.end());
      std::sort(kids.begin(), kids.end(),
                [](const std::unique_ptr<Instance>& x, const std::unique_ptr<Instance>& y) {
                  return x->name < y->name;
                });
    }
    for (auto& child : inst.children) prune(*child);
  };
  prune(root_);
}

}  // namespace pneumo::flat::detail
