% models/KneeRig/KneeRigOpenLoop.mo written by hand for GNU Octave's ode15s / ode15i.
%
% The same 12-state equations as bench/handwritten/knee_openloop_handwritten.cpp and
% knee_openloop_scipy.py (see its header): two MPYE-5 spools, four ISO 6358 valve paths,
% two isothermal DMSP-20 muscles (Chou-Hannaford volume, Tondu-Lopez force), two end
% fittings on elastic cables that only pull, the shank. Written over the two sides at once
% (2-element vectors; the branches as masks), with the analytic Jacobian. The flexor valve is
% at 7 V from 0.5 s to 1.5 s, otherwise both at 5 V: three solver calls (0-0.5, 0.5-1.5,
% 1.5-stop), each restarting from where the last ended, as the C++ restarts IDA; the rows are
% pneumo's (every interval and both sides of each switch). States per side (flexor 1-5,
% extensor 6-10): spool x, v, pressure, fitting s, u; then knee angle phi (11), rate w (12).
%
% usage: octave-cli knee_openloop_octave.m STOP INTERVAL RTOLS ATOL_FACTOR METHOD REPEATS
%                                          OUT_PREFIX [JACOBIAN]
%   METHOD ode15s or ode15i; JACOBIAN sparse (default: Octave's KLU path, as chain_octave.m)
%   or dense (as fast on 12 states); OUT_PREFIX check: compare the Jacobian with central
%   differences (both forms) and exit.
% Prints one line per tolerance:
%   octave method=M rtol=R solve_ms=T solve_cpu_ms=T rows=.. csv=FILE
% solve_ms is the median over REPEATS of tic/toc around the three solver calls alone.
1;

% Mass flows a->b of ISO 6358 orifices (upstream at T0) and their derivatives by pa and pb.
function [w, dpa, dpb] = orifice_flows (pa, pb, K)
  forward = pa >= pb;
  p_hi = max (pa, pb);
  p_lo = min (pa, pb);
  pr = p_lo ./ p_hi;
  x = (pr - K.b) / (1 - K.b);
  g = max (1 - x .^ 2, 1e-300);
  sub = g .^ K.m;
  choked = pr <= K.b;
  laminar = pr > K.pr_lam;
  phi = sub;
  phi(choked) = 1;
  phi(laminar) = K.slope_lam * (1 - pr(laminar));
  mag = K.gain * p_hi .* phi;
  w = mag;
  w(! forward) = -mag(! forward);
  if (nargout == 1)
    return;
  endif
  dphi = K.m * sub ./ g .* (-2 * x / (1 - K.b));
  dphi(choked) = 0;
  dphi(laminar) = -K.slope_lam;
  d_hi = K.gain * (phi - pr .* dphi);
  d_lo = K.gain * dphi;
  dpa = d_hi;
  dpa(! forward) = -d_lo(! forward);
  dpb = d_lo;
  dpb(! forward) = -d_hi(! forward);
endfunction

% Muscle force on each fitting and cable tension (2-vectors), and when asked their
% derivatives D (fields dp, ds, du of the muscle force, c_ds, c_du, c_dphi, c_dw of the cable).
function [muscle, cable, D] = knee_forces (p, s, u, phi, w, K)
  eps = -s / K.L0;
  x_dot = -u;
  % Tondu-Lopez force on the gauge pressure, never pushing.
  gauge = max (p - K.p_amb, 0);
  shape = K.a_TL * (1 - K.k_TL * eps) .^ 2 - K.b_TL;
  model = K.area * gauge .* shape;
  on = model > 0;
  muscle = on .* model;
  % End stops: beyond the stroke (pushing) and beyond the braid lock (pulling).
  stop_hi = K.k_stop * K.L0 * (eps - K.eps_max) + K.d_stop * x_dot;
  stop_lo = K.k_stop * K.L0 * (eps - K.eps_lock) + K.d_stop * x_dot;
  hi = eps > K.eps_max & stop_hi > 0;
  lo = ! (eps > K.eps_max) & eps < K.eps_lock & stop_lo < 0;
  muscle -= hi .* stop_hi + lo .* stop_lo;
  % Elastic, damped cable that only pulls.
  stretch = K.s_taut - s - K.lever * phi;
  pull = K.k_cable * stretch + K.d_cable * (-u - K.lever * w);
  taut = stretch >= 0 & pull > 0;
  cable = taut .* pull;
  if (nargout > 2)
    D.dp = (on & p > K.p_amb) .* (K.area * shape);
    D.ds = on .* (K.area * K.a_TL * 2 * K.k_TL / K.L0) .* gauge .* (1 - K.k_TL * eps);
    D.ds += (hi | lo) * K.k_stop;
    D.du = (hi | lo) * K.d_stop;
    D.c_ds = -K.k_cable * taut;
    D.c_du = -K.d_cable * taut;
    D.c_dphi = -K.k_cable * K.lever .* taut;
    D.c_dw = -K.d_cable * K.lever .* taut;
  endif
endfunction

% dy/dt = f(y) and, when asked, df/dy (dense or sparse on the fixed pattern).
function [dy, J] = knee_rhs (y, K, x_cmd)
  x = y(K.ix); v = y(K.iv); p = y(K.ip); s = y(K.is); u = y(K.iu);
  phi = y(11); w = y(12);
  % Valve paths: supply to A scaled by a+, A to exhaust by a-.
  z_plus = (x - K.overlap) / (1 - K.overlap);
  z_minus = (-x - K.overlap) / (1 - K.overlap);
  a_plus = K.leak + (1 - K.leak) * min (max (z_plus, 0), 1);
  a_minus = K.leak + (1 - K.leak) * min (max (z_minus, 0), 1);
  pa = [K.p_supply; K.p_supply; p];
  pb = [p; K.p_exhaust; K.p_exhaust];
  if (nargout > 1)
    [m, dpa, dpb] = orifice_flows (pa, pb, K);
    [muscle, cable, D] = knee_forces (p, s, u, phi, w, K);
  else
    m = orifice_flows (pa, pb, K);
    [muscle, cable] = knee_forces (p, s, u, phi, w, K);
  endif
  m_in = m(1:2); m_out = m(3:4);
  mdot = a_plus .* m_in - a_minus .* m_out;
  % Chamber: V dp/dt = R T mdot - p dV/dt, with V and dV/dt from the contraction.
  eps = -s / K.L0;
  eps_dot = -u / K.L0;
  a = 1 - eps;
  live = eps > K.eps_lock;
  g = live .* a .* (1 - K.c2 * a .^ 2) / K.s2;
  g1 = live .* (3 * K.c2 * a .^ 2 - 1) / K.s2;
  vol = K.V_dead + K.V0 * g;
  dvdt = K.V0 * g1 .* eps_dot;
  dp = (K.RT * mdot - p .* dvdt) ./ vol;
  dy = zeros (12, 1);
  dy(K.ix) = v;
  dy(K.iv) = K.w_spool ^ 2 * (x_cmd - x) - 2 * K.zeta * K.w_spool * v;
  dy(K.ip) = dp;
  dy(K.is) = u;
  dy(K.iu) = (cable - muscle) / K.m_end;
  % Shank: J dw/dt = torque of the cables - gravity - friction.
  dy(11) = w;
  dy(12) = (sum (K.lever .* cable) - K.mgl * sin (phi) - K.d_joint * w) / K.j_shank;
  if (nargout > 1)
    slope = (1 - K.leak) / (1 - K.overlap);
    da_plus = slope * (z_plus > 0 & z_plus < 1);
    da_minus = -slope * (z_minus > 0 & z_minus < 1);
    dmdot_dx = da_plus .* m_in - da_minus .* m_out;
    dmdot_dp = a_plus .* dpb(1:2) - a_minus .* dpa(3:4);
    g2 = live .* (-6 * K.c2 * a / K.s2);
    dvol = -K.V0 * g1 / K.L0;
    ddvdt_ds = -K.V0 * g2 / K.L0 .* eps_dot;
    ddvdt_du = -K.V0 * g1 / K.L0;
    one = [1; 1];
    % In the order of K.jrows / K.jcols (built in knee_pattern).
    vals = [one; -K.w_spool ^ 2 * one; -2 * K.zeta * K.w_spool * one;
            K.RT * dmdot_dx ./ vol; (K.RT * dmdot_dp - dvdt) ./ vol;
            -p .* ddvdt_ds ./ vol - dp .* dvol ./ vol; -p .* ddvdt_du ./ vol;
            one; -D.dp / K.m_end; (D.c_ds - D.ds) / K.m_end; (D.c_du - D.du) / K.m_end;
            D.c_dphi / K.m_end; D.c_dw / K.m_end;
            K.lever .* D.c_ds / K.j_shank; K.lever .* D.c_du / K.j_shank;
            1; (sum (K.lever .* D.c_dphi) - K.mgl * cos (phi)) / K.j_shank;
            (sum (K.lever .* D.c_dw) - K.d_joint) / K.j_shank];
    if (K.sparse_jac)
      J = sparse (K.jrows, K.jcols, vals, 12, 12);
    else
      J = zeros (12);
      J(K.jlin) = vals;
    endif
  endif
endfunction

function J = knee_jac (y, K, x_cmd)
  [~, J] = knee_rhs (y, K, x_cmd);
endfunction

% Rows and columns of the Jacobian's entries, in the order knee_rhs lists their values.
function K = knee_pattern (K)
  t = 11; wc = 12;
  r = {}; c = {};
  pairs = {K.ix, K.iv; K.iv, K.ix; K.iv, K.iv; K.ip, K.ix; K.ip, K.ip; K.ip, K.is; K.ip, K.iu;
           K.is, K.iu; K.iu, K.ip; K.iu, K.is; K.iu, K.iu; K.iu, [t; t]; K.iu, [wc; wc];
           [wc; wc], K.is; [wc; wc], K.iu; t, wc; wc, t; wc, wc};
  for k = 1:rows (pairs)
    r{end+1} = pairs{k, 1};
    c{end+1} = pairs{k, 2};
  endfor
  K.jrows = vertcat (r{:});
  K.jcols = vertcat (c{:});
  K.jlin = sub2ind ([12, 12], K.jrows, K.jcols);
endfunction

function x = commands (u)
  x = min (max ((u - 5) / 5, -1), 1);
endfunction

% Released from rest at theta0, both muscles at p0, each fitting where its cable carries the
% muscle's pull (Newton on the fitting's force balance, both sides at once).
function y = initial_state (K, x_cmd, theta0, p0)
  y = zeros (12, 1);
  y(11) = theta0;
  y(K.ix) = x_cmd;
  y(K.ip) = p0;
  s = K.s_taut - K.lever * theta0 - 1e-4;
  for it = 1:50
    [muscle, cable, D] = knee_forces (y(K.ip), s, [0; 0], theta0, 0, K);
    s -= (cable - muscle) ./ (D.c_ds - D.ds);
  endfor
  y(K.is) = s;
