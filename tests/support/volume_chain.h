// The benchmark's chain of volumes as model text (shared by the test suites).
#pragma once

#include <string>

namespace pneumo::testing {

// The chain of n volumes joined by ISO 6358 orifices with stream temperature
// (bench/models/gen_chain.sh): three ports meet at every volume, so the flows and the mixed
// enthalpies form one loop along the chain. With two-port volumes (nPorts = 2, gen_chain.sh
// --two-port) every connection joins two ports and the chain has no loop.
inline std::string volumeChain(int n, bool twoPort = false) {
  const std::string nPorts = twoPort ? "nPorts = 2, " : "";
  std::string text = "model Chain\n  Pneumo.Sources.FixedPressure supply(p = 6e5);\n";
  for (int i = 1; i <= n + 1; ++i) {
    text += "  Pneumo.Restrictions.OrificeISO6358 orifice_" + std::to_string(i) + "(C = 4e-9);\n";
    if (i <= n)
      text +=
          "  Pneumo.Chambers.Volume volume_" + std::to_string(i) + "(" + nPorts + "V = 1e-5);\n";
  }
  text +=
      "  Pneumo.Sources.FixedPressure exhaust(p = 1e5);\nequation\n  connect(supply.port, "
      "orifice_1.port_a);\n";
  for (int i = 1; i <= n; ++i) {
    const std::string v = "volume_" + std::to_string(i);
    text += "  connect(orifice_" + std::to_string(i) + ".port_b, " + v + ".ports[1]" + ");\n";
    text += "  connect(" + v + (twoPort ? ".ports[2]" : ".ports[1]") + ", orifice_" +
            std::to_string(i + 1) + ".port_a);\n";
  }
  return text + "  connect(orifice_" + std::to_string(n + 1) +
         ".port_b, exhaust.port);\nend Chain;\n";
}

}  // namespace pneumo::testing
