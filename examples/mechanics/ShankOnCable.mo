/* ---------------------------------------------------------------------------
 * ShankOnCable: the shank falls from flexion onto a cable that was slack;
 * the cable catches it and throws it back, again and again (pneumo example,
 * golden test of tests/components_mech).
 *
 * What it represents:
 *   Pneumo.Mechanics.Shank (defaults: 1.8 m, 75 kg person, thigh vertical,
 *   viscous joint friction d = 0.1 N.m.s/rad), released at rest from 0.8 rad
 *   (46 deg) of flexion. A flexor cable (CablePulley defaults: r = 30 mm,
 *   sense = +1, steel cable k = 2e6 N/m, d = 200 N.s/m) runs from a fixed
 *   anchor (s = 0) onto the knee pulley; with s_taut = 0.012 m it is taut
 *   only while theta < s_taut/r = 0.4 rad. The shank falls freely (cable
 *   slack, zero tension) until theta = 0.4 rad; the stretched cable stops it
 *   and throws it back, and slack and taut phases alternate while joint
 *   friction and cable damping take the energy out. The cable never pushes:
 *   its tension is never negative. The tension peaks near 1.8 kN at the
 *   impacts, so the load cell at the anchor (0 to 300 N, the seed's TJL-1)
 *   saturates, as docs/physics.md (Mechanics of the rig) warns.
 *
 * Equations (theta = knee angle, T = cable tension):
 *   J theta'' = r T - m g l_com sin(theta) - d theta'
 *   stretch = s_taut - r theta,
 *   T = if stretch > 0 then max(0, k stretch + d_c der(stretch)) else 0
 *
 * Run:
 *   pneumo simulate examples/mechanics/ShankOnCable.mo -o out.csv
 *   StopTime = 3 s, output every 1 ms, relative tolerance 1e-8.
 *
 * Reference (tests/components_mech): with d = 0 the first contact comes
 *   after the free fall of a pendulum from 0.8 rad to 0.4 rad (incomplete
 *   elliptic integral of the first kind); with heavy joint friction the
 *   shank settles where r k (s_taut - r theta) = m g l_com sin(theta):
 *   theta = 0.39741 rad, tension 155.3 N.
 * ------------------------------------------------------------------------- */
model ShankOnCable "Shank falling onto a slack cable that catches it and throws it back"
  Pneumo.Mechanics.Shank shank(phi_start = 0.8) "Shank and foot of a 1.8 m, 75 kg person";
  Pneumo.Mechanics.CablePulley cable(s_taut = 0.012) "Flexor cable, taut below 0.4 rad";
  Pneumo.Sensors.ForceSensor loadCell "Load cell at the anchor (0 to 300 N)";
  Pneumo.Mechanics.Translational.Fixed anchor(s0 = 0) "Cable anchor";
equation
  connect(anchor.flange, loadCell.flange_a);
  connect(loadCell.flange_b, cable.flange_a);
  connect(cable.flange_b, shank.flange);
  annotation(experiment(StartTime = 0, StopTime = 3, Interval = 0.001, Tolerance = 1e-8));
end ShankOnCable;
