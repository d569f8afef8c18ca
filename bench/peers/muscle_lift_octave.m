% examples/pneumatics/MuscleLift.mo written by hand for GNU Octave's ode15s / ode15i.
%
% Same equations as muscle_lift_scipy.py (see its header): proportional valve with spool
% dynamics, two ISO 6358 paths whose upstream temperatures come from the stream mixing at
% the work port (a small loop solved by fixed-point iteration in every right-hand side),
% muscle chamber with wall heat transfer and Chou-Hannaford volume, Tondu-Lopez force,
% 20 kg load. States: spool x, v; muscle p, T; load s, v. Jacobian by the solver's finite
% differences (a 6 x 6 dense problem).
%
% usage: octave-cli muscle_lift_octave.m STOP INTERVAL RTOLS ATOL_FACTOR METHOD REPEATS OUT_PREFIX
% Prints one line per tolerance: octave method=M rtol=R solve_ms=T rows=.. csv=FILE
1;

function r = pos_part (x)
  % pneumo's regularised positive part in inStream mixing.
  r = 0.5 * (x + sqrt (9.999999999999998e-15 + x * x));
endfunction

function s = s_weight (dp, p_up, pr_lam)
  band = (1 - pr_lam) * p_up;
  if (dp >= band)
    s = 1;
  elseif (dp <= -band)
    s = 0;
  else
    z = dp / band;
    s = 0.5 + z * (0.75 - 0.25 * z * z);
  endif
endfunction

function w = orifice (pa, pb, opening, T_up, K)
  p_up = max (pa, pb);
  p_dn = min (pa, pb);
  pr = p_dn / p_up;
  gain = opening * K.C * K.rho0 * sqrt (K.T0 / T_up);
  if (pr > K.pr_lam)
    w = gain * K.phi_lam / (1 - K.pr_lam) * (pa - pb);
    return;
  endif
  if (pr <= K.b)
    phi = 1;
  else
    x = (pr - K.b) / (1 - K.b);
    phi = (1 - x * x) ^ K.m;
  endif
  w = gain * p_up * phi;
  if (pa < pb)
    w = -w;
  endif
endfunction

function dy = muscle_rhs (t, y, K)
  x = y(1); v = y(2); p = y(3); T = y(4); s = y(5); vl = y(6);
  u = 5 + 4 * sin (0.3 + pi * t);
  x_cmd = min (1, max (-1, (u - 5) / 5));
  a_plus = K.leakage + (1 - K.leakage) * min (1, max (0, (x - K.overlap) / (1 - K.overlap)));
  a_minus = K.leakage + (1 - K.leakage) * min (1, max (0, (-x - K.overlap) / (1 - K.overlap)));
  open_pa = max (a_plus, 0);
  open_ar = max (a_minus, 0);
  h_mu = K.cp * T;
  s_pa = s_weight (K.p_supply - p, max (K.p_supply, p), K.pr_lam);
  s_ar = s_weight (p - K.p_atm, max (p, K.p_atm), K.pr_lam);
  % Loop: path flows <-> upstream temperatures through the mixing at port A.
  T_pa = K.T0; T_ar = K.T0;
  for it = 1:50
    m_pa = orifice (K.p_supply, p, open_pa, T_pa, K);
    m_ar = orifice (p, K.p_atm, open_ar, T_ar, K);
    m_a = m_ar - m_pa;
    w_ar = pos_part (-m_ar); w_pa = pos_part (m_pa); w_mu = pos_part (m_a);
    in_pa_b = (K.h_atm * w_ar + h_mu * w_mu) / (w_ar + w_mu);
    in_ar_a = (K.h_supply * w_pa + h_mu * w_mu) / (w_pa + w_mu);
    T_pa_new = (K.h_supply * s_pa + (1 - s_pa) * in_pa_b) / K.cp;
    T_ar_new = (s_ar * in_ar_a + K.h_atm * (1 - s_ar)) / K.cp;
    done = abs (T_pa_new - T_pa) <= 1e-13 * K.T0 && abs (T_ar_new - T_ar) <= 1e-13 * K.T0;
    T_pa = T_pa_new; T_ar = T_ar_new;
    if (done)
      break;
    endif
  endfor
  m_pa = orifice (K.p_supply, p, open_pa, T_pa, K);
  m_ar = orifice (p, K.p_atm, open_ar, T_ar, K);
  m_flow = m_pa - m_ar;
  w_pa = pos_part (m_pa); w_ar = pos_part (-m_ar);
  h_in = (K.h_supply * w_pa + K.h_atm * w_ar) / (w_pa + w_ar);
  % Muscle geometry and chamber.
  eps = -s / K.L0;
  eps_dot = -vl / K.L0;
  x_dot = eps_dot * K.L0;
  if (eps > K.eps_lock)
    V = K.V_dead + K.V0 * (1 - eps) * (1 - K.cos2 * (1 - eps) ^ 2) / K.sin2;
    dVdt = eps_dot * (K.V0 * ((1 - eps) ^ 2 * (3 * K.cos2) - 1) / K.sin2);
  else
    V = K.V_dead; dVdt = 0;
  endif
  mass = p * V / (K.R * T);
  if (m_flow > 0)
    H = m_flow * h_in;
  else
    H = T * (K.cp * m_flow);
  endif
  Q = K.h_wall * K.A_wall * (K.T0 - T);
  dp = ((K.kappa - 1) * (H + Q) - K.kappa * p * dVdt) / V;
  dT = (H + Q - p * dVdt - m_flow * (K.cv * T)) / (K.cv * mass);
  % Force and load.
  p_gauge = max (p - K.p_atm, 0);
  F_model = pi * K.r0 ^ 2 * p_gauge * (K.a_TL * (1 - eps * K.k_TL) ^ 2 - K.b_TL);
  tension = max (F_model, 0);
  if (eps > K.eps_max)
    f_stop = max (0, x_dot * K.d_stop + K.L0 * K.k_stop * (eps - K.eps_max));
  elseif (eps < K.eps_lock)
    f_stop = min (0, K.L0 * K.k_stop * (eps - K.eps_lock) + x_dot * K.d_stop);
  else
    f_stop = 0;
  endif
  f = tension - f_stop;
  dy = [v; K.w_spool ^ 2 * (x_cmd - x) - v * (K.w_spool * (2 * K.zeta)); dp; dT; vl;
        (K.m_load * K.g - f) / K.m_load];
