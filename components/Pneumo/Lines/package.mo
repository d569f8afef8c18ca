within Pneumo;
package Lines "Pneumatic lines (hoses) with distributed mass, energy and momentum"
  annotation(Documentation(info = "Hose is a line discretised into N finite volumes on a staggered grid: pressure waves travel at the speed of sound, friction follows the Reynolds number. See docs/components.md."));
end Lines;
