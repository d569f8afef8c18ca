// A co-simulation host's view of an FMU of the tests: the fmi2 functions looked up by name in
// the unpacked archive.
#pragma once

#include <dlfcn.h>

#include <fstream>
#include <iterator>
#include <string>

#include "codegen/fmi2/fmi2Functions.h"
#include "tests/codegen/harness.h"

namespace pneumo::cgtest {

// The fmi2 functions a co-simulation host calls, looked up by name in an unpacked FMU.
struct FmuHost {
  void* so = nullptr;
  std::string guid, description;
  fmi2InstantiateTYPE* instantiate = nullptr;
  fmi2SetupExperimentTYPE* setup = nullptr;
  fmi2EnterInitializationModeTYPE* enter = nullptr;
  fmi2ExitInitializationModeTYPE* exit = nullptr;
  fmi2DoStepTYPE* doStep = nullptr;
  fmi2GetRealTYPE* getReal = nullptr;
  fmi2GetFMUstateTYPE* getState = nullptr;
  fmi2SetFMUstateTYPE* setState = nullptr;
  fmi2FreeFMUstateTYPE* freeState = nullptr;
  fmi2SerializedFMUstateSizeTYPE* stateSize = nullptr;
  fmi2SerializeFMUstateTYPE* serialize = nullptr;
  fmi2DeSerializeFMUstateTYPE* deserialize = nullptr;
  fmi2FreeInstanceTYPE* freeInstance = nullptr;

  // Unpacks the archive and loads its binary; false (with a message) when that fails.
  bool load(const std::string& fmu, const fs::path& dir, const std::string& name,
            std::string* why) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    if (shell("cd " + q(dir) + " && unzip -q " + q(fmu), why) != 0) return false;
    std::ifstream md(dir / "modelDescription.xml");
    description.assign(std::istreambuf_iterator<char>(md), std::istreambuf_iterator<char>());
    const std::size_t g = description.find("guid=\"") + 6;
    guid = description.substr(g, description.find('"', g) - g);
    so = dlopen((dir / "binaries/linux64" / (name + ".so")).c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!so) {
      *why = dlerror();
      return false;
    }
    auto sym = [&](const char* f) { return dlsym(so, f); };
    instantiate = reinterpret_cast<fmi2InstantiateTYPE*>(sym("fmi2Instantiate"));
    setup = reinterpret_cast<fmi2SetupExperimentTYPE*>(sym("fmi2SetupExperiment"));
    enter = reinterpret_cast<fmi2EnterInitializationModeTYPE*>(sym("fmi2EnterInitializationMode"));
    exit = reinterpret_cast<fmi2ExitInitializationModeTYPE*>(sym("fmi2ExitInitializationMode"));
    doStep = reinterpret_cast<fmi2DoStepTYPE*>(sym("fmi2DoStep"));
    getReal = reinterpret_cast<fmi2GetRealTYPE*>(sym("fmi2GetReal"));
    getState = reinterpret_cast<fmi2GetFMUstateTYPE*>(sym("fmi2GetFMUstate"));
    setState = reinterpret_cast<fmi2SetFMUstateTYPE*>(sym("fmi2SetFMUstate"));
    freeState = reinterpret_cast<fmi2FreeFMUstateTYPE*>(sym("fmi2FreeFMUstate"));
    stateSize =
        reinterpret_cast<fmi2SerializedFMUstateSizeTYPE*>(sym("fmi2SerializedFMUstateSize"));
    serialize = reinterpret_cast<fmi2SerializeFMUstateTYPE*>(sym("fmi2SerializeFMUstate"));
    deserialize = reinterpret_cast<fmi2DeSerializeFMUstateTYPE*>(sym("fmi2DeSerializeFMUstate"));
    freeInstance = reinterpret_cast<fmi2FreeInstanceTYPE*>(sym("fmi2FreeInstance"));
    return instantiate && setup && enter && exit && doStep && getReal && getState && setState &&
           freeState && stateSize && serialize && deserialize && freeInstance;
  }
  fmi2ValueReference vr(const std::string& name) const {
    const std::size_t at = description.find("name=\"" + name + "\" valueReference=\"");
    EXPECT_NE(at, std::string::npos) << name;
    return static_cast<fmi2ValueReference>(std::stoul(description.substr(at + name.size() + 24)));
  }
  ~FmuHost() {
    if (so) dlclose(so);
  }
};

}  // namespace pneumo::cgtest
