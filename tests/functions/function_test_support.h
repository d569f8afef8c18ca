// What the function tests share: a model text compiled without the bundled library, a run of it
// into a table, and a compile that must fail at a given place.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>

#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo::testing {

// A compiled model with the sources its messages point into.
struct CompiledText {
  std::unique_ptr<lang::SourceManager> sources = std::make_unique<lang::SourceManager>();
  structure::CompiledModel model;
};

// The class name of text, read as the file `file`.
inline std::unique_ptr<CompiledText> compileModelText(const std::string& text,
                                                      const std::string& name,
                                                      const std::string& file) {
  auto c = std::make_unique<CompiledText>();
  LoadOptions options;
  options.bundledLibrary = false;
  options.modelName = name;
  c->model = structure::compileStructure(flattenText(*c->sources, file, text, options));
  return c;
}

// From 0 to stop at rtol 1e-9 (and atol when given), a row every interval.
inline TableSink runModel(const structure::CompiledModel& model, double stop, double interval,
                          double atol = 0.0) {
  sim::SimulationOptions options;
  options.start = 0.0;
  options.stop = stop;
  options.interval = interval;
  options.rtol = 1e-9;
  if (atol > 0.0) options.atol = atol;
  TableSink sink;
  sim::simulate(model, options, sink);
  return sink;
}

// Compiles text (as bad.mo) and expects a ModelError at line:col whose message contains
// phrase; returns the formatted error ("" when none came).
inline std::string expectModelError(const std::string& text, const std::string& name,
                                    std::uint32_t line, std::uint32_t col,
                                    const std::string& phrase) {
  lang::SourceManager sources;
  LoadOptions options;
  options.bundledLibrary = false;
  options.modelName = name;
  try {
    structure::compileStructure(flattenText(sources, "bad.mo", text, options));
    ADD_FAILURE() << "expected an error containing \"" << phrase << "\"";
  } catch (const lang::ModelError& e) {
    SCOPED_TRACE("the error was: " + e.format());
    EXPECT_EQ(e.loc().line, line);
    EXPECT_EQ(e.loc().col, col);
    EXPECT_NE(e.message().find(phrase), std::string::npos);
    return e.format();
  }
  return "";
}

}  // namespace pneumo::testing
