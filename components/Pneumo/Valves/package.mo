within Pneumo;
package Valves "Directional control valves: the proportional 5/3 valve of the FESTO MPYE-5 type, and the same valve used as a 3/3 valve"
  annotation(Documentation(info = "A valve is a spool (PartialProportionalValve) and metered paths, each an ISO 6358-1 restriction scaled by the opening the spool gives it."));
end Valves;