endfunction

args = argv ();
stop = str2double (args{1});
interval = str2double (args{2});
rtols = strsplit (args{3}, ",");
atol_factor = str2double (args{4});
method = args{5};
repeats = str2double (args{6});
out_prefix = args{7};

% Media.Air, sources, valve, muscle (DMSP20_200N, HeatTransfer) and load, as in the library.
K.R = 287.05; K.kappa = 1.4; K.cp = K.kappa * K.R / (K.kappa - 1); K.cv = K.R / (K.kappa - 1);
K.T0 = 293.15; K.rho0 = 1.185; K.g = 9.80665;
K.p_supply = 7e5; K.p_atm = 101325; K.h_supply = K.cp * K.T0; K.h_atm = K.cp * K.T0;
K.b = 0.3; K.m = 0.5; K.C = (100 / 60000) / (7e5 * (1 - ((6 / 7 - K.b) / (1 - K.b)) ^ 2) ^ K.m);
K.pr_lam = 0.999; K.phi_lam = (1 - ((K.pr_lam - K.b) / (1 - K.b)) ^ 2) ^ K.m;
K.w_spool = 2 * pi * 125; K.zeta = 0.7; K.overlap = 0.02; K.leakage = 0.002;
K.r0 = 0.010; K.L0 = 0.200; alpha0 = 25.3 * 3.14159265358979 / 180;
K.k_TL = 1.446; K.eps_max = 0.25; K.V_dead = 5e-6;
K.a_TL = 3 / tan (alpha0) ^ 2; K.b_TL = 1 / sin (alpha0) ^ 2; K.V0 = pi * K.r0 ^ 2 * K.L0;
K.eps_lock = 1 - 1 / cos (alpha0); K.cos2 = cos (alpha0) ^ 2; K.sin2 = sin (alpha0) ^ 2;
K.h_wall = 20; K.A_wall = 2 * pi * K.r0 * K.L0; K.k_stop = 1e6; K.d_stop = 1e3;
K.m_load = 20;

u0 = 5 + 4 * sin (0.3);
y0 = [min(1, max(-1, (u0 - 5) / 5)); 0; 1.5e5; K.T0; 0; 0];
yp0 = muscle_rhs (0, y0, K);
nominals = [1; 1; 1e5; 300; 0.1; 0.1];
rows = round (stop / interval) + 1;
tspan = (0:rows-1)' * interval;
for r = 1:numel (rtols)
  rtol = str2double (rtols{r});
  atol = atol_factor * rtol * nominals;
  times = zeros (repeats, 1);
  cpu_times = zeros (repeats, 1);
  for k = 1:repeats
    opts = odeset ("RelTol", rtol, "AbsTol", atol);
    if (strcmp (method, "ode15s"))
      cpu_start = cputime ();
      tic ();
      [t, y] = ode15s (@(t, y) muscle_rhs (t, y, K), tspan, y0, opts);
      times(k) = toc () * 1e3;
      cpu_times(k) = (cputime () - cpu_start) * 1e3;
    else
      cpu_start = cputime ();
      tic ();
      [t, y] = ode15i (@(t, y, yp) yp - muscle_rhs (t, y, K), tspan, y0, yp0, opts);
      times(k) = toc () * 1e3;
      cpu_times(k) = (cputime () - cpu_start) * 1e3;
    endif
  endfor
  csv = sprintf ("%s_%s.csv", out_prefix, rtols{r});
  fid = fopen (csv, "w");
  fprintf (fid, "time,valve.x,valve.v,muscle.p,muscle.T,load.s,load.v\n");
  fprintf (fid, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", [t, y]');
  fclose (fid);
  printf ("octave method=%s rtol=%s solve_ms=%.3f solve_cpu_ms=%.3f rows=%d csv=%s\n", method, ...
          rtols{r}, median (times), median (cpu_times), numel (t), csv);
  fflush (stdout);
endfor
