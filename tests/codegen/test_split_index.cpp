// Controller/plant split of a closed loop whose plant needs index reduction: the split cuts the
// model as flattened (index reduction's derivative variables such as der(plant.s2) belong to
// neither part by name), and the plant is index-reduced on its own.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>

#include "codegen/split.h"
#include "tests/codegen/harness.h"

namespace pneumo {
namespace {

using namespace cgtest;

std::string readText(const fs::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(SplitIndexReduced, PlantWithARigidJointIsReducedOnItsOwn) {
  static lang::SourceManager sources;
  std::shared_ptr<const flat::Model> asFlattened;
  const structure::CompiledModel model =
      structure::compileStructure(flattenText(sources, "RigidLoop.mo", R"(model RigidLoop
  model Pair "two masses joined rigidly, driven by the force u"
    input Real u;
    parameter Real m1 = 1, m2 = 3;
    Real s1(start = 0.1, fixed = true), v1(start = 0, fixed = true);
    Real s2, v2, f;
    output Real y;
  equation
    der(s1) = v1;
    m1*der(v1) = u + f;
    der(s2) = v2;
    m2*der(v2) = -f;
    s2 = s1;
    y = s1;
  end Pair;
  model Spring "the controller: a sampled spring"
    input Real y;
    discrete output Real u(start = 0);
  equation
    when sample(0, 0.01) then
      u = -100*y;
    end when;
  end Spring;
  Pair plant;
  Spring ctrl;
equation
  ctrl.y = plant.y;
  plant.u = ctrl.u;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end RigidLoop;
)",
                                              {}),
                                  &asFlattened);
  ASSERT_GT(model.report.index, 1);
  // The flat model before index reduction, without its derivative variables.
  ASSERT_NE(asFlattened, nullptr);
  EXPECT_LT(asFlattened->variables.size(), model.flat.variables.size());
  codegen::Options options;
  options.step = 1e-3;
  options.name = "rigidloop";
  options.controller = "ctrl";
  options.plant = "plant";
  const fs::path dir = kWork / "PlantWithARigidJointIsReducedOnItsOwn" / "rigidloop";
  fs::remove_all(dir);
  const codegen::Result r = codegen::generateSplit(*asFlattened, options, dir.string(),
                                                   pneumo::api::initialPointForCodegen);
  std::string notes;
  for (const std::string& n : r.notes) notes += n + "\n";
  EXPECT_NE(notes.find("its device inputs: plant_y"), std::string::npos) << notes;
  EXPECT_NE(notes.find("its inputs (the controller's outputs): plant_u"), std::string::npos)
      << notes;
  // The controller has no continuous unknowns; the plant keeps the two states and the joint
  // force, its dummy derivatives solved explicitly or as unknowns, but no variable of the
  // controller.
  EXPECT_NE(readText(dir / "controller" / "rigidloop_controller_model.h").find("kNumUnknowns = 0;"),
            std::string::npos);
  const std::string plant = readText(dir / "plant" / "rigidloop_plant_model.cpp");
  EXPECT_NE(plant.find("der(plant.s2)"), std::string::npos);
  EXPECT_EQ(plant.find("ctrl."), std::string::npos);
}

}  // namespace
}  // namespace pneumo
