// The interpreter's table lookups: a sym::Table seen as the runtime's rt::Table and evaluated by
// rt::tableEval, the kernel generated code calls, with the kernel number from the op's row of
// the operation table (ops.h), so that the interpreter and generated code cannot differ.
#include "engine/sym/table.h"

#include "engine/sym/ops.h"
#include "runtime/tape_ops.h"

namespace pneumo::sym {

double tableOp(const Table& t, Op op, double a, double b) {
  rt::Table view;
  view.nx = static_cast<int>(t.x.size());
  view.ny = static_cast<int>(t.y.size());
  view.x = t.x.data();
  view.y = t.y.data();
  view.z = t.z.data();
  view.twoDimensional = t.twoDimensional;
  view.standard = t.standard;
  view.d = t.d.empty() ? nullptr : t.d.data();
  view.smoothness = t.smoothness;
  view.extrapolation = t.extrapolation;
  view.timeEvents = t.timeEvents;
  view.startTime = t.startTime;
  view.shiftTime = t.shiftTime;
  return rt::tableEval(view, opInfo(op).tableKernel, a, b);
}

}  // namespace pneumo::sym
