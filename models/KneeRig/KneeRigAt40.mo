/* ---------------------------------------------------------------------------
 * KneeRigAt40: the knee-rig plant (KneeRigPlant.mo) at rest at 40 degrees
 * of flexion with both valves centred (5 V), the operating point of the
 * linearisation example in docs/control.md.
 *
 * What it represents:
 *   The plant's start: the shank at theta_start = 40 deg and at rest, the
 *   extensor muscle at its start pressure (2.5 bar absolute), both spools
 *   centred and at rest, the end fittings in balance on their cables (the
 *   rig's own initial equations). Instead of the flexor's start pressure, an
 *   initial equation asks for no angular acceleration: the flexor pressure
 *   that holds the shank against gravity and the extensor at 40 deg.
 *
 * Run:
 *   pneumo linearize models/KneeRig/KneeRigAt40.mo -o knee40.json
 *   pneumo bode knee40.json --input u_flexor --output theta -o knee40_bode.csv
 *
 * The mechanics are at rest there; the two pressures still drift (a few kPa/s)
 * through the closed valves' leakage, which the linear model shows as its
 * slowest mode (docs/control.md).
 * ------------------------------------------------------------------------- */
model KneeRigAt40 "The knee-rig plant at rest at 40 degrees with both valves centred"
  extends KneeRigPlant(rig(theta_start = 40*Pneumo.Constants.pi/180, flexor(p(fixed = false))));
initial equation
  der(rig.shank.w) = 0;
end KneeRigAt40;
