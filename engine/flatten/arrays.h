// Small helpers shared by the array passes of the flattener (private to engine/flatten/).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "engine/flatten/flattener.h"

namespace pneumo::flat::detail {

// "size {3, 2}", or "a scalar" for no dimensions.
std::string sizeText(const std::vector<int>& dims);
// "[1,2]": the subscript part of an element's name.
std::string indexText(const std::vector<int>& idx);
std::size_t elementCount(const std::vector<int>& dims);
// Arrays are scalarised: an array (or a range, fill(), ...) larger than this is refused.
constexpr int kMaxArrayElements = 1000000;
void checkArraySize(const std::vector<int>& dims, const lang::SourceLoc& loc);
// Every multi-index of dims (1-based), row-major.
std::vector<std::vector<int>> allIndices(const std::vector<int>& dims);
// A number as written in messages: 3, 2.5.
std::string formatNumber(double v);
// cat(): the arrays joined along dimension k (0-based); the other dimensions must agree.
ArrayValue concatenate(std::size_t k, const std::vector<ArrayValue>& parts,
                       const lang::SourceLoc& loc);

// ref with its subscript s replaced by the Integer literal k (run-time subscripts).
ComponentRef withSubscript(const ComponentRef& ref, const Expr* s, int k);

// The body once for each combination of the iterators' values, each bound by its name.
template <typename F>
void Flattener::forEachIteration(const std::vector<lang::ForIterator>& its, std::size_t k,
                                 Scope scope, F body) {
  if (k == its.size()) {
    body();
    return;
  }
  for (const Value& v : rangeValues(*its[k].range, scope, "the range of '" + its[k].name + "'")) {
    bindings_.push_back({its[k].name, v});
    forEachIteration(its, k + 1, scope, body);
    bindings_.pop_back();
  }
}

}  // namespace pneumo::flat::detail