endfunction

% Largest error of the analytic Jacobian against central differences, each column relative
% to its largest entry (the C++ --check-jacobian test); both Jacobian forms.
function worst = check_jacobian (K)
  worst = 0;
  x_cmd = commands ([5; 5]);
  y0 = initial_state (K, x_cmd, 10 * pi / 180, 2.5e5);
  y1 = y0;
  y1([1, 3, 8]) = [0.4, 4e5, 1.5e5];
  for form = [false, true]
    K.sparse_jac = form;
    for y = [y0, y1]
      A = full (knee_jac (y, K, x_cmd));
      for j = 1:12
        h = 1e-6 * max (abs (y(j)), 1);
        e = zeros (12, 1);
        e(j) = h;
        fd = (knee_rhs (y + e, K, x_cmd) - knee_rhs (y - e, K, x_cmd)) / (2 * h);
        worst = max (worst, max (abs (fd - A(:, j))) / max (max (abs (A(:, j))), 1e-300));
      endfor
    endfor
  endfor
endfunction

% The three segments from y0: output rows as pneumo writes them.
function [t_all, y_all] = knee_solve (K, y0, stop, interval, rtol, atol, method)
  outputs = round (stop / interval);
  grid = min ((0:outputs)' * interval, stop);
  ends = [K.switches(K.switches < stop), stop];
  y = y0;
  t0 = 0;
  t_all = {}; y_all = {};
  for e = ends
    u_flexor = 5;
    if (t0 >= 0.5 && t0 < 1.5)
      u_flexor = 7;
    endif
    x_cmd = commands ([u_flexor; 5]);
    tspan = [t0; grid(grid > t0 + 1e-12 & grid < e - 1e-12); e];
    if (strcmp (method, "ode15s"))
      % ode15s starts from a zero slope unless told: after a switch IDA then fails at once.
      opts = odeset ("RelTol", rtol, "AbsTol", atol, "Jacobian", @(t, y) knee_jac (y, K, x_cmd), ...
                     "InitialSlope", knee_rhs (y, K, x_cmd));
      [t, Y] = ode15s (@(t, y) knee_rhs (y, K, x_cmd), tspan, y, opts);
    else
      if (K.sparse_jac)
        I = speye (12);
      else
        I = eye (12);
      endif
      opts = odeset ("RelTol", rtol, "AbsTol", atol, ...
                     "Jacobian", @(t, y, yp) deal (-knee_jac (y, K, x_cmd), I));
      yp = knee_rhs (y, K, x_cmd);
      [t, Y] = ode15i (@(t, y, yp) yp - knee_rhs (y, K, x_cmd), tspan, y, yp, opts);
    endif
    t_all{end+1} = t;
    y_all{end+1} = Y(:, [11, 3, 8]);
    y = Y(end, :)';
    t0 = e;
  endfor
  t_all = vertcat (t_all{:});
  y_all = vertcat (y_all{:});
endfunction

args = argv ();
stop = str2double (args{1});
interval = str2double (args{2});
rtols = strsplit (args{3}, ",");
atol_factor = str2double (args{4});
method = args{5};
repeats = str2double (args{6});
out_prefix = args{7};
K.sparse_jac = numel (args) < 8 || ! strcmp (args{8}, "dense");

% Air, supply, exhaust, valves, muscles, cables and shank, as in the C++.
K.RT = 287.05 * 293.15; K.p_supply = 7e5; K.p_exhaust = 101325;
K.b = 0.3; K.m = 0.5; K.pr_lam = 0.999; K.leak = 0.002; K.overlap = 0.02;
K.gain = (100 / 60000) / (7e5 * (1 - ((6 / 7 - K.b) / (1 - K.b)) ^ 2) ^ K.m) * 1.185;
K.slope_lam = (1 - ((K.pr_lam - K.b) / (1 - K.b)) ^ 2) ^ K.m / (1 - K.pr_lam);
K.w_spool = 2 * pi * 125; K.zeta = 0.7;
alpha0 = 25.3 * 3.14159265358979 / 180;
K.r0 = 0.010; K.L0 = 0.2; K.k_TL = 1.446; K.V_dead = 5e-6; K.eps_max = 0.25; K.p_amb = 101325;
K.k_stop = 1e6; K.d_stop = 1e3;
K.c2 = cos (alpha0) ^ 2; K.s2 = sin (alpha0) ^ 2;
K.a_TL = 3 / tan (alpha0) ^ 2; K.b_TL = 1 / K.s2;
K.V0 = pi * K.r0 ^ 2 * K.L0; K.area = pi * K.r0 ^ 2; K.eps_lock = 1 - 1 / cos (alpha0);
K.k_cable = 2e6; K.d_cable = 200; K.m_end = 0.05;
m_shank = 0.061 * 75; l_shank = 0.246 * 1.8;
K.j_shank = m_shank * (0.735 * l_shank) ^ 2; K.mgl = m_shank * 0.606 * l_shank * 9.80665;
K.d_joint = 0.1;
% Per side (flexor, extensor): cable lever (sense x pulley radius) and taut fitting position.
K.lever = [1; -1] * 0.03;
K.s_taut = [0.03; -0.15] * K.L0;
K.ix = [1; 6]; K.iv = K.ix + 1; K.ip = K.ix + 2; K.is = K.ix + 3; K.iu = K.ix + 4;
K.switches = [0.5, 1.5];
K = knee_pattern (K);

if (strcmp (out_prefix, "check"))
  worst = check_jacobian (K);
  printf ("jacobian: max relative error %.3e\n", worst);
  exit (worst >= 1e-5);
endif

% Nominals of the absolute tolerances (spool 1, pressure 1e5 Pa, fitting 0.1 m and 0.1 m/s).
nominals = [1; 1; 1e5; 0.1; 0.1; 1; 1; 1e5; 0.1; 0.1; 1; 1];
y0 = initial_state (K, commands ([5; 5]), 10 * pi / 180, 2.5e5);
for r = 1:numel (rtols)
  rtol = str2double (rtols{r});
  atol = atol_factor * rtol * nominals;
  times = zeros (repeats, 1);
  cpu_times = zeros (repeats, 1);
  for k = 1:repeats
    cpu_start = cputime ();
    tic ();
    [t, y] = knee_solve (K, y0, stop, interval, rtol, atol, method);
    times(k) = toc () * 1e3;
    cpu_times(k) = (cputime () - cpu_start) * 1e3;
  endfor
  csv = sprintf ("%s_%s.csv", out_prefix, rtols{r});
  fid = fopen (csv, "w");
  fprintf (fid, "time,rig.shank.phi,rig.flexor.p,rig.extensor.p\n");
  fprintf (fid, "%.17g,%.17g,%.17g,%.17g\n", [t, y]');
  fclose (fid);
  printf ("octave method=%s rtol=%s solve_ms=%.3f solve_cpu_ms=%.3f rows=%d csv=%s\n", method, ...
          rtols{r}, median (times), median (cpu_times), numel (t), csv);
  fflush (stdout);
endfor
